//! Worlds: bounds, point landmarks and named start/goal cases, and the sources they come from.
//!
//! - [`builtin`]: the study's world (UTIAS MRCLAM ds1, Leung et al. 2011), no file needed;
//! - [`scenario`]: gridnav's own TOML scenario format (the built-in world is one such file);
//! - [`utias`]: MRCLAM landmark ground-truth files (`ds1_Landmark_Groundtruth.dat`).

pub mod movingai;
pub mod ros_map;
pub mod scenario;
pub mod utias;

use crate::error::{GridError, Result};
use crate::geometry::Point;
use crate::grid::{Bounds, Cell, GridSpec, Inflation, InflationShape, OccupancyGrid};

/// A point obstacle with the id its source gave it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landmark {
    pub id: u32,
    pub position: Point,
}

/// A named start/goal pair with the grid it is planned on.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub name: String,
    pub start: Point,
    pub goal: Point,
    /// Cell size in metres.
    pub cell_m: f64,
    /// Inflation radius in metres (0: a landmark occupies only its own cell).
    pub inflation_m: f64,
    pub shape: InflationShape,
}

/// Bounds, landmarks and the cases defined on them.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub name: String,
    /// Where the numbers come from, to cite next to any figure made from them.
    pub source: String,
    pub bounds: Bounds,
    pub landmarks: Vec<Landmark>,
    pub cases: Vec<Case>,
}

impl World {
    pub fn case(&self, name: &str) -> Option<&Case> {
        self.cases.iter().find(|c| c.name.eq_ignore_ascii_case(name))
    }

    pub fn landmark_points(&self) -> Vec<Point> {
        self.landmarks.iter().map(|l| l.position).collect()
    }

    /// The true occupancy grid of this world at a cell size and inflation.
    pub fn grid(&self, cell_m: f64, inflation: Inflation) -> Result<OccupancyGrid, GridError> {
        let spec = GridSpec::new(self.bounds, cell_m)?;
        Ok(OccupancyGrid::from_points(spec, &self.landmark_points(), inflation))
    }

    /// The distance from `p` to the nearest landmark point (infinite when there is none).
    pub fn clearance(&self, p: Point) -> f64 {
        self.landmarks.iter().map(|l| l.position.distance(p)).fold(f64::INFINITY, f64::min)
    }
}

/// A case made concrete: its grid, and its start and goal as cells.
#[derive(Debug, Clone)]
pub struct Problem {
    pub grid: OccupancyGrid,
    pub start: Cell,
    pub goal: Cell,
}

impl Case {
    pub fn inflation(&self) -> Result<Inflation, GridError> {
        Inflation::new(self.inflation_m, self.shape)
    }

    /// Builds the case's grid over `world` and locates its start and goal on it.
    pub fn problem(&self, world: &World) -> Result<Problem> {
        let grid = world.grid(self.cell_m, self.inflation()?)?;
        let start = grid.spec().locate("start", self.start)?;
        let goal = grid.spec().locate("goal", self.goal)?;
        Ok(Problem { grid, start, goal })
    }
}

/// The study's world: the ds1 landmarks, bounds x [-2, 5] y [-6, 6], cases A1-A3 and B1-B3.
pub fn builtin() -> World {
    scenario::parse(BUILTIN_TOML, "built-in ds1 scenario").expect("the built-in scenario parses (tested)")
}

/// The built-in world as a scenario file; also shipped as `scenarios/ds1.toml`.
pub const BUILTIN_TOML: &str = include_str!("../../scenarios/ds1.toml");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_world_is_the_study() {
        let w = builtin();
        assert_eq!(w.landmarks.len(), 15);
        let names: Vec<_> = w.cases.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["A1", "A2", "A3", "B1", "B2", "B3"]);
        let coarse = w.grid(1.0, Inflation::NONE).unwrap();
        assert_eq!((coarse.spec().cols(), coarse.spec().rows()), (7, 12));
        // 15 landmarks, each in a cell of its own on the 1 m grid.
        assert_eq!(coarse.count(crate::grid::CellState::Occupied), 15, "\n{coarse}");
    }
}
