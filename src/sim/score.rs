//! The score stage: what the true pose did. The run's collisions, clearance, time on terrain,
//! leaving the map and the cells it passed through are the truth's, whatever the robot believed.

use super::DriveFailure;
use crate::geometry::Point;
use crate::grid::{Cell, CellState, DistanceField, OccupancyGrid};
use crate::world::{Problem, TerrainLayer, World};
use std::sync::Arc;

pub(super) struct Score<'a> {
    world: &'a World,
    truth: &'a OccupancyGrid,
    terrain: Option<&'a TerrainLayer>,
    /// Clearance on a map without landmark points: to its occupied cells' centres.
    field: Option<Arc<DistanceField>>,
    safety_radius_m: f64,
    /// The cell the robot truly stands in.
    pub cell: Cell,
    /// The cells it passed through, without repeats in a row.
    pub cells: Vec<Cell>,
    pub min_clearance_m: f64,
    pub in_occupied: usize,
    pub in_landmark: usize,
    pub near: usize,
    pub on_terrain: usize,
}

impl<'a> Score<'a> {
    pub fn new(world: &'a World, problem: &'a Problem, start: Point, safety_radius_m: f64) -> Self {
        let truth = &problem.grid;
        let field = world
            .landmarks
            .is_empty()
            .then(|| problem.distance.clone().unwrap_or_else(|| Arc::new(DistanceField::new(truth))));
        let cell = problem.start_cell();
        let mut score = Score {
            world,
            truth,
            terrain: problem.terrain.as_deref(),
            field,
            safety_radius_m,
            cell,
            cells: vec![cell],
            min_clearance_m: f64::INFINITY,
            in_occupied: 0,
            in_landmark: 0,
            near: 0,
            on_terrain: 0,
        };
        score.min_clearance_m = score.clearance(start);
        score
    }

    fn clearance(&self, p: Point) -> f64 {
        self.field.as_ref().map_or_else(|| self.world.clearance(p), |f| f.clearance_m(p))
    }

    /// The terrain's cost under the robot as a step begins (0 off terrain), counting the step.
    pub fn ground(&mut self) -> u8 {
        let ground = self.terrain.map_or(0, |t| t.costs[self.truth.spec().index(self.cell)]);
        if ground > 0 {
            self.on_terrain += 1;
        }
        ground
    }

    /// The true position `p` after a step: its cell, or the failure of having left the map.
    pub fn score(&mut self, p: Point) -> Result<Cell, DriveFailure> {
        let now = self.truth.spec().world_to_cell(p).ok_or(DriveFailure::LeftMap(p))?;
        let c = self.clearance(p);
        self.min_clearance_m = self.min_clearance_m.min(c);
        if c < self.safety_radius_m {
            self.near += 1;
        }
        match self.truth.get(now) {
            CellState::Occupied => {
                self.in_occupied += 1;
                self.in_landmark += 1;
            }
            CellState::Inflated | CellState::Unmapped => self.in_occupied += 1,
            _ => {}
        }
        if now != self.cell {
            self.cells.push(now);
        }
        self.cell = now;
        Ok(now)
    }
}
