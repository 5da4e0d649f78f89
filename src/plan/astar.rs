//! A* (Hart, Nilsson & Raphael, 1968) over flat per-cell arrays with a binary heap.
//!
//! The search state lives in a [`SearchSpace`] that is reused between queries: a generation
//! stamp per cell marks which `g` values belong to the current search, so starting a new query
//! costs nothing per cell and no node is ever allocated.

use super::{CostModel, Heuristic, MOVES, Plan, Planner};
use crate::error::PlanError;
use crate::grid::{Cell, OccupancyGrid};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// An open-list entry. Lower `f` first, then higher `g` (deeper nodes, fewer ties expanded),
/// then lower index, so the order never depends on the heap's internals.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Open {
    pub(crate) f: f64,
    pub(crate) g: f64,
    pub(crate) index: u32,
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: "greater" pops first.
        other.f.total_cmp(&self.f).then(self.g.total_cmp(&other.g)).then(other.index.cmp(&self.index))
    }
}

/// A* search state, reusable across queries on grids of any size.
#[derive(Debug, Default, Clone)]
pub struct SearchSpace {
    g: Vec<f64>,
    pub(crate) parent: Vec<u32>,
    stamp: Vec<u32>,
    generation: u32,
    pub(crate) open: BinaryHeap<Open>,
}

impl SearchSpace {
    pub fn new() -> Self {
        Self::default()
    }

    pub(crate) fn begin(&mut self, cells: usize) {
        if self.stamp.len() != cells {
            self.g = vec![f64::INFINITY; cells];
            self.parent = vec![u32::MAX; cells];
            self.stamp = vec![0; cells];
            self.generation = 0;
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.fill(0);
            self.generation = 1;
        }
        self.open.clear();
    }

    #[inline]
    pub(crate) fn g(&self, i: usize) -> f64 {
        if self.stamp[i] == self.generation { self.g[i] } else { f64::INFINITY }
    }

    #[inline]
    pub(crate) fn set(&mut self, i: usize, g: f64, parent: u32) {
        self.stamp[i] = self.generation;
        self.g[i] = g;
        self.parent[i] = parent;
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
        let spec = *grid.spec();
        let steps = self.model.step_costs(&spec);
        if self.model.blocks() && goal != start && grid.is_obstacle(goal) {
            return Err(PlanError::GoalOccupied(goal));
        }
        let h = |c: Cell| {
            steps.straight * self.heuristic.moves(c.col.abs_diff(goal.col), c.row.abs_diff(goal.row))
        };
        let space = &mut self.space;
        space.begin(spec.len());
        let start_i = spec.index(start);
        let goal_i = spec.index(goal);
        space.set(start_i, 0.0, u32::MAX);
        space.open.push(Open { f: h(start), g: 0.0, index: start_i as u32 });
        let mut expanded = 0;
        while let Some(Open { g, index, .. }) = space.open.pop() {
            let i = index as usize;
            if g > space.g(i) {
                continue; // stale entry: a cheaper one was pushed later
            }
            if i == goal_i {
                let mut cells = vec![goal];
                let mut at = i;
                while space.parent[at] != u32::MAX {
                    at = space.parent[at] as usize;
                    cells.push(spec.cell(at));
                }
                cells.reverse();
                return Ok(Plan { cells, cost: g, expanded });
            }
            expanded += 1;
            let cell = spec.cell(i);
            for &(dc, dr, diagonal) in &MOVES {
                let Some(next) = spec.offset(cell, dc, dr) else {
                    continue;
                };
                let Some(step) = self.model.move_cost(grid, steps, cell, next, diagonal) else {
                    continue;
                };
                let j = spec.index(next);
                let g_next = g + step;
                if g_next < space.g(j) {
                    space.set(j, g_next, index);
                    space.open.push(Open { f: g_next + h(next), g: g_next, index: j as u32 });
                }
            }
        }
        Err(PlanError::NoPath)
    }
}
