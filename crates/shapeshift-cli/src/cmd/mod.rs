//! One module per subcommand.

pub mod bench;
pub mod check;
pub mod ga_compare;
pub mod plan;
pub mod scenarios;
pub mod sonar_options;
pub mod verify;

use std::path::Path;

/// Writes `contents` to `path` atomically: a temporary file beside it, then a rename, so a
/// failed run never leaves a half-written file or destroys the old one.
pub fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    use anyhow::Context;
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().with_context(|| format!("{}: not a file name", path.display()))?;
    let tmp = dir.join(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
    std::fs::write(&tmp, contents).with_context(|| format!("{}: cannot write", path.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        anyhow::anyhow!("{}: cannot write: {e}", path.display())
    })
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
