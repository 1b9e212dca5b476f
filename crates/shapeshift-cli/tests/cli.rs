//! CLI tests: they run the real binary.

mod common;

use common::{run, text};
use std::path::{Path, PathBuf};
use std::process::Output;

fn tmp(name: &str) -> PathBuf {
    common::tmp("cli", name)
}

/// Plans and audits; returns the record path.
fn plan_and_verify(scenario: &str, extra: &[&str]) -> (Output, PathBuf) {
    let out = tmp(&format!("{}-{}.json", scenario.replace(['/', '.'], "_"), extra.join("_").replace(['/', ','], "")));
    let mut args = vec!["plan", scenario, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = run(&args);
    let mut vargs = vec!["verify", scenario, out.to_str().unwrap()];
    if let Some(i) = extra.iter().position(|a| *a == "--configs") {
        vargs.extend_from_slice(&["--configs", extra[i + 1]]);
    }
    let v = run(&vargs);
    assert_eq!(v.status.code(), Some(0), "verify: {}", text(&v));
    (o, out)
}

#[test]
fn scenarios_lists_and_exports_round_trip() {
    let o = run(&["scenarios"]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for n in ["paper-fig2", "paper-complex", "paper-fig3", "paper-fig4", "paper-fig5"] {
        assert!(s.lines().any(|l| l.starts_with(n)), "{n} missing from {s}");
    }
    let e = run(&["scenarios", "--export", "paper-fig5"]);
    assert!(e.status.success());
    let f = tmp("fig5.toml");
    std::fs::write(&f, &e.stdout).unwrap();
    let c = run(&["check", f.to_str().unwrap()]);
    assert_eq!(c.status.code(), Some(0), "{}", text(&c));
    let exported = String::from_utf8_lossy(&e.stdout);
    assert!(
        exported.contains("[[robot.configuration]]") && exported.contains("configurations = [\"T\", \"d\", \"L\"]")
    );
    // the exported file plans like the built-in
    let (a, _) = plan_and_verify("paper-fig5", &[]);
    let (b, _) = plan_and_verify(f.to_str().unwrap(), &[]);
    let len = |o: &Output| {
        String::from_utf8_lossy(&o.stdout).lines().find(|l| l.starts_with("path length")).unwrap().to_string()
    };
    assert_eq!(len(&a), len(&b));
}

#[test]
fn plan_writes_a_record_and_svg_and_exits_0_when_reached() {
    let svg = tmp("fig4.svg");
    let (o, rec) = plan_and_verify("paper-fig4", &["--svg", svg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    for k in [
        "outcome        reached",
        "route          body (the real bodies' path over what was sensed, searched 6 m ahead)",
        "path length",
        "travel time",
        "transforms     T->d",
        "planning time",
        "auditor        clean",
    ] {
        assert!(s.contains(k), "{k} missing in {s}");
    }
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(rec).unwrap()).unwrap();
    assert_eq!(j["scenario"], "paper-fig4");
    assert_eq!(j["outcome"], "reached");
    assert!(j["steps"][0]["configuration"] == "T" && j["path_length"].as_f64().unwrap() > 30.0);
    let pic = std::fs::read_to_string(svg).unwrap();
    assert!(pic.starts_with("<svg") && pic.contains("<polyline") && pic.trim_end().ends_with("</svg>"));
}

#[test]
fn configs_flag_overrides_the_scenario() {
    let (o, rec) = plan_and_verify("paper-fig2", &["--configs", "T"]);
    assert_eq!(o.status.code(), Some(0));
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(rec).unwrap()).unwrap();
    assert_eq!(j["configurations"], serde_json::json!(["T"]));
    assert_eq!(j["transformations"], serde_json::json!([]));
}

#[test]
fn plan_exits_1_when_not_reached() {
    let (o, rec) = plan_and_verify("paper-fig5", &["--max-steps", "10"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(rec).unwrap()).unwrap();
    assert_eq!(j["outcome"], "timeout");
}

#[test]
fn verify_lists_violations_of_a_tampered_record() {
    let (_, rec) = plan_and_verify("paper-fig2", &[]);
    let mut j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rec).unwrap()).unwrap();
    // move a pose into obstacle 2 and claim a shorter path
    j["steps"][40]["x"] = serde_json::json!(10.0);
    j["steps"][40]["y"] = serde_json::json!(10.0);
    j["path_length"] = serde_json::json!(1.0);
    let bad = tmp("tampered.json");
    std::fs::write(&bad, serde_json::to_string(&j).unwrap()).unwrap();
    let v = run(&["verify", "paper-fig2", bad.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(1));
    let s = text(&v);
    assert!(s.contains("touches obstacle 2"), "{s}");
    assert!(s.contains("path_length"), "{s}");
    assert!(s.contains("longer than 0.5"), "{s}");
}

fn expect_bad(name: &str, toml: &str, want: &[&str]) {
    let f = tmp(name);
    std::fs::write(&f, toml).unwrap();
    for cmd in ["check", "plan"] {
        let o = run(&[cmd, f.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{cmd} {name}: {}", text(&o));
        let s = text(&o);
        assert!(!s.contains("panicked"), "{s}");
        for w in want {
            assert!(s.contains(w), "{cmd} {name}: wanted '{w}' in:\n{s}");
        }
    }
}

const HEAD: &str = "name = \"x\"\nbounds = [0.0, 0.0, 10.0, 10.0]\n";

#[test]
fn unknown_keys_are_errors_on_their_line_at_every_depth() {
    let task = format!("{HEAD}start = [1.0, 1.0]\ngoal = [9.0, 9.0]\n");
    expect_bad("typo.toml", &format!("{task}goal_tolerence = 0.5\n"), &["typo.toml:5: unknown field `goal_tolerence`"]);
    expect_bad(
        "obstacle-key.toml",
        &format!("{task}[[obstacles]]\npoints = [[4.0, 4.0], [5.0, 4.0], [5.0, 5.0]]\ncolour = \"red\"\n"),
        &["obstacle-key.toml:7: unknown field `colour`"],
    );
    expect_bad(
        "config-key.toml",
        &format!("{task}[[robot.configuration]]\nname = \"T\"\nhalf_width = 0.4\nhalf_length = 0.4\nsped = 1.0\nspeed = 1.0\n"),
        &["config-key.toml:9: unknown field `sped`"],
    );
    expect_bad(
        "ga-key.toml",
        &format!("{task}[planner.escape.ga]\ngenerations = 1000000000\n"),
        &["ga-key.toml:6: [planner]: unknown field `generations`"],
    );
    // a name is printed and written into records: no terminal escapes
    expect_bad(
        "escape.toml",
        "name = \"x\\u001b[31mred\"\nbounds = [0.0, 0.0, 10.0, 10.0]\nstart = [1.0, 1.0]\ngoal = [9.0, 9.0]\n",
        &["escape.toml:1: name must not hold control characters"],
    );
    // a table whose parent's header is only implied is fine
    let f = tmp("implied.toml");
    std::fs::write(&f, format!("{task}[planner.escape.ga]\nmax_generations = 10\n")).unwrap();
    let o = run(&["check", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

#[test]
fn bad_scenarios_name_file_line_and_problem_and_exit_2() {
    expect_bad("malformed.toml", "name = \"x\"\nbounds = [0.0, 0.0, 10.0\n", &["malformed.toml:3:"]);
    expect_bad("missing.toml", &format!("{HEAD}start = [1.0, 1.0]\n"), &["missing.toml:", "missing field `goal`"]);
    expect_bad(
        "few.toml",
        &format!("{HEAD}start = [1.0, 1.0]\ngoal = [9.0, 9.0]\n\n[[obstacles]]\npoints = [[4.0, 4.0], [5.0, 5.0]]\n"),
        &["few.toml:7:", "at least 3"],
    );
    expect_bad(
        "bowtie.toml",
        &format!("{HEAD}start = [1.0, 1.0]\ngoal = [9.0, 9.0]\n[[obstacles]]\npoints = [[4.0, 4.0], [6.0, 6.0], [6.0, 4.0], [4.0, 6.0]]\n"),
        &["bowtie.toml:6:", "self-intersecting"],
    );
    expect_bad(
        "nan.toml",
        "name = \"x\"\nbounds = [0.0, 0.0, nan, 10.0]\nstart = [1.0, inf]\ngoal = [9.0, 9.0]\n",
        &["nan.toml:2:", "nan.toml:3:", "finite"],
    );
    expect_bad(
        "inside.toml",
        &format!("{HEAD}start = [5.0, 5.0]\ngoal = [9.0, 9.0]\n[[obstacles]]\npoints = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]\n"),
        &["inside.toml:3:", "inside obstacle 1"],
    );
    expect_bad(
        "outside.toml",
        &format!("{HEAD}start = [1.0, 1.0]\ngoal = [19.0, 9.0]\n"),
        &["outside.toml:4:", "outside the bounds"],
    );
    expect_bad(
        "nearstart.toml",
        &format!("{HEAD}start = [0.3, 5.0]\ngoal = [9.0, 5.0]\n"),
        &["nearstart.toml:3:", "initial configuration T"],
    );
    expect_bad(
        "neargoal.toml",
        &format!("{HEAD}start = [2.0, 5.0]\ngoal = [9.9, 5.0]\n"),
        &["neargoal.toml:4:", "narrowest allowed configuration L"],
    );
    expect_bad(
        "unknown.toml",
        &format!("{HEAD}start = [2.0, 5.0]\ngoal = [8.0, 5.0]\nconfigurations = [\"T\", \"Q\"]\n"),
        &["unknown.toml:5:", "unknown configuration 'Q'"],
    );
    expect_bad(
        "dup.toml",
        &format!("{HEAD}start = [2.0, 5.0]\ngoal = [8.0, 5.0]\nconfigurations = [\"T\", \"T\"]\n"),
        &["dup.toml:5:", "duplicate configuration 'T'"],
    );
    expect_bad(
        "size.toml",
        &format!("{HEAD}start = [2.0, 5.0]\ngoal = [8.0, 5.0]\n[robot]\n[[robot.configuration]]\nname = \"T\"\nhalf_width = 0.0\nhalf_length = 0.4\nspeed = 0.6\n"),
        &["size.toml:8:", "half_width must be a positive"],
    );
    expect_bad(
        "dupname.toml",
        &format!("{HEAD}start = [2.0, 5.0]\ngoal = [8.0, 5.0]\n[robot]\n[[robot.configuration]]\nname = \"T\"\nhalf_width = 0.4\nhalf_length = 0.4\nspeed = 0.6\n[[robot.configuration]]\nname = \"T\"\nhalf_width = 0.3\nhalf_length = 0.4\nspeed = 0.6\n"),
        &["dupname.toml:12:", "duplicate configuration name 'T'"],
    );
    expect_bad(
        "planner.toml",
        &format!("{HEAD}start = [2.0, 5.0]\ngoal = [8.0, 5.0]\n[planner]\nw1 = -1.0\n"),
        &["planner.toml:6: planner.w1"],
    );
    expect_bad("binary.toml", "\u{0}\u{1}garbage", &["binary.toml"]);
}

#[test]
fn bad_usage_exits_2_and_a_failed_write_keeps_the_old_file() {
    assert_eq!(run(&["plan"]).status.code(), Some(2));
    assert_eq!(run(&["plan", "no-such-scenario"]).status.code(), Some(2));
    assert_eq!(run(&["plan", "paper-fig5", "--configs", "T,X"]).status.code(), Some(2));
    assert_eq!(run(&["plan", "paper-fig5", "--configs", "T,T"]).status.code(), Some(2));
    assert_eq!(run(&["plan", "paper-fig5", "--out", "same.x", "--svg", "same.x"]).status.code(), Some(2));
    // as a file's planner.max_steps: a trillion steps would run for days
    let o = run(&["plan", "paper-fig5", "--max-steps", "1000000000000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("--max-steps must be 1 to 10000000"), "{}", text(&o));
    // an endless input is refused after a bound, not read into memory
    let o = run(&["check", "/dev/zero"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("/dev/zero: cannot read: larger than 64 MiB"), "{}", text(&o));
    assert_eq!(run(&["verify", "paper-fig5", "/no/such/run.json"]).status.code(), Some(2));
    let junk = tmp("junk.json");
    std::fs::write(&junk, "{not json").unwrap();
    let o = run(&["verify", "paper-fig5", junk.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("junk.json:1"), "{}", text(&o));
    // a record naming a configuration the robot lacks: the record is at fault, no flag
    let (_, rec) = plan_and_verify("paper-fig2", &[]);
    let mut j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&rec).unwrap()).unwrap();
    j["configurations"] = serde_json::json!(["T", "Q"]);
    let odd = tmp("odd-configs.json");
    std::fs::write(&odd, j.to_string()).unwrap();
    let o = run(&["verify", "paper-fig2", odd.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("odd-configs.json: configurations"), "{}", text(&o));
    assert!(!text(&o).contains("--configs"), "{}", text(&o));
    // an existing output stays whole when the run cannot write beside it
    let dir = tmp("ro");
    std::fs::create_dir_all(&dir).unwrap();
    let keep = dir.join("keep.json");
    std::fs::write(&keep, "old").unwrap();
    let o = run(&["plan", "paper-fig5", "--out", keep.to_str().unwrap(), "--svg", "/no/such/dir/x.svg"]);
    assert_eq!(o.status.code(), Some(2));
    // both outputs or neither: the record is not written when the picture cannot be
    assert_eq!(std::fs::read_to_string(&keep).unwrap(), "old");
    assert!(!Path::new("/no/such/dir/x.svg").exists());
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 1, "no temporary file left: {left:?}");
    // a directory is refused
    let o = run(&["plan", "paper-fig5", "--out", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("a directory"), "{}", text(&o));
}

#[cfg(unix)]
#[test]
fn an_output_through_a_link_writes_the_file_it_names_and_keeps_the_link() {
    let dir = tmp("link");
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("target.json");
    std::fs::write(&target, "old").unwrap();
    let link = dir.join("link.json");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = run(&["plan", "paper-fig2", "--out", link.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link stays a link");
    let v = run(&["verify", "paper-fig2", target.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(0), "the record went to the link's target: {}", text(&v));
}

#[test]
fn a_closed_output_pipe_is_no_panic_and_the_record_is_still_written() {
    // as `shapeshift ... | head -1`: the reader is gone before the first line
    let closed = || {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        std::process::Stdio::from(writer)
    };
    let o = common::bin().arg("scenarios").stdout(closed()).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(o.stderr.is_empty(), "{}", text(&o));
    let out = tmp("closed-pipe.json");
    let o =
        common::bin().args(["plan", "paper-fig2", "--out", out.to_str().unwrap()]).stdout(closed()).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(o.stderr.is_empty(), "{}", text(&o));
    let v = run(&["verify", "paper-fig2", out.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(0), "verify: {}", text(&v));
}
