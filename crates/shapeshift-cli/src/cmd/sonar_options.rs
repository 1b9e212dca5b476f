//! `shapeshift sonar-options`: print the sonar run's options with their defaults.

use std::process::ExitCode;

/// Arguments of `sonar-options`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs `sonar-options`: every option of a sonar run at its default (the realistic noise),
/// as a TOML file to copy, edit and give to `plan --sonar`.
pub fn run(_: Args) -> anyhow::Result<ExitCode> {
    outln!("# shapeshift sonar options: every field at its default; see SonarOptions for each");
    outln!("# field's meaning. Give the edited file to `shapeshift plan --perception sonar --sonar FILE`;");
    outln!("# fields left out keep their defaults.");
    out!("{}", shapeshift::run::sonar::SonarOptions::default().to_toml());
    Ok(ExitCode::SUCCESS)
}
