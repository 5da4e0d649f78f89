//! Many drives at once (one per seed, in parallel) and their summary statistics.

use super::drive::{Departure, Start, depart, drive_departed, drive_planned, follow_plan};
use super::{DriveConfig, DriveMode, DriveRun};
use crate::control::Controller;
use crate::geometry::Point;
use crate::plan::online::{OnlinePlanner, OnlineRun, PlannerPool};
use crate::world::{Problem, World};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::OnceLock;

/// Runs `drive(pool, seed)` for every seed in `seeds`, in parallel, each thread with a pool of
/// the planners its drives used; results come back in seed order, so a batch is as
/// reproducible as a single run whatever the thread count.
pub fn monte_carlo<F>(seeds: std::ops::Range<u64>, drive: F) -> Vec<DriveRun>
where
    F: Fn(&mut PlannerPool, u64) -> DriveRun + Sync,
{
    seeds.into_par_iter().map_init(PlannerPool::default, |pool, seed| drive(pool, seed)).collect()
}

/// How every drive of a batch begins (one problem and configuration, seed and noise aside),
/// made by the first drive that needs it: a follow drive's whole plan, or the first look and
/// plan of a drive that plans while driving, with the planner's state after it. The others
/// drive from it instead of planning their start again, and make the same runs: in the report,
/// the first plans were half of D* Lite's expansions.
#[derive(Debug, Clone, Default)]
pub struct BatchStart(OnceLock<(Start, Begun)>);

#[derive(Debug, Clone)]
enum Begun {
    Follow(OnlineRun),
    Depart(Departure),
}

impl BatchStart {
    pub fn new() -> Self {
        Self::default()
    }

    /// [`drive`](super::drive), begun as the batch's drives begin. Every drive given to one
    /// `BatchStart` must be on the same true map, with planners of the same kind, cost model and
    /// heuristic (a follow plan is reused as made); one that starts elsewhere, senses otherwise
    /// or drives in another mode plans its own start.
    pub fn drive<P: OnlinePlanner, C: Controller>(
        &self,
        world: &World,
        problem: &Problem,
        start: Point,
        mut planner: P,
        controller: C,
        config: &DriveConfig,
    ) -> DriveRun {
        let (made_for, begun) = self.0.get_or_init(|| {
            let begun = match config.mode {
                DriveMode::Follow => Begun::Follow(follow_plan(problem, &mut planner, config)),
                DriveMode::PlanWhileDriving => Begun::Depart(depart(problem, &mut planner, config)),
            };
            (Start::of(problem, config), begun)
        });
        match (begun, config.mode) {
            _ if *made_for != Start::of(problem, config) => {
                super::drive(world, problem, start, planner, controller, config)
            }
            (Begun::Follow(plan), DriveMode::Follow) => {
                drive_planned(world, problem, start, plan, controller, config)
            }
            (Begun::Depart(departure), DriveMode::PlanWhileDriving) => {
                drive_departed(world, problem, start, departure, planner, controller, config)
            }
            _ => super::drive(world, problem, start, planner, controller, config),
        }
    }

    /// Whether a drive has begun it.
    pub fn is_made(&self) -> bool {
        self.0.get().is_some()
    }
}

/// Mean and sample standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stat {
    pub mean: f64,
    pub sd: f64,
    pub min: f64,
    pub max: f64,
}

impl Stat {
    /// From the one statistics module ([`crate::eval::stats`]).
    fn of(values: &[f64]) -> Option<Stat> {
        crate::eval::stats::mean_sd_range(values).map(|(mean, sd, min, max)| Stat { mean, sd, min, max })
    }
}

/// What a batch of drives shows. Time and distance are over the drives that reached the goal;
/// clearance and time in obstacles over all of them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub runs: usize,
    pub reached: usize,
    pub success_rate: f64,
    pub time_s: Option<Stat>,
    pub distance_m: Option<Stat>,
    pub min_clearance_m: Option<Stat>,
    pub time_in_occupied_s: Option<Stat>,
    pub time_in_landmark_cells_s: Option<Stat>,
    pub time_near_landmarks_s: Option<Stat>,
    pub replans: Option<Stat>,
    /// Of drives that steered by an estimate: the RMSE and largest of its position error over
    /// each drive, and its mean NEES; `None` for drives that steered by the truth.
    pub localisation_rmse_m: Option<Stat>,
    pub localisation_max_m: Option<Stat>,
    pub mean_nees: Option<Stat>,
    /// Drives that ended believing they were in the goal cell when they were not.
    pub mislocalised: usize,
}

pub fn summarise(runs: &[DriveRun]) -> Summary {
    let ok: Vec<&DriveRun> = runs.iter().filter(|r| r.reached()).collect();
    let of_ok = |f: fn(&DriveRun) -> f64| Stat::of(&ok.iter().map(|r| f(r)).collect::<Vec<_>>());
    let of_all = |f: fn(&DriveRun) -> f64| Stat::of(&runs.iter().map(f).collect::<Vec<_>>());
    let errors: Vec<super::LocalisationError> = runs.iter().filter_map(|r| r.localisation_error()).collect();
    let of_localised =
        |f: fn(&super::LocalisationError) -> f64| Stat::of(&errors.iter().map(f).collect::<Vec<_>>());
    Summary {
        runs: runs.len(),
        reached: ok.len(),
        success_rate: if runs.is_empty() { 0.0 } else { ok.len() as f64 / runs.len() as f64 },
        time_s: of_ok(|r| r.time_s()),
        distance_m: of_ok(|r| r.distance_m),
        min_clearance_m: of_all(|r| r.min_clearance_m),
        time_in_occupied_s: of_all(|r| r.time_in_occupied_s),
        time_in_landmark_cells_s: of_all(|r| r.time_in_landmark_cells_s),
        time_near_landmarks_s: of_all(|r| r.time_near_landmarks_s),
        replans: of_all(|r| r.replans as f64),
        localisation_rmse_m: of_localised(|e| e.rmse_m),
        localisation_max_m: of_localised(|e| e.max_m),
        mean_nees: of_localised(|e| e.mean_nees),
        mislocalised: runs
            .iter()
            .filter(|r| matches!(r.failure, Some(super::DriveFailure::Mislocalised(_))))
            .count(),
    }
}
