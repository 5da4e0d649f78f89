//! Obstacle inflation: which cells a point obstacle occupies once grown by a radius.
//!
//! With radius 0 a point occupies the one cell containing it. With radius `rho > 0` it occupies
//! every cell whose *interior* meets the interior of the inflated shape, so a shape that only
//! touches a cell's edge leaves that cell free.

use super::{CellState, OccupancyGrid};
use crate::error::GridError;
use crate::geometry::Point;
use serde::{Deserialize, Serialize};

/// The shape a point obstacle is grown into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InflationShape {
    /// The axis-aligned square of half-side `rho`: the study's shape and the default, because it
    /// is the conservative one (it covers the disc).
    #[default]
    Square,
    /// The disc of radius `rho`: the true clearance of a round robot of radius `rho`.
    Disc,
}

/// How far obstacles are grown, and into which shape.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inflation {
    /// Metres, >= 0.
    radius_m: f64,
    shape: InflationShape,
}

impl Inflation {
    pub const NONE: Inflation = Inflation { radius_m: 0.0, shape: InflationShape::Square };

    pub fn new(radius_m: f64, shape: InflationShape) -> Result<Self, GridError> {
        if !(radius_m.is_finite() && radius_m >= 0.0) {
            return Err(GridError::BadInflation(radius_m));
        }
        Ok(Inflation { radius_m, shape })
    }

    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    pub fn shape(&self) -> InflationShape {
        self.shape
    }

    /// Marks the cells that the obstacle at `p` occupies: its own cell `Occupied`, the others
    /// `Inflated` (never downgrading an `Occupied` one). Parts outside the grid are dropped.
    pub(crate) fn mark(&self, grid: &mut OccupancyGrid, p: Point) {
        let spec = *grid.spec();
        if let Some(own) = spec.world_to_cell(p) {
            grid.set(own, CellState::Occupied);
        }
        let rho = self.radius_m;
        if rho == 0.0 {
            return;
        }
        // Cell k's open interval (k, k + 1) meets the open interval (lo, hi) iff k + 1 > lo and
        // k < hi, so k runs from floor(lo) to ceil(hi) - 1 (lo and hi snapped to integers).
        let span = |lo: f64, hi: f64, n: u32| {
            let first = lo.floor().max(0.0);
            let last = (hi.ceil() - 1.0).min(n as f64 - 1.0);
            (first as i64, last as i64)
        };
        let (c0, c1) = span(spec.col_coord(p.x - rho), spec.col_coord(p.x + rho), spec.cols());
        let (r0, r1) = span(spec.row_coord(p.y - rho), spec.row_coord(p.y + rho), spec.rows());
        let r = spec.cell_m();
        let b = spec.bounds();
        for row in r0..=r1 {
            for col in c0..=c1 {
                let cell = super::Cell::new(col as u32, row as u32);
                let inside = match self.shape {
                    InflationShape::Square => true,
                    InflationShape::Disc => {
                        // The closed cell's nearest point to p lies strictly inside the disc.
                        let x0 = b.xmin + col as f64 * r;
                        let y0 = b.ymin + row as f64 * r;
                        let dx = (x0 - p.x).max(0.0).max(p.x - (x0 + r));
                        let dy = (y0 - p.y).max(0.0).max(p.y - (y0 + r));
                        let d2 = dx * dx + dy * dy;
                        d2 < rho * rho * (1.0 - 1e-9)
                    }
                };
                if inside && grid.get(cell) != CellState::Occupied {
                    grid.set(cell, CellState::Inflated);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Cell, GridSpec};

    fn grid(points: &[Point], rho: f64, shape: InflationShape) -> OccupancyGrid {
        let spec = GridSpec::with_size(10, 10, 0.1).unwrap();
        OccupancyGrid::from_points(spec, points, Inflation::new(rho, shape).unwrap())
    }

    #[test]
    fn no_inflation_marks_only_the_containing_cell() {
        let g = grid(&[Point::new(0.55, 0.55)], 0.0, InflationShape::Square);
        assert_eq!(g.count(CellState::Occupied), 1);
        assert_eq!(g.count(CellState::Inflated), 0);
        assert_eq!(g.get(Cell::new(5, 5)), CellState::Occupied);
    }

    #[test]
    fn square_at_a_cell_centre_covers_a_block() {
        // Centre (0.55, 0.55), rho 0.1: the square (0.45, 0.65)^2 meets cells 4..=6.
        let g = grid(&[Point::new(0.55, 0.55)], 0.1, InflationShape::Square);
        assert_eq!(g.count(CellState::Occupied) + g.count(CellState::Inflated), 9, "\n{g}");
    }

    #[test]
    fn a_shape_that_only_touches_an_edge_leaves_the_cell_free() {
        // Landmark on a cell corner (0.5, 0.5), rho 0.1: the open square (0.4, 0.6)^2 meets
        // exactly the four cells around the corner, not the ones whose edges it touches.
        let g = grid(&[Point::new(0.5, 0.5)], 0.1, InflationShape::Square);
        assert_eq!(g.count(CellState::Occupied) + g.count(CellState::Inflated), 4, "\n{g}");
        assert_eq!(g.get(Cell::new(5, 5)), CellState::Occupied);
    }

    #[test]
    fn disc_drops_the_corners_the_square_keeps() {
        // Centre of cell (5,5), rho 0.15: square covers 3x3, disc too (corner cells are at
        // distance sqrt(2)*0.05 = 0.07 < 0.15). With rho 0.25, square 5x5 but the disc misses the
        // four outer corners (distance sqrt(2)*0.15 = 0.21 < 0.25 keeps them)... so use rho 0.2:
        // corner cells (3,3) nearest point (0.4, 0.4), distance 0.2121 > 0.2.
        let p = [Point::new(0.55, 0.55)];
        let sq = grid(&p, 0.2, InflationShape::Square);
        let disc = grid(&p, 0.2, InflationShape::Disc);
        let blocked = |g: &OccupancyGrid| g.iter().filter(|(_, s)| s.is_obstacle()).count();
        assert_eq!(blocked(&sq), 25, "\n{sq}");
        assert_eq!(blocked(&disc), 21, "\n{disc}");
        assert!(!disc.is_obstacle(Cell::new(3, 3)));
        assert!(disc.is_obstacle(Cell::new(3, 5)));
    }

    #[test]
    fn inflation_is_clipped_at_the_map_border() {
        let g = grid(&[Point::new(0.02, 0.98)], 0.3, InflationShape::Square);
        // x in (-0.28, 0.32): cols 0..=3; y in (0.68, 1.28): rows 6..=9.
        assert_eq!(g.iter().filter(|(_, s)| s.is_obstacle()).count(), 16, "\n{g}");
        assert_eq!(g.get(Cell::new(0, 9)), CellState::Occupied);
    }

    #[test]
    fn a_landmark_just_outside_still_inflates_into_the_grid() {
        let g = grid(&[Point::new(-0.05, 0.55)], 0.1, InflationShape::Square);
        assert_eq!(g.count(CellState::Occupied), 0);
        // x in (-0.15, 0.05): col 0; y in (0.45, 0.65): rows 4..=6.
        assert_eq!(g.count(CellState::Inflated), 3, "\n{g}");
    }

    #[test]
    fn bad_radius_is_an_error() {
        assert!(Inflation::new(-0.1, InflationShape::Disc).is_err());
        assert!(Inflation::new(f64::NAN, InflationShape::Disc).is_err());
    }
}
