//! The flags of a run on a map (ROS map YAML or MovingAI .map), shared by `plan`, `verify`,
//! `check` and `convert`, and the loading of a scenario from a map or a scenario file.

use anyhow::Context;
use shapeshift::geometry::Vec2;
use shapeshift::scenario::Scenario;
use shapeshift::world::maps::{self, Map, MapKind, MapOptions};
use shapeshift::world::robot::Robot;
use std::path::{Path, PathBuf};

/// `--unknown` values.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum UnknownArg {
    /// Unknown cells are obstacles (the default).
    Obstacle,
    /// Unknown cells are free.
    Free,
}

/// Map flags.
#[derive(clap::Args, Clone, Default)]
pub struct MapArgs {
    /// Map only: the start, metres in the map's frame.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Map only: the goal, metres in the map's frame.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    pub goal: Option<String>,
    /// MovingAI map only: take the start and goal from this .scen file (with --query).
    #[arg(long, value_name = "FILE")]
    pub scen: Option<PathBuf>,
    /// MovingAI map only: the query of --scen, counted from 0.
    #[arg(long, value_name = "K")]
    pub query: Option<usize>,
    /// MovingAI map only: the side of a cell, metres (default 1).
    #[arg(long, value_name = "S")]
    pub cell_size: Option<f64>,
    /// ROS map only: whether unknown cells are obstacles (default) or free.
    #[arg(long, value_enum, value_name = "obstacle|free")]
    pub unknown: Option<UnknownArg>,
    /// Map only: the robot, from a TOML file with a [robot] table as in scenario files
    /// (default: the default robot).
    #[arg(long, value_name = "FILE")]
    pub robot: Option<PathBuf>,
    /// Map only: how far the traced outlines may be straightened, in cells (default 0.2 on
    /// MovingAI maps, 1 on ROS maps; 0: the exact cell outlines).
    #[arg(long, value_name = "CELLS")]
    pub simplify: Option<f64>,
}

impl MapArgs {
    /// Whether any map flag is given.
    fn any(&self) -> bool {
        self.start.is_some()
            || self.goal.is_some()
            || self.scen.is_some()
            || self.query.is_some()
            || self.cell_size.is_some()
            || self.unknown.is_some()
            || self.robot.is_some()
            || self.simplify.is_some()
    }

    /// The map options of these flags.
    pub fn options(&self) -> MapOptions {
        MapOptions {
            unknown_free: self.unknown == Some(UnknownArg::Free),
            cell_size: self.cell_size,
            tolerance: self.simplify,
        }
    }

    /// The robot of `--robot`, or the default one.
    pub fn robot(&self) -> anyhow::Result<Robot> {
        Ok(match &self.robot {
            Some(p) => Scenario::robot_from_file(p)?,
            None => Robot::default(),
        })
    }
}

/// `X,Y` as a point; `flag` names it in the error.
pub fn parse_point(s: &str, flag: &str) -> anyhow::Result<Vec2> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let nums: Option<Vec<f64>> = parts.iter().map(|p| p.parse::<f64>().ok().filter(|v| v.is_finite())).collect();
    match nums.as_deref() {
        Some(&[x, y]) if parts.len() == 2 => Ok(Vec2::new(x, y)),
        _ => anyhow::bail!("{flag} {s}: expected X,Y (two finite numbers, metres)"),
    }
}

/// Loads the map `path` with the flags' options (checking the flags that do not fit it).
pub fn load_map(path: &Path, a: &MapArgs) -> anyhow::Result<Map> {
    let kind = maps::is_map_path(path);
    if kind == Some(MapKind::Ros) && (a.scen.is_some() || a.query.is_some() || a.cell_size.is_some()) {
        anyhow::bail!("{}: --scen, --query and --cell-size apply to MovingAI maps (.map) only", path.display());
    }
    if kind == Some(MapKind::MovingAi) && a.unknown.is_some() {
        anyhow::bail!(
            "{}: --unknown applies to ROS maps (.yaml) only: a MovingAI map has no unknown cells",
            path.display()
        );
    }
    Ok(maps::load_map(path, &a.options())?)
}

/// The queries of the `.scen` file `scen`, checked against `map`.
pub fn load_queries(scen: &Path, map: &Map) -> anyhow::Result<Vec<maps::ScenQuery>> {
    let q = maps::load_scen(scen)?;
    maps::check_scen(&q, &scen.display().to_string(), Path::new(&map.file), &map.grid)?;
    Ok(q)
}

/// The scenario of a run on `map` from the flags: `--start`/`--goal` or `--scen`/`--query`;
/// `None` when neither is given.
pub fn map_scenario(map: &Map, a: &MapArgs) -> anyhow::Result<Option<Scenario>> {
    let robot = a.robot()?;
    match (&a.start, &a.goal, &a.scen, a.query) {
        (None, None, None, None) => Ok(None),
        (Some(s), Some(g), None, None) => {
            let (s, g) = (parse_point(s, "--start")?, parse_point(g, "--goal")?);
            Ok(Some(map.scenario(&map.name, s, g, robot)?))
        }
        (None, None, Some(scen), Some(k)) => {
            let queries = load_queries(scen, map)?;
            let q = queries.get(k).with_context(|| {
                format!(
                    "{}: query {k} is out of range: the file has {} queries (0 to {})",
                    scen.display(),
                    queries.len(),
                    queries.len().saturating_sub(1)
                )
            })?;
            Ok(Some(map.query_scenario(q, k, robot)?))
        }
        _ => {
            anyhow::bail!("{}: a run on a map needs --start X,Y and --goal X,Y, or --scen FILE and --query K", map.file)
        }
    }
}

/// A built-in scenario, a scenario file, or a map with the map flags; `--configs` applied.
pub fn load_any(name: &str, a: &MapArgs, configs: Option<&str>) -> anyhow::Result<Scenario> {
    let path = Path::new(name);
    if maps::is_map_path(path).is_none() {
        if a.any() {
            anyhow::bail!(
                "{name}: --start, --goal, --scen, --query, --cell-size, --unknown, --robot and --simplify apply to maps (.yaml, .map) only"
            );
        }
        return super::load_scenario(name, configs);
    }
    let map = load_map(path, a)?;
    let sc = map_scenario(&map, a)?.with_context(|| {
        format!("{name}: a run on a map needs --start X,Y and --goal X,Y, or --scen FILE and --query K")
    })?;
    match configs {
        Some(list) => {
            let names: Vec<String> = list.split(',').map(|s| s.trim().to_string()).collect();
            sc.with_configurations(&names).map_err(|e| anyhow::anyhow!("--configs {list}: {e}"))
        }
        None => Ok(sc),
    }
}
