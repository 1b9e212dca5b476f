//! One module per subcommand.

pub mod bench;
pub mod check;
pub mod convert;
pub mod figures;
pub mod ga_compare;
pub mod map_args;
pub mod plan;
pub mod render;
pub mod replay;
pub mod scenarios;
pub mod sonar_options;
pub mod verify;

use std::path::Path;

/// Writes `contents` to `path` atomically (see [`write_files_atomic`]).
pub fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    write_files_atomic(&[(path, contents)])
}

/// Where one output goes: a regular file (or none yet) is written to a temporary file
/// beside it and renamed over it; a device or pipe (`/dev/stdout`, a FIFO) is written to
/// directly, since renaming over it would replace the node itself.
enum Staged {
    Rename { tmp: std::path::PathBuf, to: std::path::PathBuf },
    Direct(std::path::PathBuf),
}

/// Writes each `(path, contents)`: first every regular file to a temporary file beside it
/// (a symbolic link is followed, its target is written), then devices and pipes, then the
/// renames. A failure before the renames leaves every old file as it was, so a failed run
/// never leaves a half-written file or destroys an old one; nor does SIGINT or SIGTERM
/// (see [`crate::interrupt`]): the temporary files are removed.
pub fn write_files_atomic(files: &[(&Path, &[u8])]) -> anyhow::Result<()> {
    let mut staged: Vec<(Staged, &[u8])> = Vec::new();
    let cleanup = |staged: &[(Staged, &[u8])]| {
        for (s, _) in staged {
            if let Staged::Rename { tmp, .. } = s {
                crate::interrupt::remove_temp(tmp);
            }
        }
    };
    for &(path, contents) in files {
        match stage(path, contents) {
            Ok(s) => staged.push((s, contents)),
            Err(e) => {
                cleanup(&staged);
                return Err(e);
            }
        }
    }
    for (s, contents) in &staged {
        if let Staged::Direct(p) = s {
            if let Err(e) = std::fs::write(p, contents) {
                cleanup(&staged);
                anyhow::bail!("{}: cannot write: {e}", p.display());
            }
        }
    }
    crate::interrupt::hold_outputs();
    for (s, _) in &staged {
        if let Staged::Rename { tmp, to } = s {
            if let Err(e) = crate::interrupt::rename_temp(tmp, to) {
                cleanup(&staged);
                anyhow::bail!("{}: cannot write: {e}", to.display());
            }
        }
    }
    Ok(())
}

fn stage(path: &Path, contents: &[u8]) -> anyhow::Result<Staged> {
    use anyhow::Context;
    let mut target = path.to_path_buf();
    // what the path leads to, through any links
    if let Ok(m) = std::fs::metadata(path) {
        if m.is_dir() {
            anyhow::bail!("{}: cannot write: a directory", path.display());
        }
        if !m.is_file() {
            return Ok(Staged::Direct(target));
        }
    }
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        target = std::fs::canonicalize(path)
            .with_context(|| format!("{}: cannot write: a link to nothing", path.display()))?;
    }
    let dir = target.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = target.file_name().with_context(|| format!("{}: not a file name", path.display()))?;
    let tmp = dir.join(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
    let written = crate::interrupt::create_temp(&tmp).and_then(|mut f| {
        use std::io::Write;
        f.write_all(contents)?;
        f.flush()
    });
    if let Err(e) = written {
        crate::interrupt::remove_temp(&tmp);
        anyhow::bail!("{}: cannot write: {e}", path.display());
    }
    Ok(Staged::Rename { tmp, to: target })
}

/// The largest `--time-limit`, seconds (ten days).
pub const MAX_TIME_LIMIT: f64 = 864_000.0;

/// `--time-limit SECONDS` as a duration: positive, finite, at most [`MAX_TIME_LIMIT`].
pub fn time_limit(seconds: Option<f64>) -> anyhow::Result<Option<std::time::Duration>> {
    let Some(s) = seconds else { return Ok(None) };
    anyhow::ensure!(
        s.is_finite() && s > 0.0 && s <= MAX_TIME_LIMIT,
        "--time-limit must be more than 0 and at most {MAX_TIME_LIMIT} seconds, got {s}"
    );
    Ok(Some(std::time::Duration::from_secs_f64(s)))
}

/// Loads a built-in scenario or a scenario file, with `--configs` applied.
pub fn load_scenario(name: &str, configs: Option<&str>) -> anyhow::Result<shapeshift::scenario::Scenario> {
    let sc = shapeshift::scenario::builtin::load(name)?;
    match configs {
        Some(list) => {
            let names: Vec<String> = list.split(',').map(|s| s.trim().to_string()).collect();
            sc.with_configurations(&names).map_err(|e| anyhow::anyhow!("--configs {list}: {e}"))
        }
        None => Ok(sc),
    }
}

/// Reads a run record (JSON); a bad file is an error naming it (and the line).
pub fn load_record(path: &Path) -> anyhow::Result<shapeshift::record::RunRecord> {
    use anyhow::Context;
    // a record of ten million steps is about 1.3 GiB
    let bytes = shapeshift::validate::read_at_most(path, 2 << 30)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let text = String::from_utf8(bytes).map_err(|e| anyhow::anyhow!("{}: not UTF-8 text: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| anyhow::anyhow!("{}:{}: not a run record: {e}", path.display(), e.line()))
}

/// The picture outputs of a run: the SVG text to `svg` and the same drawing as PNG to
/// `png`, each when asked for, as `(path, bytes)` for [`write_files_atomic`].
pub fn pictures(
    sc: &shapeshift::scenario::Scenario,
    rec: &shapeshift::record::RunRecord,
    opts: &shapeshift::render::SvgOptions,
    svg: Option<&Path>,
    png: Option<&Path>,
) -> anyhow::Result<Vec<(std::path::PathBuf, Vec<u8>)>> {
    let mut out = Vec::new();
    if svg.is_none() && png.is_none() {
        return Ok(out);
    }
    let text = shapeshift::render::svg(sc, Some(rec), &sc.params, opts);
    if let Some(p) = png {
        out.push((p.to_path_buf(), crate::raster::png(&text)?));
    }
    if let Some(p) = svg {
        out.push((p.to_path_buf(), text.into_bytes()));
    }
    Ok(out)
}

/// Fails when two outputs name the same file.
pub fn distinct_outputs(named: &[(&str, Option<&Path>)]) -> anyhow::Result<()> {
    for (i, (a, pa)) in named.iter().enumerate() {
        for (b, pb) in &named[i + 1..] {
            if let (Some(pa), Some(pb)) = (pa, pb) {
                anyhow::ensure!(pa != pb, "{a} and {b} both name {}", pa.display());
            }
        }
    }
    Ok(())
}
