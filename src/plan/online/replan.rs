//! The study's online planner: A* from scratch on the known map at every step.

use super::{OnlinePlanner, Snapshot};
use crate::error::PlanError;
use crate::grid::{Cell, OccupancyGrid};
use crate::plan::{AStar, CostModel, Heuristic, Plan, Planner};

/// Replans from scratch each time; its search space is reused, its results are not.
#[derive(Debug, Clone)]
pub struct Replanner {
    astar: AStar,
    goal: Cell,
}

impl Replanner {
    pub fn new(astar: AStar, goal: Cell) -> Self {
        Replanner { astar, goal }
    }
}

impl OnlinePlanner for Replanner {
    fn retarget(&mut self, goal: Cell) {
        self.goal = goal;
    }

    fn observe(&mut self, _known: &OccupancyGrid, _changed: &[Cell]) {}

    fn plan_from(&mut self, known: &OccupancyGrid, from: Cell) -> Result<Plan, PlanError> {
        self.astar.plan(known, from, self.goal)
    }

    fn name(&self) -> &'static str {
        "replan"
    }

    fn snapshot(&self) -> Option<Snapshot> {
        Some(Snapshot::of(Aim { model: self.astar.model, heuristic: self.astar.heuristic, goal: self.goal }))
    }

    fn restore(&mut self, snapshot: &Snapshot) -> bool {
        match snapshot.get::<Aim>() {
            Some(aim) if (aim.model, aim.heuristic) == (self.astar.model, self.astar.heuristic) => {
                self.goal = aim.goal;
                true
            }
            _ => false,
        }
    }
}

/// All of a [`Replanner`]'s state that its plans depend on: each searches from scratch.
struct Aim {
    model: CostModel,
    heuristic: Heuristic,
    goal: Cell,
}
