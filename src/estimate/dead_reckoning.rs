//! Dead reckoning: the odometry integrated on the velocity motion model, sightings ignored; its
//! covariance is the EKF's prediction alone, so its NEES can be compared with the filters'.

use super::linalg::M3;
use super::{Estimator, MotionNoise, RangeBearing, Update};
use crate::geometry::{Point, Pose, Twist};

#[derive(Debug, Clone, PartialEq)]
pub struct DeadReckoning {
    mean: Pose,
    cov: M3,
    motion: MotionNoise,
}

impl DeadReckoning {
    pub fn new(start: Pose, sd: [f64; 3], motion: MotionNoise) -> Self {
        DeadReckoning { mean: start, cov: super::linalg::diagonal(sd), motion }
    }
}

impl Estimator for DeadReckoning {
    fn predict(&mut self, u: Twist, dt: f64) {
        (self.mean, self.cov) = super::ekf::predict(self.mean, &self.cov, u, dt, &self.motion);
    }

    fn update(&mut self, _z: RangeBearing, _landmark: Point) -> Update {
        Update { nis: None, accepted: false }
    }

    fn pose(&self) -> Pose {
        self.mean
    }

    fn covariance(&self) -> [[f64; 3]; 3] {
        self.cov
    }

    fn name(&self) -> &'static str {
        "odometry"
    }
}
