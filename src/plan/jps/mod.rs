//! Jump Point Search (Harabor & Grastien, "Online Graph Pruning for Pathfinding on Grid Maps",
//! AAAI 2011), for uniform-cost octile grids where a diagonal move needs both cells beside it
//! free (the Moving AI rule, [`CostModel::Octile`] without corner cutting).
//!
//! A* over jump points: from each node only the "natural" and "forced" neighbours are followed,
//! and each direction is scanned until a cell that has a forced neighbour, the goal, or a wall.
//! Without corner cutting only straight scans find forced neighbours: a cell is a jump point of
//! a horizontal scan when a cell above or below it is free but the one behind that is blocked
//! (it cannot be reached diagonally from behind). A diagonal ray is walked to its end, and the
//! jump points its cells' straight scans find are queued directly, reached diagonally then
//! straight: the ray's own turning points are never queued ("jps2", Harabor & Grastien, ICAPS
//! 2014; on den520d 37,063 expansions against 84,549). Plans are optimal and equal A*'s cost;
//! the returned cells are the full path, each jump point joined to the next by a diagonal run
//! and a straight one.
//!
//! A jump either scans bit rows of the grid 64 cells at a time ([`bits`]) or, once the same
//! grid is planned on again, reads a table of jump distances built for it ([`table`], JPS+);
//! [`Precompute`] chooses.
//!
//! [`CostModel::Octile`]: super::CostModel::Octile

mod bits;
mod space;
mod table;

use self::bits::Bits;
use self::space::SearchSpace;
use self::table::JumpTable;
use super::open_list::Open;
use super::{Plan, Planner};
use crate::error::PlanError;
use crate::grid::{Cell, OccupancyGrid};

/// When JPS builds its table of jump distances for a grid.
///
/// The table takes one pass per direction over every cell to build (0.1-65 ms on the Moving AI
/// maps, as much as some 100-400 of their JPS queries) and 16 bytes per cell; afterwards a jump
/// is one read instead of a scan.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Precompute {
    /// Never: every jump scans the bit rows.
    Never,
    /// For the second query on the same grid version: a single plan pays nothing extra, a
    /// batch of queries on a static map gets the table from its second query on. The table is
    /// built only for grids of up to [`MAX_TABLE_CELLS`] cells, and kept only where jumps are
    /// long enough to pay for reading it ([`MIN_REACH`]).
    #[default]
    OnReuse,
    /// Before the first query on each grid version, and kept whatever the jumps' length.
    Always,
}

/// The mean jump, in cells, over every free cell and direction, below which JPS drops its
/// table and scans: in 1-wide mazes and dense random obstacles jumps stop after a cell or two,
/// a scan finds that in the first word of its bit rows, and the table's 16 bytes per cell only
/// crowd the cache. Measured on the Moving AI maps (mean jump in brackets): maze512-1-0 (0.57)
/// and random512-40-0 (0.60) planned 26-35 % slower with the table; random512-10-0 (2.1) as
/// fast; the others (4.7 and up) as fast or up to 40 % faster.
pub const MIN_REACH: f64 = 3.0;

/// The largest grid JPS builds its table for by itself (16 MB of table): beyond it the table
/// outgrows the caches and gains nothing. Measured: Berlin_0_1024 (2^20 cells) and orz900d
/// (978,096) within 5 % either way, a generated 4096 x 4096 map with 10 %
/// random obstacles about four times slower on its second query (the build included).
pub const MAX_TABLE_CELLS: usize = 1 << 20;

/// JPS with its own reusable search space, and the bit rows (and perhaps the jump table) of
/// the last grid it planned on.
#[derive(Debug, Clone, Default)]
pub struct Jps {
    precompute: Precompute,
    space: SearchSpace,
    bits: Option<Bits>,
    table: Option<JumpTable>,
    /// The grid version whose table was built and found not worth keeping.
    declined: Option<(u64, u64)>,
    /// The jump points an expansion finds, in the order found, relaxed after its scans.
    successors: Vec<(i32, i32)>,
}

impl Jps {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn with_precompute(precompute: Precompute) -> Self {
        Jps { precompute, ..Self::default() }
    }

    /// Builds the jump table for `grid` now rather than on its second query, so that no query
    /// pays for it; it is built and kept as the policy says (nothing happens under
    /// [`Precompute::Never`], nor under [`Precompute::OnReuse`] beyond [`MAX_TABLE_CELLS`]),
    /// and a grid wider or taller than 32,767 cells always scans.
    pub fn precompute(&mut self, grid: &OccupancyGrid) {
        self.prepare(grid, true);
    }

    /// Whether a jump table is kept (for the last grid planned on).
    pub fn has_table(&self) -> bool {
        self.table.is_some()
    }

    /// Brings the bit rows, and the table when the policy asks for it (or `now`), up to the
    /// grid's version.
    fn prepare(&mut self, grid: &OccupancyGrid, now: bool) {
        let version = grid.version();
        let reused = self.bits.as_ref().is_some_and(|b| b.version == version);
        if !reused {
            self.bits = Some(Bits::of(grid));
        }
        if self.table.as_ref().is_some_and(|t| t.version != version) {
            self.table = None;
        }
        let wanted = match self.precompute {
            Precompute::Never => false,
            Precompute::OnReuse => (reused || now) && grid.spec().len() <= MAX_TABLE_CELLS,
            Precompute::Always => true,
        };
        if wanted && self.table.is_none() && self.declined != Some(version) && JumpTable::fits(grid) {
            let table = JumpTable::build(grid);
            if self.precompute == Precompute::Always || table.reach >= MIN_REACH {
                self.table = Some(table);
            } else {
                self.declined = Some(version);
            }
        }
    }
}

/// The grid seen through its bit rows, at signed coordinates (outside is a wall), and through
/// its jump table when there is one.
struct Walk<'a> {
    bits: &'a Bits,
    table: Option<&'a JumpTable>,
    /// The start, when it is an obstacle (noise can put a robot there): the table knows nothing
    /// of obstacles, so jumps from it scan. From a free start the table reads as from any node.
    blocked_start: Option<(i32, i32)>,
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

    /// Hands `found` the successors of (x, y) reached moving (dx, dy) (zero at the start):
    /// from the table when there is one ([`JumpTable::successors`]), else by scans, every
    /// successor, the goal among them when a scan or ray passes it.
    #[inline]
    fn successors(&self, x: i32, y: i32, (dx, dy): (i32, i32), found: &mut impl FnMut(i32, i32)) {
        match self.table {
            // The table knows nothing of obstacles, and its forced-neighbour test takes the cell
            // behind a node to be free (the node was reached through it): so the blocked start,
            // the cell behind itself, and a node entered straight from it scan.
            Some(table) if Some((x - dx, y - dy)) != self.blocked_start => {
                table.successors(x, y, (dx, dy), self.goal, found)
            }
            _ => {
                let mut dirs = Directions::default();
                self.directions(x, y, dx, dy, &mut dirs);
                for &(ex, ey) in dirs.as_slice() {
                    if ex != 0 && ey != 0 {
                        self.diagonal(x, y, ex, ey, found);
                    } else if let Some((jx, jy)) = self.straight(x, y, ex, ey) {
                        found(jx, jy);
                    }
                }
            }
        }
    }

    /// The scan from (x, y) in straight direction (dx, dy): the next jump point or the goal.
    #[inline]
    fn straight(&self, x: i32, y: i32, dx: i32, dy: i32) -> Option<(i32, i32)> {
        if dy == 0 { self.scan_x(x + dx, y, dx) } else { self.scan_y(x, y + dy, dy) }
    }

    /// Walks the diagonal ray from (x, y) in direction (dx, dy) by scans and hands `found` what
    /// the straight scans from each of its cells find (jump points, or the goal), and the goal
    /// if the ray meets it. The ray's own turning points are not queued (Harabor & Grastien's
    /// "jps2", ICAPS 2014): expanding one would only run those same scans and go on along the
    /// diagonal, and skipping the queue halves the nodes a search pushes and pops. A node found
    /// so is reached diagonally, then straight: see [`arrival`]. [`JumpTable::successors`] walks
    /// the same ray by the table.
    fn diagonal(&self, x: i32, y: i32, dx: i32, dy: i32, found: &mut impl FnMut(i32, i32)) {
        // The first move was checked by `directions`.
        let (mut cx, mut cy) = (x + dx, y + dy);
        loop {
            if !self.free(cx, cy) {
                return;
            }
            if (cx, cy) == self.goal {
                found(cx, cy);
                return;
            }
            if let Some((fx, fy)) = self.scan_x(cx + dx, cy, dx) {
                found(fx, fy);
            }
            if let Some((fx, fy)) = self.scan_y(cx, cy + dy, dy) {
                found(fx, fy);
            }
            if !(self.free(cx + dx, cy) && self.free(cx, cy + dy)) {
                return;
            }
            cx += dx;
            cy += dy;
        }
    }

    /// The directions to scan from (x, y), reached moving (dx, dy) (zero at the start).
    fn directions(&self, x: i32, y: i32, dx: i32, dy: i32, out: &mut Directions) {
        out.len = 0;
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
            // Straight: ahead, and each forced side (free, with the cell behind it blocked: a
            // free one there reaches the side as cheaply diagonally) with the diagonal beside it.
            let (sx, sy) = (dy, dx); // a perpendicular
            let ahead = self.free(x + dx, y + dy);
            for side in [1, -1] {
                let (px, py) = (sx * side, sy * side);
                if self.free(x + px, y + py) && !self.free(x - dx + px, y - dy + py) {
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

/// The directions to scan from a node, at most eight: on the stack, since a query on a small
/// map expands a node or two and its allocations were a third of its time (arena).
#[derive(Debug, Default)]
struct Directions {
    dirs: [(i32, i32); 8],
    len: usize,
}

impl Directions {
    #[inline]
    fn push(&mut self, d: (i32, i32)) {
        self.dirs[self.len] = d;
        self.len += 1;
    }

    fn as_slice(&self) -> &[(i32, i32)] {
        &self.dirs[..self.len]
    }
}

/// A finished search: its cost and expansions, and where its jump points end, for
/// [`Jps::unfold`]. Apart from the path's cells so that a benchmark can time the search alone, as
/// other JPS implementations report theirs.
#[derive(Debug, Clone, Copy)]
pub struct JumpPoints {
    pub cost: f64,
    pub expanded: usize,
    /// The goal's index, whose parents lead back to the start; `None` when start is the goal.
    end: Option<usize>,
    start: Cell,
}

impl Jps {
    /// Searches over jump points only, leaving them in the search space: [`Jps::unfold`] turns
    /// them into cells until the next search. Costs in metres (`r` per straight move).
    ///
    /// ```
    /// use gridnav::grid::{Cell, CellState, GridSpec, OccupancyGrid};
    /// use gridnav::plan::{Jps, Planner};
    /// let mut grid = OccupancyGrid::filled(GridSpec::with_size(8, 5, 1.0)?, CellState::Free);
    /// (0..4).for_each(|row| grid.set(Cell::new(4, row), CellState::Occupied));
    /// let mut jps = Jps::new();
    /// let found = jps.search(&grid, Cell::new(0, 0), Cell::new(7, 0))?;
    /// let cells = jps.unfold(&grid, &found);
    /// // Up the free column past the wall's top and down again: 5 straight moves, 5 diagonal.
    /// assert_eq!(cells.len(), 11);
    /// assert!((found.cost - (5.0 + 5.0 * std::f64::consts::SQRT_2)).abs() < 1e-9);
    /// assert_eq!(jps.plan(&grid, Cell::new(0, 0), Cell::new(7, 0))?.cells, cells);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn search(&mut self, grid: &OccupancyGrid, start: Cell, goal: Cell) -> Result<JumpPoints, PlanError> {
        let spec = *grid.spec();
        let model = super::CostModel::Octile { corner_cutting: false };
        let ticks = model.step_ticks(&spec);
        if start == goal {
            return Ok(JumpPoints { cost: 0.0, expanded: 0, end: None, start });
        }
        if grid.is_obstacle(goal) {
            return Err(PlanError::GoalOccupied(goal));
        }
        let g_xy = (goal.col as i32, goal.row as i32);
        self.prepare(grid, false);
        let Some(bits) = self.bits.as_ref() else { return Err(PlanError::NoPath) };
        let s_xy = (start.col as i32, start.row as i32);
        let blocked_start = (!bits.rows.free(s_xy.0, s_xy.1)).then_some(s_xy);
        let walk = Walk { bits, table: self.table.as_ref(), blocked_start, goal: g_xy };
        // The octile distance: the exact cost of a straight or diagonal run, and the heuristic
        // (`Heuristic::Octile`'s ticks, the octile model's carrying no length), from the two
        // costs held by value: through the model the relaxing closure, which is not inlined
        // into the diagonal walk, re-read and re-tested it on every call.
        let (straight, diagonal) = (ticks.straight, ticks.diagonal);
        debug_assert_eq!(ticks.length, super::cost::LengthTicks::NONE);
        let octile = move |dx: u32, dy: u32| super::cost::octile_ticks(dx, dy, straight, diagonal);
        let h = |x: i32, y: i32| octile(x.abs_diff(g_xy.0), y.abs_diff(g_xy.1));
        let index = |x: i32, y: i32| (y * spec.cols() as i32 + x) as usize;
        let (space, successors) = (&mut self.space, &mut self.successors);
        // The longest jump crosses the grid.
        space.begin(spec.len(), octile(spec.cols(), spec.rows()));
        let si = spec.index(start);
        space.set(si, 0, u32::MAX);
        space.push_start(Open { f: h(start.col as i32, start.row as i32), index: si as u32 });
        let mut expanded = 0;
        let goal_i = spec.index(goal);
        while let Some(Open { f, index: ui }) = space.pop() {
            let ui = ui as usize;
            if !space.expand(ui) {
                continue;
            }
            let g = space.g(ui);
            if ui == goal_i {
                let cost = model.cost_of_ticks(g, &spec);
                return Ok(JumpPoints { cost, expanded, end: Some(goal_i), start });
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
                    arrival(x - px, y - py)
                }
            };
            // Found first, then relaxed in the same order (the scans read no search state, so
            // it is the same search): the diagonal walk's loop then holds only its jumps, and
            // the relaxing is one inlined loop rather than a call per jump point, which cost a
            // quarter of its instructions in saving registers and reloading what it captured.
            successors.clear();
            walk.successors(x, y, (dx, dy), &mut |jx, jy| successors.push((jx, jy)));
            for &(jx, jy) in successors.iter() {
                let ji = index(jx, jy);
                let g_next = g.saturating_add(octile(jx.abs_diff(x), jy.abs_diff(y)));
                if g_next < space.g(ji) {
                    space.set(ji, g_next, ui as u32);
                    space.push(Open { f: g_next.saturating_add(h(jx, jy)), index: ji as u32 }, f);
                }
            }
        }
        Err(PlanError::NoPath)
    }

    /// The full cell path of `search`, the last one made on `grid`.
    pub fn unfold(&self, grid: &OccupancyGrid, search: &JumpPoints) -> Vec<Cell> {
        match search.end {
            Some(end) => unfold(&self.space, grid.spec(), end),
            None => vec![search.start],
        }
    }
}

impl Planner for Jps {
    /// Plans under [`CostModel::Octile`](super::CostModel::Octile) without corner cutting,
    /// costs in metres (`r` per straight move).
    fn plan(&mut self, grid: &OccupancyGrid, start: Cell, goal: Cell) -> Result<Plan, PlanError> {
        let search = self.search(grid, start, goal)?;
        Ok(Plan { cells: self.unfold(grid, &search), cost: search.cost, expanded: search.expanded })
    }
}

/// The direction a node is entered in, from its offset to its parent: a node found from a
/// diagonal ray is reached diagonally first, then straight along the longer axis.
#[inline]
fn arrival(dx: i32, dy: i32) -> (i32, i32) {
    match dx.abs().cmp(&dy.abs()) {
        std::cmp::Ordering::Greater => (dx.signum(), 0),
        std::cmp::Ordering::Less => (0, dy.signum()),
        std::cmp::Ordering::Equal => (dx.signum(), dy.signum()),
    }
}

/// The full cell path: jump points from the goal back to the start, each joined to the next by
/// a diagonal run and then a straight one (either may be empty). Written from the end into one
/// allocation of the path's length, counted first.
fn unfold(space: &SearchSpace, spec: &crate::grid::GridSpec, goal: usize) -> Vec<Cell> {
    // The jump from a node's parent to it: the parent, and the offset.
    let jump = |at: usize| match space.parent(at) {
        u32::MAX => None,
        p => {
            let (a, b) = (spec.cell(p as usize), spec.cell(at));
            Some((p as usize, a, b.col as i64 - a.col as i64, b.row as i64 - a.row as i64))
        }
    };
    let mut len = 1;
    let mut at = goal;
    while let Some((p, _, ox, oy)) = jump(at) {
        len += ox.abs().max(oy.abs()) as usize;
        at = p;
    }
    let mut cells = vec![spec.cell(at); len];
    let (mut end, mut at) = (len, goal);
    while let Some((p, a, ox, oy)) = jump(at) {
        // From a: the diagonal moves first, then straight along the longer axis; a step is an
        // add per axis (wrapping: a negative step is its two's complement), a cell a store.
        let (sx, sy) = (ox.signum() as u32, oy.signum() as u32);
        let steps = ox.abs().max(oy.abs()) as usize;
        let (run, straight) = if ox.abs() > oy.abs() { (oy.abs(), (sx, 0)) } else { (ox.abs(), (0, sy)) };
        let (diagonal, rest) = cells[end - steps..end].split_at_mut(run as usize);
        let (mut c, mut r) = (a.col, a.row);
        for cell in diagonal {
            (c, r) = (c.wrapping_add(sx), r.wrapping_add(sy));
            *cell = Cell::new(c, r);
        }
        for cell in rest {
            (c, r) = (c.wrapping_add(straight.0), r.wrapping_add(straight.1));
            *cell = Cell::new(c, r);
        }
        end -= steps;
        at = p;
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CellState, GridSpec};

    fn plan_twice(jps: &mut Jps, grid: &OccupancyGrid) {
        let far = Cell::new(grid.spec().cols() - 1, grid.spec().rows() - 1);
        for _ in 0..2 {
            jps.plan(grid, Cell::new(0, 0), far).unwrap();
        }
    }

    #[test]
    fn the_table_is_kept_where_jumps_are_long_and_dropped_where_they_are_short() {
        let spec = GridSpec::with_size(41, 41, 1.0).unwrap();
        let open = OccupancyGrid::filled(spec, CellState::Free);
        let mut jps = Jps::new();
        jps.plan(&open, Cell::new(0, 0), Cell::new(40, 40)).unwrap();
        assert!(jps.table.is_none(), "a single query scans");
        plan_twice(&mut jps, &open);
        assert!(jps.table.as_ref().is_some_and(|t| t.reach >= MIN_REACH));
        // Free cells only at even columns and rows joined at odd ones every other row: jumps
        // of a cell or less.
        let mut dense = OccupancyGrid::filled(spec, CellState::Free);
        for i in 0..spec.len() {
            let c = spec.cell(i);
            if c.col % 2 == 1 && !c.row.is_multiple_of(4) {
                dense.set(c, CellState::Occupied);
            }
        }
        plan_twice(&mut jps, &dense);
        assert!(jps.table.is_none());
        assert_eq!(jps.declined, Some(dense.version()));
        let mut forced = Jps::with_precompute(Precompute::Always);
        plan_twice(&mut forced, &dense);
        assert!(forced.table.as_ref().is_some_and(|t| t.reach < MIN_REACH));
    }
}
