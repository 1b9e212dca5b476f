//! Maps on the command line: plan, verify, check, convert and bench on ROS and MovingAI
//! maps, and the errors of bad maps (exit 2, naming the file and the problem). They run
//! the real binary.

mod common;

use common::{run, text};
use std::path::{Path, PathBuf};

fn shared(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data").join(rel).display().to_string()
}

fn tmp(name: &str) -> PathBuf {
    common::tmp("maps", name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A ROS map in its own folder: `yaml` (its `image:` line added when `image` is given)
/// and the image bytes.
fn ros_map(name: &str, yaml: &str, image: Option<&[u8]>) -> PathBuf {
    let d = tmp(name);
    std::fs::create_dir_all(&d).unwrap();
    let mut y = String::new();
    if let Some(bytes) = image {
        std::fs::write(d.join("m.pgm"), bytes).unwrap();
        y.push_str("image: m.pgm\n");
    }
    y.push_str(yaml);
    std::fs::write(d.join("m.yaml"), y).unwrap();
    d.join("m.yaml")
}

const YAML: &str = "resolution: 1.0\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

/// A 6 x 4 PGM: free but for one black pixel at column 4, row 1 (from the top).
fn small_pgm() -> Vec<u8> {
    let mut v = b"P5\n# made by the test\n6 4\n255\n".to_vec();
    let mut px = vec![255u8; 24];
    px[6 + 4] = 0;
    v.extend_from_slice(&px);
    v
}

/// Runs with `args`; asserts exit 2 and that the message holds each of `want`.
fn fails(args: &[&str], want: &[&str]) {
    let o = run(args);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {t}");
    for w in want {
        assert!(t.contains(w), "{args:?}: expected {w:?} in: {t}");
    }
}

#[test]
fn bad_ros_maps_exit_2_naming_the_file_and_the_problem() {
    let plan = |y: &Path| {
        vec![
            "plan".to_string(),
            s(y).to_string(),
            "--start".into(),
            "1.5,1.5".into(),
            "--goal".into(),
            "2.5,2.5".into(),
        ]
    };
    let check = |y: PathBuf, want: &[&str]| {
        let a = plan(&y);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        fails(&a, want);
    };
    check(ros_map("missing", &format!("image: nothing.pgm\n{YAML}"), None), &["nothing.pgm: cannot read"]);
    check(ros_map("header", YAML, Some(b"P5\n6 four\n255\n")), &["m.pgm: bad PGM header"]);
    check(ros_map("truncated", YAML, Some(b"P5\n6 4\n255\n\xff\xff\xff")), &["m.pgm: truncated pixel data"]);
    check(ros_map("plain-short", YAML, Some(b"P2\n2 2\n255\n0 0 0\n")), &["m.pgm: truncated pixel data: 3 of 4"]);
    let out = YAML.replace("occupied_thresh: 0.65", "occupied_thresh: 1.65");
    check(ros_map("range", &out, Some(&small_pgm())), &["m.yaml:5: occupied_thresh must be between 0 and 1"]);
    let rev = YAML.replace("free_thresh: 0.196", "free_thresh: 0.8");
    check(
        ros_map("reversed", &rev, Some(&small_pgm())),
        &["m.yaml:6: free_thresh 0.8 must be below occupied_thresh 0.65"],
    );
    check(
        ros_map("mode", &format!("{YAML}mode: binary\n"), Some(&small_pgm())),
        &["m.yaml:7: unknown mode \"binary\""],
    );
    check(ros_map("syntax", &format!("{YAML}just words\n"), Some(&small_pgm())), &["m.yaml:7: expected `key: value`"]);
    // start or goal off the map, or in an occupied cell
    let good = ros_map("good", YAML, Some(&small_pgm()));
    let g = s(&good);
    fails(
        &["plan", g, "--start", "1.5,1.5", "--goal", "9.5,1.5"],
        &["m.yaml: goal (9.5, 1.5) is off the map [0, 0, 6, 4]"],
    );
    fails(
        &["plan", g, "--start", "4.5,2.5", "--goal", "1.5,1.5"],
        &["m.yaml: start (4.5, 2.5) is in an occupied cell (column 4, row 1"],
    );
    fails(&["plan", g, "--start", "1.5", "--goal", "2.5,2.5"], &["--start 1.5: expected X,Y"]);
    fails(&["plan", g], &["needs --start X,Y and --goal X,Y"]);
    fails(&["plan", g, "--start", "1.5,1.5", "--goal", "2.5,2.5", "--cell-size", "2"], &["apply to MovingAI maps"]);
    fails(&["plan", "paper-fig2", "--start", "1,1"], &["apply to maps"]);
}

/// A MovingAI map (5 x 3, one blocked cell at column 2, row 1) and its .scen file.
fn movingai_map(name: &str, scen: &str) -> (PathBuf, PathBuf) {
    let d = tmp(name);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("t.map"), "type octile\nheight 3\nwidth 5\nmap\n.....\n..@..\n.....\n").unwrap();
    std::fs::write(d.join("t.map.scen"), scen).unwrap();
    (d.join("t.map"), d.join("t.map.scen"))
}

const SCEN: &str = "version 1\n0\tmaps/t.map\t5\t3\t0\t1\t4\t1\t4.82843\n";

#[test]
fn bad_movingai_maps_and_queries_exit_2() {
    let (m, sc) = movingai_map("bad-scen", &SCEN.replace("maps/t.map", "maps/other.map"));
    fails(
        &["plan", s(&m), "--scen", s(&sc), "--query", "0", "--cell-size", "2"],
        &["t.map.scen:2: query 0 is for map \"maps/other.map\", not t.map"],
    );
    let (m, sc) = movingai_map("size", &SCEN.replace("\t5\t3\t", "\t6\t3\t"));
    fails(
        &["plan", s(&m), "--scen", s(&sc), "--query", "0", "--cell-size", "2"],
        &["gives the map as 6 x 3, t.map is 5 x 3"],
    );
    let (m, sc) = movingai_map("range", SCEN);
    fails(
        &["plan", s(&m), "--scen", s(&sc), "--query", "3", "--cell-size", "2"],
        &["query 3 is out of range: the file has 1 queries"],
    );
    let (m, sc) = movingai_map("occupied", &SCEN.replace("\t4\t1\t4.82843", "\t2\t1\t2"));
    fails(
        &["plan", s(&m), "--scen", s(&sc), "--query", "0", "--cell-size", "2"],
        &["t.map: goal (5, 3) is in an occupied cell (column 2, row 1"],
    );
    let (m, sc) = movingai_map("offmap", &SCEN.replace("\t4\t1\t4.82843", "\t9\t1\t9"));
    fails(
        &["plan", s(&m), "--scen", s(&sc), "--query", "0", "--cell-size", "2"],
        &["goal cell (9, 1) is off the 5 x 3 map"],
    );
    let d = tmp("rows");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("r.map"), "type octile\nheight 3\nwidth 5\nmap\n.....\n....\n.....\n").unwrap();
    fails(
        &["plan", s(&d.join("r.map")), "--start", "1,1", "--goal", "3,1"],
        &["r.map:6: row 1 has 4 cells, the header says width 5"],
    );
    fails(&["bench", "--scen", s(&sc), "--queries", "5", "--cell-size", "2"], &["t.map"]);
}

#[test]
fn plan_and_verify_on_a_ros_map_and_a_movingai_query() {
    let yaml = shared("ros/turtlebot3_world/map.yaml");
    let out = tmp("tb.json");
    let svg = tmp("tb.svg");
    let args = ["--start", "-2,-0.5", "--goal", "1.5,0.5"];
    let mut a = vec!["plan", &yaml, "--out", s(&out), "--svg", s(&svg), "--planner", "reference"];
    a.extend_from_slice(&args);
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<polygon"), "the traced polygons are drawn");
    // the reference planner's discs: a lower bound, audited as discs
    let mut v = vec!["verify", "--disc", &yaml, s(&out)];
    v.extend_from_slice(&args);
    let o = run(&v);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    // the same record against another goal is not clean
    let o = run(&["verify", "--disc", &yaml, s(&out), "--start", "-2,-0.5", "--goal", "0.5,1.5"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));

    let map = shared("movingai/arena.map");
    let scen = shared("movingai/arena.map.scen");
    let out = tmp("arena.json");
    let q = ["--scen", scen.as_str(), "--query", "40", "--cell-size", "2"];
    let mut a = vec!["plan", map.as_str(), "--out", s(&out)];
    a.extend_from_slice(&q);
    let o = run(&a);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("arena-q40"));
    let mut v = vec!["verify", map.as_str(), s(&out)];
    v.extend_from_slice(&q);
    let o = run(&v);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

#[test]
fn robot_files_and_configs_on_a_map() {
    let d = tmp("robot");
    std::fs::create_dir_all(&d).unwrap();
    let robot = d.join("robot.toml");
    std::fs::write(
        &robot,
        "[robot]\n[[robot.configuration]]\nname = \"A\"\nhalf_width = 0.2\nhalf_length = 0.3\nspeed = 0.5\n",
    )
    .unwrap();
    let yaml = shared("ros/turtlebot3_world/map.yaml");
    let out = d.join("a.json");
    let o = run(&["plan", &yaml, "--start", "-2,-0.5", "--goal", "1.5,0.5", "--robot", s(&robot), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("configurations A"), "{}", text(&o));
    std::fs::write(
        &robot,
        "[robot]\n[[robot.configuration]]\nname = \"A\"\nhalf_width = -1\nhalf_length = 0.3\nspeed = 0.5\n",
    )
    .unwrap();
    fails(
        &["plan", &yaml, "--start", "-2,-0.5", "--goal", "1.5,0.5", "--robot", s(&robot)],
        &["robot.toml:4: configuration 'A': half_width must be a positive"],
    );
}

#[test]
fn convert_writes_a_scenario_that_check_and_verify_accept() {
    let yaml = shared("ros/turtlebot3_world/map.yaml");
    let world = tmp("tb.toml");
    let o = run(&["convert", &yaml, "--out", s(&world)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = run(&["check", s(&world)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let rec = tmp("tb-conv.json");
    let o = run(&["plan", s(&world), "--planner", "reference", "--out", s(&rec)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(run(&["verify", "--disc", s(&world), s(&rec)]).status.code(), Some(0));
    // with a query, on a MovingAI map
    let world = tmp("arena.toml");
    let (map, scen) = (shared("movingai/arena.map"), shared("movingai/arena.map.scen"));
    let o = run(&["convert", &map, "--scen", &scen, "--query", "7", "--cell-size", "2", "--out", s(&world)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let t = std::fs::read_to_string(&world).unwrap();
    assert!(t.contains("bounds = [0.0, 0.0, 98.0, 98.0]"), "{t}");
    fails(&["convert", "paper-fig2", "--out", s(&tmp("x.toml"))], &["not a map"]);
    let o = run(&["check", &map, "--cell-size", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("ok: map 'arena', 49 x 49 cells of 2 m, 347 obstacle cells"), "{}", text(&o));
}

#[test]
fn bench_on_a_scen_file_writes_the_usual_outputs() {
    let scen = shared("movingai/arena.map.scen");
    let out = tmp("bench-arena");
    let o = run(&[
        "bench",
        "--scen",
        &scen,
        "--queries",
        "6",
        "--cell-size",
        "2",
        "--planners",
        "paper,reference",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].ends_with(",violations,scen_optimum,scen_ratio,time_us"), "{}", lines[0]);
    assert_eq!(lines.len(), 1 + 12);
    assert!(lines[1].starts_with("map,arena-q0,\"T,d,L\",paper,0,reached,"), "{}", lines[1]);
    for l in &lines[1..] {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f[f.len() - 4], "0", "violations: {l}");
    }
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(summary.contains("## Map queries against the .scen optimum"), "{summary}");
    assert!(summary.contains("| arena | T,d,L | reference | 6 | 6/6 (100%) |"), "{summary}");
    let log = std::fs::read_to_string(out.join("ompl/arena.T-d-L.log")).unwrap();
    assert!(log.contains("17 properties for each run") && log.contains("scen optimal length REAL"), "{log}");
    assert!(out.join("worlds/arena.T-d-L.toml").exists());
    fails(&["bench", "--scen", &scen, "--suite", "paper"], &["exclude each other"]);
    fails(&["bench", "--cell-size", "2"], &["apply to bench --scen only"]);
}

#[test]
fn a_turtlebot_sized_robot_drives_between_free_points_of_turtlebot3_world() {
    let yaml = shared("ros/turtlebot3_world/map.yaml");
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/maps/turtlebot3-robot.toml");
    for (k, (start, goal)) in [
        ("-2,-0.5", "1.5,0.5"),
        ("1.5,0.5", "-2,-0.5"),
        ("-0.5,-1.8", "0.5,1.8"),
        ("-1.5,0", "2,0"),
        ("0,-1.5", "0,1.5"),
    ]
    .into_iter()
    .enumerate()
    {
        let out = tmp(&format!("tb-paper-{k}.json"));
        let pts = ["--start", start, "--goal", goal, "--robot", robot];
        let mut a = vec!["plan", &yaml, "--out", s(&out)];
        a.extend_from_slice(&pts);
        // exit 0: reached, and the run's own audit with the real bodies is clean
        let o = run(&a);
        assert_eq!(o.status.code(), Some(0), "{start} -> {goal}: {}", text(&o));
        let mut v = vec!["verify", &yaml, s(&out)];
        v.extend_from_slice(&pts);
        let o = run(&v);
        assert_eq!(o.status.code(), Some(0), "{start} -> {goal}: {}", text(&o));
    }
}
