//! D* Lite (Koenig & Likhachev, "D* Lite", AAAI 2002, the optimised version of their Figure 4).
//!
//! It searches backwards from the goal, keeping for each cell `g` (the cost-to-goal found so far)
//! and `rhs` (the one-step lookahead `min over successors s' of c(s, s') + g(s')`). A cell is
//! consistent when the two agree; the open list holds the inconsistent ones, keyed
//! `[min(g, rhs) + h(start, s) + km, min(g, rhs)]`. When sensing changes cells, only the cells
//! next to them get their `rhs` recomputed, and the search repairs what those changes reach.
//! `km` grows by `h(last start, new start)` whenever the robot has moved, which keeps the keys
//! already in the open list valid lower bounds without re-keying them: the robot may move any
//! distance, on or off the plan, between two plans.
//!
//! Plans have the cost that A* from scratch finds on the same known map, at every step (property
//! tests check it; `gridnav plan --online --verify` checks it inside a run).
//!
//! Costs and keys are integer ticks ([`TICKS`](crate::plan::cost::TICKS)): D* Lite decides
//! when to stop by comparing keys, and in floating point two sums that are equal in exact
//! arithmetic can differ in the last bit, which breaks true ties the wrong way and stops the
//! search while a cell that changes the start's value is still queued.

use super::OnlinePlanner;
use crate::error::PlanError;
use crate::grid::{Cell, GridSpec, OccupancyGrid};
use crate::plan::cost::StepCosts;
use crate::plan::{CostModel, Heuristic, MOVES, Plan};

/// No path (yet): larger than any sum of move costs, and saturating additions stay here.
const INF: u64 = u64::MAX;

/// `[min(g, rhs) + h(start, s) + km, min(g, rhs)]`, compared lexicographically.
type Key = (u64, u64);

/// An open-list entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Open {
    key: Key,
    index: u32,
}

/// A 4-ary min-heap of cells that knows where each cell sits, so that a cell's key is changed
/// or removed in place: D* Lite requeues cells far more often than it expands them, and lazy
/// deletion would fill the heap with stale entries. Four children per node halve the depth
/// (a pop is most of D* Lite's time), and a sift moves a hole down or up, writing each entry
/// and its position once.
#[derive(Debug, Clone)]
struct IndexedHeap {
    heap: Vec<Open>,
    /// Position of each cell in `heap`, `u32::MAX` when absent.
    pos: Vec<u32>,
}

const ARITY: usize = 4;

impl IndexedHeap {
    fn new(cells: usize) -> Self {
        IndexedHeap { heap: Vec::new(), pos: vec![u32::MAX; cells] }
    }

    /// `(key, index)` in lexicographic order; the key as one 128-bit number compares without
    /// a branch, and equal keys are rare enough for the second test's branch.
    #[inline]
    fn less(a: &Open, b: &Open) -> bool {
        let pack = |k: Key| (k.0 as u128) << 64 | k.1 as u128;
        let (x, y) = (pack(a.key), pack(b.key));
        x < y || (x == y && a.index < b.index)
    }

    fn top(&self) -> Option<Open> {
        self.heap.first().copied()
    }

    fn key(&self, i: usize) -> Option<Key> {
        match self.pos[i] {
            u32::MAX => None,
            p => Some(self.heap[p as usize].key),
        }
    }

    /// Inserts cell `i` with `key`, or moves it to `key`.
    fn set(&mut self, i: usize, key: Key) {
        let entry = Open { key, index: i as u32 };
        match self.pos[i] {
            u32::MAX => {
                self.heap.push(entry);
                self.sift_up(self.heap.len() - 1, entry);
            }
            p => {
                let at = p as usize;
                if Self::less(&entry, &self.heap[at]) {
                    self.sift_up(at, entry)
                } else {
                    self.sift_down(at, entry)
                }
            }
        }
    }

    fn remove(&mut self, i: usize) {
        let p = self.pos[i];
        if p == u32::MAX {
            return;
        }
        let at = p as usize;
        self.pos[i] = u32::MAX;
        let last = self.heap.pop().expect("a cell with a position is in the heap");
        if at < self.heap.len() {
            if at > 0 && Self::less(&last, &self.heap[(at - 1) / ARITY]) {
                self.sift_up(at, last);
            } else {
                self.sift_down(at, last);
            }
        }
    }

    #[inline]
    fn place(&mut self, at: usize, e: Open) {
        self.heap[at] = e;
        self.pos[e.index as usize] = at as u32;
    }

    /// Puts `e` at the hole `at` or above it.
    fn sift_up(&mut self, mut at: usize, e: Open) {
        while at > 0 {
            let parent = (at - 1) / ARITY;
            let p = self.heap[parent];
            if !Self::less(&e, &p) {
                break;
            }
            self.place(at, p);
            at = parent;
        }
        self.place(at, e);
    }

    /// Puts `e` at the hole `at` or below it.
    fn sift_down(&mut self, mut at: usize, e: Open) {
        let n = self.heap.len();
        loop {
            let first = ARITY * at + 1;
            if first >= n {
                break;
            }
            let mut best = first;
            for c in first + 1..(first + ARITY).min(n) {
                if Self::less(&self.heap[c], &self.heap[best]) {
                    best = c;
                }
            }
            let b = self.heap[best];
            if !Self::less(&b, &e) {
                break;
            }
            self.place(at, b);
            at = best;
        }
        self.place(at, e);
    }
}

/// D* Lite toward one goal, for any cost model and consistent heuristic.
#[derive(Debug, Clone)]
pub struct DStarLite {
    model: CostModel,
    heuristic: Heuristic,
    spec: GridSpec,
    ticks: StepCosts<u64>,
    /// Metres (octile) or moves (unit) per tick.
    unit: f64,
    goal: Cell,
    g: Vec<u64>,
    rhs: Vec<u64>,
    /// The inconsistent cells, by key.
    open: IndexedHeap,
    km: u64,
    last_start: Option<Cell>,
    /// Cells that became obstacles since the last plan.
    pending: Vec<Cell>,
    expanded: usize,
    /// The last path returned: most of it usually stays optimal, and checking a cell of it
    /// costs one move where extracting it anew costs eight.
    path: Vec<Cell>,
}

impl DStarLite {
    /// A planner toward `goal` on grids shaped like `spec`. The heuristic must be admissible for
    /// `model` ([`Heuristic::is_admissible_for`]; all of those are consistent too), or plans may
    /// not be shortest.
    pub fn new(model: CostModel, heuristic: Heuristic, spec: GridSpec, goal: Cell) -> Self {
        let n = spec.len();
        let ticks = model.step_ticks();
        let unit = model.tick_value(&spec);
        let mut d = DStarLite {
            model,
            heuristic,
            spec,
            ticks,
            unit,
            goal,
            g: vec![INF; n],
            rhs: vec![INF; n],
            open: IndexedHeap::new(n),
            km: 0,
            last_start: None,
            pending: Vec::new(),
            expanded: 0,
            path: Vec::new(),
        };
        let gi = spec.index(goal);
        d.rhs[gi] = 0;
        d.push(gi, (0, 0));
        d
    }

    fn h(&self, a: Cell, b: Cell) -> u64 {
        self.heuristic.ticks(
            a.col.abs_diff(b.col),
            a.row.abs_diff(b.row),
            self.ticks.straight,
            self.ticks.diagonal,
        )
    }

    fn key(&self, i: usize, start: Cell) -> Key {
        let m = self.g[i].min(self.rhs[i]);
        (m.saturating_add(self.h(start, self.spec.cell(i))).saturating_add(self.km), m)
    }

    fn push(&mut self, i: usize, key: Key) {
        self.open.set(i, key);
    }

    fn top(&mut self) -> Option<Open> {
        self.open.top()
    }

    #[inline]
    fn cost(&self, known: &OccupancyGrid, from: Cell, to: Cell, diagonal: bool) -> u64 {
        self.model.move_cost(known, self.ticks, from, to, diagonal).unwrap_or(INF)
    }

    /// `min over successors s' of c(u, s') + g(s')`.
    fn lookahead(&self, known: &OccupancyGrid, u: Cell) -> u64 {
        let moves =
            self.model.neighbours(known, self.ticks, self.spec.index(u), u.col as usize, u.row as usize);
        moves.iter().map(|(_, j, step)| step.saturating_add(self.g[j])).min().unwrap_or(INF)
    }

    /// Requeues a cell if it is inconsistent, drops it from the open list otherwise.
    fn update_vertex(&mut self, i: usize, start: Cell) {
        if self.g[i] != self.rhs[i] {
            let key = self.key(i, start);
            if self.open.key(i) != Some(key) {
                self.push(i, key);
            }
        } else {
            self.open.remove(i);
        }
    }

    fn compute_shortest_path(&mut self, known: &OccupancyGrid, start: Cell) {
        let si = self.spec.index(start);
        while let Some(top) = self.top() {
            // The start's own key, h(start, start) being 0.
            let m = self.g[si].min(self.rhs[si]);
            if !(top.key < (m.saturating_add(self.km), m) || self.rhs[si] > self.g[si]) {
                break;
            }
            let ui = top.index as usize;
            let u = self.spec.cell(ui);
            let new_key = self.key(ui, start);
            if top.key < new_key {
                self.push(ui, new_key);
                continue;
            }
            self.expanded += 1;
            if self.g[ui] > self.rhs[ui] {
                // Overconsistent: settle u, and offer it to its predecessors.
                self.g[ui] = self.rhs[ui];
                self.open.remove(ui);
                for &(dc, dr, diagonal) in &MOVES {
                    let Some(s) = self.spec.offset(u, dc, dr) else {
                        continue;
                    };
                    let i = self.spec.index(s);
                    // A cell whose rhs does not change keeps its place: its key in the open
                    // list, made with an older km, is still a lower bound (checked on pop).
                    let via = self.cost(known, s, u, diagonal).saturating_add(self.g[ui]);
                    if s != self.goal && via < self.rhs[i] {
                        self.rhs[i] = via;
                        self.update_vertex(i, start);
                    }
                }
            } else {
                // Underconsistent: u got dearer; so did whoever relied on it.
                let g_old = self.g[ui];
                self.g[ui] = INF;
                for k in 0..=MOVES.len() {
                    let (s, diagonal) = match MOVES.get(k) {
                        Some(&(dc, dr, diagonal)) => match self.spec.offset(u, dc, dr) {
                            Some(s) => (s, diagonal),
                            None => continue,
                        },
                        None => (u, false),
                    };
                    let i = self.spec.index(s);
                    if s != self.goal
                        && (s == u || self.rhs[i] == self.cost(known, s, u, diagonal).saturating_add(g_old))
                    {
                        self.rhs[i] = self.lookahead(known, s);
                        self.update_vertex(i, start);
                    } else if s == u {
                        self.update_vertex(i, start);
                    }
                }
            }
        }
    }

    /// The cheapest successor of `at` and the cost through it.
    fn best_successor(&self, known: &OccupancyGrid, at: Cell) -> Option<(u64, Cell)> {
        let mut best: Option<(u64, Cell)> = None;
        for &(dc, dr, diagonal) in &MOVES {
            let Some(s) = self.spec.offset(at, dc, dr) else {
                continue;
            };
            let total = self.cost(known, at, s, diagonal).saturating_add(self.g[self.spec.index(s)]);
            if total < best.map_or(INF, |b| b.0) {
                best = Some((total, s));
            }
        }
        best
    }

    /// A shortest path from `start`: the kept part of the last one while each of its moves
    /// still satisfies `c(a, b) + g(b) = g(a)` (`rhs` at the start), so that its cost telescopes
    /// to the start's value; then the cheapest successor, cell by cell, down to the goal.
    /// With `unchanged` (no cell changed and nothing was expanded since the last path), the kept
    /// part needs no check: it is the rest of a shortest path, on the same costs.
    fn extract(&mut self, known: &OccupancyGrid, start: Cell, unchanged: bool) -> Option<Vec<Cell>> {
        let mut path = std::mem::take(&mut self.path);
        match path.iter().position(|&c| c == start) {
            Some(j) => {
                path.drain(..j);
            }
            None => path.clear(),
        }
        let mut kept = if unchanged && !path.is_empty() { path.len() } else { 1 };
        let mut value = self.rhs[self.spec.index(start)];
        while kept < path.len() {
            let (a, b) = (path[kept - 1], path[kept]);
            let diagonal = a.col != b.col && a.row != b.row;
            let g_b = self.g[self.spec.index(b)];
            if self.cost(known, a, b, diagonal).saturating_add(g_b) != value || g_b == INF {
                break;
            }
            value = g_b;
            kept += 1;
        }
        path.truncate(kept.min(path.len()));
        if path.is_empty() {
            path.push(start);
        }
        let mut at = *path.last()?;
        while at != self.goal {
            if path.len() > self.spec.len() {
                return None; // cannot happen after a completed search; never loop regardless
            }
            at = self.best_successor(known, at)?.1;
            path.push(at);
        }
        self.path = path.clone();
        Some(path)
    }
}

impl OnlinePlanner for DStarLite {
    fn observe(&mut self, _known: &OccupancyGrid, changed: &[Cell]) {
        self.pending.extend_from_slice(changed);
    }

    fn plan_from(&mut self, known: &OccupancyGrid, from: Cell) -> Result<Plan, PlanError> {
        if from == self.goal {
            return Ok(Plan { cells: vec![from], cost: 0.0, expanded: 0 });
        }
        if self.model.blocks() && known.is_obstacle(self.goal) {
            return Err(PlanError::GoalOccupied(self.goal));
        }
        let before = self.expanded;
        if let Some(last) = self.last_start
            && last != from
        {
            self.km = self.km.saturating_add(self.h(last, from));
        }
        self.last_start = Some(from);
        // A changed cell alters the edges into it and (octile without corner cutting) the
        // diagonals beside it: every such edge starts at the cell or one of its 8 neighbours.
        let pending = std::mem::take(&mut self.pending);
        let changed = !pending.is_empty();
        for x in pending {
            let mut around = [None; 9];
            around[8] = Some(x);
            for (k, &(dc, dr, _)) in MOVES.iter().enumerate() {
                around[k] = self.spec.offset(x, dc, dr);
            }
            for u in around.into_iter().flatten() {
                let ui = self.spec.index(u);
                if u != self.goal {
                    self.rhs[ui] = self.lookahead(known, u);
                }
                self.update_vertex(ui, from);
            }
        }
        self.compute_shortest_path(known, from);
        let expanded = self.expanded - before;
        // The optimised loop may stop with the start overconsistent (g > rhs); its rhs, the best
        // successor's cost-to-goal plus the step, is then exact.
        let ticks = self.rhs[self.spec.index(from)];
        if ticks == INF {
            return Err(PlanError::NoPath);
        }
        let cells = self.extract(known, from, !changed && expanded == 0).ok_or(PlanError::NoPath)?;
        Ok(Plan { cells, cost: ticks as f64 * self.unit, expanded })
    }

    fn name(&self) -> &'static str {
        "dstar-lite"
    }
}
