//! The study's controller: two proportional laws, on distance and on heading, with biases.
//!
//! `e_d = |target - position|`, `e_th = angle_diff(atan2(dy, dx), theta)`,
//! `v* = Kv e_d + v0`, `omega* = Kw e_th + w0`, then speed and acceleration limits.

use super::{Controller, Limits};
use crate::geometry::{Point, Pose, Twist, angle_diff};
use serde::{Deserialize, Serialize};

/// Gains and biases of the two P-laws.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StudyGains {
    /// 1/s: speed per metre of distance error.
    pub kv: f64,
    /// m/s: speed at zero distance error, so the robot never stalls short of a waypoint.
    pub v0: f64,
    /// 1/s: turn rate per radian of heading error.
    pub kw: f64,
    /// rad/s: turn-rate bias (0: no preferred side).
    pub w0: f64,
}

impl Default for StudyGains {
    /// gridnav's defaults; see the README's "Controller" section for how they were chosen.
    fn default() -> Self {
        StudyGains { kv: 0.2, v0: 0.15, kw: 4.0, w0: 0.0 }
    }
}

/// The study's dual P-controller behind speed and acceleration limits.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct StudyController {
    pub gains: StudyGains,
    pub limits: Limits,
}

impl StudyController {
    pub fn new(gains: StudyGains, limits: Limits) -> Self {
        StudyController { gains, limits }
    }

    /// The command before limits.
    pub fn desired(&self, pose: Pose, target: Point) -> Twist {
        let (dx, dy) = (target.x - pose.x, target.y - pose.y);
        let e_d = dx.hypot(dy);
        let e_th = angle_diff(dy.atan2(dx), pose.theta);
        let g = &self.gains;
        Twist::new(g.kv * e_d + g.v0, g.kw * e_th + g.w0)
    }
}

impl Controller for StudyController {
    fn command(&mut self, input: &super::ControlInput) -> Twist {
        self.limits.apply(input.previous, self.desired(input.pose, input.target), input.dt)
    }

    fn limits(&self) -> &Limits {
        &self.limits
    }

    fn name(&self) -> &'static str {
        "study"
    }
}
