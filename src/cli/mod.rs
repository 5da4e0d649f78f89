//! Command-line flags as the user typed them, and the one place that turns them into library
//! objects (world, case, grid, planner).

mod bench;
mod drive;
mod eval;
mod localize;
mod map;
mod plan;
mod report;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand, ValueEnum};
use gridnav::error::{Error, ParseError};
use gridnav::geometry::Point;
use gridnav::grid::{Bounds, InflationShape};
use gridnav::plan::online::{OnlinePlanner, OnlinePlannerKind, PlannerPool};
use gridnav::plan::{CostModel, Heuristic, Obstacles};
use gridnav::sim::SenseRadius;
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
    Drive(Box<drive::DriveArgs>),
    /// A world's grid as data, as a figure, or saved as a ROS map_server map (YAML + image).
    Map(map::MapArgs),
    /// A Monte Carlo experiment: cases x grids x modes x noise x planners x controllers x seeds,
    /// with confidence intervals; resumable, and in shards that merge.
    Eval(eval::EvalArgs),
    /// Run the study on the built-in world (or a scenario) and write its figures and tables.
    Report(report::ReportArgs),
    /// The coarse-versus-fine comparison (Q11) over many seeds, as a table.
    Compare(report::CompareArgs),
    /// An estimator (EKF, or dead reckoning) over a recorded MRCLAM log of odometry and
    /// landmark sightings: the trajectory, its innovation statistics and a figure.
    Localize(localize::LocalizeArgs),
    /// Benchmarks, side by side in one process.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// Every flag of every command as Markdown (docs/cli.md is this, written by scripts/docs).
    #[command(hide = true)]
    HelpMarkdown,
}

pub fn run(args: Args) -> Result<ExitCode> {
    match args.command {
        Command::Plan(a) => plan::run(a),
        Command::Drive(a) => drive::run(*a),
        Command::Map(a) => map::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Report(a) => report::run(a),
        Command::Compare(a) => report::compare(a),
        Command::Localize(a) => localize::run(a),
        Command::Bench(c) => bench::run(c),
        Command::HelpMarkdown => {
            let options =
                clap_markdown::MarkdownOptions::new().show_footer(false).show_table_of_contents(true);
            print!("{}", clap_markdown::help_markdown_custom::<Args>(&options));
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Exit code 2 for anything the user gave that is wrong, 3 for no path, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    for cause in e.chain() {
        if let Some(err) = cause.downcast_ref::<Error>() {
            return match err {
                Error::Parse(_) | Error::Grid(_) | Error::Read { .. } | Error::Endpoint(_) => 2,
                Error::Plan(gridnav::error::PlanError::Disagreement { .. }) => 1,
                Error::Plan(_) => 3,
                Error::Write { .. } | Error::Figure(_) | Error::Peer(_) => 1,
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

pub fn parse_penalty(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.0..=gridnav::plan::cost::MAX_PENALTY).contains(&v) => Ok(v),
        _ => Err(format!("expected a penalty from 0 to {}, got `{s}`", gridnav::plan::cost::MAX_PENALTY)),
    }
}

pub(crate) fn parse_positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a positive number, got `{s}`")),
    }
}

pub fn parse_non_negative(s: &str) -> Result<f64, String> {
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
    /// A map file as the grid, by its extension: a Moving AI `.map` (1 m cells; cell x, y of the
    /// file has its centre at x + 0.5, height - y - 0.5 metres) or a ROS map_server `.yaml`
    /// (its image, resolution and origin, as Nav2 loads it). Give --start and --goal.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["scenario", "landmarks", "bounds"])]
    map: Option<PathBuf>,
    /// Blocks every cell whose centre lies within R metres of an occupied cell's centre (Nav2's
    /// inscribed rule), on any world.
    #[arg(long, value_name = "R", value_parser = parse_non_negative)]
    robot_radius: Option<f64>,
    /// Graded costs around obstacles (Nav2's inflation layer), falling to 0 at D metres
    /// [default: 0.55 with --cost costmap and gridnav map --costmap, otherwise none].
    #[arg(long, value_name = "D", value_parser = parse_non_negative)]
    inflation_radius: Option<f64>,
    /// How fast the inflation layer's costs fall beyond the robot radius, 1/m (Nav2's
    /// cost_scaling_factor).
    #[arg(long, value_name = "K", default_value_t = gridnav::grid::InflationLayer::NAV2.cost_scaling_factor, value_parser = parse_non_negative)]
    cost_scaling_factor: f64,
    /// What a ROS map's unknown cells are: `blocked` (nobody has seen them) or `free` (plan
    /// through them, Nav2's allow_unknown).
    #[arg(long, value_enum, default_value = "blocked")]
    unknown: UnknownArg,
    /// The --map file once read: `world` and `problem` both need it.
    #[arg(skip)]
    map_file: std::cell::OnceCell<gridnav::world::MapFile>,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum UnknownArg {
    Blocked,
    Free,
}

impl UnknownArg {
    pub(crate) fn space(self) -> gridnav::world::ros_map::UnknownSpace {
        match self {
            UnknownArg::Blocked => gridnav::world::ros_map::UnknownSpace::Blocked,
            UnknownArg::Free => gridnav::world::ros_map::UnknownSpace::Free,
        }
    }
}

impl WorldArgs {
    /// The --map file, read the first time it is asked for; unknown keys of a ROS map's YAML are
    /// named on stderr once.
    pub fn map_file(&self) -> Result<Option<&gridnav::world::MapFile>> {
        let Some(path) = &self.map else { return Ok(None) };
        if self.map_file.get().is_none() {
            let file = gridnav::world::MapFile::load(path)?;
            if let gridnav::world::MapFile::Ros(m) = &file {
                for (key, line) in &m.meta.ignored_keys {
                    eprintln!(
                        "gridnav: {}:{line}: ignoring the key `{key}`, which map_server does not read",
                        path.display()
                    );
                }
            }
            let _ = self.map_file.set(file);
        }
        Ok(self.map_file.get())
    }

    /// Uses `path` as the --map file.
    pub fn set_map(&mut self, path: PathBuf) {
        self.map = Some(path);
    }

    pub fn unknown_space(&self) -> gridnav::world::ros_map::UnknownSpace {
        self.unknown.space()
    }

    pub fn robot_radius(&self) -> Option<f64> {
        self.robot_radius
    }

    /// What raises the grid around its walls: the inflation layer (graded costs where wanted),
    /// or the robot-radius zone alone.
    pub fn grid_layer(&self, graded: bool) -> Option<gridnav::grid::InflationLayer> {
        gridnav::grid::InflationLayer::asked(
            self.robot_radius,
            self.inflation_radius,
            self.cost_scaling_factor,
            graded,
        )
    }

    /// The graded inflation layer asked for: `--inflation-radius`, or Nav2's 0.55 m where
    /// `graded` costs are wanted anyway (the costmap model); none for the zone alone.
    pub fn inflation_layer(&self, graded: bool) -> Option<gridnav::grid::InflationLayer> {
        (self.inflation_radius.is_some() || graded).then(|| self.grid_layer(graded)).flatten()
    }

    /// Names the robot-radius zone in the figure's legend.
    pub fn label_zone(&self, mut figure: gridnav::figure::Figure) -> gridnav::figure::Figure {
        if let Some(r) = self.robot_radius {
            for p in &mut figure.panels {
                p.zone_label = Some(format!("within the robot radius ({r} m)"));
            }
        }
        figure
    }

    fn problem_unchecked(&self, world: &World, case: &Case, graded: bool) -> Result<gridnav::world::Problem> {
        let problem = match self.map_file()? {
            None => case.problem(world)?,
            Some(file) => {
                if case.cell_m != 1.0 || case.inflation_m != 0.0 {
                    bail!(usage(
                        "a map file has its own cells and no landmark inflation: drop --cell and --inflate (--robot-radius grows its walls)"
                    ));
                }
                file.problem(self.unknown_space(), case.start, case.goal)?
            }
        };
        Ok(match self.grid_layer(graded) {
            Some(layer) => problem.with_inflation(&layer),
            None => problem,
        })
    }

    /// The case's grid, start and goal: the world's landmarks rasterised, or the map; the start
    /// and goal checked (unless `endpoints` allows anything), a start in the robot-radius zone
    /// given its way out.
    pub fn problem(
        &self,
        world: &World,
        case: &Case,
        endpoints: &EndpointArgs,
        model: &gridnav::plan::CostModel,
    ) -> Result<gridnav::world::Problem> {
        let graded = matches!(model, gridnav::plan::CostModel::Costmap { .. });
        let mut problem = self.problem_unchecked(world, case, graded)?;
        if !endpoints.allow_occupied {
            problem.check_endpoints(case.start, case.goal, !endpoints.no_escape).map_err(|e| {
                use gridnav::error::EndpointError as E;
                let hint = match &e {
                    E::Blocked { state: "unknown in the map", .. } => {
                        "; pass --unknown free to plan through unknown space, or --allow-occupied to go anyway"
                    }
                    E::StartInZone { .. } => "; drop --no-escape to drive out that way",
                    _ => "; pass --allow-occupied to go anyway",
                };
                usage(format!("{e}{hint}"))
            })?;
        }
        Ok(problem)
    }

    pub fn world(&self) -> Result<World> {
        if let Some(file) = self.map_file()? {
            let name = self.map.as_ref().map(|p| p.display().to_string()).unwrap_or_default();
            return Ok(file.world(&name));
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

/// What to do with a start or goal the robot cannot stand on.
#[derive(clap::Args, Debug, Clone)]
pub struct EndpointArgs {
    /// Plan even when the start or goal lies in an obstacle cell (the unit model then charges
    /// 1000 to enter the goal; a blocking model reports no path to an occupied goal).
    #[arg(long)]
    pub allow_occupied: bool,
    /// A start within the robot-radius zone is an error, instead of driving out of it by the
    /// shortest way to the nearest free cell.
    #[arg(long)]
    pub no_escape: bool,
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
pub enum ShapeArg {
    Square,
    Disc,
}

impl CaseArgs {
    pub fn case(&self, world: &World) -> Result<Case> {
        self.resolve(world, true)
    }

    /// The case's grid settings (cell, inflation, shape) where no start and goal are needed
    /// (`gridnav map`); without them the case's start and goal are the world's lower-left corner.
    pub fn grid_case(&self, world: &World) -> Result<Case> {
        self.resolve(world, false)
    }

    /// Whether any of the grid settings was given.
    pub fn sets_grid(&self) -> bool {
        self.case.is_some() || self.cell.is_some() || self.inflate.is_some() || self.shape.is_some()
    }

    /// The start and goal when both were given.
    pub fn endpoints(&self) -> Option<(Point, Point)> {
        self.start.zip(self.goal)
    }

    fn resolve(&self, world: &World, endpoints: bool) -> Result<Case> {
        let base = match &self.case {
            Some(name) => world.case(name).cloned().ok_or_else(|| {
                let names: Vec<_> = world.cases.iter().map(|c| c.name.as_str()).collect();
                usage(format!("no case `{name}` in {}; its cases: {}", world.name, names.join(", ")))
            })?,
            None => {
                let corner = Point::new(world.bounds.xmin, world.bounds.ymin);
                let Some((start, goal)) =
                    self.start.zip(self.goal).or((!endpoints).then_some((corner, corner)))
                else {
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
pub(crate) enum CostArg {
    /// Every move costs 1 (the study's).
    Unit,
    /// r straight, r sqrt 2 diagonal (metres).
    Octile,
    /// Octile lengths x (1 + penalty cost / 252) of the cell entered (Nav2's cost scale).
    Costmap,
}

impl CostArg {
    /// The experiment's name for the model (`gridnav eval --cost`).
    pub(crate) fn kind(self) -> gridnav::eval::CostKind {
        match self {
            CostArg::Unit => gridnav::eval::CostKind::Unit,
            CostArg::Octile => gridnav::eval::CostKind::Octile,
            CostArg::Costmap => gridnav::eval::CostKind::Costmap,
        }
    }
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
    /// Octile and costmap models: a diagonal move needs both cells beside it free (Moving AI rule).
    #[arg(long)]
    no_corner_cutting: bool,
    /// Costmap model: how much a cell's cost adds to a move into it (Smac's cost_penalty): the
    /// move's length x (1 + P cost / 252).
    #[arg(long, value_name = "P", default_value_t = gridnav::plan::cost::DEFAULT_PENALTY, value_parser = parse_penalty)]
    cost_penalty: f64,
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
            CostArg::Octile | CostArg::Costmap => {
                if self.obstacles == Some(ObstaclesArg::Costly) {
                    bail!(usage(
                        "the octile and costmap models always block obstacles; --obstacles costly is for --cost unit"
                    ));
                }
                let corner_cutting = !self.no_corner_cutting;
                Ok(match self.cost {
                    CostArg::Costmap => CostModel::Costmap { corner_cutting, penalty: self.cost_penalty },
                    _ => CostModel::Octile { corner_cutting },
                })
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
    /// Sensing radius (Chebyshev): N cells (1: the 8 neighbours), or metres with an `m`
    /// (`0.3m`: as many whole cells as fit in 0.3 m, at least 1), for maps of small cells.
    #[arg(long, value_name = "N|Xm", default_value = "1", value_parser = SenseRadius::parse)]
    sense_radius: SenseRadius,
    /// Check every online plan against A* from scratch; stop at the first disagreement.
    #[arg(long)]
    verify: bool,
}

impl OnlineArgs {
    /// The sensing radius in cells of `cell_m` metres.
    pub fn sense_cells(&self, cell_m: f64) -> u32 {
        self.sense_radius.cells(cell_m)
    }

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

    /// [`planner`](Self::planner), kept in `pool` for the next run of a batch.
    pub fn pooled<'p>(
        &self,
        pool: &'p mut PlannerPool,
        model: CostModel,
        heuristic: Heuristic,
        spec: gridnav::grid::GridSpec,
        goal: gridnav::grid::Cell,
    ) -> &'p mut (dyn OnlinePlanner + Send) {
        pool.planner(self.kind(), model, heuristic, spec, goal, self.verify)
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
pub(crate) fn write_file(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    gridnav::output::write_atomic(path, bytes).with_context(|| format!("writing {}", path.display()))
}
