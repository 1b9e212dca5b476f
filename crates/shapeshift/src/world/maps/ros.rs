//! ROS map_server maps: the YAML (flat `key: value` lines) and its PGM or PNG image.
//!
//! With `p = (255 - v) / 255` for a grey level `v` (`v / 255` when `negate` is 1), a cell
//! is occupied when `p > occupied_thresh`, free when `p < free_thresh`, else unknown
//! (trinary mode). Scale mode keeps the in-between cells as occupancy probabilities
//! (`1 + 98 (p - free) / (occupied - free)` per cent, as map_server does): an obstacle from
//! 50 % on; a transparent pixel in between is unknown. Raw mode takes the grey level as the
//! occupancy in per cent (0..=100; above 100, as 255 = -1, unknown), with the same
//! thresholds, and ignores `negate`. Unknown cells are obstacles unless asked otherwise.

use super::{image::load_image, MapError, OccupancyGrid};
use crate::geometry::Vec2;
use std::path::{Path, PathBuf};

/// How map_server reads grey levels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RosMode {
    /// Occupied, free or unknown by the thresholds.
    Trinary,
    /// In-between cells keep a probability.
    Scale,
    /// The grey level is the occupancy in per cent.
    Raw,
}

/// The fields of a map YAML.
#[derive(Clone, Debug, PartialEq)]
pub struct RosMapMeta {
    /// The image, resolved against the YAML's folder.
    pub image: PathBuf,
    /// Metres per cell.
    pub resolution: f64,
    /// Pose of the lower-left pixel: x, y, yaw (yaw must be 0).
    pub origin: [f64; 3],
    /// Whether white is occupied.
    pub negate: bool,
    /// Occupied above this probability.
    pub occupied_thresh: f64,
    /// Free below this probability.
    pub free_thresh: f64,
    /// How grey levels are read (default trinary).
    pub mode: RosMode,
}

/// The largest map YAML read, bytes.
const MAX_YAML_BYTES: u64 = 1 << 20;

/// One value of the flat YAML: a scalar (quotes removed) or a flow list of scalars.
enum Value {
    Scalar(String),
    List(Vec<String>),
}

fn unquote(s: &str) -> String {
    let s = s.trim();
    for q in ['"', '\''] {
        if s.len() >= 2 && s.starts_with(q) && s.ends_with(q) {
            return s[1..s.len() - 1].to_string();
        }
    }
    s.to_string()
}

/// Removes a ` #` comment (outside quotes) from a line.
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    let mut prev_space = true;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), _) if c == q => quote = None,
            (None, '#') if prev_space => return &line[..i],
            _ => {}
        }
        prev_space = c.is_whitespace();
    }
    line
}

/// Parses the flat YAML into (line, key, value) entries.
fn parse_lines(text: &str, file: &str) -> Result<Vec<(usize, String, Value)>, MapError> {
    let mut out: Vec<(usize, String, Value)> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let n = i + 1;
        let line = strip_comment(raw).trim_end();
        if line.trim().is_empty() || line.trim() == "---" || line.trim() == "..." {
            continue;
        }
        if line.starts_with(char::is_whitespace) {
            return Err(MapError::at(file, n, "indented line: a map YAML has one `key: value` a line"));
        }
        let Some((key, value)) = line.split_once(':') else {
            return Err(MapError::at(file, n, format!("expected `key: value`, got {:?}", line.trim())));
        };
        let key = key.trim().to_string();
        let v = value.trim();
        if out.iter().any(|(_, k, _)| *k == key) {
            return Err(MapError::at(file, n, format!("{key} is given twice")));
        }
        let value = if let Some(inner) = v.strip_prefix('[') {
            let inner = inner
                .strip_suffix(']')
                .ok_or_else(|| MapError::at(file, n, format!("{key}: a list must end with ] on the same line")))?;
            Value::List(inner.split(',').map(unquote).collect())
        } else if v.is_empty() {
            return Err(MapError::at(file, n, format!("{key} has no value")));
        } else {
            Value::Scalar(unquote(v))
        };
        out.push((n, key, value));
    }
    Ok(out)
}

fn number(key: &str, v: &str, line: usize, file: &str) -> Result<f64, MapError> {
    match v.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(MapError::at(file, line, format!("{key} must be a finite number, got {v:?}"))),
    }
}

/// Reads and checks the map YAML at `path` (not yet its image).
pub fn read_yaml(path: &Path) -> Result<RosMapMeta, MapError> {
    let file = path.display().to_string();
    let text = super::error::read_text(path, MAX_YAML_BYTES)?;
    parse_yaml(&text, &file, path.parent().unwrap_or(Path::new("")))
}

/// Parses and checks map YAML text (`file` names it in errors); the image's path is taken
/// relative to `dir`, the YAML's folder (not read here).
pub fn parse_yaml(text: &str, file: &str, dir: &Path) -> Result<RosMapMeta, MapError> {
    let file = file.to_string();
    let entries = parse_lines(text, &file)?;
    let mut image = None;
    let (mut resolution, mut origin, mut negate) = (None, None, false);
    let (mut occ, mut free, mut mode) = (None, None, RosMode::Trinary);
    for (n, key, value) in &entries {
        let (n, f) = (*n, file.as_str());
        let scalar = |v: &Value| match v {
            Value::Scalar(s) => Ok(s.clone()),
            Value::List(_) => Err(MapError::at(f, n, format!("{key} must be a single value, not a list"))),
        };
        match key.as_str() {
            "image" => image = Some(scalar(value)?),
            "resolution" => resolution = Some((number(key, &scalar(value)?, n, f)?, n)),
            "origin" => match value {
                Value::List(items) if items.len() == 3 => {
                    let mut o = [0.0; 3];
                    for (k, s) in items.iter().enumerate() {
                        o[k] = number("origin", s, n, f)?;
                    }
                    origin = Some((o, n));
                }
                _ => return Err(MapError::at(f, n, "origin must be a list [x, y, yaw]")),
            },
            "negate" => {
                negate = match scalar(value)?.as_str() {
                    "0" | "false" | "False" => false,
                    "1" | "true" | "True" => true,
                    v => return Err(MapError::at(f, n, format!("negate must be 0 or 1, got {v:?}"))),
                }
            }
            "occupied_thresh" => occ = Some((number(key, &scalar(value)?, n, f)?, n)),
            "free_thresh" => free = Some((number(key, &scalar(value)?, n, f)?, n)),
            "mode" => {
                mode = match scalar(value)?.as_str() {
                    "trinary" => RosMode::Trinary,
                    "scale" => RosMode::Scale,
                    "raw" => RosMode::Raw,
                    v => return Err(MapError::at(f, n, format!("unknown mode {v:?}: expected trinary, scale or raw"))),
                }
            }
            _ => return Err(MapError::at(f, n, format!("unknown key {key:?} in a map YAML"))),
        }
    }
    let missing = |k: &str| MapError::invalid(&file, format!("{k} is missing"));
    let image = image.ok_or_else(|| missing("image"))?;
    let (resolution, rl) = resolution.ok_or_else(|| missing("resolution"))?;
    let (origin, ol) = origin.ok_or_else(|| missing("origin"))?;
    let (occupied_thresh, occ_l) = occ.ok_or_else(|| missing("occupied_thresh"))?;
    let (free_thresh, free_l) = free.ok_or_else(|| missing("free_thresh"))?;
    if resolution <= 0.0 {
        return Err(MapError::at(&file, rl, format!("resolution must be positive, got {resolution}")));
    }
    if origin[2] != 0.0 {
        return Err(MapError::at(
            &file,
            ol,
            format!("origin yaw {} is not 0: rotated maps are not supported", origin[2]),
        ));
    }
    for (k, v, l) in [("occupied_thresh", occupied_thresh, occ_l), ("free_thresh", free_thresh, free_l)] {
        if !(0.0..=1.0).contains(&v) {
            return Err(MapError::at(&file, l, format!("{k} must be between 0 and 1, got {v}")));
        }
    }
    if free_thresh >= occupied_thresh {
        return Err(MapError::at(
            &file,
            free_l,
            format!("free_thresh {free_thresh} must be below occupied_thresh {occupied_thresh}"),
        ));
    }
    Ok(RosMapMeta { image: dir.join(image), resolution, origin, negate, occupied_thresh, free_thresh, mode })
}

/// What one pixel is: `Some(true)` occupied, `Some(false)` free, `None` unknown.
fn classify(m: &RosMapMeta, grey: u8, alpha: u8) -> Option<bool> {
    if m.mode == RosMode::Raw {
        let p = grey as f64 / 100.0;
        return if grey > 100 {
            None
        } else if p > m.occupied_thresh {
            Some(true)
        } else if p < m.free_thresh {
            Some(false)
        } else {
            None
        };
    }
    let v = if m.negate { 255 - grey } else { grey };
    let p = (255 - v) as f64 / 255.0;
    if p > m.occupied_thresh {
        Some(true)
    } else if p < m.free_thresh {
        Some(false)
    } else if m.mode == RosMode::Trinary || alpha < 255 {
        None
    } else {
        let percent = 1.0 + 98.0 * (p - m.free_thresh) / (m.occupied_thresh - m.free_thresh);
        Some(percent >= 50.0)
    }
}

/// Loads the map YAML at `path` and its image into a grid in the map's frame (metres,
/// the origin the YAML's). Unknown cells are obstacles unless `unknown_free`.
pub fn load_ros(path: &Path, unknown_free: bool) -> Result<OccupancyGrid, MapError> {
    let meta = read_yaml(path)?;
    let img = load_image(&meta.image)?;
    let file = path.display().to_string();
    let origin = Vec2::new(meta.origin[0], meta.origin[1]);
    let mut grid = OccupancyGrid::new(img.width, img.height, meta.resolution, origin, &file)?;
    for (i, cell) in grid.occupied.iter_mut().enumerate() {
        let a = img.alpha.as_ref().map_or(255, |a| a[i]);
        *cell = classify(&meta, img.grey[i], a).unwrap_or(!unknown_free);
    }
    Ok(grid)
}
