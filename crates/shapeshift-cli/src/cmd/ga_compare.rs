//! `shapeshift ga-compare`: adaptive vs printed vs simple GA.

use std::process::ExitCode;

/// Arguments of `ga-compare`.
#[derive(clap::Args)]
pub struct Args {
    /// Runs per problem and GA mode.
    #[arg(long, default_value_t = 20)]
    runs: usize,
    /// Seed of the first run (run r uses seed + r).
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// Runs `ga-compare` and prints the table.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    if a.runs == 0 || a.runs > 10_000 {
        anyhow::bail!("--runs must be 1 to 10000");
    }
    let rows = shapeshift_bench::gacompare::ga_compare(a.runs, a.seed);
    out!("{}", shapeshift_bench::gacompare::table(&rows));
    Ok(ExitCode::SUCCESS)
}
