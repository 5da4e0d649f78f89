//! A particle filter (Monte Carlo localisation, Probabilistic Robotics Table 8.2): each particle
//! moves by the odometry with sampled noise on the velocity motion model, is weighted by the
//! likelihood of each sighting, and the set is resampled by the low-variance sampler (Table 4.4)
//! when its effective sample size falls below half the particles. Seeded: the same seed gives the
//! same estimate.

use super::linalg::M3;
use super::{Estimator, MotionNoise, RangeBearing, SensorNoise, Update};
use crate::control::motion_model;
use crate::geometry::{Point, Pose, Twist, angle_diff};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

#[derive(Debug, Clone)]
pub struct ParticleFilter {
    particles: Vec<Pose>,
    /// Normalised weights, summing to 1.
    weights: Vec<f64>,
    motion: MotionNoise,
    sensor: SensorNoise,
    rng: ChaCha8Rng,
    /// Times the set was resampled.
    pub resamplings: usize,
}

impl ParticleFilter {
    /// `n` particles drawn around `start` with the standard deviations `sd` of x, y and theta.
    pub fn new(
        start: Pose,
        sd: [f64; 3],
        n: usize,
        motion: MotionNoise,
        sensor: SensorNoise,
        seed: u64,
    ) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = n.max(1);
        let mut normal = |sd: f64| {
            let z: f64 = StandardNormal.sample(&mut rng);
            sd * z
        };
        let particles = (0..n)
            .map(|_| Pose::new(start.x + normal(sd[0]), start.y + normal(sd[1]), start.theta + normal(sd[2])))
            .collect();
        ParticleFilter { particles, weights: vec![1.0 / n as f64; n], motion, sensor, rng, resamplings: 0 }
    }

    /// The effective sample size, `1 / sum w^2`.
    pub fn effective_size(&self) -> f64 {
        1.0 / self.weights.iter().map(|w| w * w).sum::<f64>()
    }

    /// The low-variance sampler: one random offset, then evenly spaced pointers into the
    /// cumulative weights.
    fn resample(&mut self) {
        let n = self.particles.len();
        let step = 1.0 / n as f64;
        let r = self.rng.random::<f64>() * step;
        let (mut c, mut i) = (self.weights[0], 0);
        let mut next = Vec::with_capacity(n);
        for m in 0..n {
            let u = r + m as f64 * step;
            while u > c && i + 1 < n {
                i += 1;
                c += self.weights[i];
            }
            next.push(self.particles[i]);
        }
        self.particles = next;
        self.weights.fill(step);
        self.resamplings += 1;
    }
}

impl Estimator for ParticleFilter {
    fn predict(&mut self, u: Twist, dt: f64) {
        let [mv, mw] = self.motion.covariance(u);
        let (sv, sw) = (mv.sqrt(), mw.sqrt());
        for p in &mut self.particles {
            let nv: f64 = StandardNormal.sample(&mut self.rng);
            let nw: f64 = StandardNormal.sample(&mut self.rng);
            *p = motion_model::step(*p, Twist::new(u.v + sv * nv, u.omega + sw * nw), dt);
        }
    }

    fn update(&mut self, z: RangeBearing, landmark: Point) -> Update {
        let (sr, sb) = (self.sensor.sd_range, self.sensor.sd_bearing);
        // Log-likelihoods, shifted by their largest before exponentiating.
        let logs: Vec<f64> = self
            .particles
            .iter()
            .zip(&self.weights)
            .map(|(p, w)| {
                let e = RangeBearing::of(*p, landmark);
                let (dr, db) = ((z.range - e.range) / sr, angle_diff(z.bearing, e.bearing) / sb);
                w.ln() - 0.5 * (dr * dr + db * db)
            })
            .collect();
        let top = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !top.is_finite() {
            return Update { nis: None, accepted: false };
        }
        let sum: f64 = logs.iter().map(|l| (l - top).exp()).sum();
        for (w, l) in self.weights.iter_mut().zip(&logs) {
            *w = (l - top).exp() / sum;
        }
        if self.effective_size() < 0.5 * self.particles.len() as f64 {
            self.resample();
        }
        Update { nis: None, accepted: true }
    }

    /// The weighted mean, the heading's as a circular mean.
    fn pose(&self) -> Pose {
        let (mut x, mut y, mut s, mut c) = (0.0, 0.0, 0.0, 0.0);
        for (p, w) in self.particles.iter().zip(&self.weights) {
            x += w * p.x;
            y += w * p.y;
            s += w * p.theta.sin();
            c += w * p.theta.cos();
        }
        Pose::new(x, y, s.atan2(c))
    }

    /// The weighted sample covariance about [`pose`](Self::pose), headings differenced.
    fn covariance(&self) -> [[f64; 3]; 3] {
        let m = self.pose();
        let mut p: M3 = [[0.0; 3]; 3];
        for (q, w) in self.particles.iter().zip(&self.weights) {
            let e = [q.x - m.x, q.y - m.y, angle_diff(q.theta, m.theta)];
            for i in 0..3 {
                for j in 0..3 {
                    p[i][j] += w * e[i] * e[j];
                }
            }
        }
        p
    }

    fn name(&self) -> &'static str {
        "pf"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_low_variance_sampler_keeps_heavy_particles_and_drops_light_ones() {
        let sensor = SensorNoise::default();
        let mut pf =
            ParticleFilter::new(Pose::new(0.0, 0.0, 0.0), [0.0; 3], 4, MotionNoise::default(), sensor, 1);
        pf.particles = (0..4).map(|k| Pose::new(k as f64, 0.0, 0.0)).collect();
        pf.weights = vec![0.7, 0.1, 0.1, 0.1];
        pf.resample();
        let heavy = pf.particles.iter().filter(|p| p.x == 0.0).count();
        assert!(heavy >= 2, "{:?}", pf.particles);
        assert_eq!(pf.weights, vec![0.25; 4]);
    }

    #[test]
    fn the_same_seed_gives_the_same_estimate() {
        let run = |seed| {
            let mut pf = ParticleFilter::new(
                Pose::new(0.0, 0.0, 0.0),
                [0.1; 3],
                200,
                MotionNoise::speeds(0.05, 0.05),
                SensorNoise::default(),
                seed,
            );
            for _ in 0..10 {
                pf.predict(Twist::new(0.2, 0.1), 0.1);
                pf.update(RangeBearing { range: 2.0, bearing: 0.1 }, Point::new(2.2, 0.4));
            }
            pf.pose()
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }
}
