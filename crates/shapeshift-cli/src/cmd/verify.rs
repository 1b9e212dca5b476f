//! `shapeshift verify`: audit a run record against its scenario.

use shapeshift::run::verify::BodyModel;
use std::process::ExitCode;

/// Arguments of `verify`.
#[derive(clap::Args)]
pub struct Args {
    /// The scenario (built-in name or file) or the map (with its flags, as given to `plan`)
    /// the run was made on.
    scenario: String,
    /// The run record (JSON).
    record: std::path::PathBuf,
    /// The configurations the run was allowed (as given to `plan --configs`); default: the
    /// ones the record claims.
    #[arg(long)]
    configs: Option<String>,
    /// Check each configuration as a disc of its half-width (the paper's model) instead of
    /// its oriented rectangle.
    #[arg(long)]
    disc: bool,
    /// The map's flags.
    #[command(flatten)]
    map: super::map_args::MapArgs,
}

/// Runs `verify`: exit 0 when clean, 1 with every violation listed.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let record = super::load_record(&a.record)?;
    let sc = match &a.configs {
        Some(list) => super::map_args::load_any(&a.scenario, &a.map, Some(list))?,
        // the record's own list: a bad one is the record's fault, not a flag's
        None => super::map_args::load_any(&a.scenario, &a.map, None)?
            .with_configurations(&record.configurations)
            .map_err(|e| anyhow::anyhow!("{}: configurations {:?}: {e}", a.record.display(), record.configurations))?,
    };
    let body = if a.disc { BodyModel::Disc } else { BodyModel::Rectangle };
    let v = shapeshift::run::verify::verify_with(&sc, &record, body);
    if v.is_empty() {
        outln!(
            "{}: clean: {} steps, {} m, outcome {}",
            a.record.display(),
            record.steps.len(),
            (record.path_length * 1000.0).round() / 1000.0,
            record.outcome.as_str()
        );
        Ok(ExitCode::SUCCESS)
    } else {
        for x in &v {
            outln!("{}: {x}", a.record.display());
        }
        outln!("{}: {} violation(s)", a.record.display(), v.len());
        Ok(ExitCode::from(1))
    }
}
