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

/// JPS with its own reusable search space.
#[derive(Debug, Clone, Default)]
pub struct Jps {
    space: SearchSpace,
}

impl Jps {
    pub fn new() -> Self {
        Self::default()
    }
}

/// The grid seen as walkable cells at signed coordinates (outside is a wall).
struct Walk<'a> {
    grid: &'a OccupancyGrid,
    cols: i32,
    rows: i32,
}

impl Walk<'_> {
    #[inline(always)]
    fn free(&self, x: i32, y: i32) -> bool {
        x >= 0
            && y >= 0
            && x < self.cols
            && y < self.rows
            && !self.grid.at((y * self.cols + x) as usize).is_obstacle()
    }

    /// Scans from (x, y) in direction (dx, dy); the first jump point, if any.
    fn jump(&self, mut x: i32, mut y: i32, dx: i32, dy: i32, goal: (i32, i32)) -> Option<(i32, i32)> {
        loop {
            if !self.free(x, y) {
                return None;
            }
            if (x, y) == goal {
                return Some((x, y));
            }
            if dx != 0 && dy != 0 {
                if self.jump(x + dx, y, dx, 0, goal).is_some() || self.jump(x, y + dy, 0, dy, goal).is_some()
                {
                    return Some((x, y));
                }
                if !(self.free(x + dx, y) && self.free(x, y + dy)) {
                    return None;
                }
            } else if dx != 0 {
                if (self.free(x, y - 1) && !self.free(x - dx, y - 1))
                    || (self.free(x, y + 1) && !self.free(x - dx, y + 1))
                {
                    return Some((x, y));
                }
            } else if (self.free(x - 1, y) && !self.free(x - 1, y - dy))
                || (self.free(x + 1, y) && !self.free(x + 1, y - dy))
            {
                return Some((x, y));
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
        let walk = Walk { grid, cols: spec.cols() as i32, rows: spec.rows() as i32 };
        let g_xy = (goal.col as i32, goal.row as i32);
        let h = |x: i32, y: i32| octile(x.abs_diff(g_xy.0), y.abs_diff(g_xy.1), ticks);
        let index = |x: i32, y: i32| (y * walk.cols + x) as usize;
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
            let (dx, dy) = match space.parent[ui] {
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
                let Some((jx, jy)) = walk.jump(x + ex, y + ey, ex, ey, g_xy) else { continue };
                let ji = index(jx, jy);
                let g_next = g + octile(jx.abs_diff(x), jy.abs_diff(y), ticks);
                if g_next < space.g(ji) {
                    space.set(ji, g_next, ui as u32);
                    space.push(Open { f: g_next + h(jx, jy), g: g_next, index: ji as u32 }, f);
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
        match space.parent[last] {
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
