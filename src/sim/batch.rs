//! Many drives at once (one per seed, in parallel) and their summary statistics.

use super::DriveRun;
use crate::plan::online::PlannerPool;
use rayon::prelude::*;
use serde::Serialize;

/// Runs `drive(pool, seed)` for every seed in `seeds`, in parallel, each thread with a pool of
/// the planners its drives used; results come back in seed order, so a batch is as
/// reproducible as a single run whatever the thread count.
pub fn monte_carlo<F>(seeds: std::ops::Range<u64>, drive: F) -> Vec<DriveRun>
where
    F: Fn(&mut PlannerPool, u64) -> DriveRun + Sync,
{
    seeds.into_par_iter().map_init(PlannerPool::default, |pool, seed| drive(pool, seed)).collect()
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
}

pub fn summarise(runs: &[DriveRun]) -> Summary {
    let ok: Vec<&DriveRun> = runs.iter().filter(|r| r.reached()).collect();
    let of_ok = |f: fn(&DriveRun) -> f64| Stat::of(&ok.iter().map(|r| f(r)).collect::<Vec<_>>());
    let of_all = |f: fn(&DriveRun) -> f64| Stat::of(&runs.iter().map(f).collect::<Vec<_>>());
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
    }
}
