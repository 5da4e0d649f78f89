//! Figures: panels of layers (cells, inflation, unknown, paths, trajectory, headings) drawn in
//! world metres, written as SVG and rendered to PNG with an embedded font, so a fresh machine
//! needs no system fonts or libraries.
//!
//! ```
//! use gridnav::figure::{Figure, Panel};
//! let world = gridnav::world::builtin();
//! let grid = world.grid(1.0, gridnav::grid::Inflation::NONE)?;
//! let panel = Panel::new("the coarse grid", grid).with_landmarks(world.landmark_points());
//! let svg = Figure::new("Q1", vec![panel]).to_svg();
//! assert!(svg.starts_with("<svg"));
//! # Ok::<(), gridnav::error::GridError>(())
//! ```

pub mod chart;
mod png;
pub mod replay;
mod svg;

pub use png::{PNG_SCALE, render_png};

use crate::geometry::Point;
use crate::grid::{Bounds, OccupancyGrid};

/// A polyline through world points: a planned path or a traversed one.
#[derive(Debug, Clone, PartialEq)]
pub struct PathLayer {
    pub label: String,
    pub points: Vec<Point>,
    pub style: PathStyle,
}

/// How a path is drawn; each style has its own colour and legend entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathStyle {
    /// The plan: solid blue, with a dot at each waypoint.
    Planned,
    /// A first plan later abandoned: dashed blue.
    FirstPlan,
    /// The cells the robot went through: orange.
    Traversed,
    /// A second run on the same panel (e.g. the coarse grid in Q11): purple.
    Other,
}

/// Robot poses along a drive: a dot and a heading arrow at every step.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryLayer {
    pub label: String,
    /// (position, theta in radians).
    pub poses: Vec<(Point, f64)>,
    /// CSS colour.
    pub colour: &'static str,
}

/// Uncertainty of positions: the 95 % ellipse of each covariance of (x, y), outlined.
#[derive(Debug, Clone, PartialEq)]
pub struct EllipseLayer {
    pub label: String,
    /// (centre, covariance of x and y in m^2).
    pub ellipses: Vec<(Point, [[f64; 2]; 2])>,
    /// CSS colour.
    pub colour: &'static str,
}

impl EllipseLayer {
    /// The chi-square quantile for 2 degrees of freedom at 0.95: an ellipse of this many
    /// squared standard deviations holds 95 % of a Gaussian's mass.
    pub const CHI2_2_95: f64 = 5.991464547107979;

    /// The ellipse's half axes (m) and the angle of the first (rad), for `cov`.
    pub fn axes(cov: [[f64; 2]; 2]) -> (f64, f64, f64) {
        let (a, b, c) = (cov[0][0], cov[0][1], cov[1][1]);
        let mid = (a + c) / 2.0;
        let half = ((a - c) * (a - c) / 4.0 + b * b).sqrt();
        let (l1, l2) = ((mid + half).max(0.0), (mid - half).max(0.0));
        let angle = 0.5 * (2.0 * b).atan2(a - c);
        ((Self::CHI2_2_95 * l1).sqrt(), (Self::CHI2_2_95 * l2).sqrt(), angle)
    }
}

/// One map with what was planned and driven on it.
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    /// The true map: occupied and inflated cells.
    pub truth: OccupancyGrid,
    /// For online runs, the map known at the end: obstacles never sensed are drawn apart.
    pub known: Option<OccupancyGrid>,
    /// A second grid whose cells are outlined over this one (the coarse grid in Q11).
    pub overlay: Option<OccupancyGrid>,
    pub landmarks: Vec<Point>,
    pub paths: Vec<PathLayer>,
    pub trajectories: Vec<TrajectoryLayer>,
    pub ellipses: Vec<EllipseLayer>,
    pub start: Option<Point>,
    pub goal: Option<Point>,
    /// Draw every cell's outline (default: when cells are at least 4 px wide).
    pub grid_lines: Option<bool>,
    /// The part of the world to show (default: the whole grid).
    pub view: Option<Bounds>,
    /// The legend's words for inflated cells (default: "inflated cell").
    pub zone_label: Option<String>,
}

impl Panel {
    pub fn new(title: impl Into<String>, truth: OccupancyGrid) -> Self {
        Panel {
            title: title.into(),
            truth,
            known: None,
            overlay: None,
            landmarks: Vec::new(),
            paths: Vec::new(),
            trajectories: Vec::new(),
            ellipses: Vec::new(),
            start: None,
            goal: None,
            grid_lines: None,
            view: None,
            zone_label: None,
        }
    }

    /// The part of the world shown: the view, or the whole grid.
    pub fn area(&self) -> Bounds {
        self.view.unwrap_or(self.truth.spec().world_bounds())
    }

    pub fn with_landmarks(mut self, landmarks: Vec<Point>) -> Self {
        self.landmarks = landmarks;
        self
    }

    pub fn with_known(mut self, known: OccupancyGrid) -> Self {
        self.known = Some(known);
        self
    }

    pub fn with_endpoints(mut self, start: Point, goal: Point) -> Self {
        self.start = Some(start);
        self.goal = Some(goal);
        self
    }

    pub fn with_path(mut self, label: impl Into<String>, points: Vec<Point>, style: PathStyle) -> Self {
        self.paths.push(PathLayer { label: label.into(), points, style });
        self
    }

    pub fn with_trajectory(mut self, t: TrajectoryLayer) -> Self {
        self.trajectories.push(t);
        self
    }

    pub fn with_ellipses(mut self, e: EllipseLayer) -> Self {
        self.ellipses.push(e);
        self
    }
}

/// Panels side by side under one title, with a legend and a caption.
#[derive(Debug, Clone)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    /// A line under the legend, e.g. the data set to cite.
    pub caption: Option<String>,
    /// Pixels per metre; by default chosen so that a panel is about 640 px tall.
    pub scale: Option<f64>,
}

impl Figure {
    pub fn new(title: impl Into<String>, panels: Vec<Panel>) -> Self {
        Figure { title: title.into(), panels, caption: None, scale: None }
    }

    pub fn with_caption(mut self, caption: impl Into<String>) -> Self {
        self.caption = Some(caption.into());
        self
    }

    pub fn to_svg(&self) -> String {
        svg::render(self)
    }

    pub fn to_png(&self) -> crate::error::Result<Vec<u8>> {
        render_png(&self.to_svg())
    }
}
