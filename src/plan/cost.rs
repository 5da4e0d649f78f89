//! Cost models: what a move to a neighbouring cell costs, and which moves are allowed.

use crate::grid::{Cell, GridSpec, OccupancyGrid};
use serde::{Deserialize, Serialize};

/// What an obstacle cell means to the unit model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Obstacles {
    /// Entering an obstacle cell costs [`OBSTACLE_COST`] instead of 1 (the study's rule): a plan
    /// always exists, and goes through obstacles only when there is no other way.
    #[default]
    Costly,
    /// Obstacle cells cannot be entered.
    Blocked,
}

/// The study's price of entering an occupied cell under the unit model.
pub const OBSTACLE_COST: f64 = 1000.0;

/// The cost of one move on an 8-connected grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "lowercase")]
pub enum CostModel {
    /// The study's model: every move costs 1 whatever its direction; entering an obstacle costs
    /// [`OBSTACLE_COST`] or is forbidden. Costs count moves, not metres.
    Unit { obstacles: Obstacles },
    /// The geometric model: `r` for a straight move, `r sqrt 2` for a diagonal (metres),
    /// obstacles impassable. Without corner cutting a diagonal move needs both cells beside it
    /// free (the Moving AI rule).
    Octile { corner_cutting: bool },
    /// Graded costs (Smac's travel cost): moving into cell b costs the octile move's length
    /// times `1 + penalty cost(b) / 252`, cells of cost 253 and above impassable, the same rule
    /// for diagonals as [`CostModel::Octile`]. On a binary grid it is the octile model.
    Costmap { corner_cutting: bool, penalty: f64 },
}

/// The costmap model's penalty unless told otherwise (Smac's default `cost_penalty`).
pub const DEFAULT_PENALTY: f64 = 2.0;

/// The largest `--cost-penalty`: costs stay far inside integer ticks.
pub const MAX_PENALTY: f64 = 1000.0;

impl Default for CostModel {
    fn default() -> Self {
        CostModel::Unit { obstacles: Obstacles::Costly }
    }
}

/// The eight moves out of one cell, in the order of [`MOVES`](super::MOVES), as arrays that
/// a search can walk without a branch per move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbours<T> {
    /// Bit `k` is set when move `k` stays on the grid and is allowed.
    pub allowed: u32,
    /// Each move's neighbour (the cell itself for moves off the grid): every entry can be read,
    /// so a search may read them all and mask by `allowed`, without a branch per move.
    pub to: [usize; 8],
    /// Each move's cost (meaningless for moves not allowed).
    pub cost: [T; 8],
    /// Bit `k` is set when neighbour `k` is an obstacle.
    pub blocked: u32,
}

impl<T: Copy> Neighbours<T> {
    /// The allowed moves' `k`, in order: one turn per allowed move, the mask's lowest bit taken
    /// each time.
    pub fn allowed_moves(&self) -> impl Iterator<Item = usize> + use<T> {
        let mut left = self.allowed;
        std::iter::from_fn(move || {
            (left != 0).then(|| {
                let k = left.trailing_zeros() as usize;
                left &= left - 1;
                k
            })
        })
    }

    /// The allowed moves as `(k, neighbour, cost)`, in the order of `k`.
    pub fn iter(&self) -> impl Iterator<Item = (usize, usize, T)> + '_ {
        self.allowed_moves().map(|k| (k, self.to[k], self.cost[k]))
    }
}

impl Neighbours<u64> {
    /// The allowed move with the least `cost + value(neighbour)` (sums saturating), the first
    /// of equals, as `(k, sum)`: a lookahead over a cell's successors.
    #[inline(always)]
    pub fn cheapest(&self, value: impl Fn(usize) -> u64) -> Option<(usize, u64)> {
        let sum = |k: usize| self.cost[k].saturating_add(value(self.to[k]));
        let mut best = None::<(usize, u64)>;
        let mut offer = |k: usize| {
            let s = sum(k);
            if best.is_none_or(|(_, b)| s < b) {
                best = Some((k, s));
            }
        };
        if self.allowed == 0xff {
            // Every move allowed, as for most cells: eight turns, no walk over the mask.
            (0..8).for_each(&mut offer);
        } else {
            self.iter().for_each(|(k, _, _)| offer(k));
        }
        best
    }
}

/// What each kind of move costs: straight and diagonal between free cells, entering an
/// obstacle straight or diagonally where the model allows it, and (costmap model) what each unit
/// of the entered cell's cost adds. `T` is `f64` for path costs in metres or moves, integer
/// ticks for the planners, whose straight and diagonal costs also carry the move's length in
/// their low digits where the model's cost does not already grow with it ([`LengthTicks`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepCosts<T = f64> {
    pub straight: T,
    pub diagonal: T,
    pub obstacle: T,
    pub obstacle_diagonal: T,
    pub per_cost_straight: T,
    pub per_cost_diagonal: T,
    /// The secondary cost inside each move's ticks (zero in floats, and where there is none).
    pub length: LengthTicks,
}

/// The length of a straight and of a diagonal move, in the units of the secondary cost that
/// the unit model's ticks carry below [`TICKS`]: among plans of the same number of moves (and
/// obstacle entries) the planners then return one of least length in metres, with the cost
/// itself, a whole number of [`TICKS`], unchanged. The pair is the finest convergent of sqrt 2
/// (`diagonal / straight`) whose longest simple path on the grid stays below one tick of
/// cost, so that no length can outweigh a move: 3363/2378 (within 6.3e-8 of sqrt 2) up to
/// 1.28 M cells, 1393/985 (3.6e-7) up to 3.08 M, coarser beyond. Lengths closer than that
/// error times the number of diagonals are ties, broken by the search order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LengthTicks {
    pub straight: u64,
    pub diagonal: u64,
}

impl LengthTicks {
    /// None: the model's cost is the length already, or grows with it.
    pub const NONE: LengthTicks = LengthTicks { straight: 0, diagonal: 0 };

    /// The finest pair for a grid of `cells` cells.
    pub fn for_cells(cells: usize) -> LengthTicks {
        // Convergents of sqrt 2, finest first.
        const PAIRS: [(u64, u64); 10] = [
            (2378, 3363),
            (985, 1393),
            (408, 577),
            (169, 239),
            (70, 99),
            (29, 41),
            (12, 17),
            (5, 7),
            (2, 3),
            (1, 1),
        ];
        let longest = cells.saturating_sub(1) as u64;
        PAIRS
            .iter()
            .find(|&&(_, d)| longest.saturating_mul(d) < TICKS)
            .map_or(LengthTicks::NONE, |&(straight, diagonal)| LengthTicks { straight, diagonal })
    }

    /// The octile distance in these units: the least length of any path `dx` columns and `dy`
    /// rows long, an exact sum of move lengths, hence a consistent estimate of the secondary
    /// cost.
    #[inline(always)]
    pub fn octile(self, dx: u32, dy: u32) -> u64 {
        octile_ticks(dx, dy, self.straight, self.diagonal)
    }
}

/// The cost of `dx` columns and `dy` rows by the cheapest straight and diagonal run, each move
/// costing `straight` or `diagonal`: the octile distance in whatever units those are.
#[inline(always)]
pub fn octile_ticks(dx: u32, dy: u32, straight: u64, diagonal: u64) -> u64 {
    let (big, small) = (dx.max(dy) as u64, dx.min(dy) as u64);
    (big - small) * straight + small * diagonal
}

/// What a move cost is made of: ticks or floats.
pub trait Step: Copy + std::ops::Add<Output = Self> + std::ops::Mul<Output = Self> + From<u8> {}
impl Step for u64 {}
impl Step for f64 {}

/// Integer costs ("ticks"): every planner searches in them, so that sums equal in exact
/// arithmetic compare equal (floating-point sums taken in different orders differ in the last
/// bit, which breaks true ties the wrong way). A straight move is [`TICKS`]; a diagonal of the
/// octile model `ceil(sqrt 2 TICKS)`, within 2.4e-10 of sqrt 2.
pub const TICKS: u64 = 1 << 32;

impl CostModel {
    /// Move costs in ticks on `spec`'s grid. Under the unit model each also carries its length
    /// ([`LengthTicks`]), so that a search on them returns, among the plans of least cost, one
    /// of least length; the octile model's cost is its length, and the costmap's grows with it.
    pub fn step_ticks(&self, spec: &GridSpec) -> StepCosts<u64> {
        let diagonal = match self {
            CostModel::Unit { .. } => TICKS,
            CostModel::Octile { .. } | CostModel::Costmap { .. } => {
                (std::f64::consts::SQRT_2 * TICKS as f64).ceil() as u64
            }
        };
        let length =
            if self.carries_length() { LengthTicks::for_cells(spec.len()) } else { LengthTicks::NONE };
        let per = |base: u64| (base as f64 * self.penalty() / 252.0).round() as u64;
        let obstacle = OBSTACLE_COST as u64 * TICKS;
        StepCosts {
            straight: TICKS + length.straight,
            diagonal: diagonal + length.diagonal,
            obstacle: obstacle + length.straight,
            obstacle_diagonal: obstacle + length.diagonal,
            per_cost_straight: per(TICKS),
            per_cost_diagonal: per(diagonal),
            length,
        }
    }

    /// Whether the model's ticks carry each move's length below its cost (the unit model's,
    /// whose cost counts moves): where they do, heuristics estimate that length too.
    #[inline(always)]
    pub const fn carries_length(&self) -> bool {
        matches!(self, CostModel::Unit { .. })
    }

    /// A path's cost from its ticks on `spec`'s grid, without the length they carry: moves
    /// (unit model) or metres.
    pub fn cost_of_ticks(&self, ticks: u64, spec: &GridSpec) -> f64 {
        if self.carries_length() {
            // A least-cost path's length stays below one tick of cost (`LengthTicks`), and the
            // cost is a whole number of moves.
            (ticks / TICKS) as f64
        } else {
            ticks as f64 * self.tick_value(spec)
        }
    }

    /// The costmap model's penalty, 0 for the others.
    pub fn penalty(&self) -> f64 {
        match self {
            CostModel::Costmap { penalty, .. } => penalty.clamp(0.0, MAX_PENALTY),
            _ => 0.0,
        }
    }

    /// The dearest single move in ticks (entering an obstacle, where that is allowed).
    pub fn dearest_step_ticks(&self, spec: &GridSpec) -> u64 {
        let ticks = self.step_ticks(spec);
        let obstacle = if self.blocks() { 0 } else { ticks.obstacle_diagonal };
        let graded = ticks.diagonal + crate::grid::cost::MAX_GRADED as u64 * ticks.per_cost_diagonal;
        ticks.straight.max(ticks.diagonal).max(obstacle).max(graded)
    }

    /// What one tick is worth: moves (unit model) or metres (octile) per tick on `spec`.
    pub fn tick_value(&self, spec: &GridSpec) -> f64 {
        self.step_costs(spec).straight / TICKS as f64
    }

    pub fn step_costs(&self, spec: &GridSpec) -> StepCosts {
        match self {
            CostModel::Unit { .. } => StepCosts {
                straight: 1.0,
                diagonal: 1.0,
                obstacle: OBSTACLE_COST,
                obstacle_diagonal: OBSTACLE_COST,
                per_cost_straight: 0.0,
                per_cost_diagonal: 0.0,
                length: LengthTicks::NONE,
            },
            CostModel::Octile { .. } | CostModel::Costmap { .. } => {
                let r = spec.cell_m();
                let d = r * std::f64::consts::SQRT_2;
                let p = self.penalty() / 252.0;
                StepCosts {
                    straight: r,
                    diagonal: d,
                    obstacle: f64::INFINITY,
                    obstacle_diagonal: f64::INFINITY,
                    per_cost_straight: r * p,
                    per_cost_diagonal: d * p,
                    length: LengthTicks::NONE,
                }
            }
        }
    }

    /// Whether some cell can never be entered (so a goal in it is unreachable).
    pub fn blocks(&self) -> bool {
        !matches!(self, CostModel::Unit { obstacles: Obstacles::Costly })
    }

    /// Whether a diagonal move needs both cells beside it free (no corner cutting): an
    /// obstacle then also takes away the diagonals past it.
    #[inline]
    pub fn diagonals_need_sides(&self) -> bool {
        matches!(
            self,
            CostModel::Octile { corner_cutting: false } | CostModel::Costmap { corner_cutting: false, .. }
        )
    }

    /// The cost of moving from `from` to its neighbour `to`, `(dc, dr)` away, or `None` when the
    /// move is not allowed. `steps` is [`step_costs`](Self::step_costs) for this grid.
    #[inline]
    pub fn move_cost<T: Step>(
        &self,
        grid: &OccupancyGrid,
        steps: StepCosts<T>,
        from: Cell,
        to: Cell,
        diagonal: bool,
    ) -> Option<T> {
        let spec = grid.spec();
        let side_a = spec.index(Cell::new(to.col, from.row));
        let side_b = spec.index(Cell::new(from.col, to.row));
        self.move_cost_at(grid, steps, spec.index(to), [side_a, side_b], diagonal)
    }

    /// [`move_cost`](Self::move_cost) by flat indices: `to`, and the two cells beside a diagonal
    /// move (read only for a diagonal without corner cutting). The move rules live here.
    #[inline(always)]
    pub fn move_cost_at<T: Step>(
        &self,
        grid: &OccupancyGrid,
        steps: StepCosts<T>,
        to: usize,
        sides: [usize; 2],
        diagonal: bool,
    ) -> Option<T> {
        let base = if diagonal { steps.diagonal } else { steps.straight };
        let blocked = |i: usize| grid.is_obstacle_at(i);
        match *self {
            CostModel::Unit { obstacles } => match (blocked(to), obstacles) {
                (false, _) => Some(base),
                (true, Obstacles::Costly) => {
                    Some(if diagonal { steps.obstacle_diagonal } else { steps.obstacle })
                }
                (true, Obstacles::Blocked) => None,
            },
            CostModel::Octile { corner_cutting } | CostModel::Costmap { corner_cutting, .. } => {
                if blocked(to) || (diagonal && !corner_cutting && (blocked(sides[0]) || blocked(sides[1]))) {
                    return None;
                }
                let per = if diagonal { steps.per_cost_diagonal } else { steps.per_cost_straight };
                Some(base + T::from(grid.cost_at(to)) * per)
            }
        }
    }

    /// The cost of [`MOVES`](super::MOVES)`[k]` where it depends on the move's direction alone
    /// (the octile model, and the unit model with obstacles blocked), `None` where the cell
    /// entered can change it. Where it is `Some`, a search can take an allowed move's neighbour
    /// ([`move_offsets`]) and cost from `k` alone, and the arrays of [`Neighbours`] are never
    /// read (nor, inlined, written).
    #[inline(always)]
    pub fn direction_step<T: Step>(&self, steps: StepCosts<T>, k: usize) -> Option<T> {
        self.prices_by_direction().then(|| self.base_step(steps, k, 0))
    }

    /// Whether a move's cost is its direction's alone (octile, unit with obstacles blocked),
    /// not the cell's it enters.
    #[inline(always)]
    pub const fn prices_by_direction(&self) -> bool {
        matches!(self, CostModel::Octile { .. } | CostModel::Unit { obstacles: Obstacles::Blocked })
    }

    /// Which of the moves in `inside` (bit `k` for [`MOVES`](super::MOVES)`[k]`) may be taken,
    /// the neighbours in `blocked` being obstacles: the rule for diagonals applied to all four
    /// at once.
    #[inline(always)]
    fn allowed_out(&self, inside: u32, blocked: u32) -> u32 {
        let free = inside & !blocked;
        match *self {
            CostModel::Unit { obstacles: Obstacles::Costly } => inside,
            CostModel::Unit { obstacles: Obstacles::Blocked }
            | CostModel::Octile { corner_cutting: true }
            | CostModel::Costmap { corner_cutting: true, .. } => free,
            CostModel::Octile { corner_cutting: false }
            | CostModel::Costmap { corner_cutting: false, .. } => {
                NO_CORNER_CUTTING[free as usize & 0xff] as u32
            }
        }
    }

    /// Move `k`'s cost before the costmap's grading: straight or diagonal, or entering an
    /// obstacle (bit `k` of `blocked`) where the unit model prices it.
    #[inline(always)]
    fn base_step<T: Step>(&self, steps: StepCosts<T>, k: usize, blocked: u32) -> T {
        let costly = matches!(self, CostModel::Unit { obstacles: Obstacles::Costly });
        match (costly && blocked >> k & 1 == 1, k < 4) {
            (true, true) => steps.obstacle,
            (true, false) => steps.obstacle_diagonal,
            (false, true) => steps.straight,
            (false, false) => steps.diagonal,
        }
    }

    /// The eight [`MOVES`](super::MOVES) out of the cell at `index` (column `col`, row `row`).
    /// Each neighbour is read once, and the rule for diagonals is applied to all four at once
    /// on bit masks.
    #[inline(always)]
    pub fn neighbours<T: Step>(
        &self,
        grid: &OccupancyGrid,
        steps: StepCosts<T>,
        index: usize,
        col: usize,
        row: usize,
    ) -> Neighbours<T> {
        let (inside, to, blocked) = around(grid, index, col, row);
        let allowed = self.allowed_out(inside, blocked);
        let mut cost: [T; 8] = std::array::from_fn(|k| self.base_step(steps, k, blocked));
        if let CostModel::Costmap { .. } = self {
            for (k, c) in cost.iter_mut().enumerate() {
                let per = if k < 4 { steps.per_cost_straight } else { steps.per_cost_diagonal };
                *c = *c + T::from(grid.cost_at(to[k])) * per;
            }
        }
        Neighbours { allowed, to, cost, blocked }
    }

    /// Under the costmap model, the moves out of a cell away from the grid's edges, as
    /// [`neighbours`](Self::neighbours) gives them, without the arrays: which are allowed
    /// (bit `k` of [`MOVES`](super::MOVES)) and each one's cost in ticks, from the 3 x 3 block
    /// of cell costs read as three rows. `None` under the other models, whose costs
    /// [`direction_step`](Self::direction_step) gives.
    #[inline(always)]
    pub fn graded_steps(
        &self,
        grid: &OccupancyGrid,
        steps: StepCosts<u64>,
        index: usize,
    ) -> Option<(u32, [u64; 8])> {
        if !matches!(self, CostModel::Costmap { .. }) {
            return None;
        }
        let (south, here, north) = three_rows(grid.costs(), index, grid.spec().cols() as usize);
        // In the order of MOVES: E N W S, NE NW SW SE.
        let around = [here[2], north[1], here[0], south[1], north[2], north[0], south[0], south[2]];
        let blocked =
            (0..8).fold(0u32, |acc, k| acc | (crate::grid::cost::is_obstacle(around[k]) as u32) << k);
        let cost = std::array::from_fn(|k| {
            let (base, per) = if k < 4 {
                (steps.straight, steps.per_cost_straight)
            } else {
                (steps.diagonal, steps.per_cost_diagonal)
            };
            base + around[k] as u64 * per
        });
        Some((self.allowed_out(0xff, blocked), cost))
    }

    /// The allowed move out of the cell at `index` with the least `cost + value(neighbour)`,
    /// the first of equals, as `(k, sum)`, where `values` holds a record per cell of the grid
    /// and `value` reads one: [`neighbours`](Self::neighbours) then [`Neighbours::cheapest`],
    /// without building the arrays. Away from the edges, under every model but the costmap's,
    /// the neighbours' costs and records are read as three rows of three, each row checked
    /// against its slice once, and each move's cost and sum are made in registers (on set B a
    /// lookahead took 282 instructions through the arrays; the records' rows, against a check
    /// per neighbour, took D* Lite's plans there 79.9 -> 77.8 M).
    #[inline(always)]
    #[expect(
        clippy::too_many_arguments,
        reason = "the column and row come with the index, not divided out of it"
    )]
    pub fn cheapest_move<V>(
        &self,
        grid: &OccupancyGrid,
        steps: StepCosts<u64>,
        index: usize,
        col: usize,
        row: usize,
        values: &[V],
        value: impl Fn(&V) -> u64,
    ) -> Option<(usize, u64)> {
        let (cols, rows) = (grid.spec().cols() as usize, grid.spec().rows() as usize);
        debug_assert_eq!(values.len(), grid.costs().len());
        if matches!(self, CostModel::Costmap { .. }) {
            return self.neighbours(grid, steps, index, col, row).cheapest(|j| value(&values[j]));
        }
        if !interior(cols, rows, col, row) {
            return self.cheapest_move_at_edge(grid, steps, index, col, row, values, &value);
        }
        let (south, here, north) = three_rows(grid.costs(), index, cols);
        // In the order of MOVES: E N W S, NE NW SW SE.
        let around = [here[2], north[1], here[0], south[1], north[2], north[0], south[0], south[2]];
        let blocked =
            (0..8).fold(0u32, |acc, k| acc | (crate::grid::cost::is_obstacle(around[k]) as u32) << k);
        let allowed = self.allowed_out(0xff, blocked);
        let mut best = None::<(usize, u64)>;
        let mut offer = |k: usize, record: &V| {
            let cost = self.base_step(steps, k, blocked);
            let sum = cost.saturating_add(value(record));
            if best.is_none_or(|(_, b)| sum < b) {
                best = Some((k, sum));
            }
        };
        if allowed == 0xff {
            // The records in `around`'s order (one helper for both read worse: +7 %).
            let (s, h, n) = three_rows(values, index, cols);
            for (k, record) in
                [&h[2], &n[1], &h[0], &s[1], &n[2], &n[0], &s[0], &s[2]].into_iter().enumerate()
            {
                offer(k, record);
            }
        } else {
            // Between walls (a maze's corridors), a walk over the few allowed.
            let offsets = move_offsets(cols);
            let mut left = allowed;
            while left != 0 {
                let k = left.trailing_zeros() as usize;
                offer(k, &values[index.wrapping_add_signed(offsets[k])]);
                left &= left - 1;
            }
        }
        best
    }

    /// [`cheapest_move`](Self::cheapest_move) on the grid's edge, out of line: searches seldom
    /// reach it, and inlined at every caller it crowded the instruction cache.
    #[cold]
    #[inline(never)]
    #[expect(clippy::too_many_arguments, reason = "cheapest_move's arguments")]
    fn cheapest_move_at_edge<V>(
        &self,
        grid: &OccupancyGrid,
        steps: StepCosts<u64>,
        index: usize,
        col: usize,
        row: usize,
        values: &[V],
        value: &impl Fn(&V) -> u64,
    ) -> Option<(usize, u64)> {
        self.neighbours(grid, steps, index, col, row).cheapest(|j| value(&values[j]))
    }

    /// The eight moves into the cell at `index`: entry `k` is the move from the neighbour
    /// [`MOVES`](super::MOVES)`[k]` away, the way a search backwards from the goal (D* Lite)
    /// relaxes. A move's cost and whether it is allowed depend on the cell entered, so the
    /// neighbour itself may be an obstacle; only the cells beside a diagonal are read.
    #[inline(always)]
    pub fn predecessors<T: Step>(
        &self,
        grid: &OccupancyGrid,
        steps: StepCosts<T>,
        index: usize,
        col: usize,
        row: usize,
    ) -> Neighbours<T> {
        let (inside, to, blocked) = around(grid, index, col, row);
        let here_blocked = grid.is_obstacle_at(index);
        let allowed = match *self {
            CostModel::Unit { obstacles: Obstacles::Costly } => inside,
            _ if here_blocked => 0,
            CostModel::Unit { obstacles: Obstacles::Blocked }
            | CostModel::Octile { corner_cutting: true }
            | CostModel::Costmap { corner_cutting: true, .. } => inside,
            CostModel::Octile { corner_cutting: false }
            | CostModel::Costmap { corner_cutting: false, .. } => {
                inside & (0x0f | corners_clear(inside & !blocked) << 4)
            }
        };
        let (mut straight, mut diagonal) = match self {
            CostModel::Unit { obstacles: Obstacles::Costly } if here_blocked => {
                (steps.obstacle, steps.obstacle_diagonal)
            }
            _ => (steps.straight, steps.diagonal),
        };
        if let CostModel::Costmap { .. } = self {
            let here = T::from(grid.cost_at(index));
            straight = straight + here * steps.per_cost_straight;
            diagonal = diagonal + here * steps.per_cost_diagonal;
        }
        let cost = std::array::from_fn(|k| if k < 4 { straight } else { diagonal });
        Neighbours { allowed, to, cost, blocked }
    }

    /// The ratio of a diagonal move's cost to a straight one's on free cells (1 or sqrt 2).
    pub fn diagonal_ratio(&self) -> f64 {
        match self {
            CostModel::Unit { .. } => 1.0,
            CostModel::Octile { .. } | CostModel::Costmap { .. } => std::f64::consts::SQRT_2,
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            CostModel::Unit { obstacles: Obstacles::Costly } => "unit (obstacles cost 1000)",
            CostModel::Unit { obstacles: Obstacles::Blocked } => "unit (obstacles blocked)",
            CostModel::Octile { corner_cutting: true } => "octile",
            CostModel::Octile { corner_cutting: false } => "octile (no corner cutting)",
            CostModel::Costmap { corner_cutting: true, .. } => "costmap",
            CostModel::Costmap { corner_cutting: false, .. } => "costmap (no corner cutting)",
        }
    }
}

/// Evaluates `$body` with `$m` bound to `$model`, in one copy per move rule, the rule a
/// constant in each (the costmap model's penalty stays a variable): the compiler then drops the
/// other rules' branches from a search's loops over neighbours, which a model read at run time
/// keeps in every move of every expansion.
macro_rules! per_move_rule {
    ($model:expr, |$m:ident| $body:expr) => {{
        use $crate::plan::cost::{CostModel, Obstacles};
        match $model {
            CostModel::Unit { obstacles: Obstacles::Costly } => {
                let $m = CostModel::Unit { obstacles: Obstacles::Costly };
                $body
            }
            CostModel::Unit { obstacles: Obstacles::Blocked } => {
                let $m = CostModel::Unit { obstacles: Obstacles::Blocked };
                $body
            }
            CostModel::Octile { corner_cutting: true } => {
                let $m = CostModel::Octile { corner_cutting: true };
                $body
            }
            CostModel::Octile { corner_cutting: false } => {
                let $m = CostModel::Octile { corner_cutting: false };
                $body
            }
            $m @ CostModel::Costmap { .. } => $body,
        }
    }};
}
pub(crate) use per_move_rule;

/// The cell at `index`'s neighbourhood: which [`MOVES`](super::MOVES) stay on the grid (bit `k`;
/// straight moves in bits 0-3, diagonals in 4-7), each neighbour's index (the cell itself off
/// the grid), and which neighbours are obstacles.
#[inline(always)]
fn around(grid: &OccupancyGrid, index: usize, col: usize, row: usize) -> (u32, [usize; 8], u32) {
    let (cols, rows) = (grid.spec().cols() as usize, grid.spec().rows() as usize);
    let offsets = move_offsets(cols);
    let c = cols as isize;
    if interior(cols, rows, col, row) {
        // Away from the edges, which is nearly every cell a search meets: the eight reads
        // without a test per move, checked against the grid once, as the 3 x 3 block around.
        let to = offsets.map(|o| index.wrapping_add_signed(o));
        let block = &grid.costs()[index - cols - 1..=index + cols + 1];
        let blocked = offsets.iter().enumerate().fold(0u32, |acc, (k, &o)| {
            let at = (o + c + 1) as usize;
            acc | (crate::grid::cost::is_obstacle(block[at]) as u32) << k
        });
        return (0xff, to, blocked);
    }
    let (e, n) = ((col + 1 < cols) as u32, (row + 1 < rows) as u32);
    let (w, s) = ((col > 0) as u32, (row > 0) as u32);
    let inside = e | n << 1 | w << 2 | s << 3 | (n & e) << 4 | (n & w) << 5 | (s & w) << 6 | (s & e) << 7;
    let mut to = [index; 8];
    let mut blocked = 0u32;
    for k in 0..8 {
        if inside >> k & 1 == 1 {
            to[k] = index.wrapping_add_signed(offsets[k]);
            blocked |= (grid.is_obstacle_at(to[k]) as u32) << k;
        }
    }
    (inside, to, blocked)
}

/// The rows below, at and above the cell at `index` (away from the edges), three cells each, from
/// the column before it: one bounds check a row, instead of one a neighbour.
#[inline(always)]
pub(crate) fn three_rows<T>(cells: &[T], index: usize, cols: usize) -> (&[T], &[T], &[T]) {
    (&cells[index - cols - 1..][..3], &cells[index - 1..][..3], &cells[index + cols - 1..][..3])
}

/// Whether the cell at `col`, `row` of a grid `cols` x `rows` is away from its edges, all eight
/// neighbours on it: column and row both from 1 to their count less 2, tested as one unsigned
/// compare each.
#[inline(always)]
pub(crate) fn interior(cols: usize, rows: usize, col: usize, row: usize) -> bool {
    col.wrapping_sub(1) < cols.saturating_sub(2) && row.wrapping_sub(1) < rows.saturating_sub(2)
}

/// How far, in flat indices, each of the [`MOVES`](super::MOVES) goes on a grid `cols` wide.
#[inline(always)]
pub fn move_offsets(cols: usize) -> [isize; 8] {
    let c = cols as isize;
    [1, c, -1, -c, c + 1, c - 1, -c - 1, -c + 1]
}

/// The moves allowed without corner cutting, for each mask of free neighbours: one load where
/// the rule's bit arithmetic took about 20 instructions an expansion.
static NO_CORNER_CUTTING: [u8; 256] = {
    let mut table = [0u8; 256];
    let mut free = 0;
    while free < 256 {
        table[free] = (free as u32 & (0x0f | corners_clear(free as u32) << 4)) as u8;
        free += 1;
    }
    table
};

/// Bit `k - 4` for each diagonal `k` whose two straight moves beside it are in `free`
/// (NE: E N, NW: W N, SW: W S, SE: E S): the moves a diagonal without corner cutting needs.
#[inline(always)]
const fn corners_clear(free: u32) -> u32 {
    let (fe, fn_, fw, fs) = (free & 1, free >> 1 & 1, free >> 2 & 1, free >> 3 & 1);
    (fe & fn_) | (fw & fn_) << 1 | (fw & fs) << 2 | (fe & fs) << 3
}

/// The cost of a path of neighbouring cells under `model` on `grid`, or `None` if some move is
/// not allowed (or two cells are not neighbours).
pub fn path_cost(model: &CostModel, grid: &OccupancyGrid, cells: &[Cell]) -> Option<f64> {
    let steps = model.step_costs(grid.spec());
    cells.windows(2).try_fold(0.0, |acc, w| {
        let (a, b) = (w[0], w[1]);
        let (dc, dr) = (a.col.abs_diff(b.col), a.row.abs_diff(b.row));
        if dc > 1 || dr > 1 || (dc == 0 && dr == 0) {
            return None;
        }
        model.move_cost(grid, steps, a, b, dc == 1 && dr == 1).map(|c| acc + c)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CellState, GridSpec};
    use crate::plan::MOVES;

    #[test]
    fn the_cheapest_move_is_the_first_of_equals_among_the_allowed() {
        let to = [10, 11, 12, 13, 14, 15, 16, 17];
        let value = |j: usize| [5, 3, 9, 1, 3, u64::MAX, 0, 2][j - 10];
        let n = |allowed: u32, cost: [u64; 8]| Neighbours { allowed, to, cost, blocked: 0 };
        // Sums 6 4 10 2 4 MAX 1 3: the cheapest is move 6.
        assert_eq!(n(0xff, [1; 8]).cheapest(value), Some((6, 1)));
        // Without 6, 3 and 7, moves 1 and 4 tie at 4: the first.
        assert_eq!(n(0xff & !(1 << 6 | 1 << 3 | 1 << 7), [1; 8]).cheapest(value), Some((1, 4)));
        // Only move 5, whose neighbour has no value: the sum saturates.
        assert_eq!(n(1 << 5, [1; 8]).cheapest(value), Some((5, u64::MAX)));
        assert_eq!(n(0, [1; 8]).cheapest(value), None);
        // Costs count: all eight allowed, move 0 made cheap.
        let mut cost = [10; 8];
        cost[0] = 0;
        assert_eq!(n(0xff, cost).cheapest(value), Some((0, 5)));
    }

    #[test]
    fn the_costmap_model_prices_the_cell_entered() {
        let spec = GridSpec::with_size(3, 1, 0.5).unwrap();
        let mut grid = OccupancyGrid::filled(spec, CellState::Free);
        grid.set_cost(Cell::new(1, 0), 126);
        grid.set_cost(Cell::new(2, 0), crate::grid::cost::INSCRIBED);
        let model = CostModel::Costmap { corner_cutting: true, penalty: 2.0 };
        // 0.5 m x (1 + 2 x 126 / 252) = 1 m; the inscribed cell is impassable.
        let c = path_cost(&model, &grid, &[Cell::new(0, 0), Cell::new(1, 0)]).unwrap();
        assert!((c - 1.0).abs() < 1e-12, "{c}");
        assert_eq!(path_cost(&model, &grid, &[Cell::new(1, 0), Cell::new(2, 0)]), None);
        // Leaving a graded cell costs what the next one costs.
        let back = path_cost(&model, &grid, &[Cell::new(1, 0), Cell::new(0, 0)]).unwrap();
        assert!((back - 0.5).abs() < 1e-12);
        // The same move in ticks, within a tick per unit of cost.
        let t = model.step_ticks(&spec);
        let ticks = model.move_cost(&grid, t, Cell::new(0, 0), Cell::new(1, 0), false).unwrap();
        assert!((ticks as f64 / TICKS as f64 - 2.0).abs() < 1e-9);
    }

    /// Every cell of small grids of every shape, the 1-wide ones included.
    #[test]
    fn neighbour_and_predecessor_costs_agree_with_move_cost_everywhere() {
        let models = [
            CostModel::Unit { obstacles: Obstacles::Costly },
            CostModel::Unit { obstacles: Obstacles::Blocked },
            CostModel::Octile { corner_cutting: true },
            CostModel::Octile { corner_cutting: false },
            CostModel::Costmap { corner_cutting: true, penalty: 2.0 },
            CostModel::Costmap { corner_cutting: false, penalty: 11.0 },
        ];
        let mut seed = 7u32;
        for (cols, rows) in [(1, 1), (1, 5), (5, 1), (2, 2), (7, 4), (9, 9), (12, 10)] {
            let spec = GridSpec::with_size(cols, rows, 1.0).unwrap();
            let mut grid = OccupancyGrid::filled(spec, CellState::Free);
            for i in 0..spec.len() {
                seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                if (seed >> 16).is_multiple_of(3) {
                    grid.set(spec.cell(i), CellState::Occupied);
                } else if (seed >> 16).is_multiple_of(2) {
                    grid.set_cost(spec.cell(i), (seed >> 20) as u8 % 253);
                }
            }
            for model in models {
                let steps = model.step_ticks(&spec);
                for i in 0..spec.len() {
                    let c = spec.cell(i);
                    // Each move's cost, out of the cell or (`into`) into it, by `move_cost`.
                    let want = |into: bool| -> Vec<_> {
                        MOVES
                            .iter()
                            .enumerate()
                            .filter_map(|(k, &(dc, dr, diagonal))| {
                                let n = spec.offset(c, dc, dr)?;
                                let (from, to) = if into { (n, c) } else { (c, n) };
                                model
                                    .move_cost(&grid, steps, from, to, diagonal)
                                    .map(|v| (k, spec.index(n), v))
                            })
                            .collect()
                    };
                    let (col, row) = (c.col as usize, c.row as usize);
                    let moves = model.neighbours(&grid, steps, i, col, row);
                    let got: Vec<_> = moves.iter().collect();
                    assert_eq!(got, want(false), "{model:?} {cols}x{rows} cell {c:?}");
                    // A move whose cost is its direction's: the same neighbour and cost from `k`.
                    let offsets = move_offsets(cols as usize);
                    for (k, to, cost) in moves.iter() {
                        if let Some(step) = model.direction_step(steps, k) {
                            assert_eq!(
                                (i.wrapping_add_signed(offsets[k]), step),
                                (to, cost),
                                "{model:?} {k}"
                            );
                        }
                    }
                    // The cheapest move, read directly, is the arrays' (values with ties, and
                    // some without a value).
                    let value = |j: usize| [u64::MAX, 0, 3 * TICKS, TICKS][(j * 7 + i) % 4];
                    let values: Vec<u64> = (0..spec.len()).map(value).collect();
                    assert_eq!(
                        model.cheapest_move(&grid, steps, i, col, row, &values, |&v| v),
                        moves.cheapest(value),
                        "cheapest: {model:?} {cols}x{rows} cell {c:?}"
                    );
                    let got: Vec<_> = model.predecessors(&grid, steps, i, col, row).iter().collect();
                    assert_eq!(got, want(true), "into: {model:?} {cols}x{rows} cell {c:?}");
                }
            }
        }
    }
}
