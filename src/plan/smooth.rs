//! Line-of-sight thinning: a grid path's cell centres with every cell dropped that a straight
//! segment can skip without crossing an obstacle cell (the any-angle post-process of Theta*-style
//! planners), so that a 0.1 m grid no longer means 0.1 m waypoints.
//!
//! ```
//! use gridnav::grid::{Cell, CellState, GridSpec, OccupancyGrid};
//! use gridnav::plan::smooth::thin;
//! let grid = OccupancyGrid::filled(GridSpec::with_size(6, 3, 1.0)?, CellState::Free);
//! let path: Vec<Cell> = (0..6).map(|c| Cell::new(c, 1)).collect();
//! assert_eq!(thin(&grid, &path), [Cell::new(0, 1), Cell::new(5, 1)]);
//! # Ok::<(), gridnav::error::GridError>(())
//! ```

use crate::grid::{Cell, OccupancyGrid};

/// Whether the segment between two cell centres stays off obstacle cells: every cell whose
/// interior the segment crosses (a supercover walk, corners included) is free and sensed (a
/// straight line through space the robot has not seen yet could cross anything).
pub fn line_of_sight(grid: &OccupancyGrid, a: Cell, b: Cell) -> bool {
    let (mut x, mut y) = (a.col as i64, a.row as i64);
    let (x1, y1) = (b.col as i64, b.row as i64);
    let (dx, dy) = ((x1 - x).abs(), (y1 - y).abs());
    let (sx, sy) = ((x1 - x).signum(), (y1 - y).signum());
    let blocked = |x: i64, y: i64| {
        let c = Cell::new(x as u32, y as u32);
        grid.is_obstacle(c) || !grid.is_sensed(c)
    };
    // Edges crossed so far along x and y; the next one comes first whose crossing, at
    // (2 e + 1) / (2 d) of the way, is the nearer.
    let (mut ex, mut ey) = (0i64, 0i64);
    while (x, y) != (x1, y1) {
        if blocked(x, y) {
            return false;
        }
        let tx = (2 * ex + 1) * dy;
        let ty = (2 * ey + 1) * dx;
        if dy == 0 || (dx != 0 && tx < ty) {
            x += sx;
            ex += 1;
        } else if dx == 0 || ty < tx {
            y += sy;
            ey += 1;
        } else {
            // Through a corner exactly: both cells beside it must be free.
            if blocked(x + sx, y) || blocked(x, y + sy) {
                return false;
            }
            x += sx;
            y += sy;
            ex += 1;
            ey += 1;
        }
    }
    !blocked(x1, y1)
}

/// The path's cells with those dropped that line of sight skips: the first and the last are
/// kept, and a cell is kept where the segment from the last kept one to the cell after it would
/// cross an obstacle cell.
pub fn thin(grid: &OccupancyGrid, cells: &[Cell]) -> Vec<Cell> {
    let Some(&first) = cells.first() else { return Vec::new() };
    let mut kept = vec![first];
    let mut anchor = first;
    for k in 1..cells.len() {
        let next = cells.get(k + 1);
        if let Some(&n) = next
            && line_of_sight(grid, anchor, n)
        {
            continue;
        }
        anchor = cells[k];
        kept.push(anchor);
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CellState, GridSpec};

    #[test]
    fn a_wall_keeps_the_corner_of_the_way_round() {
        // A wall at column 2, rows 0-2: the path goes up, across above it, and down.
        let spec = GridSpec::with_size(5, 5, 1.0).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        for r in 0..3 {
            grid.set(Cell::new(2, r), CellState::Occupied);
        }
        let path = [(0, 0), (1, 1), (1, 2), (1, 3), (2, 3), (3, 3), (3, 2), (3, 1), (4, 0)]
            .map(|(c, r)| Cell::new(c, r));
        let thinned = thin(&grid, &path);
        assert_eq!(thinned.first(), Some(&Cell::new(0, 0)));
        assert_eq!(thinned.last(), Some(&Cell::new(4, 0)));
        assert!(thinned.len() < path.len(), "{thinned:?}");
        for w in thinned.windows(2) {
            assert!(line_of_sight(&grid, w[0], w[1]), "{:?} to {:?} crosses the wall", w[0], w[1]);
        }
        assert!(!line_of_sight(&grid, Cell::new(0, 0), Cell::new(4, 0)));
        // Through a corner between two blocked cells: no sight.
        let mut g = OccupancyGrid::filled(spec, CellState::Free);
        g.set(Cell::new(1, 0), CellState::Occupied);
        g.set(Cell::new(0, 1), CellState::Occupied);
        assert!(!line_of_sight(&g, Cell::new(0, 0), Cell::new(1, 1)));
        assert!(line_of_sight(&g, Cell::new(2, 2), Cell::new(4, 4)));
    }
}
