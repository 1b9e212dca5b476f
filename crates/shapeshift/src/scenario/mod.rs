//! Scenario files (TOML): parsing, validation with file and line, and export.

pub mod builtin;
mod maps;

use crate::geometry::{point_in_polygon, polygon_self_intersection, signed_area2, Aabb, Vec2};
use crate::planning::params::PlannerParams;
use crate::validate::read_at_most;
use crate::world::robot::{Configuration, Robot};
use crate::world::{Obstacle, World};
use serde::Deserialize;
use std::fmt::Write as _;
use std::ops::Range;
use toml::Spanned;

/// One problem found in a scenario, with the line it is on where there is one.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// 1-based line number in the file.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

/// Why a scenario, or another TOML input (sonar options), could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read: {cause}")]
    Io {
        /// The file.
        file: String,
        /// The cause (in the message, so not also the error's source: printed with its
        /// chain, the reason would come twice).
        cause: std::io::Error,
    },
    /// The file was read but is not a valid scenario.
    #[error("{}", format_problems(.file, .problems))]
    Invalid {
        /// The file.
        file: String,
        /// Every problem found.
        problems: Vec<Problem>,
    },
    /// No built-in scenario has this name.
    #[error("no built-in scenario named '{0}' (see `shapeshift scenarios`), and no such file")]
    Unknown(String),
}

fn format_problems(file: &str, problems: &[Problem]) -> String {
    let mut s = String::new();
    for (i, p) in problems.iter().enumerate() {
        if i > 0 {
            s.push('\n');
        }
        match p.line {
            Some(l) => write!(s, "{file}:{l}: {}", p.message).unwrap(),
            None => write!(s, "{file}: {}", p.message).unwrap(),
        }
    }
    s
}

/// A validated scenario: a world, a robot, the task and the planner's coefficients.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The world.
    pub world: World,
    /// Start position.
    pub start: Vec2,
    /// Target position.
    pub goal: Vec2,
    /// Initial heading, radians counter-clockwise from +x.
    pub start_heading: f64,
    /// Whether the file gave `start_heading` (else it faces the goal).
    pub heading_given: bool,
    /// The robot.
    pub robot: Robot,
    /// The configurations the robot may use; the first is the initial one.
    pub configurations: Vec<String>,
    /// Whether the file named `configurations`.
    pub configurations_given: bool,
    /// The run has reached the target within this distance, metres.
    pub goal_tolerance: f64,
    /// The planner's coefficients (defaults with the file's `[planner]` overrides).
    pub params: PlannerParams,
    /// The file's `[planner]` table, as written, for export.
    pub planner_overrides: Option<toml::Table>,
}

/// Default `goal_tolerance`, metres.
pub const DEFAULT_GOAL_TOLERANCE: f64 = 0.3;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConfiguration {
    name: Spanned<String>,
    half_width: Spanned<f64>,
    half_length: Spanned<f64>,
    speed: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    #[serde(default)]
    configuration: Option<Spanned<Vec<Spanned<RawConfiguration>>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    points: Spanned<Vec<Spanned<Vec<f64>>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Spanned<String>,
    #[serde(default)]
    description: Option<String>,
    bounds: Spanned<Vec<f64>>,
    start: Spanned<Vec<f64>>,
    goal: Spanned<Vec<f64>>,
    start_heading: Option<Spanned<f64>>,
    configurations: Option<Spanned<Vec<Spanned<String>>>>,
    goal_tolerance: Option<Spanned<f64>>,
    #[serde(default)]
    obstacles: Vec<Spanned<RawObstacle>>,
    /// Not `Spanned`, as `planner`: `[[robot.configuration]]` may come with no `[robot]`.
    robot: Option<RawRobot>,
    /// Not `Spanned`: the `toml` crate cannot give a span to a table whose header is only
    /// implied (`[planner.escape]` with no `[planner]`).
    planner: Option<toml::Table>,
}

/// The robot of a `[robot]` table: its configurations checked (problems go to `bad`), the
/// default robot when it lists none.
fn robot_of(r: &RawRobot, bad: &mut dyn FnMut(Range<usize>, String)) -> Robot {
    if let Some(list) = &r.configuration {
        let mut confs = Vec::new();
        if list.get_ref().is_empty() {
            bad(list.span(), "robot.configuration must list at least one configuration".into());
        }
        for c in list.get_ref() {
            let c = c.get_ref();
            let n = c.name.get_ref().trim().to_string();
            if n.is_empty() || n.contains(',') || n.chars().any(|ch| ch.is_whitespace() || ch.is_control()) {
                bad(
                    c.name.span(),
                    format!("configuration name {n:?} must be non-empty, without spaces, commas or control characters"),
                );
            }
            if confs.iter().any(|x: &Configuration| x.name == n) {
                bad(c.name.span(), format!("duplicate configuration name '{n}'"));
            }
            for (what, v) in [("half_width", &c.half_width), ("half_length", &c.half_length), ("speed", &c.speed)] {
                let x = *v.get_ref();
                if !(x.is_finite() && x > 0.0) {
                    bad(
                        v.span(),
                        format!("configuration '{n}': {what} must be a positive finite number, got {}", num(x)),
                    );
                }
            }
            confs.push(Configuration::new(&n, *c.half_width.get_ref(), *c.half_length.get_ref(), *c.speed.get_ref()));
        }
        return Robot { configurations: confs };
    }
    Robot::default()
}

/// Where a problem goes: the span of the text it is about, and the message.
type Bad<'a> = dyn FnMut(Range<usize>, String) + 'a;

/// The scenario's name, trimmed; empty or with control characters is a problem.
fn name_of(raw: &Spanned<String>, bad: &mut Bad) -> String {
    let name = raw.get_ref().trim().to_string();
    if name.is_empty() {
        bad(raw.span(), "name must not be empty".into());
    }
    // it is printed and written into records and pictures: no terminal escapes
    if name.chars().any(char::is_control) {
        bad(raw.span(), format!("name must not hold control characters, got {name:?}"));
    }
    name
}

/// The world's bounds `[xmin, ymin, xmax, ymax]`, `None` (with a problem) unless four
/// finite numbers with xmin < xmax and ymin < ymax.
fn bounds_of(raw: &Spanned<Vec<f64>>, bad: &mut Bad) -> Option<Aabb> {
    let b = raw.get_ref();
    if b.len() != 4 {
        bad(raw.span(), format!("bounds must be [xmin, ymin, xmax, ymax], got {} numbers", b.len()));
    } else if b.iter().any(|v| !v.is_finite()) {
        bad(raw.span(), "bounds must be finite numbers".into());
    } else if b[0] >= b[2] || b[1] >= b[3] {
        bad(raw.span(), "bounds must have xmin < xmax and ymin < ymax".into());
    } else {
        return Some(Aabb { min: Vec2::new(b[0], b[1]), max: Vec2::new(b[2], b[3]) });
    }
    None
}

/// A point `[x, y]` of finite numbers, `None` (with a problem naming it `what`) else.
fn point_of(raw: &Spanned<Vec<f64>>, what: &str, bad: &mut Bad) -> Option<Vec2> {
    let v = raw.get_ref();
    if v.len() != 2 {
        bad(raw.span(), format!("{what} must be a point [x, y], got {} numbers", v.len()));
        None
    } else if !(v[0].is_finite() && v[1].is_finite()) {
        bad(raw.span(), format!("{what} must be finite numbers, got [{}, {}]", v[0], v[1]));
        None
    } else {
        Some(Vec2::new(v[0], v[1]))
    }
}

/// The valid obstacles, in the file's order; reading stops at [`MAX_OBSTACLES`]
/// obstacles or [`MAX_VERTICES`] vertices, with a problem.
fn obstacles_of(raw: &[Spanned<RawObstacle>], bad: &mut Bad) -> Vec<Obstacle> {
    let mut obstacles = Vec::new();
    let mut vertices = 0usize;
    for (k, o) in raw.iter().enumerate() {
        let points = &o.get_ref().points;
        if k == MAX_OBSTACLES {
            bad(o.span(), format!("more than {MAX_OBSTACLES} obstacles: this tool reads at most that many"));
            break;
        }
        vertices += points.get_ref().len();
        if vertices > MAX_VERTICES {
            bad(
                points.span(),
                format!("more than {MAX_VERTICES} obstacle vertices in the file (at obstacle {})", k + 1),
            );
            break;
        }
        if let Some(pts) = polygon_of(k, points, bad) {
            obstacles.push(Obstacle::new(pts));
        }
    }
    obstacles
}

/// Obstacle `k`'s outline: its vertices without repeats (a vertex written twice in a row,
/// or the first written again to close the outline, adds nothing to the polygon); `None`
/// (with a problem) when a vertex is not a point, or the outline has fewer than 3
/// vertices, crosses itself or has no area.
fn polygon_of(k: usize, raw: &Spanned<Vec<Spanned<Vec<f64>>>>, bad: &mut Bad) -> Option<Vec<Vec2>> {
    let mut pts: Vec<Vec2> = Vec::new();
    let mut ok = true;
    for p in raw.get_ref() {
        match point_of(p, &format!("obstacle {} vertex", k + 1), bad) {
            Some(v) if pts.last() == Some(&v) => {}
            Some(v) => pts.push(v),
            None => ok = false,
        }
    }
    if pts.len() > 1 && pts.first() == pts.last() {
        pts.pop();
    }
    if !ok {
        return None;
    }
    if pts.len() < 3 {
        bad(raw.span(), format!("obstacle {} has {} points; a polygon needs at least 3", k + 1, pts.len()));
        return None;
    }
    if let Some((i, j)) = polygon_self_intersection(&pts) {
        bad(raw.span(), format!("obstacle {} is self-intersecting: edge {} meets edge {}", k + 1, i + 1, j + 1));
        return None;
    }
    if signed_area2(&pts).abs() < 1e-12 {
        bad(raw.span(), format!("obstacle {} has zero area", k + 1));
        return None;
    }
    Some(pts)
}

/// The allowed configurations as listed: each a configuration of `robot`, none twice, at
/// least one (problems go to `bad`; the valid names are kept).
fn configurations_of(list: &Spanned<Vec<Spanned<String>>>, robot: &Robot, bad: &mut Bad) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    if list.get_ref().is_empty() {
        bad(list.span(), "configurations must name at least one configuration".into());
    }
    for n in list.get_ref() {
        let s = n.get_ref().trim().to_string();
        if robot.get(&s).is_none() {
            let known: Vec<&str> = robot.configurations.iter().map(|c| c.name.as_str()).collect();
            bad(n.span(), format!("unknown configuration '{s}' (the robot has {})", known.join(", ")));
        } else if out.contains(&s) {
            bad(n.span(), format!("duplicate configuration '{s}'"));
        } else {
            out.push(s);
        }
    }
    out
}

/// The planner's coefficients: the defaults with the `[planner]` table of `text` over
/// them. A problem goes on its key's line, else on the line of the first `[planner`
/// header.
fn planner_of(text: &str, bad: &mut Bad) -> PlannerParams {
    // where line `n` starts
    let start = |n: usize| -> usize { text.lines().take(n - 1).map(|l| l.len() + 1).sum() };
    let first = text.lines().position(|l| l.trim_start().starts_with("[planner")).map_or(usize::MAX, |n| n + 1);
    let at = start(first);
    match toml::from_str::<RawPlanner>(text) {
        Ok(RawPlanner { planner: Some(pp) }) => {
            for m in pp.problems() {
                let o = key_line(text, &m).map_or(at, start);
                bad(o..o, m);
            }
            pp
        }
        Ok(RawPlanner { planner: None }) => PlannerParams::default(),
        Err(e) => {
            bad(e.span().unwrap_or(at..at), format!("[planner]: {}", e.message().trim()));
            PlannerParams::default()
        }
    }
}

/// The file's `goal_tolerance`: a positive finite number, else a problem.
fn goal_tolerance_of(raw: &Spanned<f64>, bad: &mut Bad) -> f64 {
    let v = *raw.get_ref();
    if !(v.is_finite() && v > 0.0) {
        bad(raw.span(), format!("goal_tolerance must be a positive finite number, got {}", num(v)));
    }
    v
}

/// The file's `start_heading`: finite, else a problem.
fn start_heading_of(raw: &Spanned<f64>, bad: &mut Bad) -> f64 {
    let v = *raw.get_ref();
    if !v.is_finite() {
        bad(raw.span(), format!("start_heading must be finite, got {v}"));
    }
    v
}

/// Problems of the start or the goal (`which`) at `p`: outside `world`'s bounds (or on
/// them), or inside an obstacle (one problem for each).
fn place_problems(world: &World, which: &str, p: Vec2, span: Range<usize>, bad: &mut Bad) {
    if !world.bounds.contains(p) || world.bounds.inner_distance(p) <= 0.0 {
        bad(span, format!("{which} ({}, {}) is outside the bounds", num(p.x), num(p.y)));
        return;
    }
    for (k, o) in world.obstacles.iter().enumerate() {
        if crate::geometry::point_in_polygon(p, &o.points) {
            bad(span.clone(), format!("{which} ({}, {}) is inside obstacle {}", num(p.x), num(p.y), k + 1));
        }
    }
}

/// The file's `[planner]` again, read straight into [`PlannerParams`] so that an unknown
/// key or a bad value deep in it is reported on its own line.
#[derive(Deserialize)]
struct RawPlanner {
    planner: Option<PlannerParams>,
}

/// A TOML syntax or type error in `text` as a problem on its line.
pub(crate) fn toml_problem(text: &str, e: &toml::de::Error) -> Problem {
    Problem { line: e.span().and_then(|s| Lines(text).line(s)), message: e.message().trim().to_string() }
}

/// The text of the file at `path` and its name for messages.
pub(crate) fn read_text(path: &std::path::Path) -> Result<(String, String), ScenarioError> {
    let file = path.display().to_string();
    let bytes = read_at_most(path, MAX_INPUT_BYTES).map_err(|cause| ScenarioError::Io { file: file.clone(), cause })?;
    let text = String::from_utf8(bytes).map_err(|e| ScenarioError::Invalid {
        file: file.clone(),
        problems: vec![Problem { line: None, message: format!("not UTF-8 text: {e}") }],
    })?;
    Ok((text, file))
}

/// The most obstacles a scenario file may hold.
pub const MAX_OBSTACLES: usize = 100_000;

/// The most obstacle vertices a scenario file may hold, all obstacles together.
pub const MAX_VERTICES: usize = 500_000;

/// The largest scenario or options file read, bytes (64 MiB: a polygon of a million
/// vertices is about 30 MiB).
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// The line of the key a problem message begins with (`bus.bitrate must be ...`) in the
/// TOML `text`: a `key = value` line whose table and key, joined with dots, are the key or
/// end with it (`noise.sonar_dropout` under `[sensors.noise]`). `None` when the message does
/// not begin with a key or the text does not set it (a default was out of range).
pub(crate) fn key_line(text: &str, message: &str) -> Option<usize> {
    let key = message.split_whitespace().next()?;
    if !key.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '.') {
        return None;
    }
    let mut table = String::new();
    for (n, line) in text.lines().enumerate() {
        let l = line.split('#').next().unwrap_or("").trim();
        if l.starts_with('[') {
            table = l.trim_matches(|c| c == '[' || c == ']').replace([' ', '"'], "");
            continue;
        }
        let Some((k, _)) = l.split_once('=') else { continue };
        let k = k.trim().replace([' ', '"'], "");
        let full = if table.is_empty() { k } else { format!("{table}.{k}") };
        if full == key || full.ends_with(&format!(".{key}")) {
            return Some(n + 1);
        }
    }
    None
}

/// A number for a message: in full up to a billion, else in exponent form (`1e308` would
/// otherwise print 309 digits).
pub(crate) fn num(v: f64) -> String {
    if v.is_finite() && v.abs() >= 1e9 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

struct Lines<'a>(&'a str);
impl Lines<'_> {
    fn line(&self, span: Range<usize>) -> Option<usize> {
        let end = span.start.min(self.0.len());
        Some(self.0.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1)
    }
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn from_file(path: &std::path::Path) -> Result<Scenario, ScenarioError> {
        let (text, file) = read_text(path)?;
        Scenario::from_toml(&text, &file)
    }

    /// Parses and validates scenario text; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let lines = Lines(text);
        let invalid = |problems| ScenarioError::Invalid { file: file.to_string(), problems };
        let raw: RawScenario = toml::from_str(text).map_err(|e| invalid(vec![toml_problem(text, &e)]))?;
        let mut problems = Vec::new();
        let mut bad = |span: Range<usize>, message: String| {
            problems.push(Problem { line: lines.line(span), message });
        };

        let name = name_of(&raw.name, &mut bad);
        let bounds = bounds_of(&raw.bounds, &mut bad);
        let start = point_of(&raw.start, "start", &mut bad);
        let goal = point_of(&raw.goal, "goal", &mut bad);
        let obstacles = obstacles_of(&raw.obstacles, &mut bad);
        let robot = match &raw.robot {
            Some(r) => robot_of(r, &mut bad),
            None => Robot::default(),
        };
        let configurations = match &raw.configurations {
            Some(list) => configurations_of(list, &robot, &mut bad),
            None => robot.default_selection(),
        };
        let params = if raw.planner.is_some() { planner_of(text, &mut bad) } else { PlannerParams::default() };
        let goal_tolerance = match &raw.goal_tolerance {
            Some(t) => goal_tolerance_of(t, &mut bad),
            None => DEFAULT_GOAL_TOLERANCE,
        };
        let start_heading = match &raw.start_heading {
            Some(h) => start_heading_of(h, &mut bad),
            None => match (start, goal) {
                (Some(s), Some(g)) if s != g => (g - s).angle(),
                _ => 0.0,
            },
        };

        let sc = Scenario {
            name,
            description: raw.description.unwrap_or_default(),
            world: World::new(bounds.unwrap_or(Aabb { min: Vec2::new(0.0, 0.0), max: Vec2::new(1.0, 1.0) }), obstacles),
            start: start.unwrap_or_default(),
            goal: goal.unwrap_or_default(),
            start_heading,
            heading_given: raw.start_heading.is_some(),
            robot,
            configurations,
            configurations_given: raw.configurations.is_some(),
            goal_tolerance,
            params,
            planner_overrides: raw.planner.clone(),
        };
        if bounds.is_some() {
            for (which, p, span) in [("start", start, raw.start.span()), ("goal", goal, raw.goal.span())] {
                if let Some(p) = p {
                    place_problems(&sc.world, which, p, span, &mut bad);
                }
            }
        }
        // the checks on the whole scenario only when each part is valid
        if problems.is_empty() {
            for m in sc.clearance_problems() {
                let span = if m.starts_with("start") { raw.start.span() } else { raw.goal.span() };
                problems.push(Problem { line: lines.line(span), message: m });
            }
            for m in sc.field_problems() {
                problems.push(Problem { line: None, message: m });
            }
        }
        if problems.is_empty() {
            Ok(sc)
        } else {
            Err(invalid(problems))
        }
    }

    /// A scenario on a world made elsewhere (a map's): the default name-free fields, the
    /// robot's default selection of configurations, the default planner. Checked as a file
    /// is: start and goal inside the bounds, outside every obstacle, clear for the initial
    /// and the narrowest configuration, and the field large enough; every problem is listed.
    pub fn from_world(
        name: &str,
        world: World,
        start: Vec2,
        goal: Vec2,
        robot: Robot,
    ) -> Result<Scenario, Vec<String>> {
        let mut problems = Vec::new();
        for (which, p) in [("start", start), ("goal", goal)] {
            if !(p.is_finite() && world.bounds.contains(p) && world.bounds.inner_distance(p) > 0.0) {
                problems.push(format!("{which} ({}, {}) is outside the bounds", num(p.x), num(p.y)));
                continue;
            }
            if let Some(k) = world
                .obstacles
                .iter()
                .position(|o| o.aabb.contains(p) && crate::geometry::point_in_polygon(p, &o.points))
            {
                problems.push(format!("{which} ({}, {}) is inside obstacle {}", num(p.x), num(p.y), k + 1));
            }
        }
        let configurations = robot.default_selection();
        let sc = Scenario {
            name: name.to_string(),
            description: String::new(),
            world,
            start,
            goal,
            start_heading: if start != goal && problems.is_empty() { (goal - start).angle() } else { 0.0 },
            heading_given: false,
            robot,
            configurations,
            configurations_given: false,
            goal_tolerance: DEFAULT_GOAL_TOLERANCE,
            params: PlannerParams::default(),
            planner_overrides: None,
        };
        if problems.is_empty() {
            problems.extend(sc.clearance_problems());
            problems.extend(sc.field_problems());
        }
        if problems.is_empty() {
            Ok(sc)
        } else {
            Err(problems)
        }
    }

    /// The robot of a robot file: a `[robot]` table with its `[[robot.configuration]]`
    /// entries, as in a scenario file, and nothing else. `file` names it in errors.
    pub fn robot_from_toml(text: &str, file: &str) -> Result<Robot, ScenarioError> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct RawRobotFile {
            robot: RawRobot,
        }
        let invalid = |problems| ScenarioError::Invalid { file: file.to_string(), problems };
        let raw: RawRobotFile = toml::from_str(text).map_err(|e| invalid(vec![toml_problem(text, &e)]))?;
        let lines = Lines(text);
        let mut problems = Vec::new();
        let robot =
            robot_of(&raw.robot, &mut |span, message| problems.push(Problem { line: lines.line(span), message }));
        if raw.robot.configuration.is_none() {
            problems.push(Problem { line: None, message: "[robot] lists no [[robot.configuration]]".into() });
        }
        if problems.is_empty() {
            Ok(robot)
        } else {
            Err(invalid(problems))
        }
    }

    /// Reads a robot file (see [`Scenario::robot_from_toml`]).
    pub fn robot_from_file(path: &std::path::Path) -> Result<Robot, ScenarioError> {
        let (text, file) = read_text(path)?;
        Scenario::robot_from_toml(&text, &file)
    }

    /// The allowed configurations in the order given.
    pub fn allowed(&self) -> Vec<&Configuration> {
        self.configurations.iter().filter_map(|n| self.robot.get(n)).collect()
    }

    /// Replaces the allowed configurations (the CLI's `--configs`), checking them.
    pub fn with_configurations(mut self, names: &[String]) -> Result<Scenario, String> {
        let mut out: Vec<String> = Vec::new();
        for n in names {
            let n = n.trim();
            if self.robot.get(n).is_none() {
                let known: Vec<&str> = self.robot.configurations.iter().map(|c| c.name.as_str()).collect();
                return Err(format!("unknown configuration '{n}' (the robot has {})", known.join(", ")));
            }
            if out.iter().any(|x| x == n) {
                return Err(format!("duplicate configuration '{n}'"));
            }
            out.push(n.to_string());
        }
        if out.is_empty() {
            return Err("--configs must name at least one configuration".into());
        }
        self.configurations = out;
        self.configurations_given = true;
        let mut p = self.clearance_problems();
        p.extend(self.field_problems());
        if p.is_empty() {
            Ok(self)
        } else {
            Err(p.join("; "))
        }
    }

    /// Checks a scenario built in code as the file loader checks a file: finite numbers,
    /// bounds of positive size, simple polygons of at least 3 points and non-zero area,
    /// the robot's numbers positive, at least one allowed configuration and every one the
    /// robot's, start and goal inside the bounds, outside every obstacle and clear for
    /// the initial and the narrowest configuration, the planner's parameters in range and
    /// its field large enough. Every problem is listed, the file named `<NAME>`.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let mut out = self.shape_problems();
        if out.is_empty() {
            out.extend(self.clearance_problems());
            out.extend(self.field_problems());
        }
        if out.is_empty() {
            return Ok(());
        }
        let problems = out.into_iter().map(|message| Problem { line: None, message }).collect();
        Err(ScenarioError::Invalid { file: format!("<{}>", self.name), problems })
    }

    /// The problems [`Scenario::validate`] finds before clearance.
    fn shape_problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.name.chars().any(char::is_control) {
            out.push("the name holds a control character".into());
        }
        let b = self.world.bounds;
        if !(b.min.is_finite() && b.max.is_finite() && b.max.x > b.min.x && b.max.y > b.min.y) {
            out.push("bounds must be finite with max above min".into());
        }
        for (k, o) in self.world.obstacles.iter().enumerate() {
            if o.points.len() < 3 || !o.points.iter().all(|p| p.is_finite()) {
                out.push(format!("obstacle {} needs at least 3 finite points", k + 1));
            } else if let Some((i, j)) = polygon_self_intersection(&o.points) {
                out.push(format!("obstacle {} is self-intersecting: edge {} meets edge {}", k + 1, i + 1, j + 1));
            } else if signed_area2(&o.points).abs() < 1e-12 {
                out.push(format!("obstacle {} has zero area", k + 1));
            }
        }
        for c in &self.robot.configurations {
            for (what, x) in [("half_width", c.half_width), ("half_length", c.half_length), ("speed", c.speed)] {
                if !(x.is_finite() && x > 0.0) {
                    out.push(format!(
                        "configuration '{}': {what} must be a positive finite number, got {}",
                        c.name,
                        num(x)
                    ));
                }
            }
        }
        if self.configurations.is_empty() {
            out.push("no configuration is allowed; name at least one".into());
        }
        for n in &self.configurations {
            if self.robot.get(n).is_none() {
                out.push(format!("unknown configuration '{n}'"));
            }
        }
        if !(self.goal_tolerance.is_finite() && self.goal_tolerance > 0.0) {
            out.push(format!("goal_tolerance must be a positive finite number, got {}", num(self.goal_tolerance)));
        }
        if !self.start_heading.is_finite() {
            out.push(format!("start_heading must be finite, got {}", self.start_heading));
        }
        for (which, p) in [("start", self.start), ("goal", self.goal)] {
            if !(p.is_finite() && b.contains(p) && b.inner_distance(p) > 0.0) {
                out.push(format!("{which} ({}, {}) is outside the bounds", num(p.x), num(p.y)));
            } else if let Some(k) = self.world.obstacles.iter().position(|o| point_in_polygon(p, &o.points)) {
                out.push(format!("{which} ({}, {}) is inside obstacle {}", num(p.x), num(p.y), k + 1));
            }
        }
        out.extend(self.params.problems());
        out
    }

    /// Start and goal clearance against the initial and the narrowest allowed configuration.
    fn clearance_problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        let allowed = self.allowed();
        if let Some(first) = allowed.first() {
            let c = self.world.clearance(self.start);
            if c < first.half_width {
                out.push(format!(
                    "start ({}, {}) has clearance {:.3} m, less than the initial configuration {}'s half-width {} m",
                    self.start.x, self.start.y, c, first.name, first.half_width
                ));
            }
            let narrow = allowed.iter().min_by(|a, b| a.half_width.total_cmp(&b.half_width)).unwrap();
            let c = self.world.clearance(self.goal);
            if c < narrow.half_width {
                out.push(format!(
                    "goal ({}, {}) has clearance {:.3} m, less than the narrowest allowed configuration {}'s half-width {} m",
                    self.goal.x, self.goal.y, c, narrow.name, narrow.half_width
                ));
            }
        }
        out
    }

    /// The planner sees only its field: each step's swept disc must lie inside it.
    fn field_problems(&self) -> Vec<String> {
        let p = &self.params;
        let mut out = Vec::new();
        for c in self.allowed() {
            let reach = c.half_width + p.max_step.min(c.speed * p.dt) + p.safety_margin;
            if reach >= p.sure_sight() {
                out.push(format!(
                    "configuration {}: half-width plus one step ({reach:.2} m) does not fit inside the visibility field's sure sight ({:.2} m); enlarge planner.field_rear / field_width or shorten the step",
                    c.name,
                    p.sure_sight()
                ));
            }
        }
        out
    }

    /// The scenario as a TOML file of the documented format, including its robot.
    pub fn to_toml(&self) -> String {
        let mut s = String::new();
        let q = |x: &str| toml::Value::String(x.to_string()).to_string();
        writeln!(s, "name = {}", q(&self.name)).unwrap();
        if !self.description.is_empty() {
            writeln!(s, "description = {}", q(&self.description)).unwrap();
        }
        let b = &self.world.bounds;
        writeln!(s, "bounds = [{}, {}, {}, {}]", f(b.min.x), f(b.min.y), f(b.max.x), f(b.max.y)).unwrap();
        writeln!(s, "start = [{}, {}]", f(self.start.x), f(self.start.y)).unwrap();
        writeln!(s, "goal = [{}, {}]", f(self.goal.x), f(self.goal.y)).unwrap();
        if self.heading_given {
            writeln!(s, "start_heading = {}", f(self.start_heading)).unwrap();
        }
        let names: Vec<String> = self.configurations.iter().map(|n| q(n)).collect();
        writeln!(s, "configurations = [{}]", names.join(", ")).unwrap();
        writeln!(s, "goal_tolerance = {}", f(self.goal_tolerance)).unwrap();
        for o in &self.world.obstacles {
            writeln!(s, "\n[[obstacles]]").unwrap();
            let pts: Vec<String> = o.points.iter().map(|p| format!("[{}, {}]", f(p.x), f(p.y))).collect();
            writeln!(s, "points = [{}]", pts.join(", ")).unwrap();
        }
        writeln!(s, "\n[robot]").unwrap();
        for c in &self.robot.configurations {
            writeln!(s, "[[robot.configuration]]").unwrap();
            writeln!(s, "name = {}", q(&c.name)).unwrap();
            writeln!(s, "half_width = {}", f(c.half_width)).unwrap();
            writeln!(s, "half_length = {}", f(c.half_length)).unwrap();
            writeln!(s, "speed = {}\n", f(c.speed)).unwrap();
        }
        if let Some(t) = &self.planner_overrides {
            if !t.is_empty() {
                writeln!(s, "[planner]\n{}", toml::to_string(t).unwrap_or_default()).unwrap();
            }
        }
        s
    }
}

/// A float written so that TOML reads it back exactly and as a float.
fn f(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}
