//! `shapeshift plan`: plan a run and write its record.

use shapeshift::record::Outcome;
use std::process::ExitCode;

/// Arguments of `plan`.
#[derive(clap::Args)]
pub struct Args {
    /// A built-in scenario name or a scenario file (.toml).
    scenario: String,
    /// The configurations the robot may use, the first the initial one (e.g. T,d,L).
    #[arg(long)]
    configs: Option<String>,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the run record (JSON) here.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Write an SVG picture of the run here.
    #[arg(long)]
    svg: Option<std::path::PathBuf>,
    /// Upper bound on control steps.
    #[arg(long)]
    max_steps: Option<usize>,
    /// How the escape GA sets its crossover and mutation rates: adaptive (eq. 8-9 as
    /// corrected in NOTES.md), printed (eq. 9 as printed), simple (fixed Pc 0.8, Pm 0.05).
    #[arg(long, value_enum)]
    ga: Option<GaArg>,
    /// The bare field: no local-minimum escape.
    #[arg(long)]
    no_escape: bool,
}

/// `--ga` values.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum GaArg {
    /// Eq. 8-9 with the corrections of NOTES.md.
    Adaptive,
    /// Eq. 9 exactly as printed.
    Printed,
    /// Fixed rates.
    Simple,
}

impl From<GaArg> for shapeshift::aga::GaMode {
    fn from(g: GaArg) -> Self {
        match g {
            GaArg::Adaptive => Self::Adaptive,
            GaArg::Printed => Self::Printed,
            GaArg::Simple => Self::Simple,
        }
    }
}

/// Runs `plan`: exit 0 when the target is reached, 1 when not.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let sc = super::load_scenario(&a.scenario, a.configs.as_deref())?;
    if a.max_steps == Some(0) {
        anyhow::bail!("--max-steps must be at least 1");
    }
    let opts = shapeshift::sim::RunOptions {
        seed: a.seed,
        max_steps: a.max_steps,
        escape: a.no_escape.then_some(false),
        ga: a.ga.map(Into::into),
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let rec = shapeshift::sim::run(&sc, &opts);
    let dt = t0.elapsed();
    let tr: Vec<String> = rec.transformations.iter().map(|t| format!("{}->{}@{}", t.from, t.to, t.step)).collect();
    println!("scenario       {}", sc.name);
    println!("configurations {}", sc.configurations.join(","));
    println!("outcome        {}", rec.outcome.as_str());
    println!("path length    {:.3} m", rec.path_length);
    println!("travel time    {:.1} s", rec.travel_time);
    println!("steps          {}", rec.steps.len());
    println!("transforms     {}", if tr.is_empty() { "none".into() } else { tr.join(" ") });
    println!("escapes        {}", rec.escapes.len());
    println!("planning time  {:.3} ms", dt.as_secs_f64() * 1e3);
    if let Some(out) = &a.out {
        super::write_atomic(out, rec.to_json().as_bytes())?;
    }
    if let Some(svg) = &a.svg {
        let pic = shapeshift::render::svg(&sc, Some(&rec), &sc.params, &Default::default());
        super::write_atomic(svg, pic.as_bytes())?;
    }
    Ok(if rec.outcome == Outcome::Reached { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
