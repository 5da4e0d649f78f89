//! Controllers: a velocity command from the pose, the current command and a target point.
//!
//! A [`Controller`] never sees the planner, only the target it is steering to; every command it
//! returns has passed its [`Limits`], so the acceleration limits hold by construction.
//! [`motion_model`] moves the robot.
//!
//! ```
//! use gridnav::control::{Controller, StudyController, motion_model};
//! use gridnav::geometry::{Point, Pose, Twist};
//! let mut c = StudyController::default();
//! let (mut pose, mut twist, dt) = (Pose::new(0.0, 0.0, 0.0), Twist::ZERO, 0.1);
//! for _ in 0..200 {
//!     twist = c.command(pose, twist, Point::new(1.0, 1.0), dt);
//!     pose = motion_model::step(pose, twist, dt);
//! }
//! assert!(pose.position().distance(Point::new(1.0, 1.0)) < 0.3);
//! ```

mod limits;
pub mod motion_model;
mod study_p;

pub use limits::Limits;
pub use study_p::{StudyController, StudyGains};

use crate::geometry::{Point, Pose, Twist};

/// Turns (pose, current command, target) into the next command.
pub trait Controller {
    /// The command for the next `dt` seconds. `previous` is the command being executed now.
    fn command(&mut self, pose: Pose, previous: Twist, target: Point, dt: f64) -> Twist;
    fn limits(&self) -> &Limits;
}
