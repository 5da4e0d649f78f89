//! Jump distances precomputed for every cell (JPS+, Harabor & Grastien, "Improving Jump Point
//! Search", ICAPS 2014), so that a jump is one table read instead of a scan.
//!
//! For each free cell and each of the eight directions the table holds how far a jump from that
//! cell goes: `d > 0` when it stops at a jump point `d` moves away, `d <= 0` when it runs into a
//! wall after `-d` legal moves. Both are found by one dynamic-programming pass per direction, each
//! cell's value from its neighbour's one step further along. The goal is not in the table (it
//! changes with every query): [`JumpTable::sees`] walks the table toward it once per expansion
//! instead, so that a jump is a read and a test.

use crate::grid::OccupancyGrid;

/// The table entry of a direction (east, north, west, south, then north-east, north-west,
/// south-west, south-east;  `(dx + 1) + 3 (dy + 1)` indexes this).
const SLOT: [usize; 9] = [6, 3, 7, 2, usize::MAX, 0, 5, 1, 4];

#[inline(always)]
const fn slot(dx: i32, dy: i32) -> usize {
    SLOT[(dx + 1 + 3 * (dy + 1)) as usize]
}

/// The direction of each slot: `DIRECTION[slot(dx, dy)] == (dx, dy)`.
const DIRECTION: [(i32, i32); 8] = [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)];

/// The slots to jump in from a node, in order: on the stack, like the scans' list of directions,
/// but slots, so that a jump indexes the record without looking its direction's slot up.
#[derive(Debug, Default)]
struct Slots {
    slots: [u8; 8],
    len: usize,
    /// Bit `s` set for each slot `s` held: whether a direction is among them, in one test
    /// (the slice's `contains` went through `memchr`: 0.9 % of maze512-32-0's instructions).
    held: u8,
}

impl Slots {
    #[inline(always)]
    fn push(&mut self, (dx, dy): (i32, i32)) {
        let s = slot(dx, dy);
        self.slots[self.len] = s as u8;
        self.len += 1;
        self.held |= 1 << s;
    }

    #[inline(always)]
    fn holds(&self, s: usize) -> bool {
        self.held & (1 << s) != 0
    }

    #[inline(always)]
    fn as_slice(&self) -> &[u8] {
        &self.slots[..self.len]
    }
}

// The slots by name.
const E: usize = slot(1, 0);
const N: usize = slot(0, 1);
const W: usize = slot(-1, 0);
const S: usize = slot(0, -1);
const NE: usize = slot(1, 1);
const NW: usize = slot(-1, 1);
const SW: usize = slot(-1, -1);
const SE: usize = slot(1, -1);

/// Jump distances of one grid version: 16 bytes per cell.
#[derive(Debug, Clone)]
pub(super) struct JumpTable {
    pub(super) version: (u64, u64),
    /// The mean jump, in cells, over every free cell and direction.
    pub(super) reach: f64,
    cols: i32,
    dist: Vec<[i16; 8]>,
}

/// Free cells, row by row, with a wall all around (row `y`, column `x` at
/// `(y + 1) * (cols + 2) + x + 1`), so that the passes need no bounds checks.
struct Padded {
    free: Vec<bool>,
}

impl Padded {
    fn of(grid: &OccupancyGrid) -> Self {
        let spec = grid.spec();
        let (cols, rows) = (spec.cols() as usize, spec.rows() as usize);
        let width = cols + 2;
        let mut free = vec![false; width * (rows + 2)];
        for (line, costs) in free[width..].chunks_exact_mut(width).zip(grid.costs().chunks_exact(cols)) {
            for (f, &cost) in line[1..].iter_mut().zip(costs) {
                *f = !crate::grid::cost::is_obstacle(cost);
            }
        }
        Padded { free }
    }
}

/// The vertical jump and its two diagonals of row `cur` toward the neighbouring row `next`,
/// whose distances are done: slots `(vertical, its east diagonal, its west diagonal)`; `fc` and
/// `fnext` are the two rows' padded free cells.
fn toward_row(
    cur: &mut [[i16; 8]],
    next: &[[i16; 8]],
    fc: &[bool],
    fnext: &[bool],
    (v, de, dw): (usize, usize, usize),
) {
    let extend = JumpTable::extend;
    // Lengths the compiler can see, so that the reads below need no bounds checks.
    let w = cur.len();
    let (next, fc, fnext) = (&next[..w], &fc[..w + 2], &fnext[..w + 2]);
    for x in 0..w {
        if !fc[x + 1] {
            continue;
        }
        let straight = if !fnext[x + 1] {
            0
        } else if (fnext[x + 2] && !fc[x + 2]) || (fnext[x] && !fc[x]) {
            1
        } else {
            extend(next[x][v])
        };
        let east = if !(fc[x + 2] && fnext[x + 1] && fnext[x + 2]) {
            0
        } else {
            let n = &next[x + 1];
            if n[E] > 0 || n[v] > 0 { 1 } else { extend(n[de]) }
        };
        let west = if !(fc[x] && fnext[x + 1] && fnext[x]) {
            0
        } else {
            let n = &next[x - 1];
            if n[W] > 0 || n[v] > 0 { 1 } else { extend(n[dw]) }
        };
        let c = &mut cur[x];
        (c[v], c[de], c[dw]) = (straight, east, west);
    }
}

impl JumpTable {
    /// Whether every distance fits the table's 16-bit entries.
    pub(super) fn fits(grid: &OccupancyGrid) -> bool {
        grid.spec().cols().max(grid.spec().rows()) <= i16::MAX as u32
    }

    /// Two passes over the rows: from the top, where the straight jumps east, west and north and
    /// the diagonals north-east and north-west only need the row above; and from the bottom for
    /// the rest. A straight jump stops at a cell beside which a cell is free but the one beside
    /// the cell before it is not (without corner cutting, that side cell cannot be reached more
    /// cheaply diagonally); a diagonal jump stops where either of its straight components would
    /// find a jump point. Each pass works on row slices, the neighbour's distance of a
    /// horizontal jump carried in a register: built by one generic pass per direction, with
    /// the index arithmetic and bounds checks of every read, the table took as long as a third
    /// of 32room_000's queries.
    pub(super) fn build(grid: &OccupancyGrid) -> Self {
        debug_assert!(Self::fits(grid));
        let map = Padded::of(grid);
        let (cols, rows) = (grid.spec().cols() as usize, grid.spec().rows() as usize);
        let width = cols + 2;
        // Padded row `y` (-1 ..= rows): cell x at index x + 1.
        let line = |y: usize| &map.free[y * width..(y + 1) * width];
        let mut dist = vec![[0i16; 8]; cols * rows];
        let edge = vec![[0i16; 8]; cols];
        let extend = Self::extend;
        for y in (0..rows).rev() {
            let (lower, upper) = dist.split_at_mut((y + 1) * cols);
            let cur = &mut lower[y * cols..];
            let above: &[[i16; 8]] = if y + 1 < rows { &upper[..cols] } else { &edge };
            let (fa, fc, fb) = (line(y + 2), line(y + 1), line(y));
            let mut next = 0;
            for x in (0..cols).rev() {
                let d = if !fc[x + 2] {
                    0
                } else if (fa[x + 2] && !fa[x + 1]) || (fb[x + 2] && !fb[x + 1]) {
                    1
                } else {
                    extend(next)
                };
                next = if fc[x + 1] { d } else { 0 };
                cur[x][E] = next;
            }
            let mut next = 0;
            for x in 0..cols {
                let d = if !fc[x] {
                    0
                } else if (fa[x] && !fa[x + 1]) || (fb[x] && !fb[x + 1]) {
                    1
                } else {
                    extend(next)
                };
                next = if fc[x + 1] { d } else { 0 };
                cur[x][W] = next;
            }
            toward_row(cur, above, fc, fa, (N, NE, NW));
        }
        for y in 0..rows {
            let (lower, upper) = dist.split_at_mut(y * cols);
            let cur = &mut upper[..cols];
            let below: &[[i16; 8]] = if y > 0 { &lower[(y - 1) * cols..] } else { &edge };
            let (fc, fb) = (line(y + 1), line(y));
            toward_row(cur, below, fc, fb, (S, SE, SW));
        }
        // A blocked cell's distances are all 0, so the sum runs over every cell without a test
        // (in vector registers: the test per cell made this sum 5 % of the build on arena).
        let cells = map.free.iter().filter(|&&f| f).count() as u64;
        // In blocks of 4,096 cells, whose sum fits a u32 (8 x 4,096 x 32,767 < 2^32).
        let sum: u64 = dist
            .chunks(1 << 12)
            .map(|block| block.as_flattened().iter().map(|v| v.unsigned_abs() as u32).sum::<u32>() as u64)
            .sum();
        let reach = sum as f64 / (8 * cells).max(1) as f64;
        JumpTable { version: grid.version(), reach, cols: cols as i32, dist }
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

    /// Hands `found` the successors of free cell `(x, y)`, reached moving `(dx, dy)` (zero at
    /// the start): only the goal when it is in sight along one of the directions to jump in
    /// (any path through the other successors is no shorter, and the search ends with it),
    /// else the jump points. Everything from the cell's one record: a direction's first move
    /// is legal where its distance is not 0, which answers for the cells around as well.
    #[inline]
    pub(super) fn successors(
        &self,
        x: i32,
        y: i32,
        (dx, dy): (i32, i32),
        goal: (i32, i32),
        found: &mut impl FnMut(i32, i32),
    ) {
        let record = *self.at(x, y);
        let mut dirs = Slots::default();
        directions(&record, dx, dy, &mut dirs);
        if dirs.holds(slot((goal.0 - x).signum(), (goal.1 - y).signum())) && self.sees(x, y, goal) {
            found(goal.0, goal.1);
            return;
        }
        for &s in dirs.as_slice() {
            let d = record[s as usize] as i32;
            if d <= 0 {
                // A wall within reach (the directions' first moves are legal, so d < 0).
                continue;
            }
            let (ex, ey) = DIRECTION[s as usize];
            let (jx, jy) = (x + d * ex, y + d * ey);
            if ex != 0 && ey != 0 {
                self.ray(jx, jy, ex, ey, found);
            } else {
                found(jx, jy);
            }
        }
    }

    /// Walks a diagonal ray in direction `(dx, dy)` from its first turning point `(x, y)` on,
    /// handing `found` the jump points that its turning points' straight jumps stop at, the
    /// horizontal one first. The turning points are not queued ("jps2": see the module).
    #[inline]
    fn ray(&self, x: i32, y: i32, dx: i32, dy: i32, found: &mut impl FnMut(i32, i32)) {
        let (diagonal, horizontal, vertical) = (slot(dx, dy), slot(dx, 0), slot(0, dy));
        let (mut tx, mut ty) = (x, y);
        loop {
            // One of its straight jumps, or both, stops at a jump point.
            let record = self.at(tx, ty);
            let (h, v, d) = (record[horizontal] as i32, record[vertical] as i32, record[diagonal] as i32);
            if h > 0 {
                found(tx + h * dx, ty);
            }
            if v > 0 {
                found(tx, ty + v * dy);
            }
            if d <= 0 {
                return;
            }
            (tx, ty) = (tx + d * dx, ty + d * dy);
        }
    }

    /// Whether `goal` is in sight of free cell `(x, y)`: reached by the octile run toward it,
    /// diagonal moves first (through any turning points) and then straight ones with no jump
    /// point before it. That run is the one way to the goal that JPS's canonical order lets a
    /// node's successors take, so when it is open the goal is the only successor worth queueing
    /// (warthog's `jump_target`). A jump point on the straight part leaves the goal to be found
    /// from there, as the search always did: two paths of one cost can differ in shape, and
    /// this keeps the plans it returned.
    fn sees(&self, x: i32, y: i32, goal: (i32, i32)) -> bool {
        let (gx, gy) = (goal.0 - x, goal.1 - y);
        let (sx, sy) = (gx.signum(), gy.signum());
        let k = gx.abs().min(gy.abs());
        // The diagonal part, jump by jump, until a jump reaches `k` or a wall stops it short.
        let (mut cx, mut cy, mut left) = (x, y, k);
        while left > 0 {
            let d = self.at(cx, cy)[slot(sx, sy)] as i32;
            if d <= 0 && -d < left {
                return false;
            }
            left -= d.abs();
            (cx, cy) = (cx + d * sx, cy + d * sy);
        }
        let rest = gx.abs().max(gy.abs()) - k;
        let (ax, ay) = if gx.abs() > gy.abs() { (sx, 0) } else { (0, sy) };
        rest == 0 || self.at(x + k * sx, y + k * sy)[slot(ax, ay)].unsigned_abs() as i32 >= rest
    }
}

/// The directions to jump in from a free cell reached moving `(dx, dy)` (zero at the start),
/// from the cell's record, in the order the scans' `Walk::directions` finds them by the
/// grid's bits (the order decides which of two plans of one cost a search returns). A legal
/// first move stands for the cells it needs free: a straight one for the cell ahead, a
/// diagonal one for that cell and the two beside it. So a straight arrival's side is forced
/// when its straight move is legal and the diagonal move back past it is not: the cell behind
/// the node is free (the node was reached through it), so the cell behind the side is blocked.
///
/// One arm per arrival, each with its direction as constants: the slots are then constants
/// too, where looking them up had been a ninth of the instructions on maze512-32-0.
#[inline(always)]
fn directions(record: &[i16; 8], dx: i32, dy: i32, out: &mut Slots) {
    match (dx, dy) {
        // Every legal first move, in slot order (straight ones first).
        (0, 0) => DIRECTION.iter().zip(record).filter(|&(_, &d)| d != 0).for_each(|(&e, _)| out.push(e)),
        (1, 1) => after_diagonal(record, 1, 1, out),
        (-1, 1) => after_diagonal(record, -1, 1, out),
        (-1, -1) => after_diagonal(record, -1, -1, out),
        (1, -1) => after_diagonal(record, 1, -1, out),
        (1, 0) => after_straight(record, 1, 0, out),
        (0, 1) => after_straight(record, 0, 1, out),
        (-1, 0) => after_straight(record, -1, 0, out),
        _ => after_straight(record, 0, -1, out),
    }
}

#[inline(always)]
fn after_diagonal(record: &[i16; 8], dx: i32, dy: i32, out: &mut Slots) {
    for (ex, ey) in [(0, dy), (dx, 0), (dx, dy)] {
        if record[slot(ex, ey)] != 0 {
            out.push((ex, ey));
        }
    }
}

#[inline(always)]
fn after_straight(record: &[i16; 8], dx: i32, dy: i32, out: &mut Slots) {
    let legal = |ex: i32, ey: i32| record[slot(ex, ey)] != 0;
    let (sx, sy) = (dy, dx); // a perpendicular
    for side in [1, -1] {
        let (px, py) = (sx * side, sy * side);
        if legal(px, py) && !legal(px - dx, py - dy) {
            out.push((px, py));
            if legal(dx + px, dy + py) {
                out.push((dx + px, dy + py));
            }
        }
    }
    if legal(dx, dy) {
        out.push((dx, dy));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distances by walking each jump cell by cell, as the table defines them.
    fn walked(free: &dyn Fn(i32, i32) -> bool, x: i32, y: i32, dx: i32, dy: i32) -> i16 {
        let (mut cx, mut cy, mut k) = (x, y, 0);
        loop {
            let (nx, ny) = (cx + dx, cy + dy);
            let legal = free(nx, ny) && (dx == 0 || dy == 0 || (free(nx, cy) && free(cx, ny)));
            if !legal {
                return -k;
            }
            k += 1;
            let stops = if dx == 0 || dy == 0 {
                let (px, py) = (dy, dx);
                [1, -1].iter().any(|&s| free(nx + s * px, ny + s * py) && !free(cx + s * px, cy + s * py))
            } else {
                walked(free, nx, ny, dx, 0) > 0 || walked(free, nx, ny, 0, dy) > 0
            };
            if stops {
                return k;
            }
            (cx, cy) = (nx, ny);
        }
    }

    #[test]
    fn the_table_holds_the_walked_jump_distances() {
        use crate::grid::{Cell, CellState, GridSpec};
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let directions = [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)];
        for (cols, rows) in [(1, 1), (1, 9), (9, 1), (2, 2), (13, 7), (40, 33), (70, 5)] {
            for density in [0, 10, 30, 60] {
                let spec = GridSpec::with_size(cols, rows, 1.0).unwrap();
                let mut grid = OccupancyGrid::filled(spec, CellState::Free);
                for i in 0..spec.len() {
                    if rng.random_range(0..100) < density {
                        grid.set(spec.cell(i), CellState::Occupied);
                    }
                }
                let free = |x: i32, y: i32| {
                    x >= 0
                        && y >= 0
                        && x < cols as i32
                        && y < rows as i32
                        && !grid.is_obstacle(Cell::new(x as u32, y as u32))
                };
                let table = JumpTable::build(&grid);
                let (mut free_cells, mut sum) = (0u64, 0u64);
                for y in 0..rows as i32 {
                    for x in 0..cols as i32 {
                        free_cells += free(x, y) as u64;
                        for &(dx, dy) in directions.iter().filter(|_| free(x, y)) {
                            let d = walked(&free, x, y, dx, dy);
                            sum += d.unsigned_abs() as u64;
                            assert_eq!(
                                table.at(x, y)[slot(dx, dy)],
                                d,
                                "{cols}x{rows} density {density}: ({x}, {y}) toward ({dx}, {dy})\n{grid}"
                            );
                        }
                    }
                }
                // The mean jump over the free cells, though the table sums over every cell.
                assert_eq!(table.reach, sum as f64 / (8 * free_cells).max(1) as f64);
            }
        }
    }

    #[test]
    fn slots_are_a_permutation_of_the_directions() {
        let directions = [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)];
        for (k, &(dx, dy)) in directions.iter().enumerate() {
            assert_eq!(slot(dx, dy), k);
        }
    }
}
