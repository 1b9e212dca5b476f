//! The occupancy grid every map format is read into: square cells, each free or an obstacle.

use super::MapError;
use crate::geometry::{Aabb, Vec2};

/// The most cells a map may have (2^26, a 8192 x 8192 map): a larger one is refused before
/// anything of its size is allocated.
pub const MAX_CELLS: usize = 1 << 26;

/// A grid of square cells, rows from the top (row 0 is the top of the map, as in an image
/// and in a MovingAI map), columns from the left.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupancyGrid {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Side of a cell, metres.
    pub cell: f64,
    /// The lower-left corner of the grid (of the bottom row's first cell) in the world, metres.
    pub origin: Vec2,
    /// Whether each cell is an obstacle, row by row from the top (`row * width + col`).
    pub occupied: Vec<bool>,
}

impl OccupancyGrid {
    /// A grid of `width` x `height` free cells; refuses an empty one, one of more than
    /// [`MAX_CELLS`] cells, a cell size that is not positive and finite, or an origin that
    /// is not finite. `file` names the map in the errors.
    pub fn new(width: usize, height: usize, cell: f64, origin: Vec2, file: &str) -> Result<OccupancyGrid, MapError> {
        check_size(width, height, file)?;
        if !(cell.is_finite() && cell > 0.0) {
            return Err(MapError::invalid(file, format!("the cell size must be a positive number, got {cell}")));
        }
        if !origin.is_finite() {
            return Err(MapError::invalid(file, "the origin must be finite numbers"));
        }
        let far = origin + Vec2::new(width as f64 * cell, height as f64 * cell);
        if !far.is_finite() || far.x.abs().max(far.y.abs()).max(origin.x.abs()).max(origin.y.abs()) > 1e9 {
            return Err(MapError::invalid(file, "the map reaches beyond 1e9 m of the origin"));
        }
        Ok(OccupancyGrid { width, height, cell, origin, occupied: vec![false; width * height] })
    }

    /// Whether the cell at `col`, `row` is an obstacle (outside the grid: yes).
    pub fn is_occupied(&self, col: usize, row: usize) -> bool {
        col >= self.width || row >= self.height || self.occupied[row * self.width + col]
    }

    /// The walls of the world: the grid's rectangle.
    pub fn bounds(&self) -> Aabb {
        let size = Vec2::new(self.width as f64 * self.cell, self.height as f64 * self.cell);
        Aabb { min: self.origin, max: self.origin + size }
    }

    /// The centre of the cell at `col`, `row`.
    pub fn centre(&self, col: usize, row: usize) -> Vec2 {
        let y = (self.height - 1 - row.min(self.height - 1)) as f64 + 0.5;
        self.origin + Vec2::new((col as f64 + 0.5) * self.cell, y * self.cell)
    }

    /// The cell (column, row) holding the point `p`, or `None` off the grid (a point on a
    /// border between cells belongs to the cell to its upper right, on the last column or
    /// top row to that one).
    pub fn cell_of(&self, p: Vec2) -> Option<(usize, usize)> {
        let b = self.bounds();
        if !(p.is_finite() && b.contains(p)) {
            return None;
        }
        let c = (((p.x - self.origin.x) / self.cell).floor().max(0.0) as usize).min(self.width - 1);
        let up = (((p.y - self.origin.y) / self.cell).floor().max(0.0) as usize).min(self.height - 1);
        Some((c, self.height - 1 - up))
    }

    /// The number of obstacle cells.
    pub fn occupied_count(&self) -> usize {
        self.occupied.iter().filter(|&&o| o).count()
    }
}

/// Refuses a grid of no cells or of more than [`MAX_CELLS`].
pub(crate) fn check_size(width: usize, height: usize, file: &str) -> Result<(), MapError> {
    if width == 0 || height == 0 {
        return Err(MapError::invalid(file, format!("the map has no cells ({width} x {height})")));
    }
    if width.checked_mul(height).is_none_or(|n| n > MAX_CELLS) {
        return Err(MapError::invalid(
            file,
            format!("the map has {width} x {height} cells, more than the {MAX_CELLS} this tool reads"),
        ));
    }
    Ok(())
}
