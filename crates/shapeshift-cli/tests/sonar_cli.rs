//! CLI tests of `plan --perception sonar`: they run the real binary.

use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shapeshift")).args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn sonar_plan_writes_an_audited_record_with_sensors_and_rays() {
    let d = std::env::temp_dir().join(format!("shapeshift-sonar-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let (json, svg) = (d.join("run.json"), d.join("run.svg"));
    let o = run(&[
        "plan",
        "two-gaps",
        "--perception",
        "sonar",
        "--noise",
        "realistic",
        "--record-sensors",
        "--seed",
        "3",
        "--out",
        json.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("perception     sonar, realistic noise"), "{}", text(&o));
    let v = run(&["verify", "two-gaps", json.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(0), "{}", text(&v));
    let rec = std::fs::read_to_string(&json).unwrap();
    assert!(rec.contains("\"perception\": \"sonar\"") && rec.contains("\"sensing\""));
    let pic = std::fs::read_to_string(&svg).unwrap();
    assert!(pic.contains("stroke=\"#2a9d8f\""), "the SVG draws sonar rays");
    // without --record-sensors: no sensing, no rays
    let o = run(&["plan", "two-gaps", "--perception", "sonar", "--noise", "ideal", "--out", json.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(!std::fs::read_to_string(&json).unwrap().contains("\"sensing\""));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sonar_flags_are_checked() {
    let o = run(&["plan", "two-gaps", "--noise", "ideal"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--perception sonar"), "{}", text(&o));
    let o = run(&["plan", "two-gaps", "--perception", "sonar", "--planner", "classic"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = run(&["plan", "two-gaps", "--perception", "radar"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}
