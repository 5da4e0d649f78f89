//! The move stage: the robot's true pose, driven by what the wheels execute of each command
//! (the command with seeded noise, slowed on terrain), and its record.

use super::{DriveConfig, Noise, TrajectoryRow};
use crate::control::motion_model;
use crate::geometry::{Pose, Twist};

pub(super) struct Body {
    noise: Noise,
    /// The true pose.
    pub pose: Pose,
    /// The command being executed.
    pub twist: Twist,
    pub t: f64,
    dt: f64,
    pub trajectory: Vec<TrajectoryRow>,
    pub distance_m: f64,
}

impl Body {
    pub fn new(config: &DriveConfig, start: Pose) -> Self {
        Body {
            noise: Noise::new(config.noise, config.seed),
            pose: start,
            twist: Twist::ZERO,
            t: 0.0,
            dt: config.dt,
            trajectory: Vec::new(),
            distance_m: 0.0,
        }
    }

    /// One control period of `command`, on ground that lets the robot move at `speed` of what
    /// it commands (1 off terrain).
    pub fn drive(&mut self, command: Twist, speed: f64) {
        let mut executed = self.noise.executed(command);
        executed.v *= speed;
        let next = self.noise.disturb(motion_model::step(self.pose, executed, self.dt));
        self.distance_m += next.position().distance(self.pose.position());
        self.pose = next;
        self.twist = command;
        // Time as a product, not a running sum, so it does not drift over long drives; rounded to
        // the nanosecond so that 87 steps of 0.1 s read 8.7 s, not 8.700000000000001.
        self.t = ((self.trajectory.len() + 1) as f64 * self.dt * 1e9).round() / 1e9;
        self.trajectory.push(TrajectoryRow { t: self.t, pose: next, command });
    }
}
