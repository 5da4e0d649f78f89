//! Velocity and acceleration limits, applied to every command a controller gives.

use crate::geometry::Twist;
use serde::{Deserialize, Serialize};

/// Limits of a differential-drive base.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Largest |v|, m/s.
    pub v_max: f64,
    /// Largest |omega|, rad/s.
    pub omega_max: f64,
    /// Largest |dv/dt|, m/s^2 (the study: 0.2882).
    pub dv_max: f64,
    /// Largest |domega/dt|, rad/s^2 (the study: 5.579).
    pub domega_max: f64,
}

impl Default for Limits {
    /// The study's acceleration limits; speeds of a small indoor base (0.5 m/s, 2.5 rad/s).
    fn default() -> Self {
        Limits { v_max: 0.5, omega_max: 2.5, dv_max: 0.2882, domega_max: 5.579 }
    }
}

impl Limits {
    /// `desired` clamped to the speed limits and to at most `dv_max dt` (and `domega_max dt`)
    /// away from `previous`.
    pub fn apply(&self, previous: Twist, desired: Twist, dt: f64) -> Twist {
        let dv = self.dv_max * dt;
        let dw = self.domega_max * dt;
        let v = desired.v.clamp(-self.v_max, self.v_max).clamp(previous.v - dv, previous.v + dv);
        let omega = desired
            .omega
            .clamp(-self.omega_max, self.omega_max)
            .clamp(previous.omega - dw, previous.omega + dw);
        Twist { v, omega }
    }

    /// Whether a command obeys the acceleration limits relative to the one before it (with a
    /// rounding allowance of 1e-12).
    pub fn allows(&self, previous: Twist, next: Twist, dt: f64) -> bool {
        (next.v - previous.v).abs() <= self.dv_max * dt + 1e-12
            && (next.omega - previous.omega).abs() <= self.domega_max * dt + 1e-12
    }
}
