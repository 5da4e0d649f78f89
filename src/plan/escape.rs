//! The way out for a robot parked inside the robot-radius zone of a wall (a start in an
//! `Inflated` cell): the cheapest path through the zone to the nearest free cell, after which
//! planning goes on as usual. Planners never leave a blocked cell by themselves, and a parked
//! robot often stands closer to a wall than its radius (Nav2 users meet this as "start
//! occupied").
//!
//! ```
//! use gridnav::grid::{Cell, CellState, GridSpec, OccupancyGrid};
//! use gridnav::plan::escape;
//! let mut grid = OccupancyGrid::filled(GridSpec::with_size(5, 1, 0.1)?, CellState::Free);
//! grid.set(Cell::new(0, 0), CellState::Occupied);
//! grid.set(Cell::new(1, 0), CellState::Inflated);
//! grid.set(Cell::new(2, 0), CellState::Inflated);
//! let out = escape(&grid, Cell::new(1, 0)).unwrap();
//! assert_eq!(out.cells, [Cell::new(1, 0), Cell::new(2, 0), Cell::new(3, 0)]);
//! assert!((out.length_m - 0.2).abs() < 1e-12);
//! # Ok::<(), gridnav::error::GridError>(())
//! ```

use super::MOVES;
use crate::grid::{Cell, CellState, OccupancyGrid};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A way out of the zone: from the start cell (first) to a free cell (last).
#[derive(Debug, Clone, PartialEq)]
pub struct Escape {
    pub cells: Vec<Cell>,
    /// The length of the polyline through the cells' centres.
    pub length_m: f64,
}

/// The shortest way (octile lengths) from `start` through `Inflated` cells to the nearest
/// `Free` one; a diagonal step needs neither cell beside it to be a wall or unmapped. `None`
/// when no free cell can be reached that way. A start that is already free escapes in zero steps.
pub fn escape(grid: &OccupancyGrid, start: Cell) -> Option<Escape> {
    let spec = *grid.spec();
    let passable =
        |c: Cell| matches!(grid.get(c), CellState::Inflated | CellState::Free | CellState::Unknown);
    let wall = |c: Cell| !passable(c);
    // Straight 1000, diagonal 1414: ties broken the same way every run.
    let mut dist = std::collections::HashMap::new();
    let mut parent: std::collections::HashMap<Cell, Cell> = std::collections::HashMap::new();
    let mut open = BinaryHeap::new();
    dist.insert(start, 0u64);
    open.push(Reverse((0u64, spec.index(start))));
    while let Some(Reverse((d, i))) = open.pop() {
        let at = spec.cell(i);
        if dist.get(&at).is_some_and(|&best| d > best) {
            continue;
        }
        if grid.get(at) == CellState::Free {
            let mut cells = vec![at];
            while let Some(&p) = parent.get(cells.last().expect("not empty")) {
                cells.push(p);
            }
            cells.reverse();
            let length_m =
                cells.windows(2).map(|w| spec.cell_to_world(w[0]).distance(spec.cell_to_world(w[1]))).sum();
            return Some(Escape { cells, length_m });
        }
        if at != start && grid.get(at) != CellState::Inflated {
            continue;
        }
        for &(dc, dr, diagonal) in &MOVES {
            let Some(next) = spec.offset(at, dc, dr) else { continue };
            if wall(next) {
                continue;
            }
            if diagonal {
                let (a, b) = (spec.offset(at, dc, 0), spec.offset(at, 0, dr));
                if a.is_none_or(wall) || b.is_none_or(wall) {
                    continue;
                }
            }
            let nd = d + if diagonal { 1414 } else { 1000 };
            if dist.get(&next).is_none_or(|&best| nd < best) {
                dist.insert(next, nd);
                parent.insert(next, at);
                open.push(Reverse((nd, spec.index(next))));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{DistanceField, GridSpec};

    #[test]
    fn escapes_away_from_the_wall_by_the_shortest_way() {
        // A wall along the bottom row, a robot radius of two cells: the robot at row 1 goes up
        // two rows to the first free one.
        let spec = GridSpec::with_size(7, 6, 0.1).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        for c in 0..7 {
            grid.set(Cell::new(c, 0), CellState::Occupied);
        }
        let field = DistanceField::new(&grid);
        grid.inflate_cells(&field, 0.2);
        let out = escape(&grid, Cell::new(3, 1)).unwrap();
        assert_eq!(out.cells, [Cell::new(3, 1), Cell::new(3, 2), Cell::new(3, 3)], "\n{grid}");
        assert!((out.length_m - 0.2).abs() < 1e-12);
    }

    #[test]
    fn an_enclosed_zone_has_no_way_out() {
        let spec = GridSpec::with_size(3, 3, 1.0).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Occupied);
        grid.set(Cell::new(1, 1), CellState::Inflated);
        assert_eq!(escape(&grid, Cell::new(1, 1)), None);
        grid.set(Cell::new(1, 1), CellState::Free);
        assert_eq!(escape(&grid, Cell::new(1, 1)).unwrap().cells, [Cell::new(1, 1)]);
    }
}
