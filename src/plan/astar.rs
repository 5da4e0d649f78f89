//! A* (Hart, Nilsson & Raphael, 1968) over flat per-cell arrays with a bucket open list.
//!
//! The search state lives in flat per-cell arrays reused between queries, each cell's record its
//! `g` alone: a query sets back only the cells the one before it reached, and no node is ever
//! allocated. Costs are integer ticks
//! ([`TICKS`](super::cost::TICKS)), so a successor whose `f` equals the node just expanded is
//! exactly a minimum of the open list: it goes on a short stack and is expanded next without
//! passing through the buckets, a ring of them sized to the dearest step
//! ([`open_list`](super::open_list)).

use super::cost::Neighbours;
use super::floor::GoalFloor;
use super::open_list::{Open, OpenList};
use super::{CostModel, Heuristic, MOVES, Plan, Planner};
use crate::error::PlanError;
use crate::grid::{Cell, OccupancyGrid};

/// A*'s search state, reusable across queries on grids of any size. A cell's record is its `g`
/// alone, `u64::MAX` until reached, so that the 3 x 3 block an expansion reads is three rows of
/// 24 bytes with no test of a stamp (JPS's records keep a generation stamp and a parent beside
/// each `g`, 16 bytes: callgrind, `AStar::plan` on every query of den312d 88.17 -> 81.19 M
/// instructions, lak303d 2,278.7 -> 2,068.9 M). The move that reached a cell is a byte of its
/// own, and the cells a search reached are listed, to be set back to unreached when the next
/// one begins.
#[derive(Debug, Default, Clone)]
struct Records {
    g: Vec<u64>,
    /// The move into each reached cell (its index `k` in [`MOVES`]), with [`EXPANDED`] set once
    /// the cell is expanded; the start's is [`START`]. Read only for cells this search reached.
    came_by: Vec<u8>,
    /// The cells this search reached, in its first `reached_count` slots (one slot spare, written
    /// and not counted when a reached cell improves).
    reached: Vec<u32>,
    reached_count: usize,
    open: OpenList,
    /// A found path's cells, goal first.
    trail: Vec<Cell>,
}

/// [`Records::came_by`]'s flag of an expanded cell.
const EXPANDED: u8 = 0x80;
/// [`Records::came_by`] of the start, which no move reached.
const START: u8 = 8;

impl Records {
    /// Starts a search over `cells` cells whose dearest step costs `step` ticks.
    fn begin(&mut self, cells: usize, step: u64) {
        if self.g.len() == cells {
            for &i in &self.reached[..self.reached_count] {
                self.g[i as usize] = u64::MAX;
            }
        } else {
            self.g = vec![u64::MAX; cells];
            self.came_by = vec![0; cells];
            self.reached = vec![0; cells + 1];
        }
        self.reached_count = 0;
        // With a consistent heuristic a successor's f exceeds the minimum by at most two steps.
        self.open.clear(step.saturating_mul(2));
    }

    /// The cell's cost so far, `u64::MAX` if this search has not reached it.
    #[inline(always)]
    fn g(&self, i: usize) -> u64 {
        self.g[i]
    }

    /// Records a cheaper way to a cell, by move `k` (or [`START`]); it is open again if it was
    /// expanded.
    #[inline(always)]
    fn set(&mut self, i: usize, g: u64, k: u8) {
        let first = self.g[i] == u64::MAX;
        self.reached[self.reached_count] = i as u32;
        self.reached_count += first as usize;
        self.g[i] = g;
        self.came_by[i] = k;
    }

    /// Marks a reached cell expanded; false when it already was (its entry was a stale
    /// duplicate, left in the open list when a cheaper one was pushed).
    #[inline(always)]
    fn expand(&mut self, i: usize) -> bool {
        let came_by = &mut self.came_by[i];
        let fresh = *came_by & EXPANDED == 0;
        *came_by |= EXPANDED;
        fresh
    }

    /// The cells from the start to the reached cell `to`: one walk back by the moves into `trail`,
    /// each cell the one after it less its move, so no index is divided (walked twice with a
    /// division a cell, the path was an eighth of arena's A* time).
    fn path(&mut self, spec: &crate::grid::GridSpec, to: usize) -> Vec<Cell> {
        let offsets = super::cost::move_offsets(spec.cols() as usize);
        let trail = &mut self.trail;
        trail.clear();
        let (mut at, mut cell) = (to, spec.cell(to));
        trail.push(cell);
        loop {
            let k = self.came_by[at] & !EXPANDED;
            if k == START {
                break;
            }
            let (dc, dr, _) = MOVES[k as usize];
            cell = Cell::new(cell.col.wrapping_add_signed(-dc), cell.row.wrapping_add_signed(-dr));
            at = at.wrapping_add_signed(-offsets[k as usize]);
            trail.push(cell);
        }
        trail.iter().rev().copied().collect()
    }

    /// Queues a node; `f_min` is the `f` of the node being expanded (the open list's minimum).
    /// One found while expanding a neighbour of it has its neighbours' records brought toward
    /// the cache when it ties with the node being expanded: it is then expanded next, or nearly,
    /// and its rows above and below are far from the rows in use. The grid's rows around it too
    /// (`cells`, a byte per cell), which its expansion reads first.
    #[inline(always)]
    fn push_near(&mut self, entry: Open, f_min: u64, cols: usize, cells: &[u8]) {
        if entry.f <= f_min {
            let i = entry.index as usize;
            let (above, below) = (i.wrapping_add(cols), i.wrapping_sub(cols));
            prefetch(self.g.as_ptr().wrapping_add(below));
            prefetch(self.g.as_ptr().wrapping_add(above));
            prefetch(cells.as_ptr().wrapping_add(below));
            prefetch(cells.as_ptr().wrapping_add(above));
        }
        self.open.push(entry, f_min);
    }

    /// Which of the eight moves out of the cell at `i`, away from the grid's edges, reach their
    /// neighbour for less than its `g` (bit `k` of [`MOVES`]), where `next[k]` is the cost
    /// through it by move `k` (where costs are the direction's, four straight and four diagonal
    /// alike, and constants once inlined): the 3 x 3 block of records read as three rows, with
    /// no branch.
    #[inline(always)]
    fn improved_around(&self, i: usize, cols: usize, next: &[u64; 8]) -> u32 {
        let (south, here, north) = super::cost::three_rows(&self.g, i, cols);
        let below = |g: u64, k: usize| ((next[k] < g) as u32) << k;
        // In the order of MOVES: E N W S, NE NW SW SE.
        below(here[2], 0)
            | below(north[1], 1)
            | below(here[0], 2)
            | below(south[1], 3)
            | below(north[2], 4)
            | below(north[0], 5)
            | below(south[0], 6)
            | below(south[2], 7)
    }
}

/// A* with a cost model and a heuristic, holding its own reusable search state.
///
/// The path is optimal when the heuristic is admissible for the cost model
/// ([`Heuristic::is_admissible_for`]); with an inadmissible one it may be longer. Nodes whose `g`
/// improves after expansion are reopened, so admissible-but-inconsistent estimates stay correct.
#[derive(Debug, Clone)]
pub struct AStar {
    pub model: CostModel,
    pub heuristic: Heuristic,
    space: Records,
    masks: Option<MoveMasks>,
    /// The goal's cost floor under the costmap model, rebuilt for each query.
    floor: GoalFloor,
    /// The grid version of the last query, so that a second query on it builds its masks.
    last: Option<(u64, u64)>,
}

impl AStar {
    pub fn new(model: CostModel, heuristic: Heuristic) -> Self {
        AStar {
            model,
            heuristic,
            space: Records::default(),
            masks: None,
            floor: GoalFloor::new(),
            last: None,
        }
    }

    /// Brings the move masks up to `grid`'s version on its second query, under the models whose
    /// moves cost their direction's (the others read their costs from the cells anyway).
    fn prepare(&mut self, grid: &OccupancyGrid) {
        let version = grid.version();
        if !self.masks.as_ref().is_some_and(|m| m.version == version && m.model == self.model) {
            self.masks = None;
            if self.model.prices_by_direction() && self.last == Some(version) {
                self.masks = Some(MoveMasks::of(grid, self.model));
            }
        }
        self.last = Some(version);
    }
}

/// Each cell's allowed moves (bit `k` of [`MOVES`]) under one model, for one grid version: a
/// search then reads one byte per expansion where it read the 3 x 3 block of cells and applied
/// the rule for diagonals. Built on a grid's second query, so that a single plan on a grid (as
/// online planning makes on every change) pays nothing; one byte per cell.
#[derive(Debug, Clone)]
struct MoveMasks {
    version: (u64, u64),
    model: CostModel,
    masks: Vec<u8>,
}

impl MoveMasks {
    fn of(grid: &OccupancyGrid, model: CostModel) -> MoveMasks {
        let spec = *grid.spec();
        let (ticks, cols) = (model.step_ticks(&spec), spec.cols() as usize);
        let masks = (0..spec.len())
            .map(|i| model.neighbours::<u64>(grid, ticks, i, i % cols, i / cols).allowed as u8)
            .collect();
        MoveMasks { version: grid.version(), model, masks }
    }
}

impl Planner for AStar {
    fn plan(&mut self, grid: &OccupancyGrid, start: Cell, goal: Cell) -> Result<Plan, PlanError> {
        if self.model.blocks() && goal != start && grid.is_obstacle(goal) {
            return Err(PlanError::GoalOccupied(goal));
        }
        self.prepare(grid);
        let graded = matches!(self.model, CostModel::Costmap { .. }) && self.heuristic != Heuristic::Zero;
        if graded {
            let per_cost = self.model.step_ticks(grid.spec()).per_cost_straight;
            self.floor.build(grid, goal, start.chebyshev(goal), per_cost);
        }
        let (space, heuristic, floor) = (&mut self.space, self.heuristic, graded.then_some(&self.floor));
        let masks = self.masks.as_ref().map(|m| m.masks.as_slice());
        super::cost::per_move_rule!(self.model, |model| search(
            model, heuristic, floor, space, grid, start, goal, masks
        ))
    }
}

/// Whether a mask has more than two bits set: its lowest cleared twice (no popcount on the
/// baseline x86-64).
#[inline(always)]
fn more_than_two(mask: u32) -> bool {
    let once = mask & mask.wrapping_sub(1);
    once & once.wrapping_sub(1) != 0
}

/// A* from `start` to `goal` under `model`: inlined into each of [`AStar::plan`]'s arms. The
/// estimate is the heuristic's plus, where there is one (the costmap model), the goal's floor.
#[inline(always)]
#[expect(clippy::too_many_arguments, reason = "one call, inlined into each arm of the model's match")]
fn search(
    model: CostModel,
    heuristic: Heuristic,
    floor: Option<&GoalFloor>,
    space: &mut Records,
    grid: &OccupancyGrid,
    start: Cell,
    goal: Cell,
    masks: Option<&[u8]>,
) -> Result<Plan, PlanError> {
    let spec = *grid.spec();
    let ticks = model.step_ticks(&spec);
    let estimate = |dx: u32, dy: u32| {
        let h = heuristic.ticks(&model, dx, dy, &ticks);
        // Only the costmap model's arm has a floor, so the others' estimate is as it was.
        match floor {
            Some(floor) if matches!(model, CostModel::Costmap { .. }) => h + floor.at(dx.max(dy)),
            _ => h,
        }
    };
    let h = |c: Cell| estimate(c.col.abs_diff(goal.col), c.row.abs_diff(goal.row));
    space.begin(spec.len(), model.dearest_step_ticks(&spec));
    let start_i = spec.index(start);
    let goal_i = spec.index(goal);
    space.set(start_i, 0, START);
    space.open.push_heap(Open { f: h(start), index: start_i as u32 });
    let mut expanded = 0;
    let cols = spec.cols();
    let offsets = super::cost::move_offsets(cols as usize);
    // What an expansion reads of the grid, one byte per cell: the moves' masks, or the costs.
    let cells_read = masks.unwrap_or(grid.costs());
    while let Some(Open { f, index }) = space.open.pop() {
        let i = index as usize;
        if !space.expand(i) {
            continue;
        }
        let g = space.g(i);
        if i == goal_i {
            return Ok(Plan { cells: space.path(&spec, i), cost: model.cost_of_ticks(g, &spec), expanded });
        }
        expanded += 1;
        let (col, row) = (index % cols, index / cols);
        // Move `k` reaches the cell at `j` for `g_next`, less than it had: recorded and queued.
        macro_rules! relax {
            ($k:expr, $j:expr, $g_next:expr) => {{
                let (k, j, g_next): (usize, usize, u64) = ($k, $j, $g_next);
                space.set(j, g_next, k as u8);
                let (dc, dr, _) = MOVES[k];
                let (c, r) = (col.wrapping_add_signed(dc), row.wrapping_add_signed(dr));
                let h = estimate(c.abs_diff(goal.col), r.abs_diff(goal.row));
                let entry = Open { f: g_next.saturating_add(h), index: j as u32 };
                space.push_near(entry, f, cols as usize, cells_read);
            }};
        }
        let inside = super::cost::interior(cols as usize, spec.rows() as usize, col as usize, row as usize);
        // Graded costs away from the edges: each move's cost from the block of cell costs, and
        // which improve their neighbour from the block of records, the moves taken in the order
        // the general path below takes them, so the search is the same one (with the ring's
        // insertion sort, depot's costmap over binary A* 3.84 -> 3.30 x, warehouse's 1.55 -> 1.32 x).
        if inside && let Some((allowed, cost)) = model.graded_steps(grid, ticks, i) {
            let next = cost.map(|c| g.saturating_add(c));
            let mut left = allowed & space.improved_around(i, cols as usize, &next);
            while left != 0 {
                let k = left.trailing_zeros() as usize;
                left &= left - 1;
                relax!(k, i.wrapping_add_signed(offsets[k]), next[k]);
            }
            continue;
        }
        let steps = (model.direction_step(ticks, 0), model.direction_step(ticks, 4));
        // Away from the edges, where the grid has masks (built only for models whose moves cost
        // their direction's, so the loop below takes each move's neighbour and cost from `k`
        // and never reads the arrays), the cell's allowed moves are its mask's.
        let moves = match masks {
            Some(masks) if inside => {
                Neighbours { allowed: masks[i] as u32, to: [i; 8], cost: [0; 8], blocked: 0 }
            }
            _ => model.neighbours(grid, ticks, i, col as usize, row as usize),
        };
        // Which moves improve their neighbour's g. Where each move's cost is its direction's,
        // more than two moves are allowed and all eight neighbours are on the grid, that is read
        // from the 3 x 3 block of records at once, without a branch; otherwise it is a branch per
        // allowed move, which the cluttered maps mispredict (random512-40-0: 4.6 mispredicted
        // branches an expansion in cachegrind, 3.7 with the block, for 32 more instructions).
        // Alternating runs, best of 5-7 each: 0.83-0.97 of the time on 14 of the 15 Moving AI
        // maps, 0.97-1.00 on maze512-1-0, whose corridors allow two moves (where every cell read
        // the block, that map took 1.04-1.07 x; reading all eight nodes with a branch per move,
        // as tried before, mispredicted twice as many branches). Straight moves are 0-3 and
        // diagonals 4-7, so moves 0 and 4 give the two directions' costs.
        let improving = if let (Some(straight), Some(diagonal)) = steps
            && more_than_two(moves.allowed)
            && inside
        {
            let (s, d) = (g.saturating_add(straight), g.saturating_add(diagonal));
            moves.allowed & space.improved_around(i, cols as usize, &[s, s, s, s, d, d, d, d])
        } else {
            moves.allowed
        };
        let mut left = improving;
        while left != 0 {
            let k = left.trailing_zeros() as usize;
            left &= left - 1;
            // Where a move's cost is its direction's, its neighbour and cost come from `k`, and
            // the neighbour arrays are never built (maze512-1-0 -6 % instructions).
            let (j, step) = match model.direction_step(ticks, k) {
                Some(step) => (i.wrapping_add_signed(offsets[k]), step),
                None => (moves.to[k], moves.cost[k]),
            };
            // Saturating: a cost past u64::MAX ticks (4.3e9 straight moves) counts as none.
            let g_next = g.saturating_add(step);
            // Always true for a move the block found improving; the test is the other path's.
            if g_next < space.g(j) {
                relax!(k, j, g_next);
            }
        }
    }
    Err(PlanError::NoPath)
}

/// A hint to bring the cache line at `p` in (nothing where there is no such instruction). The
/// pointer may be anywhere: a prefetch never faults.
#[inline(always)]
fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `prefetcht0` reads nothing and cannot fault, whatever the address; SSE is part of
    // the x86-64 baseline.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p.cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}
