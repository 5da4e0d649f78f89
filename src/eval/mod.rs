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
pub mod pairs;
pub mod stats;

use crate::control::{SensorModel, StudyController};
use crate::error::{Error, ParseError, Result};
use crate::estimate::Localize;
use crate::grid::{InflationLayer, InflationShape};
use crate::plan::online::{OnlinePlannerKind, PlannerPool};
use crate::plan::{CostModel, Heuristic};
use crate::sim::{BatchStart, DriveConfig, DriveMode, DriveRun, NoiseLevels, SenseRadius};
use crate::world::ros_map::UnknownSpace;
use crate::world::{Case, MapFile, Problem, World};
use pairs::{DrawPairs, Pair};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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

/// The cost models an experiment can name, with `gridnav drive --cost`'s settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CostKind {
    /// The study's binary model: every move costs 1, obstacles 1000.
    Unit,
    /// Moves cost their length, obstacles blocked.
    Octile,
    /// Graded costs around obstacles (Nav2's inflation layer, 0.55 m unless the experiment's
    /// `inflation_radius` says otherwise), moves charged for them (the experiment's
    /// `cost_penalty`, Smac's 2 by default).
    Costmap,
}

impl CostKind {
    pub fn name(self) -> &'static str {
        match self {
            CostKind::Unit => "unit",
            CostKind::Octile => "octile",
            CostKind::Costmap => "costmap",
        }
    }

    /// The model, the costmap's with `penalty` (Smac's cost_penalty).
    pub fn model(self, penalty: f64) -> CostModel {
        match self {
            CostKind::Unit => CostModel::default(),
            CostKind::Octile => CostModel::Octile { corner_cutting: true },
            CostKind::Costmap => CostModel::Costmap { corner_cutting: true, penalty },
        }
    }

    /// Whether its grid carries graded costs.
    pub fn graded(self) -> bool {
        self == CostKind::Costmap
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
    pub scenario: Option<PathBuf>,
    /// A map file as the world instead (a Moving AI `.map` or a ROS map_server `.yaml`), its
    /// cases the start/goal `pairs`, listed or drawn.
    #[serde(default)]
    pub map: Option<PathBuf>,
    /// What a ROS map's unknown cells are: `blocked` or `free`.
    #[serde(default)]
    pub unknown: UnknownSpace,
    /// A map's start/goal pairs, `[x0, y0, x1, y1]` in metres (named p1, p2, ...).
    #[serde(default)]
    pub pairs: Vec<[f64; 4]>,
    /// Or pairs drawn at random, seeded by `seed`, from the cells every group can stand on.
    #[serde(default)]
    pub draw_pairs: Option<DrawPairs>,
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
    /// How far the robot senses: cells (`1`) or metres (`"0.5m"`).
    #[serde(default = "default_sense_radius")]
    pub sense_radius: Vec<SenseRadius>,
    /// The planners' cost models.
    #[serde(default = "default_costs")]
    pub costs: Vec<CostKind>,
    /// The robot's radius, m: cells whose centre lies within it of an occupied cell's are
    /// blocked (Nav2's inscribed rule); 0: none.
    #[serde(default = "default_robot_radius")]
    pub robot_radius: Vec<f64>,
    /// Where graded costs fall to 0, m (Nav2's inflation layer); the costmap model's 0.55 when
    /// absent, and none for the others.
    #[serde(default)]
    pub inflation_radius: Option<f64>,
    /// How fast the graded costs fall beyond the robot radius, 1/m (Nav2's cost_scaling_factor).
    #[serde(default = "default_cost_scaling_factor")]
    pub cost_scaling_factor: f64,
    /// The costmap model's charge for a cell's cost: a move's length x (1 + P cost / 252).
    #[serde(default = "default_cost_penalty")]
    pub cost_penalty: f64,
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
fn default_sense_radius() -> Vec<SenseRadius> {
    vec![SenseRadius::default()]
}
fn default_costs() -> Vec<CostKind> {
    vec![CostKind::Unit]
}
fn default_robot_radius() -> Vec<f64> {
    vec![0.0]
}
fn default_cost_penalty() -> f64 {
    crate::plan::cost::DEFAULT_PENALTY
}
fn default_cost_scaling_factor() -> f64 {
    InflationLayer::NAV2.cost_scaling_factor
}

impl Default for Experiment {
    /// Every axis at its default, one seed a group.
    fn default() -> Self {
        Experiment {
            name: default_name(),
            scenario: None,
            map: None,
            unknown: UnknownSpace::default(),
            pairs: Vec::new(),
            draw_pairs: None,
            cases: Vec::new(),
            cells: Vec::new(),
            inflation: None,
            grids: Vec::new(),
            modes: default_modes(),
            noise: default_noise(),
            pose_noise: default_pose_noise(),
            planners: default_planners(),
            controllers: default_controllers(),
            localize: default_localize(),
            sensor_noise: default_sensor_noise(),
            particles: default_particles(),
            sense_radius: default_sense_radius(),
            costs: default_costs(),
            robot_radius: default_robot_radius(),
            inflation_radius: None,
            cost_scaling_factor: default_cost_scaling_factor(),
            cost_penalty: default_cost_penalty(),
            heuristic: None,
            max_time_s: None,
            seeds: 1,
            seed: default_seed(),
        }
    }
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
    pub sense_radius: SenseRadius,
    pub cost: CostKind,
    /// 0: no robot-radius zone.
    pub robot_radius_m: f64,
}

/// What tells two groups' grids apart: the case (on a world of landmarks; 0 on a map), the cell
/// size and inflation (as bits), the robot radius (as bits), and whether it carries graded costs.
type GroundKey = (usize, u64, u64, u64, bool);

/// How many coordinate columns a group has in `runs.csv` and `summary.csv`.
const GROUP_COLUMNS: usize = 13;

impl Group {
    /// The landmark sensor of its runs: the world's camera (`base`), its noise scaled.
    pub fn sensor(&self, base: SensorModel) -> SensorModel {
        SensorModel {
            sd_range: base.sd_range * self.sensor_noise,
            sd_bearing: base.sd_bearing * self.sensor_noise,
            ..base
        }
    }

    /// The coordinates as CSV fields ([`GROUP_COLUMNS`] of them): case, cell, inflation, mode,
    /// noise, pose noise, planner, controller, localisation, sensor noise, sensing radius, cost
    /// model, robot radius (the same in `runs.csv` and `summary.csv`).
    fn csv_fields(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.case,
            self.cell_m,
            self.inflation_m,
            self.mode.name(),
            self.noise,
            self.pose_noise,
            self.planner.name(),
            self.controller.name(),
            self.localize.name(),
            self.sensor_noise,
            self.sense_radius.name(),
            self.cost.name(),
            self.robot_radius_m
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
        if self.sense_radius != SenseRadius::default() {
            localise += &format!(";sense_radius={}", self.sense_radius.name());
        }
        if self.cost != CostKind::Unit {
            localise += &format!(";cost={}", self.cost.name());
        }
        if self.robot_radius_m != 0.0 {
            localise += &format!(";robot_radius={}", self.robot_radius_m);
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

/// An experiment made concrete on its world: the groups, their cases and their grids.
#[derive(Debug)]
pub struct Plan {
    pub experiment: Experiment,
    pub world: World,
    pub groups: Vec<Group>,
    /// A map experiment's start/goal pairs, listed or drawn: its cases p1, p2, ...
    pub pairs: Vec<Pair>,
    cases: Vec<Case>,
    /// The grids the groups drive on, each built once (a map's are large): a run's problem is
    /// its group's grid with the run's start and goal.
    grounds: Vec<Problem>,
    ground_of: Vec<usize>,
    /// How each group's drives begin, made by its first run for all its seeds.
    starts: Vec<BatchStart>,
    /// The groups before this one have had their starts let go ([`Plan::release_starts_before`]).
    released: usize,
}

fn bad(source: &str, field: &str, msg: String) -> Error {
    Error::Parse(ParseError::new(source, msg).field(field))
}

/// An axis that must hold at least one value.
fn nonempty(source: &str, field: &str, empty: bool) -> Result<()> {
    if empty {
        return Err(bad(source, field, format!("the `{field}` axis is empty: give at least one value")));
    }
    Ok(())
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

    /// Reads an experiment file; its `scenario` and `map` are read relative to the file's folder.
    pub fn load(path: &Path) -> Result<Experiment> {
        let text =
            std::fs::read_to_string(path).map_err(|error| Error::Read { path: path.to_path_buf(), error })?;
        let mut e = Experiment::parse(&text, &path.display().to_string())?;
        let dir = path.parent().unwrap_or(Path::new(""));
        for p in [&mut e.scenario, &mut e.map].into_iter().flatten() {
            if p.is_relative() {
                *p = dir.join(&*p);
            }
        }
        Ok(e)
    }

    /// Opens the experiment's world (its map, its scenario, or the built-in study) and plans on
    /// it.
    pub fn open(&self, source: &str) -> Result<Plan> {
        match &self.map {
            Some(path) => {
                let file = MapFile::load(path)?;
                let world = file.world(&path.display().to_string());
                self.expand(world, Some(&file), source)
            }
            None => {
                let world = match &self.scenario {
                    Some(path) => crate::world::scenario::load(path)?,
                    None => crate::world::builtin(),
                };
                self.expand(world, None, source)
            }
        }
    }

    /// Checks the axes and expands them on `world` (a world of landmarks: a map experiment is
    /// [`open`](Self::open)ed); `source` names the experiment in errors.
    pub fn plan(&self, world: World, source: &str) -> Result<Plan> {
        if self.map.is_some() {
            return Err(bad(source, "map", "a map experiment reads its own world: open it".into()));
        }
        self.expand(world, None, source)
    }

    fn check_axes(&self, source: &str) -> Result<()> {
        if self.seeds == 0 {
            return Err(bad(source, "seeds", "an experiment needs at least 1 seed per group".into()));
        }
        for (field, empty) in [
            ("modes", self.modes.is_empty()),
            ("noise", self.noise.is_empty()),
            ("pose_noise", self.pose_noise.is_empty()),
            ("planners", self.planners.is_empty()),
            ("controllers", self.controllers.is_empty()),
            ("localize", self.localize.is_empty()),
            ("sensor_noise", self.sensor_noise.is_empty()),
            ("sense_radius", self.sense_radius.is_empty()),
            ("costs", self.costs.is_empty()),
            ("robot_radius", self.robot_radius.is_empty()),
        ] {
            nonempty(source, field, empty)?;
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
        for (field, axis) in [("noise", &self.noise), ("pose_noise", &self.pose_noise)] {
            if let Some(v) = axis.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err(bad(source, field, format!("noise levels must be finite and >= 0, got {v}")));
            }
        }
        if let Some(v) = self.robot_radius.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(bad(
                source,
                "robot_radius",
                format!("a robot radius is metres, finite and >= 0, got {v}"),
            ));
        }
        if let Some(v) = self.inflation_radius.filter(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(bad(
                source,
                "inflation_radius",
                format!("the inflation radius is metres, finite and >= 0, got {v}"),
            ));
        }
        if !(0.0..=crate::plan::cost::MAX_PENALTY).contains(&self.cost_penalty) {
            return Err(bad(
                source,
                "cost_penalty",
                format!(
                    "the cost penalty must be 0 to {}, got {}",
                    crate::plan::cost::MAX_PENALTY,
                    self.cost_penalty
                ),
            ));
        }
        if !(self.cost_scaling_factor.is_finite() && self.cost_scaling_factor >= 0.0) {
            return Err(bad(
                source,
                "cost_scaling_factor",
                format!("the cost scaling factor must be finite and >= 0, got {}", self.cost_scaling_factor),
            ));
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
        Ok(())
    }

    /// The inflation layer of a group's grid: its robot radius, and graded costs for the costmap
    /// model (or wherever `inflation_radius` is given).
    fn layer(&self, robot_radius_m: f64, cost: CostKind) -> Option<InflationLayer> {
        InflationLayer::asked(
            (robot_radius_m > 0.0).then_some(robot_radius_m),
            self.inflation_radius,
            self.cost_scaling_factor,
            cost.graded(),
        )
    }

    /// Whether a group's grid carries graded costs (grids differ by this and the radius alone).
    fn grid_graded(&self, robot_radius_m: f64, cost: CostKind) -> bool {
        self.layer(robot_radius_m, cost).is_some_and(|l| l.inflation_radius_m > l.robot_radius_m)
    }

    /// A map experiment's cases: its listed pairs, or pairs drawn on the grids of every robot
    /// radius and cost model it names.
    #[allow(clippy::type_complexity)]
    fn map_cases(
        &self,
        file: &MapFile,
        source: &str,
    ) -> Result<(Vec<Pair>, Vec<((u64, bool), Problem)>, Vec<Case>)> {
        if self.scenario.is_some() {
            return Err(bad(
                source,
                "scenario",
                "give a `map` or a `scenario` as the world, not both".into(),
            ));
        }
        for (field, given) in [
            ("cases", !self.cases.is_empty()),
            ("cells", !self.cells.is_empty()),
            ("grids", !self.grids.is_empty()),
            ("inflation", self.inflation.is_some()),
        ] {
            if given {
                return Err(bad(
                    source,
                    field,
                    format!(
                        "a map has its own cells and its cases are `pairs`: drop `{field}` (robot_radius grows its walls)"
                    ),
                ));
            }
        }
        let first = file.grid(self.unknown).spec().cell_to_world(crate::grid::Cell { col: 0, row: 0 });
        // One grid per robot radius and graded-or-not, each with the distance field its drives
        // measure clearance by.
        let mut grounds: Vec<((u64, bool), Problem)> = Vec::new();
        for &r in &self.robot_radius {
            for &cost in &self.costs {
                let key = (r.to_bits(), self.grid_graded(r, cost));
                if grounds.iter().any(|(k, _)| *k == key) {
                    continue;
                }
                let mut p = file.problem(self.unknown, first, first)?;
                if let Some(layer) = self.layer(r, cost) {
                    p = p.with_inflation(&layer);
                }
                grounds.push((key, p.with_distance_field()));
            }
        }
        let pairs: Vec<Pair> = match (&self.pairs[..], self.draw_pairs) {
            ([], None) => {
                return Err(bad(
                    source,
                    "pairs",
                    "a map experiment needs start/goal `pairs` ([x0, y0, x1, y1] in metres) or `draw_pairs`"
                        .into(),
                ));
            }
            ([_, ..], Some(_)) => {
                return Err(bad(source, "draw_pairs", "give `pairs` or `draw_pairs`, not both".into()));
            }
            (listed, None) => listed
                .iter()
                .map(|&[x0, y0, x1, y1]| Pair {
                    start: crate::geometry::Point::new(x0, y0),
                    goal: crate::geometry::Point::new(x1, y1),
                })
                .collect(),
            ([], Some(d)) => {
                if !(1..=100_000).contains(&d.count) {
                    return Err(bad(
                        source,
                        "draw_pairs",
                        format!("draw 1 to 100,000 pairs, not {}", d.count),
                    ));
                }
                if !(d.min_distance_m.is_finite() && d.min_distance_m >= 0.0) {
                    return Err(bad(
                        source,
                        "draw_pairs",
                        format!("min_distance_m is metres, finite and >= 0, got {}", d.min_distance_m),
                    ));
                }
                let grids: Vec<&crate::grid::OccupancyGrid> = grounds.iter().map(|(_, p)| &p.grid).collect();
                pairs::draw(&grids, d, mix(self.seed ^ fnv("pairs"))).map_err(|e| {
                    let largest = self.robot_radius.iter().copied().fold(0.0, f64::max);
                    let zone = if largest > 0.0 { format!(" outside the {largest} m robot-radius zone") } else { String::new() };
                    bad(source, "draw_pairs", match e {
                        pairs::DrawError::NoFreeCell => format!("{} has no free cell{zone} to draw pairs from", file.file_name()),
                        pairs::DrawError::TooClose { widest_m } => format!(
                            "{} has no two free cells{zone} {} m apart in one connected region (the widest region spans {widest_m:.2} m): lower min_distance_m",
                            file.file_name(),
                            d.min_distance_m
                        ),
                    })
                })?
            }
        };
        let cell_m = grounds[0].1.grid.spec().cell_m();
        let cases = pairs
            .iter()
            .enumerate()
            .map(|(i, p)| Case {
                name: Pair::name(i),
                start: p.start,
                goal: p.goal,
                cell_m,
                inflation_m: 0.0,
                shape: InflationShape::Square,
            })
            .collect();
        Ok((pairs, grounds, cases))
    }

    fn expand(&self, mut world: World, map: Option<&MapFile>, source: &str) -> Result<Plan> {
        self.check_axes(source)?;
        if self.localize.iter().any(|l| l.sees_landmarks()) && world.landmarks.is_empty() {
            return Err(bad(
                source,
                "localize",
                format!("{} has no landmarks to see: `ekf` and `pf` localise by them", world.name),
            ));
        }
        let field = if map.is_some() { "pairs" } else { "cases" };
        // A map's grids, keyed by robot radius and whether graded; a landmark world's are made
        // per case below.
        let (pairs, map_grounds) = match map {
            Some(file) => {
                let (pairs, grounds, cases) = self.map_cases(file, source)?;
                world.cases = cases;
                (pairs, grounds)
            }
            None => {
                if !self.pairs.is_empty() || self.draw_pairs.is_some() {
                    return Err(bad(
                        source,
                        "pairs",
                        "start/goal pairs are for a `map`; a world of landmarks names its `cases`".into(),
                    ));
                }
                (Vec::new(), Vec::new())
            }
        };
        let names: Vec<String> = if self.cases.is_empty() || map.is_some() {
            world.cases.iter().map(|c| c.name.clone()).collect()
        } else {
            self.cases.clone()
        };
        if names.is_empty() {
            return Err(bad(source, "cases", format!("{} has no cases", world.name)));
        }
        // The axes after the grid, in their order: mode, noise, pose noise, planner, controller,
        // localisation, sensor noise (for those who look), sensing radius.
        let mut drives = Vec::new();
        for &mode in &self.modes {
            for &noise in &self.noise {
                for &pose_noise in &self.pose_noise {
                    for &planner in &self.planners {
                        for &controller in &self.controllers {
                            for &localize in &self.localize {
                                let levels = if localize.sees_landmarks() {
                                    &self.sensor_noise[..]
                                } else {
                                    &[1.0][..]
                                };
                                for &sensor_noise in levels {
                                    for &sense_radius in &self.sense_radius {
                                        drives.push((
                                            mode,
                                            noise,
                                            pose_noise,
                                            planner,
                                            controller,
                                            localize,
                                            sensor_noise,
                                            sense_radius,
                                        ));
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        let mut cases = Vec::new();
        let mut groups = Vec::new();
        let mut ground_of = Vec::new();
        // A grid by its key: a map's by robot radius and graded-or-not (made above), a landmark
        // world's by case, grid and both.
        let (mut ground_keys, mut grounds): (Vec<GroundKey>, Vec<Problem>) =
            map_grounds.into_iter().map(|((r, graded), p)| ((0, 0, 0, r, graded), p)).unzip();
        let mut checked: Vec<(usize, usize)> = Vec::new();
        for (case_index, name) in names.iter().enumerate() {
            let base = world.case(name).ok_or_else(|| {
                let all: Vec<_> = world.cases.iter().map(|c| c.name.as_str()).collect();
                bad(
                    source,
                    "cases",
                    format!("no case `{name}` in {}; its cases: {}", world.name, all.join(", ")),
                )
            })?;
            let grids: Vec<(f64, f64)> = if map.is_some() {
                vec![(base.cell_m, 0.0)]
            } else if !self.grids.is_empty() {
                self.grids.iter().map(|&[c, i]| (c, i)).collect()
            } else if self.cells.is_empty() {
                vec![(base.cell_m, self.inflation.unwrap_or(base.inflation_m))]
            } else {
                self.cells.iter().map(|&c| (c, self.inflation.unwrap_or(base.inflation_m))).collect()
            };
            for (cell_m, inflation_m) in grids {
                let case = Case { cell_m, inflation_m, ..base.clone() };
                for &robot_radius_m in &self.robot_radius {
                    for &cost in &self.costs {
                        let layer = self.layer(robot_radius_m, cost);
                        let graded = self.grid_graded(robot_radius_m, cost);
                        let key = match map {
                            Some(_) => (0, 0, 0, robot_radius_m.to_bits(), graded),
                            None => (
                                case_index,
                                cell_m.to_bits(),
                                inflation_m.to_bits(),
                                robot_radius_m.to_bits(),
                                graded,
                            ),
                        };
                        let ground = match ground_keys.iter().position(|k| *k == key) {
                            Some(i) => i,
                            None => {
                                // Fail now, not in the middle of the runs: the grid must exist.
                                let p = case.problem(&world)?;
                                let p = match layer {
                                    Some(l) => p.with_inflation(&l),
                                    None => p,
                                };
                                ground_keys.push(key);
                                grounds.push(p);
                                grounds.len() - 1
                            }
                        };
                        // The start and goal must be cells the robot can stand on, in every grid.
                        if !checked.contains(&(ground, case_index)) {
                            checked.push((ground, case_index));
                            let mut p = grounds[ground]
                                .retarget(case.start, case.goal)
                                .map_err(|e| bad(source, field, format!("{}: {e}", case.name)))?;
                            p.check_endpoints(case.start, case.goal, map.is_none()).map_err(|e| {
                                let radius = if robot_radius_m > 0.0 {
                                    format!(" with the robot radius {robot_radius_m} m")
                                } else {
                                    String::new()
                                };
                                bad(
                                    source,
                                    field,
                                    format!(
                                        "{} (({}, {}) to ({}, {})){radius}: {e}",
                                        case.name, case.start.x, case.start.y, case.goal.x, case.goal.y
                                    ),
                                )
                            })?;
                        }
                        for &(
                            mode,
                            noise,
                            pose_noise,
                            planner,
                            controller,
                            localize,
                            sensor_noise,
                            sense_radius,
                        ) in &drives
                        {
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
                                sense_radius,
                                cost,
                                robot_radius_m,
                            });
                            cases.push(case.clone());
                            ground_of.push(ground);
                        }
                    }
                }
            }
        }
        let starts = groups.iter().map(|_| BatchStart::new()).collect();
        Ok(Plan {
            experiment: self.clone(),
            world,
            groups,
            pairs,
            cases,
            grounds,
            ground_of,
            starts,
            released: 0,
        })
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
pub const RUNS_HEADER: &str = "run,group,case,cell_m,inflation_m,mode,noise,pose_noise,planner,controller,localize,sensor_noise,sense_radius,cost,robot_radius_m,k,seed,reached,failure,time_s,distance_m,replans,expanded,min_clearance_m,time_in_occupied_s,time_in_landmark_cells_s,time_near_obstacles_s,max_accel,localisation_rmse_m,localisation_max_m,mean_nees,replay";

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
        if group.sense_radius != SenseRadius::default() {
            extra += &format!(" --sense-radius {}", group.sense_radius.name());
        }
        let mut grid = String::new();
        if group.robot_radius_m > 0.0 {
            grid += &format!(" --robot-radius {}", group.robot_radius_m);
        }
        if group.cost != CostKind::Unit {
            grid += &format!(" --cost {}", group.cost.name());
        }
        if let Some(r) = e.inflation_radius {
            grid += &format!(" --inflation-radius {r}");
        }
        if e.cost_scaling_factor != default_cost_scaling_factor() {
            grid += &format!(" --cost-scaling-factor {}", e.cost_scaling_factor);
        }
        if group.cost == CostKind::Costmap && e.cost_penalty != default_cost_penalty() {
            grid += &format!(" --cost-penalty {}", e.cost_penalty);
        }
        let world = match (&e.map, &e.scenario) {
            (Some(map), _) => {
                let case = self.world.case(&group.case).expect("a group's case is the world's");
                let unknown = if e.unknown == UnknownSpace::Free { " --unknown free" } else { "" };
                format!(
                    " --map {}{unknown} --start {},{} --goal {},{}",
                    map.display(),
                    case.start.x,
                    case.start.y,
                    case.goal.x,
                    case.goal.y
                )
            }
            (None, scenario) => {
                let scenario =
                    scenario.as_ref().map_or(String::new(), |p| format!(" --scenario {}", p.display()));
                format!(
                    "{scenario} --case {} --cell {} --inflate {}",
                    group.case, group.cell_m, group.inflation_m
                )
            }
        };
        format!(
            "gridnav drive{world}{grid} --mode {} --noise-v {} --noise-w {}{extra} --planner {} --controller {} --seed {seed}",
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
        let mut problem = self.grounds[self.ground_of[g]].retarget(case.start, case.goal)?;
        // Checked when planned; a start inside the zone of a landmark world drives out of it,
        // as `gridnav drive` does.
        problem.check_endpoints(case.start, case.goal, true)?;
        let seed = run_seed(self.experiment.seed, group, k);
        let model = group.cost.model(self.experiment.cost_penalty);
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
            sense_radius: group.sense_radius.cells(case.cell_m),
            ..DriveConfig::default()
        };
        let planner =
            pool.planner(group.planner, model, heuristic, *problem.grid.spec(), problem.goal, false);
        let d = self.starts[g].drive(&self.world, &problem, case.start, planner, controller, &config);
        Ok(Run::of(index, g, k, seed, &d, config.dt))
    }

    /// Lets go of how the groups before `group` began, their runs done: on a large map a start
    /// holds the planner's state after its first plan (6 MB a group on Nav2's warehouse). A run
    /// of such a group made later would begin it again, to the same bytes.
    pub fn release_starts_before(&mut self, group: usize) {
        let group = group.min(self.starts.len());
        for s in self.starts.get_mut(self.released..group).unwrap_or(&mut []) {
            *s = BatchStart::new();
        }
        self.released = self.released.max(group);
    }

    /// Whether the figures pool a map's start/goal pairs: they are samples of the map's tasks,
    /// not an axis, and one line or box per pair would bury the axes that are.
    pub fn pools_pairs(&self) -> bool {
        self.experiment.map.is_some()
    }

    /// The time figure's row of each group, and how many rows: one per group, or on a map one
    /// per combination of the other axes, its pairs pooled.
    fn time_rows(&self) -> (Vec<usize>, usize) {
        if !self.pools_pairs() {
            return ((0..self.groups.len()).collect(), self.groups.len());
        }
        let label = labeller(self);
        let mut names: Vec<String> = Vec::new();
        let rows = self
            .groups
            .iter()
            .map(|g| {
                let name = label(g, true);
                names.iter().position(|n| *n == name).unwrap_or_else(|| {
                    names.push(name);
                    names.len() - 1
                })
            })
            .collect();
        (rows, names.len())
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
        // By their place in `RUNS_HEADER`: run, group, the group's coordinates, then these.
        let index: u64 = cols[0].parse().ok()?;
        let group: usize = cols[1].parse().ok()?;
        let m = &cols[2 + GROUP_COLUMNS..];
        let (g, k) = self.locate(index);
        if g != group || g >= self.groups.len() || m[0].parse::<u64>().ok()? != k {
            return None;
        }
        let f = |i: usize| m[i].parse::<f64>().ok();
        let opt = |i: usize| if m[i].is_empty() { Some(None) } else { f(i).map(Some) };
        let run = Run {
            index,
            group,
            k,
            seed: m[1].parse().ok()?,
            reached: m[2].parse().ok()?,
            failure: m[3].to_string(),
            time_s: f(4)?,
            distance_m: f(5)?,
            replans: m[6].parse().ok()?,
            expanded: m[7].parse().ok()?,
            min_clearance_m: f(8)?,
            time_in_occupied_s: f(9)?,
            time_in_landmark_cells_s: f(10)?,
            time_near_obstacles_s: f(11)?,
            max_accel: f(12)?,
            localisation_rmse_m: opt(13)?,
            localisation_max_m: opt(14)?,
            mean_nees: opt(15)?,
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
    plan.groups.iter().zip(by_group).map(|(g, rs)| GroupSummary::of(g, &rs)).collect()
}

impl GroupSummary {
    /// A group's statistics from its runs.
    pub fn of(g: &Group, rs: &[&Run]) -> GroupSummary {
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
            time_in_occupied_s: stats::spread(&rs.iter().map(|r| r.time_in_occupied_s).collect::<Vec<_>>()),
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
    }
}

/// A group's times to the goal as a box plot's quantiles (p5, p25, p50, p75, p95) and count.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeBox {
    pub q: [f64; 5],
    pub n: usize,
}

impl TimeBox {
    fn of(mut t: Vec<f64>) -> TimeBox {
        t.sort_by(f64::total_cmp);
        TimeBox { q: [0.05, 0.25, 0.5, 0.75, 0.95].map(|p| stats::quantile(&t, p)), n: t.len() }
    }
}

/// Summaries made as runs arrive in run order (a group's runs are consecutive): it holds one
/// group's runs at a time, and the time of each run that arrived for the time figure (8 bytes a
/// run), so a million runs are summarised in the memory of one group and 8 MB.
#[derive(Debug)]
pub struct Tally {
    groups: Vec<Group>,
    /// The runs of the group being gathered.
    gathering: Vec<Run>,
    /// The time figure's row of each group, and each row's times to the goal.
    row_of: Vec<usize>,
    times: Vec<Vec<f64>>,
    tallied: Tallied,
}

/// What a tally found: every group's summary, each row of the time figure, and the counts.
#[derive(Debug, Clone, Default)]
pub struct Tallied {
    pub summaries: Vec<GroupSummary>,
    /// By the time figure's row: a group's, or on a map the pooled pairs' of one combination.
    pub times: Vec<TimeBox>,
    pub runs: u64,
    pub reached: u64,
}

impl Tally {
    pub fn new(plan: &Plan) -> Self {
        let (row_of, rows) = plan.time_rows();
        Tally {
            groups: plan.groups.clone(),
            gathering: Vec::new(),
            row_of,
            times: vec![Vec::new(); rows],
            tallied: Tallied::default(),
        }
    }

    /// Adds the next run; runs must come in run order (any subset of them, a shard's).
    pub fn add(&mut self, run: Run) {
        assert!(
            run.group >= self.tallied.summaries.len(),
            "runs are tallied in run order: run {} of group {} came after group {}",
            run.index,
            run.group,
            self.tallied.summaries.len()
        );
        self.close_before(run.group);
        self.tallied.runs += 1;
        self.tallied.reached += run.reached as u64;
        if run.reached {
            self.times[self.row_of[run.group]].push(run.time_s);
        }
        self.gathering.push(run);
    }

    /// Summarises every group before `group` (those with no runs too). The runs gathered are
    /// all of one group, the last one added to.
    fn close_before(&mut self, group: usize) {
        while self.tallied.summaries.len() < group {
            let g = self.tallied.summaries.len();
            let mine = if self.gathering.first().is_some_and(|r| r.group == g) {
                std::mem::take(&mut self.gathering)
            } else {
                Vec::new()
            };
            let mine: Vec<&Run> = mine.iter().collect();
            self.tallied.summaries.push(GroupSummary::of(&self.groups[g], &mine));
        }
    }

    pub fn finish(mut self) -> Tallied {
        self.close_before(self.groups.len());
        self.tallied.times = self.times.into_iter().map(TimeBox::of).collect();
        self.tallied
    }
}

/// What tells groups apart in a label: the axes with more than one value. A map's pairs are
/// pooled ([`Plan::pools_pairs`]): its label leaves the pair out.
fn labeller(plan: &Plan) -> impl Fn(&Group, bool) -> String + '_ {
    let cells: std::collections::BTreeSet<u64> = plan.groups.iter().map(|x| x.cell_m.to_bits()).collect();
    let cells_vary = cells.len() > 1;
    move |g, with_noise| {
        let l = label(plan, g, with_noise, cells_vary);
        if l.is_empty() { format!("{} pairs", plan.pairs.len()) } else { l }
    }
}

fn label(plan: &Plan, g: &Group, with_noise: bool, cells_vary: bool) -> String {
    let e = &plan.experiment;
    let mut parts = if plan.pools_pairs() { Vec::new() } else { vec![g.case.clone()] };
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
    if e.sense_radius.len() > 1 {
        parts.push(format!("sensing {}", g.sense_radius.name()));
    }
    if e.costs.len() > 1 {
        parts.push(g.cost.name().to_string());
    }
    if e.robot_radius.len() > 1 {
        parts.push(format!("radius {} m", g.robot_radius_m));
    }
    parts.join(" ")
}

/// The experiment's figures: success rate against noise with Wilson intervals, one series per
/// group of the other axes; and the time to the goal of every group as box plots. On a map the
/// pairs are pooled: a point counts the runs of every pair.
pub fn figures(
    plan: &Plan,
    tallied: &Tallied,
) -> (crate::figure::chart::RateChart, crate::figure::chart::BoxChart) {
    let label = labeller(plan);
    use crate::figure::chart::{BoxChart, BoxRow, RateChart, RateSeries};
    // (series, noise) -> (reached, runs), in the order first met: a point per group, or on a
    // map per combination of the other axes.
    let mut counts: Vec<(String, f64, usize, usize)> = Vec::new();
    for s in &tallied.summaries {
        let name = label(&s.group, false);
        let pooled =
            plan.pools_pairs().then(|| counts.iter_mut().find(|c| c.0 == name && c.1 == s.group.noise));
        match pooled.flatten() {
            Some(c) => (c.2, c.3) = (c.2 + s.reached, c.3 + s.n),
            None => counts.push((name, s.group.noise, s.reached, s.n)),
        }
    }
    let mut series: Vec<RateSeries> = Vec::new();
    for (name, noise, reached, n) in counts {
        let (lo, hi) = stats::wilson(reached, n);
        let point = (noise, if n == 0 { 0.0 } else { reached as f64 / n as f64 }, lo, hi);
        match series.iter_mut().find(|x| x.label == name) {
            Some(x) => x.points.push(point),
            None => series.push(RateSeries { label: name, points: vec![point] }),
        }
    }
    let n = plan.experiment.seeds;
    let per_point = if plan.pools_pairs() {
        format!("{} start/goal pairs x {n} seeds per point", plan.pairs.len())
    } else {
        format!("{n} seeds per point")
    };
    let rates = RateChart {
        title: format!("{}: success rate against noise", plan.experiment.name),
        x_label: "noise sd on v [m/s] and omega [rad/s]".into(),
        y_label: "reached the goal (95 % Wilson interval)".into(),
        series,
        caption: format!("{per_point}; {} runs in all.", tallied.runs),
    };
    let (row_of, _) = plan.time_rows();
    let mut rows: Vec<BoxRow> = Vec::new();
    for (g, &r) in plan.groups.iter().zip(&row_of) {
        if r == rows.len() {
            let t = &tallied.times[r];
            rows.push(BoxRow { label: label(g, true), q: t.q, n: t.n });
        }
    }
    let pooled = if plan.pools_pairs() { ", every pair's pooled" } else { "" };
    let boxes = BoxChart {
        title: format!("{}: time to the goal", plan.experiment.name),
        x_label: "time [s] (whiskers p5 and p95, box p25 to p75, line: median)".into(),
        rows,
        caption: format!("Over the runs that reached the goal{pooled}."),
    };
    (rates, boxes)
}

/// The summaries as CSV, one row per group.
pub fn summary_csv(summaries: &[GroupSummary]) -> String {
    let mut out = String::from(
        "group,case,cell_m,inflation_m,mode,noise,pose_noise,planner,controller,localize,sensor_noise,sense_radius,cost,robot_radius_m,n,reached,success_rate,success_lo,success_hi,collisions,collision_rate,collision_lo,collision_hi,collision_rule_of_three,time_mean_s,time_lo_s,time_hi_s,time_median_s,time_p5_s,time_p95_s,distance_mean_m,distance_lo_m,distance_hi_m,distance_median_m,clearance_p5_m,clearance_p50_m,time_in_occupied_mean_s,time_near_obstacles_mean_s,replans_mean,left_map,landmark_entries,landmark_lo,landmark_hi,time_in_landmark_cells_mean_s,mislocalised,localisation_rmse_mean_m,localisation_rmse_p95_m,mean_nees_mean\n",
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
            cases: vec!["A3".into(), "B2".into()],
            modes: vec![DriveMode::Follow, DriveMode::PlanWhileDriving],
            noise: vec![0.2],
            pose_noise: vec![0.0],
            planners: vec![OnlinePlannerKind::DStarLite, OnlinePlannerKind::Replan],
            controllers: vec![ControllerKind::Study, ControllerKind::Pursuit],
            seeds: 4,
            seed: 7,
            ..Experiment::default()
        };
        let mut plan = experiment.plan(world.clone(), "test").unwrap();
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
        plan.release_starts_before(3);
        assert_eq!(plan.starts.iter().filter(|s| s.is_made()).count(), 13);
    }
}
