//! The Moving AI benchmark: every scenario of a map planned by gridnav's A* and JPS (octile,
//! no corner cutting) and checked against its published optimal length; a fixed subsample also
//! planned by the `pathfinding` crate's `astar` in the same process, for timing. JPS runs twice:
//! with its jump table (built once per map, timed apart) and scanning bit rows.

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
    /// Queries in the timed subsample.
    pub subsample: usize,
    /// Mean microseconds per query on the subsample; `jps_us` includes the jump table's build
    /// shared out over every query of the map.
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
    /// Peer time over ours, on the subsample.
    pub ratio_astar: f64,
    pub ratio_jps: f64,
    pub ratio_jps_scan: f64,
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
        let (dx, dy) = (c.col.abs_diff(goal.col) as u64, c.row.abs_diff(goal.row) as u64);
        let (big, small) = (dx.max(dy), dx.min(dy));
        // Rounded down so that it never overestimates the peer's own costs.
        (big - small) * PEER_STRAIGHT + small * PEER_DIAGONAL
    };
    pathfinding::prelude::astar(&start, successors, heuristic, |c| *c == goal)
        .map(|(_, cost)| cost as f64 / PEER_STRAIGHT as f64)
}

fn mismatch(expected: f64, got: Option<f64>) -> bool {
    got.is_none_or(|g| (g - expected).abs() > TOLERANCE * expected.max(1.0))
}

/// Runs every query of a `.map.scen` (and its map); times queries `0, every, 2 every, ...` with
/// all three planners.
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
    };
    let (mut t_astar, mut t_jps, mut t_scan, mut t_peer) =
        (Duration::ZERO, Duration::ZERO, Duration::ZERO, Duration::ZERO);
    for (k, q) in queries.iter().enumerate() {
        let Query { start, goal, optimal, line, .. } = *q;
        let timed = every > 0 && k % every == 0;
        let t = Instant::now();
        let a = astar.plan(&grid, start, goal).ok();
        let ta = t.elapsed();
        let t = Instant::now();
        let j = jps.plan(&grid, start, goal).ok();
        let tj = t.elapsed();
        let t = Instant::now();
        let b = scan.plan(&grid, start, goal).ok();
        let tb = t.elapsed();
        report.astar_expanded += a.as_ref().map_or(0, |p| p.expanded);
        report.jps_expanded += j.as_ref().map_or(0, |p| p.expanded);
        for (planner, got) in
            [("astar", a.map(|p| p.cost)), ("jps", j.map(|p| p.cost)), ("jps-scan", b.map(|p| p.cost))]
        {
            if mismatch(optimal, got) {
                report.mismatches.push(Mismatch { line, planner, expected: optimal, got });
            }
        }
        if timed {
            let t = Instant::now();
            let p = peer_astar(&grid, start, goal);
            t_peer += t.elapsed();
            t_astar += ta;
            t_jps += tj;
            t_scan += tb;
            report.subsample += 1;
            if mismatch(optimal, p) {
                report.mismatches.push(Mismatch { line, planner: "pathfinding", expected: optimal, got: p });
            }
        }
    }
    let per = |t: Duration| t.as_secs_f64() * 1e6 / report.subsample.max(1) as f64;
    report.astar_us = per(t_astar);
    report.jps_us = per(t_jps) + table.as_secs_f64() * 1e6 / report.queries.max(1) as f64;
    report.jps_scan_us = per(t_scan);
    report.peer_us = per(t_peer);
    report.ratio_astar = report.peer_us / report.astar_us;
    report.ratio_jps = report.peer_us / report.jps_us;
    report.ratio_jps_scan = report.peer_us / report.jps_scan_us;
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
