//! MovingAI grid benchmarks: `.map` files (`.` and `G` passable; `@`, `O`, `T`, `S`, `W`
//! blocked) and `.scen` query files.
//!
//! Coordinates: cell (x, y) of the formats is column x, row y from the top. The world has
//! y up: the map's rectangle is `[0, 0, width * cell, height * cell]` and the centre of cell
//! (x, y) is `((x + 0.5) cell, (height - 1 - y + 0.5) cell)`. Starts and goals are cell centres.

use super::{MapError, OccupancyGrid};
use crate::geometry::Vec2;
use std::path::Path;

/// The largest `.map` or `.scen` file read, bytes.
const MAX_TEXT_BYTES: u64 = 128 << 20;

/// Reads the header line `key N` at line `n`.
fn header_value(line: Option<&str>, key: &str, n: usize, file: &str) -> Result<usize, MapError> {
    let l = line.ok_or_else(|| MapError::at(file, n, format!("truncated header: expected `{key} N`")))?;
    let mut w = l.split_whitespace();
    match (w.next(), w.next().and_then(|v| v.parse::<usize>().ok()), w.next()) {
        (Some(k), Some(v), None) if k == key => Ok(v),
        _ => Err(MapError::at(file, n, format!("bad header: expected `{key} N`, got {:?}", l.trim()))),
    }
}

/// Reads the `.map` file at `path` into a grid of cells of `cell` metres, lower-left at (0, 0).
pub fn load_movingai(path: &Path, cell: f64) -> Result<OccupancyGrid, MapError> {
    let file = path.display().to_string();
    let text = super::error::read_text(path, MAX_TEXT_BYTES)?;
    parse_map(&text, cell, &file)
}

/// Parses `.map` text.
pub fn parse_map(text: &str, cell: f64, file: &str) -> Result<OccupancyGrid, MapError> {
    let mut lines = text.lines().map(|l| l.strip_suffix('\r').unwrap_or(l));
    match lines.next() {
        Some(l) if l.split_whitespace().collect::<Vec<_>>() == ["type", "octile"] => {}
        l => {
            return Err(MapError::at(file, 1, format!("bad header: expected `type octile`, got {:?}", l.unwrap_or(""))))
        }
    }
    let height = header_value(lines.next(), "height", 2, file)?;
    let width = header_value(lines.next(), "width", 3, file)?;
    match lines.next() {
        Some(l) if l.trim() == "map" => {}
        l => return Err(MapError::at(file, 4, format!("bad header: expected `map`, got {:?}", l.unwrap_or("")))),
    }
    let mut grid = OccupancyGrid::new(width, height, cell, Vec2::new(0.0, 0.0), file)?;
    for row in 0..height {
        let n = row + 5;
        let l = lines
            .next()
            .ok_or_else(|| MapError::at(file, n, format!("truncated map: {row} of {height} rows")))?
            .as_bytes();
        if l.len() != width {
            return Err(MapError::at(
                file,
                n,
                format!("row {row} has {} cells, the header says width {width}", l.len()),
            ));
        }
        for (col, &c) in l.iter().enumerate() {
            grid.occupied[row * width + col] = match c {
                b'.' | b'G' => false,
                b'@' | b'O' | b'T' | b'S' | b'W' => true,
                _ => {
                    let ch = String::from_utf8_lossy(&l[col..(col + 1)]).into_owned();
                    return Err(MapError::at(file, n, format!("unknown terrain {ch:?} at column {col}")));
                }
            };
        }
    }
    if let Some((k, _)) = lines.enumerate().find(|(_, l)| !l.trim().is_empty()) {
        return Err(MapError::at(file, height + 5 + k, format!("more rows than the header's height {height}")));
    }
    Ok(grid)
}

/// One query of a `.scen` file.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenQuery {
    /// The bucket.
    pub bucket: u32,
    /// The map the query is for, as the file names it.
    pub map: String,
    /// The map's width and height, as the file gives them.
    pub map_size: (usize, usize),
    /// Start cell: column, row from the top.
    pub start: (usize, usize),
    /// Goal cell.
    pub goal: (usize, usize),
    /// The optimal 8-connected length, in cells.
    pub optimal: f64,
    /// Its line in the file.
    pub line: usize,
}

/// Reads the `.scen` file at `path`.
pub fn load_scen(path: &Path) -> Result<Vec<ScenQuery>, MapError> {
    let file = path.display().to_string();
    let text = super::error::read_text(path, MAX_TEXT_BYTES)?;
    parse_scen(&text, &file)
}

/// Parses `.scen` text.
pub fn parse_scen(text: &str, file: &str) -> Result<Vec<ScenQuery>, MapError> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, l)) if matches!(l.split_whitespace().collect::<Vec<_>>()[..], ["version", "1" | "1.0"]) => {}
        l => {
            let got = l.map(|(_, l)| l).unwrap_or("");
            return Err(MapError::at(file, 1, format!("bad header: expected `version 1`, got {got:?}")));
        }
    }
    let mut out = Vec::new();
    for (i, l) in lines {
        let l = l.strip_suffix('\r').unwrap_or(l);
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split('\t').collect();
        if f.len() != 9 {
            return Err(MapError::at(file, i + 1, format!("expected 9 tab-separated fields, got {}", f.len())));
        }
        let int = |k: usize, what: &str| {
            f[k].trim()
                .parse::<usize>()
                .map_err(|_| MapError::at(file, i + 1, format!("{what} {:?} is not a whole number", f[k])))
        };
        let optimal = match f[8].trim().parse::<f64>() {
            Ok(v) if v.is_finite() && v >= 0.0 => v,
            _ => return Err(MapError::at(file, i + 1, format!("optimal length {:?} is not a number", f[8]))),
        };
        out.push(ScenQuery {
            bucket: int(0, "bucket")? as u32,
            map: f[1].trim().to_string(),
            map_size: (int(2, "map width")?, int(3, "map height")?),
            start: (int(4, "start x")?, int(5, "start y")?),
            goal: (int(6, "goal x")?, int(7, "goal y")?),
            optimal,
            line: i + 1,
        });
    }
    Ok(out)
}

/// Checks that every query of `queries` (from `scen_file`) is for the map `map_file` of
/// `grid`'s size: the map's file name and its size must match.
pub fn check_scen(
    queries: &[ScenQuery],
    scen_file: &str,
    map_file: &Path,
    grid: &OccupancyGrid,
) -> Result<(), MapError> {
    let name = map_file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    for (k, q) in queries.iter().enumerate() {
        let theirs = q.map.rsplit(['/', '\\']).next().unwrap_or("");
        if theirs != name {
            return Err(MapError::at(scen_file, q.line, format!("query {k} is for map {:?}, not {name}", q.map)));
        }
        if q.map_size != (grid.width, grid.height) {
            return Err(MapError::at(
                scen_file,
                q.line,
                format!(
                    "query {k} gives the map as {} x {}, {name} is {} x {}",
                    q.map_size.0, q.map_size.1, grid.width, grid.height
                ),
            ));
        }
    }
    Ok(())
}
