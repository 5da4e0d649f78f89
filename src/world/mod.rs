//! Worlds: bounds, point landmarks and named start/goal cases, and the sources they come from.
//!
//! - [`builtin`]: the study's world (UTIAS MRCLAM ds1, Leung et al. 2011), no file needed;
//! - [`scenario`]: gridnav's own TOML scenario format (the built-in world is one such file);
//! - [`utias`]: MRCLAM landmark ground-truth files (`ds1_Landmark_Groundtruth.dat`);
//! - [`movingai`]: Moving AI benchmark maps and scenarios;
//! - [`ros_map`]: ROS map_server maps (YAML and an image), read and written as Nav2 does.
//!
//! A [`Problem`] is a case made concrete: its grid (with the robot-radius zone, if any), its
//! start and goal cells, the way out for a start parked inside the zone, and the distance field.

pub mod movingai;
pub mod mrclam_log;
pub mod ros_map;
pub mod scenario;
pub mod utias;

use crate::error::{EndpointError, Error, GridError, ParseError, Result};
use crate::geometry::{Point, could_be_nearer};
use crate::grid::{
    Bounds, Cell, CellState, DistanceField, GridSpec, Inflation, InflationShape, OccupancyGrid,
};
use crate::plan::escape::{Escape, escape};
use std::path::Path;
use std::sync::Arc;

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

/// Ground that is slower or riskier to drive on than free cells: a region with a graded cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    /// The class it was named by (`sand`), or "terrain" for a bare cost.
    pub class: String,
    /// 1..=252 on Nav2's scale.
    pub cost: u8,
    pub region: Region,
}

/// Where a terrain lies: a cell belongs to it when its centre does (the boundary included).
#[derive(Debug, Clone, PartialEq)]
pub enum Region {
    Rect(Bounds),
    /// A simple polygon, its vertices in order (even-odd rule).
    Polygon(Vec<Point>),
}

impl Region {
    pub fn contains(&self, p: Point) -> bool {
        match self {
            Region::Rect(b) => b.contains(p),
            Region::Polygon(v) => {
                let mut inside = false;
                for (k, a) in v.iter().enumerate() {
                    let b = v[(k + 1) % v.len()];
                    if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                        inside = !inside;
                    }
                }
                inside
            }
        }
    }
}

/// The named terrain classes of scenario files and their costs (Nav2's scale).
pub const TERRAIN_CLASSES: [(&str, u8); 5] =
    [("grass", 40), ("gravel", 80), ("sand", 120), ("mud", 180), ("rubble", 220)];

/// Bounds, landmarks, terrain and the cases defined on them.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    pub name: String,
    /// Where the numbers come from, to cite next to any figure made from them.
    pub source: String,
    pub bounds: Bounds,
    pub landmarks: Vec<Landmark>,
    /// Graded ground, combined with everything else by maximum.
    pub terrain: Vec<Terrain>,
    pub cases: Vec<Case>,
    /// The robot's landmark camera (a scenario's `[sensor]`); `None`: ds1's.
    pub sensor: Option<crate::control::SensorModel>,
}

impl World {
    /// The landmark camera of drives on this world that localise by it.
    pub fn sensor_model(&self) -> crate::control::SensorModel {
        self.sensor.unwrap_or_default()
    }

    pub fn case(&self, name: &str) -> Option<&Case> {
        self.cases.iter().find(|c| c.name.eq_ignore_ascii_case(name))
    }

    /// A case's name as a file name's stem: safe on every file system and unique among the
    /// world's cases ([`unique_stems`](crate::output::unique_stems)).
    pub fn case_file_stem(&self, name: &str) -> String {
        let stems = crate::output::unique_stems(self.cases.iter().map(|c| c.name.as_str()));
        self.cases
            .iter()
            .position(|c| c.name == name)
            .map_or_else(|| crate::output::safe_stem(name), |k| stems[k].clone())
    }

    /// What a figure's caption says the world is: its landmarks' source, or the map file.
    pub fn citation(&self) -> String {
        if self.landmarks.is_empty() && self.cases.is_empty() {
            format!("Map: {}", self.source)
        } else {
            format!("Landmarks: {}", self.source)
        }
    }

    pub fn landmark_points(&self) -> Vec<Point> {
        self.landmarks.iter().map(|l| l.position).collect()
    }

    /// The true occupancy grid of this world at a cell size and inflation, terrain included.
    pub fn grid(&self, cell_m: f64, inflation: Inflation) -> Result<OccupancyGrid, GridError> {
        let spec = GridSpec::new(self.bounds, cell_m)?;
        let mut grid = OccupancyGrid::from_points(spec, &self.landmark_points(), inflation);
        if !self.terrain.is_empty() {
            grid.raise_to(&self.terrain_layer(&spec));
        }
        Ok(grid)
    }

    /// The terrain's cost at every cell of `spec` (the highest where regions overlap; 0 off
    /// them).
    pub fn terrain_layer(&self, spec: &GridSpec) -> Vec<u8> {
        (0..spec.len())
            .map(|i| {
                let p = spec.cell_to_world(spec.cell(i));
                self.terrain.iter().filter(|t| t.region.contains(p)).map(|t| t.cost).max().unwrap_or(0)
            })
            .collect()
    }

    /// The distance from `p` to the nearest landmark point (infinite when there is none),
    /// screened on squared distances ([`could_be_nearer`]): it is measured at every step of
    /// every drive.
    pub fn clearance(&self, p: Point) -> f64 {
        let nearest =
            self.landmarks.iter().map(|l| l.position.distance_squared(p)).fold(f64::INFINITY, f64::min);
        self.landmarks
            .iter()
            .filter(|l| could_be_nearer(l.position.distance_squared(p), nearest))
            .map(|l| l.position.distance(p))
            .fold(f64::INFINITY, f64::min)
    }
}

/// A case made concrete: its grid, and its start and goal as cells.
#[derive(Debug, Clone)]
pub struct Problem {
    pub grid: OccupancyGrid,
    /// Where planning starts: the start's cell, or the end of its [`escape`](Self::escape).
    pub start: Cell,
    pub goal: Cell,
    /// The way out of the robot-radius zone, for a start parked inside it.
    pub escape: Option<Escape>,
    /// Distances to the occupied cells, where something asked for them (the robot radius, a
    /// map's clearance): shared by every drive of a batch.
    pub distance: Option<Arc<DistanceField>>,
    /// The ground's own graded costs, apart from obstacles and their inflation: what slows a
    /// drive down, and what a robot may learn only by driving over it.
    pub terrain: Option<Arc<TerrainLayer>>,
}

/// A world's terrain as a layer of the problem's grid.
#[derive(Debug, Clone)]
pub struct TerrainLayer {
    /// The terrain's cost at each cell (0 off it).
    pub costs: Vec<u8>,
    /// The problem's grid without the terrain: what a robot that does not see terrain knows.
    pub base: OccupancyGrid,
}

impl Problem {
    /// Locates `start` and `goal` on `grid`.
    pub fn new(grid: OccupancyGrid, start: Point, goal: Point) -> Result<Problem, GridError> {
        let start = grid.spec().locate("start", start)?;
        let goal = grid.spec().locate("goal", goal)?;
        Ok(Problem { grid, start, goal, escape: None, distance: None, terrain: None })
    }

    /// The same grid (its layers shared) with another start and goal, not yet checked: the
    /// many start/goal pairs of one map share one grid, built once.
    pub fn retarget(&self, start: Point, goal: Point) -> Result<Problem, GridError> {
        Ok(Problem {
            start: self.grid.spec().locate("start", start)?,
            goal: self.grid.spec().locate("goal", goal)?,
            grid: self.grid.clone(),
            escape: None,
            distance: self.distance.clone(),
            terrain: self.terrain.clone(),
        })
    }

    /// Raises the grid by a terrain layer (one cost per cell), keeping both apart for drives.
    pub fn with_terrain(mut self, costs: Vec<u8>) -> Self {
        if costs.len() == self.grid.spec().len() && costs.iter().any(|&c| c > 0) {
            let base = self.grid.clone();
            self.grid.raise_to(&costs);
            self.terrain = Some(Arc::new(TerrainLayer { costs, base }));
        }
        self
    }

    /// Computes the distance field of the grid's occupied cells, if it is not there yet.
    pub fn with_distance_field(mut self) -> Self {
        if self.distance.is_none() {
            self.distance = Some(Arc::new(DistanceField::new(&self.grid)));
        }
        self
    }

    /// Blocks every free cell within `radius_m` of an occupied cell's centre (Nav2's inscribed
    /// rule; see [`OccupancyGrid::inflate_cells`]).
    pub fn with_robot_radius(self, radius_m: f64) -> Self {
        self.with_inflation(&crate::grid::InflationLayer::inscribed(radius_m))
    }

    /// Raises the grid's costs by an inflation layer (the robot-radius zone and graded costs
    /// around it; see [`InflationLayer`](crate::grid::InflationLayer)).
    pub fn with_inflation(self, layer: &crate::grid::InflationLayer) -> Self {
        let mut p = self.with_distance_field();
        let field = p.distance.clone().expect("computed just above");
        p.grid.inflate(&field, layer);
        if let Some(t) = &mut p.terrain {
            Arc::make_mut(t).base.inflate(&field, layer);
        }
        p
    }

    /// The cell the robot starts in (before any escape).
    pub fn start_cell(&self) -> Cell {
        self.escape.as_ref().map_or(self.start, |e| e.cells[0])
    }

    /// Refuses a start or goal a robot cannot stand on: an occupied or unmapped cell, a goal
    /// within the robot-radius zone (naming the nearest free cell), and with `allow_escape`
    /// false a start within it. With `allow_escape`, a start in the zone gets its way out and
    /// planning starts where that ends.
    pub fn check_endpoints(
        &mut self,
        start: Point,
        goal: Point,
        allow_escape: bool,
    ) -> Result<(), EndpointError> {
        for (what, cell, p) in [("start", self.start, start), ("goal", self.goal, goal)] {
            let state = match self.grid.get(cell) {
                CellState::Occupied => "occupied",
                CellState::Unmapped => "unknown in the map",
                _ => continue,
            };
            return Err(EndpointError::Blocked { what, x: p.x, y: p.y, cell, state });
        }
        if self.grid.get(self.goal) == CellState::Inflated {
            let (x, y, cell) = (goal.x, goal.y, self.goal);
            let way = escape(&self.grid, cell).ok_or(EndpointError::Enclosed { what: "goal", x, y, cell })?;
            let nearest = *way.cells.last().expect("an escape ends somewhere");
            let nearest_at = self.grid.spec().cell_to_world(nearest);
            return Err(EndpointError::GoalInZone {
                x,
                y,
                cell,
                nearest,
                nearest_at,
                distance_m: goal.distance(nearest_at),
            });
        }
        if self.grid.get(self.start) == CellState::Inflated {
            let (x, y, cell) = (start.x, start.y, self.start);
            let way =
                escape(&self.grid, cell).ok_or(EndpointError::Enclosed { what: "start", x, y, cell })?;
            let free = *way.cells.last().expect("an escape ends somewhere");
            if !allow_escape {
                return Err(EndpointError::StartInZone {
                    x,
                    y,
                    cell,
                    free,
                    steps: way.cells.len() - 1,
                    length_m: way.length_m,
                });
            }
            self.start = free;
            self.escape = Some(way);
        }
        Ok(())
    }
}

/// A map file: the grid is in the file, not made from landmarks.
#[derive(Debug, Clone)]
pub enum MapFile {
    MovingAi { path: std::path::PathBuf, grid: OccupancyGrid },
    Ros(ros_map::RosMap),
}

impl MapFile {
    /// Reads a Moving AI `.map` or a ROS map_server `.yaml`/`.yml`, told apart by the extension.
    pub fn load(path: &Path) -> Result<MapFile> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("map") => {
                Ok(MapFile::MovingAi { path: path.to_path_buf(), grid: movingai::load_map(path)? })
            }
            Some("yaml" | "yml") => Ok(MapFile::Ros(ros_map::RosMap::load(path)?)),
            other => Err(Error::Parse(ParseError::new(
                path.display().to_string(),
                format!(
                    "a map file must end in .map (Moving AI) or .yaml/.yml (ROS map_server), not {}",
                    other.map_or("no extension".to_string(), |e| format!("`.{e}`"))
                ),
            ))),
        }
    }

    /// The grid to plan on; `unknown` says what a ROS map's unknown cells are.
    pub fn grid(&self, unknown: ros_map::UnknownSpace) -> OccupancyGrid {
        match self {
            MapFile::MovingAi { grid, .. } => grid.clone(),
            MapFile::Ros(m) => m.grid(unknown),
        }
    }

    /// The problem of planning from `start` to `goal` on the map: a scale map's graded values
    /// (a speed mask, say) become its terrain layer, apart from the obstacles.
    pub fn problem(&self, unknown: ros_map::UnknownSpace, start: Point, goal: Point) -> Result<Problem> {
        let grid = self.grid(unknown);
        let graded = |c: u8| (1..=crate::grid::cost::MAX_GRADED).contains(&c);
        let terrain: Vec<u8> = grid.costs().iter().map(|&c| if graded(c) { c } else { 0 }).collect();
        let base = grid.costs().iter().map(|&c| if graded(c) { 0 } else { c }).collect();
        let base = OccupancyGrid::from_costs(*grid.spec(), base).expect("one cost per cell");
        Ok(Problem::new(base, start, goal)?.with_terrain(terrain))
    }

    /// The `nav_msgs/OccupancyGrid` values of the file (a ROS map's own, graded ones included).
    pub fn occupancy_values(&self) -> Vec<i8> {
        match self {
            MapFile::MovingAi { grid, .. } => ros_map::occupancy_values(grid),
            MapFile::Ros(m) => m.data.clone(),
        }
    }

    /// The file's name without its folder, for captions.
    pub fn file_name(&self) -> String {
        let path = match self {
            MapFile::MovingAi { path, .. } => path.as_path(),
            MapFile::Ros(m) => m.meta.image.as_path(),
        };
        path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
    }

    /// What kind of map it is, for captions: "Moving AI map" or "ROS map".
    pub fn kind(&self) -> &'static str {
        match self {
            MapFile::MovingAi { .. } => "Moving AI map",
            MapFile::Ros(_) => "ROS map",
        }
    }

    /// An empty world over the map's extent (its obstacles are cells, not landmarks).
    pub fn world(&self, name: &str) -> World {
        let bounds = match self {
            MapFile::MovingAi { grid, .. } => grid.spec().world_bounds(),
            MapFile::Ros(m) => m.spec.world_bounds(),
        };
        World {
            name: name.to_string(),
            source: format!("{} {}", self.kind(), self.file_name()),
            bounds,
            landmarks: Vec::new(),
            terrain: Vec::new(),
            cases: Vec::new(),
            sensor: None,
        }
    }
}

impl Case {
    pub fn inflation(&self) -> Result<Inflation, GridError> {
        Inflation::new(self.inflation_m, self.shape)
    }

    /// Builds the case's grid over `world` (its terrain a layer of it) and locates its start
    /// and goal on it.
    pub fn problem(&self, world: &World) -> Result<Problem> {
        let spec = GridSpec::new(world.bounds, self.cell_m)?;
        let grid = OccupancyGrid::from_points(spec, &world.landmark_points(), self.inflation()?);
        let problem = Problem::new(grid, self.start, self.goal)?;
        Ok(if world.terrain.is_empty() { problem } else { problem.with_terrain(world.terrain_layer(&spec)) })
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

    /// The nearest landmark found on squared distances, measured with `hypot`: the value
    /// measuring every landmark gives, near and far from them and exactly on them.
    #[test]
    fn clearance_is_the_smallest_distance_to_a_landmark() {
        let w = builtin();
        let mut seed = 12_345u64;
        for k in 0..20_000 {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let (a, b) =
                ((seed >> 11) as f64 / (1u64 << 53) as f64, (seed >> 40) as f64 / (1u64 << 24) as f64);
            let p = match k % 4 {
                0 => w.landmarks[k % w.landmarks.len()].position,
                _ => Point::new(-3.0 + 10.0 * a, -7.0 + 14.0 * b),
            };
            let want = w.landmarks.iter().map(|l| l.position.distance(p)).fold(f64::INFINITY, f64::min);
            assert_eq!(w.clearance(p), want, "{p:?}");
        }
        let empty = World { landmarks: Vec::new(), ..w };
        assert_eq!(empty.clearance(Point::new(0.0, 0.0)), f64::INFINITY);
    }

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
