//! `shapeshift check`: validate a scenario file.

use std::process::ExitCode;

/// Arguments of `check`.
#[derive(clap::Args)]
pub struct Args {
    /// The scenario file (or a built-in name), or a map with its flags.
    scenario: String,
    /// The map's flags.
    #[command(flatten)]
    map: super::map_args::MapArgs,
}

/// Runs `check`: prints every problem, exit 2 when there is any.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let path = std::path::Path::new(&a.scenario);
    let has_task = a.map.start.is_some() || a.map.goal.is_some() || a.map.scen.is_some() || a.map.query.is_some();
    if shapeshift::world::maps::is_map_path(path).is_some() && !has_task {
        // the map alone: read and traced
        let m = super::map_args::load_map(path, &a.map)?;
        let g = &m.grid;
        outln!(
            "{}: ok: map '{}', {} x {} cells of {} m, {} obstacle cells, {} polygons",
            a.scenario,
            m.name,
            g.width,
            g.height,
            g.cell,
            g.occupied_count(),
            m.world.obstacles.len()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let sc = super::map_args::load_any(&a.scenario, &a.map, None)?;
    outln!(
        "{}: ok: '{}', {} obstacles, configurations {}",
        a.scenario,
        sc.name,
        sc.world.obstacles.len(),
        sc.configurations.join(",")
    );
    Ok(ExitCode::SUCCESS)
}
