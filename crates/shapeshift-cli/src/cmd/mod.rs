//! One module per subcommand.

pub mod bench;
pub mod check;
pub mod convert;
pub mod ga_compare;
pub mod map_args;
pub mod plan;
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
/// never leaves a half-written file or destroys an old one.
pub fn write_files_atomic(files: &[(&Path, &[u8])]) -> anyhow::Result<()> {
    let mut staged: Vec<(Staged, &[u8])> = Vec::new();
    let cleanup = |staged: &[(Staged, &[u8])]| {
        for (s, _) in staged {
            if let Staged::Rename { tmp, .. } = s {
                let _ = std::fs::remove_file(tmp);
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
    for (s, _) in &staged {
        if let Staged::Rename { tmp, to } = s {
            if let Err(e) = std::fs::rename(tmp, to) {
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
    if let Err(e) = std::fs::write(&tmp, contents) {
        let _ = std::fs::remove_file(&tmp);
        anyhow::bail!("{}: cannot write: {e}", path.display());
    }
    Ok(Staged::Rename { tmp, to: target })
}

/// Loads a built-in scenario or a scenario file, with `--configs` applied.
pub fn load_scenario(name: &str, configs: Option<&str>) -> anyhow::Result<shapeshift::scenario::Scenario> {
    let sc = shapeshift::builtin::load(name)?;
    match configs {
        Some(list) => {
            let names: Vec<String> = list.split(',').map(|s| s.trim().to_string()).collect();
            sc.with_configurations(&names).map_err(|e| anyhow::anyhow!("--configs {list}: {e}"))
        }
        None => Ok(sc),
    }
}
