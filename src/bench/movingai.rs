//! The Moving AI benchmark: every scenario of a map planned by gridnav's A* and JPS (octile,
//! no corner cutting), each planner in its own pass, and checked against its published optimal
//! length; a fixed subsample also planned by the `pathfinding` crate's `astar` in the same
//! process, in rounds that time the peer and ours moments apart, for the ratios. JPS runs
//! twice: with its jump table (built once per map, timed apart) and scanning bit rows.

use crate::error::Result;
use crate::grid::{Cell, OccupancyGrid};
use crate::plan::{AStar, CostModel, Heuristic, Jps, MOVES, Planner, Precompute};
use crate::world::movingai::{Query, load_scen};
use serde::Serialize;
use std::path::Path;
use std::time::{Duration, Instant};

/// Published lengths are rounded to about 6 significant digits.
pub const TOLERANCE: f64 = 1e-5;

/// A scenario whose cost differs from the published optimum.
#[derive(Debug, Clone, Serialize)]
pub struct Mismatch {
    pub line: usize,
    pub planner: &'static str,
    pub expected: f64,
    pub got: Option<f64>,
}

/// One map's results.
#[derive(Debug, Clone, Serialize)]
pub struct MapReport {
    pub map: String,
    pub cells: usize,
    pub queries: usize,
    pub mismatches: Vec<Mismatch>,
    /// Queries the peer plans (every `every`-th).
    pub subsample: usize,
    /// Mean microseconds per query (search and path) over every query of the map, each planner
    /// in its own pass; `jps_us` includes the jump table's build shared out over them; `peer_us`
    /// over the subsample.
    pub astar_us: f64,
    pub jps_us: f64,
    /// JPS without its table, scanning bit rows.
    pub jps_scan_us: f64,
    pub peer_us: f64,
    /// Building JPS's jump table for the map, once.
    pub table_ms: f64,
    /// Nodes expanded over all queries.
    pub astar_expanded: usize,
    pub jps_expanded: usize,
    /// Peer time over ours on the subsample: the median over [`ROUNDS`] rounds, each a strided
    /// part of it planned by the peer and then by each of ours, each in its own pass.
    pub ratio_astar: f64,
    pub ratio_jps: f64,
    pub ratio_jps_scan: f64,
    /// The rounds the ratios are the medians of (fewer than [`ROUNDS`] for a small subsample).
    pub ratio_rounds: usize,
    /// The lowest and highest round's ratio, for A*, JPS and JPS scanning: how far the machine
    /// moved them while the map ran.
    pub ratio_spread: [[f64; 2]; 3],
}

/// The rounds of the ratios: an odd number, so that the median is one round's.
pub const ROUNDS: usize = 5;

/// The least time a round's pass is timed for: a shorter one is repeated until it has run this
/// long, and its mean taken.
const MIN_PASS: Duration = Duration::from_millis(5);

/// Mean microseconds per pass of `pass`, repeated until the passes (with one already timed at
/// `first`, if not zero) have run for [`MIN_PASS`].
fn per_pass(first: Duration, mut pass: impl FnMut()) -> f64 {
    let (mut total, mut passes) = (first, u32::from(!first.is_zero()));
    while passes == 0 || total < MIN_PASS {
        let t = Instant::now();
        pass();
        total += t.elapsed();
        passes += 1;
    }
    total.as_secs_f64() * 1e6 / passes as f64
}

/// The median and range of some ratios.
struct Spread {
    median: f64,
    low: f64,
    high: f64,
}

impl Spread {
    fn of(values: &[f64]) -> Spread {
        let low = values.iter().copied().fold(f64::INFINITY, f64::min);
        let high = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Spread { median: median(values.to_vec()), low, high }
    }
}

/// The peer's integer costs: exact enough (1.414214 for sqrt 2) for the published lengths.
const PEER_STRAIGHT: u64 = 1_000_000;
const PEER_DIAGONAL: u64 = 1_414_214;

/// The `pathfinding` crate's A* on the same grid and move rule; its cost in straight moves.
pub fn peer_astar(grid: &OccupancyGrid, start: Cell, goal: Cell) -> Option<f64> {
    let spec = *grid.spec();
    let free = |c: Cell| !grid.is_obstacle(c);
    let successors = |&c: &Cell| {
        MOVES.iter().filter_map(move |&(dc, dr, diagonal)| {
            let n = spec.offset(c, dc, dr)?;
            if !free(n) || (diagonal && !(free(Cell::new(n.col, c.row)) && free(Cell::new(c.col, n.row)))) {
                return None;
            }
            Some((n, if diagonal { PEER_DIAGONAL } else { PEER_STRAIGHT }))
        })
    };
    let heuristic = |c: &Cell| {
        // Rounded down so that it never overestimates the peer's own costs.
        crate::plan::cost::octile_ticks(
            c.col.abs_diff(goal.col),
            c.row.abs_diff(goal.row),
            PEER_STRAIGHT,
            PEER_DIAGONAL,
        )
    };
    pathfinding::prelude::astar(&start, successors, heuristic, |c| *c == goal)
        .map(|(_, cost)| cost as f64 / PEER_STRAIGHT as f64)
}

/// Whether `got` (none: no path) misses the published `expected` length.
pub(crate) fn mismatch(expected: f64, got: Option<f64>) -> bool {
    got.is_none_or(|g| (g - expected).abs() > TOLERANCE * expected.max(1.0))
}

/// Runs every query of a `.map.scen` (and its map), each planner in its own pass over them all
/// (so no planner's state is evicted from the cache by another's between its queries), checking
/// every answer; then the queries `0, every, 2 every, ...` in [`ROUNDS`] rounds, the peer and
/// each of ours in its own pass in each round, for the ratios. A query's time is its search and
/// its path.
pub fn run_map(scen: &Path, every: usize) -> Result<MapReport> {
    let (grid, queries) = load_scen(scen)?;
    let model = CostModel::Octile { corner_cutting: false };
    let mut astar = AStar::new(model, Heuristic::Octile);
    let mut jps = Jps::new();
    let t = Instant::now();
    jps.precompute(&grid);
    let table = t.elapsed();
    let mut scan = Jps::with_precompute(Precompute::Never);
    let mut report = MapReport {
        map: scen.file_name().map(|n| n.to_string_lossy().replace(".map.scen", "")).unwrap_or_default(),
        cells: grid.spec().len(),
        queries: queries.len(),
        mismatches: Vec::new(),
        subsample: 0,
        astar_us: 0.0,
        jps_us: 0.0,
        jps_scan_us: 0.0,
        peer_us: 0.0,
        table_ms: table.as_secs_f64() * 1e3,
        astar_expanded: 0,
        jps_expanded: 0,
        ratio_astar: 0.0,
        ratio_jps: 0.0,
        ratio_jps_scan: 0.0,
        ratio_rounds: 0,
        ratio_spread: [[f64::NAN; 2]; 3],
    };
    let sample: Vec<&Query> = if every == 0 { Vec::new() } else { queries.iter().step_by(every).collect() };
    report.subsample = sample.len();
    // One planner over some queries: its time, what it expanded, and every answer checked.
    let pass = |name: &'static str, planner: &mut dyn Planner, qs: &[&Query], report: &mut MapReport| {
        let t = Instant::now();
        let answers: Vec<_> = qs.iter().map(|q| planner.plan(&grid, q.start, q.goal).ok()).collect();
        let time = t.elapsed();
        let mut expanded = 0;
        for (q, a) in qs.iter().zip(&answers) {
            expanded += a.as_ref().map_or(0, |p| p.expanded);
            let got = a.as_ref().map(|p| p.cost);
            if mismatch(q.optimal, got) {
                report.mismatches.push(Mismatch { line: q.line, planner: name, expected: q.optimal, got });
            }
        }
        (time, expanded)
    };
    let all: Vec<&Query> = queries.iter().collect();
    let (t_astar, e_astar) = pass("astar", &mut astar, &all, &mut report);
    let (t_jps, e_jps) = pass("jps", &mut jps, &all, &mut report);
    let (t_scan, _) = pass("jps-scan", &mut scan, &all, &mut report);
    report.astar_expanded = e_astar;
    report.jps_expanded = e_jps;
    // The ratios, over the subsample split into strided rounds (each round spans the buckets
    // as the whole does): in each, the peer plans the round's queries and then each of ours
    // does, so that both sides of a round's ratio are timed within moments of each other; the
    // ratio is the median over the rounds. A round's pass is repeated until it has run for
    // `MIN_PASS`, so that a round of a few short queries is not timed in microseconds.
    let rounds = ROUNDS.min(sample.len()).max(1);
    let mut peer_time = Duration::ZERO;
    let mut by_round: [Vec<f64>; 3] = Default::default();
    let table_per_query = table.as_secs_f64() * 1e6 / report.queries.max(1) as f64;
    for r in 0..rounds {
        let round: Vec<&Query> = sample.iter().skip(r).step_by(rounds).copied().collect();
        if round.is_empty() {
            continue;
        }
        let t = Instant::now();
        let peer: Vec<_> = round.iter().map(|q| peer_astar(&grid, q.start, q.goal)).collect();
        let first = t.elapsed();
        peer_time += first;
        for (q, p) in round.iter().zip(peer) {
            if mismatch(q.optimal, p) {
                report.mismatches.push(Mismatch {
                    line: q.line,
                    planner: "pathfinding",
                    expected: q.optimal,
                    got: p,
                });
            }
        }
        let peer_us = per_pass(first, || {
            for q in &round {
                std::hint::black_box(peer_astar(&grid, q.start, q.goal));
            }
        }) / round.len() as f64;
        // Ours on the round's queries (their answers were checked above).
        let planners: [(&mut dyn Planner, f64); 3] =
            [(&mut astar, 0.0), (&mut jps, table_per_query), (&mut scan, 0.0)];
        for (k, (planner, extra)) in planners.into_iter().enumerate() {
            let plan_round = || {
                for q in &round {
                    std::hint::black_box(planner.plan(&grid, q.start, q.goal).ok());
                }
            };
            let ours_us = per_pass(Duration::ZERO, plan_round) / round.len() as f64 + extra;
            by_round[k].push(peer_us / ours_us);
        }
    }
    let per = |t: Duration, n: usize| t.as_secs_f64() * 1e6 / n.max(1) as f64;
    report.astar_us = per(t_astar, report.queries);
    report.jps_us = per(t_jps, report.queries) + table_per_query;
    report.jps_scan_us = per(t_scan, report.queries);
    report.peer_us = per(peer_time, report.subsample);
    let [a, j, s] = by_round.map(|ratios| Spread::of(&ratios));
    (report.ratio_astar, report.ratio_jps, report.ratio_jps_scan) = (a.median, j.median, s.median);
    report.ratio_rounds = rounds;
    report.ratio_spread = [[a.low, a.high], [j.low, j.high], [s.low, s.high]];
    Ok(report)
}

/// The median of some ratios (NaN for none).
pub fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    match values.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => values[n / 2],
        n => (values[n / 2 - 1] + values[n / 2]) / 2.0,
    }
}
