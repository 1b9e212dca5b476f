//! The `shapeshift` command-line tool: a thin layer over the `shapeshift` library.

/// `println!` for the subcommands' reports: a closed pipe (`shapeshift scenarios | head
/// -1`) is not an error, the rest of the work (writing the record) goes on; any other
/// failure to write is (`?`: the subcommand returns it).
macro_rules! outln {
    ($($arg:tt)*) => { $crate::write_stdout(format_args!("{}\n", format_args!($($arg)*)))? };
}

/// `print!` as [`outln!`] does it.
macro_rules! out {
    ($($arg:tt)*) => { $crate::write_stdout(format_args!($($arg)*))? };
}

mod cmd;
mod interrupt;
mod raster;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Path planning for shape-shifting robots.
#[derive(Parser)]
#[command(name = "shapeshift", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in scenarios, or export one as TOML.
    Scenarios(cmd::scenarios::Args),
    /// Plan a run on a scenario or a map and write its run record.
    Plan(cmd::plan::Args),
    /// Validate a scenario file and list every problem found.
    Check(cmd::check::Args),
    /// Audit a run record against its scenario.
    Verify(cmd::verify::Args),
    /// Compare the adaptive, printed and simple GA on escape problems and test functions.
    GaCompare(cmd::ga_compare::Args),
    /// Benchmark the planners on the paper, trap and random suites, or on a MovingAI
    /// map's queries (--scen).
    Bench(cmd::bench::Args),
    /// Write a map's traced polygons as a scenario file.
    Convert(cmd::convert::Args),
    /// Draw a saved run record as SVG and/or PNG.
    Render(cmd::render::Args),
    /// Write a saved run as one self-contained HTML page that plays it back.
    Replay(cmd::replay::Args),
    /// Regenerate the paper's figures (PNG and SVG) and a table of their runs.
    Figures(cmd::figures::Args),
    /// Print the sonar run's options at their defaults, as TOML for `plan --sonar`.
    SonarOptions(cmd::sonar_options::Args),
}

/// Exit code 2: bad input or usage.
pub const EXIT_BAD_INPUT: u8 = 2;

fn main() -> ExitCode {
    interrupt::install();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { EXIT_BAD_INPUT } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}

/// Writes to standard output; a closed pipe is ignored.
pub fn write_stdout(args: std::fmt::Arguments) -> anyhow::Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_fmt(args) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(anyhow::anyhow!("cannot write to standard output: {e}"))
        }
        _ => Ok(()),
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Scenarios(a) => cmd::scenarios::run(a),
        Command::Plan(a) => cmd::plan::run(a),
        Command::Check(a) => cmd::check::run(a),
        Command::Verify(a) => cmd::verify::run(a),
        Command::GaCompare(a) => cmd::ga_compare::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Convert(a) => cmd::convert::run(a),
        Command::SonarOptions(a) => cmd::sonar_options::run(a),
        Command::Render(a) => cmd::render::run(a),
        Command::Figures(a) => cmd::figures::run(a),
        Command::Replay(a) => cmd::replay::run(a),
    }
}
