//! Jump distances precomputed for every cell (JPS+, Harabor & Grastien, "Improving Jump Point
//! Search", ICAPS 2014), so that a jump is one table read instead of a scan.
//!
//! For each free cell and each of the eight directions the table holds how far a jump from that
//! cell goes: `d > 0` when it stops at a jump point `d` moves away, `d <= 0` when it runs into a
//! wall after `-d` legal moves. Both are found by one dynamic-programming pass per direction, each
//! cell's value from its neighbour's one step further along. The goal is not in the table (it
//! changes with every query); [`JumpTable::jump`] checks whether the goal lies within a jump's
//! reach instead.

use crate::grid::OccupancyGrid;

/// The table entry of a direction (east, north, west, south, then north-east, north-west,
/// south-west, south-east;  `(dx + 1) + 3 (dy + 1)` indexes this).
const SLOT: [usize; 9] = [6, 3, 7, 2, usize::MAX, 0, 5, 1, 4];

#[inline(always)]
fn slot(dx: i32, dy: i32) -> usize {
    SLOT[(dx + 1 + 3 * (dy + 1)) as usize]
}

/// Jump distances of one grid version: 16 bytes per cell.
#[derive(Debug, Clone)]
pub(super) struct JumpTable {
    pub(super) version: (u64, u64),
    /// The mean jump, in cells, over every free cell and direction.
    pub(super) reach: f64,
    cols: i32,
    dist: Vec<[i16; 8]>,
}

/// Free cells with a wall all around, so that the passes need no bounds checks.
struct Padded {
    width: i32,
    free: Vec<bool>,
}

impl Padded {
    fn of(grid: &OccupancyGrid) -> Self {
        let spec = grid.spec();
        let (cols, rows) = (spec.cols() as i32, spec.rows() as i32);
        let width = cols + 2;
        let mut free = vec![false; (width * (rows + 2)) as usize];
        for i in 0..spec.len() {
            let (x, y) = (i as i32 % cols, i as i32 / cols);
            free[((y + 1) * width + x + 1) as usize] = !grid.is_obstacle_at(i);
        }
        Padded { width, free }
    }

    #[inline(always)]
    fn free(&self, x: i32, y: i32) -> bool {
        self.free[((y + 1) * self.width + x + 1) as usize]
    }
}

impl JumpTable {
    /// Whether every distance fits the table's 16-bit entries.
    pub(super) fn fits(grid: &OccupancyGrid) -> bool {
        grid.spec().cols().max(grid.spec().rows()) <= i16::MAX as u32
    }

    /// Two passes over the rows: from the top, where the straight jumps east, west and north and
    /// the diagonals north-east and north-west only need the row above; and from the bottom for
    /// the rest.
    pub(super) fn build(grid: &OccupancyGrid) -> Self {
        debug_assert!(Self::fits(grid));
        let map = Padded::of(grid);
        let (cols, rows) = (grid.spec().cols() as i32, grid.spec().rows() as i32);
        let mut table =
            JumpTable { version: grid.version(), reach: 0.0, cols, dist: vec![[0; 8]; grid.spec().len()] };
        for y in (0..rows).rev() {
            table.straight_row(&map, y, (1, 0));
            table.straight_row(&map, y, (-1, 0));
            table.straight_row(&map, y, (0, 1));
            table.diagonal_row(&map, y, (1, 1));
            table.diagonal_row(&map, y, (-1, 1));
        }
        for y in 0..rows {
            table.straight_row(&map, y, (0, -1));
            table.diagonal_row(&map, y, (1, -1));
            table.diagonal_row(&map, y, (-1, -1));
        }
        let (mut cells, mut sum) = (0u64, 0u64);
        for (i, d) in table.dist.iter().enumerate() {
            if map.free(i as i32 % cols, i as i32 / cols) {
                cells += 1;
                sum += d.iter().map(|v| v.unsigned_abs() as u64).sum::<u64>();
            }
        }
        table.reach = sum as f64 / (8 * cells).max(1) as f64;
        table
    }

    #[inline(always)]
    fn at(&self, x: i32, y: i32) -> &[i16; 8] {
        &self.dist[(y * self.cols + x) as usize]
    }

    /// One step further than the neighbour's distance, keeping its sign.
    #[inline(always)]
    fn extend(next: i16) -> i16 {
        if next > 0 { next + 1 } else { next - 1 }
    }

    /// The straight distances of row `y` in direction `(dx, dy)`. A cell is a jump point of a
    /// straight jump when a cell beside it is free but the one beside the cell before it is not:
    /// without corner cutting, that side cell cannot be reached more cheaply diagonally.
    fn straight_row(&mut self, map: &Padded, y: i32, (dx, dy): (i32, i32)) {
        let k = slot(dx, dy);
        let (px, py) = (dy, dx);
        for i in 0..self.cols {
            // Eastward jumps need the cell to the east done first.
            let x = if dx > 0 { self.cols - 1 - i } else { i };
            if !map.free(x, y) {
                continue;
            }
            let (nx, ny) = (x + dx, y + dy);
            let d = if !map.free(nx, ny) {
                0
            } else if [1, -1]
                .iter()
                .any(|&s| map.free(nx + s * px, ny + s * py) && !map.free(x + s * px, y + s * py))
            {
                1
            } else {
                Self::extend(self.at(nx, ny)[k])
            };
            self.dist[(y * self.cols + x) as usize][k] = d;
        }
    }

    /// The diagonal distances of row `y` in direction `(dx, dy)`: a diagonal jump stops where
    /// either of its straight components would find a jump point.
    fn diagonal_row(&mut self, map: &Padded, y: i32, (dx, dy): (i32, i32)) {
        let (k, kx, ky) = (slot(dx, dy), slot(dx, 0), slot(0, dy));
        for x in 0..self.cols {
            if !map.free(x, y) {
                continue;
            }
            let (nx, ny) = (x + dx, y + dy);
            let d = if !(map.free(nx, y) && map.free(x, ny) && map.free(nx, ny)) {
                0
            } else {
                let next = self.at(nx, ny);
                if next[kx] > 0 || next[ky] > 0 { 1 } else { Self::extend(next[k]) }
            };
            self.dist[(y * self.cols + x) as usize][k] = d;
        }
    }

    /// The successor of free cell `(x, y)` in direction `(dx, dy)`: the goal when the jump
    /// passes it, for a diagonal jump the cell where it meets the goal's row or column (a
    /// straight jump from there may reach the goal), else the jump point, if any.
    #[inline]
    pub(super) fn jump(&self, x: i32, y: i32, dx: i32, dy: i32, goal: (i32, i32)) -> Option<(i32, i32)> {
        let d = self.at(x, y)[slot(dx, dy)] as i32;
        let reach = d.abs();
        // Moves toward the goal along each axis of the direction.
        let (gx, gy) = ((goal.0 - x) * dx, (goal.1 - y) * dy);
        if dx == 0 {
            if goal.0 == x && gy > 0 && gy <= reach {
                return Some(goal);
            }
        } else if dy == 0 {
            if goal.1 == y && gx > 0 && gx <= reach {
                return Some(goal);
            }
        } else if gx > 0 && gy > 0 && gx.min(gy) <= reach {
            let k = gx.min(gy);
            return Some((x + k * dx, y + k * dy));
        }
        (d > 0).then(|| (x + d * dx, y + d * dy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_are_a_permutation_of_the_directions() {
        let directions = [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)];
        for (k, &(dx, dy)) in directions.iter().enumerate() {
            assert_eq!(slot(dx, dy), k);
        }
    }
}
