//! An estimator run over a recorded log: each odometry row's speeds held until the next row, each
//! sighting applied at its time; and the start pose a log does not give, fitted to the sightings
//! made while the robot stood still.

use super::{Estimator, MotionNoise, RangeBearing, SensorNoise};
use crate::geometry::{Point, Pose, Twist, angle_diff};
use crate::grid::Bounds;
use crate::world::mrclam_log::{LandmarkSighting, Log};

/// The estimate after an odometry row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogRow {
    /// Seconds since the log's first odometry row.
    pub t: f64,
    pub pose: Pose,
    pub covariance: [[f64; 3]; 3],
}

/// An estimator's run over a log, and what its updates said of the sightings.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRun {
    pub rows: Vec<LogRow>,
    /// The normalised innovation squared of every sighting the estimator measured it for.
    pub nis: Vec<f64>,
    /// Sightings rejected as outliers.
    pub rejected: usize,
}

impl LogRun {
    /// The share of the sightings' NIS inside the 95 % chi-square bound for 2 degrees of freedom
    /// (5.991): about 0.95 for a consistent filter.
    pub fn nis_within_95(&self) -> f64 {
        let inside = self.nis.iter().filter(|&&x| x <= CHI2_2_95).count();
        inside as f64 / self.nis.len().max(1) as f64
    }
}

/// The 95 % point of chi-square with 2 degrees of freedom.
pub const CHI2_2_95: f64 = 5.991464547107979;

/// The odometry's noise on ds1, as `gridnav localize` assumes it by default: the least that keeps
/// the EKF's innovations consistent over the whole log (its NIS inside the 95 % bound for 95.3 %
/// of the sightings; 0.05 m/s and 0.1 rad/s read 82 %, overconfident).
pub const DS1_MOTION: MotionNoise = MotionNoise { sd_v: 0.1, sd_omega: 0.3, alpha: [0.0; 4] };

/// The camera's noise on ds1: in range the residuals of the first sightings, the robot standing
/// at the fitted start (0.12 m); in bearing more than their 0.006 rad, because a sighting's time
/// and the odometry's differ by up to a row (0.12 s) while the robot turns (0.02 rad gives 94.1 %
/// of the NIS inside the bound, 0.05 95.3 %).
pub const DS1_SENSOR: SensorNoise = SensorNoise { sd_range: 0.12, sd_bearing: 0.05 };

/// How well a start fitted to the standing sightings is known: about 5 cm and 2 degrees.
pub const DS1_START_SD: [f64; 3] = [0.05, 0.05, 0.03];

/// How to localise over a log: the estimator (dead reckoning, the EKF or the particle filter),
/// the start (fitted when `None`), the noise it believes, its gate and its particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogSettings {
    pub estimator: super::Localize,
    pub start: Option<Pose>,
    pub motion: MotionNoise,
    pub sensor: SensorNoise,
    /// Sightings whose NIS exceeds this are rejected (the EKF); `None`: none is.
    pub gate: Option<f64>,
    pub particles: usize,
    pub seed: u64,
    /// The particle filter's particles spread over the world's bounds instead of around a start:
    /// it finds itself from the sightings (global localisation).
    pub spread: bool,
}

impl Default for LogSettings {
    /// ds1's: the EKF from the fitted start, ungated (a gate at the 0.999 point locks it out of
    /// ds1 once it is briefly overconfident), 1,000 particles for the filter.
    fn default() -> Self {
        LogSettings {
            estimator: super::Localize::Ekf,
            start: None,
            motion: DS1_MOTION,
            sensor: DS1_SENSOR,
            gate: None,
            particles: 1000,
            seed: 1,
            spread: false,
        }
    }
}

/// A localisation over a log: the run, where it started and why there, and the sightings made
/// before the robot first moved (the first 10 s of them).
#[derive(Debug, Clone)]
pub struct Localised {
    pub run: LogRun,
    pub start: Pose,
    pub start_source: &'static str,
    pub standing: Vec<LandmarkSighting>,
    pub estimator: &'static str,
}

/// Why a start is where it is.
pub const START_GIVEN: &str = "given";
pub const START_FITTED: &str = "fitted to the sightings before the robot first moves";
pub const START_SPREAD: &str =
    "the particle filter's own where the robot first moves, its particles spread over the bounds";

/// Localises over `log` as `settings` say; `None` when no start is given and no sighting was made
/// before the robot first moved to fit one to. The truth is not an estimator: it runs the EKF.
pub fn localise(log: &Log, bounds: Bounds, settings: &LogSettings) -> Option<Localised> {
    use super::{Localize, ParticleFilter};
    let standing = standing_sightings(log, 10.0);
    let (motion, sensor, sd) = (settings.motion, settings.sensor, DS1_START_SD);
    if settings.spread && settings.estimator == Localize::Pf {
        let mut pf = ParticleFilter::spread(bounds, settings.particles, motion, sensor, settings.seed);
        let run = run_log(log, &mut pf);
        // Where it believed the robot stood when it first moved: the row before the first motion.
        let moves = log.odometry.iter().position(|o| o.v != 0.0 || o.omega != 0.0).unwrap_or(0);
        let start = run.rows.get(moves.saturating_sub(1)).map_or(pf.pose(), |r| r.pose);
        return Some(Localised { run, start, start_source: START_SPREAD, standing, estimator: "pf" });
    }
    let (start, start_source) = match settings.start {
        Some(p) => (p, START_GIVEN),
        None => (fit_start(&standing, settings.sensor, bounds)?, START_FITTED),
    };
    // The truth is not an estimator over a log: it runs the EKF.
    let kind = if settings.estimator == Localize::Truth { Localize::Ekf } else { settings.estimator };
    let gate = settings.gate.unwrap_or(f64::INFINITY);
    let mut estimator = kind.estimator(start, sd, motion, sensor, gate, settings.particles, settings.seed)?;
    let run = run_log(log, &mut *estimator);
    Some(Localised { run, start, start_source, standing, estimator: estimator.name() })
}

/// Runs `estimator` over `log` from its first odometry row.
pub fn run_log<E: Estimator + ?Sized>(log: &Log, estimator: &mut E) -> LogRun {
    let t0 = log.odometry.first().map_or(0.0, |o| o.t);
    let mut rows = Vec::with_capacity(log.odometry.len());
    let (mut nis, mut rejected) = (Vec::new(), 0);
    let mut sightings = log.sightings.iter().peekable();
    // Sightings before the first odometry row find the robot where it starts.
    let mut now = t0;
    for (k, o) in log.odometry.iter().enumerate() {
        let u = Twist::new(o.v, o.omega);
        let until = log.odometry.get(k + 1).map_or(o.t, |next| next.t);
        while let Some(s) = sightings.next_if(|s| s.t < until || k + 1 == log.odometry.len()) {
            if s.t > now {
                estimator.predict(u, s.t - now);
                now = s.t;
            }
            let seen = estimator.update(RangeBearing { range: s.range, bearing: s.bearing }, s.at);
            nis.extend(seen.nis);
            rejected += usize::from(!seen.accepted && seen.nis.is_some());
        }
        if until > now {
            estimator.predict(u, until - now);
            now = until;
        }
        rows.push(LogRow { t: now - t0, pose: estimator.pose(), covariance: estimator.covariance() });
    }
    LogRun { rows, nis, rejected }
}

/// The sightings made before the robot first moves, at most `window_s` seconds of them.
pub fn standing_sightings(log: &Log, window_s: f64) -> Vec<LandmarkSighting> {
    let t0 = log.odometry.first().map_or(0.0, |o| o.t);
    let moves = log.odometry.iter().find(|o| o.v != 0.0 || o.omega != 0.0).map_or(f64::INFINITY, |o| o.t);
    log.sightings.iter().filter(|s| s.t < moves && s.t < t0 + window_s).copied().collect()
}

/// The pose within `bounds` that best explains `sightings` made from one place: the least sum of
/// squared normalised residuals, each capped at 9 (three standard deviations) so that a wrong
/// sighting cannot pull the fit: a grid search over positions (5 cm), each with the heading that
/// best explains the bearings, refined twice at a tenth of the step (1 degree, then a tenth). `None` without sightings.
pub fn fit_start(sightings: &[LandmarkSighting], sensor: SensorNoise, bounds: Bounds) -> Option<Pose> {
    if sightings.is_empty() {
        return None;
    }
    let cost = |p: Pose| -> f64 {
        sightings
            .iter()
            .map(|s| {
                let z = RangeBearing::of(p, s.at);
                let r = (s.range - z.range) / sensor.sd_range;
                let b = angle_diff(s.bearing, z.bearing) / sensor.sd_bearing;
                (r * r + b * b).min(9.0)
            })
            .sum()
    };
    // From a position, the heading that best explains the bearings is their circular mean.
    let heading = |x: f64, y: f64| {
        let (mut s, mut c) = (0.0, 0.0);
        for o in sightings {
            let a = (o.at.y - y).atan2(o.at.x - x) - o.bearing;
            s += a.sin();
            c += a.cos();
        }
        s.atan2(c)
    };
    let mut best = (f64::INFINITY, Pose::new(bounds.xmin, bounds.ymin, 0.0));
    let (mut step, mut turn) = (0.05, 1f64.to_radians());
    let (nx, ny) = (((bounds.xmax - bounds.xmin) / step) as i64, ((bounds.ymax - bounds.ymin) / step) as i64);
    for i in 0..=nx {
        for j in 0..=ny {
            let (x, y) = (bounds.xmin + i as f64 * step, bounds.ymin + j as f64 * step);
            let p = Pose::new(x, y, heading(x, y));
            let c = cost(p);
            if c < best.0 {
                best = (c, p);
            }
        }
    }
    for _ in 0..2 {
        let centre = best.1;
        for i in -10..=10 {
            for j in -10..=10 {
                for k in -10..=10 {
                    let p = Pose::new(
                        centre.x + i as f64 * step / 10.0,
                        centre.y + j as f64 * step / 10.0,
                        centre.theta + k as f64 * turn / 10.0,
                    );
                    let c = cost(p);
                    if c < best.0 {
                        best = (c, p);
                    }
                }
            }
        }
        (step, turn) = (step / 10.0, turn / 10.0);
    }
    Some(best.1)
}

/// The root mean square of the range and bearing residuals of `sightings` seen from `pose`:
/// what the sensor's noise looks like in the log.
pub fn residual_sd(sightings: &[LandmarkSighting], pose: Pose) -> (f64, f64) {
    let n = sightings.len().max(1) as f64;
    let (mut r2, mut b2) = (0.0, 0.0);
    for s in sightings {
        let z = RangeBearing::of(pose, s.at);
        r2 += (s.range - z.range).powi(2);
        b2 += angle_diff(s.bearing, z.bearing).powi(2);
    }
    ((r2 / n).sqrt(), (b2 / n).sqrt())
}

/// The points of a run's trajectory, every `every`-th row, for a figure.
pub fn path_points(run: &LogRun, every: usize) -> Vec<(Point, f64)> {
    run.rows.iter().step_by(every.max(1)).map(|r| (r.pose.position(), r.pose.theta)).collect()
}
