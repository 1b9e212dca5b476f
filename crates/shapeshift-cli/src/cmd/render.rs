//! `shapeshift render`: the picture of a saved run record, as SVG and/or PNG.

use std::process::ExitCode;

/// Arguments of `render`.
#[derive(clap::Args)]
pub struct Args {
    /// The scenario (built-in name or file) or the map (with its flags, as given to `plan`)
    /// the run was made on.
    scenario: String,
    /// The run record (JSON).
    record: std::path::PathBuf,
    /// Write the SVG picture here.
    #[arg(long)]
    svg: Option<std::path::PathBuf>,
    /// Write the same picture as PNG here.
    #[arg(long)]
    png: Option<std::path::PathBuf>,
    /// The configurations the run was allowed; default: the ones the record claims.
    #[arg(long)]
    configs: Option<String>,
    /// Width of the picture in pixels (200 to 8000).
    #[arg(long, default_value_t = 900)]
    width: u32,
    /// The map's flags.
    #[command(flatten)]
    map: super::map_args::MapArgs,
}

/// Runs `render`: exit 0 when the pictures are written.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(a.svg.is_some() || a.png.is_some(), "render: give --svg FILE and/or --png FILE");
    anyhow::ensure!((200..=8000).contains(&a.width), "--width must be 200 to 8000, got {}", a.width);
    super::distinct_outputs(&[("--svg", a.svg.as_deref()), ("--png", a.png.as_deref())])?;
    let record = super::load_record(&a.record)?;
    let sc = scenario_for(&a.scenario, &a.map, a.configs.as_deref(), &record, &a.record)?;
    let opts = shapeshift::render::SvgOptions { width_px: f64::from(a.width), ..Default::default() };
    let pics = super::pictures(&sc, &record, &opts, a.svg.as_deref(), a.png.as_deref())?;
    let files: Vec<(&std::path::Path, &[u8])> = pics.iter().map(|(p, b)| (p.as_path(), b.as_slice())).collect();
    super::write_files_atomic(&files)?;
    for (p, b) in &pics {
        outln!("{}: {} bytes", p.display(), b.len());
    }
    Ok(ExitCode::SUCCESS)
}

/// The scenario a record was made on, with the record's configurations unless `configs`
/// names others.
pub fn scenario_for(
    name: &str,
    map: &super::map_args::MapArgs,
    configs: Option<&str>,
    record: &shapeshift::record::RunRecord,
    record_path: &std::path::Path,
) -> anyhow::Result<shapeshift::scenario::Scenario> {
    match configs {
        Some(list) => super::map_args::load_any(name, map, Some(list)),
        None => super::map_args::load_any(name, map, None)?
            .with_configurations(&record.configurations)
            .map_err(|e| anyhow::anyhow!("{}: configurations {:?}: {e}", record_path.display(), record.configurations)),
    }
}
