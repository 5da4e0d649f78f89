//! A particle filter (Monte Carlo localisation, Probabilistic Robotics Table 8.2): each particle
//! moves by the odometry with sampled noise on the velocity motion model, is weighted by the
//! likelihood of each sighting, and the set is resampled by the low-variance sampler (Table 4.4)
//! when its effective sample size falls below half the particles. Seeded: the same seed gives the
//! same estimate.
//!
//! A step of 1,000 particles must stay under 50 us (`gridnav bench localize`), which leaves no
//! room for the trigonometry of the textbook form (two sines and cosines a particle to move it,
//! an arctangent and two wraps of an angle to weigh it). Each particle keeps the sine and cosine
//! of its heading, turned by each step's angle, and moves by series in that angle (below half a
//! radian; no division by the turn rate); the bearing's
//! error is read from the cross and dot products of the directions seen and expected, its arcsine
//! by a series where it is below 0.25 (within 3e-10 rad of the angle) and an arctangent beyond.

use super::linalg::M3;
use super::{Estimator, MotionNoise, RangeBearing, SensorNoise, Update};
use crate::geometry::{Point, Pose, Twist};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

#[derive(Debug, Clone)]
pub struct ParticleFilter {
    particles: Vec<Pose>,
    /// The sine and cosine of each particle's heading.
    headings: Vec<[f64; 2]>,
    /// Normalised weights, summing to 1.
    weights: Vec<f64>,
    motion: MotionNoise,
    sensor: SensorNoise,
    rng: ChaCha8Rng,
    /// Times the set was resampled.
    pub resamplings: usize,
    /// Each particle's squared normalised innovation at the last update, and the resampler's
    /// second set: kept to save allocations a step.
    scratch: Vec<f64>,
    spare: (Vec<Pose>, Vec<[f64; 2]>),
    /// The mean and covariance, made once after each step however often a drive reads them.
    summary: std::cell::Cell<Option<(Pose, M3)>>,
}

/// An angle within a turn of (-pi, pi] brought into it.
#[inline]
fn rewrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > PI {
        a - TAU
    } else if a <= -PI {
        a + TAU
    } else {
        a
    }
}

/// Any angle into [-pi, pi], with a rounding instead of a loop.
#[inline]
fn wrap_any(a: f64) -> f64 {
    use std::f64::consts::TAU;
    a - TAU * (a / TAU).round()
}

/// `sin t / t` and `(cos t - 1) / t`, which move a unicycle turning by `t` in a step (and
/// tend to 1 and 0 as it goes straight): by their Taylor series to the 10th and 11th powers
/// below half a radian (the first terms left out are under 5e-14), by the library beyond. No
/// division, no branch for the straight line.
#[inline]
fn arc_terms(t: f64) -> (f64, f64) {
    if t.abs() > 0.5 {
        let (s, c) = t.sin_cos();
        return (s / t, (c - 1.0) / t);
    }
    let t2 = t * t;
    let a = 1.0
        + t2 * (-1.0 / 6.0
            + t2 * (1.0 / 120.0
                + t2 * (-1.0 / 5040.0 + t2 * (1.0 / 362_880.0 + t2 * (-1.0 / 39_916_800.0)))));
    let b = t
        * (-0.5
            + t2 * (1.0 / 24.0
                + t2 * (-1.0 / 720.0
                    + t2 * (1.0 / 40_320.0 + t2 * (-1.0 / 3_628_800.0 + t2 * (1.0 / 479_001_600.0))))));
    (a, b)
}

/// The angle whose sine is `s`, for |s| < 0.25: its series to the 11th power, within 3e-10.
#[inline]
fn asin_small(s: f64) -> f64 {
    let s2 = s * s;
    s * (1.0
        + s2 * (1.0 / 6.0
            + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0 + s2 * (35.0 / 1152.0 + s2 * (63.0 / 2816.0))))))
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
        let particles: Vec<Pose> = (0..n)
            .map(|_| Pose::new(start.x + normal(sd[0]), start.y + normal(sd[1]), start.theta + normal(sd[2])))
            .collect();
        let headings = particles.iter().map(|p| {
            let (s, c) = p.theta.sin_cos();
            [s, c]
        });
        ParticleFilter {
            headings: headings.collect(),
            particles,
            weights: vec![1.0 / n as f64; n],
            motion,
            sensor,
            rng,
            resamplings: 0,
            scratch: Vec::with_capacity(n),
            spare: (Vec::with_capacity(n), Vec::with_capacity(n)),
            summary: std::cell::Cell::new(None),
        }
    }

    /// `n` particles spread uniformly over `bounds`, headings uniform: a robot that does not
    /// know where it starts (global localisation), left to the sightings to find itself.
    pub fn spread(
        bounds: crate::grid::Bounds,
        n: usize,
        motion: MotionNoise,
        sensor: SensorNoise,
        seed: u64,
    ) -> Self {
        let mut filter = ParticleFilter::new(Pose::new(0.0, 0.0, 0.0), [0.0; 3], n, motion, sensor, seed);
        for (p, h) in filter.particles.iter_mut().zip(&mut filter.headings) {
            let x = bounds.xmin + filter.rng.random::<f64>() * bounds.width();
            let y = bounds.ymin + filter.rng.random::<f64>() * bounds.height();
            let theta = std::f64::consts::PI * (2.0 * filter.rng.random::<f64>() - 1.0);
            *p = Pose::new(x, y, theta);
            let (s, c) = p.theta.sin_cos();
            *h = [s, c];
        }
        filter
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
        let (next, heads) = &mut self.spare;
        next.clear();
        heads.clear();
        for m in 0..n {
            let u = r + m as f64 * step;
            while u > c && i + 1 < n {
                i += 1;
                c += self.weights[i];
            }
            next.push(self.particles[i]);
            heads.push(self.headings[i]);
        }
        std::mem::swap(&mut self.particles, next);
        std::mem::swap(&mut self.headings, heads);
        self.weights.fill(step);
        self.summary.set(None);
        self.resamplings += 1;
    }

    /// The weighted mean (the heading's as a circular mean) and covariance about it.
    fn summarise(&self) -> (Pose, M3) {
        if let Some(s) = self.summary.get() {
            return s;
        }
        let (mut x, mut y, mut s, mut c) = (0.0, 0.0, 0.0, 0.0);
        for ((p, h), w) in self.particles.iter().zip(&self.headings).zip(&self.weights) {
            x += w * p.x;
            y += w * p.y;
            s += w * h[0];
            c += w * h[1];
        }
        let m = Pose::new(x, y, s.atan2(c));
        let mut cov: M3 = [[0.0; 3]; 3];
        for (q, w) in self.particles.iter().zip(&self.weights) {
            // Both headings lie in [-pi, pi]: their difference is within a turn of it.
            let e = [q.x - m.x, q.y - m.y, rewrap(q.theta - m.theta)];
            for (row, ei) in cov.iter_mut().zip(e) {
                for (c, ej) in row.iter_mut().zip(e) {
                    *c += w * ei * ej;
                }
            }
        }
        self.summary.set(Some((m, cov)));
        (m, cov)
    }
}

impl Estimator for ParticleFilter {
    /// Each particle along the arc of the odometry with sampled noise (the velocity motion
    /// model's sampling, Table 5.3, without its final rotation term).
    fn predict(&mut self, u: Twist, dt: f64) {
        let [mv, mw] = self.motion.covariance(u);
        let (sv, sw) = (mv.sqrt(), mw.sqrt());
        for (p, h) in self.particles.iter_mut().zip(&mut self.headings) {
            let nv: f64 = StandardNormal.sample(&mut self.rng);
            let nw: f64 = StandardNormal.sample(&mut self.rng);
            let (v, w) = (u.v + sv * nv, u.omega + sw * nw);
            let [s0, c0] = *h;
            let turn = w * dt;
            let (a, b) = arc_terms(turn);
            // sin and cos of the turn are t a and 1 + t b; the heading's pair is turned by them.
            let (st, ct) = (turn * a, 1.0 + turn * b);
            let (s1, c1) = (s0 * ct + c0 * st, c0 * ct - s0 * st);
            // Turned a step at a time, the pair keeps its length to within rounding; this puts
            // it back on the unit circle at the cost of two products.
            let k = 1.5 - 0.5 * (s1 * s1 + c1 * c1);
            *h = [s1 * k, c1 * k];
            let theta = if turn.abs() < std::f64::consts::PI {
                rewrap(p.theta + turn)
            } else {
                wrap_any(p.theta + turn)
            };
            let ds = v * dt;
            *p = Pose { x: p.x + ds * (c0 * a + s0 * b), y: p.y + ds * (s0 * a - c0 * b), theta };
        }
        self.summary.set(None);
    }

    /// Weights by the sighting's likelihood, each particle's Gaussian in range and bearing,
    /// scaled by the best particle's so that none underflows.
    fn update(&mut self, z: RangeBearing, landmark: Point) -> Update {
        let (ir, ib) = (1.0 / self.sensor.sd_range, 1.0 / self.sensor.sd_bearing);
        let (sb, cb) = z.bearing.sin_cos();
        self.scratch.clear();
        let mut best = f64::INFINITY;
        for (p, h) in self.particles.iter().zip(&self.headings) {
            let (dx, dy) = (landmark.x - p.x, landmark.y - p.y);
            let r = (dx * dx + dy * dy).sqrt();
            let dr = (z.range - r) * ir;
            // The direction seen, in the world: the heading turned by the bearing.
            let (mx, my) = (h[1] * cb - h[0] * sb, h[0] * cb + h[1] * sb);
            let (cross, dot) = (dx * my - dy * mx, dx * mx + dy * my);
            let sin = cross / r;
            let db = if dot > 0.0 && sin.abs() < 0.25 { asin_small(sin) } else { cross.atan2(dot) };
            let d2 = if r > 1e-12 { dr * dr + db * ib * db * ib } else { dr * dr };
            best = best.min(d2);
            self.scratch.push(d2);
        }
        if !best.is_finite() {
            return Update { nis: None, accepted: false };
        }
        let mut sum = 0.0;
        for (w, d2) in self.weights.iter_mut().zip(&self.scratch) {
            *w *= (-0.5 * (d2 - best)).exp();
            sum += *w;
        }
        if !(sum > 0.0 && sum.is_finite()) {
            return Update { nis: None, accepted: false };
        }
        // Normalised, and the effective sample size from the same pass.
        let (scale, mut squares) = (1.0 / sum, 0.0);
        for w in self.weights.iter_mut() {
            *w *= scale;
            squares += *w * *w;
        }
        self.summary.set(None);
        if 1.0 / squares < 0.5 * self.particles.len() as f64 {
            self.resample();
        }
        Update { nis: None, accepted: true }
    }

    fn pose(&self) -> Pose {
        self.summarise().0
    }

    /// The weighted sample covariance about [`pose`](Self::pose), headings differenced.
    fn covariance(&self) -> [[f64; 3]; 3] {
        self.summarise().1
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
        pf.headings = vec![[0.0, 1.0]; 4];
        pf.weights = vec![0.7, 0.1, 0.1, 0.1];
        pf.resample();
        let heavy = pf.particles.iter().filter(|p| p.x == 0.0).count();
        assert!(heavy >= 2, "{:?}", pf.particles);
        assert_eq!(pf.weights, vec![0.25; 4]);
    }

    #[test]
    fn the_series_match_the_library_where_they_are_used() {
        for k in -500..=500 {
            let d = k as f64 / 1000.0;
            let (a, b) = arc_terms(d);
            let (sinc, cosc) = if d == 0.0 { (1.0, 0.0) } else { (d.sin() / d, (d.cos() - 1.0) / d) };
            assert!((a - sinc).abs() < 5e-14 && (b - cosc).abs() < 5e-14, "{d}: {a} {sinc}, {b} {cosc}");
            let a = d / 2.0;
            assert!((asin_small(a) - a.asin()).abs() < 3e-10, "{a}");
        }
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
