//! `shapeshift replay`: a saved run as one self-contained HTML page that plays it back
//! (inline script and style, the run embedded as JSON, no reference to anything outside
//! the file).

use serde_json::{json, Value};
use std::process::ExitCode;

/// Arguments of `replay`.
#[derive(clap::Args)]
pub struct Args {
    /// The run record (JSON).
    record: std::path::PathBuf,
    /// The scenario (built-in name or file; a map with its flags); default: the record's
    /// `scenario` when it is a built-in.
    #[arg(long)]
    scenario: Option<String>,
    /// Write the page here.
    #[arg(long)]
    html: std::path::PathBuf,
    /// The configurations the run was allowed; default: the ones the record claims.
    #[arg(long)]
    configs: Option<String>,
    /// The map's flags.
    #[command(flatten)]
    map: super::map_args::MapArgs,
}

/// Runs `replay`: exit 0 when the page is written.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let record = super::load_record(&a.record)?;
    let name = match &a.scenario {
        Some(s) => s.clone(),
        None if shapeshift::scenario::builtin::get(&record.scenario).is_some() => record.scenario.clone(),
        None => anyhow::bail!(
            "{}: scenario {:?} is not a built-in: give --scenario NAME|FILE",
            a.record.display(),
            record.scenario
        ),
    };
    let sc = super::render::scenario_for(&name, &a.map, a.configs.as_deref(), &record, &a.record)?;
    let page = html(&sc, &record);
    super::write_atomic(&a.html, page.as_bytes())?;
    outln!("{}: {} steps, {} bytes", a.html.display(), record.steps.len(), page.len());
    Ok(ExitCode::SUCCESS)
}

/// A number rounded to millimetres (or milliradians, milliseconds): a smaller page.
fn r3(v: f64) -> Value {
    json!((v * 1000.0).round() / 1000.0)
}

/// The run's data as the page reads it.
pub fn data(sc: &shapeshift::scenario::Scenario, rec: &shapeshift::record::RunRecord) -> Value {
    let b = sc.world.bounds;
    let cfgs = &sc.robot.configurations;
    let index = |n: &str| cfgs.iter().position(|c| c.name == n).map_or(-1, |i| i as i64);
    let st = &rec.steps;
    let sonar = rec.sensing.as_ref().map(|sens| {
        // rays of step i: rays[start[i]..start[i+1]], each [x, y, heading, range or -1]
        let mut start = vec![0usize];
        let mut rays = Vec::new();
        for i in 0..st.len() {
            if let Some(s) = sens.steps.get(i) {
                for r in &s.sonar {
                    rays.push(json!([r3(r.x), r3(r.y), r3(r.heading), r.range.map_or(json!(-1), r3)]));
                }
            }
            start.push(rays.len());
        }
        json!({ "no_echo": shapeshift::render::NO_ECHO_RAY_M, "start": start, "rays": rays, "noise": sens.noise })
    });
    json!({
        "scenario": rec.scenario,
        "planner": rec.planner,
        "outcome": rec.outcome.as_str(),
        "path_length": rec.path_length,
        "travel_time": rec.travel_time,
        "bounds": [b.min.x, b.min.y, b.max.x, b.max.y],
        "obstacles": sc.world.obstacles.iter()
            .map(|o| o.points.iter().flat_map(|p| [r3(p.x), r3(p.y)]).collect::<Vec<_>>())
            .collect::<Vec<_>>(),
        "start": [sc.start.x, sc.start.y],
        "goal": [sc.goal.x, sc.goal.y],
        "configs": cfgs.iter().map(|c| json!({
            "name": c.name, "hw": c.half_width, "hl": c.half_length, "speed": c.speed,
            "colour": shapeshift::render::colour_of(&c.name),
        })).collect::<Vec<_>>(),
        "field": { "length": sc.params.field_length, "width": sc.params.field_width, "rear": sc.params.field_rear },
        "steps": {
            "t": st.iter().map(|s| r3(s.t)).collect::<Vec<_>>(),
            "x": st.iter().map(|s| r3(s.x)).collect::<Vec<_>>(),
            "y": st.iter().map(|s| r3(s.y)).collect::<Vec<_>>(),
            "h": st.iter().map(|s| r3(s.heading)).collect::<Vec<_>>(),
            "c": st.iter().map(|s| index(&s.configuration)).collect::<Vec<_>>(),
        },
        "transformations": rec.transformations.iter()
            .map(|t| json!({ "step": t.step, "from": t.from, "to": t.to })).collect::<Vec<_>>(),
        "escapes": rec.escapes.iter()
            .map(|e| json!({ "step": e.step, "reason": e.reason, "via": e.via_points })).collect::<Vec<_>>(),
        "sonar": sonar,
    })
}

/// The page: the template with the data in it. Every `<` in the data is written `\u003c`,
/// so no string in it can close the script.
pub fn html(sc: &shapeshift::scenario::Scenario, rec: &shapeshift::record::RunRecord) -> String {
    let data = data(sc, rec).to_string().replace('<', "\\u003c");
    let title = rec.scenario.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    let (head, tail) = include_str!("../replay.html").split_once("__DATA__").expect("the template has a data slot");
    format!("{}{data}{tail}", head.replacen("__TITLE__", &title, 1))
}
