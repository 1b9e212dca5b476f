//! Fixtures the library's test files share: audited runs, scenarios cut down to some
//! configurations, one-gap worlds built in code, the data folders, a median.
#![allow(dead_code)] // each test file uses some of them

use shapeshift::record::RunRecord;
use shapeshift::run::oracle::{run, RunOptions};
use shapeshift::run::verify::verify;
use shapeshift::scenario::Scenario;
use std::path::PathBuf;

/// A run of the paper's planner, checked by the auditor on the real bodies (the planner
/// moves them): a test that gets a record gets a collision-free one.
pub fn audited(sc: &Scenario, opts: &RunOptions) -> RunRecord {
    let rec = run(sc, opts);
    let v = verify(sc, &rec);
    assert!(v.is_empty(), "{} [{}]: auditor found {:?}", sc.name, sc.configurations.join(","), v);
    rec
}

/// `sc` allowed only the configurations `configs`.
pub fn with(sc: &Scenario, configs: &[&str]) -> Scenario {
    let names: Vec<String> = configs.iter().map(|s| s.to_string()).collect();
    sc.clone().with_configurations(&names).expect("configurations")
}

/// The built-in scenario `name` allowed only the configurations `configs`.
pub fn builtin_with(name: &str, configs: &[&str]) -> Scenario {
    with(&shapeshift::scenario::builtin::get(name).unwrap(), configs)
}

/// Where a one-gap world's wall stands across the line y = 5 and where the robot starts.
pub struct GapWall {
    /// The wall's lower and upper end (y, metres).
    pub ends: (f64, f64),
    /// The start's x (the start is on the line, the target at (18, 5)).
    pub start_x: f64,
}

impl GapWall {
    /// A wall across the whole world (y 0..10), the robot at (2, 5): the gap is the only
    /// way through.
    pub const ACROSS: GapWall = GapWall { ends: (0.0, 10.0), start_x: 2.0 };
    /// A wall 3 m long (y 3.5..6.5), the robot 1 m before it: the way round the wall's ends
    /// is in view.
    pub const SHORT: GapWall = GapWall { ends: (3.5, 6.5), start_x: 9.0 };
}

/// A 20 x 10 m world with a 0.6 m-thick wall at x = 10 (ends as `wall` says) and one gap
/// `width` wide in it, centred `offset` metres above the line from the start to the target.
pub fn one_gap(width: f64, offset: f64, wall: &GapWall) -> Scenario {
    let (lo, hi) = (5.0 + offset - width / 2.0, 5.0 + offset + width / 2.0);
    let ((y0, y1), x) = (wall.ends, wall.start_x);
    let text = format!(
        "name = \"one-gap\"\nbounds = [0.0, 0.0, 20.0, 10.0]\nstart = [{x:?}, 5.0]\ngoal = [18.0, 5.0]\n\
         [[obstacles]]\npoints = [[10.0, {y0:?}], [10.6, {y0:?}], [10.6, {lo:?}], [10.0, {lo:?}]]\n\
         [[obstacles]]\npoints = [[10.0, {hi:?}], [10.6, {hi:?}], [10.6, {y1:?}], [10.0, {y1:?}]]\n"
    );
    Scenario::from_toml(&text, "<one-gap>").unwrap()
}

/// A file of this crate's `scenarios/` folder.
pub fn world_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

/// A path below the `shared/` folder beside the repository (maps in `data/`, worlds in
/// `worlds/`); tests that need it skip or fail when it is missing.
pub fn shared(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared").join(rel)
}

/// The median of `xs` (the mean of the middle two for an even count); `xs` is not empty.
pub fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}
