//! Q12, localisation: the study's robot knows its pose; a real one estimates it. Set B driven
//! while planning at the study's noise, steering by the truth, dead reckoning, the EKF and the
//! particle filter, the landmark sensor's noise swept (one `gridnav eval` experiment); a figure
//! of one seed steered by the EKF and by dead reckoning; and, given the recorded ds1 log, the
//! three estimators over it.

use super::StudySettings;
use crate::error::Result;
use crate::estimate::log::{DS1_MOTION, DS1_START_SD, LogRun, LogSettings, localise, run_log};
use crate::estimate::{DeadReckoning, Localize};
use crate::eval::stats;
use crate::figure::{EllipseLayer, Figure, Panel, TrajectoryLayer};
use crate::sim::{DriveConfig, DriveMode, drive};
use crate::world::World;
use crate::world::mrclam_log::Log;
use serde::Serialize;

/// The landmark sensor's noise levels, as multiples of ds1's camera (0.05 m, 0.02 rad).
pub const SENSOR_NOISE: [f64; 4] = [0.5, 1.0, 2.0, 4.0];

/// Particles of the report's particle filter: fewer than `gridnav drive`'s 1,000 so that the
/// report stays under a second (on the drives the two differ in RMSE by under a millimetre).
pub const REPORT_PARTICLES: usize = 200;

/// Particles of the particle filter over the recorded log.
pub const LOG_PARTICLES: usize = 1000;

/// The case of the figure.
pub const FIGURE_CASE: &str = "B2";

/// Set B's runs at one localisation and sensor noise, pooled over its cases.
#[derive(Debug, Clone, Serialize)]
pub struct LocalisationRow {
    pub localize: Localize,
    /// The sensor's noise as a multiple of ds1's camera (1 for those that do not look).
    pub sensor_noise: f64,
    pub runs: usize,
    pub reached: usize,
    pub success_ci: [f64; 2],
    /// Runs with any time in an obstacle cell of the true map.
    pub collisions: usize,
    pub collision_ci: [f64; 2],
    /// Runs that stopped believing they stood in the goal cell when they did not.
    pub mislocalised: usize,
    /// The runs' position error RMSE: mean with its interval, and 95th percentile, m.
    pub rmse_m: Option<stats::Spread>,
    /// The median over the runs of each run's mean NEES: a particle filter whose particles
    /// collapse onto a few reports a covariance far too small, and one such run would make a
    /// mean of them meaningless.
    pub median_nees: Option<f64>,
}

/// The three estimators over the recorded ds1 log, from the start fitted to its first sightings.
#[derive(Debug, Clone, Serialize)]
pub struct LogStudy {
    pub odometry_rows: usize,
    pub duration_s: f64,
    pub sightings: usize,
    pub robot_sightings: usize,
    pub start: [f64; 3],
    /// The EKF's sightings whose NIS lies inside the 95 % bound for 2 degrees of freedom.
    pub nis_within_95: f64,
    pub ekf_end: [f64; 2],
    pub pf_end: [f64; 2],
    pub odometry_end: [f64; 2],
    /// How far the particle filter's estimate is from the EKF's over the log: mean, p95, max, m.
    pub pf_from_ekf_m: [f64; 3],
    pub odometry_from_ekf_end_m: f64,
    pub particles: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct LocalisationStudy {
    pub cases: Vec<String>,
    pub mode: DriveMode,
    pub noise: f64,
    pub runs_per_group: u64,
    pub particles: usize,
    /// The camera at sensor noise 1 (the world's, or ds1's).
    pub sensor: crate::control::SensorModel,
    pub rows: Vec<LocalisationRow>,
    pub log: Option<LogStudy>,
}

/// Runs it on `world` with `runs` seeds per group, and (given) over `log`; returns the study and
/// its figures (`q12-localisation`, and `q12-ds1-log` with the log).
pub fn localisation_study(
    world: &World,
    s: &StudySettings,
    runs: u64,
    log: Option<&Log>,
) -> Result<(LocalisationStudy, Vec<(String, Figure)>)> {
    let cases: Vec<String> = super::driving::cases(world, 'B').map(|c| c.name.clone()).collect();
    let mut figures = Vec::new();
    let mut rows = Vec::new();
    let noise = s.drive_noise.v;
    if !cases.is_empty() && !world.landmarks.is_empty() {
        let mut e = super::driving::study_experiment(s, "Q12: localisation", cases.clone());
        e.localize = Localize::ALL.to_vec();
        e.sensor_noise = SENSOR_NOISE.to_vec();
        e.particles = REPORT_PARTICLES;
        e.seeds = runs;
        let plan = e.plan(world.clone(), "the study")?;
        let all = plan.run_all()?;
        let mut keys: Vec<(Localize, f64)> = Vec::new();
        for g in &plan.groups {
            if !keys.contains(&(g.localize, g.sensor_noise)) {
                keys.push((g.localize, g.sensor_noise));
            }
        }
        for (localize, sensor_noise) in keys {
            let of: Vec<&crate::eval::Run> = all
                .iter()
                .filter(|r| {
                    let g = &plan.groups[r.group];
                    g.localize == localize && g.sensor_noise == sensor_noise
                })
                .collect();
            let n = of.len();
            let reached = of.iter().filter(|r| r.reached).count();
            let collisions = of.iter().filter(|r| r.time_in_occupied_s > 0.0).count();
            let rmse: Vec<f64> = of.iter().filter_map(|r| r.localisation_rmse_m).collect();
            let nees: Vec<f64> = of.iter().filter_map(|r| r.mean_nees).collect();
            let (s_lo, s_hi) = stats::wilson(reached, n);
            let (c_lo, c_hi) = stats::wilson(collisions, n);
            rows.push(LocalisationRow {
                localize,
                sensor_noise,
                runs: n,
                reached,
                success_ci: [s_lo, s_hi],
                collisions,
                collision_ci: [c_lo, c_hi],
                mislocalised: of.iter().filter(|r| r.failure == "mislocalised").count(),
                rmse_m: stats::spread(&rmse),
                median_nees: stats::spread(&nees).map(|n| n.median),
            });
        }
        figures.push(("q12-localisation".to_string(), drive_figure(world, s)?));
    }
    let log = match log {
        Some(log) => {
            let (study, figure) = log_study(world, log)?;
            figures.push(("q12-ds1-log".to_string(), figure));
            Some(study)
        }
        None => None,
    };
    let study = LocalisationStudy {
        cases,
        mode: DriveMode::PlanWhileDriving,
        noise,
        runs_per_group: runs,
        particles: REPORT_PARTICLES,
        sensor: world.sensor_model(),
        rows,
        log,
    };
    Ok((study, figures))
}

/// One seed of [`FIGURE_CASE`] driven while planning at the study's noise, steering by the EKF
/// and by dead reckoning.
fn drive_figure(world: &World, s: &StudySettings) -> Result<Figure> {
    let case = super::figure_case(world, FIGURE_CASE)?;
    let problem = case.problem(world)?;
    let spec = *problem.grid.spec();
    let runs: Vec<(String, crate::sim::DriveRun)> = [Localize::Ekf, Localize::Odometry]
        .into_iter()
        .map(|localize| {
            let config = DriveConfig {
                mode: DriveMode::PlanWhileDriving,
                noise: s.drive_noise,
                seed: s.seed,
                localize,
                sensor: world.sensor_model(),
                ..s.drive
            };
            let planner = s.online_planner.build(s.model, s.heuristic, spec, problem.goal, false);
            let run = drive(world, &problem, case.start, planner, s.controller, &config);
            (format!("steering by {}", localize.title()), run)
        })
        .collect();
    let panels = super::panels::side_by_side(world, case, &problem, &runs, 0.4);
    let m = world.sensor_model();
    Ok(Figure::new(
        format!(
            "Q12: {} driven while planning, steering by the EKF and by dead reckoning, speed noise sd {} m/s and rad/s, seed {}",
            case.name, s.drive_noise.v, s.seed
        ),
        panels,
    )
    .with_caption(format!(
        "The camera: landmarks {}-{} m away within {} rad of the heading, each seen at {} % of the steps, noise sd {} m and {} rad. Landmarks: {}.",
        m.range.0,
        m.range.1,
        m.field_of_view,
        100.0 * m.rate,
        m.sd_range,
        m.sd_bearing,
        world.source
    )))
}

/// The EKF, the particle filter and dead reckoning over `log` from the start fitted to its first
/// sightings, with `gridnav localize`'s defaults.
pub fn log_study(world: &World, log: &Log) -> Result<(LogStudy, Figure)> {
    let no_start =
        || crate::error::Error::Figure("the log has no sighting before the robot first moves".into());
    let ekf = localise(log, world.bounds, &LogSettings::default()).ok_or_else(no_start)?;
    let pf_settings =
        LogSettings { estimator: Localize::Pf, particles: LOG_PARTICLES, ..LogSettings::default() };
    let pf = localise(log, world.bounds, &pf_settings).ok_or_else(no_start)?.run;
    let start = ekf.start;
    let ekf = ekf.run;
    let dead = run_log(log, &mut DeadReckoning::new(start, DS1_START_SD, DS1_MOTION));
    let end = |r: &LogRun| r.rows.last().map_or([start.x, start.y], |x| [x.pose.x, x.pose.y]);
    let mut apart: Vec<f64> =
        ekf.rows.iter().zip(&pf.rows).map(|(a, b)| a.pose.position().distance(b.pose.position())).collect();
    let mean = apart.iter().sum::<f64>() / apart.len().max(1) as f64;
    apart.sort_by(f64::total_cmp);
    let (e, d) = (end(&ekf), end(&dead));
    let study = LogStudy {
        odometry_rows: log.odometry.len(),
        duration_s: ekf.rows.last().map_or(0.0, |r| r.t),
        sightings: log.sightings.len(),
        robot_sightings: log.robot_sightings,
        start: [start.x, start.y, start.theta],
        nis_within_95: ekf.nis_within_95(),
        ekf_end: e,
        pf_end: end(&pf),
        odometry_end: d,
        pf_from_ekf_m: [mean, stats::quantile(&apart, 0.95), apart.last().copied().unwrap_or(0.0)],
        odometry_from_ekf_end_m: (e[0] - d[0]).hypot(e[1] - d[1]),
        particles: LOG_PARTICLES,
    };
    let layers = [
        ("dead reckoning", &dead, super::SECOND_TRAJECTORY_COLOUR),
        ("EKF", &ekf, super::TRAJECTORY_COLOUR),
        ("particle filter", &pf, PF_COLOUR),
    ];
    let figure = log_figure(world, "Q12: the estimators over the recorded ds1 log", &layers, ("EKF", &ekf))?;
    Ok((study, figure))
}

/// The particle filter's colour beside the EKF's and dead reckoning's.
pub const PF_COLOUR: &str = "#1565c0";

/// Seconds between the uncertainty ellipses on a log's figure.
pub const LOG_ELLIPSE_EVERY_S: f64 = 30.0;

/// Estimated paths over a log's landmarks (a pose every 25 odometry rows, 3 s), and the 95 %
/// ellipses of one of them every [`LOG_ELLIPSE_EVERY_S`].
pub fn log_figure(
    world: &World,
    title: &str,
    layers: &[(&str, &LogRun, &'static str)],
    ellipses: (&str, &LogRun),
) -> Result<Figure> {
    let spec = crate::grid::GridSpec::new(world.bounds, 0.5)?;
    let grid = crate::grid::OccupancyGrid::filled(spec, crate::grid::CellState::Free);
    let mut panel: Panel =
        Panel::new("estimated paths over the ds1 log", grid).with_landmarks(world.landmark_points());
    for &(name, run, colour) in layers {
        panel = panel.with_trajectory(TrajectoryLayer {
            label: format!("{name}: pose every 25 odometry rows (3 s)"),
            poses: crate::estimate::log::path_points(run, 25),
            colour,
        });
    }
    // The log's rows come at its own irregular times: an ellipse at the first row past each
    // interval.
    let mut next = 0.0;
    let marks = ellipses.1.rows.iter().filter(|r| {
        let due = r.t >= next;
        if due {
            next = r.t + LOG_ELLIPSE_EVERY_S;
        }
        due
    });
    panel = panel.with_ellipses(EllipseLayer {
        label: format!("{}: 95 % ellipse of the position, every {LOG_ELLIPSE_EVERY_S} s", ellipses.0),
        ellipses: marks
            .map(|r| {
                let p = r.covariance;
                (r.pose.position(), [[p[0][0], p[0][1]], [p[1][0], p[1][1]]])
            })
            .collect(),
        colour: super::ESTIMATE_COLOUR,
    });
    Ok(Figure::new(title, vec![panel])
        .with_caption("Landmarks and logs: UTIAS MRCLAM dataset ds1 (Leung et al., IJRR 2011)."))
}
