//! CLI tests of `plan --perception sonar`: they run the real binary.

mod common;

use common::{run, text};
use std::path::Path;
use std::process::Output;

/// `plan two-gaps` in sonar mode with the options file `options`, the record into `out`.
fn plan_with_options(options: &Path, out: &Path) -> Output {
    run(&[
        "plan",
        "two-gaps",
        "--perception",
        "sonar",
        "--sonar",
        options.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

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
    // the sonar robot plans as the paper's discs (`SonarOptions::bodies` off): clean as
    // discs; plan prints the real bodies' verdict beside it
    assert!(text(&o).contains("auditor        clean as discs"), "{}", text(&o));
    assert!(text(&o).contains("real bodies    "), "{}", text(&o));
    let v = run(&["verify", "--disc", "two-gaps", json.to_str().unwrap()]);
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

/// `--sonar FILE`: a file that spells out the ideal noise plans the same record, byte for
/// byte, as `--noise ideal`; bad files exit 2 naming the file, the line and the problem,
/// and leave the old output in place.
#[test]
fn sonar_options_come_from_a_file_and_bad_ones_exit_2() {
    let dir = common::tmp("sonar-cli-options", "x");
    let dir = dir.parent().unwrap();
    let file = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let ideal = file(
        "ideal.toml",
        "# every noise level zero\n[sensors.noise]\nsonar_sigma_rel = 0.0\nsonar_sigma_abs = 0.0\n\
         sonar_dropout = 0.0\ncompass_sigma_deg = 0.0\ngps_sigma = 0.0\ninclinometer_sigma_deg = 0.0\n\
         odometry_scale_sigma = 0.0\nodometry_sigma_rel = 0.0\n",
    );
    let (a, b) = (dir.join("a.json"), dir.join("b.json"));
    let with = |f: &Path| plan_with_options(f, &b);
    let o = run(&["plan", "two-gaps", "--perception", "sonar", "--noise", "ideal", "--out", a.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = with(&ideal);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("perception     sonar, ideal noise"), "{}", text(&o));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // and the file's values change the run: a larger margin
    let wide = file("wide.toml", "safety_margin = 0.2\n[sensors.noise]\ngps_sigma = 0.5\n");
    let o = with(&wide);
    assert!(text(&o).contains("perception     sonar, custom noise"), "{}", text(&o));
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", text(&o));
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let before = std::fs::read(&b).unwrap();
    for (name, body, want) in [
        ("typo.toml", "[memory]\ncell = 0.07\ncel = 3\n", "typo.toml:3: unknown field `cel`"),
        ("type.toml", "tick = \"fast\"\n", "type.toml:1: invalid type: string \"fast\""),
        ("time.toml", "max_time = -5.0\n", "time.toml:1: max_time must be in (0, 36000] s, got -5"),
        ("tick.toml", "tick = 0.000001\n", "tick.toml:1: tick must be in [0.001, 0.5] s, got 0.000001"),
        ("bus.toml", "[bus]\nbitrate = 10.0\n", "bus.toml:2: bus.bitrate must be in [20000, 1000000] bit/s, got 10"),
        (
            "range.toml",
            "[sensors.noise]\nsonar_dropout = 1.5\n",
            "range.toml:2: sensors.noise.sonar_dropout must be in [0, 1], got 1.5",
        ),
        // each of these panicked, hung or planned into walls before it was bounded
        ("margin.toml", "safety_margin = 10.0\n", "margin.toml:1: safety_margin must be at most 1 m, got 10"),
        (
            "rate.toml",
            "[sensors]\ncompass_rate = 1e9\n",
            "rate.toml:2: sensors.compass_rate must be at most 1000 per second",
        ),
        (
            "odo.toml",
            "[sensors.noise]\nodometry_sigma_rel = 1e9\n",
            "odo.toml:2: sensors.noise.odometry_sigma_rel must be at most 1, got 1000000000",
        ),
        ("field.toml", "field = nan\n", "field.toml:1: field must be in [2, 100] m, got NaN"),
        ("cell.toml", "[memory]\ncell = 100.0\n", "cell.toml:2: memory.cell must be in [0.02, 0.25] m, got 100"),
    ] {
        let f = file(name, body);
        let o = with(&f);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", text(&o));
        assert!(text(&o).contains(want), "{name}: {}", text(&o));
        assert_eq!(std::fs::read(&b).unwrap(), before, "{name}: the old record is kept");
    }
    let o = run(&["plan", "two-gaps", "--perception", "sonar", "--sonar", dir.join("none.toml").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("none.toml: cannot read"), "{}", text(&o));
    let o = run(&["plan", "two-gaps", "--sonar", ideal.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    // an arena whose memory grid would need gigabytes is refused before anything is allocated
    let huge = file(
        "huge.toml",
        "name = \"huge\"\nbounds = [0.0, 0.0, 3000.0, 3000.0]\nstart = [10.0, 10.0]\ngoal = [30.0, 10.0]\n",
    );
    let o = run(&["plan", huge.to_str().unwrap(), "--perception", "sonar"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("huge.toml: the arena (3000 m x 3000 m) is too large for the sonar memory"),
        "{}",
        text(&o)
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// `sonar-options` prints every option at its default, and that file, given back to
/// `plan --sonar`, plans the same bytes as no file at all.
#[test]
fn sonar_options_prints_the_defaults_as_a_file_plan_reads_back() {
    let o = run(&["sonar-options"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let defaults = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(defaults.contains("[sensors.noise]") && defaults.contains("recall_lifetime = 3600.0"), "{defaults}");
    let f = common::tmp("sonar-cli-defaults", "defaults.toml");
    std::fs::write(&f, &defaults).unwrap();
    let (a, b) = (f.with_file_name("a.json"), f.with_file_name("b.json"));
    let o = run(&["plan", "two-gaps", "--perception", "sonar", "--out", a.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = plan_with_options(&f, &b);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let _ = std::fs::remove_dir_all(f.parent().unwrap());
}
