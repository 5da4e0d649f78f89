//! `gridnav bench ...`: the product's benchmarks, run side by side in one process.

use super::usage;
use anyhow::Result;
use clap::Subcommand;
use gridnav::bench::online::{Lockstep, lockstep};
use gridnav::bench::warthog::Rounds;
use gridnav::grid::{Cell, OccupancyGrid};
use gridnav::plan::online::OnlinePlannerKind;
use gridnav::plan::{CostModel, Heuristic, Obstacles};
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// Replanning from scratch against D* Lite, in lockstep: the study's set B and Moving AI maps
    /// treated as unknown terrain.
    Online(OnlineArgs),
    /// Every scenario of Moving AI maps with A* and JPS, checked against the published optimal
    /// lengths, and a subsample timed against the `pathfinding` crate.
    Movingai(MovingaiArgs),
    /// A* and JPS against warthog's A* and jps2+ (ShortestPathLab's C++ library; build its
    /// `warthog` and `warthog-jps` programs yourself) on Moving AI maps, search against search,
    /// in alternating rounds; every cost checked.
    Warthog(WarthogArgs),
    /// ROS map_server maps: loading, the robot-radius zone, and random free start/goal pairs
    /// with A* and JPS against the `pathfinding` crate, every cost checked.
    Ros(RosArgs),
    /// Binary planning (the robot-radius zone) against costmap planning (Nav2's inflation
    /// costs) on the same random queries: path length, clearance along the path, time.
    Costmap(CostmapArgs),
    /// A generated random map (4096 x 4096 by default) planned corner to corner.
    Large(LargeArgs),
    /// `gridnav eval` on the study's six cases in both modes at noise 0.2: about 100,000 runs
    /// (--runs) into a temporary folder, timed, with the peak memory.
    Eval(EvalBenchArgs),
    /// The whole report, written several times into a temporary folder, timed.
    Report(ReportBenchArgs),
    /// The estimators' steps (an EKF predict and update; a particle filter's with 1,000
    /// particles) and the whole ds1 log through the EKF, timed against their targets.
    Localize(LocalizeBenchArgs),
}

#[derive(clap::Args, Debug)]
pub struct LocalizeBenchArgs {
    /// The ds1 log's folder (ds1_Control.dat, ds1_Measurement.dat, ds1_Barcodes.dat,
    /// ds1_Landmark_Groundtruth.dat) [default: ../shared/data/ds1, left out when absent].
    #[arg(long, value_name = "DIR")]
    ds1: Option<PathBuf>,
    /// Rounds of each timing; the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    rounds: u64,
}

#[derive(clap::Args, Debug)]
pub struct EvalBenchArgs {
    /// About how many runs (rounded up to whole seeds per group).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    runs: Option<u64>,
    /// What the robot steers by (10,000 drives steering by the EKF should take under 10 s on 2 cores).
    #[arg(long, value_enum, default_value = "truth")]
    localize: super::drive::LocalizeArg,
    /// An experiment file instead of the six cases, both modes, noise 0.2 (its seeds scaled to
    /// about --runs, when given); e.g. scenarios/sweep.toml, or scenarios/warehouse.toml as it is.
    #[arg(long, value_name = "FILE", conflicts_with = "localize")]
    experiment: Option<PathBuf>,
    /// With --experiment: where its map is.
    #[arg(long, value_name = "FILE", requires = "experiment")]
    map: Option<PathBuf>,
    /// Run it as N shards, one after another (each one's rate and peak memory), then merge them
    /// (the merge's time and peak memory).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=1024))]
    shards: u64,
}

#[derive(clap::Args, Debug)]
pub struct ReportBenchArgs {
    /// How many times to write it.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    repeat: u64,
}

#[derive(clap::Args, Debug)]
pub struct MovingaiArgs {
    /// `.map.scen` files (the `.map` beside each).
    #[arg(required = true)]
    scen: Vec<PathBuf>,
    /// The `pathfinding` crate plans every N-th query (ours plan them all, and that subsample
    /// again for the ratios, in rounds), each planner in its own pass.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    every: u64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args, Debug)]
pub struct WarthogArgs {
    /// The folder holding warthog-core's `warthog` and warthog-jps's `warthog-jps`.
    #[arg(long, value_name = "DIR")]
    warthog: PathBuf,
    /// `.map.scen` files (the `.map` beside each). Default: every one in ../shared/bench/movingai.
    scen: Vec<PathBuf>,
    /// Every N-th query of each file.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    every: u64,
    /// Rounds per map, at least; each figure is the median of its rounds.
    #[arg(long, default_value_t = Rounds::default().least as u64, value_parser = clap::value_parser!(u64).range(1..))]
    rounds: u64,
    /// Rounds per map at most: a map runs more than --rounds while any planner has searched
    /// for less than --search-ms over its rounds.
    #[arg(long, default_value_t = Rounds::default().most as u64, value_parser = clap::value_parser!(u64).range(1..))]
    max_rounds: u64,
    /// Each planner's search time over a map's rounds that ends them, ms.
    #[arg(long, default_value_t = Rounds::default().enough.as_millis() as u64)]
    search_ms: u64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Random queries on maps, and how to print the results.
#[derive(clap::Args, Debug)]
pub struct QueryArgs {
    /// Random free start/goal pairs per map.
    #[arg(long, default_value_t = 100)]
    queries: usize,
    /// Seed of the pairs.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args, Debug)]
pub struct RosArgs {
    /// Map YAML files. Default: every `.yaml` in ../shared/bench/ros, when that folder exists.
    yaml: Vec<PathBuf>,
    /// Robot radius for the zone, m.
    #[arg(long, default_value_t = 0.22, value_parser = super::parse_non_negative)]
    robot_radius: f64,
    #[command(flatten)]
    q: QueryArgs,
}

#[derive(clap::Args, Debug)]
pub struct CostmapArgs {
    /// Map YAML files. Default: depot and warehouse of ../shared/bench/ros.
    yaml: Vec<PathBuf>,
    /// Robot (inscribed) radius, m.
    #[arg(long, default_value_t = 0.22, value_parser = super::parse_non_negative)]
    robot_radius: f64,
    /// Inflation radius, m.
    #[arg(long, default_value_t = gridnav::grid::InflationLayer::NAV2.inflation_radius_m, value_parser = super::parse_non_negative)]
    inflation_radius: f64,
    /// Cost scaling factor, 1/m.
    #[arg(long, default_value_t = gridnav::grid::InflationLayer::NAV2.cost_scaling_factor, value_parser = super::parse_non_negative)]
    cost_scaling_factor: f64,
    /// The costmap model's penalty.
    #[arg(long, default_value_t = 2.0, value_parser = super::parse_penalty)]
    cost_penalty: f64,
    /// Rounds, each model planning every query once per round, the order alternating; times
    /// and the ratio are the medians of the rounds.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    rounds: u64,
    #[command(flatten)]
    q: QueryArgs,
    /// Draw one query of the first map both ways, side by side, as PNG: the longest of those
    /// whose binary path passes within 0.3 m of a wall.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct LargeArgs {
    /// Cells per side.
    #[arg(long, default_value_t = 4096)]
    size: u32,
    /// Fraction of obstacle cells (the 3 x 3 corners at the start and goal are kept free).
    #[arg(long, default_value_t = 0.1)]
    density: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(clap::Args, Debug)]
pub struct OnlineArgs {
    /// Moving AI scenario files (`.map.scen`, the map beside them). Default: the 512 x 512 maps
    /// of ../shared/bench/movingai, when that folder exists.
    scen: Vec<PathBuf>,
    /// Sensing radii to run, in cells.
    #[arg(long, value_delimiter = ',', default_value = "1,5")]
    radius: Vec<u32>,
    /// Queries per map: the first N of the scenario file's bucket chosen by --bucket.
    #[arg(long, default_value_t = 2)]
    queries: usize,
    /// Which bucket to take queries from, as a fraction of the largest (longer paths higher).
    /// At 0.1 the default maps take long: replanning from scratch on maze512-1-0 at radius 1
    /// was still running after 11 minutes.
    #[arg(long, default_value_t = 0.5)]
    bucket: f64,
    /// Keep both planners over a map's queries, retargeted to each goal, instead of building
    /// them for every query: their searches without the cost of setting up per-cell state.
    #[arg(long)]
    keep: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(cmd: BenchCommand) -> Result<ExitCode> {
    match cmd {
        BenchCommand::Online(a) => online(a),
        BenchCommand::Movingai(a) => movingai(a),
        BenchCommand::Warthog(a) => warthog(a),
        BenchCommand::Ros(a) => ros(a),
        BenchCommand::Costmap(a) => costmap(a),
        BenchCommand::Large(a) => large(a),
        BenchCommand::Report(a) => report(a),
        BenchCommand::Eval(a) => eval_bench(a),
        BenchCommand::Localize(a) => localize_bench(a),
    }
}

const SHARED: &str = "../shared/bench/movingai";

/// The default maps: every 512 x 512 scenario in ../shared, or none (said on stderr).
fn default_scens() -> Vec<PathBuf> {
    let dir = std::path::Path::new(SHARED);
    let Ok(entries) = std::fs::read_dir(dir) else {
        eprintln!("gridnav: {SHARED} is absent: benchmarking the study's set B only");
        return Vec::new();
    };
    // The 512 x 512 maps, by their headers.
    let is_512 = |scen: &std::path::Path| {
        let map = scen.with_extension("");
        std::fs::read_to_string(&map)
            .map(|t| t.lines().take(3).filter(|l| *l == "height 512" || *l == "width 512").count() == 2)
            .unwrap_or(false)
    };
    let mut scens: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".map.scen") && is_512(p))
        .collect();
    scens.sort();
    scens
}

struct Row {
    map: String,
    radius: u32,
    queries: usize,
    result: Lockstep,
}

/// D* Lite and replanning from scratch on one map, built for each query or kept over them.
struct Pair {
    spec: gridnav::grid::GridSpec,
    model: CostModel,
    heuristic: Heuristic,
    keep: bool,
    planners: Option<[Box<dyn gridnav::plan::online::OnlinePlanner + Send>; 2]>,
}

impl Pair {
    fn new(spec: gridnav::grid::GridSpec, model: CostModel, heuristic: Heuristic, keep: bool) -> Pair {
        Pair { spec, model, heuristic, keep, planners: None }
    }

    /// One query in lockstep, added to `total` with the time of building the planners.
    fn run(&mut self, truth: &OccupancyGrid, start: Cell, goal: Cell, radius: u32, total: &mut Lockstep) {
        // The last query's planners go before this one's known map is made, so that every
        // query allocates in the same order. (Under glibc's defaults, which of D* Lite's zeroed
        // arrays came back as fresh pages depended on that order: set B at radius 5 read 1.0 or
        // 0.5 with the same planners. `keep_freed_memory` now makes them reused memory.)
        if !self.keep {
            self.planners = None;
        }
        let known = OccupancyGrid::filled(self.spec, gridnav::grid::CellState::Unknown);
        let (model, h, spec) = (self.model, self.heuristic, self.spec);
        let [d, r] = self.planners.get_or_insert_with(|| {
            let kinds = [OnlinePlannerKind::DStarLite, OnlinePlannerKind::Replan];
            std::array::from_fn(|k| {
                let t = std::time::Instant::now();
                let p = kinds[k].build(model, h, spec, goal, false);
                total.totals[k].time += t.elapsed();
                p
            })
        });
        let run = lockstep(truth, known, start, goal, [d, r], radius, 16 * spec.len());
        add(total, &run);
    }
}

fn add(total: &mut Lockstep, r: &Lockstep) {
    total.steps += r.steps;
    total.mismatches += r.mismatches;
    total.reached = total.reached && r.reached;
    for k in 0..2 {
        total.totals[k].expanded += r.totals[k].expanded;
        total.totals[k].time += r.totals[k].time;
    }
}

/// How many times `bench online` runs the study's set B.
const SET_B_PASSES: usize = 100;

/// Keeps the memory of a query's planners in the allocator for the next query's, as in a
/// program that plans for a long time. By default glibc hands a freed block at the top of its
/// heap back to the kernel, and serves blocks above a threshold that moves with what was freed
/// from fresh pages; so whether a planner's arrays were fresh pages, faulted in as first
/// touched, or memory reused depended on the sizes the last query freed. A change of D* Lite's
/// record size alone (32 to 24 bytes) took set B at radius 5 from D* Lite / replanning 0.8 to
/// 1.3, replanning's own time doubled.
fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt sets two of glibc's malloc parameters and touches no memory of ours; it
    // is called before the bench allocates a planner.
    unsafe {
        // Blocks up to glibc's largest threshold (32 MiB) from the heap, and no trimming.
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, i32::MAX);
    }
}

fn online(a: OnlineArgs) -> Result<ExitCode> {
    if a.radius.is_empty() || a.queries == 0 || !(0.0..=1.0).contains(&a.bucket) {
        return Err(usage("--radius needs a value, --queries at least 1, --bucket a fraction in [0, 1]"));
    }
    keep_freed_memory();
    let mut rows = Vec::new();
    // The study's set B: 0.1 m cells, 0.3 m inflation, unit costs (obstacles 1000), chebyshev.
    let world = gridnav::world::builtin();
    let model = CostModel::Unit { obstacles: Obstacles::Costly };
    for &radius in &a.radius {
        let mut total = Lockstep { reached: true, ..Lockstep::default() };
        let mut n = 0;
        let mut pair: Option<Pair> = None;
        // One pass plans for a fifth of a millisecond, within the timer's noise: many passes.
        for _ in 0..SET_B_PASSES {
            for case in world.cases.iter().filter(|c| c.name.starts_with('B')) {
                let p = case.problem(&world)?;
                let spec = *p.grid.spec();
                if pair.as_ref().is_none_or(|pair| pair.spec != spec) {
                    pair = Some(Pair::new(spec, model, Heuristic::Chebyshev, a.keep));
                }
                pair.as_mut().expect("made above").run(&p.grid, p.start, p.goal, radius, &mut total);
                n += 1;
            }
        }
        rows.push(Row { map: "study set B (0.1 m)".into(), radius, queries: n, result: total });
        eprintln!("gridnav: set B radius {radius} done");
    }
    let scens = if a.scen.is_empty() { default_scens() } else { a.scen.clone() };
    let octile = CostModel::Octile { corner_cutting: false };
    for path in &scens {
        let (grid, queries) = gridnav::world::movingai::load_scen(path)?;
        let top = queries.iter().map(|q| q.bucket).max().unwrap_or(0);
        let bucket = (top as f64 * a.bucket).round() as u32;
        let chosen: Vec<_> = queries.iter().filter(|q| q.bucket == bucket).take(a.queries).collect();
        let name = path.file_name().map(|n| n.to_string_lossy().replace(".map.scen", "")).unwrap_or_default();
        for &radius in &a.radius {
            let mut total = Lockstep { reached: true, ..Lockstep::default() };
            let mut pair = Pair::new(*grid.spec(), octile, Heuristic::Octile, a.keep);
            for q in &chosen {
                pair.run(&grid, q.start, q.goal, radius, &mut total);
            }
            eprintln!("gridnav: {name} radius {radius} done");
            rows.push(Row {
                map: format!("{name} (bucket {bucket})"),
                radius,
                queries: chosen.len(),
                result: total,
            });
        }
    }
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
    if a.json {
        let maps: Vec<_> = rows
            .iter()
            .map(|r| {
                let [d, p] = r.result.totals;
                json!({
                    "map": r.map, "sense_radius": r.radius, "queries": r.queries, "steps": r.result.steps,
                    "reached": r.result.reached, "mismatches": r.result.mismatches,
                    "replan_expanded": p.expanded, "dstar_expanded": d.expanded,
                    "replan_ms": p.time.as_secs_f64() * 1e3, "dstar_ms": d.time.as_secs_f64() * 1e3,
                    "ratio_expanded": ratio(p.expanded as f64, d.expanded as f64),
                    "ratio_time": ratio(p.time.as_secs_f64(), d.time.as_secs_f64()),
                })
            })
            .collect();
        println!("{}", serde_json::to_string(&json!({ "planners_kept": a.keep, "maps": maps }))?);
    } else {
        let built = if a.keep { "kept over each map's queries" } else { "built for every query" };
        println!("planners {built}");
        println!(
            "{:<32} {:>3} {:>3} {:>7} {:>12} {:>10} {:>7} {:>10} {:>9} {:>7} {:>5}",
            "map", "r", "q", "steps", "replan exp", "D* exp", "ratio", "replan ms", "D* ms", "ratio", "diff"
        );
        for r in &rows {
            let [d, p] = r.result.totals;
            println!(
                "{:<32} {:>3} {:>3} {:>7} {:>12} {:>10} {:>7.1} {:>10.1} {:>9.1} {:>7.1} {:>5}",
                r.map,
                r.radius,
                r.queries,
                r.result.steps,
                p.expanded,
                d.expanded,
                ratio(p.expanded as f64, d.expanded as f64),
                p.time.as_secs_f64() * 1e3,
                d.time.as_secs_f64() * 1e3,
                ratio(p.time.as_secs_f64(), d.time.as_secs_f64()),
                r.result.mismatches
            );
        }
    }
    let bad = rows.iter().any(|r| r.result.mismatches > 0);
    if bad {
        eprintln!("gridnav: D* Lite and replanning disagreed on some steps (column `diff`)");
    }
    Ok(if bad { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

/// The peak resident memory of this process so far, from /proc (Linux), in MB.
fn peak_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Starts measuring peak memory afresh (Linux: the resident set's high-water mark reset to what
/// is resident now); false where it cannot.
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

fn eval_bench(a: EvalBenchArgs) -> Result<ExitCode> {
    use gridnav::eval::output::{Shard, execute, merge};
    use gridnav::eval::{ControllerKind, Experiment};
    let (mut experiment, source) = match &a.experiment {
        Some(path) => {
            let mut e = Experiment::load(path)?;
            if a.map.is_some() {
                e.map = a.map.clone();
            }
            (e, path.display().to_string())
        }
        None => (
            Experiment {
                name: "bench".into(),
                modes: vec![gridnav::sim::DriveMode::Follow, gridnav::sim::DriveMode::PlanWhileDriving],
                noise: vec![0.2],
                controllers: vec![ControllerKind::Study],
                localize: vec![a.localize.localize()],
                seed: 1,
                ..Experiment::default()
            },
            "bench".to_string(),
        ),
    };
    let groups = experiment.open(&source)?.groups.len() as u64;
    if let Some(n) = a.runs.or(a.experiment.is_none().then_some(100_000)) {
        experiment.seeds = n.div_ceil(groups);
    }
    let mut plan = experiment.open(&source)?;
    let dir = std::env::temp_dir().join(format!("gridnav-bench-eval-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let peak = || peak_mb().map_or("n/a".to_string(), |m| format!("{m:.0} MB"));
    let steering = match a.experiment {
        Some(_) => String::new(),
        None => format!(", steering by {}", a.localize.localize().title()),
    };
    println!(
        "gridnav eval, {}: {} runs ({} groups x {} seeds{steering}) on {} threads{}",
        plan.experiment.name,
        plan.runs_total(),
        plan.groups.len(),
        plan.experiment.seeds,
        rayon::current_num_threads(),
        if a.shards > 1 { format!(", as {} shards", a.shards) } else { String::new() }
    );
    let peaks = reset_peak();
    if a.shards == 1 {
        let t = std::time::Instant::now();
        let runs = execute(&mut plan, &dir, None, false, &|_, _| {})?;
        let secs = t.elapsed().as_secs_f64();
        println!("  {secs:.2} s, {:.0} runs/s, peak memory {}", runs.runs as f64 / secs, peak());
    } else {
        let mut dirs = Vec::new();
        let mut total = 0.0;
        for k in 1..=a.shards {
            let shard_dir = dir.join(format!("shard-{k}"));
            reset_peak();
            let t = std::time::Instant::now();
            let runs = execute(&mut plan, &shard_dir, Some(Shard { k, n: a.shards }), false, &|_, _| {})?;
            let secs = t.elapsed().as_secs_f64();
            total += secs;
            println!(
                "  shard {k}/{}: {} runs in {secs:.2} s, {:.0} runs/s, peak memory {}",
                a.shards,
                runs.runs,
                runs.runs as f64 / secs,
                peak()
            );
            dirs.push(shard_dir);
        }
        let out = dir.join("merged");
        reset_peak();
        let t = std::time::Instant::now();
        let merged = merge(&plan, &dirs, &out)?;
        let secs = t.elapsed().as_secs_f64();
        let size = std::fs::metadata(out.join("runs.csv")).map_or(0, |m| m.len());
        println!(
            "  merge: {} runs in {secs:.2} s ({:.0} runs/s), peak memory {} (runs.csv {:.0} MB); the shards took {total:.1} s in all",
            merged.runs,
            merged.runs as f64 / secs,
            peak(),
            size as f64 / 1e6
        );
    }
    if !peaks {
        println!("  (peak memory is the whole process's: /proc/self/clear_refs cannot be written here)");
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(ExitCode::SUCCESS)
}

/// The median of `rounds` timings of `f`, s.
fn median_secs(rounds: u64, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..rounds)
        .map(|_| {
            let t = std::time::Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn localize_bench(a: LocalizeBenchArgs) -> Result<ExitCode> {
    use gridnav::control::SensorModel;
    use gridnav::estimate::{Ekf, Estimator, MotionNoise, ParticleFilter, RangeBearing, SensorNoise};
    use gridnav::geometry::{Pose, Twist};
    let world = gridnav::world::builtin();
    let landmarks = world.landmark_points();
    // A slow loop among the study's landmarks, and at every step a sighting (with ds1's
    // camera noise) of one of them in turn: the step measured is a predict and an update.
    let model = SensorModel::default();
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
    let mut normal =
        |sd: f64| sd * rand_distr::Distribution::<f64>::sample(&rand_distr::StandardNormal, &mut rng);
    let (dt, n) = (0.1, 2000);
    let mut pose = Pose::new(1.5, -1.0, 0.3);
    let mut steps: Vec<(Twist, Option<(RangeBearing, gridnav::geometry::Point)>)> = Vec::with_capacity(n);
    for k in 0..n {
        let u = Twist::new(0.25, if (k / 100) % 2 == 0 { 0.2 } else { -0.15 });
        pose = gridnav::control::motion_model::step(pose, u, dt);
        let m = landmarks[k % landmarks.len()];
        let z = RangeBearing::of(pose, m);
        let z = RangeBearing {
            range: z.range + normal(model.sd_range),
            bearing: z.bearing + normal(model.sd_bearing),
        };
        steps.push((u, Some((z, m))));
    }
    let sighted = steps.iter().filter(|s| s.1.is_some()).count();
    let (motion, sensor) = (MotionNoise::speeds(0.02, 0.02), SensorNoise::default());
    let start = Pose::new(1.5, -1.0, 0.3);
    let drive = |e: &mut dyn Estimator| {
        for &(u, z) in &steps {
            e.predict(u, dt);
            if let Some((z, m)) = z {
                e.update(z, m);
            }
        }
    };
    let mut sink = 0.0;
    let repeats = 200;
    let ekf_s = median_secs(a.rounds, || {
        for _ in 0..repeats {
            let mut ekf = Ekf::new(start, [0.02; 3], motion, sensor);
            drive(&mut ekf);
            sink += ekf.pose().x;
        }
    }) / (repeats * n) as f64;
    let pf_s = median_secs(a.rounds, || {
        let mut pf = ParticleFilter::new(start, [0.02; 3], 1000, motion, sensor, 7);
        drive(&mut pf);
        sink += pf.pose().x;
    }) / n as f64;
    let predict_s = median_secs(a.rounds, || {
        let mut pf = ParticleFilter::new(start, [0.02; 3], 1000, motion, sensor, 7);
        for &(u, _) in &steps {
            pf.predict(u, dt);
        }
        sink += pf.pose().x;
    }) / n as f64;
    let verdict = |t: f64, target: f64| if t < target { "within" } else { "MISSES" };
    println!(
        "EKF step (predict and update; {sighted} of {n} steps sighted): {:.0} ns ({} the 1 us target)",
        ekf_s * 1e9,
        verdict(ekf_s, 1e-6)
    );
    println!(
        "particle filter step, 1,000 particles: {:.1} us ({} the 50 us target; its predict alone {:.1} us)",
        pf_s * 1e6,
        verdict(pf_s, 50e-6),
        predict_s * 1e6
    );
    let dir = a.ds1.clone().unwrap_or_else(|| PathBuf::from("../shared/data/ds1"));
    if !dir.join("ds1_Control.dat").exists() {
        println!("the ds1 log: left out, {} has no ds1_Control.dat (give --ds1 DIR)", dir.display());
    } else {
        let lm = gridnav::world::utias::load(&dir.join("ds1_Landmark_Groundtruth.dat"))?;
        let t = std::time::Instant::now();
        let log = gridnav::world::mrclam_log::Log::load(
            &dir.join("ds1_Control.dat"),
            &dir.join("ds1_Measurement.dat"),
            &dir.join("ds1_Barcodes.dat"),
            &lm,
        )?;
        let parse = t.elapsed().as_secs_f64();
        let first =
            log.odometry.first().map_or(Pose::new(0.0, 0.0, 0.0), |_| Pose::new(1.054, -4.920, 1.474));
        let noise = SensorNoise { sd_range: 0.12, sd_bearing: 0.05 };
        let whole = median_secs(a.rounds, || {
            let mut ekf = Ekf::new(first, [0.05, 0.05, 0.03], MotionNoise::speeds(0.1, 0.3), noise);
            let run = gridnav::estimate::log::run_log(&log, &mut ekf);
            sink += run.rows.len() as f64;
        });
        println!(
            "the ds1 log through the EKF ({} odometry rows, {} sightings): {:.1} ms ({} the 20 ms target); reading it {:.1} ms",
            log.odometry.len(),
            log.sightings.len(),
            whole * 1e3,
            verdict(whole, 20e-3),
            parse * 1e3
        );
    }
    std::hint::black_box(sink);
    Ok(ExitCode::SUCCESS)
}

fn costmap(a: CostmapArgs) -> Result<ExitCode> {
    let mut files = a.yaml.clone();
    if files.is_empty() {
        let dir = std::path::Path::new("../shared/bench/ros");
        if !dir.exists() {
            return Err(usage("give map YAML files: ../shared/bench/ros is absent"));
        }
        files = vec![dir.join("depot.yaml"), dir.join("warehouse.yaml")];
    }
    let layer = gridnav::grid::InflationLayer {
        robot_radius_m: a.robot_radius,
        inflation_radius_m: a.inflation_radius,
        cost_scaling_factor: a.cost_scaling_factor,
    };
    let mut reports = Vec::new();
    for path in &files {
        reports.push(gridnav::bench::costmap::run_map(
            path,
            layer,
            a.cost_penalty,
            a.q.queries,
            a.q.seed,
            a.rounds as usize,
        )?);
    }
    if let Some(png) = &a.png {
        costmap_figure(&files[0], layer, a.cost_penalty, a.q.queries, a.q.seed, png)?;
    }
    if a.q.json {
        println!("{}", serde_json::to_string(&json!({ "maps": reports }))?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{:<16} {:<16} {:>6} {:>10} {:>12} {:>12} {:>10} {:>8} {:>9} {:>10} {:>10} {:>16}",
        "map",
        "model",
        "found",
        "length m",
        "mean clear",
        "median clear",
        "min clear",
        "< 0.3 m",
        "plan us",
        "build ms",
        "expanded",
        "plans (digest)"
    );
    for r in &reports {
        for m in [&r.binary, &r.costmap] {
            println!(
                "{:<16} {:<16} {:>6} {:>10.2} {:>12.3} {:>12.3} {:>10.3} {:>8} {:>9.1} {:>10.1} {:>10} {:>16}",
                r.map,
                m.model,
                r.found,
                m.mean_length_m,
                m.mean_min_clearance_m,
                m.median_min_clearance_m,
                m.min_clearance_m,
                m.within_0_3_m,
                m.plan_us,
                r.build_ms,
                m.expanded,
                m.digest
            );
        }
        println!("{:<16} costmap / binary time {:.2} x (median of {} rounds)", r.map, r.time_ratio, r.rounds);
    }
    Ok(ExitCode::SUCCESS)
}

/// One query planned both ways, in two panels.
fn costmap_figure(
    yaml: &std::path::Path,
    layer: gridnav::grid::InflationLayer,
    penalty: f64,
    queries: usize,
    seed: u64,
    png: &std::path::Path,
) -> Result<()> {
    use gridnav::bench::costmap::{path_clearance, prepare};
    use gridnav::figure::{Figure, Panel, PathStyle};
    use gridnav::plan::{AStar, Planner};
    let p = prepare(yaml, layer, queries, seed)?;
    let spec = *p.binary.spec();
    let binary = CostModel::Octile { corner_cutting: false };
    let costmap = CostModel::Costmap { corner_cutting: false, penalty };
    let plan = |grid: &gridnav::grid::OccupancyGrid, model, (s, g)| {
        AStar::new(model, Heuristic::Octile).plan(grid, s, g).ok()
    };
    let chosen = p
        .pairs
        .iter()
        .filter_map(|&q| Some((q, plan(&p.binary, binary, q)?, plan(&p.costmap, costmap, q)?)))
        .filter(|(_, b, _)| path_clearance(&p.field, &b.cells) < 0.3)
        .max_by(|x, y| x.1.length_m(&spec).total_cmp(&y.1.length_m(&spec)))
        .ok_or_else(|| usage("no query of the first map passes within 0.3 m of a wall"))?;
    let ((s, g), b, c) = chosen;
    let panel = |name: &str, grid: &gridnav::grid::OccupancyGrid, plan: &gridnav::plan::Plan| {
        let title = format!(
            "{name}: {:.2} m, clearance {:.2} m\n{} expanded",
            plan.length_m(&spec),
            path_clearance(&p.field, &plan.cells),
            plan.expanded
        );
        let mut panel = Panel::new(title, grid.clone())
            .with_endpoints(spec.cell_to_world(s), spec.cell_to_world(g))
            .with_path("planned path", plan.waypoints(&spec), PathStyle::Planned);
        panel.zone_label = Some(format!("within the robot radius ({} m)", layer.robot_radius_m));
        panel
    };
    let name = yaml.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let figure = Figure::new(
        format!("{name}: binary planning against costmap planning"),
        vec![panel("binary (octile, zone only)", &p.binary, &b), panel(&format!("costmap (penalty {penalty})"), &p.costmap, &c)],
    )
    .with_caption(format!(
        "Map: ROS map {name}. Inflation radius {} m, cost scaling factor {}, robot radius {} m; clearance: metres from the nearest occupied cell's centre.",
        layer.inflation_radius_m, layer.cost_scaling_factor, layer.robot_radius_m
    ));
    super::write_file(png, &figure.to_png()?)
}

fn ros(a: RosArgs) -> Result<ExitCode> {
    use gridnav::bench::movingai::median;
    let mut files = a.yaml.clone();
    if files.is_empty() {
        let dir = std::path::Path::new("../shared/bench/ros");
        match std::fs::read_dir(dir) {
            Ok(entries) => {
                files = entries
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
                    .collect();
                files.sort();
            }
            Err(_) => return Err(usage("give map YAML files: ../shared/bench/ros is absent")),
        }
    }
    let mut reports = Vec::new();
    for path in &files {
        let r = gridnav::bench::ros::run_map(path, a.robot_radius, a.q.queries, a.q.seed)?;
        eprintln!("gridnav: {} done ({} queries, {} mismatches)", r.map, r.queries, r.mismatches);
        reports.push(r);
    }
    let med_a = median(reports.iter().map(|r| r.ratio_astar).collect());
    let med_j = median(reports.iter().map(|r| r.ratio_jps).collect());
    let med_s = median(reports.iter().map(|r| r.ratio_jps_scan).collect());
    let mismatches: usize = reports.iter().map(|r| r.mismatches).sum();
    if a.q.json {
        let out = json!({ "robot_radius_m": a.robot_radius, "maps": reports, "median_ratio_astar": med_a, "median_ratio_jps": med_j, "median_ratio_jps_scan": med_s, "mismatches": mismatches });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "{:<22} {:>8} {:>7} {:>7} {:>7} {:>5} {:>3} {:>9} {:>8} {:>5} {:>8} {:>9} {:>7} {:>8} {:>7}",
            "map",
            "cells",
            "load ms",
            "zone ms",
            "queries",
            "found",
            "bad",
            "A* us",
            "JPS us",
            "table",
            "scan us",
            "peer us",
            "peer/A*",
            "peer/JPS",
            "p/scan"
        );
        for r in &reports {
            println!(
                "{:<22} {:>8} {:>7.1} {:>7.1} {:>7} {:>5} {:>3} {:>9.1} {:>8.1} {:>5} {:>8.1} {:>9.1} {:>7.1} {:>8.1} {:>7.1}",
                r.map,
                r.cells,
                r.load_ms,
                r.zone_ms,
                r.queries,
                r.found,
                r.mismatches,
                r.astar_us,
                r.jps_us,
                if r.jps_table { "yes" } else { "no" },
                r.jps_scan_us,
                r.peer_us,
                r.ratio_astar,
                r.ratio_jps,
                r.ratio_jps_scan
            );
        }
        println!(
            "median over {} maps: peer/A* {med_a:.1} x, peer/JPS {med_j:.1} x (scanning only: {med_s:.1} x); robot radius {} m; {mismatches} mismatches",
            reports.len(),
            a.robot_radius
        );
    }
    Ok(if mismatches == 0 { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn movingai(a: MovingaiArgs) -> Result<ExitCode> {
    use gridnav::bench::movingai::{median, run_map};
    let mut reports = Vec::new();
    for path in &a.scen {
        let r = run_map(path, a.every as usize)?;
        eprintln!("gridnav: {} done ({} queries, {} mismatches)", r.map, r.queries, r.mismatches.len());
        reports.push(r);
    }
    let med_a = median(reports.iter().map(|r| r.ratio_astar).collect());
    let med_j = median(reports.iter().map(|r| r.ratio_jps).collect());
    let med_s = median(reports.iter().map(|r| r.ratio_jps_scan).collect());
    let mismatches: usize = reports.iter().map(|r| r.mismatches.len()).sum();
    if a.json {
        println!(
            "{}",
            serde_json::to_string(
                &json!({ "maps": reports, "median_ratio_astar": med_a, "median_ratio_jps": med_j, "median_ratio_jps_scan": med_s, "mismatches": mismatches })
            )?
        );
    } else {
        println!(
            "{:<18} {:>8} {:>6} {:>5} {:>10} {:>9} {:>9} {:>8} {:>10} {:>8} {:>8} {:>8} {:>13} {:>11}",
            "map",
            "cells",
            "queries",
            "bad",
            "A* us",
            "JPS us",
            "scan us",
            "table ms",
            "peer us",
            "peer/A*",
            "peer/JPS",
            "p/scan",
            "A* expanded",
            "JPS exp."
        );
        for r in &reports {
            println!(
                "{:<18} {:>8} {:>6} {:>5} {:>10.1} {:>9.1} {:>9.1} {:>8.1} {:>10.1} {:>8.1} {:>8.1} {:>8.1} {:>13} {:>11}",
                r.map,
                r.cells,
                r.queries,
                r.mismatches.len(),
                r.astar_us,
                r.jps_us,
                r.jps_scan_us,
                r.table_ms,
                r.peer_us,
                r.ratio_astar,
                r.ratio_jps,
                r.ratio_jps_scan,
                r.astar_expanded,
                r.jps_expanded
            );
        }
        println!(
            "median over {} maps: peer/A* {med_a:.1} x, peer/JPS {med_j:.1} x (scanning, no table: {med_s:.1} x); {mismatches} mismatches",
            reports.len()
        );
        for r in &reports {
            for m in &r.mismatches {
                println!(
                    "mismatch: {}.map.scen line {}: {} got {:?}, published {}",
                    r.map, m.line, m.planner, m.got, m.expected
                );
            }
        }
    }
    Ok(if mismatches > 0 { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

fn warthog(a: WarthogArgs) -> Result<ExitCode> {
    use gridnav::bench::movingai::median;
    use gridnav::bench::warthog::{Warthog, run_map};
    let peer = Warthog::in_dir(&a.warthog)?;
    let scens = if a.scen.is_empty() { all_scens()? } else { a.scen.clone() };
    let rounds = Rounds {
        least: a.rounds as usize,
        most: a.max_rounds as usize,
        enough: std::time::Duration::from_millis(a.search_ms),
    };
    let mut reports = Vec::new();
    for path in &scens {
        let r = run_map(path, &peer, a.every as usize, rounds)?;
        eprintln!("gridnav: {} done ({} queries, {} mismatches)", r.map, r.queries, r.mismatches.len());
        reports.push(r);
    }
    let med_a = median(reports.iter().map(|r| r.ratio_astar).collect());
    let med_j = median(reports.iter().map(|r| r.ratio_jps).collect());
    let mismatches: usize = reports.iter().map(|r| r.mismatches.len()).sum();
    if a.json {
        let all = json!({ "maps": reports, "median_ratio_astar": med_a, "median_ratio_jps": med_j, "mismatches": mismatches });
        println!("{}", serde_json::to_string(&all)?);
    } else {
        println!(
            "| map | queries | rounds | gridnav A* µs | warthog A* µs | warthog / A* | gridnav JPS search µs | unfold µs | warthog jps2+ µs | jps2+ / JPS | table ms |"
        );
        println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
        for r in &reports {
            println!(
                "| {} | {} | {} | {:.1} | {:.1} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} |",
                r.map,
                r.queries,
                r.rounds,
                r.astar_us,
                r.warthog_astar_us,
                r.ratio_astar,
                r.jps_search_us,
                r.jps_unfold_us,
                r.warthog_jps_us,
                r.ratio_jps,
                r.table_ms
            );
        }
        println!(
            "\nmedian over {} maps: warthog / A* {med_a:.2} (lowest {:.2}), jps2+ / JPS {med_j:.2} (lowest {:.2}); {}-{} rounds a map, more while a planner had searched under {} ms; {mismatches} mismatches",
            reports.len(),
            reports.iter().map(|r| r.ratio_astar).fold(f64::INFINITY, f64::min),
            reports.iter().map(|r| r.ratio_jps).fold(f64::INFINITY, f64::min),
            rounds.range().0,
            rounds.range().1,
            a.search_ms
        );
        for r in &reports {
            for m in &r.mismatches {
                println!(
                    "mismatch: {}.map.scen line {}: {} got {:?}, published {}",
                    r.map, m.line, m.planner, m.got, m.expected
                );
            }
        }
    }
    Ok(if mismatches > 0 { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

/// Every `.map.scen` of ../shared/bench/movingai, sorted; an error when the folder is absent.
fn all_scens() -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(SHARED)
        .map_err(|_| usage(format!("{SHARED} is absent: name the .map.scen files")))?;
    let mut scens: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".map.scen"))
        .collect();
    scens.sort();
    Ok(scens)
}

fn large(a: LargeArgs) -> Result<ExitCode> {
    use gridnav::grid::{CellState, GridSpec, OccupancyGrid, SEARCH_BYTES_PER_CELL};
    use gridnav::plan::{AStar, Jps, Planner};
    use rand::{Rng, SeedableRng};
    if !(0.0..1.0).contains(&a.density) || a.size < 2 {
        return Err(usage("--density must be in [0, 1) and --size at least 2"));
    }
    let spec = GridSpec::with_size(a.size, a.size, 1.0)?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(a.seed);
    let mut grid = OccupancyGrid::filled(spec, CellState::Free);
    for i in 0..spec.len() {
        if rng.random::<f64>() < a.density {
            grid.set(spec.cell(i), CellState::Occupied);
        }
    }
    let (start, goal) = (Cell::new(0, 0), Cell::new(a.size - 1, a.size - 1));
    for d in 0..9u32 {
        let (dc, dr) = (d % 3, d / 3);
        grid.set(Cell::new(dc.min(a.size - 1), dr.min(a.size - 1)), CellState::Free);
        grid.set(
            Cell::new(a.size - 1 - dc.min(a.size - 1), a.size - 1 - dr.min(a.size - 1)),
            CellState::Free,
        );
    }
    println!(
        "random {0} x {0} map, {1:.0}% obstacles, seed {2}: {3} cells, about {4} MB of grid and A* state ({5} bytes per cell)",
        a.size,
        a.density * 100.0,
        a.seed,
        spec.len(),
        spec.len() as u64 * SEARCH_BYTES_PER_CELL / 1_000_000,
        SEARCH_BYTES_PER_CELL
    );
    let model = CostModel::Octile { corner_cutting: false };
    let mut astar = AStar::new(model, Heuristic::Octile);
    let mut jps = Jps::new();
    for round in
        ["first query (allocates the search state, JPS builds its bit rows)", "second query (reuses them)"]
    {
        let t = std::time::Instant::now();
        let p = astar.plan(&grid, start, goal);
        let ta = t.elapsed();
        let t = std::time::Instant::now();
        let q = jps.plan(&grid, start, goal);
        let tj = t.elapsed();
        let show = |r: &Result<gridnav::plan::Plan, gridnav::error::PlanError>| match r {
            Ok(p) => format!("cost {:.3}, {} expanded", p.cost, p.expanded),
            Err(e) => e.to_string(),
        };
        println!(
            "{round}: A* {:.0} ms ({}), JPS {:.0} ms ({})",
            ta.as_secs_f64() * 1e3,
            show(&p),
            tj.as_secs_f64() * 1e3,
            show(&q)
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn report(a: ReportBenchArgs) -> Result<ExitCode> {
    let world = gridnav::world::builtin();
    let dir = std::env::temp_dir().join(format!("gridnav-bench-report-{}", std::process::id()));
    let mut times = Vec::new();
    for _ in 0..a.repeat {
        let t = std::time::Instant::now();
        gridnav::report::write_study(&world, gridnav::report::StudySettings::default(), &dir, &|_| {})?;
        times.push(t.elapsed().as_secs_f64());
    }
    let _ = std::fs::remove_dir_all(&dir);
    let median = gridnav::bench::movingai::median(times.clone());
    let threads = rayon::current_num_threads();
    println!(
        "gridnav report on the built-in world, {} runs on {threads} threads: median {median:.2} s (min {:.2} s, max {:.2} s)",
        a.repeat,
        times.iter().cloned().fold(f64::INFINITY, f64::min),
        times.iter().cloned().fold(0.0, f64::max)
    );
    Ok(ExitCode::SUCCESS)
}
