//! Jump Point Search (Harabor & Grastien, "Online Graph Pruning for Pathfinding on Grid Maps",
//! AAAI 2011), for uniform-cost octile grids where a diagonal move needs both cells beside it
//! free (the Moving AI rule, [`CostModel::Octile`] without corner cutting).
//!
//! A* over jump points: from each node only the "natural" and "forced" neighbours are followed,
//! and each direction is scanned (`jump`) until a cell that has a forced neighbour, the goal, or
//! a wall. Without corner cutting only straight scans find forced neighbours: a cell is a jump
//! point of a horizontal scan when a cell above or below it is free but the one behind that is
//! blocked (it cannot be reached diagonally from behind), and a diagonal scan stops where either
//! of its straight scans finds a jump point. Plans are optimal and equal A*'s cost; the returned
//! cells are the full path, jump points joined by straight and diagonal runs.
//!
//! [`CostModel::Octile`]: super::CostModel::Octile

use super::astar::SearchSpace;
use super::cost::StepCosts;
use super::open_list::Open;
use super::{Plan, Planner};
use crate::error::PlanError;
use crate::grid::{Cell, OccupancyGrid};

/// JPS with its own reusable search space and the bit rows of the last grid it planned on.
#[derive(Debug, Clone, Default)]
pub struct Jps {
    space: SearchSpace,
    bits: Option<Bits>,
}

impl Jps {
    pub fn new() -> Self {
        Self::default()
    }
}

/// Free cells as bits, 64 to a word, row by row, and again column by column (the transpose), so
/// that a straight scan tests 64 cells at a time. Bits beyond the grid are walls.
#[derive(Debug, Clone)]
struct Bits {
    version: (u64, u64),
    rows: BitRows,
    cols: BitRows,
}

#[derive(Debug, Clone)]
struct BitRows {
    /// Cells per line.
    len: i32,
    lines: i32,
    words: usize,
    bits: Vec<u64>,
}

impl BitRows {
    fn empty(len: i32, lines: i32) -> Self {
        let words = (len as usize).div_ceil(64);
        BitRows { len, lines, words, bits: vec![0u64; words * lines as usize] }
    }

    #[inline(always)]
    fn set(&mut self, x: i32, line: i32) {
        self.bits[line as usize * self.words + (x as usize >> 6)] |= 1 << (x & 63);
    }

    /// Word `w` of line `line`; lines outside are walls.
    #[inline(always)]
    fn word(&self, line: i32, w: usize) -> u64 {
        if line < 0 || line >= self.lines || w >= self.words {
            0
        } else {
            self.bits[line as usize * self.words + w]
        }
    }

    #[inline(always)]
    fn free(&self, x: i32, line: i32) -> bool {
        x >= 0 && x < self.len && (self.word(line, x as usize >> 6) >> (x & 63)) & 1 == 1
    }

    /// Scans line `line` from `x` in direction `d` (+1 or -1): the first cell that has a forced
    /// neighbour in an adjacent line (free there, blocked behind it), or `goal_x`, before a wall.
    fn scan(&self, line: i32, x: i32, d: i32, goal_x: Option<i32>) -> Option<i32> {
        if x < 0 || x >= self.len {
            return None;
        }
        let mut w = (x as usize) >> 6;
        let first = (x & 63) as u32;
        loop {
            let here = self.word(line, w);
            let (up, down) = (self.word(line + 1, w), self.word(line - 1, w));
            let stop = if d > 0 {
                // Behind is x - 1: shift up, carrying the previous word's top bit.
                let behind = |cur: u64, prev_line: i32| {
                    (cur << 1) | if w > 0 { self.word(prev_line, w - 1) >> 63 } else { 0 }
                };
                let forced = (up & !behind(up, line + 1)) | (down & !behind(down, line - 1));
                let mask = if w == (x as usize) >> 6 { u64::MAX << first } else { u64::MAX };
                (!here | forced) & mask
            } else {
                let behind = |cur: u64, next_line: i32| (cur >> 1) | (self.word(next_line, w + 1) << 63);
                let forced = (up & !behind(up, line + 1)) | (down & !behind(down, line - 1));
                let mask = if w == (x as usize) >> 6 { u64::MAX >> (63 - first) } else { u64::MAX };
                (!here | forced) & mask
            };
            if stop != 0 {
                let bit = if d > 0 { stop.trailing_zeros() } else { 63 - stop.leading_zeros() };
                let at = (w as i32) * 64 + bit as i32;
                let blocked = (here >> bit) & 1 == 0;
                // The goal, if it lies on the way, comes first.
                if let Some(g) = goal_x
                    && ((d > 0 && g >= x && g <= at) || (d < 0 && g <= x && g >= at))
                    && (g != at || !blocked)
                {
                    return Some(g);
                }
                return if blocked || at < 0 || at >= self.len { None } else { Some(at) };
            }
            // Off the edge with every cell free on the way: only the goal can stop the scan.
            let off_edge = if d > 0 {
                w += 1;
                w >= self.words
            } else if w == 0 {
                true
            } else {
                w -= 1;
                false
            };
            if off_edge {
                return goal_x.filter(|&g| if d > 0 { g >= x && g < self.len } else { g <= x && g >= 0 });
            }
        }
    }
}

/// The grid seen through its bit rows, at signed coordinates (outside is a wall).
struct Walk<'a> {
    bits: &'a Bits,
    goal: (i32, i32),
}

impl Walk<'_> {
    #[inline(always)]
    fn free(&self, x: i32, y: i32) -> bool {
        self.bits.rows.free(x, y)
    }

    /// A horizontal scan along row `y` from `x`.
    #[inline]
    fn scan_x(&self, x: i32, y: i32, dx: i32) -> Option<(i32, i32)> {
        let goal = (self.goal.1 == y).then_some(self.goal.0);
        self.bits.rows.scan(y, x, dx, goal).map(|x| (x, y))
    }

    /// A vertical scan along column `x` from `y` (a horizontal one in the transpose).
    #[inline]
    fn scan_y(&self, x: i32, y: i32, dy: i32) -> Option<(i32, i32)> {
        let goal = (self.goal.0 == x).then_some(self.goal.1);
        self.bits.cols.scan(x, y, dy, goal).map(|y| (x, y))
    }

    /// Scans from (x, y) in direction (dx, dy); the first jump point, if any.
    fn jump(&self, mut x: i32, mut y: i32, dx: i32, dy: i32) -> Option<(i32, i32)> {
        if dy == 0 {
            return self.scan_x(x, y, dx);
        }
        if dx == 0 {
            return self.scan_y(x, y, dy);
        }
        loop {
            if !self.free(x, y) {
                return None;
            }
            if (x, y) == self.goal {
                return Some((x, y));
            }
            if self.scan_x(x + dx, y, dx).is_some() || self.scan_y(x, y + dy, dy).is_some() {
                return Some((x, y));
            }
            if !(self.free(x + dx, y) && self.free(x, y + dy)) {
                return None;
            }
            x += dx;
            y += dy;
        }
    }

    /// The directions to scan from (x, y), reached moving (dx, dy) (zero at the start).
    fn directions(&self, x: i32, y: i32, dx: i32, dy: i32, out: &mut Vec<(i32, i32)>) {
        out.clear();
        if dx == 0 && dy == 0 {
            for (ex, ey) in [(1, 0), (0, 1), (-1, 0), (0, -1)] {
                if self.free(x + ex, y + ey) {
                    out.push((ex, ey));
                }
            }
            for (ex, ey) in [(1, 1), (-1, 1), (-1, -1), (1, -1)] {
                if self.free(x + ex, y) && self.free(x, y + ey) && self.free(x + ex, y + ey) {
                    out.push((ex, ey));
                }
            }
        } else if dx != 0 && dy != 0 {
            let (h, v) = (self.free(x + dx, y), self.free(x, y + dy));
            if v {
                out.push((0, dy));
            }
            if h {
                out.push((dx, 0));
            }
            if h && v && self.free(x + dx, y + dy) {
                out.push((dx, dy));
            }
        } else {
            // Straight: ahead, the two sides, and the diagonals ahead beside free sides.
            let (sx, sy) = (dy, dx); // a perpendicular
            let ahead = self.free(x + dx, y + dy);
            for side in [1, -1] {
                let (px, py) = (sx * side, sy * side);
                if self.free(x + px, y + py) {
                    out.push((px, py));
                    if ahead && self.free(x + dx + px, y + dy + py) {
                        out.push((dx + px, dy + py));
                    }
                }
            }
            if ahead {
                out.push((dx, dy));
            }
        }
    }
}

/// The octile distance in ticks: the exact cost of a straight or diagonal run.
fn octile(dx: u32, dy: u32, ticks: StepCosts<u64>) -> u64 {
    let (big, small) = (dx.max(dy) as u64, dx.min(dy) as u64);
    (big - small) * ticks.straight + small * ticks.diagonal
}

impl Planner for Jps {
    /// Plans under [`CostModel::Octile`](super::CostModel::Octile) without corner cutting,
    /// costs in metres (`r` per straight move).
    fn plan(&mut self, grid: &OccupancyGrid, start: Cell, goal: Cell) -> Result<Plan, PlanError> {
        let spec = *grid.spec();
        let model = super::CostModel::Octile { corner_cutting: false };
        let ticks = model.step_ticks();
        if start == goal {
            return Ok(Plan { cells: vec![start], cost: 0.0, expanded: 0 });
        }
        if grid.is_obstacle(goal) {
            return Err(PlanError::GoalOccupied(goal));
        }
        let g_xy = (goal.col as i32, goal.row as i32);
        if self.bits.as_ref().is_none_or(|b| b.version != grid.version()) {
            // One pass in memory order, filling the rows and their transpose together.
            let (c, r) = (spec.cols() as i32, spec.rows() as i32);
            let (mut rows, mut cols) = (BitRows::empty(c, r), BitRows::empty(r, c));
            for (i, (_, state)) in grid.iter().enumerate() {
                if !state.is_obstacle() {
                    let (x, y) = ((i % c as usize) as i32, (i / c as usize) as i32);
                    rows.set(x, y);
                    cols.set(y, x);
                }
            }
            self.bits = Some(Bits { version: grid.version(), rows, cols });
        }
        let Some(bits) = self.bits.as_ref() else { return Err(PlanError::NoPath) };
        let walk = Walk { bits, goal: g_xy };
        let h = |x: i32, y: i32| octile(x.abs_diff(g_xy.0), y.abs_diff(g_xy.1), ticks);
        let index = |x: i32, y: i32| (y * spec.cols() as i32 + x) as usize;
        let space = &mut self.space;
        space.begin(spec.len());
        let si = spec.index(start);
        space.set(si, 0, u32::MAX);
        space.push_start(Open { f: h(start.col as i32, start.row as i32), g: 0, index: si as u32 });
        let mut expanded = 0;
        let mut dirs = Vec::with_capacity(8);
        let goal_i = spec.index(goal);
        while let Some(Open { f, g, index: ui }) = space.pop() {
            let ui = ui as usize;
            if g > space.g(ui) {
                continue;
            }
            if ui == goal_i {
                let cost = g as f64 * model.tick_value(&spec);
                return Ok(Plan { cells: unfold(space, &spec, goal_i), cost, expanded });
            }
            expanded += 1;
            let (x, y) = ((ui % spec.cols() as usize) as i32, (ui / spec.cols() as usize) as i32);
            let (dx, dy) = match space.parent(ui) {
                u32::MAX => (0, 0),
                p => {
                    let (px, py) = (
                        (p as usize % spec.cols() as usize) as i32,
                        (p as usize / spec.cols() as usize) as i32,
                    );
                    ((x - px).signum(), (y - py).signum())
                }
            };
            walk.directions(x, y, dx, dy, &mut dirs);
            for &(ex, ey) in &dirs {
                let Some((jx, jy)) = walk.jump(x + ex, y + ey, ex, ey) else { continue };
                let ji = index(jx, jy);
                let g_next = g.saturating_add(octile(jx.abs_diff(x), jy.abs_diff(y), ticks));
                if g_next < space.g(ji) {
                    space.set(ji, g_next, ui as u32);
                    space.push(Open { f: g_next.saturating_add(h(jx, jy)), g: g_next, index: ji as u32 }, f);
                }
            }
        }
        Err(PlanError::NoPath)
    }
}

/// The full cell path: jump points from the goal back to the start, joined by straight and
/// diagonal runs.
fn unfold(space: &SearchSpace, spec: &crate::grid::GridSpec, goal: usize) -> Vec<Cell> {
    let mut jumps = vec![goal];
    while let Some(&last) = jumps.last() {
        match space.parent(last) {
            u32::MAX => break,
            p => jumps.push(p as usize),
        }
    }
    jumps.reverse();
    let mut cells = vec![spec.cell(jumps[0])];
    for w in jumps.windows(2) {
        let (a, b) = (spec.cell(w[0]), spec.cell(w[1]));
        let (dx, dy) = ((b.col as i64 - a.col as i64).signum(), (b.row as i64 - a.row as i64).signum());
        let mut at = a;
        while at != b {
            at = Cell::new((at.col as i64 + dx) as u32, (at.row as i64 + dy) as u32);
            cells.push(at);
        }
    }
    cells
}
