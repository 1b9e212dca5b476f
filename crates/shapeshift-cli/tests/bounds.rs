//! Bounds: `--time-limit`, the number of obstacles and of vertices a scenario file may
//! hold. A bad value exits 2 with a message naming the file, the line and the problem.

mod common;

use common::{run, text};
use std::fmt::Write;

fn tmp(name: &str) -> std::path::PathBuf {
    common::tmp("bounds", name)
}

#[test]
fn a_time_limit_cuts_the_run_with_outcome_timeout_and_exit_1() {
    let out = tmp("cut.json");
    // a limit that has passed before the first step: the run is cut at its start
    let o = run(&["plan", "paper-fig5", "--time-limit", "0.000000001", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("outcome        timeout"), "{}", text(&o));
    let rec: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(rec["outcome"], "timeout");
    assert_eq!(rec["steps"].as_array().unwrap().len(), 1);
    let v = run(&["verify", "paper-fig5", out.to_str().unwrap()]);
    assert_eq!(v.status.code(), Some(0), "{}", text(&v));
    // a generous limit changes nothing
    let o = run(&["plan", "paper-fig4", "--time-limit", "600"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

#[test]
fn a_bad_time_limit_exits_2() {
    for bad in ["0", "-1", "nan", "inf", "1e9"] {
        let o = run(&["plan", "paper-fig4", &format!("--time-limit={bad}")]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", text(&o));
        assert!(text(&o).contains("--time-limit must be more than 0"), "{bad}: {}", text(&o));
    }
    let o = run(&["plan", "paper-fig4", "--planner", "reference", "--time-limit", "5"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--time-limit applies to --planner paper and fixed"), "{}", text(&o));
    let o = run(&["bench", "--suite", "paper", "--time-limit=0", "--out", tmp("bench").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

const HEAD: &str = "name = \"big\"\nbounds = [0.0, 0.0, 1000.0, 1000.0]\nstart = [1.0, 1.0]\ngoal = [2.0, 2.0]\n";

#[test]
fn too_many_obstacles_exit_2_naming_the_line() {
    let mut s = HEAD.to_string();
    for k in 0..=shapeshift::scenario::MAX_OBSTACLES {
        let (x, y) = (10.0 + (k % 300) as f64 * 3.0, 10.0 + (k / 300) as f64 * 2.5);
        writeln!(s, "[[obstacles]]\npoints = [[{x}, {y}], [{}, {y}], [{x}, {}]]", x + 1.0, y + 1.0).unwrap();
    }
    let f = tmp("many.toml");
    std::fs::write(&f, &s).unwrap();
    let o = run(&["check", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let line = 5 + 2 * shapeshift::scenario::MAX_OBSTACLES;
    let want = format!("{}:{line}: more than 100000 obstacles", f.display());
    assert!(text(&o).contains(&want), "want {want}: {}", text(&o));
}

#[test]
fn too_many_vertices_exit_2_naming_the_line() {
    // one band of 2 x (MAX_VERTICES / 2 + 1) vertices
    let mut s = HEAD.to_string();
    s.push_str("[[obstacles]]\npoints = [");
    let n = shapeshift::scenario::MAX_VERTICES / 2 + 1;
    for i in 0..n {
        write!(s, "[{}, 10.0], ", 10.0 + i as f64 * 0.001).unwrap();
    }
    for i in (0..n).rev() {
        write!(s, "[{}, 20.0], ", 10.0 + i as f64 * 0.001).unwrap();
    }
    s.push_str("]\n");
    let f = tmp("vertices.toml");
    std::fs::write(&f, &s).unwrap();
    let o = run(&["check", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let most = shapeshift::scenario::MAX_VERTICES;
    let want = format!("{}:6: more than {most} obstacle vertices", f.display());
    assert!(text(&o).contains(&want), "want {want}: {}", text(&o));
}
