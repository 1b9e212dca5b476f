//! A loaded map: its grid and the world of its traced polygons (the scenarios on it are
//! built in `scenario::maps`).

use super::{load_movingai, load_ros, polygons, MapError, OccupancyGrid, ScenQuery};
use crate::geometry::{Aabb, Vec2};
use crate::world::robot::Robot;
use crate::world::{Obstacle, World};
use std::path::Path;

/// Default simplification tolerance of a MovingAI map, cells: below half a cell, so that
/// no free cell's centre (where the queries are) is covered.
pub const DEFAULT_TOLERANCE_MOVINGAI: f64 = 0.2;

/// Default simplification tolerance of a ROS map, cells: one cell (5 cm at the usual
/// resolution) straightens the staircases of a scanned wall.
pub const DEFAULT_TOLERANCE_ROS: f64 = 1.0;

/// The format of a map file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapKind {
    /// A ROS map_server YAML and its image.
    Ros,
    /// A MovingAI `.map`.
    MovingAi,
}

/// How a map is read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MapOptions {
    /// Unknown cells (ROS maps) are free instead of obstacles.
    pub unknown_free: bool,
    /// Side of a MovingAI cell, metres (default 1); a ROS map's YAML gives its own.
    pub cell_size: Option<f64>,
    /// Simplification tolerance, cells (default [`DEFAULT_TOLERANCE_MOVINGAI`] or
    /// [`DEFAULT_TOLERANCE_ROS`]); 0 keeps the cell outlines exactly.
    pub tolerance: Option<f64>,
}

/// A map read and traced.
#[derive(Clone, Debug)]
pub struct Map {
    /// The file, as given.
    pub file: String,
    /// Its name: the file's name without the extension.
    pub name: String,
    /// The format.
    pub kind: MapKind,
    /// The cells.
    pub grid: OccupancyGrid,
    /// The world: the grid's rectangle as walls, the traced polygons as obstacles.
    pub world: World,
}

/// The format `path` names by its extension: `.yaml` / `.yml` (ROS) or `.map` (MovingAI).
pub fn is_map_path(path: &Path) -> Option<MapKind> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("yaml" | "yml") => Some(MapKind::Ros),
        Some("map") => Some(MapKind::MovingAi),
        _ => None,
    }
}

/// Reads the map at `path` (format by extension, see [`is_map_path`]) and traces its world.
pub fn load_map(path: &Path, opts: &MapOptions) -> Result<Map, MapError> {
    let file = path.display().to_string();
    let kind = is_map_path(path)
        .ok_or_else(|| MapError::invalid(&file, "not a map: expected a ROS map YAML (.yaml) or a MovingAI .map"))?;
    let tolerance = opts.tolerance.unwrap_or(match kind {
        MapKind::Ros => DEFAULT_TOLERANCE_ROS,
        MapKind::MovingAi => DEFAULT_TOLERANCE_MOVINGAI,
    });
    if !(tolerance.is_finite() && (0.0..=10.0).contains(&tolerance)) {
        return Err(MapError::invalid(
            &file,
            format!("the simplification tolerance must be 0 to 10 cells, got {tolerance}"),
        ));
    }
    let grid = match kind {
        MapKind::Ros => {
            if opts.cell_size.is_some() {
                return Err(MapError::invalid(
                    &file,
                    "a cell size applies to MovingAI maps: the YAML gives the resolution",
                ));
            }
            load_ros(path, opts.unknown_free)?
        }
        MapKind::MovingAi => load_movingai(path, opts.cell_size.unwrap_or(1.0))?,
    };
    let obstacles = polygons(&grid, tolerance).into_iter().map(Obstacle::new).collect();
    let world = World::new(grid.bounds(), obstacles);
    // a ROS map is often `NAME/map.yaml`: then the folder names it
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "map".into());
    let folder = path.parent().and_then(|d| d.file_name()).map(|d| d.to_string_lossy().into_owned());
    let name = match folder {
        Some(d) if stem == "map" && !d.is_empty() => d,
        _ => stem,
    };
    let name: String = name.chars().filter(|c| !c.is_control()).collect();
    Ok(Map { file, name, kind, grid, world })
}

fn fmt_point(p: Vec2) -> String {
    format!("({}, {})", p.x, p.y)
}

fn fmt_bounds(b: &Aabb) -> String {
    format!("[{}, {}, {}, {}]", b.min.x, b.min.y, b.max.x, b.max.y)
}

impl Map {
    /// Checks that `p` is on the map and in a free cell; `which` names it.
    pub(crate) fn check_point(&self, which: &str, p: Vec2) -> Result<(), MapError> {
        let Some((c, r)) = self.grid.cell_of(p) else {
            let b = self.grid.bounds();
            return Err(MapError::invalid(
                &self.file,
                format!("{which} {} is off the map {}", fmt_point(p), fmt_bounds(&b)),
            ));
        };
        if self.grid.is_occupied(c, r) {
            return Err(MapError::invalid(
                &self.file,
                format!("{which} {} is in an occupied cell (column {c}, row {r} from the top)", fmt_point(p)),
            ));
        }
        Ok(())
    }

    /// Two free points for a scenario when none are given: the cell centres nearest the
    /// lower-left and the upper-right corner (in scan order) that are clear enough for
    /// every configuration of `robot`'s default selection; `None` when no such pair is
    /// found among the first 20 000 free cells tried from each end.
    pub fn free_points(&self, robot: &Robot) -> Option<(Vec2, Vec2)> {
        let need =
            robot.default_selection().iter().filter_map(|n| robot.get(n)).map(|c| c.half_width).fold(0.0, f64::max)
                + 1e-6;
        let (w, h) = (self.grid.width, self.grid.height);
        let clear = |k: usize| {
            let (c, r) = (k % w, h - 1 - k / w);
            let p = self.grid.centre(c, r);
            (!self.grid.is_occupied(c, r) && self.world.clearance(p) >= need).then_some(p)
        };
        let tries = 20_000;
        let free = |k: &usize| {
            let (c, r) = (k % w, h - 1 - k / w);
            !self.grid.is_occupied(c, r)
        };
        let a = (0..w * h).filter(free).take(tries).find_map(clear)?;
        let b = (0..w * h).rev().filter(free).take(tries).find_map(clear)?;
        (a != b).then_some((a, b))
    }

    /// The optimal length of query `q` in metres: its length in cells times the cell size.
    pub fn optimal_metres(&self, q: &ScenQuery) -> f64 {
        q.optimal * self.grid.cell
    }
}
