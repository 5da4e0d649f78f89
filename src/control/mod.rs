//! Controllers: a velocity command from the pose, the current command and the path ahead.
//!
//! A [`Controller`] never sees the planner, only what it is steering along ([`ControlInput`]:
//! the next waypoint, the path from there on, the map it knows); every command it returns has
//! passed its [`Limits`], so the acceleration limits hold by construction. [`motion_model`]
//! moves the robot, and a [`LandmarkSensor`] beside it sees landmarks in range and bearing.
//!
//! - [`StudyController`]: the study's two P-laws toward the next waypoint;
//! - [`PurePursuit`]: regulated pure pursuit along the path (Macenski et al., Autonomous
//!   Robots 2023), turning in place and slowing before obstacles.
//!
//! ```
//! use gridnav::control::{Controller, StudyController, motion_model};
//! use gridnav::geometry::{Point, Pose, Twist};
//! use gridnav::control::ControlInput;
//! let mut c = StudyController::default();
//! let (mut pose, mut twist, dt) = (Pose::new(0.0, 0.0, 0.0), Twist::ZERO, 0.1);
//! let target = Point::new(1.0, 1.0);
//! for _ in 0..200 {
//!     twist = c.command(&ControlInput { pose, previous: twist, target, path: &[target], known: None, dt });
//!     pose = motion_model::step(pose, twist, dt);
//! }
//! assert!(pose.position().distance(Point::new(1.0, 1.0)) < 0.3);
//! ```

mod landmark_sensor;
mod limits;
pub mod motion_model;
mod pursuit;
mod study_p;

pub use landmark_sensor::{LandmarkSensor, SensorModel};
pub use limits::Limits;
pub use pursuit::{PurePursuit, PursuitParams};
pub use study_p::{StudyController, StudyGains};

use crate::geometry::{Point, Pose, Twist};

use crate::grid::OccupancyGrid;

/// What a controller sees at each step.
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    pub pose: Pose,
    /// The command being executed now.
    pub previous: Twist,
    /// The waypoint being steered to.
    pub target: Point,
    /// The path through that waypoint to the goal (last), for controllers that look ahead; it may
    /// begin with the waypoint passed last, so that the segment the robot is on is part of it.
    pub path: &'a [Point],
    /// The map the robot knows, for controllers that check ahead for obstacles.
    pub known: Option<&'a OccupancyGrid>,
    /// The control period, s.
    pub dt: f64,
}

/// Turns what the robot sees into the next command.
pub trait Controller {
    /// The command for the next `dt` seconds.
    fn command(&mut self, input: &ControlInput) -> Twist;
    fn limits(&self) -> &Limits;
    /// Whether it follows a path thinned by line of sight (few, far-apart waypoints) rather
    /// than every cell centre.
    fn wants_thinned_path(&self) -> bool {
        false
    }
    fn name(&self) -> &'static str;
}

/// One of gridnav's controllers, chosen at run time (a command-line flag, an experiment's axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyController {
    Study(StudyController),
    Pursuit(PurePursuit),
}

impl Controller for AnyController {
    fn command(&mut self, input: &ControlInput) -> Twist {
        match self {
            AnyController::Study(c) => c.command(input),
            AnyController::Pursuit(c) => c.command(input),
        }
    }

    fn limits(&self) -> &Limits {
        match self {
            AnyController::Study(c) => c.limits(),
            AnyController::Pursuit(c) => c.limits(),
        }
    }

    fn wants_thinned_path(&self) -> bool {
        match self {
            AnyController::Study(c) => c.wants_thinned_path(),
            AnyController::Pursuit(c) => c.wants_thinned_path(),
        }
    }

    fn name(&self) -> &'static str {
        match self {
            AnyController::Study(c) => c.name(),
            AnyController::Pursuit(c) => c.name(),
        }
    }
}
