//! CLI tests of `plan --perception sonar`: they run the real binary.

mod common;

use common::{run, text};

#[test]
fn sonar_plan_writes_an_audited_record_with_sensors_and_rays() {
    let (json, svg) = (common::tmp("sonar-cli", "run.json"), common::tmp("sonar-cli", "run.svg"));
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
    let _ = std::fs::remove_dir_all(json.parent().unwrap());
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
