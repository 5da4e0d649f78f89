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
}

impl Default for CostModel {
    fn default() -> Self {
        CostModel::Unit { obstacles: Obstacles::Costly }
    }
}

/// What each kind of move costs: straight and diagonal between free cells, and entering an
/// obstacle where the model allows it. `T` is `f64` for A*, integer ticks for D* Lite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepCosts<T = f64> {
    pub straight: T,
    pub diagonal: T,
    pub obstacle: T,
}

/// Integer costs ("ticks"): every planner searches in them, so that sums equal in exact
/// arithmetic compare equal (floating-point sums taken in different orders differ in the last
/// bit, which breaks true ties the wrong way). A straight move is [`TICKS`]; a diagonal of the
/// octile model `ceil(sqrt 2 TICKS)`, within 2.4e-10 of sqrt 2.
pub const TICKS: u64 = 1 << 32;

impl CostModel {
    /// Move costs in ticks.
    pub fn step_ticks(&self) -> StepCosts<u64> {
        let diagonal = match self {
            CostModel::Unit { .. } => TICKS,
            CostModel::Octile { .. } => (std::f64::consts::SQRT_2 * TICKS as f64).ceil() as u64,
        };
        StepCosts { straight: TICKS, diagonal, obstacle: OBSTACLE_COST as u64 * TICKS }
    }

    /// What one tick is worth: moves (unit model) or metres (octile) per tick on `spec`.
    pub fn tick_value(&self, spec: &GridSpec) -> f64 {
        self.step_costs(spec).straight / TICKS as f64
    }

    pub fn step_costs(&self, spec: &GridSpec) -> StepCosts {
        match self {
            CostModel::Unit { .. } => StepCosts { straight: 1.0, diagonal: 1.0, obstacle: OBSTACLE_COST },
            CostModel::Octile { .. } => {
                let r = spec.cell_m();
                StepCosts { straight: r, diagonal: r * std::f64::consts::SQRT_2, obstacle: f64::INFINITY }
            }
        }
    }

    /// Whether some cell can never be entered (so a goal in it is unreachable).
    pub fn blocks(&self) -> bool {
        !matches!(self, CostModel::Unit { obstacles: Obstacles::Costly })
    }

    /// The cost of moving from `from` to its neighbour `to`, `(dc, dr)` away, or `None` when the
    /// move is not allowed. `steps` is [`step_costs`](Self::step_costs) for this grid.
    #[inline]
    pub fn move_cost<T: Copy>(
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
    pub fn move_cost_at<T: Copy>(
        &self,
        grid: &OccupancyGrid,
        steps: StepCosts<T>,
        to: usize,
        sides: [usize; 2],
        diagonal: bool,
    ) -> Option<T> {
        let base = if diagonal { steps.diagonal } else { steps.straight };
        let blocked = |i: usize| grid.at(i).is_obstacle();
        match *self {
            CostModel::Unit { obstacles } => match (blocked(to), obstacles) {
                (false, _) => Some(base),
                (true, Obstacles::Costly) => Some(steps.obstacle),
                (true, Obstacles::Blocked) => None,
            },
            CostModel::Octile { corner_cutting } => {
                if blocked(to) || (diagonal && !corner_cutting && (blocked(sides[0]) || blocked(sides[1]))) {
                    return None;
                }
                Some(base)
            }
        }
    }

    /// The ratio of a diagonal move's cost to a straight one's on free cells (1 or sqrt 2).
    pub fn diagonal_ratio(&self) -> f64 {
        match self {
            CostModel::Unit { .. } => 1.0,
            CostModel::Octile { .. } => std::f64::consts::SQRT_2,
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            CostModel::Unit { obstacles: Obstacles::Costly } => "unit (obstacles cost 1000)",
            CostModel::Unit { obstacles: Obstacles::Blocked } => "unit (obstacles blocked)",
            CostModel::Octile { corner_cutting: true } => "octile",
            CostModel::Octile { corner_cutting: false } => "octile (no corner cutting)",
        }
    }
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
