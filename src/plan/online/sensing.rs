//! What the robot learns where it stands: the true map's cells within a sensing radius.

use crate::grid::{Cell, CellState, OccupancyGrid};

/// What one look showed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sensed {
    /// Every cell seen for the first time (what a replay draws as it becomes known).
    pub new: Vec<Cell>,
    /// Those whose cost is not the prior they were planned with (on a binary map: the cells that
    /// became obstacles), the only changes a planner needs to hear about.
    pub changed: Vec<Cell>,
}

/// Copies into `known` the true cost of every cell within Chebyshev distance `radius` of `at`
/// (radius 1: the cell and its 8 neighbours) that it had not seen yet.
pub fn sense(truth: &OccupancyGrid, known: &mut OccupancyGrid, at: Cell, radius: u32) -> Sensed {
    let spec = *truth.spec();
    let r = radius as i64;
    // Clipped to the grid first: a huge radius costs the grid's size, not the radius squared.
    let (c0, c1) = ((at.col as i64 - r).max(0), (at.col as i64 + r).min(spec.cols() as i64 - 1));
    let (r0, r1) = ((at.row as i64 - r).max(0), (at.row as i64 + r).min(spec.rows() as i64 - 1));
    // Room for the whole window (grown push by push, `new` cost a look at radius 5 on set B a
    // quarter of its instructions), up to 32 x 32 cells: a look over a whole large grid, most
    // of it seen before, does not reserve megabytes each time.
    let window = ((c1 - c0 + 1) * (r1 - r0 + 1)).max(0) as usize;
    let mut seen = Sensed { new: Vec::with_capacity(window.min(1024)), changed: Vec::new() };
    for row in r0..=r1 {
        for col in c0..=c1 {
            let cell = Cell::new(col as u32, row as u32);
            if known.get(cell) != CellState::Unknown {
                continue;
            }
            let (before, now) = (known.cost(cell), truth.cost(cell));
            known.set_cost(cell, now);
            seen.new.push(cell);
            if now != before {
                seen.changed.push(cell);
            }
        }
    }
    seen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridSpec;

    #[test]
    fn senses_the_eight_neighbours_and_reports_only_new_obstacles() {
        let spec = GridSpec::with_size(5, 5, 1.0).unwrap();
        let mut truth = OccupancyGrid::filled(spec, CellState::Free);
        truth.set(Cell::new(2, 3), CellState::Occupied);
        truth.set(Cell::new(4, 4), CellState::Occupied);
        let mut known = OccupancyGrid::filled(spec, CellState::Unknown);
        let first = sense(&truth, &mut known, Cell::new(2, 2), 1);
        assert_eq!(first.changed, vec![Cell::new(2, 3)]);
        assert_eq!(first.new.len(), 9);
        assert_eq!(known.count(CellState::Unknown), 25 - 9);
        assert_eq!(sense(&truth, &mut known, Cell::new(2, 2), 1), Sensed::default(), "seen before");
        let all = sense(&truth, &mut known, Cell::new(0, 0), 4);
        assert_eq!((all.changed, all.new.len()), (vec![Cell::new(4, 4)], 25 - 9));
    }
}
