//! Interruption: on SIGINT or SIGTERM every temporary output file still registered is
//! removed and the process exits with 128 + the signal's number (130, 143), so an
//! interrupted run leaves no `.NAME.tmpPID` file beside its outputs and no old output
//! changed (the renames that replace them come last, and are not interrupted halfway).

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The temporary files written and not yet renamed or removed.
static TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn temps() -> MutexGuard<'static, Vec<PathBuf>> {
    TEMPS.lock().unwrap_or_else(|e| e.into_inner())
}

/// Starts the thread that waits for SIGINT and SIGTERM. Without it (if the handler cannot
/// be installed) the signals keep their default action: the process ends at once.
pub fn install() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else { return };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            // held until the end: no temporary file is created or renamed after this
            let held = temps();
            for t in held.iter() {
                let _ = std::fs::remove_file(t);
            }
            std::process::exit(128 + sig);
        }
    });
}

/// Creates the temporary file `path`, registered for removal on a signal. It is created
/// under the registry's lock, so a signal's cleanup either sees it or stops it being made.
pub fn create_temp(path: &Path) -> std::io::Result<std::fs::File> {
    let mut held = temps();
    let f = std::fs::File::create(path)?;
    held.push(path.to_path_buf());
    Ok(f)
}

/// Renames the temporary file `tmp` to `to` and forgets it.
pub fn rename_temp(tmp: &Path, to: &Path) -> std::io::Result<()> {
    let mut held = temps();
    let r = std::fs::rename(tmp, to);
    if r.is_ok() {
        held.retain(|p| p != tmp);
    }
    r
}

/// Removes the temporary file `tmp` and forgets it.
pub fn remove_temp(tmp: &Path) {
    let mut held = temps();
    let _ = std::fs::remove_file(tmp);
    held.retain(|p| p != tmp);
}

/// Tests of interruption only: `SHAPESHIFT_HOLD_OUTPUTS_MS` makes every write of outputs
/// wait this long between writing its temporary files and renaming them, so a test can
/// signal the process while they exist.
pub fn hold_outputs() {
    if let Some(ms) = std::env::var("SHAPESHIFT_HOLD_OUTPUTS_MS").ok().and_then(|v| v.parse::<u64>().ok()) {
        std::thread::sleep(std::time::Duration::from_millis(ms.min(60_000)));
    }
}
