//! gridnav against warthog, ShortestPathLab's C++ pathfinding library (Harabor et al.), on the
//! Moving AI maps: warthog-core's `warthog --alg astar` and warthog-jps's `warthog-jps --alg
//! jps2+`, built by the user, run on the same scenario files, and their per-query search times
//! (which they time themselves, in nanoseconds) set beside gridnav's timed the same way: one
//! clock around each query's search. gridnav's JPS is timed as warthog's is, the search over jump
//! points alone, and its unfolding to cells apart; its jump table is built before the first
//! query, as warthog's jps2+ builds its own when it loads the map, and neither is in the search.
//!
//! A map runs in rounds, each planner (ours and the peer's, the order alternating) in its own pass
//! over the queries; a figure is the median of its rounds, so that the machine's pace at one
//! moment does not decide a ratio. A map whose passes are short runs more rounds ([`Rounds`]):
//! on a shared machine a pass of a few milliseconds is hit by a pause or not. A pass is never
//! repeated within a round: warthog's is one cold run of its program, and gridnav's, repeated in
//! one process, would learn the queries.

use super::movingai::{Mismatch, median, mismatch};
use crate::error::{Error, Result};
use crate::grid::OccupancyGrid;
use crate::plan::{AStar, CostModel, Heuristic, Jps, Planner};
use crate::world::movingai::{Query, load_scen};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// How many rounds a map runs: at least `least`, and more, up to `most`, while any planner's
/// searches over the rounds so far add up to less than `enough`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rounds {
    pub least: usize,
    pub most: usize,
    pub enough: Duration,
}

impl Default for Rounds {
    /// Three rounds, up to 25 until each planner has searched for a tenth of a second.
    fn default() -> Self {
        Rounds { least: 3, most: 25, enough: Duration::from_millis(100) }
    }
}

impl Rounds {
    /// Exactly `n` rounds.
    pub fn exactly(n: usize) -> Self {
        Rounds { least: n, most: n, enough: Duration::ZERO }
    }

    /// The fewest and most rounds run: at least one, and `most` no fewer than `least`.
    pub fn range(&self) -> (usize, usize) {
        let least = self.least.max(1);
        (least, self.most.max(least))
    }
}

/// The two warthog programs, found in one folder.
#[derive(Debug, Clone)]
pub struct Warthog {
    /// warthog-core's `warthog` (A*).
    pub astar: PathBuf,
    /// warthog-jps's `warthog-jps` (jps2+).
    pub jps: PathBuf,
}

impl Warthog {
    /// `warthog` and `warthog-jps` in `dir`, both required.
    pub fn in_dir(dir: &Path) -> Result<Warthog> {
        let found = |name: &str| {
            let p = dir.join(name);
            if p.is_file() {
                Ok(p)
            } else {
                Err(Error::Peer(format!(
                    "{}: no `{name}` program here (build warthog-core's and warthog-jps's apps, and put both in one folder)",
                    dir.display()
                )))
            }
        };
        Ok(Warthog { astar: found("warthog")?, jps: found("warthog-jps")? })
    }
}

/// One map's figures: means per query in microseconds, each the median of its rounds.
#[derive(Debug, Clone, Serialize)]
pub struct PeerReport {
    pub map: String,
    pub queries: usize,
    /// Costs differing from the published optimum, ours and warthog's (planner `warthog-astar`,
    /// `warthog-jps2+`).
    pub mismatches: Vec<Mismatch>,
    /// gridnav's A*: search and path.
    pub astar_us: f64,
    pub warthog_astar_us: f64,
    /// gridnav's JPS search over jump points, as warthog times its own.
    pub jps_search_us: f64,
    /// Unfolding the jump points to the path's cells, after the search.
    pub jps_unfold_us: f64,
    pub warthog_jps_us: f64,
    /// gridnav's jump table for the map, built once (warthog's is built when it loads the map
    /// and not timed by it).
    pub table_ms: f64,
    /// warthog's time over ours: A*, and jps2+ over JPS's search.
    pub ratio_astar: f64,
    pub ratio_jps: f64,
    /// Nodes expanded over all queries.
    pub astar_expanded: usize,
    pub warthog_astar_expanded: usize,
    pub jps_expanded: usize,
    pub warthog_jps_expanded: usize,
    /// Rounds run.
    pub rounds: usize,
}

impl PeerReport {
    /// Lists `planner`'s answer to `q` if it misses the published length.
    fn check(&mut self, q: &Query, planner: &'static str, got: Option<f64>) {
        if mismatch(q.optimal, got) {
            self.mismatches.push(Mismatch { line: q.line, planner, expected: q.optimal, got });
        }
    }
}

/// What one pass of warthog over a scenario file printed: per-query nanoseconds, expansions
/// and costs, in the file's order.
struct PeerPass {
    nanos: Vec<u64>,
    expanded: usize,
    costs: Vec<f64>,
}

fn run_peer(program: &Path, alg: &str, scen: &Path, map: &Path) -> Result<PeerPass> {
    let out = Command::new(program)
        .args(["--alg", alg, "--scen"])
        .arg(scen)
        .arg("--map")
        .arg(map)
        .output()
        .map_err(|e| Error::Peer(format!("{}: {e}", program.display())))?;
    let fail =
        |why: String| Error::Peer(format!("{} --alg {alg} on {}: {why}", program.display(), scen.display()));
    if !out.status.success() {
        return Err(fail(format!("{}; {}", out.status, String::from_utf8_lossy(&out.stderr).trim())));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines().skip_while(|l| !l.starts_with("id\t"));
    let header: Vec<&str> =
        lines.next().ok_or_else(|| fail("no table printed".into()))?.split('\t').collect();
    let column = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| fail(format!("no `{name}` column")))
    };
    let (nanos_at, expanded_at, cost_at) = (column("nanos")?, column("expanded")?, column("pcost")?);
    let mut pass = PeerPass { nanos: Vec::new(), expanded: 0, costs: Vec::new() };
    for (k, line) in lines.enumerate() {
        let fields: Vec<&str> = line.split('\t').collect();
        let field =
            |at: usize| fields.get(at).ok_or_else(|| fail(format!("row {k}: {} fields", fields.len())));
        let number = |at: usize| -> Result<f64> {
            field(at)?.parse::<f64>().map_err(|_| fail(format!("row {k}: `{}` is not a number", fields[at])))
        };
        pass.nanos.push(number(nanos_at)? as u64);
        pass.expanded += number(expanded_at)? as usize;
        pass.costs.push(number(cost_at)?);
    }
    Ok(pass)
}

/// Writes a scenario file of every `every`-th query of `scen` (all of them for 1) into `dir`,
/// for warthog to read; returns its path.
fn subsample(scen: &Path, every: usize, dir: &Path) -> Result<PathBuf> {
    if every <= 1 {
        return Ok(scen.to_path_buf());
    }
    let text =
        std::fs::read_to_string(scen).map_err(|error| Error::Read { path: scen.to_path_buf(), error })?;
    // The queries as the loader counts them: blank lines skipped, and a first `version` line.
    let mut out = String::from("version 1\n");
    let queries = text.lines().enumerate().filter(|(n, l)| {
        let l = l.trim();
        !(l.is_empty() || (*n == 0 && l.starts_with("version")))
    });
    for (_, line) in queries.step_by(every) {
        out += line;
        out.push('\n');
    }
    let path = dir.join(scen.file_name().unwrap_or_default());
    std::fs::write(&path, &out).map_err(|error| Error::Write { path: path.clone(), error })?;
    Ok(path)
}

/// Runs one map: every `every`-th query of `scen`, in `rounds`.
pub fn run_map(scen: &Path, warthog: &Warthog, every: usize, rounds: Rounds) -> Result<PeerReport> {
    let (grid, all) = load_scen(scen)?;
    let queries: Vec<Query> = all.into_iter().step_by(every.max(1)).collect();
    let map = scen.with_extension("");
    let dir = std::env::temp_dir().join(format!("gridnav-warthog-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|error| Error::Write { path: dir.clone(), error })?;
    let peer_scen = subsample(scen, every, &dir);
    let result = peer_scen.and_then(|s| run_rounds(scen, &s, &map, &grid, &queries, warthog, rounds));
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn run_rounds(
    scen: &Path,
    peer_scen: &Path,
    map: &Path,
    grid: &OccupancyGrid,
    queries: &[Query],
    warthog: &Warthog,
    rounds: Rounds,
) -> Result<PeerReport> {
    let mut astar = AStar::new(CostModel::Octile { corner_cutting: false }, Heuristic::Octile);
    let mut jps = Jps::new();
    let t = Instant::now();
    jps.precompute(grid);
    let table_ms = t.elapsed().as_secs_f64() * 1e3;
    let n = queries.len().max(1) as f64;
    let mut report = PeerReport {
        map: scen.file_name().map(|f| f.to_string_lossy().replace(".map.scen", "")).unwrap_or_default(),
        queries: queries.len(),
        mismatches: Vec::new(),
        astar_us: 0.0,
        warthog_astar_us: 0.0,
        jps_search_us: 0.0,
        jps_unfold_us: 0.0,
        warthog_jps_us: 0.0,
        table_ms,
        ratio_astar: 0.0,
        ratio_jps: 0.0,
        astar_expanded: 0,
        warthog_astar_expanded: 0,
        jps_expanded: 0,
        warthog_jps_expanded: 0,
        rounds: 0,
    };
    // Per round: [ours A*, warthog A*, JPS search, JPS unfold, warthog jps2+], µs per query.
    let mut by_round: Vec<[f64; 5]> = Vec::new();
    let (least, most) = rounds.range();
    let enough_us = rounds.enough.as_secs_f64() * 1e6;
    // Each planner's time searched so far, µs.
    let mut searched = [0f64; 4];
    let mut r = 0;
    while r < least || (r < most && searched.iter().any(|&t| t < enough_us)) {
        let check = r == 0;
        let mut ours_astar = |report: &mut PeerReport| {
            let mut nanos = 0u128;
            for q in queries {
                let t = Instant::now();
                let plan = astar.plan(grid, q.start, q.goal).ok();
                nanos += t.elapsed().as_nanos();
                if check {
                    report.astar_expanded += plan.as_ref().map_or(0, |p| p.expanded);
                    let got = plan.map(|p| p.cost);
                    report.check(q, "astar", got);
                }
            }
            nanos as f64 / 1e3 / n
        };
        let mut ours_jps = |report: &mut PeerReport| {
            let (mut search, mut unfold) = (0u128, 0u128);
            for q in queries {
                let t = Instant::now();
                let found = jps.search(grid, q.start, q.goal);
                let t1 = Instant::now();
                let cells = found.as_ref().ok().map(|f| jps.unfold(grid, f));
                unfold += t1.elapsed().as_nanos();
                search += (t1 - t).as_nanos();
                std::hint::black_box(&cells);
                if check {
                    report.jps_expanded += found.as_ref().map_or(0, |f| f.expanded);
                    let got = found.ok().map(|f| f.cost);
                    report.check(q, "jps", got);
                }
            }
            (search as f64 / 1e3 / n, unfold as f64 / 1e3 / n)
        };
        let peer = |program: &Path, alg: &'static str, report: &mut PeerReport| -> Result<(f64, usize)> {
            let pass = run_peer(program, alg, peer_scen, map)?;
            if pass.costs.len() != queries.len() {
                return Err(Error::Peer(format!(
                    "{} --alg {alg}: {} answers for {} queries",
                    program.display(),
                    pass.costs.len(),
                    queries.len()
                )));
            }
            if check {
                let planner = if alg == "astar" { "warthog-astar" } else { "warthog-jps2+" };
                for (q, &c) in queries.iter().zip(&pass.costs) {
                    report.check(q, planner, Some(c));
                }
            }
            Ok((pass.nanos.iter().sum::<u64>() as f64 / 1e3 / n, pass.expanded))
        };
        // Alternate who goes first, so that neither side always follows the other's cache.
        let (a, wa, (js, ju), wj);
        if r % 2 == 0 {
            a = ours_astar(&mut report);
            wa = peer(&warthog.astar, "astar", &mut report)?;
            (js, ju) = ours_jps(&mut report);
            wj = peer(&warthog.jps, "jps2+", &mut report)?;
        } else {
            wj = peer(&warthog.jps, "jps2+", &mut report)?;
            (js, ju) = ours_jps(&mut report);
            wa = peer(&warthog.astar, "astar", &mut report)?;
            a = ours_astar(&mut report);
        }
        if check {
            (report.warthog_astar_expanded, report.warthog_jps_expanded) = (wa.1, wj.1);
        }
        by_round.push([a, wa.0, js, ju, wj.0]);
        for (t, us) in searched.iter_mut().zip([a, wa.0, js, wj.0]) {
            *t += us * n;
        }
        r += 1;
    }
    report.rounds = r;
    let column = |k: usize| median(by_round.iter().map(|r| r[k]).collect());
    (report.astar_us, report.warthog_astar_us) = (column(0), column(1));
    (report.jps_search_us, report.jps_unfold_us, report.warthog_jps_us) = (column(2), column(3), column(4));
    report.ratio_astar = median(by_round.iter().map(|r| r[1] / r[0]).collect());
    report.ratio_jps = median(by_round.iter().map(|r| r[4] / r[2]).collect());
    Ok(report)
}
