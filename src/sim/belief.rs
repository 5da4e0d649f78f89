//! The sense and estimate stages: what the robot believes of its pose. Steering by the truth
//! (the study's drives) it knows it; otherwise an [`Estimator`] predicts with the odometry (the
//! command, which the noise on the executed speeds makes wrong) and corrects by the sightings
//! of a seeded [`LandmarkSensor`] looking from the true pose.
//!
//! The estimator starts at the true start drawn within [`START_SD`], and believes the motion
//! noise on the speeds that the drive has (no less than [`MIN_MOTION_SD`], which keeps a
//! particle filter from collapsing at zero noise) and the sensor's. Noise on the pose itself
//! (`NoiseLevels::position`, `heading`) and terrain's slowing are not in its model. Its draws
//! are streams of their own, so a drive that steers by the truth is the run it always was.

use super::DriveConfig;
use crate::control::LandmarkSensor;
use crate::estimate::{Estimate, Estimator, MotionNoise, RangeBearing};
use crate::geometry::{Point, Pose, Twist};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// How well the robot knows its start: standard deviations of x and y (m) and theta (rad).
pub const START_SD: [f64; 3] = [0.02, 0.02, 0.02];

/// The least speed noise an estimator believes, m/s and rad/s.
pub const MIN_MOTION_SD: f64 = 1e-3;

/// The seed of one of a drive's random streams other than the motion noise's (SplitMix64's
/// finaliser over the seed and the stream's number).
fn stream_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

pub(super) enum Belief {
    Truth,
    Estimated(Box<Estimating>),
}

pub(super) struct Estimating {
    estimator: Box<dyn Estimator + Send>,
    /// Whether it looks at landmarks (dead reckoning does not).
    looks: bool,
    sensor: LandmarkSensor,
    landmarks: Vec<Point>,
    seen: Vec<(usize, RangeBearing)>,
    pub start: Estimate,
    pub rows: Vec<Estimate>,
    pub sightings: usize,
    pub rejected: usize,
}

impl Belief {
    /// The belief of a robot starting at the true pose `start` among `landmarks`.
    pub fn new(config: &DriveConfig, start: Pose, landmarks: Vec<Point>) -> Belief {
        let sensor = LandmarkSensor::new(config.sensor, stream_seed(config.seed, 1));
        let mut rng = ChaCha8Rng::seed_from_u64(stream_seed(config.seed, 2));
        let mut draw = |sd: f64| {
            let z: f64 = StandardNormal.sample(&mut rng);
            sd * z
        };
        let believed = Pose::new(
            start.x + draw(START_SD[0]),
            start.y + draw(START_SD[1]),
            start.theta + draw(START_SD[2]),
        );
        let motion =
            MotionNoise::speeds(config.noise.v.max(MIN_MOTION_SD), config.noise.omega.max(MIN_MOTION_SD));
        let estimator = config.localize.estimator(
            believed,
            START_SD,
            motion,
            sensor.noise(),
            crate::estimate::GATE_NIS,
            config.particles,
            stream_seed(config.seed, 3),
        );
        match estimator {
            None => Belief::Truth,
            Some(estimator) => {
                let start = Estimate { pose: estimator.pose(), covariance: estimator.covariance() };
                Belief::Estimated(Box::new(Estimating {
                    estimator,
                    looks: config.localize.sees_landmarks(),
                    sensor,
                    landmarks,
                    seen: Vec::new(),
                    start,
                    rows: Vec::new(),
                    sightings: 0,
                    rejected: 0,
                }))
            }
        }
    }

    /// The pose the robot steers by, its true pose being `truth`.
    pub fn pose(&self, truth: Pose) -> Pose {
        match self {
            Belief::Truth => truth,
            Belief::Estimated(e) => e.estimator.pose(),
        }
    }

    /// How deep inside the goal cell the robot must believe it stands before it believes it has
    /// arrived, m: twice the standard deviation of its position along its least certain axis
    /// (0 for the truth), so that an estimate a centimetre off at the cell's edge does not stop
    /// it a centimetre short.
    pub fn arrival_margin(&self) -> f64 {
        match self {
            Belief::Truth => 0.0,
            Belief::Estimated(e) => {
                let p = e.estimator.covariance();
                let (a, b, c) = (p[0][0], p[0][1], p[1][1]);
                let largest = (a + c) / 2.0 + ((a - c) * (a - c) / 4.0 + b * b).sqrt();
                2.0 * largest.max(0.0).sqrt()
            }
        }
    }

    /// Sense: the landmarks in view from the true pose, seen at this look.
    pub fn sense(&mut self, truth: Pose) {
        if let Belief::Estimated(e) = self
            && e.looks
        {
            e.sensor.look_into(truth, &e.landmarks, &mut e.seen);
        }
    }

    /// Estimate: predict by the command held for `dt`, then correct by what was sensed.
    pub fn estimate(&mut self, command: Twist, dt: f64) {
        let Belief::Estimated(e) = self else { return };
        e.estimator.predict(command, dt);
        for &(k, z) in &e.seen {
            e.sightings += 1;
            if !e.estimator.update(z, e.landmarks[k]).accepted {
                e.rejected += 1;
            }
        }
        e.seen.clear();
        e.rows.push(Estimate { pose: e.estimator.pose(), covariance: e.estimator.covariance() });
    }
}
