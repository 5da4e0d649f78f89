//! Estimators: the robot's pose from its odometry and the landmarks it sees, when it does not
//! know it.
//!
//! An [`Estimator`] predicts with the odometry it is given (the speeds the robot commanded) and
//! updates on a range-and-bearing sighting of a known landmark; it never sees the true pose. The
//! algorithms follow Thrun, Burgard & Fox, Probabilistic Robotics (2005):
//!
//! - [`DeadReckoning`]: the velocity motion model alone (its covariance grows without bound);
//! - [`Ekf`]: EKF localisation with known correspondences (Table 7.2), angles wrapped in the
//!   innovation, sightings gated by their normalised innovation squared;
//! - [`ParticleFilter`]: Monte Carlo localisation (Table 8.2) with the low-variance sampler
//!   (Table 4.4), resampling when the effective sample size falls below half, seeded.
//!
//! ```
//! use gridnav::estimate::{Ekf, Estimator, MotionNoise, RangeBearing, SensorNoise};
//! use gridnav::geometry::{Point, Pose, Twist};
//! let mut ekf = Ekf::new(Pose::new(0.0, 0.0, 0.0), [0.01, 0.01, 0.01], MotionNoise::speeds(0.02, 0.02), SensorNoise::default());
//! ekf.predict(Twist::new(0.2, 0.0), 0.1);
//! let seen = ekf.update(RangeBearing { range: 1.98, bearing: 0.0 }, Point::new(2.0, 0.0));
//! assert!(seen.accepted);
//! assert!(ekf.covariance()[0][0] < 0.01);
//! ```

mod dead_reckoning;
mod ekf;
mod linalg;
pub mod log;
mod particle;

pub use dead_reckoning::DeadReckoning;
pub use ekf::{Ekf, GATE_NIS};
pub use particle::ParticleFilter;

use crate::geometry::{Point, Pose, Twist, angle_diff};

/// A sighting: range (m) and bearing (rad, counter-clockwise from the heading).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeBearing {
    pub range: f64,
    pub bearing: f64,
}

impl RangeBearing {
    /// What a robot at `pose` sees of `landmark`, without noise.
    pub fn of(pose: Pose, landmark: Point) -> RangeBearing {
        let (dx, dy) = (landmark.x - pose.x, landmark.y - pose.y);
        RangeBearing { range: dx.hypot(dy), bearing: angle_diff(dy.atan2(dx), pose.theta) }
    }
}

/// The noise of the executed speeds, as the estimator believes it: standard deviations of
/// additive noise (the study's model: `--noise-v`, `--noise-w`), plus Probabilistic Robotics'
/// terms proportional to the speeds (`alpha`: v's variance grows by `alpha[0] v^2 + alpha[1]
/// omega^2`, omega's by `alpha[2] v^2 + alpha[3] omega^2`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionNoise {
    pub sd_v: f64,
    pub sd_omega: f64,
    pub alpha: [f64; 4],
}

impl MotionNoise {
    /// Additive noise only.
    pub fn speeds(sd_v: f64, sd_omega: f64) -> Self {
        MotionNoise { sd_v, sd_omega, alpha: [0.0; 4] }
    }

    /// The covariance of the executed (v, omega) for a command `u`.
    pub fn covariance(&self, u: Twist) -> [f64; 2] {
        let (v2, w2) = (u.v * u.v, u.omega * u.omega);
        let a = self.alpha;
        [self.sd_v * self.sd_v + a[0] * v2 + a[1] * w2, self.sd_omega * self.sd_omega + a[2] * v2 + a[3] * w2]
    }
}

/// The noise of a sighting: standard deviations of range (m) and bearing (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorNoise {
    pub sd_range: f64,
    pub sd_bearing: f64,
}

impl Default for SensorNoise {
    /// 5 cm and 0.02 rad (about a degree).
    fn default() -> Self {
        SensorNoise { sd_range: 0.05, sd_bearing: 0.02 }
    }
}

/// What an update made of a sighting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Update {
    /// The normalised innovation squared (chi-square with 2 degrees of freedom when the filter
    /// is consistent), where the estimator has one.
    pub nis: Option<f64>,
    /// False when the sighting was rejected as an outlier.
    pub accepted: bool,
}

/// Estimates the pose from odometry and sightings.
pub trait Estimator {
    /// Moves the estimate by the odometry `u` held for `dt` seconds.
    fn predict(&mut self, u: Twist, dt: f64);
    /// Corrects it by a sighting `z` of the landmark at `landmark`.
    fn update(&mut self, z: RangeBearing, landmark: Point) -> Update;
    fn pose(&self) -> Pose;
    /// The covariance of (x, y, theta).
    fn covariance(&self) -> [[f64; 3]; 3];
    fn name(&self) -> &'static str;
}

/// The normalised estimation error squared of `estimate` (with covariance `p`) against `truth`:
/// chi-square with 3 degrees of freedom when the estimator is consistent (Bar-Shalom, Li &
/// Kirubarajan 2001, 5.4).
pub fn nees(truth: Pose, estimate: Pose, p: &[[f64; 3]; 3]) -> f64 {
    let e = [truth.x - estimate.x, truth.y - estimate.y, angle_diff(truth.theta, estimate.theta)];
    linalg::quadratic_form_inv3(p, e)
}

/// What a drive steers by: the true pose (the study), or what an estimator makes of the
/// odometry and the landmarks the robot sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Localize {
    #[default]
    Truth,
    Odometry,
    Ekf,
    Pf,
}

impl Localize {
    pub const ALL: [Localize; 4] = [Localize::Truth, Localize::Odometry, Localize::Ekf, Localize::Pf];

    pub fn name(self) -> &'static str {
        match self {
            Localize::Truth => "truth",
            Localize::Odometry => "odometry",
            Localize::Ekf => "ekf",
            Localize::Pf => "pf",
        }
    }

    pub fn from_name(name: &str) -> Option<Localize> {
        Localize::ALL.into_iter().find(|l| l.name() == name)
    }

    /// Its name in figures and prose.
    pub fn title(self) -> &'static str {
        match self {
            Localize::Truth => "the true pose",
            Localize::Odometry => "dead reckoning",
            Localize::Ekf => "the EKF",
            Localize::Pf => "the particle filter",
        }
    }

    /// Whether it looks at landmarks (the EKF and the particle filter).
    pub fn sees_landmarks(self) -> bool {
        matches!(self, Localize::Ekf | Localize::Pf)
    }

    /// Its estimator, started at `start` believed to within `sd` (of x, y, theta); `None` for
    /// the truth. `gate` is the EKF's ([`Ekf::gate`]); `particles` and `seed` are the particle
    /// filter's.
    #[allow(clippy::too_many_arguments)]
    pub fn estimator(
        self,
        start: Pose,
        sd: [f64; 3],
        motion: MotionNoise,
        sensor: SensorNoise,
        gate: f64,
        particles: usize,
        seed: u64,
    ) -> Option<Box<dyn Estimator + Send>> {
        match self {
            Localize::Truth => None,
            Localize::Odometry => Some(Box::new(DeadReckoning::new(start, sd, motion))),
            Localize::Ekf => {
                let mut ekf = Ekf::new(start, sd, motion, sensor);
                ekf.gate = gate;
                Some(Box::new(ekf))
            }
            Localize::Pf => Some(Box::new(ParticleFilter::new(start, sd, particles, motion, sensor, seed))),
        }
    }
}

/// An estimate: the pose and the covariance of (x, y, theta).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub pose: Pose,
    pub covariance: [[f64; 3]; 3],
}
