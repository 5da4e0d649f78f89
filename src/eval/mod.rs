//! Monte Carlo evaluation: an experiment is a cross product of axes (cases, grids, drive modes,
//! noise levels, planners, controllers), each combination a *group* driven with many seeds. Every
//! run's seed comes from the experiment's seed and the run's coordinates, so any run can be
//! replayed alone with `gridnav drive` (the `replay` column), and a run's result does not depend
//! on which other runs were made: runs can be split into shards and merged, or stopped and
//! resumed, and the outputs are the same bytes.
//!
//! - [`Experiment`]: the axes, from flags or a TOML file;
//! - [`Run`]: one run's coordinates, seed and metrics (a row of `runs.csv`);
//! - [`GroupSummary`]: a group's success and collision rates with Wilson intervals, and time,
//!   distance and clearance with intervals and quantiles ([`stats`]).

pub mod output;
pub mod stats;

use crate::control::{SensorModel, StudyController};
use crate::error::{Error, ParseError, Result};
use crate::estimate::Localize;
use crate::plan::online::{OnlinePlannerKind, PlannerPool};
use crate::plan::{CostModel, Heuristic};
use crate::sim::{BatchStart, DriveConfig, DriveMode, DriveRun, NoiseLevels};
use crate::world::{Case, World};
use serde::{Deserialize, Serialize};

/// The controllers an experiment can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The study's dual P-controller with gridnav's default gains.
    Study,
    /// Regulated pure pursuit on line-of-sight-thinned paths, with its default parameters.
    Pursuit,
}

impl ControllerKind {
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Study => "study",
            ControllerKind::Pursuit => "pursuit",
        }
    }

    /// The controller, with gridnav's defaults (as `gridnav drive --controller`).
    pub fn build(self) -> crate::control::AnyController {
        match self {
            ControllerKind::Study => crate::control::AnyController::Study(StudyController::default()),
            ControllerKind::Pursuit => {
                crate::control::AnyController::Pursuit(crate::control::PurePursuit::default())
            }
        }
    }
}

/// What to run: the axes and the seeds. Every list is an axis of the cross product, in this
/// order: case, cell, mode, noise, planner, controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    #[serde(default = "default_name")]
    pub name: String,
    /// A scenario file for the world; the built-in study when absent.
    #[serde(default)]
    pub scenario: Option<std::path::PathBuf>,
    /// Case names of the world; all of them when empty.
    #[serde(default)]
    pub cases: Vec<String>,
    /// Cell sizes in metres; each case's own when empty.
    #[serde(default)]
    pub cells: Vec<f64>,
    /// Inflation radius in metres with `cells`; each case's own when absent.
    #[serde(default)]
    pub inflation: Option<f64>,
    /// Grids as `[cell, inflation]` pairs in metres, instead of `cells` and `inflation`.
    #[serde(default)]
    pub grids: Vec<[f64; 2]>,
    #[serde(default = "default_modes")]
    pub modes: Vec<DriveMode>,
    /// Standard deviation of the noise on the executed v (m/s) and omega (rad/s), as the study.
    #[serde(default = "default_noise")]
    pub noise: Vec<f64>,
    /// Standard deviation of the noise on x and y after each step, m: a pose error that grows.
    #[serde(default = "default_pose_noise")]
    pub pose_noise: Vec<f64>,
    #[serde(default = "default_planners")]
    pub planners: Vec<OnlinePlannerKind>,
    #[serde(default = "default_controllers")]
    pub controllers: Vec<ControllerKind>,
    /// What the robot steers by: `truth`, or an estimate (`odometry`, `ekf`, `pf`).
    #[serde(default = "default_localize")]
    pub localize: Vec<Localize>,
    /// The landmark sensor's noise, as a multiple of the world's camera (a scenario's `[sensor]`,
    /// or ds1's: 0.05 m in range, 0.02 rad in bearing); the estimators believe it.
    #[serde(default = "default_sensor_noise")]
    pub sensor_noise: Vec<f64>,
    /// Particles of the particle filter.
    #[serde(default = "default_particles")]
    pub particles: usize,
    /// The planners' heuristic; the tightest for the cost model when absent (as `gridnav drive`).
    #[serde(default)]
    pub heuristic: Option<Heuristic>,
    /// Simulated time before a run gives up, s; `gridnav drive`'s rule when absent.
    #[serde(default)]
    pub max_time_s: Option<f64>,
    /// Runs per group.
    pub seeds: u64,
    /// The experiment's seed, from which every run's is derived.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_name() -> String {
    "experiment".into()
}
fn default_modes() -> Vec<DriveMode> {
    vec![DriveMode::PlanWhileDriving]
}
fn default_noise() -> Vec<f64> {
    vec![0.2]
}
fn default_pose_noise() -> Vec<f64> {
    vec![0.0]
}
fn default_planners() -> Vec<OnlinePlannerKind> {
    vec![OnlinePlannerKind::DStarLite]
}
fn default_controllers() -> Vec<ControllerKind> {
    vec![ControllerKind::Study]
}
fn default_seed() -> u64 {
    1
}
fn default_localize() -> Vec<Localize> {
    vec![Localize::Truth]
}
fn default_sensor_noise() -> Vec<f64> {
    vec![1.0]
}
fn default_particles() -> usize {
    1000
}

/// One combination of the axes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Group {
    pub index: usize,
    pub case: String,
    /// The grid's cell size and inflation (the case's own, or the experiment's).
    pub cell_m: f64,
    pub inflation_m: f64,
    pub mode: DriveMode,
    pub noise: f64,
    pub pose_noise: f64,
    pub planner: OnlinePlannerKind,
    pub controller: ControllerKind,
    pub localize: Localize,
    pub sensor_noise: f64,
}

impl Group {
    /// The landmark sensor of its runs: the world's camera (`base`), its noise scaled.
    pub fn sensor(&self, base: SensorModel) -> SensorModel {
        SensorModel {
            sd_range: base.sd_range * self.sensor_noise,
            sd_bearing: base.sd_bearing * self.sensor_noise,
            ..base
        }
    }

    /// The coordinates as CSV fields: case, cell, inflation, mode, noise, pose noise, planner,
    /// controller, localisation, sensor noise (the same in `runs.csv` and `summary.csv`).
    fn csv_fields(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{}",
            self.case,
            self.cell_m,
            self.inflation_m,
            self.mode.name(),
            self.noise,
            self.pose_noise,
            self.planner.name(),
            self.controller.name(),
            self.localize.name(),
            self.sensor_noise
        )
    }

    /// The coordinates as text, the same on every machine: what a run's seed is derived from.
    pub fn key(&self) -> String {
        // Axes added later join the key only away from their default, so that the runs of older
        // experiments keep their seeds.
        let pose =
            if self.pose_noise == 0.0 { String::new() } else { format!(";pose_noise={}", self.pose_noise) };
        let mut localise = String::new();
        if self.localize != Localize::Truth {
            localise += &format!(";localize={}", self.localize.name());
        }
        if self.sensor_noise != 1.0 {
            localise += &format!(";sensor_noise={}", self.sensor_noise);
        }
        format!(
            "case={};cell={};inflation={};mode={};noise={}{pose};planner={};controller={}{localise}",
            self.case,
            self.cell_m,
            self.inflation_m,
            self.mode.name(),
            self.noise,
            self.planner.name(),
            self.controller.name()
        )
    }
}

/// SplitMix64's finaliser: a well-mixed 64-bit value from any 64-bit input.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// FNV-1a of a text, for seeds.
fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// A run's seed: from the experiment's seed, its group's coordinates and its number in the group.
pub fn run_seed(experiment_seed: u64, group: &Group, k: u64) -> u64 {
    mix(mix(experiment_seed ^ fnv(&group.key())) ^ k)
}

/// An experiment made concrete on its world: the groups and their cases.
#[derive(Debug, Clone)]
pub struct Plan {
    pub experiment: Experiment,
    pub world: World,
    pub groups: Vec<Group>,
    cases: Vec<Case>,
    /// How each group's drives begin, made by its first run for all its seeds.
    starts: Vec<BatchStart>,
}

fn bad(source: &str, field: &str, msg: String) -> Error {
    Error::Parse(ParseError::new(source, msg).field(field))
}

impl Experiment {
    /// Reads an experiment file (TOML): unknown keys are errors naming their line.
    pub fn parse(text: &str, source_name: &str) -> Result<Experiment, ParseError> {
        let line_of = |at: usize| text[..at.min(text.len())].matches('\n').count() + 1;
        toml::from_str(text).map_err(|e| {
            let pe = ParseError::new(source_name, e.message().to_string());
            match e.span() {
                Some(span) => pe.at_line(line_of(span.start)),
                None => pe,
            }
        })
    }

    /// Checks the axes and expands them on `world`; `source` names the experiment in errors.
    pub fn plan(&self, world: World, source: &str) -> Result<Plan> {
        if self.seeds == 0 {
            return Err(bad(source, "seeds", "an experiment needs at least 1 seed per group".into()));
        }
        for (field, empty) in [
            ("modes", self.modes.is_empty()),
            ("noise", self.noise.is_empty()),
            ("planners", self.planners.is_empty()),
            ("controllers", self.controllers.is_empty()),
        ] {
            if empty {
                return Err(bad(
                    source,
                    field,
                    format!("the `{field}` axis is empty: give at least one value"),
                ));
            }
        }
        if self.localize.is_empty() {
            return Err(bad(
                source,
                "localize",
                "the `localize` axis is empty: give at least one value".into(),
            ));
        }
        if self.localize.iter().any(|l| l.sees_landmarks()) && world.landmarks.is_empty() {
            return Err(bad(
                source,
                "localize",
                format!("{} has no landmarks to see: `ekf` and `pf` localise by them", world.name),
            ));
        }
        if let Some(v) = self.sensor_noise.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(bad(
                source,
                "sensor_noise",
                format!("sensor noise is a factor, finite and > 0, got {v}"),
            ));
        }
        if !(1..=1_000_000).contains(&self.particles) {
            return Err(bad(
                source,
                "particles",
                format!("particles must be 1 to 1,000,000, got {}", self.particles),
            ));
        }
        if self.sensor_noise.is_empty() {
            return Err(bad(
                source,
                "sensor_noise",
                "the `sensor_noise` axis is empty: give at least one value".into(),
            ));
        }
        for (field, axis) in [("noise", &self.noise), ("pose_noise", &self.pose_noise)] {
            if axis.is_empty() {
                return Err(bad(
                    source,
                    field,
                    format!("the `{field}` axis is empty: give at least one value"),
                ));
            }
            if let Some(v) = axis.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(bad(source, field, format!("noise levels must be finite and >= 0, got {v}")));
            }
        }
        if let Some(v) = self.grids.iter().flatten().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(bad(
                source,
                "grids",
                format!("grids are [cell, inflation] in metres, finite and >= 0, got {v}"),
            ));
        }
        if let Some(t) = self.max_time_s.filter(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(bad(
                source,
                "max_time_s",
                format!("the time limit must be finite and > 0 s, got {t}"),
            ));
        }
        if let Some(v) = self.cells.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(bad(source, "cells", format!("cell sizes must be finite and > 0, got {v}")));
        }
        if let Some(v) = self.inflation.filter(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(bad(source, "inflation", format!("the inflation must be finite and >= 0, got {v}")));
        }
        let names: Vec<String> = if self.cases.is_empty() {
            world.cases.iter().map(|c| c.name.clone()).collect()
        } else {
            self.cases.clone()
        };
        if names.is_empty() {
            return Err(bad(source, "cases", format!("{} has no cases", world.name)));
        }
        let mut cases = Vec::new();
        let mut groups = Vec::new();
        for name in &names {
            let base = world.case(name).ok_or_else(|| {
                let all: Vec<_> = world.cases.iter().map(|c| c.name.as_str()).collect();
                bad(
                    source,
                    "cases",
                    format!("no case `{name}` in {}; its cases: {}", world.name, all.join(", ")),
                )
            })?;
            let grids: Vec<(f64, f64)> = if !self.grids.is_empty() {
                self.grids.iter().map(|&[c, i]| (c, i)).collect()
            } else if self.cells.is_empty() {
                vec![(base.cell_m, self.inflation.unwrap_or(base.inflation_m))]
            } else {
                self.cells.iter().map(|&c| (c, self.inflation.unwrap_or(base.inflation_m))).collect()
            };
            for (cell_m, inflation_m) in grids {
                let case = Case { cell_m, inflation_m, ..base.clone() };
                // Fail now, not in the middle of the runs: the grid must exist and hold the case.
                case.problem(&world)?;
                for &mode in &self.modes {
                    for &noise in &self.noise {
                        for &pose_noise in &self.pose_noise {
                            for &planner in &self.planners {
                                for &controller in &self.controllers {
                                    for &localize in &self.localize {
                                        // The sensor's noise matters only to those who look.
                                        let levels = if localize.sees_landmarks() {
                                            &self.sensor_noise[..]
                                        } else {
                                            &[1.0][..]
                                        };
                                        for &sensor_noise in levels {
                                            groups.push(Group {
                                                index: groups.len(),
                                                case: base.name.clone(),
                                                cell_m,
                                                inflation_m,
                                                mode,
                                                noise,
                                                pose_noise,
                                                planner,
                                                controller,
                                                localize,
                                                sensor_noise,
                                            });
                                            cases.push(case.clone());
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        let starts = groups.iter().map(|_| BatchStart::new()).collect();
        Ok(Plan { experiment: self.clone(), world, groups, cases, starts })
    }
}

/// One run: where it sits in the experiment, its seed and what it measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub index: u64,
    pub group: usize,
    pub k: u64,
    pub seed: u64,
    pub reached: bool,
    pub failure: String,
    pub time_s: f64,
    pub distance_m: f64,
    pub replans: usize,
    pub expanded: usize,
    pub min_clearance_m: f64,
    pub time_in_occupied_s: f64,
    pub time_in_landmark_cells_s: f64,
    pub time_near_obstacles_s: f64,
    /// The largest |dv/dt| commanded, m/s².
    pub max_accel: f64,
    /// Steering by an estimate: its position error's RMSE and largest over the run, m, and its
    /// mean NEES.
    pub localisation_rmse_m: Option<f64>,
    pub localisation_max_m: Option<f64>,
    pub mean_nees: Option<f64>,
}

/// The columns of `runs.csv`.
pub const RUNS_HEADER: &str = "run,group,case,cell_m,inflation_m,mode,noise,pose_noise,planner,controller,localize,sensor_noise,k,seed,reached,failure,time_s,distance_m,replans,expanded,min_clearance_m,time_in_occupied_s,time_in_landmark_cells_s,time_near_obstacles_s,max_accel,localisation_rmse_m,localisation_max_m,mean_nees,replay";

impl Plan {
    pub fn runs_total(&self) -> u64 {
        self.groups.len() as u64 * self.experiment.seeds
    }

    /// The group and number of the run at `index`.
    pub fn locate(&self, index: u64) -> (usize, u64) {
        ((index / self.experiment.seeds) as usize, index % self.experiment.seeds)
    }

    /// The `gridnav drive` command that replays a run.
    pub fn replay(&self, group: &Group, seed: u64) -> String {
        let e = &self.experiment;
        let mut extra = String::new();
        if group.pose_noise > 0.0 {
            extra += &format!(" --noise-xy {}", group.pose_noise);
        }
        if let Some(h) = e.heuristic {
            extra += &format!(" --heuristic {}", h.name());
        }
        if let Some(t) = e.max_time_s {
            extra += &format!(" --max-time {t}");
        }
        if group.localize != Localize::Truth {
            extra += &format!(" --localize {}", group.localize.name());
        }
        if group.localize == Localize::Pf && e.particles != default_particles() {
            extra += &format!(" --particles {}", e.particles);
        }
        if group.sensor_noise != 1.0 {
            let m = group.sensor(self.world.sensor_model());
            extra += &format!(" --sensor-sd-range {} --sensor-sd-bearing {}", m.sd_range, m.sd_bearing);
        }
        let scenario = e.scenario.as_ref().map_or(String::new(), |p| format!(" --scenario {}", p.display()));
        format!(
            "gridnav drive{scenario} --case {} --cell {} --inflate {} --mode {} --noise-v {} --noise-w {}{extra} --planner {} --controller {} --seed {seed}",
            group.case,
            group.cell_m,
            group.inflation_m,
            group.mode.name(),
            group.noise,
            group.noise,
            group.planner.name(),
            group.controller.name()
        )
    }

    /// Drives run `index`, with `gridnav drive`'s defaults for everything the axes leave open.
    pub fn run(&self, index: u64) -> Result<Run> {
        self.run_with(index, &mut PlannerPool::default())
    }

    /// [`run`](Self::run) with a planner from `pool` (the same run): a thread running many keeps
    /// one pool.
    pub fn run_with(&self, index: u64, pool: &mut PlannerPool) -> Result<Run> {
        let (g, k) = self.locate(index);
        let group = &self.groups[g];
        let case = &self.cases[g];
        let problem = case.problem(&self.world)?;
        let seed = run_seed(self.experiment.seed, group, k);
        let model = CostModel::default();
        let heuristic = self.experiment.heuristic.unwrap_or_else(|| Heuristic::tightest(&model));
        let controller = group.controller.build();
        let config = DriveConfig {
            mode: group.mode,
            noise: NoiseLevels {
                position: group.pose_noise,
                ..NoiseLevels::speeds(group.noise, group.noise)
            },
            seed,
            max_time_s: self.experiment.max_time_s,
            localize: group.localize,
            sensor: group.sensor(self.world.sensor_model()),
            particles: self.experiment.particles,
            ..DriveConfig::default()
        };
        let planner =
            pool.planner(group.planner, model, heuristic, *problem.grid.spec(), problem.goal, false);
        let d = self.starts[g].drive(&self.world, &problem, case.start, planner, controller, &config);
        Ok(Run::of(index, g, k, seed, &d, config.dt))
    }

    /// Every run, in parallel, in run order (for callers that keep them all: the report).
    pub fn run_all(&self) -> Result<Vec<Run>> {
        use rayon::prelude::*;
        (0..self.runs_total())
            .into_par_iter()
            .map_init(PlannerPool::default, |pool, i| self.run_with(i, pool))
            .collect()
    }

    /// Runs the whole experiment in memory and summarises its groups.
    pub fn summaries(&self) -> Result<Vec<GroupSummary>> {
        Ok(summarise(self, &self.run_all()?))
    }

    /// A run as a `runs.csv` line (no newline).
    pub fn row(&self, r: &Run) -> String {
        let g = &self.groups[r.group];
        let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},\"{}\"",
            r.index,
            r.group,
            g.csv_fields(),
            r.k,
            r.seed,
            r.reached,
            r.failure,
            r.time_s,
            r.distance_m,
            r.replans,
            r.expanded,
            r.min_clearance_m,
            r.time_in_occupied_s,
            r.time_in_landmark_cells_s,
            r.time_near_obstacles_s,
            r.max_accel,
            opt(r.localisation_rmse_m),
            opt(r.localisation_max_m),
            opt(r.mean_nees),
            self.replay(g, r.seed)
        )
    }

    /// Reads a `runs.csv` line back (the columns this plan writes); `None` if it is not one.
    pub fn parse_row(&self, line: &str) -> Option<Run> {
        // The replay, last, may hold commas (in a scenario's path).
        let n = RUNS_HEADER.split(',').count();
        let cols: Vec<&str> = line.splitn(n, ',').collect();
        if cols.len() != n {
            return None;
        }
        // By their place in `RUNS_HEADER`.
        let index: u64 = cols[0].parse().ok()?;
        let group: usize = cols[1].parse().ok()?;
        let (g, k) = self.locate(index);
        if g != group || g >= self.groups.len() || cols[12].parse::<u64>().ok()? != k {
            return None;
        }
        let f = |i: usize| cols[i].parse::<f64>().ok();
        let opt = |i: usize| if cols[i].is_empty() { Some(None) } else { f(i).map(Some) };
        let run = Run {
            index,
            group,
            k,
            seed: cols[13].parse().ok()?,
            reached: cols[14].parse().ok()?,
            failure: cols[15].to_string(),
            time_s: f(16)?,
            distance_m: f(17)?,
            replans: cols[18].parse().ok()?,
            expanded: cols[19].parse().ok()?,
            min_clearance_m: f(20)?,
            time_in_occupied_s: f(21)?,
            time_in_landmark_cells_s: f(22)?,
            time_near_obstacles_s: f(23)?,
            max_accel: f(24)?,
            localisation_rmse_m: opt(25)?,
            localisation_max_m: opt(26)?,
            mean_nees: opt(27)?,
        };
        // The line must be exactly what this plan writes for that run.
        (self.row(&run) == line).then_some(run)
    }
}

impl Run {
    fn of(index: u64, group: usize, k: u64, seed: u64, d: &DriveRun, dt: f64) -> Run {
        let mut prev = 0.0;
        let mut max_accel: f64 = 0.0;
        for row in &d.trajectory {
            max_accel = max_accel.max((row.command.v - prev).abs() / dt);
            prev = row.command.v;
        }
        let failure = d.failure.as_ref().map_or("", |f| f.code()).to_string();
        let localised = d.localisation_error();
        Run {
            index,
            group,
            k,
            seed,
            reached: d.reached(),
            failure,
            time_s: d.time_s(),
            distance_m: d.distance_m,
            replans: d.replans,
            expanded: d.expanded,
            min_clearance_m: d.min_clearance_m,
            time_in_occupied_s: d.time_in_occupied_s,
            time_in_landmark_cells_s: d.time_in_landmark_cells_s,
            time_near_obstacles_s: d.time_near_landmarks_s,
            max_accel: (max_accel * 1e9).round() / 1e9,
            localisation_rmse_m: localised.map(|e| e.rmse_m),
            localisation_max_m: localised.map(|e| e.max_m),
            mean_nees: localised.map(|e| e.mean_nees),
        }
    }
}

/// A group's statistics.
#[derive(Debug, Clone, Serialize)]
pub struct GroupSummary {
    #[serde(flatten)]
    pub group: Group,
    pub n: usize,
    pub reached: usize,
    pub success_rate: f64,
    pub success_ci: [f64; 2],
    /// Runs that spent any time in an obstacle cell of the true map (occupied or inflated).
    pub collisions: usize,
    pub collision_rate: f64,
    pub collision_ci: [f64; 2],
    /// With no collision, the rule of three's 95 % upper bound on the rate.
    pub collision_rule_of_three: Option<f64>,
    /// Over the runs that reached the goal.
    pub time_s: Option<stats::Spread>,
    pub distance_m: Option<stats::Spread>,
    /// Over every run.
    pub clearance_p5_m: f64,
    pub clearance_p50_m: f64,
    pub time_in_occupied_s: Option<stats::Spread>,
    pub time_near_obstacles_s: Option<stats::Spread>,
    pub replans: Option<stats::Spread>,
    /// Runs that failed by leaving the map.
    pub left_map: usize,
    /// Runs that entered a cell holding a landmark (on a map, an occupied cell): a collision
    /// whatever the inflation.
    pub landmark_entries: usize,
    pub landmark_entry_ci: [f64; 2],
    pub time_in_landmark_cells_s: Option<stats::Spread>,
    /// Runs that stopped believing they stood in the goal cell when they did not.
    pub mislocalised: usize,
    /// Steering by an estimate: each run's position error RMSE, and its mean NEES.
    pub localisation_rmse_m: Option<stats::Spread>,
    pub mean_nees: Option<stats::Spread>,
}

/// The summaries of every group from its runs (any order).
pub fn summarise(plan: &Plan, runs: &[Run]) -> Vec<GroupSummary> {
    let mut by_group: Vec<Vec<&Run>> = vec![Vec::new(); plan.groups.len()];
    for r in runs {
        by_group[r.group].push(r);
    }
    plan.groups
        .iter()
        .zip(by_group)
        .map(|(g, rs)| {
            let n = rs.len();
            let reached = rs.iter().filter(|r| r.reached).count();
            let collisions = rs.iter().filter(|r| r.time_in_occupied_s > 0.0).count();
            let ok: Vec<&&Run> = rs.iter().filter(|r| r.reached).collect();
            let mut clear: Vec<f64> = rs.iter().map(|r| r.min_clearance_m).collect();
            clear.sort_by(f64::total_cmp);
            let rate = |k: usize| if n == 0 { 0.0 } else { k as f64 / n as f64 };
            let (s_lo, s_hi) = stats::wilson(reached, n);
            let (c_lo, c_hi) = stats::wilson(collisions, n);
            let landmark_entries = rs.iter().filter(|r| r.time_in_landmark_cells_s > 0.0).count();
            let (l_lo, l_hi) = stats::wilson(landmark_entries, n);
            GroupSummary {
                group: g.clone(),
                n,
                reached,
                success_rate: rate(reached),
                success_ci: [s_lo, s_hi],
                collisions,
                collision_rate: rate(collisions),
                collision_ci: [c_lo, c_hi],
                collision_rule_of_three: if collisions == 0 { stats::rule_of_three(n) } else { None },
                time_s: stats::spread(&ok.iter().map(|r| r.time_s).collect::<Vec<_>>()),
                distance_m: stats::spread(&ok.iter().map(|r| r.distance_m).collect::<Vec<_>>()),
                clearance_p5_m: stats::quantile(&clear, 0.05),
                clearance_p50_m: stats::quantile(&clear, 0.5),
                time_in_occupied_s: stats::spread(
                    &rs.iter().map(|r| r.time_in_occupied_s).collect::<Vec<_>>(),
                ),
                time_near_obstacles_s: stats::spread(
                    &rs.iter().map(|r| r.time_near_obstacles_s).collect::<Vec<_>>(),
                ),
                replans: stats::spread(&rs.iter().map(|r| r.replans as f64).collect::<Vec<_>>()),
                left_map: rs.iter().filter(|r| r.failure == "left-map").count(),
                landmark_entries,
                landmark_entry_ci: [l_lo, l_hi],
                time_in_landmark_cells_s: stats::spread(
                    &rs.iter().map(|r| r.time_in_landmark_cells_s).collect::<Vec<_>>(),
                ),
                mislocalised: rs.iter().filter(|r| r.failure == "mislocalised").count(),
                localisation_rmse_m: stats::spread(
                    &rs.iter().filter_map(|r| r.localisation_rmse_m).collect::<Vec<_>>(),
                ),
                mean_nees: stats::spread(&rs.iter().filter_map(|r| r.mean_nees).collect::<Vec<_>>()),
            }
        })
        .collect()
}

/// What tells groups apart in a label: the axes with more than one value.
fn labeller(plan: &Plan) -> impl Fn(&Group, bool) -> String + '_ {
    let cells: std::collections::BTreeSet<u64> = plan.groups.iter().map(|x| x.cell_m.to_bits()).collect();
    let cells_vary = cells.len() > 1;
    move |g, with_noise| label(plan, g, with_noise, cells_vary)
}

fn label(plan: &Plan, g: &Group, with_noise: bool, cells_vary: bool) -> String {
    let e = &plan.experiment;
    let mut parts = vec![g.case.clone()];
    if cells_vary {
        parts.push(format!("{} m", g.cell_m));
    }
    if e.modes.len() > 1 {
        parts.push(g.mode.name().to_string());
    }
    if with_noise && e.noise.len() > 1 {
        parts.push(format!("noise {}", g.noise));
    }
    if e.pose_noise.len() > 1 {
        parts.push(format!("pose noise {}", g.pose_noise));
    }
    if e.planners.len() > 1 {
        parts.push(g.planner.name().to_string());
    }
    if e.controllers.len() > 1 {
        parts.push(g.controller.name().to_string());
    }
    if e.localize.len() > 1 {
        parts.push(g.localize.name().to_string());
    }
    if e.sensor_noise.len() > 1 && g.localize.sees_landmarks() {
        parts.push(format!("sensor x{}", g.sensor_noise));
    }
    parts.join(" ")
}

/// The experiment's figures: success rate against noise with Wilson intervals, one series per
/// group of the other axes; and the time to the goal of every group as box plots.
pub fn figures(
    plan: &Plan,
    runs: &[Run],
    summaries: &[GroupSummary],
) -> (crate::figure::chart::RateChart, crate::figure::chart::BoxChart) {
    let label = labeller(plan);
    use crate::figure::chart::{BoxChart, BoxRow, RateChart, RateSeries};
    let mut series: Vec<RateSeries> = Vec::new();
    for s in summaries {
        let name = label(&s.group, false);
        let point = (s.group.noise, s.success_rate, s.success_ci[0], s.success_ci[1]);
        match series.iter_mut().find(|x| x.label == name) {
            Some(x) => x.points.push(point),
            None => series.push(RateSeries { label: name, points: vec![point] }),
        }
    }
    let n = plan.experiment.seeds;
    let rates = RateChart {
        title: format!("{}: success rate against noise", plan.experiment.name),
        x_label: "noise sd on v [m/s] and omega [rad/s]".into(),
        y_label: "reached the goal (95 % Wilson interval)".into(),
        series,
        caption: format!("{n} seeds per point; {} runs in all.", runs.len()),
    };
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); plan.groups.len()];
    for r in runs.iter().filter(|r| r.reached) {
        times[r.group].push(r.time_s);
    }
    let rows = plan
        .groups
        .iter()
        .zip(times)
        .map(|(g, mut t)| {
            t.sort_by(f64::total_cmp);
            let q = [0.05, 0.25, 0.5, 0.75, 0.95].map(|p| stats::quantile(&t, p));
            BoxRow { label: label(g, true), q, n: t.len() }
        })
        .collect();
    let boxes = BoxChart {
        title: format!("{}: time to the goal", plan.experiment.name),
        x_label: "time [s] (whiskers p5 and p95, box p25 to p75, line: median)".into(),
        rows,
        caption: "Over the runs that reached the goal.".into(),
    };
    (rates, boxes)
}

/// The summaries as CSV, one row per group.
pub fn summary_csv(summaries: &[GroupSummary]) -> String {
    let mut out = String::from(
        "group,case,cell_m,inflation_m,mode,noise,pose_noise,planner,controller,localize,sensor_noise,n,reached,success_rate,success_lo,success_hi,collisions,collision_rate,collision_lo,collision_hi,collision_rule_of_three,time_mean_s,time_lo_s,time_hi_s,time_median_s,time_p5_s,time_p95_s,distance_mean_m,distance_lo_m,distance_hi_m,distance_median_m,clearance_p5_m,clearance_p50_m,time_in_occupied_mean_s,time_near_obstacles_mean_s,replans_mean,left_map,landmark_entries,landmark_lo,landmark_hi,time_in_landmark_cells_mean_s,mislocalised,localisation_rmse_mean_m,localisation_rmse_p95_m,mean_nees_mean\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for s in summaries {
        let g = &s.group;
        let t = s.time_s;
        let d = s.distance_m;
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            g.index,
            g.csv_fields(),
            s.n,
            s.reached,
            s.success_rate,
            s.success_ci[0],
            s.success_ci[1],
            s.collisions,
            s.collision_rate,
            s.collision_ci[0],
            s.collision_ci[1],
            opt(s.collision_rule_of_three),
            opt(t.map(|t| t.mean)),
            opt(t.map(|t| t.ci[0])),
            opt(t.map(|t| t.ci[1])),
            opt(t.map(|t| t.median)),
            opt(t.map(|t| t.p5)),
            opt(t.map(|t| t.p95)),
            opt(d.map(|d| d.mean)),
            opt(d.map(|d| d.ci[0])),
            opt(d.map(|d| d.ci[1])),
            opt(d.map(|d| d.median)),
            s.clearance_p5_m,
            s.clearance_p50_m,
            opt(s.time_in_occupied_s.map(|t| t.mean)),
            opt(s.time_near_obstacles_s.map(|t| t.mean)),
            opt(s.replans.map(|t| t.mean)),
            s.left_map,
            s.landmark_entries,
            s.landmark_entry_ci[0],
            s.landmark_entry_ci[1],
            opt(s.time_in_landmark_cells_s.map(|t| t.mean)),
            s.mislocalised,
            opt(s.localisation_rmse_m.map(|t| t.mean)),
            opt(s.localisation_rmse_m.map(|t| t.p95)),
            opt(s.mean_nees.map(|t| t.mean)),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_groups_runs_are_the_drives_drive_makes_alone() {
        let world = crate::world::builtin();
        let experiment = Experiment {
            name: "begun".into(),
            scenario: None,
            cases: vec!["A3".into(), "B2".into()],
            cells: Vec::new(),
            inflation: None,
            grids: Vec::new(),
            modes: vec![DriveMode::Follow, DriveMode::PlanWhileDriving],
            noise: vec![0.2],
            pose_noise: vec![0.0],
            planners: vec![OnlinePlannerKind::DStarLite, OnlinePlannerKind::Replan],
            controllers: vec![ControllerKind::Study, ControllerKind::Pursuit],
            localize: vec![Localize::Truth],
            sensor_noise: vec![1.0],
            particles: 1000,
            heuristic: None,
            max_time_s: None,
            seeds: 4,
            seed: 7,
        };
        let plan = experiment.plan(world.clone(), "test").unwrap();
        let runs = plan.run_all().unwrap();
        assert_eq!(runs.len(), 64);
        for r in &runs {
            let (group, case) = (&plan.groups[r.group], &plan.cases[r.group]);
            let problem = case.problem(&world).unwrap();
            let model = CostModel::default();
            let planner = group.planner.build(
                model,
                Heuristic::tightest(&model),
                *problem.grid.spec(),
                problem.goal,
                false,
            );
            let config = DriveConfig {
                mode: group.mode,
                noise: NoiseLevels::speeds(group.noise, group.noise),
                seed: r.seed,
                ..DriveConfig::default()
            };
            // Alone: its own planner, which plans its start itself.
            let d =
                crate::sim::drive(&world, &problem, case.start, planner, group.controller.build(), &config);
            assert_eq!(*r, Run::of(r.index, r.group, r.k, r.seed, &d, config.dt), "run {}", r.index);
        }
        // The seeds of a group differ (the noise is theirs), how they begin does not.
        assert!(runs[0].time_s != runs[1].time_s || runs[1].time_s != runs[2].time_s);
        assert_eq!(plan.starts.iter().filter(|s| s.is_made()).count(), 16);
    }
}
