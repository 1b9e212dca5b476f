//! `plan --planner ...` and `bench`: they run the real binary.

mod common;

use common::{run, text};
use std::path::{Path, PathBuf};
use std::process::Output;

fn tmp(name: &str) -> PathBuf {
    common::tmp("bench", name)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Plans with `args` into `out`, audits the record with `verify`, returns plan's output.
fn plan_verified(scenario: &str, out: &Path, args: &[&str]) -> Output {
    let mut a = vec!["plan", scenario, "--out", out.to_str().unwrap()];
    a.extend_from_slice(args);
    let o = run(&a);
    let v = run(&["verify", scenario, out.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(0), "verify after plan {args:?}: {}", text(&v));
    o
}

#[test]
fn every_planner_gives_a_record_that_passes_verify() {
    for (planner, extra) in [
        ("paper", &[][..]),
        ("paper", &["--route", "body"][..]),
        ("fixed", &[][..]),
        ("classic", &[][..]),
        ("grid", &[][..]),
        ("reference", &[][..]),
        ("reference", &["--objective", "time"][..]),
        ("reference", &["--objective", "length"][..]),
        ("reference-body", &[][..]),
    ] {
        let out = tmp(&format!("fig5-{planner}-{}.json", extra.len()));
        let mut args = vec!["--planner", planner];
        args.extend_from_slice(extra);
        let o = plan_verified("paper-fig5", &out, &args);
        let j = json(&out);
        assert_eq!(j["planner"], planner);
        assert_eq!(j["configurations"], serde_json::json!(["T", "d", "L"]));
        let reached = j["outcome"] == "reached";
        assert_eq!(o.status.code(), Some(if reached { 0 } else { 1 }), "{planner}: {}", text(&o));
        if planner.starts_with("reference") {
            assert!(reached, "{}", text(&o));
            assert!(text(&o).contains("planner        reference"));
        }
        if planner == "fixed" || planner == "classic" {
            assert_eq!(j["transformations"], serde_json::json!([]), "{planner} never switches");
        }
    }
    // the reference is no longer than the paper's method, and Time is no slower than Length
    // (whose record counts no time for its transformations: 2 s each under Time)
    let len = |p: &str| json(&tmp(p))["path_length"].as_f64().unwrap();
    let time = |p: &str| json(&tmp(p))["travel_time"].as_f64().unwrap();
    let changes = |p: &str| json(&tmp(p))["transformations"].as_array().unwrap().len() as f64;
    assert!(len("fig5-reference-0.json") <= len("fig5-paper-0.json"));
    assert!(len("fig5-reference-0.json") <= len("fig5-paper-2.json"));
    assert!(len("fig5-reference-0.json") <= len("fig5-reference-2.json") + 1e-9);
    assert!(
        time("fig5-reference-2.json") <= time("fig5-reference-0.json") + 2.0 * changes("fig5-reference-0.json") + 1e-9
    );
}

#[test]
fn reference_says_unreachable_quickly_and_exits_1() {
    // a wall with a 0.3 m slit: even L (half-width 0.18 m) cannot pass
    let f = tmp("slit.toml");
    std::fs::write(
        &f,
        "name = \"slit\"\nbounds = [0.0, 0.0, 20.0, 10.0]\nstart = [2.0, 5.0]\ngoal = [18.0, 5.0]\n\
         [[obstacles]]\npoints = [[9.0, 0.0], [10.0, 0.0], [10.0, 4.85], [9.0, 4.85]]\n\
         [[obstacles]]\npoints = [[9.0, 5.15], [10.0, 5.15], [10.0, 10.0], [9.0, 10.0]]\n",
    )
    .unwrap();
    let out = tmp("slit.json");
    let f = f.to_str().unwrap();
    for objective in ["length", "time"] {
        let t0 = std::time::Instant::now();
        let o = plan_verified(f, &out, &["--planner", "reference", "--objective", objective]);
        let dt = t0.elapsed();
        assert_eq!(o.status.code(), Some(1), "{}", text(&o));
        assert!(text(&o).contains("outcome        unreachable"), "{}", text(&o));
        assert!(dt.as_secs_f64() < 2.0, "took {dt:?}");
        let j = json(&out);
        assert_eq!(j["outcome"], "unreachable");
        assert_eq!(j["steps"].as_array().unwrap().len(), 1);
    }
    // T alone cannot take paper-fig2's narrow gaps but goes round: reachable
    let out2 = tmp("fig2-T.json");
    let o = plan_verified("paper-fig2", &out2, &["--planner", "reference", "--configs", "T"]);
    assert_eq!(o.status.code(), Some(0));
}

#[test]
fn bad_planner_options_exit_2() {
    for args in [
        &["plan", "paper-fig5", "--planner", "nope"][..],
        &["plan", "paper-fig5", "--objective", "time"][..],
        &["plan", "paper-fig5", "--planner", "classic", "--no-escape"][..],
        &["bench", "--suite", "nope"][..],
        &["bench", "--planners", "paper,nope"][..],
        &["bench", "--seeds", "0"][..],
        &["bench", "--jobs", "0"][..],
        &["bench", "--suite", "paper", "--configs", "T,Q"][..],
    ] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(!text(&o).contains("panicked"));
    }
}

/// Everything but the last column (the planning time).
fn without_time(csv: &str) -> String {
    csv.lines().map(|l| l.rsplit_once(',').unwrap().0).collect::<Vec<_>>().join("\n")
}

fn bench(dir: &str, jobs: &str, extra: &[&str]) -> (Output, PathBuf) {
    let out = tmp(dir);
    let mut args = vec!["bench", "--out", out.to_str().unwrap(), "--jobs", jobs];
    args.extend_from_slice(extra);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    (o, out)
}

#[test]
fn bench_gives_the_same_results_with_one_or_two_threads() {
    // the traps: every default planner, several worlds, quick in a debug build (the random
    // suites draw their worlds with the body-aware reference's check, slow without
    // optimisation; their drawing is tested in the library)
    let extra = ["--suite", "traps", "--seeds", "2", "--quiet"];
    let (o1, d1) = bench("j1", "1", &extra);
    let (_, d2) = bench("j2", "2", &extra);
    let a = std::fs::read_to_string(d1.join("results.csv")).unwrap();
    let b = std::fs::read_to_string(d2.join("results.csv")).unwrap();
    assert_eq!(without_time(&a), without_time(&b));
    // every suite and planner is there, each run audited clean
    let header = a.lines().next().unwrap();
    assert_eq!(
        header,
        "suite,world,configs,planner,seed,outcome,path_length,optimal_length,ratio,ratio_body,steps,transformations,escapes,violations,time_us"
    );
    let rows: Vec<Vec<&str>> = a.lines().skip(1).map(|l| l.split(',').collect()).collect();
    for suite in ["traps"] {
        for planner in ["body", "paper", "fixed", "classic", "reference"] {
            assert!(rows.iter().any(|r| r[0] == suite && r.contains(&planner)), "{suite} {planner}");
        }
    }
    assert!(a.lines().skip(1).all(|l| l.split(',').rev().nth(1) == Some("0")), "every run passes the auditor");
    // the reference reaches every world, with ratio 1
    for l in a.lines().filter(|l| l.contains(",reference,")) {
        assert!(l.contains(",reached,") && l.contains(",1.0000,"), "{l}");
    }
    // the summary tables and stdout
    let s = std::fs::read_to_string(d1.join("summary.md")).unwrap();
    assert!(s.contains(
        "| suite | planner | runs | success | median ratio | p90 ratio | median ratio (body) | median planning time |"
    ));
    assert!(
        s.contains("| traps | paper |") && s.contains("| traps | classic |") && s.contains("| traps | reference |")
    );
    assert!(text(&o1).contains("| traps | fixed |"));
    // the summaries agree but for the timing column and the command line
    let strip = |s: &str| -> String {
        s.lines()
            .filter(|l| !l.starts_with("Command:"))
            .map(|l| if l.starts_with('|') { l.trim_end_matches('|').rsplit_once('|').unwrap().0 } else { l })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let s2 = std::fs::read_to_string(d2.join("summary.md")).unwrap();
    assert_eq!(strip(&s), strip(&s2));
    // one OMPL log per experiment
    let logs: Vec<_> = std::fs::read_dir(d1.join("ompl")).unwrap().map(|e| e.unwrap().path()).collect();
    assert!(logs.iter().any(|p| p.file_name().unwrap() == "trap-maze.T-d-L.log"));
    let log = std::fs::read_to_string(d1.join("ompl/trap-cup.T-d-L.log")).unwrap();
    assert!(log.starts_with("shapeshift version ") && log.contains("\nExperiment trap-cup.T,d,L\n"));
    // the default planners (body, paper, fixed, classic, reference), the first first
    assert!(log.contains("\n5 planners\nbody\n"), "{log}");
}

#[test]
fn bench_configs_and_planners_select_the_runs() {
    let (_, d) = bench(
        "sel",
        "2",
        &["--suite", "paper", "--seeds", "2", "--planners", "reference,paper", "--configs", "T", "--configs", "T,L"],
    );
    let a = std::fs::read_to_string(d.join("results.csv")).unwrap();
    let rows: Vec<&str> = a.lines().skip(1).collect();
    // 4 worlds x 2 sets x 2 planners x 2 seeds, planners in the order given
    assert_eq!(rows.len(), 32);
    assert!(rows[0].starts_with("paper,paper-fig2,T,reference,0,"), "{}", rows[0]);
    assert!(rows[2].starts_with("paper,paper-fig2,T,paper,0,"), "{}", rows[2]);
    assert!(rows.iter().all(|r| r.contains(",T,") || r.contains(",\"T,L\",")));
    assert!(!rows.iter().any(|r| r.contains(",classic,") || r.contains(",fixed,")));
}

#[test]
fn bench_ratios_to_the_body_reference() {
    let (o, d) = bench(
        "body",
        "2",
        &[
            "--suite",
            "paper",
            "--seeds",
            "1",
            "--planners",
            "reference,reference-body",
            "--configs",
            "T,d,L",
            "--quiet",
        ],
    );
    let a = std::fs::read_to_string(d.join("results.csv")).unwrap();
    let header: Vec<&str> = a.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // the configuration set is quoted ("T,d,L"): split around it
    let rows: Vec<Vec<&str>> = a
        .lines()
        .skip(1)
        .map(|l| {
            let (head, rest) = l.split_once(",\"T,d,L\",").unwrap();
            head.split(',').chain(["T,d,L"]).chain(rest.split(',')).collect()
        })
        .collect();
    // 4 worlds x 2 planners, every run audited clean with its own body model
    assert_eq!(rows.len(), 8);
    for r in &rows {
        assert_eq!(r[col("outcome")], "reached", "{r:?}");
        assert_eq!(r[col("violations")], "0", "{r:?}");
        let body: f64 = r[col("ratio_body")].parse().unwrap();
        match r[col("planner")] {
            // its own ratio is one; the discs' lower bound is no longer than the bodies' path
            "reference-body" => assert_eq!(r[col("ratio_body")], "1.0000"),
            _ => assert!(body <= 1.0 + 1e-3, "{r:?}"),
        }
    }
    let s = std::fs::read_to_string(d.join("summary.md")).unwrap();
    let line = s.lines().find(|l| l.starts_with("| paper | reference-body |")).unwrap();
    assert!(line.contains("| 1.000 |"), "{line}");
    assert!(text(&o).contains("| paper | reference-body |"));
}

/// `paper-sonar` benchmarks the paper's method on its sonar memory beside the oracle: every
/// run audited (a violation would make the bench exit 1), reaching the paper worlds.
#[test]
fn bench_runs_the_sonar_robot_beside_the_oracle() {
    let (o, d) = bench("sonar", "2", &["--suite", "paper", "--seeds", "1", "--planners", "paper,paper-sonar"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let a = std::fs::read_to_string(d.join("results.csv")).unwrap();
    let sonar: Vec<&str> = a.lines().filter(|r| r.contains(",paper-sonar,")).collect();
    assert_eq!(sonar.len(), 8, "{a}");
    assert!(sonar.iter().all(|r| r.contains(",reached,")), "{a}");
    let summary = std::fs::read_to_string(d.join("summary.md")).unwrap();
    assert!(summary.contains("| paper | paper-sonar | 8 | 8/8 (100%) |"), "{summary}");
}
