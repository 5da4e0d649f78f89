//! `gridnav eval`: a Monte Carlo experiment from flags or a file, into a folder; `gridnav eval
//! merge` puts shards together.

use super::{CostArg, UnknownArg, usage};
use anyhow::Result;
use clap::{Subcommand, ValueEnum};
use gridnav::eval::output::{Shard, execute, merge, merged_experiment};
use gridnav::eval::{ControllerKind, Experiment};
use gridnav::plan::online::OnlinePlannerKind;
use gridnav::sim::DriveMode;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct EvalArgs {
    #[command(subcommand)]
    command: Option<EvalCommand>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Subcommand, Debug)]
enum EvalCommand {
    /// Merges the folders of every shard of one experiment into what one unsharded run writes.
    Merge {
        /// The shard folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The merged folder (new, or without runs).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

#[derive(ValueEnum, Debug, Clone, Copy)]
enum ModeArg {
    Follow,
    PlanWhileDriving,
}

#[derive(ValueEnum, Debug, Clone, Copy)]
enum PlannerArg {
    DstarLite,
    Replan,
}

#[derive(ValueEnum, Debug, Clone, Copy)]
enum ControllerArg {
    Study,
    Pursuit,
}

fn parse_pair(s: &str) -> Result<[f64; 4], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>().map_err(|_| format!("`{x}` is not a number")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [a, b, c, d] if v.iter().all(|x| x.is_finite()) => Ok([a, b, c, d]),
        _ => Err(format!("a pair is X0,Y0,X1,Y1: four finite numbers, got `{s}`")),
    }
}

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The experiment as a TOML file (see scenarios/sweep.toml); instead of the axis flags.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["scenario", "case", "cell", "inflate", "mode", "noise", "planner", "controller", "localize", "sensor_noise", "particles", "seeds", "seed", "unknown", "pair", "draw_pairs", "min_distance", "sense_radius", "cost", "robot_radius", "inflation_radius", "cost_scaling_factor", "cost_penalty"])]
    experiment: Option<PathBuf>,
    /// A scenario file for the world [default: the built-in study].
    #[arg(long, value_name = "FILE", conflicts_with = "map")]
    scenario: Option<PathBuf>,
    /// A map file as the world (Moving AI `.map`, ROS map_server `.yaml`), its cases start/goal
    /// pairs (--pair or --draw-pairs). With --experiment: where the experiment's map is.
    #[arg(long, value_name = "FILE")]
    map: Option<PathBuf>,
    /// What a ROS map's unknown cells are.
    #[arg(long, value_enum, default_value = "blocked")]
    unknown: UnknownArg,
    /// A start/goal pair on the map, in metres (repeat for more: p1, p2, ...).
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_pair, allow_hyphen_values = true)]
    pair: Vec<[f64; 4]>,
    /// Draw N start/goal pairs on the map at random (seeded by --seed), from the cells every
    /// group can stand on, each goal reachable from its start.
    #[arg(long, value_name = "N", conflicts_with = "pair", requires = "map")]
    draw_pairs: Option<usize>,
    /// With --draw-pairs: the least distance from start to goal, m.
    #[arg(long, value_name = "D", default_value_t = 0.0, requires = "draw_pairs")]
    min_distance: f64,
    /// Sensing radii: cells (1: the 8 neighbours), or metres as `0.5m` [default: 1].
    #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = gridnav::sim::SenseRadius::parse)]
    sense_radius: Vec<gridnav::sim::SenseRadius>,
    /// Cost models: unit (the study's binary one), octile, costmap (graded costs around
    /// obstacles) [default: unit].
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
    cost: Vec<CostArg>,
    /// Robot radii, m: cells within one of an obstacle are blocked [default: 0, none].
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    robot_radius: Vec<f64>,
    /// Where graded costs fall to 0, m [default: 0.55 for the costmap model, none otherwise].
    #[arg(long, value_name = "D")]
    inflation_radius: Option<f64>,
    /// How fast graded costs fall beyond the robot radius, 1/m (Nav2's cost_scaling_factor).
    #[arg(long, value_name = "K", default_value_t = gridnav::grid::InflationLayer::NAV2.cost_scaling_factor)]
    cost_scaling_factor: f64,
    /// The costmap model's charge for a cell's cost: a move's length x (1 + P cost / 252).
    #[arg(long, value_name = "P", default_value_t = gridnav::plan::cost::DEFAULT_PENALTY)]
    cost_penalty: f64,
    /// Cases [default: all the world's].
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    case: Vec<String>,
    /// Cell sizes in metres [default: each case's own].
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    cell: Vec<f64>,
    /// Inflation radius in metres [default: each case's own].
    #[arg(long, value_name = "RHO")]
    inflate: Option<f64>,
    /// Drive modes [default: plan-while-driving].
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
    mode: Vec<ModeArg>,
    /// Noise levels: one standard deviation for v (m/s) and omega (rad/s), as the study [default: 0.2].
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    noise: Vec<f64>,
    /// Online planners [default: dstar-lite].
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
    planner: Vec<PlannerArg>,
    /// Controllers [default: study].
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
    controller: Vec<ControllerArg>,
    /// What the robot steers by: the truth, or an estimate (odometry, ekf, pf) [default: truth].
    #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
    localize: Vec<super::drive::LocalizeArg>,
    /// The landmark sensor's noise as multiples of ds1's camera (0.05 m, 0.02 rad), for the
    /// estimators that see landmarks [default: 1].
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    sensor_noise: Vec<f64>,
    /// Particles of the particle filter.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    particles: u32,
    /// Runs per group.
    #[arg(long, value_name = "N")]
    seeds: Option<u64>,
    /// The experiment's seed [default: 1].
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// The folder the outputs go to.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Complete what a stopped run of the same experiment left in --out.
    #[arg(long)]
    resume: bool,
    /// Run only the K-th of N shares of the runs (K/N, 1-based); merge them with `gridnav eval merge`.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
    shard: Option<Shard>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

impl RunArgs {
    fn experiment(&self) -> Result<(Experiment, String)> {
        if let Some(path) = &self.experiment {
            let mut e = Experiment::load(path)?;
            if let Some(map) = &self.map {
                if e.map.is_none() {
                    return Err(usage(format!("--map: {} names no map to replace", path.display())));
                }
                e.map = Some(map.clone());
            }
            return Ok((e, path.display().to_string()));
        }
        let seeds =
            self.seeds.ok_or_else(|| usage("give --seeds N (runs per group), or --experiment FILE"))?;
        let mut e = Experiment {
            scenario: self.scenario.clone(),
            map: self.map.clone(),
            unknown: self.unknown.space(),
            pairs: self.pair.clone(),
            draw_pairs: self
                .draw_pairs
                .map(|count| gridnav::eval::pairs::DrawPairs { count, min_distance_m: self.min_distance }),
            cases: self.case.clone(),
            cells: self.cell.clone(),
            inflation: self.inflate,
            localize: self.localize.iter().map(|l| l.localize()).collect(),
            sensor_noise: if self.sensor_noise.is_empty() { vec![1.0] } else { self.sensor_noise.clone() },
            particles: self.particles as usize,
            inflation_radius: self.inflation_radius,
            cost_scaling_factor: self.cost_scaling_factor,
            cost_penalty: self.cost_penalty,
            seeds,
            seed: self.seed.unwrap_or(1),
            ..Experiment::default()
        };
        if !self.sense_radius.is_empty() {
            e.sense_radius = self.sense_radius.clone();
        }
        if !self.robot_radius.is_empty() {
            e.robot_radius = self.robot_radius.clone();
        }
        if !self.cost.is_empty() {
            e.costs = self.cost.iter().map(|c| c.kind()).collect();
        }
        if !self.mode.is_empty() {
            e.modes = self
                .mode
                .iter()
                .map(|m| match m {
                    ModeArg::Follow => DriveMode::Follow,
                    ModeArg::PlanWhileDriving => DriveMode::PlanWhileDriving,
                })
                .collect();
        }
        if !self.noise.is_empty() {
            e.noise = self.noise.clone();
        }
        if e.localize.is_empty() {
            e.localize = vec![gridnav::estimate::Localize::Truth];
        }
        if !self.planner.is_empty() {
            e.planners = self
                .planner
                .iter()
                .map(|p| match p {
                    PlannerArg::DstarLite => OnlinePlannerKind::DStarLite,
                    PlannerArg::Replan => OnlinePlannerKind::Replan,
                })
                .collect();
        }
        if !self.controller.is_empty() {
            e.controllers = self
                .controller
                .iter()
                .map(|c| match c {
                    ControllerArg::Study => ControllerKind::Study,
                    ControllerArg::Pursuit => ControllerKind::Pursuit,
                })
                .collect();
        }
        Ok((e, "the command line".into()))
    }
}

/// A progress bar on stderr when it is a terminal and not `--quiet`.
fn progress_bar(quiet: bool) -> Option<indicatif::ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:40} {pos}/{len} runs  {per_sec}  {elapsed} elapsed, {eta} left",
    ) {
        bar.set_style(style);
    }
    Some(bar)
}

pub fn run(a: EvalArgs) -> Result<ExitCode> {
    if let Some(EvalCommand::Merge { dirs, out }) = a.command {
        let experiment = merged_experiment(&dirs)?;
        let plan = experiment.open("the first shard's experiment.json")?;
        let runs = merge(&plan, &dirs, &out)?;
        println!(
            "merged {} shards: {} runs of {} groups into {}",
            dirs.len(),
            runs.runs,
            plan.groups.len(),
            out.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let a = a.run;
    let out = a.out.clone().ok_or_else(|| usage("give --out DIR for the outputs"))?;
    let (experiment, source) = a.experiment()?;
    let mut plan = experiment.open(&source)?;
    let bar = progress_bar(a.quiet);
    let report = |done: u64, total: u64| {
        if let Some(b) = &bar {
            b.set_length(total);
            b.set_position(done);
        }
    };
    let runs = execute(&mut plan, &out, a.shard, a.resume, &report)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let reached = runs.reached;
    println!(
        "{} runs of {} groups ({}): {} reached the goal; wrote {}",
        runs.runs,
        plan.groups.len(),
        a.shard.map_or("all".to_string(), |s| format!("shard {}/{}", s.k, s.n)),
        reached,
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
