//! Command-line flags as the user typed them, and the one place that turns them into library
//! objects (world, case, grid, planner).

mod bench;
mod drive;
mod plan;
mod report;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand, ValueEnum};
use gridnav::error::{Error, ParseError};
use gridnav::geometry::Point;
use gridnav::grid::{Bounds, InflationShape};
use gridnav::plan::online::{OnlinePlanner, OnlinePlannerKind};
use gridnav::plan::{CostModel, Heuristic, Obstacles};
use gridnav::world::{self, Case, World};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "gridnav",
    version,
    about = "Plan and drive paths for a differential-drive robot on occupancy grids"
)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Plan one path (offline A*, or online A* that senses as it goes).
    Plan(plan::PlanArgs),
    /// Drive a case with the controller and seeded noise (one run, or a batch of seeds).
    Drive(drive::DriveArgs),
    /// Run the study on the built-in world (or a scenario) and write its figures and tables.
    Report(report::ReportArgs),
    /// The coarse-versus-fine comparison (Q11) over many seeds, as a table.
    Compare(report::CompareArgs),
    /// Benchmarks, side by side in one process.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
}

pub fn run(args: Args) -> Result<ExitCode> {
    match args.command {
        Command::Plan(a) => plan::run(a),
        Command::Drive(a) => drive::run(a),
        Command::Report(a) => report::run(a),
        Command::Compare(a) => report::compare(a),
        Command::Bench(c) => bench::run(c),
    }
}

/// Exit code 2 for anything the user gave that is wrong, 3 for no path, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    for cause in e.chain() {
        if let Some(err) = cause.downcast_ref::<Error>() {
            return match err {
                Error::Parse(_) | Error::Grid(_) | Error::Read { .. } => 2,
                Error::Plan(gridnav::error::PlanError::Disagreement { .. }) => 1,
                Error::Plan(_) => 3,
                Error::Write { .. } | Error::Figure(_) => 1,
            };
        }
        if cause.is::<ParseError>() || cause.is::<gridnav::error::GridError>() || cause.is::<UsageError>() {
            return 2;
        }
        if cause.is::<gridnav::error::PlanError>() {
            return 3;
        }
    }
    1
}

/// A combination of flags that makes no sense.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

fn usage(msg: impl Into<String>) -> anyhow::Error {
    UsageError(msg.into()).into()
}

/// `X,Y` in metres.
fn parse_point(s: &str) -> Result<Point, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [x, y] = parts.as_slice() else {
        return Err(format!("expected X,Y in metres (e.g. 0.5,-1.5), got `{s}`"));
    };
    let num = |v: &str| v.parse::<f64>().ok().filter(|v| v.is_finite());
    match (num(x), num(y)) {
        (Some(x), Some(y)) => Ok(Point::new(x, y)),
        _ => Err(format!("expected two finite numbers X,Y, got `{s}`")),
    }
}

fn parse_bounds(s: &str) -> Result<Bounds, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|_| format!("`{p}` is not a number")))
        .collect::<Result<_, _>>()?;
    let [xmin, xmax, ymin, ymax] = v.as_slice() else {
        return Err(format!("expected XMIN,XMAX,YMIN,YMAX, got {} numbers", v.len()));
    };
    Bounds::new(*xmin, *xmax, *ymin, *ymax).map_err(|e| e.to_string())
}

fn parse_positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a positive number, got `{s}`")),
    }
}

fn parse_non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("expected a number >= 0, got `{s}`")),
    }
}

/// Where the world comes from: the built-in study unless a file is given.
#[derive(clap::Args, Debug, Clone)]
pub struct WorldArgs {
    /// A scenario file (TOML; see scenarios/ds1.toml). Default: the built-in ds1 world.
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// UTIAS MRCLAM landmark file (ds1_Landmark_Groundtruth.dat format); replaces the landmarks.
    #[arg(long, value_name = "FILE")]
    landmarks: Option<PathBuf>,
    /// Replaces the bounds, in metres.
    #[arg(long, value_name = "XMIN,XMAX,YMIN,YMAX", value_parser = parse_bounds, allow_hyphen_values = true)]
    bounds: Option<Bounds>,
    /// A Moving AI `.map` as the grid (1 m cells; cell x, y of the file has its centre at
    /// x + 0.5, height - y - 0.5 metres). Give --start and --goal.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["scenario", "landmarks", "bounds"])]
    map: Option<PathBuf>,
    /// The --map file once read: `world` and `problem` both need it.
    #[arg(skip)]
    map_grid: std::cell::OnceCell<gridnav::grid::OccupancyGrid>,
}

impl WorldArgs {
    /// The --map grid, read from its file the first time.
    fn map_grid(&self, path: &std::path::Path) -> Result<&gridnav::grid::OccupancyGrid> {
        if self.map_grid.get().is_none() {
            let _ = self.map_grid.set(gridnav::world::movingai::load_map(path)?);
        }
        Ok(self.map_grid.get().expect("set just above"))
    }

    /// The case's grid, start and goal: the world's landmarks rasterised, or the map.
    pub fn problem(&self, world: &World, case: &Case) -> Result<gridnav::world::Problem> {
        match &self.map {
            None => Ok(case.problem(world)?),
            Some(path) => {
                if case.cell_m != 1.0 || case.inflation_m != 0.0 {
                    bail!(usage("a Moving AI map has 1 m cells and no inflation: drop --cell and --inflate"));
                }
                let grid = self.map_grid(path)?.clone();
                let start = grid.spec().locate("start", case.start)?;
                let goal = grid.spec().locate("goal", case.goal)?;
                Ok(gridnav::world::Problem { grid, start, goal })
            }
        }
    }

    pub fn world(&self) -> Result<World> {
        if let Some(path) = &self.map {
            // The map's obstacles are cells, not landmarks: an empty world over its bounds.
            let grid = self.map_grid(path)?;
            return Ok(World {
                name: path.display().to_string(),
                source: format!("Moving AI map {}", path.display()),
                bounds: grid.spec().bounds(),
                landmarks: Vec::new(),
                cases: Vec::new(),
            });
        }
        let mut world = match &self.scenario {
            Some(path) => world::scenario::load(path)?,
            None => world::builtin(),
        };
        if let Some(path) = &self.landmarks {
            world.landmarks = world::utias::load(path)?;
            world.source = format!("landmarks from {}", path.display());
        }
        if let Some(b) = self.bounds {
            world.bounds = b;
        }
        Ok(world)
    }
}

/// Which start, goal and grid: a named case, with any part overridden.
#[derive(clap::Args, Debug, Clone)]
pub struct CaseArgs {
    /// A named case of the scenario (built-in: A1 A2 A3 on 1 m cells, B1 B2 B3 on 0.1 m cells).
    #[arg(long, value_name = "NAME")]
    case: Option<String>,
    /// Start position in metres.
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    start: Option<Point>,
    /// Goal position in metres.
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    goal: Option<Point>,
    /// Cell size in metres [default: the case's, else 1].
    #[arg(long, value_name = "R", value_parser = parse_positive)]
    cell: Option<f64>,
    /// Inflation radius in metres [default: the case's, else 0].
    #[arg(long, value_name = "RHO", value_parser = parse_non_negative)]
    inflate: Option<f64>,
    /// Inflated shape [default: the case's, else square].
    #[arg(long, value_enum)]
    shape: Option<ShapeArg>,
}

#[derive(ValueEnum, Debug, Clone, Copy)]
enum ShapeArg {
    Square,
    Disc,
}

impl CaseArgs {
    pub fn case(&self, world: &World) -> Result<Case> {
        let base = match &self.case {
            Some(name) => world.case(name).cloned().ok_or_else(|| {
                let names: Vec<_> = world.cases.iter().map(|c| c.name.as_str()).collect();
                usage(format!("no case `{name}` in {}; its cases: {}", world.name, names.join(", ")))
            })?,
            None => {
                let (Some(start), Some(goal)) = (self.start, self.goal) else {
                    bail!(usage("give --case NAME, or both --start X,Y and --goal X,Y"));
                };
                Case {
                    name: "custom".into(),
                    start,
                    goal,
                    cell_m: 1.0,
                    inflation_m: 0.0,
                    shape: InflationShape::Square,
                }
            }
        };
        Ok(Case {
            name: base.name,
            start: self.start.unwrap_or(base.start),
            goal: self.goal.unwrap_or(base.goal),
            cell_m: self.cell.unwrap_or(base.cell_m),
            inflation_m: self.inflate.unwrap_or(base.inflation_m),
            shape: match self.shape {
                Some(ShapeArg::Square) => InflationShape::Square,
                Some(ShapeArg::Disc) => InflationShape::Disc,
                None => base.shape,
            },
        })
    }
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum CostArg {
    /// Every move costs 1 (the study's).
    Unit,
    /// r straight, r sqrt 2 diagonal (metres).
    Octile,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum ObstaclesArg {
    /// Entering an obstacle costs 1000 (the study's).
    Costly,
    /// Obstacles cannot be entered.
    Blocked,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
enum HeuristicArg {
    /// The tightest consistent heuristic for the cost model (chebyshev for unit, octile for octile).
    Auto,
    /// The study's: euclidean distance in cells / sqrt 2.
    Study,
    Chebyshev,
    Octile,
    Euclidean,
    /// No heuristic (Dijkstra).
    Zero,
}

/// The cost model and heuristic.
#[derive(clap::Args, Debug, Clone)]
pub struct SearchArgs {
    /// Cost model.
    #[arg(long, value_enum, default_value = "unit")]
    cost: CostArg,
    /// What obstacle cells mean to the unit model [default: costly]. The octile model always
    /// blocks them.
    #[arg(long, value_enum)]
    obstacles: Option<ObstaclesArg>,
    /// Octile model: a diagonal move needs both cells beside it free (Moving AI rule).
    #[arg(long)]
    no_corner_cutting: bool,
    /// Heuristic.
    #[arg(long, value_enum, default_value = "auto")]
    heuristic: HeuristicArg,
}

impl SearchArgs {
    pub fn model(&self) -> Result<CostModel> {
        match self.cost {
            CostArg::Unit => {
                if self.no_corner_cutting {
                    bail!(usage("--no-corner-cutting applies to --cost octile only"));
                }
                let obstacles = match self.obstacles {
                    Some(ObstaclesArg::Blocked) => Obstacles::Blocked,
                    _ => Obstacles::Costly,
                };
                Ok(CostModel::Unit { obstacles })
            }
            CostArg::Octile => {
                if self.obstacles == Some(ObstaclesArg::Costly) {
                    bail!(usage(
                        "the octile model always blocks obstacles; --obstacles costly is for --cost unit"
                    ));
                }
                Ok(CostModel::Octile { corner_cutting: !self.no_corner_cutting })
            }
        }
    }

    /// The heuristic; warns on stderr when it may overestimate under `model`.
    pub fn heuristic(&self, model: &CostModel) -> Heuristic {
        let h = match self.heuristic {
            HeuristicArg::Auto => Heuristic::tightest(model),
            HeuristicArg::Study => Heuristic::Study,
            HeuristicArg::Chebyshev => Heuristic::Chebyshev,
            HeuristicArg::Octile => Heuristic::Octile,
            HeuristicArg::Euclidean => Heuristic::Euclidean,
            HeuristicArg::Zero => Heuristic::Zero,
        };
        if !h.is_admissible_for(model) {
            eprintln!(
                "gridnav: warning: the {} heuristic is not admissible for the {} model (it charges a diagonal sqrt 2); paths may not be shortest",
                h.name(),
                model.name()
            );
        }
        h
    }
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnlinePlannerArg {
    /// D* Lite (Koenig & Likhachev 2002): the same plans as replanning, repaired incrementally.
    DstarLite,
    /// A* from scratch on the known map at every step (the study's).
    Replan,
}

/// Online planning: which planner, and how far the robot senses.
#[derive(clap::Args, Debug, Clone)]
pub struct OnlineArgs {
    /// Online planner.
    #[arg(long, value_enum, default_value = "dstar-lite")]
    planner: OnlinePlannerArg,
    /// Sensing radius in cells (1: the 8 neighbours).
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub sense_radius: u32,
    /// Check every online plan against A* from scratch; stop at the first disagreement.
    #[arg(long)]
    verify: bool,
}

impl OnlineArgs {
    pub fn kind(&self) -> OnlinePlannerKind {
        match self.planner {
            OnlinePlannerArg::DstarLite => OnlinePlannerKind::DStarLite,
            OnlinePlannerArg::Replan => OnlinePlannerKind::Replan,
        }
    }

    pub fn planner(
        &self,
        model: CostModel,
        heuristic: Heuristic,
        spec: gridnav::grid::GridSpec,
        goal: gridnav::grid::Cell,
    ) -> Box<dyn OnlinePlanner + Send> {
        self.kind().build(model, heuristic, spec, goal, self.verify)
    }

    pub fn planner_name(&self) -> &'static str {
        self.kind().name()
    }
}

/// Adds `from`'s fields to `into` (both JSON objects).
fn merge(into: &mut serde_json::Value, from: serde_json::Value) {
    if let (serde_json::Value::Object(a), serde_json::Value::Object(b)) = (into, from) {
        a.extend(b);
    }
}

/// Where a command writes what it made: JSON on stdout, the figure as SVG and PNG.
#[derive(clap::Args, Debug, Clone)]
pub struct OutputArgs {
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the figure as SVG.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Write the figure as PNG.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
}

impl OutputArgs {
    pub fn wants_figure(&self) -> bool {
        self.svg.is_some() || self.png.is_some()
    }

    /// Writes the figure to the files asked for (atomically).
    pub fn write_figure(&self, figure: &gridnav::figure::Figure) -> Result<()> {
        if let Some(path) = &self.svg {
            write_file(path, figure.to_svg().as_bytes())?;
        }
        if let Some(path) = &self.png {
            write_file(path, &figure.to_png()?)?;
        }
        Ok(())
    }
}

/// Context for a file the CLI writes.
fn write_file(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    gridnav::output::write_atomic(path, bytes).with_context(|| format!("writing {}", path.display()))
}
