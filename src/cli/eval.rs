//! `gridnav eval`: a Monte Carlo experiment from flags or a file, into a folder; `gridnav eval
//! merge` puts shards together.

use super::usage;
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

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The experiment as a TOML file (see scenarios/sweep.toml); instead of the axis flags.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["scenario", "case", "cell", "inflate", "mode", "noise", "planner", "controller", "localize", "sensor_noise", "particles", "seeds", "seed"])]
    experiment: Option<PathBuf>,
    /// A scenario file for the world [default: the built-in study].
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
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
            let text = std::fs::read_to_string(path)
                .map_err(|error| gridnav::error::Error::Read { path: path.clone(), error })?;
            let source = path.display().to_string();
            return Ok((Experiment::parse(&text, &source)?, source));
        }
        let seeds =
            self.seeds.ok_or_else(|| usage("give --seeds N (runs per group), or --experiment FILE"))?;
        let mut e = Experiment {
            name: "experiment".into(),
            scenario: self.scenario.clone(),
            cases: self.case.clone(),
            cells: self.cell.clone(),
            inflation: self.inflate,
            modes: vec![DriveMode::PlanWhileDriving],
            noise: vec![0.2],
            pose_noise: vec![0.0],
            grids: Vec::new(),
            planners: vec![OnlinePlannerKind::DStarLite],
            controllers: vec![ControllerKind::Study],
            localize: self.localize.iter().map(|l| l.localize()).collect(),
            sensor_noise: if self.sensor_noise.is_empty() { vec![1.0] } else { self.sensor_noise.clone() },
            particles: self.particles as usize,
            heuristic: None,
            max_time_s: None,
            seeds,
            seed: self.seed.unwrap_or(1),
        };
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

fn world_of(e: &Experiment) -> Result<gridnav::world::World> {
    Ok(match &e.scenario {
        Some(path) => gridnav::world::scenario::load(path)?,
        None => gridnav::world::builtin(),
    })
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
        let plan = experiment.plan(world_of(&experiment)?, "the first shard's experiment.json")?;
        let runs = merge(&plan, &dirs, &out)?;
        println!(
            "merged {} shards: {} runs of {} groups into {}",
            dirs.len(),
            runs.len(),
            plan.groups.len(),
            out.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let a = a.run;
    let out = a.out.clone().ok_or_else(|| usage("give --out DIR for the outputs"))?;
    let (experiment, source) = a.experiment()?;
    let plan = experiment.plan(world_of(&experiment)?, &source)?;
    let bar = progress_bar(a.quiet);
    let report = |done: u64, total: u64| {
        if let Some(b) = &bar {
            b.set_length(total);
            b.set_position(done);
        }
    };
    let runs = execute(&plan, &out, a.shard, a.resume, &report)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let reached = runs.iter().filter(|r| r.reached).count();
    println!(
        "{} runs of {} groups ({}): {} reached the goal; wrote {}",
        runs.len(),
        plan.groups.len(),
        a.shard.map_or("all".to_string(), |s| format!("shard {}/{}", s.k, s.n)),
        reached,
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
