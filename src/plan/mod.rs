//! Planners: a plan from a start cell to a goal cell on a grid they are given.
//!
//! A [`Planner`] sees only the grid; a cost model ([`CostModel`]) prices each move and a
//! [`Heuristic`] guides the search. [`online`] adds planning with a map that grows as the
//! robot senses.
//!
//! ```
//! use gridnav::grid::{CellState, GridSpec, OccupancyGrid, Cell};
//! use gridnav::plan::{AStar, CostModel, Heuristic, Planner};
//! let mut grid = OccupancyGrid::filled(GridSpec::with_size(5, 5, 1.0)?, CellState::Free);
//! for row in 0..4 { grid.set(Cell::new(2, row), CellState::Occupied); }
//! let model = CostModel::Octile { corner_cutting: false };
//! let mut astar = AStar::new(model, Heuristic::Octile);
//! let plan = astar.plan(&grid, Cell::new(0, 0), Cell::new(4, 0))?;
//! assert_eq!(plan.cells.first(), Some(&Cell::new(0, 0)));
//! assert!(plan.cells.contains(&Cell::new(2, 4)));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod astar;
pub mod cost;
pub mod escape;
pub mod floor;
pub mod heuristic;
mod jps;
pub mod online;
mod open_list;
pub mod smooth;

pub use astar::AStar;
pub use cost::{CostModel, Obstacles, path_cost};
pub use escape::{Escape, escape};
pub use floor::GoalFloor;
pub use heuristic::Heuristic;
pub use jps::{Jps, JumpPoints, MAX_TABLE_CELLS, MIN_REACH, Precompute};

use crate::error::PlanError;
use crate::geometry::Point;
use crate::grid::{Cell, GridSpec};

/// A planned path and what it took to find it.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// From the start cell to the goal cell, both included.
    pub cells: Vec<Cell>,
    /// The path's cost under the planner's cost model.
    pub cost: f64,
    /// Nodes expanded (popped from the open list and their successors generated).
    pub expanded: usize,
}

impl Plan {
    /// The cell centres along the path: the controller's targets.
    pub fn waypoints(&self, spec: &GridSpec) -> Vec<Point> {
        self.cells.iter().map(|&c| spec.cell_to_world(c)).collect()
    }

    /// The length in metres of the polyline through the waypoints.
    pub fn length_m(&self, spec: &GridSpec) -> f64 {
        self.waypoints(spec).windows(2).map(|w| w[0].distance(w[1])).sum()
    }
}

/// Makes a plan from `start` to `goal` on the grid it is given.
pub trait Planner {
    fn plan(&mut self, grid: &crate::grid::OccupancyGrid, start: Cell, goal: Cell)
    -> Result<Plan, PlanError>;
}

/// The eight moves, straight ones first; their order fixes tie-breaking, hence determinism.
pub const MOVES: [(i32, i32, bool); 8] = [
    (1, 0, false),
    (0, 1, false),
    (-1, 0, false),
    (0, -1, false),
    (1, 1, true),
    (-1, 1, true),
    (-1, -1, true),
    (1, -1, true),
];
