//! `shapeshift plan`: plan a run and write its record.

use shapeshift::record::Outcome;
use shapeshift::run::verify::BodyModel;
use std::process::ExitCode;

/// Arguments of `plan`.
#[derive(clap::Args)]
pub struct Args {
    /// A built-in scenario name, a scenario file (.toml), or a map: a ROS map YAML (.yaml)
    /// or a MovingAI map (.map), with --start/--goal or --scen/--query.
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
    /// Write the same picture as PNG here.
    #[arg(long)]
    png: Option<std::path::PathBuf>,
    /// Upper bound on control steps.
    #[arg(long)]
    max_steps: Option<usize>,
    /// How the escape GA sets its crossover and mutation rates: adaptive (eq. 8-9 as
    /// corrected in docs/paper-notes.md), printed (eq. 9 as printed), simple (fixed Pc 0.8,
    /// Pm 0.05).
    #[arg(long, value_enum)]
    ga: Option<GaArg>,
    /// The bare field: no local-minimum escape.
    #[arg(long)]
    no_escape: bool,
    /// How the paper's planner chooses its way: body (the real bodies' shortest path over
    /// everything sensed so far, followed pose by pose), local (the paper's Figure 2 choice
    /// among the gaps in view: the paper's method as published) or memory (the shortest
    /// route over everything sensed so far). Default: the scenario's `[planner.route]
    /// mode`, body unless set.
    #[arg(long, value_enum)]
    route: Option<RouteArg>,
    /// Which planner: paper (the paper's method on the route `--route` chooses; with
    /// `--route local`, as published), fixed (the same without configuration
    /// switching: the first configuration only), classic (Khatib's potential field), grid
    /// (a navigation stack's grid replanner on what it sensed, unknown space free),
    /// reference (optimal, with full knowledge of the world, the bodies as discs: a lower
    /// bound), reference-body (the real bodies on a lattice of poses: a path they can drive).
    #[arg(long, value_enum, default_value_t = PlannerArg::Paper)]
    planner: PlannerArg,
    /// What the reference planners minimise: path length or travel time.
    #[arg(long, value_enum)]
    objective: Option<ObjectiveArg>,
    /// How the robot perceives the world: oracle (the world's polygons inside the
    /// visibility field) or sonar (its own memory of its ultrasonic rangers' returns, the
    /// control modules talking over the simulated CAN bus; paper planner only).
    #[arg(long, value_enum, default_value_t = PerceptionArg::Oracle)]
    perception: PerceptionArg,
    /// Sensor noise in sonar mode: ideal (none) or realistic.
    #[arg(long, value_enum)]
    noise: Option<NoiseArg>,
    /// Sonar mode: put the sensor readings and pose estimates of every step in the record.
    #[arg(long)]
    record_sensors: bool,
    /// Sonar mode: the sensors, their noise, the memory, the drive, the bus and the rest
    /// of the sonar run's options from this TOML file (any field of `SonarOptions`, the
    /// others at their defaults; `--noise` still replaces the noise).
    #[arg(long)]
    sonar: Option<std::path::PathBuf>,
    /// A wall-clock bound on the run, seconds (paper and fixed planners): when it has
    /// passed the run ends with outcome `timeout` (exit 1). Where the run is cut depends
    /// on the machine, so the record does too.
    #[arg(long, value_name = "SECONDS")]
    time_limit: Option<f64>,
    /// The map's flags.
    #[command(flatten)]
    map: super::map_args::MapArgs,
}

/// `--perception` values.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PerceptionArg {
    /// The world's polygons inside the visibility field.
    Oracle,
    /// The robot's sonar memory.
    Sonar,
}

/// `--noise` values.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NoiseArg {
    /// No noise.
    Ideal,
    /// The realistic preset of the sensor models.
    Realistic,
}

/// `--planner` values.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PlannerArg {
    /// The paper's method.
    Paper,
    /// The paper's method in the first configuration only.
    Fixed,
    /// Khatib's classic potential field.
    Classic,
    /// A navigation stack's grid replanner with the same senses (discs).
    Grid,
    /// The length- or time-optimal reference planner (discs).
    Reference,
    /// The body-aware reference planner (the real bodies on a lattice).
    ReferenceBody,
}

/// `--route` values.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RouteArg {
    /// The paper's local choice among the gaps in view.
    Local,
    /// The shortest route over everything sensed so far.
    Memory,
    /// The real bodies' shortest path over everything sensed so far, replanned.
    Body,
}

/// `--objective` values.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectiveArg {
    /// Shortest path.
    Length,
    /// Quickest path (speeds and transformation time).
    Time,
}

/// `--ga` values.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum GaArg {
    /// Eq. 8-9 with the corrections of docs/paper-notes.md.
    Adaptive,
    /// Eq. 9 exactly as printed.
    Printed,
    /// Fixed rates.
    Simple,
}

impl From<GaArg> for shapeshift::planning::aga::GaMode {
    fn from(g: GaArg) -> Self {
        match g {
            GaArg::Adaptive => Self::Adaptive,
            GaArg::Printed => Self::Printed,
            GaArg::Simple => Self::Simple,
        }
    }
}

/// Runs `plan`: exit 0 when the target is reached and the auditor finds the run clean, 1
/// when not.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let sc = super::map_args::load_any(&a.scenario, &a.map, a.configs.as_deref())?;
    if let Some(n) = a.max_steps {
        // the same bound as a scenario file's planner.max_steps
        let most = shapeshift::planning::params::MAX_STEPS_LIMIT;
        anyhow::ensure!((1..=most).contains(&n), "--max-steps must be 1 to {most}, got {n}");
    }
    super::distinct_outputs(&[("--out", a.out.as_deref()), ("--svg", a.svg.as_deref()), ("--png", a.png.as_deref())])?;
    use shapeshift_bench::bench::PlannerKind;
    let kind = match a.planner {
        PlannerArg::Paper => PlannerKind::Paper,
        PlannerArg::Fixed => PlannerKind::Fixed,
        PlannerArg::Classic => PlannerKind::Classic,
        PlannerArg::Grid => PlannerKind::Grid,
        PlannerArg::Reference => PlannerKind::Reference,
        PlannerArg::ReferenceBody => PlannerKind::ReferenceBody,
    };
    if a.objective.is_some() && !matches!(kind, PlannerKind::Reference | PlannerKind::ReferenceBody) {
        anyhow::bail!("--objective applies to --planner reference and reference-body only");
    }
    let time_limit = super::time_limit(a.time_limit)?;
    if time_limit.is_some()
        && (!matches!(kind, PlannerKind::Paper | PlannerKind::Fixed) || a.perception == PerceptionArg::Sonar)
    {
        anyhow::bail!("--time-limit applies to --planner paper and fixed (oracle perception) only");
    }
    if a.route.is_some()
        && (!matches!(kind, PlannerKind::Paper | PlannerKind::Fixed) || a.perception == PerceptionArg::Sonar)
    {
        anyhow::bail!("--route applies to --planner paper and fixed (oracle perception) only");
    }
    if (a.ga.is_some() || a.no_escape) && !matches!(kind, PlannerKind::Paper | PlannerKind::Fixed) {
        anyhow::bail!("--ga and --no-escape apply to --planner paper and fixed only");
    }
    let opts = shapeshift_bench::bench::PlanOptions {
        seed: a.seed,
        max_steps: a.max_steps,
        escape: a.no_escape.then_some(false),
        ga: a.ga.map(Into::into),
        objective: match a.objective {
            Some(ObjectiveArg::Time) => shapeshift::baselines::reference::Objective::Time,
            _ => shapeshift::baselines::reference::Objective::Length,
        },
        time_limit,
        // the scenario's route unless told (the body route unless it sets one): the
        // benchmark's planners paper and fixed, which this runs, take the local route
        // when given none
        route: Some(a.route.map_or(sc.params.route.mode, |r| match r {
            RouteArg::Local => shapeshift::planning::route::RouteMode::Local,
            RouteArg::Memory => shapeshift::planning::route::RouteMode::Memory,
            RouteArg::Body => shapeshift::planning::route::RouteMode::Body,
        })),
    };
    let sonar = a.perception == PerceptionArg::Sonar;
    if !sonar && (a.noise.is_some() || a.record_sensors || a.sonar.is_some()) {
        anyhow::bail!("--noise, --record-sensors and --sonar apply to --perception sonar only");
    }
    if sonar && kind != PlannerKind::Paper {
        anyhow::bail!("--perception sonar applies to --planner paper only");
    }
    let t0 = std::time::Instant::now();
    let mut sonar_run = None;
    // the body model the run is audited with: the one the planner moved
    let mut model = kind.body_model();
    let mut pic_opts = shapeshift::render::SvgOptions::default();
    let rec = if sonar {
        let mut so = match &a.sonar {
            Some(path) => shapeshift::run::sonar::SonarOptions::from_file(path)?,
            None => shapeshift::run::sonar::SonarOptions::default(),
        };
        match a.noise {
            Some(NoiseArg::Ideal) => so.sensors.noise = shapeshift::sensing::sensors::SensorNoise::ideal(),
            Some(NoiseArg::Realistic) => so.sensors.noise = shapeshift::sensing::sensors::SensorNoise::realistic(),
            None => {}
        }
        so.record_sensors |= a.record_sensors;
        pic_opts.sonar_max_range = Some(so.sensors.sonar.max_range);
        let problems = so.problems_on(&sc);
        anyhow::ensure!(problems.is_empty(), "{}: {}", a.scenario, problems.join("; "));
        let ro = shapeshift::run::oracle::RunOptions {
            seed: a.seed,
            max_steps: a.max_steps,
            escape: a.no_escape.then_some(false),
            ga: a.ga.map(Into::into),
            ..Default::default()
        };
        model = if so.plans_bodies(&sc, &ro) { BodyModel::Rectangle } else { BodyModel::Disc };
        let run = shapeshift::run::sonar::run_sonar_with(&sc, &ro, &so);
        let rec = run.record.clone();
        sonar_run = Some((run, shapeshift::run::sonar::noise_name(&so.sensors.noise)));
        rec
    } else {
        shapeshift_bench::bench::run_planner(kind, &sc, &opts)
    };
    let dt = t0.elapsed();
    let tr: Vec<String> = rec.transformations.iter().map(|t| format!("{}->{}@{}", t.from, t.to, t.step)).collect();
    outln!("scenario       {}", sc.name);
    outln!("planner        {}", rec.planner);
    if !sonar && matches!(kind, PlannerKind::Paper | PlannerKind::Fixed) {
        use shapeshift::planning::route::RouteMode;
        let h = sc.params.route.horizon;
        let route = match opts.route {
            Some(RouteMode::Local) => "local (the paper's: the gaps in view)".to_string(),
            Some(RouteMode::Memory) => "memory (the field along a disc route over what was sensed)".to_string(),
            _ if h > 0.0 => format!("body (the real bodies' path over what was sensed, searched {h} m ahead)"),
            _ => "body (the real bodies' path over what was sensed, searched the whole way)".to_string(),
        };
        outln!("route          {route}");
    }
    outln!("configurations {}", sc.configurations.join(","));
    outln!("outcome        {}", rec.outcome.as_str());
    if let Some(why) = &rec.reason {
        outln!("reason         {why}");
    }
    outln!("path length    {:.3} m", rec.path_length);
    outln!("travel time    {:.1} s", rec.travel_time);
    outln!("steps          {}", rec.steps.len());
    outln!("transforms     {}", if tr.is_empty() { "none".into() } else { tr.join(" ") });
    outln!("escapes        {}", rec.escapes.len());
    outln!("planning time  {:.3} ms", dt.as_secs_f64() * 1e3);
    if let Some((run, noise)) = &sonar_run {
        outln!("perception     sonar, {noise} noise");
        outln!("plans          {}", run.plans);
        outln!("bus            {} frames, load {:.1} %", run.frame_count, 100.0 * run.bus_load);
        outln!("estimate error {:.3} m at worst (at a plan)", run.worst_estimate_error);
    }
    // every output or none: a bad --svg path must not cost the old --out file
    let json = a.out.as_ref().map(|p| (p.clone(), rec.to_json().into_bytes()));
    let pics = super::pictures(&sc, &rec, &pic_opts, a.svg.as_deref(), a.png.as_deref())?;
    let files: Vec<(&std::path::Path, &[u8])> =
        json.iter().chain(pics.iter()).map(|(p, b)| (p.as_path(), b.as_slice())).collect();
    super::write_files_atomic(&files)?;
    // the run audited, as `verify` would, with the body model the planner moved: a path
    // that touches an obstacle is no success. A planner of discs (the reference's lower
    // bound, Khatib's field, the sonar robot by default) is audited as discs, and the real
    // bodies' verdict is printed beside it
    let violations = shapeshift::run::verify::verify_with(&sc, &rec, model);
    let discs = if model == BodyModel::Disc { " as discs" } else { "" };
    match violations.first() {
        None => outln!("auditor        clean{discs}"),
        Some(first) => outln!("auditor        {} violation(s){discs}, first: {first}", violations.len()),
    }
    if model == BodyModel::Disc {
        let bodies = shapeshift::run::verify::verify(&sc, &rec);
        match bodies.first() {
            None => outln!("real bodies    clean"),
            Some(first) => outln!("real bodies    {} violation(s), first: {first}", bodies.len()),
        }
    }
    Ok(if rec.outcome == Outcome::Reached && violations.is_empty() { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
