//! A debugging wrapper: checks every plan of an online planner against A* from scratch on the
//! same known map (its cost, and its length in metres: both return the shortest of the
//! least-cost plans), and stops the run at the first disagreement.

use super::OnlinePlanner;
use crate::error::PlanError;
use crate::grid::{Cell, OccupancyGrid};
use crate::plan::{AStar, Plan, Planner};

/// `inner`, with each plan's cost and length compared to A*'s (relative tolerance 1e-9).
pub struct Verified<P> {
    inner: P,
    reference: AStar,
    goal: Cell,
    /// Plans checked so far.
    pub checked: usize,
}

impl<P: OnlinePlanner> Verified<P> {
    pub fn new(inner: P, reference: AStar, goal: Cell) -> Self {
        Verified { inner, reference, goal, checked: 0 }
    }
}

impl<P: OnlinePlanner> OnlinePlanner for Verified<P> {
    fn retarget(&mut self, goal: Cell) {
        self.inner.retarget(goal);
        self.goal = goal;
    }

    fn observe(&mut self, known: &OccupancyGrid, changed: &[Cell]) {
        self.inner.observe(known, changed);
    }

    fn plan_from(&mut self, known: &OccupancyGrid, from: Cell) -> Result<Plan, PlanError> {
        let got = self.inner.plan_from(known, from);
        let want = self.reference.plan(known, from, self.goal);
        self.checked += 1;
        let spec = known.spec();
        let cost = |r: &Result<Plan, PlanError>| r.as_ref().ok().map(|p| p.cost);
        let length = |r: &Result<Plan, PlanError>| r.as_ref().ok().map(|p| p.length_m(spec));
        let close = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            (None, None) => true,
            _ => false,
        };
        if !close(cost(&got), cost(&want)) || !close(length(&got), length(&want)) {
            return Err(PlanError::Disagreement {
                cell: from,
                planner: self.inner.name(),
                planner_cost: cost(&got),
                astar_cost: cost(&want),
                planner_length_m: length(&got),
                astar_length_m: length(&want),
            });
        }
        got
    }

    fn name(&self) -> &'static str {
        self.inner.name()
    }
}
