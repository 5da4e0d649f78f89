//! The study's online planner: A* from scratch on the known map at every step.

use super::OnlinePlanner;
use crate::error::PlanError;
use crate::grid::{Cell, OccupancyGrid};
use crate::plan::{AStar, Plan, Planner};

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
}
