//! A* (Hart, Nilsson & Raphael, 1968) over flat per-cell arrays with a bucket open list.
//!
//! The search state lives in a [`SearchSpace`] that is reused between queries: a generation
//! stamp per cell marks which `g` values belong to the current search, so starting a new query
//! costs nothing per cell and no node is ever allocated. Costs are integer ticks
//! ([`TICKS`](super::cost::TICKS)), so a successor whose `f` equals the node just expanded is
//! exactly a minimum of the open list: it goes on a short stack and is expanded next without
//! passing through the buckets, a ring of them sized to the dearest step
//! ([`open_list`](super::open_list)).

use super::open_list::{Open, OpenList};
use super::{CostModel, Heuristic, MOVES, Plan, Planner};
use crate::error::PlanError;
use crate::grid::{Cell, OccupancyGrid};

/// A* search state, reusable across queries on grids of any size.
#[derive(Debug, Default, Clone)]
pub struct SearchSpace {
    /// One record per cell, so that a cell's g, parent and stamp share a cache line.
    nodes: Vec<Node>,
    /// Even; a node stamped `generation` was reached in this search, `generation + 1` expanded.
    generation: u32,
    open: OpenList,
}

/// A cell's search state; valid only when `stamp` is of the current generation.
#[derive(Debug, Clone, Copy)]
struct Node {
    g: u64,
    parent: u32,
    stamp: u32,
}

impl SearchSpace {
    pub fn new() -> Self {
        Self::default()
    }

    /// Starts a search over `cells` cells whose dearest step costs `step` ticks.
    pub(crate) fn begin(&mut self, cells: usize, step: u64) {
        if self.nodes.len() != cells {
            self.nodes = vec![Node { g: u64::MAX, parent: u32::MAX, stamp: 0 }; cells];
            self.generation = 0;
        }
        self.generation = self.generation.wrapping_add(2);
        if self.generation == 0 {
            self.nodes.iter_mut().for_each(|n| n.stamp = 0);
            self.generation = 2;
        }
        // With a consistent heuristic a successor's f exceeds the minimum by at most two steps.
        self.open.clear(step.saturating_mul(2));
    }

    /// The parent of a cell reached in this search (`u32::MAX` for the start).
    #[inline]
    pub(crate) fn parent(&self, i: usize) -> u32 {
        self.nodes[i].parent
    }

    /// The next node to expand.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<Open> {
        self.open.pop()
    }

    /// Queues the first node of a search.
    pub(crate) fn push_start(&mut self, entry: Open) {
        self.open.push_heap(entry);
    }

    /// Queues a node; `f_min` is the `f` of the node being expanded (the open list's minimum).
    #[inline]
    pub(crate) fn push(&mut self, entry: Open, f_min: u64) {
        self.open.push(entry, f_min);
    }

    /// The cell's cost so far, `u64::MAX` if this search has not reached it.
    #[inline]
    pub(crate) fn g(&self, i: usize) -> u64 {
        let n = self.nodes[i];
        let unreached = (n.stamp | 1 != self.generation | 1) as u64;
        n.g | unreached.wrapping_neg()
    }

    /// Records a cheaper way to a cell; it is open again if it was expanded.
    #[inline]
    pub(crate) fn set(&mut self, i: usize, g: u64, parent: u32) {
        self.nodes[i] = Node { g, parent, stamp: self.generation };
    }

    /// Marks a reached cell expanded; false when it already was (its entry was a stale
    /// duplicate, left in the open list when a cheaper one was pushed).
    #[inline]
    pub(crate) fn expand(&mut self, i: usize) -> bool {
        let stamp = &mut self.nodes[i].stamp;
        let fresh = *stamp == self.generation;
        *stamp = self.generation | 1;
        fresh
    }
}

/// A* with a cost model and a heuristic, holding its own reusable [`SearchSpace`].
///
/// The path is optimal when the heuristic is admissible for the cost model
/// ([`Heuristic::is_admissible_for`]); with an inadmissible one it may be longer. Nodes whose `g`
/// improves after expansion are reopened, so admissible-but-inconsistent estimates stay correct.
#[derive(Debug, Clone)]
pub struct AStar {
    pub model: CostModel,
    pub heuristic: Heuristic,
    space: SearchSpace,
}

impl AStar {
    pub fn new(model: CostModel, heuristic: Heuristic) -> Self {
        AStar { model, heuristic, space: SearchSpace::new() }
    }
}

impl Planner for AStar {
    fn plan(&mut self, grid: &OccupancyGrid, start: Cell, goal: Cell) -> Result<Plan, PlanError> {
        if self.model.blocks() && goal != start && grid.is_obstacle(goal) {
            return Err(PlanError::GoalOccupied(goal));
        }
        let (space, heuristic) = (&mut self.space, self.heuristic);
        super::cost::per_move_rule!(self.model, |model| search(model, heuristic, space, grid, start, goal))
    }
}

/// A* from `start` to `goal` under `model`: inlined into each of [`AStar::plan`]'s arms.
#[inline(always)]
fn search(
    model: CostModel,
    heuristic: Heuristic,
    space: &mut SearchSpace,
    grid: &OccupancyGrid,
    start: Cell,
    goal: Cell,
) -> Result<Plan, PlanError> {
    let spec = *grid.spec();
    let ticks = model.step_ticks();
    let h = |c: Cell| {
        heuristic.ticks(c.col.abs_diff(goal.col), c.row.abs_diff(goal.row), ticks.straight, ticks.diagonal)
    };
    space.begin(spec.len(), model.dearest_step_ticks());
    let start_i = spec.index(start);
    let goal_i = spec.index(goal);
    space.set(start_i, 0, u32::MAX);
    space.push_start(Open { f: h(start), index: start_i as u32 });
    let mut expanded = 0;
    let cols = spec.cols();
    let offsets = super::cost::move_offsets(cols as usize);
    while let Some(Open { f, index }) = space.pop() {
        let i = index as usize;
        if !space.expand(i) {
            continue;
        }
        let g = space.g(i);
        if i == goal_i {
            // Counted first, then written from the end: one allocation of the path's length.
            let space = &*space;
            let chain = |from: usize| {
                std::iter::successors(Some(from), |&at| {
                    let p = space.parent(at);
                    (p != u32::MAX).then_some(p as usize)
                })
            };
            let mut cells = vec![goal; chain(i).count()];
            for (slot, at) in cells.iter_mut().rev().zip(chain(i)) {
                *slot = spec.cell(at);
            }
            return Ok(Plan { cells, cost: g as f64 * model.tick_value(&spec), expanded });
        }
        expanded += 1;
        let (col, row) = (index % cols, index / cols);
        let moves = model.neighbours(grid, ticks, i, col as usize, row as usize);
        // One turn per allowed move. Reading all eight nodes and masking the moves not allowed
        // (one branch per move) mispredicted twice as many branches (cachegrind) and took
        // 1.2-1.4 x the time on the cluttered 512 x 512 maps. Where a move's cost is its
        // direction's, its neighbour and cost come from `k`, and the neighbour arrays are never
        // built (maze512-1-0 -6 % instructions, den312d -1.3 %).
        for k in moves.allowed_moves() {
            let (j, step) = match model.direction_step(ticks, k) {
                Some(step) => (i.wrapping_add_signed(offsets[k]), step),
                None => (moves.to[k], moves.cost[k]),
            };
            let (dc, dr, _) = MOVES[k];
            // Saturating: a cost past u64::MAX ticks (4.3e9 straight moves) counts as none.
            let g_next = g.saturating_add(step);
            if g_next < space.g(j) {
                space.set(j, g_next, index);
                let (c, r) = (col.wrapping_add_signed(dc), row.wrapping_add_signed(dr));
                let h = heuristic.ticks(
                    c.abs_diff(goal.col),
                    r.abs_diff(goal.row),
                    ticks.straight,
                    ticks.diagonal,
                );
                space.push(Open { f: g_next.saturating_add(h), index: j as u32 }, f);
            }
        }
    }
    Err(PlanError::NoPath)
}
