//! Heuristics: estimates of the cost still to go, in units of one straight move.
//!
//! With `dx, dy` the column and row distances to the goal, `M = max(dx, dy)`, `m = min(dx, dy)`
//! and `s` the cost of a straight move:
//!
//! | heuristic | h | admissible and consistent for |
//! | --- | --- | --- |
//! | `study` | `s sqrt(dx^2 + dy^2) / sqrt 2` | unit and octile |
//! | `chebyshev` | `s M` | unit (tightest) and octile |
//! | `octile` | `s (M + (sqrt 2 - 1) m)` | octile only (tightest) |
//! | `euclidean` | `s sqrt(dx^2 + dy^2)` | octile only |
//! | `zero` | `0` (Dijkstra) | every model |
//!
//! Why: on an empty grid the cheapest unit-model route needs exactly `M` moves, each costing at
//! least 1, and obstacles only add cost, so `M` never overestimates; one move changes `M` by at
//! most 1, which is consistency. The study's `euclid / sqrt 2` is below `M` because
//! `sqrt(dx^2 + dy^2) <= sqrt 2 M`, and one move changes the Euclidean distance by at most
//! `sqrt 2`, so the study's h changes by at most 1: consistent too. Under the octile model the
//! free-space cost is exactly the octile distance, and Euclidean and Chebyshev lie below it. Under
//! the unit model a diagonal costs 1 but the octile and Euclidean distances charge it `sqrt 2`, so
//! they overestimate and A* may return a longer path.
//!
//! These know lengths only. Under the costmap model A* adds to them the goal's cost floor
//! ([`GoalFloor`](super::GoalFloor)), the graded cost no path into the goal can avoid.

use super::cost::{CostModel, StepCosts};
use serde::{Deserialize, Serialize};
use std::f64::consts::SQRT_2;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Heuristic {
    /// The study's `euclidean / sqrt 2`.
    Study,
    Chebyshev,
    Octile,
    Euclidean,
    /// No estimate: A* becomes Dijkstra.
    Zero,
}

impl Heuristic {
    pub const ALL: [Heuristic; 5] =
        [Heuristic::Study, Heuristic::Chebyshev, Heuristic::Octile, Heuristic::Euclidean, Heuristic::Zero];

    /// The tightest consistent heuristic for a cost model.
    pub fn tightest(model: &CostModel) -> Heuristic {
        match model {
            CostModel::Unit { .. } => Heuristic::Chebyshev,
            CostModel::Octile { .. } | CostModel::Costmap { .. } => Heuristic::Octile,
        }
    }

    /// The estimate for a goal `dx` columns and `dy` rows away, in straight moves.
    #[inline]
    pub fn moves(self, dx: u32, dy: u32) -> f64 {
        let (dx, dy) = (dx as f64, dy as f64);
        // The sum of squares is exact for any grid's offsets (below 2^53), so its square root is
        // correctly rounded: as precise as `hypot`, without its overflow guards (it was 8 % of a
        // report's time, called in every D* Lite key).
        let euclid = || (dx * dx + dy * dy).sqrt();
        match self {
            Heuristic::Study => euclid() / SQRT_2,
            Heuristic::Chebyshev => dx.max(dy),
            Heuristic::Octile => dx.max(dy) + (SQRT_2 - 1.0) * dx.min(dy),
            Heuristic::Euclidean => euclid(),
            Heuristic::Zero => 0.0,
        }
    }

    /// The estimate in ticks under `model`, for moves costing `steps`
    /// ([`CostModel::step_ticks`]): the heuristic's own estimate of the cost, plus the octile
    /// distance for the length that the unit model's ticks carry, each consistent for its part,
    /// so their sum is too. Chebyshev and octile are exact sums of move ticks, so they stay
    /// consistent in integers; the others are rounded down. (The model is read, not the ticks,
    /// to know whether there is a length: where a search holds it as a constant, the octile
    /// model's estimate then costs what it did before the unit model carried lengths.)
    #[inline(always)]
    pub fn ticks(self, model: &CostModel, dx: u32, dy: u32, steps: &StepCosts<u64>) -> u64 {
        let carries = model.carries_length();
        let length = if carries { steps.length } else { super::cost::LengthTicks::NONE };
        let (straight, diagonal) = (steps.straight - length.straight, steps.diagonal - length.diagonal);
        let cost = match self {
            Heuristic::Chebyshev => dx.max(dy) as u64 * straight,
            Heuristic::Octile => super::cost::octile_ticks(dx, dy, straight, diagonal),
            Heuristic::Zero => 0,
            // Non-negative, so the cast's truncation is the floor (without a call to libm's
            // `floor`, which the baseline x86-64 target has no instruction for).
            h => (h.moves(dx, dy) * straight as f64) as u64,
        };
        if carries { cost + length.octile(dx, dy) } else { cost }
    }

    /// Whether h never overestimates (and, for all of these, is consistent) under `model`.
    pub fn is_admissible_for(self, model: &CostModel) -> bool {
        match self {
            Heuristic::Study | Heuristic::Chebyshev | Heuristic::Zero => true,
            // Both charge a diagonal sqrt 2 straight moves.
            Heuristic::Octile | Heuristic::Euclidean => model.diagonal_ratio() >= SQRT_2,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Heuristic::Study => "study",
            Heuristic::Chebyshev => "chebyshev",
            Heuristic::Octile => "octile",
            Heuristic::Euclidean => "euclidean",
            Heuristic::Zero => "zero",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::cost::Obstacles;

    #[test]
    fn every_admissible_heuristic_is_below_the_free_space_cost() {
        let models =
            [CostModel::Unit { obstacles: Obstacles::Costly }, CostModel::Octile { corner_cutting: false }];
        for model in models {
            for h in Heuristic::ALL.into_iter().filter(|h| h.is_admissible_for(&model)) {
                for dx in 0..20 {
                    for dy in 0..20 {
                        let free = dx.max(dy) as f64 + (model.diagonal_ratio() - 1.0) * dx.min(dy) as f64;
                        assert!(h.moves(dx, dy) <= free + 1e-12, "{h:?} {model:?} {dx} {dy}");
                    }
                }
            }
        }
    }

    #[test]
    fn octile_overestimates_the_unit_model() {
        let unit = CostModel::Unit { obstacles: Obstacles::Blocked };
        assert!(!Heuristic::Octile.is_admissible_for(&unit));
        assert!(Heuristic::Octile.moves(3, 3) > 3.0);
    }
}
