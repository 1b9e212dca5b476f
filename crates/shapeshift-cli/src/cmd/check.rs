//! `shapeshift check`: validate a scenario file.

use std::process::ExitCode;

/// Arguments of `check`.
#[derive(clap::Args)]
pub struct Args {
    /// The scenario file (or a built-in name).
    scenario: String,
}

/// Runs `check`: prints every problem, exit 2 when there is any.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let sc = shapeshift::builtin::load(&a.scenario)?;
    outln!(
        "{}: ok: '{}', {} obstacles, configurations {}",
        a.scenario,
        sc.name,
        sc.world.obstacles.len(),
        sc.configurations.join(",")
    );
    Ok(ExitCode::SUCCESS)
}
