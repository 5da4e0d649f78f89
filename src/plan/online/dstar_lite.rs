//! D* Lite (Koenig & Likhachev, "D* Lite", AAAI 2002, the optimised version of their Figure 4).
//!
//! It searches backwards from the goal, keeping for each cell `g` (the cost-to-goal found so far)
//! and `rhs` (the one-step lookahead `min over successors s' of c(s, s') + g(s')`). A cell is
//! consistent when the two agree; the open list holds the inconsistent ones, keyed
//! `min(g, rhs) + h(start, s) + km` as in the paper, with ties broken otherwise (see
//! [`tie_break`]). When sensing changes cells, only the cells next to them get their `rhs`
//! recomputed (next to new obstacles, only those whose `rhs` may rest on a move the obstacles
//! took away), and the search repairs what those changes reach. Obstacles are left out of the
//! search where the model blocks them: no plan leaves one but from the start.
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

use super::{OnlinePlanner, Snapshot};
use crate::error::PlanError;
use crate::grid::{Cell, GridSpec, OccupancyGrid};
use crate::plan::cost::StepCosts;
use crate::plan::open_list::{Open as ListEntry, OpenList};
use crate::plan::{CostModel, Heuristic, MOVES, Plan};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// No path (yet): larger than any sum of move costs, and saturating additions stay here.
const INF: u64 = u64::MAX;

/// `[k1, k2]`, compared lexicographically, the first component in the high 64 bits:
/// `k1 = min(g, rhs) + h(start, s) + km` as in the paper, and `k2` breaks ties of `k1`:
/// underconsistent cells (`g < rhs`) first, smallest `g` first, then overconsistent ones, largest
/// `rhs` first (see [`tie_break`]).
type Key = u128;

#[inline]
fn key_of(k1: u64, k2: u64) -> Key {
    (k1 as u128) << 64 | k2 as u128
}

/// The paper's `k2 = min(g, rhs)` expands every cell of a plateau of equal `k1` before the
/// start: on open ground, the whole parallelogram between goal and start (25 k cells on
/// Berlin_0_512 for a 320-cell path). Among equal `k1`, only an underconsistent cell can lower
/// the start's value wrongly, and it still goes first, by `g` as in the paper; overconsistent
/// ones go deepest first, as A*'s ties do, and the search stops at the start's `k1` once no
/// underconsistent cell ties with it ([`OVERCONSISTENT`]). An overconsistent cell's expansion
/// is exact whatever the order among equal `k1` (a cell that would correct it has a smaller
/// `k1`), and the path is extracted over exact values only.
#[inline]
fn tie_break(g: u64, rhs: u64) -> u64 {
    let low = OVERCONSISTENT - 1;
    if g < rhs { g.min(low) } else { OVERCONSISTENT | (low - rhs.min(low)) }
}

/// The smallest `k2` of an overconsistent cell.
const OVERCONSISTENT: u64 = 1 << 63;

/// No key: a cell not queued (a queued cell's `min(g, rhs)` is finite).
const ABSENT: Key = u128::MAX;

/// The largest `k1`: 2^63 - 1 ticks, two billion moves; a larger sum counts as this.
const K1_MAX: u64 = u64::MAX / 2 - 1;

/// What the open list orders by: `2 k1`, plus 1 for an overconsistent cell, so that at equal
/// `k1` the underconsistent cells come first.
#[inline]
fn rank(key: Key) -> u64 {
    let k1 = (key >> 64) as u64;
    debug_assert!(k1 <= K1_MAX);
    2 * k1 + (key as u64 >= OVERCONSISTENT) as u64
}

/// A popped cell and its key.
#[derive(Debug, Clone, Copy)]
struct Top {
    key: Key,
    index: usize,
}

/// The open list: the inconsistent cells by [`rank`], deleted lazily.
///
/// Within one search the ranks D* Lite pops never decrease, and every cell it queues ranks at
/// least as the one being expanded: A*'s open list holds them (ties on a stack, popped
/// deepest first, the rest in a radix heap). Between searches, sensing requeues cells whose
/// new keys can rank below the last popped: those wait in a small binary heap, by key, that is
/// emptied first. A cell's current key is kept with the cell ([`Vertices`]); an entry that does
/// not match it is stale and dropped when met, so that requeueing a cell, which D* Lite does
/// about as often as it expands one, is a push.
#[derive(Debug, Clone)]
struct OpenQueue {
    open: OpenList,
    /// The rank last popped from `open`: nothing in it ranks lower.
    floor: u64,
    /// Cells ranking below `floor`, smallest key first.
    low: BinaryHeap<Reverse<(Key, u32)>>,
}

impl OpenQueue {
    /// Becomes a copy of `source` in its own storage ([`OnlinePlanner::restore`]).
    fn copy_from(&mut self, source: &Self) {
        self.open.copy_from(&source.open);
        self.floor = source.floor;
        self.low.clone_from(&source.low);
    }

    fn new() -> Self {
        let mut open = OpenList::default();
        open.clear(u64::MAX);
        OpenQueue { open, floor: 0, low: BinaryHeap::new() }
    }

    /// Queues cell `i` with `key`, or moves it there.
    #[inline(always)]
    fn set(&mut self, cells: &mut Vertices, i: usize, key: Key) {
        cells.set_key(i, key);
        let f = rank(key);
        if f < self.floor {
            self.low.push(Reverse((key, i as u32)));
        } else {
            self.open.push(ListEntry { f, index: i as u32 }, self.floor);
        }
    }

    /// Empties the list; the cells' keys are the caller's to clear.
    fn clear(&mut self) {
        self.open.clear(u64::MAX);
        self.floor = 0;
        self.low.clear();
    }

    /// Takes out the cell of lowest rank (the lowest key, below the floor).
    #[inline(always)]
    fn pop(&mut self, cells: &mut Vertices) -> Option<Top> {
        // Sensing seldom drops a key below the floor: most pops find this heap empty.
        while !self.low.is_empty()
            && let Some(Reverse((key, index))) = self.low.pop()
        {
            let i = index as usize;
            if cells.rank(i) == rank(key) {
                // Its `k2` is the cell's now (its `g` or `rhs` may have moved within its class).
                let key = cells.key(i);
                cells.unqueue(i);
                return Some(Top { key, index: i });
            }
        }
        while let Some(e) = self.open.pop_inlined() {
            // Stale or not, what the list popped is its new floor: a push below it would be
            // queued as equal to it.
            self.floor = e.f;
            let i = e.index as usize;
            if cells.rank(i) == e.f {
                let key = cells.key(i);
                cells.unqueue(i);
                return Some(Top { key, index: i });
            }
        }
        None
    }
}

/// Each cell's `g`, `rhs` and queued [`rank`] (none when not queued), in one record of 24
/// bytes, stored complemented. A queued cell's `k2` is not stored: it is [`tie_break`] of the
/// cell's `g` and `rhs`, which change only when the cell is popped or requeued (on a fresh
/// planner for set B, a quarter fewer bytes to zero). The rank, not `k1` alone, tells a live
/// entry of the open list from a stale one: it holds the cell's class too, which a cost that
/// fell can flip at an unchanged `k1` (see [`DStarLite::update_vertex`]).
///
/// Complemented, a new planner's records are all zeros, which the allocator hands out as
/// untouched pages: a planner costs nothing to build and its search pays only for the pages it
/// reaches (on a 512 x 512 grid, filling the values took about 2.5 ms a query, more than D*
/// Lite's whole search on a short one). In one record, a search's first touch of a cell faults
/// in one page rather than one per array: the first plan of a 512-wide map walks a band a few
/// cells wide across hundreds of rows, and with `g`, `rhs` and the keys in arrays of their own
/// it touched four pages a row: a first plan on 32room_000 faulted in 1,864 of the 2,048 pages,
/// and 639 in one record.
#[derive(Debug, Clone)]
struct Vertices(Vec<[u64; 3]>);

impl Vertices {
    fn new(cells: usize) -> Self {
        Vertices(vec![[0; 3]; cells])
    }

    fn len(&self) -> usize {
        self.0.len()
    }

    /// Every cell back to no value, not queued.
    fn reset(&mut self) {
        self.0.fill([0; 3]);
    }

    #[inline(always)]
    fn g(&self, i: usize) -> u64 {
        Self::g_of(&self.0[i])
    }

    /// `g` of one of [`records`](Self::records).
    #[inline(always)]
    fn g_of(record: &[u64; 3]) -> u64 {
        !record[0]
    }

    /// Every cell's record, for reading a neighbourhood a row at a time
    /// ([`CostModel::cheapest_move`]).
    #[inline(always)]
    fn records(&self) -> &[[u64; 3]] {
        &self.0
    }

    #[inline(always)]
    fn set_g(&mut self, i: usize, v: u64) {
        self.0[i][0] = !v;
    }

    #[inline(always)]
    fn rhs(&self, i: usize) -> u64 {
        !self.0[i][1]
    }

    #[inline(always)]
    fn set_rhs(&mut self, i: usize, v: u64) {
        self.0[i][1] = !v;
    }

    /// The cell's queued rank, `u64::MAX` if it is not queued.
    #[inline(always)]
    fn rank(&self, i: usize) -> u64 {
        !self.0[i][2]
    }

    /// The cell's queued key, [`ABSENT`] if it is not queued.
    #[inline(always)]
    fn key(&self, i: usize) -> Key {
        let r = &self.0[i];
        if r[2] == 0 {
            ABSENT
        } else {
            let key = key_of(!r[2] >> 1, tie_break(!r[0], !r[1]));
            debug_assert_eq!(rank(key), !r[2], "the class queued is the cell's");
            key
        }
    }

    /// Queues the cell with `key` (its `k2` that of its `g` and `rhs`).
    #[inline(always)]
    fn set_key(&mut self, i: usize, key: Key) {
        let r = &mut self.0[i];
        debug_assert!(key != ABSENT && key as u64 == tie_break(!r[0], !r[1]));
        r[2] = !rank(key);
    }

    /// The cell is not queued.
    #[inline(always)]
    fn unqueue(&mut self, i: usize) {
        self.0[i][2] = 0;
    }

    /// No value, not queued.
    #[inline(always)]
    fn clear(&mut self, i: usize) {
        self.0[i] = [0; 3];
    }
}

/// D* Lite toward one goal, for any cost model and consistent heuristic.
#[derive(Debug, Clone)]
pub struct DStarLite {
    model: CostModel,
    heuristic: Heuristic,
    spec: GridSpec,
    ticks: StepCosts<u64>,
    goal: Cell,
    cells: Vertices,
    /// The inconsistent cells, by key.
    open: OpenQueue,
    /// Cells whose `rhs` went from [`INF`] to finite (some twice): every cell holding any value,
    /// which is all that [`OnlinePlanner::retarget`] resets. `None` until a planner is first
    /// retargeted after planning (a planner built per goal never is), and once the list would
    /// outgrow the grid: the reset then clears everything.
    touched: Option<Vec<u32>>,
    km: u64,
    last_start: Option<Cell>,
    /// Cells that became obstacles since the last plan.
    pending: Vec<Cell>,
    /// Scratch for [`around_changes`], kept for its allocations.
    around: (Vec<Cell>, Vec<u8>),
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
        let ticks = model.step_ticks(&spec);
        let mut d = DStarLite {
            model,
            heuristic,
            spec,
            ticks,
            goal,
            cells: Vertices::new(n),
            open: OpenQueue::new(),
            touched: None,
            km: 0,
            last_start: None,
            pending: Vec::new(),
            around: (Vec::new(), Vec::new()),
            expanded: 0,
            path: Vec::new(),
        };
        d.seed_goal();
        d
    }

    /// The search's start: the goal, consistent at 0, queued.
    fn seed_goal(&mut self) {
        let gi = self.spec.index(self.goal);
        self.set_rhs(gi, 0);
        self.open.set(&mut self.cells, gi, key_of(0, tie_break(INF, 0)));
    }

    /// Sets a cell's `rhs`, noting a cell that starts to hold a value.
    #[inline(always)]
    fn set_rhs(&mut self, i: usize, v: u64) {
        if v != INF
            && self.cells.rhs(i) == INF
            && let Some(touched) = &mut self.touched
        {
            if touched.len() < self.cells.len() {
                touched.push(i as u32);
            } else {
                self.touched = None;
            }
        }
        self.cells.set_rhs(i, v);
    }

    fn h(&self, a: Cell, b: Cell) -> u64 {
        self.heuristic.ticks(&self.model, a.col.abs_diff(b.col), a.row.abs_diff(b.row), &self.ticks)
    }

    /// The key of cell `i` at column `col`, row `row` (passed in: dividing an index by the
    /// width costs more than the rest of the key).
    #[inline]
    fn key(&self, i: usize, col: usize, row: usize, start: Cell) -> Key {
        key_of(self.k1(i, col, row, start), tie_break(self.cells.g(i), self.cells.rhs(i)))
    }

    /// The first component of [`key`](Self::key), at most [`K1_MAX`].
    #[inline]
    fn k1(&self, i: usize, col: usize, row: usize, start: Cell) -> u64 {
        let m = self.cells.g(i).min(self.cells.rhs(i));
        let h = self.heuristic.ticks(
            &self.model,
            (col as u32).abs_diff(start.col),
            (row as u32).abs_diff(start.row),
            &self.ticks,
        );
        m.saturating_add(h).saturating_add(self.km).min(K1_MAX)
    }

    #[inline(always)]
    fn cost(&self, model: CostModel, known: &OccupancyGrid, from: Cell, to: Cell, diagonal: bool) -> u64 {
        model.move_cost(known, self.ticks, from, to, diagonal).unwrap_or(INF)
    }

    /// `min over successors s' of c(u, s') + g(s')` for the cell `i` at `col`, `row`.
    #[inline(always)]
    fn lookahead(&self, model: CostModel, known: &OccupancyGrid, i: usize, col: usize, row: usize) -> u64 {
        model
            .cheapest_move(known, self.ticks, i, col, row, self.cells.records(), Vertices::g_of)
            .map_or(INF, |(_, total)| total)
    }

    /// Requeues a cell if it is inconsistent, drops it from the open list otherwise.
    ///
    /// A queued cell whose rank is unchanged keeps its entry. The rank, not `k1` alone: where
    /// a cost fell (a prior above the truth, sensed lower), an underconsistent cell can be
    /// relaxed below its `g` and turn overconsistent at the same `k1` (its `min(g, rhs)` falling
    /// by what `km` rose since it was queued), and its entry, ranked as underconsistent, would
    /// then be dropped as stale and the cell left out of the search (20 random worlds in a
    /// million planned wrong before).
    #[inline(always)]
    fn update_vertex(&mut self, i: usize, col: usize, row: usize, start: Cell) {
        let (g, rhs) = (self.cells.g(i), self.cells.rhs(i));
        if g != rhs {
            let key = key_of(self.k1(i, col, row, start), tie_break(g, rhs));
            if self.cells.rank(i) != rank(key) {
                self.open.set(&mut self.cells, i, key);
            }
        } else {
            self.cells.unqueue(i);
        }
    }

    #[inline(always)]
    fn compute_shortest_path(&mut self, model: CostModel, known: &OccupancyGrid, start: Cell) {
        let si = self.spec.index(start);
        let gi = self.spec.index(self.goal);
        let cols = self.spec.cols() as usize;
        let blocks = if model.blocks() { u32::MAX } else { 0 };
        while let Some(top) = self.open.pop(&mut self.cells) {
            // Below the start's own k1 (h(start, start) being 0), or tied with it and
            // underconsistent.
            let m = self.cells.g(si).min(self.cells.rhs(si));
            let start_k1 = m.saturating_add(self.km);
            if !(top.key < key_of(start_k1, OVERCONSISTENT) || self.cells.rhs(si) > self.cells.g(si)) {
                self.open.set(&mut self.cells, top.index, top.key);
                break;
            }
            let ui = top.index;
            let (col, row) = (ui % cols, ui / cols);
            let new_key = self.key(ui, col, row, start);
            if top.key < new_key {
                // Queued before the robot moved (an older km): a lower bound, now made exact.
                self.open.set(&mut self.cells, ui, new_key);
                continue;
            }
            self.expanded += 1;
            // Moves into u: whose lookahead u's new value can change. Where the model blocks
            // obstacles, no plan leaves one but from the start, so the others are left out.
            let into = model.predecessors(known, self.ticks, ui, col, row);
            let relaxed = |k: usize| {
                let bit = 1 << k;
                into.allowed & bit != 0 && (into.blocked & blocks & bit == 0 || into.to[k] == si)
            };
            // Column and row of the neighbour `MOVES[k]` away.
            let beside = |k: usize| {
                let (dc, dr, _) = MOVES[k];
                (col.wrapping_add_signed(dc as isize), row.wrapping_add_signed(dr as isize))
            };
            if self.cells.g(ui) > self.cells.rhs(ui) {
                // Overconsistent: settle u, and offer it to its predecessors. A cell whose rhs
                // does not change keeps its place: its key, made with an older km, is still a
                // lower bound (checked on pop).
                let g = self.cells.rhs(ui);
                self.cells.set_g(ui, g);
                for k in 0..MOVES.len() {
                    let i = into.to[k];
                    let via = into.cost[k].saturating_add(g);
                    if relaxed(k) && via < self.cells.rhs(i) && i != gi {
                        self.set_rhs(i, via);
                        let (c, r) = beside(k);
                        self.update_vertex(i, c, r, start);
                    }
                }
            } else {
                // Underconsistent: u got dearer; so did whoever relied on it.
                let g_old = self.cells.g(ui);
                self.cells.set_g(ui, INF);
                for k in 0..MOVES.len() {
                    let i = into.to[k];
                    if relaxed(k) && i != gi && self.cells.rhs(i) == into.cost[k].saturating_add(g_old) {
                        let (c, r) = beside(k);
                        self.set_rhs(i, self.lookahead(model, known, i, c, r));
                        self.update_vertex(i, c, r, start);
                    }
                }
                if ui != gi {
                    self.set_rhs(ui, self.lookahead(model, known, ui, col, row));
                }
                self.update_vertex(ui, col, row, start);
            }
        }
    }

    /// Marks [`RESTS`] on the cells whose `rhs` may rest on a diagonal past one of the
    /// obstacles just sensed (`changed`, all in `window`), where diagonals need both sides free;
    /// [`around_changes`] marks those around them. A cell with `rhs(u) < d + g(v)` for every
    /// such diagonal `u -> v` it lost keeps its value.
    #[inline(always)]
    fn mark_resting_past(&self, changed: &[Cell], marks: &mut [u8], window: Window) {
        let (cols, rows) = (self.spec.cols() as usize, self.spec.rows() as usize);
        let d = self.ticks.diagonal;
        let Window { c0, r0, w } = window;
        let at = |col: usize, row: usize| (row - r0) * w + (col - c0);
        for x in changed {
            let (xc, xr) = (x.col as usize, x.row as usize);
            // The diagonals between two of x's four side neighbours pass x.
            let sides = [(xc + 1, xr), (xc, xr + 1), (xc.wrapping_sub(1), xr), (xc, xr.wrapping_sub(1))];
            for k in 0..4 {
                let (a, b) = (sides[k], sides[(k + 1) % 4]);
                if a.0 < cols && a.1 < rows && b.0 < cols && b.1 < rows {
                    let (ai, bi) = (a.1 * cols + a.0, b.1 * cols + b.0);
                    if self.cells.rhs(ai) >= d.saturating_add(self.cells.g(bi)) {
                        marks[at(a.0, a.1)] |= RESTS;
                    }
                    if self.cells.rhs(bi) >= d.saturating_add(self.cells.g(ai)) {
                        marks[at(b.0, b.1)] |= RESTS;
                    }
                }
            }
        }
    }

    /// The cheapest successor of `at` (the first of equals), if any has a way to the goal.
    #[inline(always)]
    fn best_successor(&self, model: CostModel, known: &OccupancyGrid, at: Cell) -> Option<Cell> {
        let (i, col, row) = (self.spec.index(at), at.col as usize, at.row as usize);
        let (k, _) = model
            .cheapest_move(known, self.ticks, i, col, row, self.cells.records(), Vertices::g_of)
            .filter(|&(_, total)| total < INF)?;
        let (dc, dr, _) = MOVES[k];
        self.spec.offset(at, dc, dr)
    }

    /// A shortest path from `start`: the kept part of the last one while each of its moves
    /// still satisfies `c(a, b) + g(b) = g(a)` (`rhs` at the start), so that its cost telescopes
    /// to the start's value; then the cheapest successor, cell by cell, down to the goal.
    /// With `unchanged` (no cell changed and nothing was expanded since the last path), the kept
    /// part needs no check: it is the rest of a shortest path, on the same costs.
    #[inline(always)]
    fn extract(
        &mut self,
        model: CostModel,
        known: &OccupancyGrid,
        start: Cell,
        unchanged: bool,
    ) -> Option<Vec<Cell>> {
        let mut path = std::mem::take(&mut self.path);
        match path.iter().position(|&c| c == start) {
            Some(j) => {
                path.drain(..j);
            }
            None => path.clear(),
        }
        let mut kept = if unchanged && !path.is_empty() { path.len() } else { 1 };
        let mut value = self.cells.rhs(self.spec.index(start));
        while kept < path.len() {
            let (a, b) = (path[kept - 1], path[kept]);
            let diagonal = a.col != b.col && a.row != b.row;
            let g_b = self.cells.g(self.spec.index(b));
            if self.cost(model, known, a, b, diagonal).saturating_add(g_b) != value || g_b == INF {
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
            at = self.best_successor(model, known, at)?;
            path.push(at);
        }
        // The copy is returned: the kept one keeps the capacity it grew to.
        let plan = path.clone();
        self.path = path;
        Some(plan)
    }
}

/// A [`DStarLite`]'s state in a [`Snapshot`]: its cells holding a value, by index, and all
/// else but its scratch.
struct Saved {
    model: CostModel,
    heuristic: Heuristic,
    spec: GridSpec,
    goal: Cell,
    valued: Vec<(u32, [u64; 3])>,
    open: OpenQueue,
    km: u64,
    last_start: Option<Cell>,
    pending: Vec<Cell>,
    expanded: usize,
    path: Vec<Cell>,
}

/// A cell around a change ([`around_changes`]).
const AROUND: u8 = 1;
/// A cell whose `rhs` a look's new obstacles may change ([`around_changes`],
/// [`DStarLite::mark_resting_past`]).
const RESTS: u8 = 2;

/// The rectangle over a set of changes and the cells next to them (clipped to the grid), with a
/// byte of marks per cell, row by row.
#[derive(Debug, Clone, Copy)]
struct Window {
    c0: usize,
    r0: usize,
    w: usize,
}

impl Window {
    /// The mark of `cell`, which the window holds.
    #[inline(always)]
    fn index(&self, cell: Cell) -> usize {
        (cell.row as usize - self.r0) * self.w + (cell.col as usize - self.c0)
    }
}

/// The cells whose moves a change of the `changed` cells can alter (each of them and its 8
/// neighbours), once each, in row-major order, into `out`: the cells sensed in one look are
/// clustered, and their neighbourhoods overlap. `marks` is scratch, kept between calls as `out`
/// is, so that a plan allocates nothing for its changes. Clustered changes are marked
/// ([`AROUND`]) in a window, which is returned with the marks left in place; scattered ones
/// (several looks between two plans) are sorted.
///
/// With `resting` (the records and the move costs, where a look found only obstacles), the
/// window also marks [`RESTS`] on the cells whose `rhs` may rest on a move into a change. A new
/// obstacle takes away the moves into it (under [`CostModel::Unit`] with costly obstacles,
/// makes them dearer), and `rhs(u)` can change only if it rests on such a move,
/// `rhs(u) = c + g(x)` with `c` the move's cost before, at least the bare step: a cell with
/// `rhs(u) < step + g(x)` for every move it lost keeps its value. (Diagonals past a change:
/// [`DStarLite::mark_resting_past`].)
fn around_changes(
    spec: &GridSpec,
    changed: &[Cell],
    out: &mut Vec<Cell>,
    marks: &mut Vec<u8>,
    resting: Option<(&Vertices, StepCosts<u64>)>,
) -> Option<Window> {
    out.clear();
    let (Some(c0), Some(c1)) = (changed.iter().map(|c| c.col).min(), changed.iter().map(|c| c.col).max())
    else {
        return None;
    };
    let (r0, r1) = changed.iter().fold((u32::MAX, 0), |(a, b), c| (a.min(c.row), b.max(c.row)));
    let (c0, r0) = (c0.saturating_sub(1), r0.saturating_sub(1));
    let (c1, r1) = ((c1 + 1).min(spec.cols() - 1), (r1 + 1).min(spec.rows() - 1));
    let (w, h) = ((c1 - c0 + 1) as usize, (r1 - r0 + 1) as usize);
    if w * h <= 64 * changed.len() {
        // A window over the changes: mark, then read in order.
        marks.clear();
        marks.resize(w * h, 0);
        let cols = spec.cols() as usize;
        for x in changed {
            // Half-open: an inclusive range's loop carries a flag for its last value.
            let (rows, columns) = (
                x.row.saturating_sub(1).max(r0)..(x.row + 1).min(r1) + 1,
                x.col.saturating_sub(1).max(c0)..(x.col + 1).min(c1) + 1,
            );
            let Some((cells, steps)) = resting else {
                for row in rows {
                    for col in columns.clone() {
                        marks[(row - r0) as usize * w + (col - c0) as usize] |= AROUND;
                    }
                }
                continue;
            };
            let g = cells.g(x.row as usize * cols + x.col as usize);
            let (straight, diagonal) = (steps.straight.saturating_add(g), steps.diagonal.saturating_add(g));
            for row in rows {
                for col in columns.clone() {
                    let via = if row != x.row && col != x.col { diagonal } else { straight };
                    let rests =
                        (row, col) != (x.row, x.col) && cells.rhs(row as usize * cols + col as usize) >= via;
                    marks[(row - r0) as usize * w + (col - c0) as usize] |=
                        AROUND | if rests { RESTS } else { 0 };
                }
            }
        }
        for (dr, line) in marks.chunks_exact(w).enumerate() {
            let row = r0 + dr as u32;
            out.extend(
                line.iter()
                    .enumerate()
                    .filter(|&(_, &m)| m & AROUND != 0)
                    .map(|(dc, _)| Cell::new(c0 + dc as u32, row)),
            );
        }
        Some(Window { c0: c0 as usize, r0: r0 as usize, w })
    } else {
        // Scattered changes (several looks between two plans).
        out.extend(
            changed.iter().flat_map(|&x| {
                MOVES.iter().filter_map(move |&(dc, dr, _)| spec.offset(x, dc, dr)).chain([x])
            }),
        );
        out.sort_unstable_by_key(|c| (c.row, c.col));
        out.dedup();
        None
    }
}

impl OnlinePlanner for DStarLite {
    fn retarget(&mut self, goal: Cell) {
        if self.last_start.is_none() {
            // Nothing planned since the last reset: only the goal holds a value.
            let gi = self.spec.index(self.goal);
            self.cells.clear(gi);
            if let Some(cells) = &mut self.touched {
                cells.clear();
            }
        } else {
            match self.touched.take() {
                Some(mut cells) => {
                    for &i in &cells {
                        let i = i as usize;
                        self.cells.clear(i);
                    }
                    cells.clear();
                    self.touched = Some(cells);
                }
                None => {
                    self.cells.reset();
                    self.touched = Some(Vec::new());
                }
            }
        }
        self.open.clear();
        self.km = 0;
        self.last_start = None;
        self.pending.clear();
        self.path.clear();
        self.goal = goal;
        self.seed_goal();
    }

    fn observe(&mut self, _known: &OccupancyGrid, changed: &[Cell]) {
        self.pending.extend_from_slice(changed);
    }

    fn plan_from(&mut self, known: &OccupancyGrid, from: Cell) -> Result<Plan, PlanError> {
        crate::plan::cost::per_move_rule!(self.model, |model| self.plan_with(model, known, from))
    }

    fn name(&self) -> &'static str {
        "dstar-lite"
    }

    /// The records of the cells holding a value (found by a pass over them all) and the rest
    /// of the state: a drive's start on a large grid reaches a small part of it.
    fn snapshot(&self) -> Option<Snapshot> {
        let valued =
            self.cells.0.iter().enumerate().filter(|(_, r)| **r != [0; 3]).map(|(i, r)| (i as u32, *r));
        Some(Snapshot::of(Saved {
            model: self.model,
            heuristic: self.heuristic,
            spec: self.spec,
            goal: self.goal,
            valued: valued.collect(),
            open: self.open.clone(),
            km: self.km,
            last_start: self.last_start,
            pending: self.pending.clone(),
            expanded: self.expanded,
            path: self.path.clone(),
        }))
    }

    fn restore(&mut self, snapshot: &Snapshot) -> bool {
        let Some(s) = snapshot.get::<Saved>() else { return false };
        if (s.model, s.heuristic, s.spec) != (self.model, self.heuristic, self.spec) {
            return false;
        }
        // Reset: every record zero but the goal's, which the snapshot holds too.
        self.retarget(s.goal);
        let touched = self.touched.get_or_insert_with(Vec::new);
        touched.clear();
        for &(i, record) in &s.valued {
            self.cells.0[i as usize] = record;
            touched.push(i);
        }
        self.open.copy_from(&s.open);
        self.km = s.km;
        self.last_start = s.last_start;
        self.pending.clone_from(&s.pending);
        self.expanded = s.expanded;
        self.path.clone_from(&s.path);
        true
    }
}

impl DStarLite {
    /// [`OnlinePlanner::plan_from`] under `model`, `self.model` passed in as a constant (see
    /// `per_move_rule`).
    #[inline(always)]
    fn plan_with(&mut self, model: CostModel, known: &OccupancyGrid, from: Cell) -> Result<Plan, PlanError> {
        if from == self.goal {
            return Ok(Plan { cells: vec![from], cost: 0.0, expanded: 0 });
        }
        if model.blocks() && known.is_obstacle(self.goal) {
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
        let mut pending = std::mem::take(&mut self.pending);
        let changed = !pending.is_empty();
        let blocks = model.blocks();
        // New obstacles only take moves away or make them dearer (every model prices an obstacle
        // above any other cell): a cell with no way to the goal (rhs INF: no successor has a
        // value) still has none.
        let only_obstacles = pending.iter().all(|&x| known.is_obstacle(x));
        let (mut around, mut marks) = std::mem::take(&mut self.around);
        // Where the look found only obstacles, the cells whose rhs may rest on a move it took
        // away, marked before any change is cleared below (the test reads the changes' values):
        // the others keep their rhs without a lookahead (on set B at radius 5, 61 % of them).
        let values = only_obstacles.then_some((&self.cells, self.ticks));
        let window = around_changes(&self.spec, &pending, &mut around, &mut marks, values);
        let resting = window.filter(|_| only_obstacles);
        if let Some(window) = resting
            && model.diagonals_need_sides()
        {
            self.mark_resting_past(&pending, &mut marks, window);
        }
        for &u in &around {
            let (ui, col, row) = (self.spec.index(u), u.col as usize, u.row as usize);
            if only_obstacles && self.cells.rhs(ui) == INF && u != from {
                continue;
            }
            if blocks && u != from && known.is_obstacle_at(ui) {
                // No move enters it: nothing depends on its value, and it need not be searched.
                self.cells.clear(ui);
                continue;
            }
            let keeps = resting.is_some_and(|w| marks[w.index(u)] & RESTS == 0);
            if u != self.goal && !keeps {
                self.set_rhs(ui, self.lookahead(model, known, ui, col, row));
            }
            debug_assert!(
                u == self.goal || !keeps || self.lookahead(model, known, ui, col, row) == self.cells.rhs(ui),
                "{u:?} rests on no move the look took away, yet its rhs changed"
            );
            self.update_vertex(ui, col, row, from);
        }
        // Their allocations back, for the next plan's changes.
        pending.clear();
        self.pending = pending;
        self.around = (around, marks);
        if blocks && from != self.goal && known.is_obstacle(from) {
            // A start in an obstacle (noise pushed the robot there) is searched from, like A*'s;
            // its value was not kept while it was not the start.
            let (fi, col, row) = (self.spec.index(from), from.col as usize, from.row as usize);
            self.set_rhs(fi, self.lookahead(model, known, fi, col, row));
            self.update_vertex(fi, col, row, from);
        }
        self.compute_shortest_path(model, known, from);
        let expanded = self.expanded - before;
        // The optimised loop may stop with the start overconsistent (g > rhs); its rhs, the best
        // successor's cost-to-goal plus the step, is then exact.
        let ticks = self.cells.rhs(self.spec.index(from));
        if ticks == INF {
            // The last path was made on a map this call's changes may have altered: the next
            // plan, even one with nothing new to repair, must check it again (kept unchecked, a
            // robot pushed into an obstacle cell after two failed plans was handed a diagonal
            // past a corner that had since been sensed blocked).
            self.path.clear();
            return Err(PlanError::NoPath);
        }
        let cells = self.extract(model, known, from, !changed && expanded == 0).ok_or(PlanError::NoPath)?;
        Ok(Plan { cells, cost: self.model.cost_of_ticks(ticks, &self.spec), expanded })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A free grid `cols` x `rows` of 1 m cells with a wall in column `col` over `rows_walled`.
    fn walled(
        cols: u32,
        rows: u32,
        col: u32,
        rows_walled: std::ops::Range<u32>,
    ) -> (GridSpec, OccupancyGrid) {
        let spec = GridSpec::with_size(cols, rows, 1.0).unwrap();
        let mut truth = OccupancyGrid::filled(spec, crate::grid::CellState::Free);
        for row in rows_walled {
            truth.set(Cell::new(col, row), crate::grid::CellState::Occupied);
        }
        (spec, truth)
    }

    /// A new record is all zero bytes (what the allocator hands out as untouched pages) and
    /// reads as no value, not queued; each field keeps what is stored, and clearing forgets it.
    #[test]
    fn a_zeroed_record_is_a_cell_without_value_or_key() {
        let mut cells = Vertices::new(3);
        assert!(cells.0.iter().all(|r| *r == [0; 3]));
        assert_eq!((cells.g(1), cells.rhs(1), cells.key(1)), (INF, INF, ABSENT));
        let key = key_of(7 << 32, tie_break(5, 0));
        cells.set_g(1, 5);
        cells.set_rhs(1, 0);
        cells.set_key(1, key);
        assert_eq!((cells.g(1), cells.rhs(1), cells.key(1)), (5, 0, key));
        assert_eq!(cells.rank(1), rank(key));
        assert_eq!((cells.g(0), cells.rhs(2), cells.key(2)), (INF, INF, ABSENT), "neighbours untouched");
        cells.clear(1);
        assert_eq!(cells.0[1], [0; 3]);
    }

    /// Both ways of listing the cells around changes (a window, or sorting) give every cell
    /// within one move of a change, once, in row-major order.
    #[test]
    fn the_cells_around_changes_are_each_neighbourhood_once_in_order() {
        let spec = GridSpec::with_size(40, 30, 1.0).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        // Kept over the rounds, as a planner keeps them: nothing of one round shows in the next.
        let (mut out, mut marked) = (Vec::new(), Vec::new());
        for round in 0..200 {
            // Clustered changes (the window) and a few far apart (sorting), edges included.
            let n = rng.random_range(1..12);
            let spread = if round % 2 == 0 { 4 } else { 40 };
            let (oc, or) = (rng.random_range(0..40), rng.random_range(0..30));
            let changed: Vec<Cell> = (0..n)
                .map(|_| {
                    let col = (oc + rng.random_range(0..spread)).min(39);
                    let row = (or + rng.random_range(0..spread)).min(29);
                    Cell::new(col, row)
                })
                .collect();
            let mut want: Vec<Cell> = (0..spec.len())
                .map(|i| spec.cell(i))
                .filter(|c| changed.iter().any(|x| x.col.abs_diff(c.col) <= 1 && x.row.abs_diff(c.row) <= 1))
                .collect();
            want.sort_by_key(|c| (c.row, c.col));
            around_changes(&spec, &changed, &mut out, &mut marked, None);
            assert_eq!(out, want, "{changed:?}");
        }
        assert!(around_changes(&spec, &[], &mut out, &mut marked, None).is_none());
        assert!(out.is_empty());
    }

    /// Retargeting resets the listed cells, or every cell where nothing was listed (a planner
    /// built for one goal) or the list outgrew the grid: the next goal's plans are a new
    /// planner's either way.
    #[test]
    fn retargeting_resets_the_listed_cells_or_all_of_them() {
        let (spec, truth) = walled(9, 7, 4, 1..6);
        let model = CostModel::Octile { corner_cutting: false };
        let run = |p: &mut DStarLite, goal: Cell| {
            let mut known = OccupancyGrid::filled(spec, crate::grid::CellState::Unknown);
            let mut at = Cell::new(0, 3);
            let mut plans = Vec::new();
            while at != goal && plans.len() < 100 {
                let changed = super::super::sensing::sense(&truth, &mut known, at, 1).changed;
                p.observe(&known, &changed);
                let plan = p.plan_from(&known, at).unwrap();
                at = plan.cells[1];
                plans.push(plan);
            }
            plans
        };
        let mut kept = DStarLite::new(model, Heuristic::Octile, spec, Cell::new(8, 3));
        run(&mut kept, Cell::new(8, 3));
        assert!(kept.touched.is_none(), "a planner built for one goal lists nothing");
        // Unlisted, then listed, then past the grid's size and unlisted again, then listed.
        for (k, goal) in
            [Cell::new(8, 0), Cell::new(8, 6), Cell::new(7, 1), Cell::new(8, 5)].into_iter().enumerate()
        {
            if k == 2 {
                for i in 0..2 * spec.len() {
                    kept.set_rhs(i % spec.len(), 1);
                    kept.set_rhs(i % spec.len(), INF);
                }
                assert!(kept.touched.is_none(), "the list gave up past the grid's size");
            }
            kept.retarget(goal);
            assert_eq!(kept.touched.as_ref().map(Vec::len), Some(1), "only the goal holds a value");
            let mut fresh = DStarLite::new(model, Heuristic::Octile, spec, goal);
            assert_eq!(run(&mut kept, goal), run(&mut fresh, goal));
        }
    }

    /// A planner restored from a snapshot, whatever it held before (another goal, a search of its
    /// own), goes on planning exactly as the planner the snapshot was made from; one of another
    /// cost model refuses it and is left as it was.
    #[test]
    fn a_planner_restored_from_a_snapshot_plans_as_the_original() {
        let (spec, truth) = walled(14, 9, 6, 0..7);
        let model = CostModel::Octile { corner_cutting: false };
        let (start, goal) = (Cell::new(1, 2), Cell::new(12, 3));
        // Senses and plans from `at` until the goal: every plan, with its expansions.
        let go = |p: &mut dyn OnlinePlanner, known: &mut OccupancyGrid, mut at: Cell, goal: Cell| {
            let mut plans = Vec::new();
            while at != goal && plans.len() < 100 {
                let changed = super::super::sensing::sense(&truth, known, at, 1).changed;
                p.observe(known, &changed);
                let plan = p.plan_from(known, at).unwrap();
                at = plan.cells[1];
                plans.push(plan);
            }
            plans
        };
        let mut original = DStarLite::new(model, Heuristic::Octile, spec, goal);
        let mut known = OccupancyGrid::filled(spec, crate::grid::CellState::Unknown);
        let changed = super::super::sensing::sense(&truth, &mut known, start, 1).changed;
        original.observe(&known, &changed);
        let first = original.plan_from(&known, start).unwrap();
        assert!(first.expanded > 0);
        let snapshot = original.snapshot().unwrap();
        let next = first.cells[1];
        let want = go(&mut original, &mut known.clone(), next, goal);

        let mut copy = DStarLite::new(model, Heuristic::Octile, spec, Cell::new(0, 8));
        go(
            &mut copy,
            &mut OccupancyGrid::filled(spec, crate::grid::CellState::Unknown),
            Cell::new(13, 0),
            Cell::new(0, 8),
        );
        assert!(copy.restore(&snapshot));
        assert_eq!(copy.goal, goal);
        assert_eq!(go(&mut copy, &mut known.clone(), next, goal), want);
        // Retargeted after a copy, it plans as a new planner.
        let far = Cell::new(13, 8);
        copy.retarget(far);
        let mut fresh = DStarLite::new(model, Heuristic::Octile, spec, far);
        let blank = || OccupancyGrid::filled(spec, crate::grid::CellState::Unknown);
        assert_eq!(go(&mut copy, &mut blank(), start, far), go(&mut fresh, &mut blank(), start, far));

        let mut other =
            DStarLite::new(CostModel::Octile { corner_cutting: true }, Heuristic::Octile, spec, goal);
        assert!(!other.restore(&snapshot));
        assert_eq!(other.last_start, None, "left as it was");
        let replanner = super::super::Replanner::new(crate::plan::AStar::new(model, Heuristic::Octile), goal);
        assert!(!other.restore(&replanner.snapshot().unwrap()), "another kind's snapshot");
    }

    /// On random grids and models, a snapshot taken anywhere in a run (after a look, before its
    /// plan: with changes pending) and restored into a planner that ran elsewhere gives the rest of
    /// the run plan for plan, expansions included.
    #[test]
    fn a_snapshot_taken_anywhere_in_a_run_continues_it() {
        use crate::grid::CellState;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let models = [
            CostModel::Octile { corner_cutting: false },
            CostModel::Octile { corner_cutting: true },
            CostModel::Unit { obstacles: crate::plan::Obstacles::Costly },
            CostModel::Unit { obstacles: crate::plan::Obstacles::Blocked },
        ];
        let mut continued = 0;
        for round in 0..300 {
            let model = models[round % models.len()];
            let (cols, rows) = (rng.random_range(4..24), rng.random_range(4..24));
            let spec = GridSpec::with_size(cols, rows, 1.0).unwrap();
            let mut truth = OccupancyGrid::filled(spec, CellState::Free);
            let density = rng.random_range(0.0..0.35);
            for i in 0..spec.len() {
                if rng.random_bool(density) {
                    truth.set(spec.cell(i), CellState::Occupied);
                }
            }
            let cell = |rng: &mut rand_chacha::ChaCha8Rng| {
                Cell::new(rng.random_range(0..cols), rng.random_range(0..rows))
            };
            let (start, goal) = (cell(&mut rng), cell(&mut rng));
            truth.set(start, CellState::Free);
            truth.set(goal, CellState::Free);
            let radius = rng.random_range(1..4);
            let cut = rng.random_range(0..12);
            // Looks and plans from `at` until the goal, a failure or 200 plans; the snapshot and
            // known map just before the plan numbered `cut`, if the run gets there.
            let run = |p: &mut DStarLite, known: &mut OccupancyGrid, mut at: Cell, cut: Option<usize>| {
                let (mut plans, mut taken) = (Vec::new(), None);
                while at != p.goal && plans.len() < 200 {
                    let changed = super::super::sensing::sense(&truth, known, at, radius).changed;
                    p.observe(known, &changed);
                    if Some(plans.len()) == cut {
                        taken = Some((p.snapshot().unwrap(), known.clone(), at));
                    }
                    let Ok(plan) = p.plan_from(known, at) else { break };
                    at = plan.cells[1];
                    plans.push(plan);
                }
                (plans, taken)
            };
            let blank = || OccupancyGrid::filled(spec, CellState::Unknown);
            let mut original = DStarLite::new(model, Heuristic::Octile, spec, goal);
            let (plans, taken) = run(&mut original, &mut blank(), start, Some(cut));
            let Some((snapshot, known, at)) = taken else { continue };
            let mut copy = DStarLite::new(model, Heuristic::Octile, spec, cell(&mut rng));
            run(&mut copy, &mut blank(), cell(&mut rng), None);
            assert!(copy.restore(&snapshot));
            let (rest, _) = run(&mut copy, &mut known.clone(), at, None);
            assert_eq!(rest, plans[cut..], "round {round} {model:?}");
            continued += 1;
        }
        assert!(continued > 120, "only {continued} runs reached their cut");
    }
}
