//! `gridnav drive`: plan and drive a case with the controller, with seeded noise; one run, or a
//! batch of seeds summarised.

use super::{
    CaseArgs, EndpointArgs, OnlineArgs, OutputArgs, SearchArgs, WorldArgs, parse_non_negative,
    parse_positive, usage,
};
use anyhow::Result;
use clap::ValueEnum;
use gridnav::control::{Limits, SensorModel, StudyController, StudyGains};
use gridnav::error::PlanError;
use gridnav::figure::Figure;
use gridnav::plan::online::PlannerPool;
use gridnav::sim::{
    BatchStart, DriveConfig, DriveFailure, DriveMode, DriveRun, NoiseLevels, drive, monte_carlo, summarise,
};
use gridnav::world::Case;
use serde_json::{Value, json};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct DriveArgs {
    #[command(flatten)]
    world: WorldArgs,
    #[command(flatten)]
    case: CaseArgs,
    #[command(flatten)]
    search: SearchArgs,
    #[command(flatten)]
    online: OnlineArgs,
    #[command(flatten)]
    control: ControlArgs,
    #[command(flatten)]
    sim: SimArgs,
    /// `follow`: plan first (online A*, perfect motion), then drive the path. `plan-while-driving`:
    /// replan from the cell the robot is actually in, on entering a cell or reaching a waypoint.
    #[arg(long, value_enum, default_value = "plan-while-driving")]
    mode: ModeArg,
    /// `study`: the study's two P-laws toward the next cell centre. `pursuit`: regulated pure
    /// pursuit along the path thinned by line of sight, turning in place and slowing before
    /// obstacles (its parameters are gridnav's defaults; the limits are this command's).
    #[arg(long, value_enum, default_value = "study")]
    controller: ControllerArg,
    /// Run this many seeds (from --seed on) and print their summary instead of one run.
    #[arg(long, value_name = "N")]
    runs: Option<u64>,
    /// Write a replay of the drive: one self-contained HTML page (open it in a browser).
    #[arg(long, value_name = "FILE", conflicts_with = "runs")]
    html: Option<std::path::PathBuf>,
    #[command(flatten)]
    endpoints: EndpointArgs,
    #[command(flatten)]
    output: OutputArgs,
}

#[derive(ValueEnum, Debug, Clone, Copy)]
enum ControllerArg {
    Study,
    Pursuit,
}

#[derive(ValueEnum, Debug, Clone, Copy)]
enum LearnArg {
    Known,
    Sense,
    Drive,
    Never,
}

#[derive(ValueEnum, Debug, Clone, Copy)]
enum ModeArg {
    Follow,
    PlanWhileDriving,
}

/// The study's controller: gains, biases and limits.
#[derive(clap::Args, Debug, Clone)]
pub struct ControlArgs {
    /// Speed per metre of distance error, 1/s.
    #[arg(long, default_value_t = StudyGains::default().kv, allow_hyphen_values = true)]
    kv: f64,
    /// Speed bias, m/s.
    #[arg(long, default_value_t = StudyGains::default().v0, allow_hyphen_values = true)]
    v0: f64,
    /// Turn rate per radian of heading error, 1/s.
    #[arg(long, default_value_t = StudyGains::default().kw, allow_hyphen_values = true)]
    kw: f64,
    /// Turn-rate bias, rad/s.
    #[arg(long, default_value_t = StudyGains::default().w0, allow_hyphen_values = true)]
    w0: f64,
    /// Largest |dv/dt|, m/s^2.
    #[arg(long, default_value_t = Limits::default().dv_max, value_parser = parse_positive)]
    dv_max: f64,
    /// Largest |domega/dt|, rad/s^2.
    #[arg(long, default_value_t = Limits::default().domega_max, value_parser = parse_positive)]
    dw_max: f64,
    /// Largest |v|, m/s.
    #[arg(long, default_value_t = Limits::default().v_max, value_parser = parse_positive)]
    v_max: f64,
    /// Largest |omega|, rad/s.
    #[arg(long, default_value_t = Limits::default().omega_max, value_parser = parse_positive)]
    w_max: f64,
}

impl ControlArgs {
    pub fn controller(&self) -> Result<StudyController> {
        for (name, v) in [("--kv", self.kv), ("--v0", self.v0), ("--kw", self.kw), ("--w0", self.w0)] {
            if !v.is_finite() {
                return Err(usage(format!("{name} must be a finite number")));
            }
        }
        let gains = StudyGains { kv: self.kv, v0: self.v0, kw: self.kw, w0: self.w0 };
        let limits =
            Limits { v_max: self.v_max, omega_max: self.w_max, dv_max: self.dv_max, domega_max: self.dw_max };
        Ok(StudyController::new(gains, limits))
    }
}

use gridnav::sim::MAX_DRIVE_STEPS;

/// Simulation: time step, time limit, noise, seed.
#[derive(clap::Args, Debug, Clone)]
pub struct SimArgs {
    /// Control period, s.
    #[arg(long, default_value_t = DriveConfig::default().dt, value_parser = parse_positive)]
    dt: f64,
    /// Simulated time before giving up, s [default: the larger of 300 s and 20 s per metre of
    /// the first plan, i.e. an average of a tenth of the default top speed].
    #[arg(long, value_parser = parse_positive)]
    max_time: Option<f64>,
    /// Waypoint radius as a fraction of the cell size, and at least 0.075 m (smaller circles, on
    /// maps of 3-5 cm cells and at the fine grid's corners, the study controller orbits).
    #[arg(long, default_value_t = DriveConfig::default().waypoint_radius_cells, value_parser = parse_positive)]
    waypoint_radius: f64,
    /// Initial heading, rad [default: facing the first waypoint].
    #[arg(long, allow_hyphen_values = true)]
    theta0: Option<f64>,
    /// Standard deviation of the noise on the executed v, m/s.
    #[arg(long, default_value_t = 0.0, value_parser = parse_non_negative)]
    noise_v: f64,
    /// Standard deviation of the noise on the executed omega, rad/s.
    #[arg(long, default_value_t = 0.0, value_parser = parse_non_negative)]
    noise_w: f64,
    /// Standard deviation of the noise on x and y after each step, m.
    #[arg(long, default_value_t = 0.0, value_parser = parse_non_negative)]
    noise_xy: f64,
    /// Standard deviation of the noise on theta after each step, rad.
    #[arg(long, default_value_t = 0.0, value_parser = parse_non_negative)]
    noise_theta: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// How the robot learns a world's terrain costs: `known` before it starts, by `sense`-ing
    /// them as obstacles are, only by `drive`-ing over them (plan while driving), or `never`.
    #[arg(long, value_enum, default_value = "sense")]
    learn_terrain: LearnArg,
    /// Time closer than this to a landmark is reported as `time_near_landmarks_s`, m.
    #[arg(long, default_value_t = DriveConfig::default().safety_radius_m, value_parser = parse_non_negative)]
    safety_radius: f64,
    /// What the controller and the planner read as the robot's pose: the `truth` (the study),
    /// or an estimate from the commanded speeds alone (`odometry`, dead reckoning) or with the
    /// landmarks the sensor sees (`ekf`, `pf`: a particle filter). The true pose scores the run.
    #[arg(long, value_enum, default_value = "truth")]
    localize: LocalizeArg,
    #[command(flatten)]
    sensor: SensorArgs,
}

#[derive(ValueEnum, Debug, Clone, Copy)]
pub enum LocalizeArg {
    Truth,
    Odometry,
    Ekf,
    Pf,
}

impl LocalizeArg {
    pub fn localize(self) -> gridnav::estimate::Localize {
        use gridnav::estimate::Localize;
        match self {
            LocalizeArg::Truth => Localize::Truth,
            LocalizeArg::Odometry => Localize::Odometry,
            LocalizeArg::Ekf => Localize::Ekf,
            LocalizeArg::Pf => Localize::Pf,
        }
    }
}

/// The landmark sensor a localising drive sees by: the world's (a scenario's `[sensor]`), or
/// ds1's camera; each flag given replaces one of its values.
#[derive(clap::Args, Debug, Clone)]
pub struct SensorArgs {
    /// Nearest a landmark is seen, m [default: the world's, or ds1's 0.5].
    #[arg(long, value_parser = parse_non_negative)]
    sensor_min_range: Option<f64>,
    /// Farthest a landmark is seen, m [default: the world's, or ds1's 7.5].
    #[arg(long, value_parser = parse_positive)]
    sensor_max_range: Option<f64>,
    /// Largest |bearing| seen, rad [default: the world's, or ds1's 0.54].
    #[arg(long, value_parser = parse_positive)]
    sensor_fov: Option<f64>,
    /// Standard deviation of a sighting's range, m [default: the world's, or ds1's 0.05].
    #[arg(long, value_parser = parse_positive)]
    sensor_sd_range: Option<f64>,
    /// Standard deviation of a sighting's bearing, rad [default: the world's, or ds1's 0.02].
    #[arg(long, value_parser = parse_positive)]
    sensor_sd_bearing: Option<f64>,
    /// The chance that a landmark in view is seen at one control step [default: the world's,
    /// or ds1's 0.3].
    #[arg(long, value_parser = parse_positive)]
    sensor_rate: Option<f64>,
    /// Particles of the particle filter (`--localize pf`).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    particles: u32,
}

impl SensorArgs {
    /// `base` with the flags given in place of its values.
    pub fn model(&self, base: SensorModel) -> Result<SensorModel> {
        let m = SensorModel {
            range: (
                self.sensor_min_range.unwrap_or(base.range.0),
                self.sensor_max_range.unwrap_or(base.range.1),
            ),
            field_of_view: self.sensor_fov.unwrap_or(base.field_of_view),
            sd_range: self.sensor_sd_range.unwrap_or(base.sd_range),
            sd_bearing: self.sensor_sd_bearing.unwrap_or(base.sd_bearing),
            rate: self.sensor_rate.unwrap_or(base.rate),
        };
        m.check().map_err(|(field, message)| {
            let flag = match field {
                "min_range" => "--sensor-min-range",
                "max_range" => "--sensor-max-range",
                "field_of_view" => "--sensor-fov",
                "sd_range" => "--sensor-sd-range",
                "sd_bearing" => "--sensor-sd-bearing",
                _ => "--sensor-rate",
            };
            usage(format!("{flag}: {message}"))
        })?;
        Ok(m)
    }
}

impl SimArgs {
    pub fn config(&self, mode: DriveMode, sense_radius: u32, sensor: SensorModel) -> Result<DriveConfig> {
        let max_time = self.max_time.unwrap_or(gridnav::sim::DEFAULT_MAX_TIME_S);
        let steps = max_time / self.dt;
        if steps > MAX_DRIVE_STEPS as f64 {
            return Err(usage(format!(
                "--max-time {max_time} s at --dt {} s would be {steps:.3e} steps; at most {MAX_DRIVE_STEPS}",
                self.dt
            )));
        }
        if let Some(t) = self.theta0
            && !t.is_finite()
        {
            return Err(usage("--theta0 must be finite"));
        }
        Ok(DriveConfig {
            mode,
            dt: self.dt,
            max_time_s: self.max_time,
            waypoint_radius_cells: self.waypoint_radius,
            min_waypoint_radius_m: DriveConfig::default().min_waypoint_radius_m,
            theta0: self.theta0,
            noise: NoiseLevels {
                v: self.noise_v,
                omega: self.noise_w,
                position: self.noise_xy,
                heading: self.noise_theta,
            },
            seed: self.seed,
            sense_radius,
            safety_radius_m: self.safety_radius,
            record: false,
            terrain: match self.learn_terrain {
                LearnArg::Known => gridnav::sim::TerrainKnowledge::Known,
                LearnArg::Sense => gridnav::sim::TerrainKnowledge::Sensed,
                LearnArg::Drive => gridnav::sim::TerrainKnowledge::Driven,
                LearnArg::Never => gridnav::sim::TerrainKnowledge::Blind,
            },
            localize: self.localize.localize(),
            sensor: self.sensor.model(sensor)?,
            particles: self.sensor.particles as usize,
        })
    }
}

/// A drive as JSON: the metrics, the cells, and one row per step `[t, x, y, theta, v, w]`.
pub fn run_json(run: &DriveRun) -> Value {
    let c = |c: &gridnav::grid::Cell| json!([c.col, c.row]);
    json!({
        "reached": run.reached(),
        "failure": run.failure.as_ref().map(|f| f.to_string()),
        "time_s": run.time_s(),
        "steps": run.steps(),
        "distance_m": run.distance_m,
        "replans": run.replans,
        "recoveries": run.recoveries,
        "expanded": run.expanded,
        "min_clearance_m": run.min_clearance_m,
        "time_in_occupied_s": run.time_in_occupied_s,
        "time_in_landmark_cells_s": run.time_in_landmark_cells_s,
        "time_on_terrain_s": run.time_on_terrain_s,
        "max_time_s": run.max_time_s,
        "time_near_landmarks_s": run.time_near_landmarks_s,
        "start_pose": [run.start.x, run.start.y, run.start.theta],
        "planned": run.planned.iter().map(c).collect::<Vec<_>>(),
        "cells": run.cells.iter().map(c).collect::<Vec<_>>(),
        "trajectory": run.trajectory.iter().map(|r| json!([r.t, r.pose.x, r.pose.y, r.pose.theta, r.command.v, r.command.omega])).collect::<Vec<_>>(),
        "localize": run.localize.name(),
        "localisation_error": run.localisation_error(),
        "sightings": run.sightings,
        "sightings_rejected": run.sightings_rejected,
        // When localising: the belief after each step, [x, y, theta, var x, cov xy, var y, var theta].
        "estimates": (!run.estimates.is_empty()).then(|| run.estimates.iter().map(|e| {
            let p = &e.covariance;
            json!([e.pose.x, e.pose.y, e.pose.theta, p[0][0], p[0][1], p[1][1], p[2][2]])
        }).collect::<Vec<_>>()),
        // Recorded drives (--html): every plan, with how many cells were first seen before it.
        "plans": (!run.log.is_empty()).then(|| run.log.iter().map(|e| json!({
            "step": e.step,
            "cell": c(&e.made.cell),
            "sensed": e.made.sensed.len(),
            "plan_cost": e.made.plan_cost.is_finite().then_some(e.made.plan_cost),
            "expanded": e.made.expanded,
        })).collect::<Vec<_>>()),
    })
}

pub fn run(a: DriveArgs) -> Result<ExitCode> {
    let world = a.world.world()?;
    let case = a.case.case(&world)?;
    let model = a.search.model()?;
    let heuristic = a.search.heuristic(&model);
    let study = a.control.controller()?;
    let controller = match a.controller {
        ControllerArg::Study => gridnav::control::AnyController::Study(study),
        ControllerArg::Pursuit => gridnav::control::AnyController::Pursuit(
            gridnav::control::PurePursuit::new(gridnav::control::PursuitParams::default(), study.limits),
        ),
    };
    let mode = match a.mode {
        ModeArg::Follow => DriveMode::Follow,
        ModeArg::PlanWhileDriving => DriveMode::PlanWhileDriving,
    };
    let mut problem = a.world.problem(&world, &case, &a.endpoints, &model)?;
    if world.landmarks.is_empty() {
        // Clearance is measured to the map's occupied cells: one field for every seed.
        problem = problem.with_distance_field();
    }
    let mut config =
        a.sim.config(mode, a.online.sense_cells(problem.grid.spec().cell_m()), world.sensor_model())?;
    if config.localize.sees_landmarks() && world.landmarks.is_empty() {
        return Err(usage(format!(
            "--localize {}: {} has no landmarks to see (a map's obstacles are cells); use truth or odometry",
            config.localize.name(),
            world.name
        )));
    }
    config.record = a.html.is_some();
    // A batch's seeds begin alike: its first drive's start (or follow plan) serves them all.
    let one = |pool: &mut PlannerPool, seed: u64, batch: Option<&BatchStart>| {
        let planner = a.online.pooled(pool, model, heuristic, *problem.grid.spec(), problem.goal);
        let config = DriveConfig { seed, ..config };
        match batch {
            Some(begun) => begun.drive(&world, &problem, case.start, planner, controller, &config),
            None => drive(&world, &problem, case.start, planner, controller, &config),
        }
    };
    let header = json!({
        "case": case.name,
        "mode": mode.name(),
        "cell_m": problem.grid.spec().cell_m(),
        "inflation_m": case.inflation_m,
        "robot_radius_m": a.world.robot_radius(),
        "escape": problem.escape.as_ref().map(|e| json!({
            "cells": e.cells.iter().map(|c| json!([c.col, c.row])).collect::<Vec<_>>(),
            "length_m": e.length_m,
        })),
        "cost_model": model.name(),
        "heuristic": heuristic.name(),
        "planner": a.online.planner_name(),
        "noise": config.noise,
        "dt": config.dt,
        "controller": gridnav::control::Controller::name(&controller),
        "gains": study.gains,
        "limits": study.limits,
    });
    if let Some(n) = a.runs {
        if n == 0 {
            return Err(usage("--runs must be at least 1"));
        }
        let begun = BatchStart::new();
        let runs = monte_carlo(config.seed..config.seed + n, |pool, seed| one(pool, seed, Some(&begun)));
        let summary = summarise(&runs);
        if a.output.json {
            let mut out = header;
            super::merge(
                &mut out,
                json!({ "seeds": [config.seed, config.seed + n - 1], "summary": summary }),
            );
            println!("{}", serde_json::to_string(&out)?);
        } else {
            println!("{}", summary_text(&case, mode, &summary));
        }
        return Ok(ExitCode::SUCCESS);
    }
    let run = one(&mut PlannerPool::default(), config.seed, None);
    if let Some(DriveFailure::NoPath { reason: e @ PlanError::Disagreement { .. }, .. }) = &run.failure {
        return Err(gridnav::error::Error::Plan(e.clone()).into());
    }
    if let Some(path) = &a.html {
        let steering = match config.localize {
            gridnav::estimate::Localize::Truth => String::new(),
            l => format!(", steering by {}", l.title()),
        };
        let title = format!(
            "{}: {} ({} controller{steering}), noise sd {} m/s and {} rad/s, seed {}",
            case.name,
            mode.name(),
            gridnav::control::Controller::name(&controller),
            config.noise.v,
            config.noise.omega,
            config.seed
        );
        let replay = gridnav::figure::replay::Replay::of_drive(&world, &problem, &run, title);
        super::write_file(path, replay.to_html().as_bytes())?;
    }
    if a.output.wants_figure() {
        let title = format!("{} ({} mode), seed {}", case.name, mode.name(), config.seed);
        let fig = Figure::new(title, vec![gridnav::report::drive_panel(&world, &case, &problem, &run)]);
        let fig = a.world.label_zone(fig).with_caption(format!(
            "{}. Noise sd: v {} m/s, w {} rad/s.",
            world.citation(),
            config.noise.v,
            config.noise.omega
        ));
        a.output.write_figure(&fig)?;
    }
    if a.output.json {
        let mut out = header;
        super::merge(&mut out, run_json(&run));
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!("{}", run_text(&case, &run));
    }
    Ok(if run.reached() { ExitCode::SUCCESS } else { ExitCode::from(3) })
}

fn run_text(case: &Case, run: &DriveRun) -> String {
    let outcome = match &run.failure {
        None => "reached the goal".to_string(),
        Some(f) => format!("FAILED: {f}"),
    };
    let localised = run.localisation_error().map_or(String::new(), |e| {
        format!(
            "; steering by {}: position error {:.3} m RMSE ({:.3} p95, {:.3} max), heading {:.3} rad RMSE, mean NEES {:.2}, {} sightings ({} rejected)",
            run.localize.title(),
            e.rmse_m,
            e.p95_m,
            e.max_m,
            e.heading_rmse_rad,
            e.mean_nees,
            run.sightings,
            run.sightings_rejected
        )
    });
    format!(
        "{}: {outcome} in {:.1} s ({} steps), {:.2} m driven; {} replans, {} nodes expanded; min clearance {:.3} m; {:.1} s in occupied or inflated cells, {:.1} s in occupied cells{localised}",
        case.name,
        run.time_s(),
        run.steps(),
        run.distance_m,
        run.replans,
        run.expanded,
        run.min_clearance_m,
        run.time_in_occupied_s,
        run.time_in_landmark_cells_s
    )
}

fn summary_text(case: &Case, mode: DriveMode, s: &gridnav::sim::Summary) -> String {
    let st = |x: &Option<gridnav::sim::Stat>| {
        x.map_or("n/a".to_string(), |x| format!("{:.3} ± {:.3}", x.mean, x.sd))
    };
    let localised = s.localisation_rmse_m.map_or(String::new(), |_| {
        format!(
            "; position error RMSE {} m, max {} m, mean NEES {}",
            st(&s.localisation_rmse_m),
            st(&s.localisation_max_m),
            st(&s.mean_nees)
        )
    });
    format!(
        "{} ({}): {}/{} reached ({:.0}%); time {} s, distance {} m, min clearance {} m, time in occupied {} s, time near landmarks {} s{localised}",
        case.name,
        mode.name(),
        s.reached,
        s.runs,
        100.0 * s.success_rate,
        st(&s.time_s),
        st(&s.distance_m),
        st(&s.min_clearance_m),
        st(&s.time_in_occupied_s),
        st(&s.time_near_landmarks_s)
    )
}
