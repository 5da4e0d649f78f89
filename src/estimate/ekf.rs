//! EKF localisation with known correspondences (Probabilistic Robotics, Table 7.2) on the
//! velocity motion model, sightings of range and bearing.

use super::linalg::{M3, add3, inv3, mul3, symmetrise, transpose3};
use super::{Estimator, MotionNoise, RangeBearing, SensorNoise, Update};
use crate::control::motion_model::{self, STRAIGHT_OMEGA};
use crate::geometry::{Point, Pose, Twist, angle_diff};

/// The normalised innovation squared above which a sighting is an outlier: chi-square with 2
/// degrees of freedom at 0.999.
pub const GATE_NIS: f64 = 13.815510557964274;

/// An EKF over (x, y, theta).
#[derive(Debug, Clone, PartialEq)]
pub struct Ekf {
    mean: Pose,
    cov: M3,
    motion: MotionNoise,
    sensor: SensorNoise,
    /// Sightings whose NIS exceeds this are rejected ([`GATE_NIS`] by default).
    pub gate: f64,
}

impl Ekf {
    /// A filter at `start` with the given standard deviations of x, y and theta.
    pub fn new(start: Pose, sd: [f64; 3], motion: MotionNoise, sensor: SensorNoise) -> Self {
        Ekf { mean: start, cov: super::linalg::diagonal(sd), motion, sensor, gate: GATE_NIS }
    }
}

/// The prediction step shared with dead reckoning: the mean along the arc, and the covariance
/// `G P G^T + V M V^T` with `G` and `V` the model's Jacobians in the state and in the speeds.
pub(super) fn predict(mean: Pose, cov: &M3, u: Twist, dt: f64, noise: &MotionNoise) -> (Pose, M3) {
    let th = mean.theta;
    let (s0, c0) = th.sin_cos();
    let (g, v): (M3, [[f64; 2]; 3]) = if u.omega.abs() < STRAIGHT_OMEGA {
        let g = [[1.0, 0.0, -u.v * s0 * dt], [0.0, 1.0, u.v * c0 * dt], [0.0, 0.0, 1.0]];
        let v = [[c0 * dt, -u.v * s0 * dt * dt / 2.0], [s0 * dt, u.v * c0 * dt * dt / 2.0], [0.0, dt]];
        (g, v)
    } else {
        let (w, r) = (u.omega, u.v / u.omega);
        let (s1, c1) = (th + w * dt).sin_cos();
        let g = [[1.0, 0.0, r * (c1 - c0)], [0.0, 1.0, r * (s1 - s0)], [0.0, 0.0, 1.0]];
        let v = [
            [(s1 - s0) / w, u.v * (s0 - s1) / (w * w) + u.v * c1 * dt / w],
            [(c0 - c1) / w, -u.v * (c0 - c1) / (w * w) + u.v * s1 * dt / w],
            [0.0, dt],
        ];
        (g, v)
    };
    let m = noise.covariance(u);
    let vmv: M3 =
        std::array::from_fn(|i| std::array::from_fn(|j| v[i][0] * m[0] * v[j][0] + v[i][1] * m[1] * v[j][1]));
    let p = add3(&mul3(&mul3(&g, cov), &transpose3(&g)), &vmv);
    (motion_model::step(mean, u, dt), symmetrise(&p))
}

impl Estimator for Ekf {
    fn predict(&mut self, u: Twist, dt: f64) {
        (self.mean, self.cov) = predict(self.mean, &self.cov, u, dt, &self.motion);
    }

    fn update(&mut self, z: RangeBearing, landmark: Point) -> Update {
        let (dx, dy) = (landmark.x - self.mean.x, landmark.y - self.mean.y);
        let q = dx * dx + dy * dy;
        if q < 1e-12 {
            return Update { nis: None, accepted: false };
        }
        let sq = q.sqrt();
        let predicted = RangeBearing { range: sq, bearing: angle_diff(dy.atan2(dx), self.mean.theta) };
        let h = [[-dx / sq, -dy / sq, 0.0], [dy / q, -dx / q, -1.0]];
        let p = &self.cov;
        // P H^T (3 x 2) and S = H P H^T + Q (2 x 2).
        let pht: [[f64; 2]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|k| (0..3).map(|j| p[i][j] * h[k][j]).sum()));
        let (sr, sb) = (self.sensor.sd_range, self.sensor.sd_bearing);
        let s = [
            [
                (0..3).map(|j| h[0][j] * pht[j][0]).sum::<f64>() + sr * sr,
                (0..3).map(|j| h[0][j] * pht[j][1]).sum(),
            ],
            [
                (0..3).map(|j| h[1][j] * pht[j][0]).sum::<f64>(),
                (0..3).map(|j| h[1][j] * pht[j][1]).sum::<f64>() + sb * sb,
            ],
        ];
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        if det.is_nan() || det <= 0.0 {
            return Update { nis: None, accepted: false };
        }
        let s_inv = [[s[1][1] / det, -s[0][1] / det], [-s[1][0] / det, s[0][0] / det]];
        let nu = [z.range - predicted.range, angle_diff(z.bearing, predicted.bearing)];
        let nis = (0..2).map(|a| (0..2).map(|b| nu[a] * s_inv[a][b] * nu[b]).sum::<f64>()).sum::<f64>();
        if nis > self.gate {
            return Update { nis: Some(nis), accepted: false };
        }
        let k: [[f64; 2]; 3] =
            std::array::from_fn(|i| std::array::from_fn(|b| (0..2).map(|a| pht[i][a] * s_inv[a][b]).sum()));
        let dm: [f64; 3] = std::array::from_fn(|i| k[i][0] * nu[0] + k[i][1] * nu[1]);
        self.mean = Pose::new(self.mean.x + dm[0], self.mean.y + dm[1], self.mean.theta + dm[2]);
        // Joseph form, (I - K H) P (I - K H)^T + K R K^T: symmetric and positive by construction.
        let ikh: M3 = std::array::from_fn(|i| {
            std::array::from_fn(|j| if i == j { 1.0 } else { 0.0 } - (k[i][0] * h[0][j] + k[i][1] * h[1][j]))
        });
        let krk: M3 = std::array::from_fn(|i| {
            std::array::from_fn(|j| k[i][0] * sr * sr * k[j][0] + k[i][1] * sb * sb * k[j][1])
        });
        self.cov = symmetrise(&add3(&mul3(&mul3(&ikh, p), &transpose3(&ikh)), &krk));
        debug_assert!(inv3(&self.cov).is_some());
        Update { nis: Some(nis), accepted: true }
    }

    fn pose(&self) -> Pose {
        self.mean
    }

    fn covariance(&self) -> [[f64; 3]; 3] {
        self.cov
    }

    fn name(&self) -> &'static str {
        "ekf"
    }
}
