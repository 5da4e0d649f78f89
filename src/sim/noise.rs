//! Seeded Gaussian noise on the executed command (and optionally the pose): the same seed gives
//! the same run, bit for bit, on every machine (ChaCha8).

use crate::geometry::{Pose, Twist};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// Standard deviations of the noise, all >= 0 (0: none).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct NoiseLevels {
    /// On the executed v, m/s.
    pub v: f64,
    /// On the executed omega, rad/s.
    pub omega: f64,
    /// On x and y after each step, m.
    pub position: f64,
    /// On theta after each step, rad.
    pub heading: f64,
}

impl NoiseLevels {
    /// Noise on the executed speeds only, as in the study.
    pub fn speeds(v: f64, omega: f64) -> Self {
        NoiseLevels { v, omega, ..NoiseLevels::default() }
    }

    pub fn is_zero(&self) -> bool {
        self.v == 0.0 && self.omega == 0.0 && self.position == 0.0 && self.heading == 0.0
    }
}

/// A seeded source of the noise.
pub struct Noise {
    levels: NoiseLevels,
    rng: ChaCha8Rng,
}

fn gauss(rng: &mut ChaCha8Rng, sd: f64) -> f64 {
    // Normal::new fails only for a negative or NaN sd; the levels are validated by their users.
    if sd > 0.0 { Normal::new(0.0, sd).map(|n| n.sample(rng)).unwrap_or(0.0) } else { 0.0 }
}

impl Noise {
    pub fn new(levels: NoiseLevels, seed: u64) -> Self {
        Noise { levels, rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    /// What the wheels actually do when `command` is asked for.
    pub fn executed(&mut self, command: Twist) -> Twist {
        let v = command.v + gauss(&mut self.rng, self.levels.v);
        let omega = command.omega + gauss(&mut self.rng, self.levels.omega);
        Twist { v, omega }
    }

    /// The pose disturbed after a step.
    pub fn disturb(&mut self, pose: Pose) -> Pose {
        if self.levels.position == 0.0 && self.levels.heading == 0.0 {
            return pose;
        }
        let dx = gauss(&mut self.rng, self.levels.position);
        let dy = gauss(&mut self.rng, self.levels.position);
        let dth = gauss(&mut self.rng, self.levels.heading);
        Pose::new(pose.x + dx, pose.y + dy, pose.theta + dth)
    }
}
