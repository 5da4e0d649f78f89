//! Typed errors, one enum per layer; the binary formats them for people.

use crate::grid::Cell;
use std::path::PathBuf;

/// An input that could not be read: where it is (file, line, field) and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError {
    /// The file name, or a description such as `--start` for a command-line value.
    pub source_name: String,
    /// 1-based line, where the input has lines.
    pub line: Option<usize>,
    pub field: Option<String>,
    pub message: String,
}

impl std::fmt::Display for ParseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.source_name)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": field `{field}`")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for ParseError {}

impl ParseError {
    pub fn new(source_name: impl Into<String>, message: impl Into<String>) -> Self {
        ParseError { source_name: source_name.into(), line: None, field: None, message: message.into() }
    }

    pub fn at_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }

    pub fn field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }
}

/// A grid that cannot be built, or a point that is not on it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    #[error("cell size must be a positive finite number of metres, got {0}")]
    BadCellSize(f64),
    #[error("bounds must be finite with {axis}min < {axis}max, got [{min}, {max}]")]
    EmptyBounds { axis: char, min: f64, max: f64 },
    #[error("the {axis} extent {extent} m is not a whole number of {cell} m cells ({cells:.6} cells)")]
    NotWholeCells { axis: char, extent: f64, cell: f64, cells: f64 },
    #[error("the {what} ({x}, {y}) is outside the bounds x [{xmin}, {xmax}], y [{ymin}, {ymax}]{turned}")]
    PointOutside { what: String, x: f64, y: f64, xmin: f64, xmax: f64, ymin: f64, ymax: f64, turned: String },
    #[error("a grid of {cols} x {rows} cells would need about {bytes} bytes; refusing above {limit} bytes")]
    TooLarge { cols: u64, rows: u64, bytes: u64, limit: u64 },
    #[error("inflation radius must be finite and >= 0, got {0}")]
    BadInflation(f64),
}

/// Why a planner gave no plan: a closed, named set (as in Nav2's planner exceptions).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("the start cell ({}, {}) is occupied", .0.col, .0.row)]
    StartOccupied(Cell),
    #[error("the goal cell ({}, {}) is occupied", .0.col, .0.row)]
    GoalOccupied(Cell),
    #[error("no path from the start to the goal")]
    NoPath,
    #[error("online planning stopped after {0} steps without reaching the goal")]
    StepLimit(usize),
    /// `--verify` found a plan whose cost, or length among the least-cost plans, differs from A*
    /// from scratch: a bug, reported loudly.
    #[error("verification failed at cell ({}, {}): {planner} planned cost {planner_cost:?} length {planner_length_m:?} m, A* from scratch cost {astar_cost:?} length {astar_length_m:?} m", .cell.col, .cell.row)]
    Disagreement {
        cell: Cell,
        planner: &'static str,
        planner_cost: Option<f64>,
        astar_cost: Option<f64>,
        planner_length_m: Option<f64>,
        astar_length_m: Option<f64>,
    },
}

/// A start or goal a robot cannot stand on: bad input, not a planner's failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EndpointError {
    #[error("the {what} ({x}, {y}) lies in cell ({}, {}), which is {state}", .cell.col, .cell.row)]
    Blocked { what: &'static str, x: f64, y: f64, cell: Cell, state: &'static str },
    #[error("the goal ({x}, {y}) lies in cell ({}, {}), within the robot radius of an obstacle; the nearest free cell is ({}, {}), centre ({:.3}, {:.3}), {:.3} m away", .cell.col, .cell.row, .nearest.col, .nearest.row, .nearest_at.x, .nearest_at.y, .distance_m)]
    GoalInZone {
        x: f64,
        y: f64,
        cell: Cell,
        nearest: Cell,
        nearest_at: crate::geometry::Point,
        distance_m: f64,
    },
    #[error("the start ({x}, {y}) lies in cell ({}, {}), within the robot radius of an obstacle; the way out to the nearest free cell ({}, {}) is {steps} moves, {length_m:.3} m", .cell.col, .cell.row, .free.col, .free.row)]
    StartInZone { x: f64, y: f64, cell: Cell, free: Cell, steps: usize, length_m: f64 },
    #[error("the {what} ({x}, {y}) lies in cell ({}, {}), within the robot radius of an obstacle, and no free cell can be reached from it", .cell.col, .cell.row)]
    Enclosed { what: &'static str, x: f64, y: f64, cell: Cell },
}

/// Every error the library returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Parse(#[from] ParseError),
    #[error(transparent)]
    Grid(#[from] GridError),
    #[error(transparent)]
    Plan(#[from] PlanError),
    #[error(transparent)]
    Endpoint(#[from] EndpointError),
    /// An input file that cannot be read (missing, unreadable): the user's to fix.
    #[error("cannot read {}: {error}", .path.display())]
    Read { path: PathBuf, error: std::io::Error },
    /// An output that cannot be written.
    #[error("cannot write {}: {error}", .path.display())]
    Write { path: PathBuf, error: std::io::Error },
    #[error("{0}")]
    Figure(String),
    /// A peer program a benchmark compares against: missing, failed, or printed what it should not.
    #[error("{0}")]
    Peer(String),
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
