//! `gridnav localize`: an estimator over a recorded MRCLAM log (odometry and landmark sightings),
//! written as a trajectory (CSV and JSON), its innovation statistics, and a figure.

use anyhow::{Context, Result};
use gridnav::estimate::log::{
    DS1_MOTION, DS1_SENSOR, Localised, LogRun, LogSettings, localise, residual_sd, run_log,
};
use gridnav::estimate::{DeadReckoning, Localize, MotionNoise, SensorNoise};
use gridnav::geometry::Pose;
use gridnav::world::mrclam_log::Log;
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum EstimatorArg {
    /// An EKF with known correspondences (Probabilistic Robotics, Table 7.2).
    Ekf,
    /// A particle filter (Monte Carlo localisation, Table 8.2), seeded.
    Pf,
    /// Dead reckoning: the odometry alone.
    Odometry,
}

#[derive(clap::Args, Debug)]
pub struct LocalizeArgs {
    /// The odometry log (`time v omega`, ds1_Control.dat).
    #[arg(long, value_name = "FILE")]
    odometry: PathBuf,
    /// The sightings (`time barcode range bearing`, ds1_Measurement.dat).
    #[arg(long, value_name = "FILE")]
    measurements: PathBuf,
    /// Which barcode each subject wears (ds1_Barcodes.dat).
    #[arg(long, value_name = "FILE")]
    barcodes: PathBuf,
    /// The landmarks' positions (ds1_Landmark_Groundtruth.dat). Default: the built-in ds1 world's.
    #[arg(long, value_name = "FILE")]
    landmarks: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = EstimatorArg::Ekf)]
    estimator: EstimatorArg,
    /// The start pose, m and rad. Default: the pose that best explains the sightings made before
    /// the robot first moves (the first 10 s of them).
    #[arg(long, value_name = "X,Y,THETA", value_parser = parse_pose, allow_hyphen_values = true)]
    start: Option<Pose>,
    /// Standard deviation of the noise on the odometry's v, m/s. With --sd-w, the least that keeps
    /// the EKF's innovations consistent over ds1 (NIS inside its 95 % bound for 95.3 % of the
    /// sightings; 0.05 and 0.1 read 82 %, overconfident).
    #[arg(long, default_value_t = DS1_MOTION.sd_v, value_parser = super::parse_positive)]
    sd_v: f64,
    /// Standard deviation of the noise on the odometry's omega, rad/s.
    #[arg(long, default_value_t = DS1_MOTION.sd_omega, value_parser = super::parse_positive)]
    sd_w: f64,
    /// Standard deviation of a sighting's range, m: the residuals of ds1's first sightings, the
    /// robot standing still at the fitted start, are 0.12 m.
    #[arg(long, default_value_t = DS1_SENSOR.sd_range, value_parser = super::parse_positive)]
    sd_range: f64,
    /// Standard deviation of a sighting's bearing, rad: the standing residuals are 0.006 rad,
    /// but a sighting's time and the odometry's differ by up to a row (0.12 s) while the robot
    /// turns (0.02 gives 94.1 % of the NIS inside the bound, 0.05 95.3 %).
    #[arg(long, default_value_t = DS1_SENSOR.sd_bearing, value_parser = super::parse_positive)]
    sd_bearing: f64,
    /// Sightings whose normalised innovation squared exceeds this are rejected as outliers
    /// (chi-square with 2 degrees of freedom: 13.8 is its 0.999 point). Default: none rejected:
    /// on ds1 a gate of 13.8 or 18.4 locks the filter out once it is briefly overconfident (2,190
    /// to 2,735 of 5,114 sightings rejected, the track lost); 30 rejects 3.
    #[arg(long, value_name = "NIS")]
    gate: Option<f64>,
    /// The particle filter without a start: its particles spread over the world's bounds at
    /// first, headings uniform, to find the robot from the sightings alone.
    #[arg(long, conflicts_with = "start")]
    spread: bool,
    /// Particles of the particle filter.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(1..))]
    particles: u32,
    /// Seed of the particle filter.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Directory to write `trajectory.csv`, `localize.json` and `localize.png`/`.svg` into.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

fn parse_pose(s: &str) -> Result<Pose, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("expected X,Y,THETA (metres, metres, radians), got `{s}`"))?;
    match v.as_slice() {
        [x, y, t] if v.iter().all(|a| a.is_finite()) => Ok(Pose::new(*x, *y, *t)),
        _ => Err(format!("expected three finite numbers X,Y,THETA, got `{s}`")),
    }
}

pub fn run(a: LocalizeArgs) -> Result<ExitCode> {
    let world = gridnav::world::builtin();
    let landmarks = match &a.landmarks {
        Some(p) => gridnav::world::utias::load(p)?,
        None => world.landmarks.clone(),
    };
    let log = Log::load(&a.odometry, &a.measurements, &a.barcodes, &landmarks)?;
    let settings = LogSettings {
        estimator: match a.estimator {
            EstimatorArg::Ekf => Localize::Ekf,
            EstimatorArg::Pf => Localize::Pf,
            EstimatorArg::Odometry => Localize::Odometry,
        },
        start: a.start,
        motion: MotionNoise::speeds(a.sd_v, a.sd_w),
        sensor: SensorNoise { sd_range: a.sd_range, sd_bearing: a.sd_bearing },
        gate: a.gate,
        particles: a.particles as usize,
        seed: a.seed,
        spread: a.spread,
    };
    if a.spread && a.estimator != EstimatorArg::Pf {
        return Err(super::usage("--spread spreads a particle filter's particles: give --estimator pf"));
    }
    let Localised { run, start, start_source, standing, estimator: name } =
        localise(&log, world.bounds, &settings)
            .context("no sighting before the robot first moves: give --start X,Y,THETA")?;
    let (residual_range, residual_bearing) = residual_sd(&standing, start);
    let mut csv = String::from("t,x,y,theta,var_x,cov_xy,cov_xtheta,var_y,cov_ytheta,var_theta\n");
    for r in &run.rows {
        let p = r.covariance;
        csv += &format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            r.t, r.pose.x, r.pose.y, r.pose.theta, p[0][0], p[0][1], p[0][2], p[1][1], p[1][2], p[2][2]
        );
    }
    let last = run.rows.last().map(|r| r.pose).unwrap_or(start);
    let summary = json!({
        "estimator": name,
        "start": [start.x, start.y, start.theta],
        "start_source": start_source,
        "standing_sightings": standing.len(),
        "standing_residual_sd": { "range_m": residual_range, "bearing_rad": residual_bearing },
        "noise": { "sd_v": a.sd_v, "sd_w": a.sd_w, "sd_range": a.sd_range, "sd_bearing": a.sd_bearing },
        "duration_s": run.rows.last().map_or(0.0, |r| r.t),
        "odometry_rows": log.odometry.len(),
        "sightings_used": log.sightings.len(),
        "robot_sightings_skipped": log.robot_sightings,
        "unknown_sightings_skipped": log.unknown_sightings,
        "nis_measured": run.nis.len(),
        "nis_within_95": (!run.nis.is_empty()).then(|| run.nis_within_95()),
        "rejected_outliers": run.rejected,
        "end": [last.x, last.y, last.theta],
        "trajectory": run.rows.iter().map(|r| json!([r.t, r.pose.x, r.pose.y, r.pose.theta, r.covariance])).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string(&summary)?;
    let figure = figure(&world, &log, &run, start, name)?;
    let (svg, png) = (figure.to_svg(), figure.to_png()?);
    gridnav::output::ensure_dir(&a.out)?;
    let paths = ["trajectory.csv", "localize.json", "localize.svg", "localize.png"].map(|f| a.out.join(f));
    let bytes: [&[u8]; 4] = [csv.as_bytes(), text.as_bytes(), svg.as_bytes(), &png];
    let files: Vec<(&std::path::Path, &[u8])> = paths.iter().map(|p| p.as_path()).zip(bytes).collect();
    gridnav::output::write_all_atomic(&files)?;
    let innovations = if run.nis.is_empty() {
        "no innovation statistics (the estimator has none)".to_string()
    } else {
        format!(
            "NIS within the 95 % bound for {:.1} % of {} sightings, {} rejected",
            100.0 * run.nis_within_95(),
            run.nis.len(),
            run.rejected
        )
    };
    println!(
        "{name}: {} odometry rows over {:.1} s, {} sightings used ({} of other robots and {} unknown skipped); start ({:.3}, {:.3}, {:.3}) {start_source}; {innovations}; ends at ({:.2}, {:.2}); wrote {}",
        log.odometry.len(),
        run.rows.last().map_or(0.0, |r| r.t),
        log.sightings.len(),
        log.robot_sightings,
        log.unknown_sightings,
        start.x,
        start.y,
        start.theta,
        last.x,
        last.y,
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The estimated path over the landmarks, with dead reckoning from the same start beside it.
fn figure(
    world: &gridnav::world::World,
    log: &Log,
    run: &LogRun,
    start: Pose,
    name: &str,
) -> Result<gridnav::figure::Figure> {
    let dead;
    let mut layers = Vec::new();
    if name != "odometry" {
        dead = run_log(log, &mut DeadReckoning::new(start, [0.0; 3], MotionNoise::default()));
        layers.push(("dead reckoning from the same start", &dead, gridnav::report::SECOND_TRAJECTORY_COLOUR));
    }
    layers.push((name, run, gridnav::report::TRAJECTORY_COLOUR));
    Ok(gridnav::report::localisation::log_figure(
        world,
        &format!("Localisation on the UTIAS MRCLAM ds1 log ({name})"),
        &layers,
        (name, run),
    )?)
}
