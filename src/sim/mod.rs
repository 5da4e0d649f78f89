//! Driving: a controller steers the motion model along cell centres, with seeded noise on what
//! is executed, either following a path planned beforehand or planning while it drives.
//!
//! - [`DriveMode::Follow`] (the study's Q9): plan the whole path first with online A* under
//!   perfect motion, then drive its waypoints;
//! - [`DriveMode::PlanWhileDriving`] (Q10/Q11): sense, replan from the cell the robot is actually
//!   in, steer to the next cell's centre, and replan on entering a new cell or reaching the
//!   waypoint.
//!
//! Both stop when the robot stands in the goal cell, or fail after `max_time_s` (by default the
//! larger of [`DEFAULT_MAX_TIME_S`] and [`TIME_PER_METRE_S`] per metre of the first plan). A
//! start inside the robot-radius zone first drives its way out ([`Problem::escape`]).
//!
//! On terrain the robot moves at `1 - cost / 254` of what it commands ([`terrain_speed_factor`]),
//! and knows the terrain as [`TerrainKnowledge`] says.
//!
//! Planning while driving, a robot that noise pushes into the robot-radius zone (where a
//! blocking cost model has no plan) drives out of it the same way, on the map it knows, and the
//! drive counts a recovery.
//!
//! Clearance is measured to the landmark points where the world has landmarks, and otherwise to
//! the centres of the map's occupied cells (the distance field).
//!
//! [`Problem::escape`]: crate::world::Problem::escape

mod batch;
mod belief;
mod body;
mod drive;
mod guide;
mod noise;
mod score;
mod waypoint;

pub use batch::{BatchStart, Stat, Summary, monte_carlo, summarise};

pub use drive::{drive, drive_points, obeys_limits};
pub use noise::{Noise, NoiseLevels};
pub use waypoint::passed;

use crate::geometry::{Point, Pose, Twist};
use crate::grid::Cell;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DriveMode {
    Follow,
    PlanWhileDriving,
}

impl DriveMode {
    pub fn name(self) -> &'static str {
        match self {
            DriveMode::Follow => "follow",
            DriveMode::PlanWhileDriving => "plan-while-driving",
        }
    }
}

/// What the robot knows of the terrain's costs (a world with terrain; see
/// [`Problem::terrain`](crate::world::Problem::terrain)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TerrainKnowledge {
    /// Known before it starts: unsensed cells are planned at their terrain cost.
    Known,
    /// Learned by sensing, as obstacles are (the default).
    #[default]
    Sensed,
    /// Learned only by driving over it (planning while driving); sensing sees obstacles only.
    Driven,
    /// Never learned: the planner sees obstacles only.
    Blind,
}

impl TerrainKnowledge {
    pub fn name(self) -> &'static str {
        match self {
            TerrainKnowledge::Known => "known",
            TerrainKnowledge::Sensed => "sensed",
            TerrainKnowledge::Driven => "driven",
            TerrainKnowledge::Blind => "blind",
        }
    }
}

/// The speed law on terrain: what moves the robot at commanded speed `v` on ground of cost `c`
/// (1..=252) is `v (1 - c / 254)`, as if sand and mud took that share of every step.
pub fn terrain_speed_factor(c: u8) -> f64 {
    1.0 - c.min(crate::grid::cost::MAX_GRADED) as f64 / 254.0
}

/// How a drive is simulated. Units in the field names' docs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DriveConfig {
    pub mode: DriveMode,
    /// Control period, s.
    pub dt: f64,
    /// Simulated time before giving up, s; `None`: the larger of [`DEFAULT_MAX_TIME_S`] and
    /// [`TIME_PER_METRE_S`] per metre of the first plan (escape included).
    pub max_time_s: Option<f64>,
    /// A waypoint counts as reached inside this radius, as a fraction of the cell size (or
    /// passed once the robot crosses the line through it perpendicular to the path,
    /// [`passed`])...
    pub waypoint_radius_cells: f64,
    /// ...but never inside less than this, m: on maps of 3-5 cm cells half a cell is a circle
    /// smaller than the study controller's turns (v0 / omega_max = 6 cm), which it then orbits;
    /// and on the study's 0.1 m grid half a cell, 5 cm, left it no room for the lag of its
    /// turn rate behind the acceleration limit: it reached the right-angle corners of a follow
    /// path too late to turn within them and curled round (at zero noise, A1 and A2 at 0.1 m
    /// turned 9.5 and 8.7 rad for waypoints that turn 4.2 and 4.7, B2 13.5 for 7.1). From 6 cm
    /// none of the 36 zero-noise drives of the study's groups turns more than pi beyond its
    /// path; 7.5 cm leaves a margin. Half a cell on the 1 m grid is unchanged: 0.75 of a cell
    /// there cut the corners through landmark cells two to four times as long.
    pub min_waypoint_radius_m: f64,
    /// Heading at the start, rad; `None`: facing the first waypoint.
    pub theta0: Option<f64>,
    pub noise: NoiseLevels,
    pub seed: u64,
    /// Cells sensed around the robot (plan-while-driving and the online plan of follow).
    pub sense_radius: u32,
    /// A robot closer than this to a landmark counts as too close, m: a measure of safety that
    /// does not depend on the grid (the study's inflation, 0.3 m, by default).
    pub safety_radius_m: f64,
    /// What the robot knows of the terrain.
    pub terrain: TerrainKnowledge,
    /// Keep what each plan saw and made (`DriveRun::log`), for a replay.
    pub record: bool,
    /// What the controller and the planner read as the robot's pose: the truth, or an
    /// estimate from the odometry (the commanded speeds) and the landmarks the sensor sees.
    pub localize: crate::estimate::Localize,
    /// The landmark sensor (when localising by landmarks); the estimators believe its noise.
    pub sensor: crate::control::SensorModel,
    /// Particles of the particle filter.
    pub particles: usize,
}

/// How far the robot senses, as a user gives it: whole cells (Chebyshev; 1: the 8 neighbours),
/// or metres, for maps whose cells are small. Written `1` or `"0.3m"` (TOML, JSON and flags).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SenseRadius {
    Cells(u32),
    Metres(f64),
}

impl Default for SenseRadius {
    fn default() -> Self {
        SenseRadius::Cells(1)
    }
}

impl SenseRadius {
    /// Parses `N` (cells) or `Xm` (metres, > 0).
    pub fn parse(s: &str) -> Result<SenseRadius, String> {
        if let Some(m) = s.trim().strip_suffix('m') {
            return match m.trim().parse::<f64>() {
                Ok(v) if v.is_finite() && v > 0.0 => Ok(SenseRadius::Metres(v)),
                _ => Err(format!("expected metres > 0 before the `m`, got `{s}`")),
            };
        }
        s.trim()
            .parse::<u32>()
            .map(SenseRadius::Cells)
            .map_err(|_| format!("expected a whole number of cells, or metres as `0.3m`, got `{s}`"))
    }

    /// The radius in cells of `cell_m` metres: as many whole cells as fit, and at least 1.
    pub fn cells(self, cell_m: f64) -> u32 {
        match self {
            SenseRadius::Cells(n) => n,
            SenseRadius::Metres(m) => {
                (crate::grid::snap_ratio(m / cell_m).floor().min(u32::MAX as f64) as u32).max(1)
            }
        }
    }

    /// As written: `2`, `0.3m`.
    pub fn name(self) -> String {
        match self {
            SenseRadius::Cells(n) => n.to_string(),
            SenseRadius::Metres(m) => format!("{m}m"),
        }
    }
}

impl Serialize for SenseRadius {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            SenseRadius::Cells(n) => s.serialize_u32(*n),
            SenseRadius::Metres(_) => s.serialize_str(&self.name()),
        }
    }
}

impl<'de> Deserialize<'de> for SenseRadius {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Written {
            Cells(u32),
            Text(String),
        }
        match Written::deserialize(d).map_err(|_| {
            serde::de::Error::custom("a sensing radius is whole cells (2) or metres as a string (\"0.3m\")")
        })? {
            Written::Cells(n) => Ok(SenseRadius::Cells(n)),
            Written::Text(t) => SenseRadius::parse(&t).map_err(serde::de::Error::custom),
        }
    }
}

/// The shortest default time limit, s.
pub const DEFAULT_MAX_TIME_S: f64 = 300.0;

/// Seconds per metre of the first plan in the default time limit: an average speed of 0.05 m/s,
/// a tenth of the default top speed, so long paths on large maps are not cut short.
pub const TIME_PER_METRE_S: f64 = 20.0;

/// The most control steps one drive may take (its trajectory is kept in memory); a default time
/// limit is capped to it.
pub const MAX_DRIVE_STEPS: u64 = 5_000_000;

impl Default for DriveConfig {
    fn default() -> Self {
        DriveConfig {
            mode: DriveMode::PlanWhileDriving,
            dt: 0.1,
            max_time_s: None,
            waypoint_radius_cells: 0.5,
            min_waypoint_radius_m: 0.075,
            theta0: None,
            noise: NoiseLevels::default(),
            seed: 0,
            sense_radius: 1,
            safety_radius_m: 0.3,
            terrain: TerrainKnowledge::Sensed,
            record: false,
            localize: crate::estimate::Localize::Truth,
            sensor: crate::control::SensorModel::default(),
            particles: 1000,
        }
    }
}

/// One plan of a recorded drive: the trajectory rows before it (0: before the first step) and
/// the online step that made it (where, what had just been sensed, the plan; a plan that failed
/// has no cells and an infinite cost).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanEvent {
    pub step: usize,
    pub made: crate::plan::online::OnlineStep,
}

/// One control step: the pose reached at time `t` and the command (after limits, before noise)
/// that was executed to get there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryRow {
    pub t: f64,
    pub pose: Pose,
    pub command: Twist,
}

/// Why a drive stopped short of the goal.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriveFailure {
    #[error("did not reach the goal within {0} s of simulated time")]
    TimedOut(f64),
    #[error("no path from cell ({}, {}): {reason}", .cell.col, .cell.row)]
    NoPath { cell: Cell, reason: crate::error::PlanError },
    #[error("left the map at ({:.3}, {:.3})", .0.x, .0.y)]
    LeftMap(Point),
    /// The robot believed it stood in the goal cell, but did not.
    #[error("believed it had reached the goal but stood at ({:.3}, {:.3})", .0.x, .0.y)]
    Mislocalised(Point),
}

impl DriveFailure {
    /// Its name in tables (`runs.csv`'s `failure`).
    pub fn code(&self) -> &'static str {
        match self {
            DriveFailure::TimedOut(_) => "timed-out",
            DriveFailure::NoPath { .. } => "no-path",
            DriveFailure::LeftMap(_) => "left-map",
            DriveFailure::Mislocalised(_) => "mislocalised",
        }
    }
}

/// The record and metrics of one drive.
#[derive(Debug, Clone)]
pub struct DriveRun {
    pub mode: DriveMode,
    /// The online planner's [`OnlinePlanner::name`](crate::plan::online::OnlinePlanner::name).
    pub planner: &'static str,
    pub start: Pose,
    pub trajectory: Vec<TrajectoryRow>,
    /// The path planned before driving (follow mode), or the first plan (plan-while-driving).
    pub planned: Vec<Cell>,
    /// The points a follow drive steers through, its start first: the centre of every cell of
    /// the plan, or the thinned path a controller that wants one follows (pursuit). Empty when
    /// planning while driving, whose waypoints change with every plan.
    pub waypoints: Vec<crate::geometry::Point>,
    /// The cells the robot passed through, in order, without repeats in a row.
    pub cells: Vec<Cell>,
    /// The map known at the end (follow: after the planning run).
    pub known: crate::grid::OccupancyGrid,
    pub failure: Option<DriveFailure>,
    /// The time limit the drive ran under, s.
    pub max_time_s: f64,
    pub replans: usize,
    /// Time spent on terrain (cells of the terrain layer with a cost), s.
    pub time_on_terrain_s: f64,
    /// Times noise pushed the robot into the robot-radius zone where a blocking cost model has
    /// no plan, and it drove out by the shortest way to a free cell it knew.
    pub recoveries: usize,
    pub expanded: usize,
    pub distance_m: f64,
    /// Smallest distance from any pose to any landmark point (on maps: occupied cell centre), m.
    pub min_clearance_m: f64,
    /// Time spent in cells that are obstacles in the true map with inflation, s.
    pub time_in_occupied_s: f64,
    /// Time spent in occupied cells (a landmark's, a map's wall), s.
    pub time_in_landmark_cells_s: f64,
    /// Time spent closer than the safety radius to a landmark (on maps: occupied cell centre), s.
    pub time_near_landmarks_s: f64,
    /// Every plan with what was sensed before it, when the config asked to record (following a
    /// planned path: the online planning run's steps, all at step 0).
    pub log: Vec<PlanEvent>,
    /// What the robot steered by.
    pub localize: crate::estimate::Localize,
    /// The estimate after each trajectory row (empty when steering by the truth), and before
    /// the first step.
    pub estimates: Vec<crate::estimate::Estimate>,
    pub estimate_start: Option<crate::estimate::Estimate>,
    /// Landmark sightings made, and those the estimator rejected as outliers.
    pub sightings: usize,
    pub sightings_rejected: usize,
}

/// How far the estimate was from the truth over a drive, at every control step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LocalisationError {
    pub rmse_m: f64,
    pub p95_m: f64,
    pub max_m: f64,
    pub heading_rmse_rad: f64,
    /// Mean normalised estimation error squared (3 on average for a consistent estimator).
    pub mean_nees: f64,
}

impl DriveRun {
    pub fn reached(&self) -> bool {
        self.failure.is_none()
    }

    pub fn steps(&self) -> usize {
        self.trajectory.len()
    }

    pub fn time_s(&self) -> f64 {
        self.trajectory.last().map_or(0.0, |r| r.t)
    }

    pub fn poses(&self) -> impl Iterator<Item = Pose> + '_ {
        std::iter::once(self.start).chain(self.trajectory.iter().map(|r| r.pose))
    }

    /// The estimate's error against the true pose, over every step; `None` when the drive
    /// steered by the truth (or took no step).
    pub fn localisation_error(&self) -> Option<LocalisationError> {
        if self.estimates.is_empty() {
            return None;
        }
        let n = self.estimates.len() as f64;
        let pairs = || self.trajectory.iter().zip(&self.estimates);
        let mut errors: Vec<f64> =
            pairs().map(|(r, e)| r.pose.position().distance(e.pose.position())).collect();
        let rmse_m = (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
        let heading = pairs().map(|(r, e)| crate::geometry::angle_diff(r.pose.theta, e.pose.theta).powi(2));
        let heading_rmse_rad = (heading.sum::<f64>() / n).sqrt();
        let mean_nees =
            pairs().map(|(r, e)| crate::estimate::nees(r.pose, e.pose, &e.covariance)).sum::<f64>() / n;
        errors.sort_by(f64::total_cmp);
        let p95_m = crate::eval::stats::quantile(&errors, 0.95);
        let max_m = *errors.last().unwrap_or(&0.0);
        Some(LocalisationError { rmse_m, p95_m, max_m, heading_rmse_rad, mean_nees })
    }
}
