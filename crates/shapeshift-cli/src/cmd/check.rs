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
