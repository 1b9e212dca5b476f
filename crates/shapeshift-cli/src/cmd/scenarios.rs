//! `shapeshift scenarios`: list the built-ins or export one.

use std::process::ExitCode;

/// Arguments of `scenarios`.
#[derive(clap::Args)]
pub struct Args {
    /// Print this scenario as a TOML file (including its robot) instead of the list.
    #[arg(long, value_name = "NAME")]
    export: Option<String>,
}

/// Runs `scenarios`.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    if let Some(name) = a.export {
        let sc = shapeshift::scenario::builtin::get(&name)
            .ok_or_else(|| anyhow::anyhow!("no built-in scenario named '{name}' (see `shapeshift scenarios`)"))?;
        out!("{}", sc.to_toml());
        return Ok(ExitCode::SUCCESS);
    }
    for n in shapeshift::scenario::builtin::names() {
        let sc = shapeshift::scenario::builtin::get(n).expect("listed");
        outln!("{n:<18} [{}] {}", sc.configurations.join(","), sc.description);
    }
    Ok(ExitCode::SUCCESS)
}
