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
//! The particles are held as columns and a step's arithmetic has no call and no branch in its
//! loops (the draws made first, the rare wide turn or bearing taken one by one after), so that
//! it runs two particles at a time on any x86-64: a step 42-44 -> 30-32 us, the same numbers.

use super::linalg::M3;
use super::{Estimator, MotionNoise, RangeBearing, SensorNoise, Update};
use crate::geometry::{Point, Pose, Twist};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

#[derive(Debug, Clone)]
pub struct ParticleFilter {
    /// The particles, a column per coordinate (and the sine and cosine of each heading), so that
    /// a step's arithmetic runs over them two at a time in the vector registers.
    set: Particles,
    /// Normalised weights, summing to 1.
    weights: Vec<f64>,
    motion: MotionNoise,
    sensor: SensorNoise,
    rng: ChaCha8Rng,
    /// Times the set was resampled.
    pub resamplings: usize,
    /// Each particle's squared normalised innovation at the last update, a step's speed noise
    /// draws, and the resampler's picks and second set: kept to save allocations a step.
    scratch: Vec<f64>,
    draws: (Vec<f64>, Vec<f64>),
    picks: Vec<usize>,
    spare: Particles,
    /// The mean and covariance, made once after each step however often a drive reads them.
    summary: std::cell::Cell<Option<(Pose, M3)>>,
}

/// Particles as columns.
#[derive(Debug, Clone, Default)]
struct Particles {
    x: Vec<f64>,
    y: Vec<f64>,
    theta: Vec<f64>,
    sin: Vec<f64>,
    cos: Vec<f64>,
}

impl Particles {
    fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Particles { x: v(), y: v(), theta: v(), sin: v(), cos: v() }
    }

    fn clear(&mut self) {
        for v in [&mut self.x, &mut self.y, &mut self.theta, &mut self.sin, &mut self.cos] {
            v.clear();
        }
    }

    fn push(&mut self, p: Pose, [s, c]: [f64; 2]) {
        self.x.push(p.x);
        self.y.push(p.y);
        self.theta.push(p.theta);
        self.sin.push(s);
        self.cos.push(c);
    }

    fn len(&self) -> usize {
        self.x.len()
    }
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
    arc_series(t)
}

/// [`arc_terms`]' series, for |t| up to half a radian.
#[inline(always)]
fn arc_series(t: f64) -> (f64, f64) {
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
        let mut set = Particles::with_capacity(n);
        for _ in 0..n {
            let p = Pose::new(start.x + normal(sd[0]), start.y + normal(sd[1]), start.theta + normal(sd[2]));
            let (s, c) = p.theta.sin_cos();
            set.push(p, [s, c]);
        }
        ParticleFilter {
            set,
            weights: vec![1.0 / n as f64; n],
            motion,
            sensor,
            rng,
            resamplings: 0,
            scratch: Vec::with_capacity(n),
            draws: (Vec::with_capacity(n), Vec::with_capacity(n)),
            picks: Vec::with_capacity(n),
            spare: Particles::with_capacity(n),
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
        filter.set.clear();
        for _ in 0..n.max(1) {
            let x = bounds.xmin + filter.rng.random::<f64>() * bounds.width();
            let y = bounds.ymin + filter.rng.random::<f64>() * bounds.height();
            let theta = std::f64::consts::PI * (2.0 * filter.rng.random::<f64>() - 1.0);
            let (s, c) = theta.sin_cos();
            filter.set.push(Pose::new(x, y, theta), [s, c]);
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
        let n = self.set.len();
        let step = 1.0 / n as f64;
        let r = self.rng.random::<f64>() * step;
        let (mut c, mut i) = (self.weights[0], 0);
        // The particles drawn, by index, then each column gathered.
        let picks = &mut self.picks;
        picks.clear();
        for m in 0..n {
            let u = r + m as f64 * step;
            while u > c && i + 1 < n {
                i += 1;
                c += self.weights[i];
            }
            picks.push(i);
        }
        let (next, set) = (&mut self.spare, &self.set);
        let columns = [
            (&mut next.x, &set.x),
            (&mut next.y, &set.y),
            (&mut next.theta, &set.theta),
            (&mut next.sin, &set.sin),
            (&mut next.cos, &set.cos),
        ];
        for (to, from) in columns {
            to.clear();
            to.extend(picks.iter().map(|&p| from[p]));
        }
        std::mem::swap(&mut self.set, next);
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
        let set = &self.set;
        for (i, w) in self.weights.iter().enumerate() {
            x += w * set.x[i];
            y += w * set.y[i];
            s += w * set.sin[i];
            c += w * set.cos[i];
        }
        let m = Pose::new(x, y, s.atan2(c));
        let mut cov: M3 = [[0.0; 3]; 3];
        for (i, w) in self.weights.iter().enumerate() {
            // Both headings lie in [-pi, pi]: their difference is within a turn of it.
            let e = [set.x[i] - m.x, set.y[i] - m.y, rewrap(set.theta[i] - m.theta)];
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

/// Moves every particle along its arc with its draws: the velocity and turn rate `u` plus
/// `sd` times the draws. `WIDE` when some turn exceeds half a radian (the library's sine and
/// cosine, and any angle's wrap); otherwise the series and one turn's wrap, with no call and no
/// branch, so that the loop runs two particles at a time.
#[inline(always)]
fn move_all<const WIDE: bool>(
    set: &mut Particles,
    (nvs, nws): (&[f64], &[f64]),
    u: Twist,
    (sv, sw): (f64, f64),
    dt: f64,
) {
    let moves = set.x.iter_mut().zip(&mut set.y).zip(&mut set.theta).zip(&mut set.sin).zip(&mut set.cos);
    for (((((x, y), theta), sin), cos), (&nv, &nw)) in moves.zip(nvs.iter().zip(nws)) {
        let (v, w) = (u.v + sv * nv, u.omega + sw * nw);
        let (s0, c0) = (*sin, *cos);
        let turn = w * dt;
        let (a, b) = if WIDE { arc_terms(turn) } else { arc_series(turn) };
        // sin and cos of the turn are t a and 1 + t b; the heading's pair is turned by them.
        let (st, ct) = (turn * a, 1.0 + turn * b);
        let (s1, c1) = (s0 * ct + c0 * st, c0 * ct - s0 * st);
        // Turned a step at a time, the pair keeps its length to within rounding; this puts it
        // back on the unit circle at the cost of two products.
        let k = 1.5 - 0.5 * (s1 * s1 + c1 * c1);
        (*sin, *cos) = (s1 * k, c1 * k);
        *theta = if !WIDE || turn.abs() < std::f64::consts::PI {
            rewrap(*theta + turn)
        } else {
            wrap_any(*theta + turn)
        };
        let ds = v * dt;
        (*x, *y) = (*x + ds * (c0 * a + s0 * b), *y + ds * (s0 * a - c0 * b));
    }
}

/// One sighting, as each particle is weighed against it.
struct Sight {
    z: RangeBearing,
    landmark: Point,
    /// The inverse standard deviations of range and bearing.
    ir: f64,
    ib: f64,
    /// The sine and cosine of the bearing seen.
    sb: f64,
    cb: f64,
}

impl Sight {
    /// The squared normalised innovation of a particle at `x`, `y` heading (`sin`, `cos`), and
    /// whether its bearing error is narrow enough for the arcsine's series; `WIDE` takes the
    /// arctangent instead.
    #[inline(always)]
    fn innovation<const WIDE: bool>(&self, x: f64, y: f64, sin: f64, cos: f64) -> (f64, bool) {
        let (dx, dy) = (self.landmark.x - x, self.landmark.y - y);
        let r = (dx * dx + dy * dy).sqrt();
        let dr = (self.z.range - r) * self.ir;
        // The direction seen, in the world: the heading turned by the bearing.
        let (mx, my) = (cos * self.cb - sin * self.sb, sin * self.cb + cos * self.sb);
        let (cross, dot) = (dx * my - dy * mx, dx * mx + dy * my);
        let s = cross / r;
        let narrow = dot > 0.0 && s.abs() < 0.25;
        let db = if WIDE { cross.atan2(dot) } else { asin_small(s) };
        let ib = self.ib;
        (if r > 1e-12 { dr * dr + db * ib * db * ib } else { dr * dr }, narrow)
    }
}

impl Estimator for ParticleFilter {
    /// Each particle along the arc of the odometry with sampled noise (the velocity motion
    /// model's sampling, Table 5.3, without its final rotation term).
    fn predict(&mut self, u: Twist, dt: f64) {
        let [mv, mw] = self.motion.covariance(u);
        let (sv, sw) = (mv.sqrt(), mw.sqrt());
        // The draws first, in the order the particles take them, then the arithmetic: with no
        // generator between them, particles move two at a time in the vector registers. The
        // series below hold for turns up to half a radian; a step with a larger one moves every
        // particle one by one, as the library's sine and cosine need.
        let (nvs, nws) = &mut self.draws;
        nvs.clear();
        nws.clear();
        let mut widest = 0.0f64;
        for _ in 0..self.set.len() {
            let nv: f64 = StandardNormal.sample(&mut self.rng);
            let nw: f64 = StandardNormal.sample(&mut self.rng);
            nvs.push(nv);
            nws.push(nw);
            widest = widest.max(((u.omega + sw * nw) * dt).abs());
        }
        let draws = (&nvs[..], &nws[..]);
        if widest > 0.5 {
            move_all::<true>(&mut self.set, draws, u, (sv, sw), dt);
        } else {
            move_all::<false>(&mut self.set, draws, u, (sv, sw), dt);
        }
        self.summary.set(None);
    }

    /// Weights by the sighting's likelihood, each particle's Gaussian in range and bearing,
    /// scaled by the best particle's so that none underflows.
    fn update(&mut self, z: RangeBearing, landmark: Point) -> Update {
        let (ir, ib) = (1.0 / self.sensor.sd_range, 1.0 / self.sensor.sd_bearing);
        let (sb, cb) = z.bearing.sin_cos();
        // Each particle's squared innovation, two at a time: the arcsine's series for all, and
        // then, one by one, an arctangent for the few whose bearing error is too wide for it.
        let (set, sight) = (&self.set, Sight { z, landmark, ir, ib, sb, cb });
        let n = set.len();
        let (xs, ys, sins, coss) = (&set.x[..n], &set.y[..n], &set.sin[..n], &set.cos[..n]);
        self.scratch.clear();
        self.scratch.resize(n, 0.0);
        let mut wide = 0usize;
        for (i, d2) in self.scratch.iter_mut().enumerate() {
            let (e, narrow) = sight.innovation::<false>(xs[i], ys[i], sins[i], coss[i]);
            *d2 = e;
            wide += !narrow as usize;
        }
        if wide > 0 {
            for (i, d2) in self.scratch.iter_mut().enumerate() {
                if !sight.innovation::<false>(xs[i], ys[i], sins[i], coss[i]).1 {
                    *d2 = sight.innovation::<true>(xs[i], ys[i], sins[i], coss[i]).0;
                }
            }
        }
        let best = self.scratch.iter().fold(f64::INFINITY, |b, &d2| b.min(d2));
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
        if 1.0 / squares < 0.5 * self.set.len() as f64 {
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
        pf.set.clear();
        (0..4).for_each(|k| pf.set.push(Pose::new(k as f64, 0.0, 0.0), [0.0, 1.0]));
        pf.weights = vec![0.7, 0.1, 0.1, 0.1];
        pf.resample();
        let heavy = pf.set.x.iter().filter(|&&x| x == 0.0).count();
        assert!(heavy >= 2, "{:?}", pf.set.x);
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
