//! gridnav for Python: numpy in and out, gridnav's errors as Python exceptions, the GIL released
//! while a search, an online run, a drive or an evaluation runs. Everything here converts and
//! delegates; the planners, controllers and simulation are the library's.

use gridnav::error::Error;
use gridnav::figure::{Figure, Panel, PathStyle};
use gridnav::geometry::Point;
use gridnav::grid::{Bounds, Cell, CellState, GridSpec, Inflation, InflationShape, OccupancyGrid, cost};
use gridnav::plan::online::{OnlineConfig, OnlinePlannerKind, run_online};
use gridnav::plan::{AStar, CostModel, Heuristic, Jps, Obstacles, Planner as _};
use gridnav::sim::{DriveConfig, DriveMode, NoiseLevels};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::Arc;

// ---------------------------------------------------------------------------------------------
// Errors: the hierarchy lives in gridnav/_errors.py (a class can subclass both GridnavError and
// ValueError or OSError there); each library error becomes the class that fits, with its message.

fn raise(class: &str, message: String) -> PyErr {
    Python::attach(|py| {
        let made = py
            .import("gridnav._errors")
            .and_then(|m| m.getattr(class))
            .and_then(|c| c.call1((message.clone(),)));
        match made {
            Ok(e) => PyErr::from_value(e),
            Err(e) => e,
        }
    })
}

fn to_py(e: impl Into<Error>) -> PyErr {
    let e = e.into();
    let class = match &e {
        Error::Parse(_) => "ParseError",
        Error::Grid(_) => "GridError",
        Error::Plan(_) => "PlanError",
        Error::Endpoint(_) => "EndpointError",
        Error::Read { .. } => "ReadError",
        Error::Write { .. } => "WriteError",
        Error::Figure(_) => "FigureError",
        Error::Peer(_) => "GridnavError",
    };
    raise(class, e.to_string())
}

fn bad_value(message: String) -> PyErr {
    raise("InputError", message)
}

/// A name from a closed set, read by the library's own serde names (`dstar-lite`, `octile`).
fn named<T: serde::de::DeserializeOwned>(what: &str, name: &str, choices: &[&str]) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(name.to_string()))
        .map_err(|_| bad_value(format!("{what} must be one of {}, not {name:?}", choices.join(", "))))
}

// ---------------------------------------------------------------------------------------------
// Grids

/// An occupancy grid: one cost per cell on Nav2's scale (0 free, 1-252 graded, 253 inscribed,
/// 254 lethal, 255 unknown). As an array it has shape (rows, cols) and is indexed `[j, i]`, row j
/// counted from the bottom, as gridnav's cells `(i, j)` are.
#[pyclass(module = "gridnav", name = "Grid", frozen)]
#[derive(Clone)]
struct Grid {
    inner: Arc<OccupancyGrid>,
}

impl Grid {
    fn of(grid: OccupancyGrid) -> Grid {
        Grid { inner: Arc::new(grid) }
    }

    fn cell(&self, at: (i64, i64), what: &str) -> PyResult<Cell> {
        let spec = self.inner.spec();
        let (i, j) = at;
        if i < 0 || j < 0 || i >= spec.cols() as i64 || j >= spec.rows() as i64 {
            return Err(bad_value(format!(
                "{what} ({i}, {j}) is outside the grid of {} x {} cells",
                spec.cols(),
                spec.rows()
            )));
        }
        Ok(Cell::new(i as u32, j as u32))
    }

    /// A one-panel figure: `what` heads it, `title` the panel; the endpoints (cells) marked.
    fn figure(
        &self,
        what: &str,
        title: String,
        ends: Option<(Cell, Cell)>,
        paths: Vec<(String, Vec<Point>, PathStyle)>,
    ) -> Figure {
        let spec = self.inner.spec();
        let mut panel = Panel::new(title, (*self.inner).clone());
        if let Some((s, g)) = ends {
            panel = panel.with_endpoints(spec.cell_to_world(s), spec.cell_to_world(g));
        }
        for (label, points, style) in paths {
            panel = panel.with_path(label, points, style);
        }
        Figure::new(what.to_string(), vec![panel])
    }
}

fn png(svg: &str) -> PyResult<Vec<u8>> {
    gridnav::figure::render_png(svg).map_err(to_py)
}

#[pymethods]
impl Grid {
    /// A grid from a 2-D array of shape (rows, cols), row 0 at the bottom: booleans (True is an
    /// obstacle) or uint8 costs on Nav2's scale. The array is read in place, not copied first.
    #[staticmethod]
    #[pyo3(signature = (array, resolution = 1.0, origin = (0.0, 0.0)), text_signature = "(array, resolution=1.0, origin=(0.0, 0.0))")]
    fn from_numpy(array: &Bound<'_, PyAny>, resolution: f64, origin: (f64, f64)) -> PyResult<Grid> {
        let (rows, cols, costs) = if let Ok(a) = array.extract::<PyReadonlyArray2<'_, bool>>() {
            let [r, c] = [a.shape()[0], a.shape()[1]];
            let of = |b: bool| if b { cost::LETHAL } else { cost::FREE };
            // In place when its memory is in row order; otherwise walked in row order.
            let costs: Vec<u8> = match a.as_slice().ok().filter(|_| a.is_c_contiguous()) {
                Some(s) => s.iter().map(|&b| of(b)).collect(),
                None => a.as_array().iter().map(|&b| of(b)).collect(),
            };
            (r, c, costs)
        } else if let Ok(a) = array.extract::<PyReadonlyArray2<'_, u8>>() {
            let [r, c] = [a.shape()[0], a.shape()[1]];
            let costs = match a.as_slice().ok().filter(|_| a.is_c_contiguous()) {
                Some(s) => s.to_vec(),
                None => a.as_array().iter().copied().collect(),
            };
            (r, c, costs)
        } else {
            return Err(bad_value(
                "a grid is a 2-D numpy array of bool (True: obstacle) or uint8 (Nav2 costs)".into(),
            ));
        };
        if rows == 0 || cols == 0 {
            return Err(bad_value(format!("a grid needs at least one cell, not shape ({rows}, {cols})")));
        }
        let bounds = Bounds::new(
            origin.0,
            origin.0 + cols as f64 * resolution,
            origin.1,
            origin.1 + rows as f64 * resolution,
        )
        .map_err(to_py)?;
        let spec = GridSpec::new(bounds, resolution).map_err(to_py)?;
        if spec.cols() as usize != cols || spec.rows() as usize != rows {
            return Err(bad_value(format!(
                "resolution {resolution} and origin {origin:?} do not give a {cols} x {rows} grid"
            )));
        }
        let grid = OccupancyGrid::from_costs(spec, costs).expect("one cost per cell");
        Ok(Grid::of(grid))
    }

    /// The costs as a uint8 array of shape (rows, cols), a cell not sensed yet (on a known map)
    /// as 255, Nav2's "no information" (a copy: the grid stays immutable).
    fn to_numpy<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u8>> {
        let spec = *self.inner.spec();
        let shape = (spec.rows() as usize, spec.cols() as usize);
        let mut costs = self.inner.costs().to_vec();
        for (k, c) in costs.iter_mut().enumerate() {
            if !self.inner.is_sensed(spec.cell(k)) {
                *c = cost::NO_INFORMATION;
            }
        }
        Array2::from_shape_vec(shape, costs).expect("rows x cols costs").into_pyarray(py)
    }

    /// Where a robot cannot stand (cost 253 and above), as a bool array of shape (rows, cols).
    fn obstacles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<bool>> {
        let spec = self.inner.spec();
        let shape = (spec.rows() as usize, spec.cols() as usize);
        let v = self.inner.costs().iter().map(|&c| c >= cost::INSCRIBED).collect();
        Array2::from_shape_vec(shape, v).expect("rows x cols cells").into_pyarray(py)
    }

    /// (rows, cols), as numpy's shape.
    #[getter]
    fn shape(&self) -> (u32, u32) {
        (self.inner.spec().rows(), self.inner.spec().cols())
    }

    /// Cell size, m.
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.spec().cell_m()
    }

    /// The lower-left corner, m.
    #[getter]
    fn origin(&self) -> (f64, f64) {
        let o = self.inner.spec().origin();
        (o.x, o.y)
    }

    /// The cell `(i, j)` holding a point `(x, y)` in metres.
    fn cell_of(&self, point: (f64, f64)) -> PyResult<(u32, u32)> {
        let c = self.inner.spec().locate("point", Point::new(point.0, point.1)).map_err(to_py)?;
        Ok((c.col, c.row))
    }

    /// The centre of cell `(i, j)` in metres.
    fn centre(&self, cell: (i64, i64)) -> PyResult<(f64, f64)> {
        let p = self.inner.spec().cell_to_world(self.cell(cell, "cell")?);
        Ok((p.x, p.y))
    }

    /// The state of a cell: "free", "unknown", "inflated", "occupied" or "unmapped".
    fn state(&self, cell: (i64, i64)) -> PyResult<&'static str> {
        Ok(match self.inner.get(self.cell(cell, "cell")?) {
            CellState::Free => "free",
            CellState::Unknown => "unknown",
            CellState::Inflated => "inflated",
            CellState::Occupied => "occupied",
            CellState::Unmapped => "unmapped",
        })
    }

    /// The grid drawn as SVG.
    fn to_svg(&self) -> String {
        let s = self.inner.spec();
        let title = format!("{} x {} cells of {} m", s.cols(), s.rows(), s.cell_m());
        self.figure("gridnav grid", title, None, Vec::new()).to_svg()
    }

    /// The grid drawn as PNG bytes.
    fn to_png(&self) -> PyResult<Vec<u8>> {
        png(&self.to_svg())
    }

    fn _repr_svg_(&self) -> String {
        self.to_svg()
    }

    fn __repr__(&self) -> String {
        let s = self.inner.spec();
        format!("Grid({} x {} cells of {} m, origin {:?})", s.cols(), s.rows(), s.cell_m(), self.origin())
    }
}

// ---------------------------------------------------------------------------------------------
// Worlds

/// A named start and goal in metres, with the grid the study plans it on.
#[pyclass(module = "gridnav", name = "Case", frozen, get_all)]
#[derive(Clone)]
struct Case {
    name: String,
    start: (f64, f64),
    goal: (f64, f64),
    /// Cell size, m.
    cell: f64,
    /// Inflation radius, m.
    inflate: f64,
}

impl Case {
    fn of(c: &gridnav::world::Case) -> Case {
        Case {
            name: c.name.clone(),
            start: (c.start.x, c.start.y),
            goal: (c.goal.x, c.goal.y),
            cell: c.cell_m,
            inflate: c.inflation_m,
        }
    }
}

#[pymethods]
impl Case {
    fn __repr__(&self) -> String {
        format!(
            "Case({:?}, start={:?}, goal={:?}, cell={}, inflate={})",
            self.name, self.start, self.goal, self.cell, self.inflate
        )
    }
}

/// Bounds, point landmarks and named cases: the study's world or a scenario's.
#[pyclass(module = "gridnav", name = "World", frozen)]
#[derive(Clone)]
struct World {
    inner: Arc<gridnav::world::World>,
}

fn shape_named(shape: &str) -> PyResult<InflationShape> {
    match shape {
        "square" => Ok(InflationShape::Square),
        "disc" => Ok(InflationShape::Disc),
        other => Err(bad_value(format!("shape must be \"square\" or \"disc\", not {other:?}"))),
    }
}

impl World {
    fn case_named(&self, name: &str) -> PyResult<&gridnav::world::Case> {
        self.inner.case(name).ok_or_else(|| {
            let all: Vec<_> = self.inner.cases.iter().map(|c| c.name.as_str()).collect();
            bad_value(format!("no case {name:?} in {}; its cases: {}", self.inner.name, all.join(", ")))
        })
    }
}

#[pymethods]
impl World {
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Where the landmarks come from.
    #[getter]
    fn source(&self) -> &str {
        &self.inner.source
    }

    /// (xmin, xmax, ymin, ymax), m.
    #[getter]
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let b = self.inner.bounds;
        (b.xmin, b.xmax, b.ymin, b.ymax)
    }

    /// The landmark positions as an (N, 2) float array, m.
    #[getter]
    fn landmarks<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v: Vec<f64> = self.inner.landmarks.iter().flat_map(|l| [l.position.x, l.position.y]).collect();
        Array2::from_shape_vec((self.inner.landmarks.len(), 2), v).expect("2 per landmark").into_pyarray(py)
    }

    /// The case names.
    #[getter]
    fn cases(&self) -> Vec<String> {
        self.inner.cases.iter().map(|c| c.name.clone()).collect()
    }

    fn case(&self, name: &str) -> PyResult<Case> {
        Ok(Case::of(self.case_named(name)?))
    }

    /// The landmarks rasterised on cells of `cell` metres, grown by `inflate` metres.
    #[pyo3(signature = (cell = 1.0, inflate = 0.0, shape = "square"))]
    fn grid(&self, cell: f64, inflate: f64, shape: &str) -> PyResult<Grid> {
        let inflation = Inflation::new(inflate, shape_named(shape)?).map_err(to_py)?;
        Ok(Grid::of(self.inner.grid(cell, inflation).map_err(to_py)?))
    }

    fn __repr__(&self) -> String {
        format!(
            "World({:?}, {} landmarks, cases {:?})",
            self.inner.name,
            self.inner.landmarks.len(),
            self.cases()
        )
    }
}

/// The study's world: UTIAS MRCLAM ds1's 15 landmarks and cases A1-A3, B1-B3 (no file needed).
#[pyfunction]
fn builtin_world() -> World {
    World { inner: Arc::new(gridnav::world::builtin()) }
}

/// A world from a gridnav scenario file (TOML).
#[pyfunction]
fn load_scenario(path: std::path::PathBuf) -> PyResult<World> {
    Ok(World { inner: Arc::new(gridnav::world::scenario::load(&path).map_err(to_py)?) })
}

/// The study's world with its landmarks replaced by a UTIAS MRCLAM landmark file's.
#[pyfunction]
fn load_landmarks(path: std::path::PathBuf) -> PyResult<World> {
    let mut world = gridnav::world::builtin();
    world.landmarks = gridnav::world::utias::load(&path).map_err(to_py)?;
    world.source = format!("landmarks from {}", path.display());
    Ok(World { inner: Arc::new(world) })
}

/// The grid of a Moving AI `.map` or a ROS map_server `.yaml` (unknown cells "blocked" or
/// "free"), with the cells within `robot_radius` metres of an obstacle inscribed.
#[pyfunction]
#[pyo3(signature = (path, unknown = "blocked", robot_radius = None))]
fn load_map(path: std::path::PathBuf, unknown: &str, robot_radius: Option<f64>) -> PyResult<Grid> {
    let unknown = match unknown {
        "blocked" => gridnav::world::ros_map::UnknownSpace::Blocked,
        "free" => gridnav::world::ros_map::UnknownSpace::Free,
        other => return Err(bad_value(format!("unknown must be \"blocked\" or \"free\", not {other:?}"))),
    };
    let file = gridnav::world::MapFile::load(&path).map_err(to_py)?;
    let mut grid = file.grid(unknown);
    if let Some(r) = robot_radius {
        if !(r.is_finite() && r >= 0.0) {
            return Err(bad_value(format!("robot_radius must be finite and >= 0 m, not {r}")));
        }
        let field = gridnav::grid::DistanceField::new(&grid);
        grid.inflate(&field, &gridnav::grid::InflationLayer::inscribed(r));
    }
    Ok(Grid::of(grid))
}

// ---------------------------------------------------------------------------------------------
// Planning

fn cost_model(cost: &str, corner_cutting: bool, obstacles: &str, penalty: f64) -> PyResult<CostModel> {
    let obstacles = match obstacles {
        "costly" => Obstacles::Costly,
        "blocked" => Obstacles::Blocked,
        other => {
            return Err(bad_value(format!("obstacles must be \"costly\" or \"blocked\", not {other:?}")));
        }
    };
    match cost {
        "unit" => Ok(CostModel::Unit { obstacles }),
        "octile" => Ok(CostModel::Octile { corner_cutting }),
        "costmap" => {
            if !(penalty.is_finite() && (0.0..=gridnav::plan::cost::MAX_PENALTY).contains(&penalty)) {
                return Err(bad_value(format!(
                    "penalty must be within 0 and {}, not {penalty}",
                    gridnav::plan::cost::MAX_PENALTY
                )));
            }
            Ok(CostModel::Costmap { corner_cutting, penalty })
        }
        other => Err(bad_value(format!("cost must be \"unit\", \"octile\" or \"costmap\", not {other:?}"))),
    }
}

fn heuristic_named(name: &str, model: &CostModel) -> PyResult<Heuristic> {
    if name == "auto" {
        return Ok(Heuristic::tightest(model));
    }
    named("heuristic", name, &["auto", "study", "chebyshev", "octile", "euclidean", "zero"])
}

/// A plan, or the news that there is none (`found` False, `reason` says why).
#[pyclass(module = "gridnav", name = "PlanResult", frozen)]
struct PlanResult {
    grid: Grid,
    start: Cell,
    goal: Cell,
    cells: Vec<Cell>,
    /// The path's cost under the cost model (inf without a path).
    #[pyo3(get)]
    cost: f64,
    /// Nodes expanded.
    #[pyo3(get)]
    expanded: usize,
    #[pyo3(get)]
    reason: Option<String>,
    /// The search's own time, s, measured in Rust (what a call adds on top is Python's).
    #[pyo3(get)]
    search_s: f64,
}

fn cells_array<'py>(py: Python<'py>, cells: &[Cell]) -> Bound<'py, PyArray2<i64>> {
    let v: Vec<i64> = cells.iter().flat_map(|c| [c.col as i64, c.row as i64]).collect();
    Array2::from_shape_vec((cells.len(), 2), v).expect("2 per cell").into_pyarray(py)
}

fn points_array<'py>(py: Python<'py>, points: &[Point]) -> Bound<'py, PyArray2<f64>> {
    let v: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y]).collect();
    Array2::from_shape_vec((points.len(), 2), v).expect("2 per point").into_pyarray(py)
}

#[pymethods]
impl PlanResult {
    /// Whether there is a path (else `reason` says why not).
    #[getter]
    fn found(&self) -> bool {
        self.reason.is_none()
    }

    /// The path's cells as an (N, 2) int array of (i, j), start and goal included.
    #[getter]
    fn cells<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        cells_array(py, &self.cells)
    }

    /// The cell centres along the path as an (N, 2) float array, m.
    #[getter]
    fn waypoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let spec = self.grid.inner.spec();
        points_array(py, &self.cells.iter().map(|&c| spec.cell_to_world(c)).collect::<Vec<_>>())
    }

    /// The length of the polyline through the waypoints, m.
    #[getter]
    fn length_m(&self) -> f64 {
        let spec = self.grid.inner.spec();
        self.cells.windows(2).map(|w| spec.cell_to_world(w[0]).distance(spec.cell_to_world(w[1]))).sum()
    }

    fn __len__(&self) -> usize {
        self.cells.len()
    }

    fn to_svg(&self) -> String {
        let spec = self.grid.inner.spec();
        let title = if self.found() {
            format!("plan: cost {:.3}, {} cells, {} expanded", self.cost, self.cells.len(), self.expanded)
        } else {
            format!("no path: {}", self.reason.as_deref().unwrap_or("none"))
        };
        let points = if self.found() {
            self.cells.iter().map(|&c| spec.cell_to_world(c)).collect()
        } else {
            vec![spec.cell_to_world(self.start), spec.cell_to_world(self.goal)]
        };
        let style = if self.found() { PathStyle::Planned } else { PathStyle::FirstPlan };
        let ends = Some((self.start, self.goal));
        let label = if self.found() { "path" } else { "no path between these cells" };
        self.grid.figure("gridnav plan", title, ends, vec![(label.into(), points, style)]).to_svg()
    }

    fn to_png(&self) -> PyResult<Vec<u8>> {
        png(&self.to_svg())
    }

    fn _repr_svg_(&self) -> String {
        self.to_svg()
    }

    fn __repr__(&self) -> String {
        if self.found() {
            format!(
                "PlanResult(found=True, cost={}, cells={}, expanded={})",
                self.cost,
                self.cells.len(),
                self.expanded
            )
        } else {
            format!("PlanResult(found=False, reason={:?})", self.reason.as_deref().unwrap_or(""))
        }
    }
}

enum Search {
    AStar(AStar),
    Jps(Jps),
}

/// A planner whose search state is kept between queries (as in Rust: no allocation per query
/// once it has seen a grid of the size).
#[pyclass(module = "gridnav", name = "Planner")]
struct Planner {
    search: Search,
}

#[pymethods]
impl Planner {
    /// `algorithm` "astar" (any cost model) or "jps" (octile costs without corner cutting, as
    /// the Moving AI benchmarks).
    #[new]
    #[pyo3(signature = (*, cost = "unit", corner_cutting = true, heuristic = "auto", obstacles = "costly", penalty = 2.0, algorithm = "astar"))]
    fn new(
        cost: &str,
        corner_cutting: bool,
        heuristic: &str,
        obstacles: &str,
        penalty: f64,
        algorithm: &str,
    ) -> PyResult<Planner> {
        let model = cost_model(cost, corner_cutting, obstacles, penalty)?;
        let search = match algorithm {
            "astar" => Search::AStar(AStar::new(model, heuristic_named(heuristic, &model)?)),
            "jps" => {
                if model != (CostModel::Octile { corner_cutting: false }) || heuristic != "auto" {
                    return Err(bad_value(
                        "jps plans octile costs without corner cutting with the octile heuristic: pass cost=\"octile\", corner_cutting=False".into(),
                    ));
                }
                Search::Jps(Jps::new())
            }
            other => return Err(bad_value(format!("algorithm must be \"astar\" or \"jps\", not {other:?}"))),
        };
        Ok(Planner { search })
    }

    /// Plans from cell `start` to cell `goal` (each `(i, j)`); the GIL is released meanwhile.
    fn plan(
        &mut self,
        py: Python<'_>,
        grid: &Grid,
        start: (i64, i64),
        goal: (i64, i64),
    ) -> PyResult<PlanResult> {
        let (s, g) = (grid.cell(start, "start")?, grid.cell(goal, "goal")?);
        let map = Arc::clone(&grid.inner);
        let search = &mut self.search;
        let (result, search_s) = py.detach(|| {
            let t = std::time::Instant::now();
            let r = match search {
                Search::AStar(a) => a.plan(&map, s, g),
                Search::Jps(j) => j.plan(&map, s, g),
            };
            (r, t.elapsed().as_secs_f64())
        });
        let (cells, cost, expanded, reason) = match result {
            Ok(plan) => (plan.cells, plan.cost, plan.expanded, None),
            Err(e) => (Vec::new(), f64::INFINITY, 0, Some(e.to_string())),
        };
        Ok(PlanResult { grid: grid.clone(), start: s, goal: g, cells, cost, expanded, reason, search_s })
    }
}

/// One plan from `start` to `goal` (cells `(i, j)`); see `Planner` to keep the search state.
#[pyfunction]
#[pyo3(signature = (grid, start, goal, *, cost = "unit", corner_cutting = true, heuristic = "auto", obstacles = "costly", penalty = 2.0, algorithm = "astar"))]
#[allow(clippy::too_many_arguments)]
fn plan(
    py: Python<'_>,
    grid: &Grid,
    start: (i64, i64),
    goal: (i64, i64),
    cost: &str,
    corner_cutting: bool,
    heuristic: &str,
    obstacles: &str,
    penalty: f64,
    algorithm: &str,
) -> PyResult<PlanResult> {
    Planner::new(cost, corner_cutting, heuristic, obstacles, penalty, algorithm)?.plan(py, grid, start, goal)
}

/// An online run: the robot senses the cells around it, plans on what it knows, moves one cell.
#[pyclass(module = "gridnav", name = "OnlineResult", frozen)]
struct OnlineResult {
    truth: Grid,
    run: gridnav::plan::online::OnlineRun,
    prior: u8,
    start: Cell,
    goal: Cell,
    recorded: bool,
}

#[pymethods]
impl OnlineResult {
    #[getter]
    fn found(&self) -> bool {
        self.run.reached()
    }

    #[getter]
    fn reason(&self) -> Option<String> {
        self.run.failure.as_ref().map(|e| e.to_string())
    }

    /// The cells the robot stood in, an (N, 2) int array.
    #[getter]
    fn cells<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        cells_array(py, &self.run.cells)
    }

    /// Plans made (the first included).
    #[getter]
    fn replans(&self) -> usize {
        self.run.replans()
    }

    #[getter]
    fn expanded(&self) -> usize {
        self.run.expanded()
    }

    /// Each plan: the cell it was made from, its cost, nodes expanded, obstacle cells first seen
    /// and cells first seen there.
    #[getter]
    fn steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for s in &self.run.steps {
            let d = PyDict::new(py);
            d.set_item("cell", (s.cell.col, s.cell.row))?;
            d.set_item("plan_cost", s.plan_cost)?;
            d.set_item("expanded", s.expanded)?;
            d.set_item("discovered", s.discovered)?;
            d.set_item("sensed", s.sensed.len())?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The map known at the end.
    #[getter]
    fn known(&self) -> Grid {
        Grid::of(self.run.known.clone())
    }

    /// The map known when plan `step` was made (0: the first).
    fn known_at(&self, step: usize) -> PyResult<Grid> {
        if step >= self.run.steps.len() {
            return Err(bad_value(format!("step {step} of a run of {} plans", self.run.steps.len())));
        }
        let truth = &self.truth.inner;
        let mut known = OccupancyGrid::unsensed(*truth.spec(), self.prior);
        for s in &self.run.steps[..=step] {
            for &c in &s.sensed {
                known.set_cost(c, truth.cost(c));
            }
        }
        Ok(Grid::of(known))
    }

    fn to_svg(&self) -> String {
        let spec = self.truth.inner.spec();
        let title = match &self.run.failure {
            None => format!("online: {} moves, {} plans", self.run.cells.len() - 1, self.run.replans()),
            Some(e) => format!("online: stopped, {e}"),
        };
        let path = self.run.cells.iter().map(|&c| spec.cell_to_world(c)).collect();
        let (first, last) = (self.run.cells[0], *self.run.cells.last().expect("a run starts somewhere"));
        let panel = Panel::new(title, (*self.truth.inner).clone())
            .with_known(self.run.known.clone())
            .with_endpoints(spec.cell_to_world(first), spec.cell_to_world(last))
            .with_path("cells moved through", path, PathStyle::Traversed);
        Figure::new("gridnav online planning".to_string(), vec![panel]).to_svg()
    }

    fn to_png(&self) -> PyResult<Vec<u8>> {
        png(&self.to_svg())
    }

    fn _repr_svg_(&self) -> String {
        self.to_svg()
    }

    /// The run as a replay page: one self-contained HTML file (needs `record=True`).
    fn to_html(&self) -> PyResult<String> {
        if !self.recorded {
            return Err(bad_value("a replay needs the run's plans: pass record=True to plan_online".into()));
        }
        let spec = self.truth.inner.spec();
        let grid = (*self.truth.inner).clone();
        let (s, g) = (spec.cell_to_world(self.start), spec.cell_to_world(self.goal));
        let problem = gridnav::world::Problem::new(grid, s, g).map_err(to_py)?;
        let world = gridnav::world::World {
            name: "grid".into(),
            source: "a grid from Python".into(),
            bounds: spec.world_bounds(),
            landmarks: Vec::new(),
            terrain: Vec::new(),
            cases: Vec::new(),
            sensor: None,
        };
        let title = format!("online planning from {:?} to {:?}", (s.x, s.y), (g.x, g.y));
        Ok(gridnav::figure::replay::Replay::of_online(&world, &problem, &self.run, title).to_html())
    }
}

/// Online planning from `start` to `goal` on `grid` (the true map), sensing `sense_radius` cells
/// around the robot; the GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (grid, start, goal, *, planner = "dstar-lite", sense_radius = 1, cost = "unit", corner_cutting = true, heuristic = "auto", obstacles = "costly", penalty = 2.0, record = false))]
#[allow(clippy::too_many_arguments)]
fn plan_online(
    py: Python<'_>,
    grid: &Grid,
    start: (i64, i64),
    goal: (i64, i64),
    planner: &str,
    sense_radius: u32,
    cost: &str,
    corner_cutting: bool,
    heuristic: &str,
    obstacles: &str,
    penalty: f64,
    record: bool,
) -> PyResult<OnlineResult> {
    let (s, g) = (grid.cell(start, "start")?, grid.cell(goal, "goal")?);
    let model = cost_model(cost, corner_cutting, obstacles, penalty)?;
    let heuristic = heuristic_named(heuristic, &model)?;
    let kind: OnlinePlannerKind = named("planner", planner, &["dstar-lite", "replan"])?;
    let truth = Arc::clone(&grid.inner);
    let config = OnlineConfig { sense_radius, record_plans: record, ..OnlineConfig::for_grid(&truth) };
    let run = py.detach(|| {
        let p = kind.build(model, heuristic, *truth.spec(), g, false);
        run_online(&truth, s, g, p, config)
    });
    Ok(OnlineResult {
        truth: grid.clone(),
        run,
        prior: config.prior_cost,
        start: s,
        goal: g,
        recorded: record,
    })
}

// ---------------------------------------------------------------------------------------------
// Driving and evaluation

/// A drive: the trajectory and its metrics.
#[pyclass(module = "gridnav", name = "DriveResult", frozen)]
struct DriveResult {
    world: World,
    case: gridnav::world::Case,
    problem: gridnav::world::Problem,
    run: gridnav::sim::DriveRun,
}

#[pymethods]
impl DriveResult {
    #[getter]
    fn reached(&self) -> bool {
        self.run.reached()
    }

    /// One row per step, an (N, 6) float array: t, x, y, theta (the pose reached at t) and the
    /// commanded v, omega that got there.
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v: Vec<f64> = self
            .run
            .trajectory
            .iter()
            .flat_map(|r| [r.t, r.pose.x, r.pose.y, r.pose.theta, r.command.v, r.command.omega])
            .collect();
        Array2::from_shape_vec((self.run.trajectory.len(), 6), v).expect("6 per row").into_pyarray(py)
    }

    /// The metrics `gridnav drive --json` gives, as a dict.
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.run;
        let d = PyDict::new(py);
        d.set_item("reached", r.reached())?;
        d.set_item("failure", r.failure.as_ref().map(|f| f.to_string()))?;
        d.set_item("time_s", r.time_s())?;
        d.set_item("steps", r.steps())?;
        d.set_item("max_time_s", r.max_time_s)?;
        d.set_item("distance_m", r.distance_m)?;
        d.set_item("replans", r.replans)?;
        d.set_item("recoveries", r.recoveries)?;
        d.set_item("expanded", r.expanded)?;
        d.set_item("min_clearance_m", r.min_clearance_m)?;
        d.set_item("time_in_occupied_s", r.time_in_occupied_s)?;
        d.set_item("time_in_landmark_cells_s", r.time_in_landmark_cells_s)?;
        d.set_item("time_near_landmarks_s", r.time_near_landmarks_s)?;
        d.set_item("start_pose", (r.start.x, r.start.y, r.start.theta))?;
        d.set_item("localize", r.localize.name())?;
        d.set_item("sightings", r.sightings)?;
        d.set_item("sightings_rejected", r.sightings_rejected)?;
        match r.localisation_error() {
            Some(e) => {
                let l = PyDict::new(py);
                l.set_item("rmse_m", e.rmse_m)?;
                l.set_item("p95_m", e.p95_m)?;
                l.set_item("max_m", e.max_m)?;
                l.set_item("heading_rmse_rad", e.heading_rmse_rad)?;
                l.set_item("mean_nees", e.mean_nees)?;
                d.set_item("localisation_error", l)?;
            }
            None => d.set_item("localisation_error", py.None())?,
        }
        Ok(d)
    }

    /// Steering by an estimate, the belief after each step, an (N, 7) float array: x, y, theta
    /// and the covariance's var x, cov xy, var y, var theta; (0, 7) steering by the truth.
    #[getter]
    fn estimates<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v: Vec<f64> = self
            .run
            .estimates
            .iter()
            .flat_map(|e| {
                let p = &e.covariance;
                [e.pose.x, e.pose.y, e.pose.theta, p[0][0], p[0][1], p[1][1], p[2][2]]
            })
            .collect();
        Array2::from_shape_vec((self.run.estimates.len(), 7), v).expect("7 per row").into_pyarray(py)
    }

    fn to_svg(&self) -> String {
        let panel =
            gridnav::report::panels::drive_panel(&self.world.inner, &self.case, &self.problem, &self.run);
        let title = format!("gridnav drive: {} ({} mode)", self.case.name, self.run.mode.name());
        Figure::new(title, vec![panel]).with_caption(self.world.inner.citation()).to_svg()
    }

    fn to_png(&self) -> PyResult<Vec<u8>> {
        png(&self.to_svg())
    }

    fn _repr_svg_(&self) -> String {
        self.to_svg()
    }

    /// The drive as a replay page: one self-contained HTML file (needs `record=True`).
    fn to_html(&self) -> PyResult<String> {
        if self.run.log.is_empty() {
            return Err(bad_value("a replay needs the drive's plans: pass record=True to drive".into()));
        }
        let title = format!("{} ({} mode)", self.case.name, self.run.mode.name());
        Ok(gridnav::figure::replay::Replay::of_drive(&self.world.inner, &self.problem, &self.run, title)
            .to_html())
    }
}

/// Drives `case` of `world` (its own grid unless `cell` / `inflate` say otherwise) with a
/// controller under speed noise `noise` (sd of v in m/s and omega in rad/s) and `seed`; the GIL
/// is released meanwhile.
#[pyfunction]
#[pyo3(signature = (world, case, *, mode = "plan-while-driving", controller = "study", planner = "dstar-lite", noise = 0.0, seed = 0, cell = None, inflate = None, max_time = None, record = false, localize = "truth", sensor_noise = 1.0, particles = 1000))]
#[allow(clippy::too_many_arguments)]
fn drive(
    py: Python<'_>,
    world: &World,
    case: &str,
    mode: &str,
    controller: &str,
    planner: &str,
    noise: f64,
    seed: u64,
    cell: Option<f64>,
    inflate: Option<f64>,
    max_time: Option<f64>,
    record: bool,
    localize: &str,
    sensor_noise: f64,
    particles: usize,
) -> PyResult<DriveResult> {
    let base = world.case_named(case)?;
    let case = gridnav::world::Case {
        cell_m: cell.unwrap_or(base.cell_m),
        inflation_m: inflate.unwrap_or(base.inflation_m),
        ..base.clone()
    };
    let mode: DriveMode = named("mode", mode, &["follow", "plan-while-driving"])?;
    let kind: gridnav::eval::ControllerKind = named("controller", controller, &["study", "pursuit"])?;
    let planner_kind: OnlinePlannerKind = named("planner", planner, &["dstar-lite", "replan"])?;
    if !(noise.is_finite() && noise >= 0.0) {
        return Err(bad_value(format!("noise must be finite and >= 0, not {noise}")));
    }
    if let Some(t) = max_time.filter(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(bad_value(format!("max_time must be finite and > 0 s, not {t}")));
    }
    let localize: gridnav::estimate::Localize =
        named("localize", localize, &["truth", "odometry", "ekf", "pf"])?;
    if !(sensor_noise.is_finite() && sensor_noise > 0.0) {
        return Err(bad_value(format!("sensor_noise must be finite and > 0, not {sensor_noise}")));
    }
    if !(1..=1_000_000).contains(&particles) {
        return Err(bad_value(format!("particles must be 1 to 1,000,000, not {particles}")));
    }
    if localize.sees_landmarks() && world.inner.landmarks.is_empty() {
        return Err(bad_value(format!("{} has no landmarks to localise by", world.inner.name)));
    }
    let problem = case.problem(&world.inner).map_err(to_py)?;
    // The sensor as an experiment's `sensor_noise` makes it: the world's camera, its noise scaled.
    let sensor = world.inner.sensor_model();
    let sensor = gridnav::control::SensorModel {
        sd_range: sensor.sd_range * sensor_noise,
        sd_bearing: sensor.sd_bearing * sensor_noise,
        ..sensor
    };
    let config = DriveConfig {
        mode,
        noise: NoiseLevels::speeds(noise, noise),
        seed,
        max_time_s: max_time,
        record,
        localize,
        sensor,
        particles,
        ..DriveConfig::default()
    };
    let inner = Arc::clone(&world.inner);
    let run = py.detach(|| {
        let model = CostModel::default();
        let p =
            planner_kind.build(model, Heuristic::tightest(&model), *problem.grid.spec(), problem.goal, false);
        gridnav::sim::drive(&inner, &problem, case.start, p, kind.build(), &config)
    });
    Ok(DriveResult { world: world.clone(), case, problem, run })
}

/// An estimator over a recorded MRCLAM log (as `gridnav localize`): returns a dict of numpy
/// arrays `t` (N,), `pose` (N, 3), `covariance` (N, 3, 3) after each odometry row and `nis`
/// (one per sighting the EKF measured), with `start`, `start_source`, `estimator`, `rejected`,
/// `nis_within_95` and the sightings used and skipped. The GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (odometry, measurements, barcodes, *, landmarks = None, estimator = "ekf", start = None, particles = 1000, seed = 1, sd_v = None, sd_w = None, sd_range = None, sd_bearing = None, gate = None))]
#[allow(clippy::too_many_arguments)]
fn localize<'py>(
    py: Python<'py>,
    odometry: std::path::PathBuf,
    measurements: std::path::PathBuf,
    barcodes: std::path::PathBuf,
    landmarks: Option<std::path::PathBuf>,
    estimator: &str,
    start: Option<(f64, f64, f64)>,
    particles: usize,
    seed: u64,
    sd_v: Option<f64>,
    sd_w: Option<f64>,
    sd_range: Option<f64>,
    sd_bearing: Option<f64>,
    gate: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    use gridnav::estimate::log::{LogSettings, localise};
    let kind: gridnav::estimate::Localize = named("estimator", estimator, &["odometry", "ekf", "pf"])?;
    if kind == gridnav::estimate::Localize::Truth {
        return Err(bad_value("estimator must be one of odometry, ekf, pf, not \"truth\"".into()));
    }
    let d = LogSettings::default();
    for (name, v) in [("sd_v", sd_v), ("sd_w", sd_w), ("sd_range", sd_range), ("sd_bearing", sd_bearing)] {
        if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(bad_value(format!("{name} must be finite and > 0, not {v}")));
        }
    }
    if !(1..=1_000_000).contains(&particles) {
        return Err(bad_value(format!("particles must be 1 to 1,000,000, not {particles}")));
    }
    let settings = LogSettings {
        estimator: kind,
        start: start.map(|(x, y, t)| gridnav::geometry::Pose::new(x, y, t)),
        motion: gridnav::estimate::MotionNoise::speeds(
            sd_v.unwrap_or(d.motion.sd_v),
            sd_w.unwrap_or(d.motion.sd_omega),
        ),
        sensor: gridnav::estimate::SensorNoise {
            sd_range: sd_range.unwrap_or(d.sensor.sd_range),
            sd_bearing: sd_bearing.unwrap_or(d.sensor.sd_bearing),
        },
        gate,
        particles,
        seed,
        spread: false,
    };
    let world = gridnav::world::builtin();
    let marks = match &landmarks {
        Some(p) => gridnav::world::utias::load(p).map_err(to_py)?,
        None => world.landmarks.clone(),
    };
    let log =
        gridnav::world::mrclam_log::Log::load(&odometry, &measurements, &barcodes, &marks).map_err(to_py)?;
    let done = py.detach(|| localise(&log, world.bounds, &settings)).ok_or_else(|| {
        bad_value("no sighting before the robot first moves: give start=(x, y, theta)".into())
    })?;
    let rows = &done.run.rows;
    let n = rows.len();
    let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
    let pose: Vec<f64> = rows.iter().flat_map(|r| [r.pose.x, r.pose.y, r.pose.theta]).collect();
    let cov: Vec<f64> = rows.iter().flat_map(|r| r.covariance.into_iter().flatten()).collect();
    let out = PyDict::new(py);
    out.set_item("t", numpy::ndarray::Array1::from_vec(t).into_pyarray(py))?;
    out.set_item("pose", Array2::from_shape_vec((n, 3), pose).expect("3 per row").into_pyarray(py))?;
    out.set_item(
        "covariance",
        numpy::ndarray::Array3::from_shape_vec((n, 3, 3), cov).expect("9 per row").into_pyarray(py),
    )?;
    out.set_item("nis", numpy::ndarray::Array1::from_vec(done.run.nis.clone()).into_pyarray(py))?;
    out.set_item("nis_within_95", (!done.run.nis.is_empty()).then(|| done.run.nis_within_95()))?;
    out.set_item("rejected", done.run.rejected)?;
    out.set_item("start", (done.start.x, done.start.y, done.start.theta))?;
    out.set_item("start_source", done.start_source)?;
    out.set_item("estimator", done.estimator)?;
    out.set_item("sightings_used", log.sightings.len())?;
    out.set_item("robot_sightings_skipped", log.robot_sightings)?;
    out.set_item("unknown_sightings_skipped", log.unknown_sightings)?;
    Ok(out)
}

/// Runs a `gridnav eval` experiment given as TOML text (the keys of scenarios/sweep.toml) and
/// returns each group's summary as a dict; the GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (experiment, world = None))]
fn eval(py: Python<'_>, experiment: &str, world: Option<&World>) -> PyResult<Py<PyAny>> {
    let e = gridnav::eval::Experiment::parse(experiment, "experiment").map_err(to_py)?;
    // A world given replaces the experiment's scenario; otherwise it opens its own (a map too).
    let plan = match world {
        Some(w) => e.plan((*w.inner).clone(), "experiment"),
        None => e.open("experiment"),
    }
    .map_err(to_py)?;
    let summaries = py.detach(|| plan.summaries()).map_err(to_py)?;
    let text = serde_json::to_string(&summaries).map_err(|e| bad_value(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

#[pymodule]
fn _gridnav(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Grid>()?;
    m.add_class::<World>()?;
    m.add_class::<Case>()?;
    m.add_class::<Planner>()?;
    m.add_class::<PlanResult>()?;
    m.add_class::<OnlineResult>()?;
    m.add_class::<DriveResult>()?;
    m.add_function(wrap_pyfunction!(builtin_world, m)?)?;
    m.add_function(wrap_pyfunction!(load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(load_landmarks, m)?)?;
    m.add_function(wrap_pyfunction!(load_map, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan_online, m)?)?;
    m.add_function(wrap_pyfunction!(drive, m)?)?;
    m.add_function(wrap_pyfunction!(localize, m)?)?;
    m.add_function(wrap_pyfunction!(eval, m)?)?;
    Ok(())
}
