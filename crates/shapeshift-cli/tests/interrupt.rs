//! An interrupted run (SIGTERM, SIGINT) leaves no temporary file and every earlier output
//! as it was. `SHAPESHIFT_HOLD_OUTPUTS_MS` holds the run between writing its temporary
//! files and renaming them, so the signal comes while they exist, whatever the timing.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

fn temps_in(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            } else if e.file_name().to_string_lossy().contains(".tmp") {
                out.push(e.path().display().to_string());
            }
        }
    }
    out
}

/// Starts the binary with `args`, waits (up to 60 s) for a temporary file in `dir`, sends
/// `signal` and returns the exit code.
fn interrupt(args: &[&str], dir: &Path, signal: &str) -> Option<i32> {
    let mut child = common::bin()
        .args(args)
        .env("SHAPESHIFT_HOLD_OUTPUTS_MS", "30000")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while temps_in(dir).is_empty() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before writing its outputs");
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "no temporary file appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
    let killed = std::process::Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    status.code()
}

#[test]
fn sigterm_while_writing_leaves_no_temporary_file_and_the_old_record() {
    let out = common::tmp("interrupt-plan", "run.json");
    let svg = common::tmp("interrupt-plan", "run.svg");
    std::fs::write(&out, b"the earlier record\n").unwrap();
    let dir = out.parent().unwrap().to_path_buf();
    let code = interrupt(
        &["plan", "paper-fig5", "--out", out.to_str().unwrap(), "--svg", svg.to_str().unwrap()],
        &dir,
        "-TERM",
    );
    assert_eq!(code, Some(143));
    assert_eq!(temps_in(&dir), Vec::<String>::new());
    assert_eq!(std::fs::read(&out).unwrap(), b"the earlier record\n");
    assert!(!svg.exists(), "the picture is written with the record or not at all");
}

#[test]
fn sigint_in_bench_leaves_no_temporary_file_and_the_old_results() {
    let dir = common::tmp("interrupt-bench", "out");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("results.csv");
    std::fs::write(&csv, b"an earlier results.csv\n").unwrap();
    let code = interrupt(
        &[
            "bench",
            "--suite",
            "paper",
            "--seeds",
            "1",
            "--planners",
            "paper",
            "--jobs",
            "1",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ],
        &dir,
        "-INT",
    );
    assert_eq!(code, Some(130));
    assert_eq!(temps_in(&dir), Vec::<String>::new());
    assert_eq!(std::fs::read(&csv).unwrap(), b"an earlier results.csv\n");
}
