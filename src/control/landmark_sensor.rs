//! A camera that sees landmarks: range and bearing to each one within a range band and a field
//! of view, with Gaussian noise, each seen at a given rate; seeded, like the motion noise, so a
//! seed gives the same sightings on every machine.

use crate::estimate::RangeBearing;
use crate::geometry::{Point, Pose};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// What the sensor sees and how well. Defaults from the ds1 log: its camera saw landmarks from
/// 0.99 to 7.63 m away, within 0.54 rad of the heading.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorModel {
    /// The nearest and farthest a landmark is seen, m.
    pub range: (f64, f64),
    /// The largest |bearing| seen, rad.
    pub field_of_view: f64,
    /// Standard deviation of the range, m.
    pub sd_range: f64,
    /// Standard deviation of the bearing, rad.
    pub sd_bearing: f64,
    /// The chance that a landmark in view is seen at one look.
    pub rate: f64,
}

impl Default for SensorModel {
    fn default() -> Self {
        SensorModel { range: (0.5, 7.5), field_of_view: 0.54, sd_range: 0.05, sd_bearing: 0.02, rate: 0.3 }
    }
}

impl SensorModel {
    /// Checks the model: the field that is wrong and why.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let (lo, hi) = self.range;
        if !(lo.is_finite() && lo >= 0.0) {
            return Err(("min_range", format!("the nearest range seen must be finite and >= 0 m, got {lo}")));
        }
        if !(hi.is_finite() && hi > lo) {
            return Err((
                "max_range",
                format!("the farthest range seen must be finite and above min_range {lo} m, got {hi}"),
            ));
        }
        if !(self.field_of_view.is_finite() && self.field_of_view > 0.0) {
            return Err((
                "field_of_view",
                format!("the field of view must be finite and > 0 rad, got {}", self.field_of_view),
            ));
        }
        for (field, v) in [("sd_range", self.sd_range), ("sd_bearing", self.sd_bearing)] {
            if !(v.is_finite() && v > 0.0) {
                return Err((
                    field,
                    format!("{field} must be finite and > 0 (the estimators divide by it), got {v}"),
                ));
            }
        }
        if !(self.rate > 0.0 && self.rate <= 1.0) {
            return Err(("rate", format!("the sighting rate is a probability in (0, 1], got {}", self.rate)));
        }
        Ok(())
    }
}

/// A seeded [`SensorModel`].
#[derive(Debug, Clone)]
pub struct LandmarkSensor {
    pub model: SensorModel,
    rng: ChaCha8Rng,
}

impl LandmarkSensor {
    pub fn new(model: SensorModel, seed: u64) -> Self {
        LandmarkSensor { model, rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    /// Whether a landmark `z` away (noise-free) is in view.
    pub fn in_view(&self, z: RangeBearing) -> bool {
        let m = &self.model;
        z.range >= m.range.0 && z.range <= m.range.1 && z.bearing.abs() <= m.field_of_view
    }

    /// One look from the true `pose`: for each landmark in view and seen at this look, its index
    /// and the noisy sighting.
    pub fn look(&mut self, pose: Pose, landmarks: &[Point]) -> Vec<(usize, RangeBearing)> {
        let mut seen = Vec::new();
        self.look_into(pose, landmarks, &mut seen);
        seen
    }

    /// [`look`](Self::look) into `seen` (cleared first), which a drive keeps from step to step.
    pub fn look_into(&mut self, pose: Pose, landmarks: &[Point], seen: &mut Vec<(usize, RangeBearing)>) {
        seen.clear();
        // A cheap test first, with a margin, so that only landmarks near the view pay for a
        // bearing (an arctangent and a wrap, three more calls); the exact test decides.
        let m = self.model;
        let (lo, hi) = ((m.range.0 - 1e-6).max(0.0), m.range.1 + 1e-6);
        let (sin, cos) = pose.theta.sin_cos();
        let edge = m.field_of_view.min(std::f64::consts::PI).cos() - 1e-6;
        for (k, &lm) in landmarks.iter().enumerate() {
            let (dx, dy) = (lm.x - pose.x, lm.y - pose.y);
            let r2 = dx * dx + dy * dy;
            if r2 < lo * lo || r2 > hi * hi || dx * cos + dy * sin < edge * r2.sqrt() {
                continue;
            }
            let z = RangeBearing::of(pose, lm);
            if !self.in_view(z) || self.rng.random::<f64>() >= self.model.rate {
                continue;
            }
            let (nr, nb): (f64, f64) =
                (StandardNormal.sample(&mut self.rng), StandardNormal.sample(&mut self.rng));
            seen.push((
                k,
                RangeBearing {
                    range: z.range + self.model.sd_range * nr,
                    bearing: crate::geometry::wrap_angle(z.bearing + self.model.sd_bearing * nb),
                },
            ));
        }
    }

    /// The sensor's noise, as an estimator should believe it.
    pub fn noise(&self) -> crate::estimate::SensorNoise {
        crate::estimate::SensorNoise { sd_range: self.model.sd_range, sd_bearing: self.model.sd_bearing }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_sees_only_what_is_in_its_band_and_field_of_view() {
        let model = SensorModel { rate: 1.0, sd_range: 0.0, sd_bearing: 0.0, ..SensorModel::default() };
        let mut s = LandmarkSensor::new(model, 1);
        let pose = Pose::new(0.0, 0.0, 0.0);
        // Ahead at 2 m, too close, too far, behind, and just outside the field of view.
        let landmarks = [
            Point::new(2.0, 0.0),
            Point::new(0.2, 0.0),
            Point::new(9.0, 0.0),
            Point::new(-2.0, 0.0),
            Point::new(2.0, 1.3),
        ];
        let seen = s.look(pose, &landmarks);
        assert_eq!(seen.iter().map(|(k, _)| *k).collect::<Vec<_>>(), [0]);
        assert_eq!(seen[0].1, RangeBearing { range: 2.0, bearing: 0.0 });
    }

    /// The quick test before the bearing never changes what is seen: the same sightings, draw
    /// for draw, as testing every landmark exactly.
    #[test]
    fn the_quick_test_sees_what_the_exact_one_sees() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let landmarks: Vec<Point> =
            (0..40).map(|_| Point::new(rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0))).collect();
        let (mut quick, mut exact) =
            (LandmarkSensor::new(SensorModel::default(), 9), LandmarkSensor::new(SensorModel::default(), 9));
        let mut seen = Vec::new();
        for _ in 0..5000 {
            let pose = Pose::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-4.0..4.0),
            );
            quick.look_into(pose, &landmarks, &mut seen);
            let mut naive = Vec::new();
            for (k, &m) in landmarks.iter().enumerate() {
                let z = RangeBearing::of(pose, m);
                if !exact.in_view(z) || exact.rng.random::<f64>() >= exact.model.rate {
                    continue;
                }
                let (nr, nb): (f64, f64) =
                    (StandardNormal.sample(&mut exact.rng), StandardNormal.sample(&mut exact.rng));
                let b = crate::geometry::wrap_angle(z.bearing + exact.model.sd_bearing * nb);
                naive.push((k, RangeBearing { range: z.range + exact.model.sd_range * nr, bearing: b }));
            }
            assert_eq!(seen, naive);
        }
    }

    #[test]
    fn its_rate_and_noise_are_as_asked() {
        let mut s = LandmarkSensor::new(SensorModel::default(), 7);
        let pose = Pose::new(0.0, 0.0, 0.0);
        let m = [Point::new(3.0, 0.0)];
        let looks: Vec<_> = (0..20_000).map(|_| s.look(pose, &m)).collect();
        let seen: Vec<f64> = looks.iter().flatten().map(|(_, z)| z.range - 3.0).collect();
        let rate = seen.len() as f64 / looks.len() as f64;
        assert!((rate - 0.3).abs() < 0.02, "{rate}");
        let sd = (seen.iter().map(|e| e * e).sum::<f64>() / seen.len() as f64).sqrt();
        assert!((sd - 0.05).abs() < 0.003, "{sd}");
    }
}
