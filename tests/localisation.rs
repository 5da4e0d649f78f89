//! The estimators against the truth in simulation: the EKF is consistent (its NEES, averaged over
//! seeds at each step, lies in the two-sided 95 % chi-square band for 3 degrees of freedom at 90 %
//! of the steps or more, Bar-Shalom's test) when it knows the noise, and the same test fails when
//! it believes the odometry ten times better than it is; dead reckoning drifts where the EKF does
//! not. And the real ds1 logs parse, with the other robots' sightings counted, not used.

use gridnav::control::{LandmarkSensor, SensorModel};
use gridnav::estimate::{DeadReckoning, Ekf, Estimator, MotionNoise, ParticleFilter, SensorNoise, nees};
use gridnav::geometry::{Pose, Twist};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use statrs::distribution::{ChiSquared, ContinuousCDF};

const DT: f64 = 0.1;
const STEPS: usize = 300;

/// The study's noise on the executed speeds (Q9) and a camera like ds1's.
const SD_V: f64 = 0.02;
const SD_W: f64 = 0.02;
const SENSOR: SensorNoise = SensorNoise { sd_range: 0.05, sd_bearing: 0.02 };

/// One seed's drive round the study's world: the NEES of `make`'s estimator at every step, and
/// its final position error.
fn drive<E: Estimator>(seed: u64, make: impl Fn(Pose) -> E) -> (Vec<f64>, f64) {
    let world = gridnav::world::builtin();
    let landmarks = world.landmark_points();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let gauss = |rng: &mut ChaCha8Rng, sd: f64| Normal::new(0.0, sd).unwrap().sample(rng);
    let mut truth = Pose::new(1.5, -1.0, 0.3);
    // The filter starts where it believes, drawn from its own initial covariance.
    let start = Pose::new(
        truth.x + gauss(&mut rng, 0.02),
        truth.y + gauss(&mut rng, 0.02),
        truth.theta + gauss(&mut rng, 0.02),
    );
    let mut estimator = make(start);
    // ds1's band and field of view (0.5-7.5 m, +-0.54 rad), each landmark in view seen at 30 % of
    // the looks.
    let model =
        SensorModel { sd_range: SENSOR.sd_range, sd_bearing: SENSOR.sd_bearing, ..SensorModel::default() };
    let mut camera = LandmarkSensor::new(model, seed ^ 0x5eed);
    let mut out = Vec::with_capacity(STEPS);
    for step in 0..STEPS {
        // A slow loop, turning one way then the other.
        let u = Twist::new(0.25, if (step / 100) % 2 == 0 { 0.2 } else { -0.15 });
        let executed = Twist::new(u.v + gauss(&mut rng, SD_V), u.omega + gauss(&mut rng, SD_W));
        truth = gridnav::control::motion_model::step(truth, executed, DT);
        estimator.predict(u, DT);
        for (k, z) in camera.look(truth, &landmarks) {
            estimator.update(z, landmarks[k]);
        }
        out.push(nees(truth, estimator.pose(), &estimator.covariance()));
    }
    let error = truth.position().distance(estimator.pose().position());
    (out, error)
}

/// The share of steps whose NEES, averaged over `seeds`, lies in the two-sided 95 % band.
fn share_in_band<E: Estimator>(seeds: u64, make: impl Fn(Pose) -> E + Copy) -> (f64, f64) {
    let runs: Vec<(Vec<f64>, f64)> = (0..seeds).map(|s| drive(s, make)).collect();
    let n = seeds as f64;
    let chi = ChiSquared::new(3.0 * n).unwrap();
    let (lo, hi) = (chi.inverse_cdf(0.025) / n, chi.inverse_cdf(0.975) / n);
    let inside = (0..STEPS)
        .filter(|&k| {
            let mean = runs.iter().map(|(e, _)| e[k]).sum::<f64>() / n;
            (lo..=hi).contains(&mean)
        })
        .count();
    let rmse = (runs.iter().map(|(_, e)| e * e).sum::<f64>() / n).sqrt();
    (inside as f64 / STEPS as f64, rmse)
}

#[test]
fn the_ekf_is_consistent_when_it_knows_the_noise() {
    let ekf = |start| Ekf::new(start, [0.02; 3], MotionNoise::speeds(SD_V, SD_W), SENSOR);
    let (share, rmse) = share_in_band(200, ekf);
    assert!(share >= 0.9, "mean NEES in the 95 % band at {:.1} % of the steps", 100.0 * share);
    assert!(rmse < 0.1, "final position RMSE {rmse:.3} m");
}

#[test]
fn the_consistency_test_fails_on_a_wrong_noise_model() {
    // Believing the odometry ten times better than it is: overconfident, the NEES far above 3.
    let ekf = |start| Ekf::new(start, [0.02; 3], MotionNoise::speeds(SD_V / 10.0, SD_W / 10.0), SENSOR);
    let (share, _) = share_in_band(200, ekf);
    assert!(share < 0.5, "mean NEES in the band at {:.1} % of the steps", 100.0 * share);
}

/// With 1,000 particles the particle filter's final position RMSE is within 20 % of the EKF's.
#[test]
fn the_particle_filter_is_as_good_as_the_ekf_with_a_thousand_particles() {
    let seeds = 40;
    let (_, pf) = share_in_band(seeds, |start| {
        let seed = (start.x.to_bits() ^ start.y.to_bits()).rotate_left(7);
        ParticleFilter::new(start, [0.02; 3], 1000, MotionNoise::speeds(SD_V, SD_W), SENSOR, seed)
    });
    let (_, ekf) =
        share_in_band(seeds, |start| Ekf::new(start, [0.02; 3], MotionNoise::speeds(SD_V, SD_W), SENSOR));
    assert!((pf - ekf).abs() <= 0.2 * ekf, "particle filter {pf:.4} m against the EKF's {ekf:.4} m");
}

#[test]
fn dead_reckoning_drifts_where_the_ekf_does_not() {
    let (_, dead) =
        share_in_band(20, |start| DeadReckoning::new(start, [0.02; 3], MotionNoise::speeds(SD_V, SD_W)));
    let (_, ekf) =
        share_in_band(20, |start| Ekf::new(start, [0.02; 3], MotionNoise::speeds(SD_V, SD_W), SENSOR));
    assert!(dead > 3.0 * ekf, "dead reckoning {dead:.3} m against the EKF's {ekf:.3} m");
}

#[test]
fn the_ds1_logs_parse_with_other_robots_counted_not_used() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/ds1");
    if !dir.exists() {
        assert!(std::env::var("CI").is_err(), "../shared is missing in CI");
        eprintln!("skipped: {} is absent (the data lives in ../shared, not in the repo)", dir.display());
        return;
    }
    let landmarks = gridnav::world::utias::load(&dir.join("ds1_Landmark_Groundtruth.dat")).unwrap();
    let log = gridnav::world::mrclam_log::Log::load(
        &dir.join("ds1_Control.dat"),
        &dir.join("ds1_Measurement.dat"),
        &dir.join("ds1_Barcodes.dat"),
        &landmarks,
    )
    .unwrap();
    let total = log.sightings.len() + log.robot_sightings + log.unknown_sightings;
    assert_eq!(total, 6167, "every sighting row is used or counted");
    assert!(
        log.robot_sightings > 0 && log.sightings.len() > 5000,
        "{} landmark, {} robot",
        log.sightings.len(),
        log.robot_sightings
    );
    let span = log.odometry.last().unwrap().t - log.odometry[0].t;
    assert!((1200.0..1500.0).contains(&span), "about 23 minutes of odometry: {span} s");
    // The camera's band and field of view, as SOURCES.md gives them.
    assert!(log.sightings.iter().all(|s| s.range > 0.9 && s.range < 7.7 && s.bearing.abs() < 0.55));
}

/// Whether ../shared's ds1 log is here; where it is not, says so (and fails in CI).
fn ds1_present() -> bool {
    let here = ds1("ds1_Control.dat").exists();
    if !here {
        assert!(std::env::var("CI").is_err(), "../shared is missing in CI");
        eprintln!("skipped: ../shared/data/ds1 is absent");
    }
    here
}

fn ds1(file: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/ds1").join(file)
}

fn localize(extra: &[&str], out: &std::path::Path) -> std::process::Output {
    let (o, m, b) = (ds1("ds1_Control.dat"), ds1("ds1_Measurement.dat"), ds1("ds1_Barcodes.dat"));
    std::process::Command::new(env!("CARGO_BIN_EXE_gridnav"))
        .args(["localize", "--odometry", o.to_str().unwrap(), "--measurements", m.to_str().unwrap()])
        .args(["--barcodes", b.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap()
}

/// The EKF over the whole real log keeps its innovations consistent and ends metres from where
/// dead reckoning from the same start does; both write their four files.
#[test]
fn the_ekf_follows_the_real_log_where_dead_reckoning_drifts() {
    if !ds1_present() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("gridnav-localize-{}", std::process::id()));
    let read = |sub: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join(sub).join("localize.json")).unwrap()).unwrap()
    };
    for (sub, estimator) in [("ekf", "ekf"), ("odo", "odometry")] {
        let out = localize(&["--estimator", estimator], &dir.join(sub));
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        for f in ["trajectory.csv", "localize.json", "localize.svg", "localize.png"] {
            assert!(dir.join(sub).join(f).exists(), "{sub}/{f}");
        }
    }
    let (ekf, odo) = (read("ekf"), read("odo"));
    let share = ekf["nis_within_95"].as_f64().unwrap();
    assert!((0.9..=0.99).contains(&share), "NIS inside its 95 % bound for {share}");
    assert_eq!(ekf["start_source"], "fitted to the sightings before the robot first moves");
    let end = |v: &serde_json::Value| (v["end"][0].as_f64().unwrap(), v["end"][1].as_f64().unwrap());
    let ((ex, ey), (ox, oy)) = (end(&ekf), end(&odo));
    assert!((ex - ox).hypot(ey - oy) > 3.0, "dead reckoning ends at ({ox}, {oy}), the EKF at ({ex}, {ey})");
    let rows = std::fs::read_to_string(dir.join("ekf/trajectory.csv")).unwrap().lines().count();
    assert_eq!(rows, 1 + ekf["odometry_rows"].as_u64().unwrap() as usize);
    // The particle filter (300 particles here, to keep the test quick) agrees with the EKF over
    // the whole log: 4.1 cm apart on average, 12 cm at the 95th percentile (1,000 particles: 3.5
    // and 11).
    let out = localize(&["--estimator", "pf", "--particles", "300"], &dir.join("pf"));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let path = |sub: &str| -> Vec<(f64, f64)> {
        read(sub)["trajectory"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| (r[1].as_f64().unwrap(), r[2].as_f64().unwrap()))
            .collect()
    };
    let (e, p) = (path("ekf"), path("pf"));
    let mean = e.iter().zip(&p).map(|(a, b)| (a.0 - b.0).hypot(a.1 - b.1)).sum::<f64>() / e.len() as f64;
    assert!(mean < 0.1, "the particle filter is {mean:.3} m from the EKF on average");
    // Spread over the bounds, with no start, the particle filter finds the robot by itself: with
    // 300 particles, seeds 1-3, within 0.1 m of the EKF after 100-136 s of the log, and 4.8-5.3
    // cm from it on average after 120 s.
    let out = localize(&["--estimator", "pf", "--spread", "--particles", "300"], &dir.join("spread"));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(read("spread")["start_source"].as_str().unwrap().contains("spread over the bounds"));
    let times: Vec<f64> =
        read("ekf")["trajectory"].as_array().unwrap().iter().map(|r| r[0].as_f64().unwrap()).collect();
    let late: Vec<f64> = e
        .iter()
        .zip(&path("spread"))
        .zip(&times)
        .filter(|(_, t)| **t >= 150.0)
        .map(|((a, b), _)| (a.0 - b.0).hypot(a.1 - b.1))
        .collect();
    let mean = late.iter().sum::<f64>() / late.len() as f64;
    assert!(mean < 0.1, "spread, the particle filter is {mean:.3} m from the EKF after 150 s");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_malformed_log_line_names_its_file_line_and_field_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("gridnav-localize-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let odometry = dir.join("odo.dat");
    std::fs::write(&odometry, "# t v w\n1.0 0.1 0.0\n0.9 0.1 0.0\n").unwrap();
    let sightings = dir.join("m.dat");
    std::fs::write(&sightings, "1.0 63 2.0 0.1\n").unwrap();
    let barcodes = dir.join("b.dat");
    std::fs::write(&barcodes, "6 63\n").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gridnav"))
        .args([
            "localize",
            "--odometry",
            odometry.to_str().unwrap(),
            "--measurements",
            sightings.to_str().unwrap(),
        ])
        .args(["--barcodes", barcodes.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("odo.dat:3: field `time`: time goes backwards"), "{err}");
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The study's set B on its grid, driven by the EKF (or `localize`) at `noise` in `mode`, one
/// drive per seed.
fn study_drives(
    localize: gridnav::estimate::Localize,
    mode: gridnav::sim::DriveMode,
    noise: f64,
    seeds: u64,
) -> Vec<gridnav::sim::DriveRun> {
    use gridnav::plan::online::DStarLite;
    use gridnav::plan::{CostModel, Heuristic};
    use gridnav::sim::{BatchStart, DriveConfig, NoiseLevels, monte_carlo};
    let world = gridnav::world::builtin();
    let mut runs = Vec::new();
    // Each case its own seeds, so that no two drives share a start's draw or a sensor's.
    for (k, case) in world.cases.iter().filter(|c| c.name.starts_with('B')).enumerate() {
        let seeds = 1000 * k as u64..1000 * k as u64 + seeds;
        let problem = case.problem(&world).unwrap();
        let spec = *problem.grid.spec();
        let model = CostModel::default();
        let begun = BatchStart::new();
        runs.extend(monte_carlo(seeds, |_, seed| {
            let planner = DStarLite::new(model, Heuristic::tightest(&model), spec, problem.goal);
            let config = DriveConfig {
                mode,
                noise: NoiseLevels::speeds(noise, noise),
                seed,
                localize,
                ..DriveConfig::default()
            };
            let controller = gridnav::control::StudyController::default();
            begun.drive(&world, &problem, case.start, planner, controller, &config)
        }));
    }
    runs
}

/// The share of steps at which the NEES averaged over the drives still going (at least 10 of
/// them) lies in the two-sided 95 % band for 3 degrees of freedom.
fn drives_in_band(runs: &[gridnav::sim::DriveRun]) -> f64 {
    let longest = runs.iter().map(|r| r.estimates.len()).max().unwrap_or(0);
    let (mut steps, mut inside) = (0, 0);
    for k in 0..longest {
        let going: Vec<f64> = runs
            .iter()
            .filter(|r| r.estimates.len() > k)
            .map(|r| nees(r.trajectory[k].pose, r.estimates[k].pose, &r.estimates[k].covariance))
            .collect();
        if going.len() < 10 {
            continue;
        }
        let n = going.len() as f64;
        let chi = ChiSquared::new(3.0 * n).unwrap();
        let (lo, hi) = (chi.inverse_cdf(0.025) / n, chi.inverse_cdf(0.975) / n);
        steps += 1;
        if (lo..=hi).contains(&(going.iter().sum::<f64>() / n)) {
            inside += 1;
        }
    }
    inside as f64 / steps.max(1) as f64
}

/// Bar-Shalom's test on the study's own drives: set B followed at the study's Q9 noise (0.02)
/// and driven while planning at its Q10 noise (0.2), the EKF steering, 50 seeds a case (150
/// drives at each step). Measured with 200 a case: 97.2 % and 97.6 % of the steps in the band
/// (per case 84-100 %: B1's first 200 seeds drew starts whose NEES averages 2.76, and the
/// error they leave lasts).
///
/// Following at 0.02 the EKF reaches the goal as often as the truth does. At 0.2 (a speed
/// noise larger than the 0.17 m/s the robot commands) its error is 3.5-5 cm RMSE, half a cell
/// of the 0.1 m grid, and a fifth of its drives stop believing they stand in the goal cell
/// when they do not; dead reckoning almost never gets there.
#[test]
fn the_ekf_is_consistent_on_the_study_drives() {
    use gridnav::estimate::Localize;
    use gridnav::sim::DriveMode;
    let reached = |runs: &[gridnav::sim::DriveRun]| runs.iter().filter(|r| r.reached()).count();
    for (mode, noise) in [(DriveMode::Follow, 0.02), (DriveMode::PlanWhileDriving, 0.2)] {
        let runs = study_drives(Localize::Ekf, mode, noise, 50);
        let share = drives_in_band(&runs);
        let what = format!("{} at {noise}", mode.name());
        assert!(share >= 0.9, "{what}: mean NEES in the band at {:.1} % of the steps", 100.0 * share);
        let (ekf, truth) = (reached(&runs), reached(&study_drives(Localize::Truth, mode, noise, 50)));
        let dead = reached(&study_drives(Localize::Odometry, mode, noise, 50));
        if mode == DriveMode::Follow {
            assert!(ekf + 2 >= truth, "{what}: the EKF reached {ekf}, the truth {truth}");
        }
        assert!(ekf >= 2 * dead && ekf >= 100, "{what}: the EKF reached {ekf} of 150, dead reckoning {dead}");
    }
}

/// With 1,000 particles, the particle filter steering the study's follow drives errs within 20 %
/// of the EKF (RMSE over every step of every drive).
#[test]
fn the_particle_filter_steers_as_well_as_the_ekf() {
    use gridnav::estimate::Localize;
    use gridnav::sim::DriveMode;
    let rmse = |runs: &[gridnav::sim::DriveRun]| {
        let (sum, n) = runs.iter().fold((0.0, 0), |(s, n), r| {
            let e = r.localisation_error().unwrap();
            (s + e.rmse_m * e.rmse_m * r.estimates.len() as f64, n + r.estimates.len())
        });
        (sum / n as f64).sqrt()
    };
    let pf = rmse(&study_drives(Localize::Pf, DriveMode::Follow, 0.02, 10));
    let ekf = rmse(&study_drives(Localize::Ekf, DriveMode::Follow, 0.02, 10));
    assert!((pf - ekf).abs() <= 0.2 * ekf, "particle filter {pf:.4} m against the EKF's {ekf:.4} m");
}

/// The report's Q12 over the real log: the EKF's innovations consistent, the particle filter
/// within a few centimetres of it on average, dead reckoning metres away.
#[test]
fn the_reports_log_section_runs_the_three_estimators() {
    if !ds1_present() {
        return;
    }
    let world = gridnav::world::builtin();
    let log = gridnav::world::mrclam_log::Log::load(
        &ds1("ds1_Control.dat"),
        &ds1("ds1_Measurement.dat"),
        &ds1("ds1_Barcodes.dat"),
        &world.landmarks,
    )
    .unwrap();
    let (study, figure) = gridnav::report::localisation::log_study(&world, &log).unwrap();
    assert!((0.9..=0.99).contains(&study.nis_within_95), "{}", study.nis_within_95);
    assert!(study.pf_from_ekf_m[0] < 0.1, "{:?}", study.pf_from_ekf_m);
    assert!(study.odometry_from_ekf_end_m > 3.0, "{}", study.odometry_from_ekf_end_m);
    assert_eq!(figure.panels[0].trajectories.len(), 3);
    assert!(!figure.panels[0].ellipses[0].ellipses.is_empty());
}
