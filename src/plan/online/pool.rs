//! Online planners kept between runs, so that a batch of drives pays once per thread for a
//! planner's per-cell state instead of once per drive.

use super::{OnlinePlanner, OnlinePlannerKind};
use crate::grid::{Cell, GridSpec};
use crate::plan::{CostModel, Heuristic};

/// What a kept planner was built for: a planner is reused only for the same.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Shape {
    kind: OnlinePlannerKind,
    model: CostModel,
    heuristic: Heuristic,
    spec: GridSpec,
    verify: bool,
}

/// The planners a thread's drives have used, the latest last, each handed out again retargeted
/// to the next goal ([`OnlinePlanner::retarget`]: it then plans as a new planner would).
///
/// Built per drive, D* Lite zeroes a record per cell, and a memory allocator that reuses freed
/// blocks zeroes them by hand: the report built 2,566 planners on 8,000-cell grids, and
/// zeroing them was 3.5 % of its instructions.
#[derive(Default)]
pub struct PlannerPool {
    kept: Vec<(Shape, Box<dyn OnlinePlanner + Send>)>,
}

/// Grid shapes a pool keeps planners for; a batch's groups use one or two.
const KEPT: usize = 4;

impl PlannerPool {
    /// A planner as [`OnlinePlannerKind::build`] makes, kept from an earlier run of the same
    /// shape when there was one.
    pub fn planner(
        &mut self,
        kind: OnlinePlannerKind,
        model: CostModel,
        heuristic: Heuristic,
        spec: GridSpec,
        goal: Cell,
        verify: bool,
    ) -> &mut (dyn OnlinePlanner + Send) {
        let shape = Shape { kind, model, heuristic, spec, verify };
        let entry = match self.kept.iter().position(|(s, _)| *s == shape) {
            Some(k) => {
                let mut entry = self.kept.remove(k);
                entry.1.retarget(goal);
                entry
            }
            None => (shape, kind.build(model, heuristic, spec, goal, verify)),
        };
        if self.kept.len() == KEPT {
            self.kept.remove(0);
        }
        self.kept.push(entry);
        self.kept.last_mut().expect("pushed above").1.as_mut()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{CellState, OccupancyGrid};
    use crate::plan::online::{OnlineConfig, run_online};

    /// Runs toward several goals on two grid shapes, with every planner kind: a planner from the
    /// pool makes the same plans, cell for cell, as one built for the run.
    #[test]
    fn a_kept_planner_plans_as_a_new_one() {
        let mut pool = PlannerPool::default();
        let model = CostModel::Octile { corner_cutting: false };
        for (k, (cols, rows)) in [(12, 9), (12, 9), (7, 11), (12, 9), (7, 11)].into_iter().enumerate() {
            let spec = GridSpec::with_size(cols, rows, 1.0).unwrap();
            let mut truth = OccupancyGrid::filled(spec, CellState::Free);
            for row in 1..rows - 1 {
                truth.set(Cell::new(cols / 2, row), CellState::Occupied);
            }
            let (start, goal) = (Cell::new(0, (k as u32) % rows), Cell::new(cols - 1, (3 * k as u32) % rows));
            for kind in [OnlinePlannerKind::DStarLite, OnlinePlannerKind::Replan] {
                let config =
                    OnlineConfig { sense_radius: 1 + k as u32 % 2, ..OnlineConfig::for_grid(&truth) };
                let kept = pool.planner(kind, model, Heuristic::Octile, spec, goal, false);
                let a = run_online(&truth, start, goal, kept, config);
                let fresh = kind.build(model, Heuristic::Octile, spec, goal, false);
                let b = run_online(&truth, start, goal, fresh, config);
                assert!(a.reached(), "{kind:?} {k}");
                assert_eq!(a.cells, b.cells, "{kind:?} {k}");
                assert_eq!(a.steps, b.steps, "{kind:?} {k}");
            }
        }
        assert_eq!(pool.kept.len(), 4, "two kinds on two shapes");
    }
}
