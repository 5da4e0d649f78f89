//! One run as one figure panel: offline plans, online runs, drives.

use crate::figure::{Panel, PathStyle, TrajectoryLayer};
use crate::grid::Cell;
use crate::plan::Plan;
use crate::plan::online::OnlineRun;
use crate::sim::{DriveMode, DriveRun};
use crate::world::{Case, Problem, World};

fn fmt_cost(c: f64) -> String {
    if c.fract() == 0.0 { format!("{c:.0}") } else { format!("{c:.3}") }
}

/// A panel of a plan made with full knowledge of the map.
pub fn offline_panel(world: &World, case: &Case, problem: &Problem, plan: &Plan) -> Panel {
    let spec = problem.grid.spec();
    let title = format!(
        "{}: ({}, {}) to ({}, {})\ncost {}, {:.2} m, {} cells, {} expanded",
        case.name,
        case.start.x,
        case.start.y,
        case.goal.x,
        case.goal.y,
        fmt_cost(plan.cost),
        plan.length_m(spec),
        plan.cells.len(),
        plan.expanded
    );
    let title = match &problem.escape {
        Some(e) => format!(
            "{title}, out of the robot radius first: {} moves, {:.2} m",
            e.cells.len() - 1,
            e.length_m
        ),
        None => title,
    };
    Panel::new(title, problem.grid.clone())
        .with_landmarks(world.landmark_points())
        .with_endpoints(case.start, case.goal)
        .with_path("planned path", plan.waypoints(spec), PathStyle::Planned)
}

/// A panel of an online run: what was sensed, the first plan and the cells traversed.
pub fn online_panel(
    world: &World,
    case: &Case,
    problem: &Problem,
    run: &OnlineRun,
    first: Option<&Plan>,
) -> Panel {
    let spec = problem.grid.spec();
    let centres = |cells: &[Cell]| cells.iter().map(|&c| spec.cell_to_world(c)).collect::<Vec<_>>();
    let length = run.length_m();
    let outcome = match &run.failure {
        None => format!("{} moves, {:.2} m", run.cells.len() - 1, length),
        Some(e) => format!("FAILED: {e}"),
    };
    let title = format!(
        "{} online: {}\n{} replans, {} expanded, {} obstacle cells found",
        case.name,
        outcome,
        run.replans(),
        run.expanded(),
        run.discovered()
    );
    let mut panel = Panel::new(title, problem.grid.clone())
        .with_known(run.known.clone())
        .with_landmarks(world.landmark_points())
        .with_endpoints(case.start, case.goal);
    if let Some(first) = first {
        panel = panel.with_path("first plan (nothing known)", first.waypoints(spec), PathStyle::FirstPlan);
    }
    panel.with_path("traversed cells", centres(&run.cells), PathStyle::Traversed)
}

/// The colour of a drive's poses and heading arrows.
pub const TRAJECTORY_COLOUR: &str = "#e65100";
/// The colour of a second drive on the same panel (the coarse grid in Q11).
pub const SECOND_TRAJECTORY_COLOUR: &str = "#8e24aa";

/// What an estimator believed: its poses and their uncertainty.
pub const ESTIMATE_COLOUR: &str = "#00838f";

/// Seconds between the uncertainty ellipses drawn along an estimate.
pub const ELLIPSE_EVERY_S: f64 = 2.0;

/// The 95 % ellipses of (x, y) at `estimates`, one every [`ELLIPSE_EVERY_S`] given rows `dt`
/// seconds apart.
pub fn ellipse_layer(
    label: impl Into<String>,
    estimates: impl Iterator<Item = (crate::geometry::Point, [[f64; 3]; 3])>,
    dt: f64,
) -> crate::figure::EllipseLayer {
    let every = ((ELLIPSE_EVERY_S / dt).round() as usize).max(1);
    crate::figure::EllipseLayer {
        label: label.into(),
        ellipses: estimates
            .step_by(every)
            .map(|(p, c)| (p, [[c[0][0], c[0][1]], [c[1][0], c[1][1]]]))
            .collect(),
        colour: ESTIMATE_COLOUR,
    }
}

/// A drive's pose and heading at every step, as a figure layer.
pub fn trajectory_layer(label: impl Into<String>, run: &DriveRun, colour: &'static str) -> TrajectoryLayer {
    TrajectoryLayer {
        label: label.into(),
        poses: run.poses().map(|p| (p.position(), p.theta)).collect(),
        colour,
    }
}

/// A panel of one drive: the cells (with what was sensed), the path planned first and the
/// robot's pose and heading at every step.
pub fn drive_panel(world: &World, case: &Case, problem: &Problem, run: &DriveRun) -> Panel {
    let spec = problem.grid.spec();
    let outcome = match &run.failure {
        None => format!("{:.1} s, {:.2} m", run.time_s(), run.distance_m),
        Some(f) => format!("FAILED: {f}"),
    };
    let mut title = format!(
        "{}: {outcome}\n{} replans, min clearance {:.2} m, {:.1} s in inflated cells",
        case.name, run.replans, run.min_clearance_m, run.time_in_occupied_s
    );
    if let Some(e) = run.localisation_error() {
        title.push_str(&format!(
            "\nsteering by {}: error {:.3} m RMSE, {:.3} m at most, mean NEES {:.1}",
            run.localize.title(),
            e.rmse_m,
            e.max_m,
            e.mean_nees
        ));
    }
    let planned: Vec<_> = run.planned.iter().map(|&c| spec.cell_to_world(c)).collect();
    let planner = crate::plan::online::planner_title(run.planner);
    let (label, style) = match run.mode {
        DriveMode::Follow => (format!("path planned first ({planner}, perfect motion)"), PathStyle::Planned),
        DriveMode::PlanWhileDriving => {
            (format!("first plan of {planner} (nothing known)"), PathStyle::FirstPlan)
        }
    };
    // On fine grids the whole map would make the steps a pixel apart: zoom on the run.
    let view = (spec.cell_m() < 0.5).then(|| {
        let around: Vec<_> = run.poses().map(|p| p.position()).chain(planned.iter().copied()).collect();
        view_around(spec, &around, 0.6)
    });
    let mut panel = Panel::new(title, problem.grid.clone())
        .with_known(run.known.clone())
        .with_landmarks(world.landmark_points())
        .with_endpoints(case.start, case.goal)
        .with_path(label, planned, style)
        .with_trajectory(trajectory_layer(
            if run.estimates.is_empty() {
                "robot: position and heading tick every step, arrows spaced"
            } else {
                "true pose: position and heading tick every step, arrows spaced"
            },
            run,
            TRAJECTORY_COLOUR,
        ));
    if let Some(first) = run.estimate_start {
        let believed = std::iter::once(first).chain(run.estimates.iter().copied());
        let what = run.localize.title();
        let dt = run.trajectory.first().map_or(0.1, |r| r.t);
        panel = panel
            .with_trajectory(TrajectoryLayer {
                label: format!("pose believed ({what}), steered by"),
                poses: believed.clone().map(|e| (e.pose.position(), e.pose.theta)).collect(),
                colour: ESTIMATE_COLOUR,
            })
            .with_ellipses(ellipse_layer(
                format!("95 % ellipse of the belief, every {ELLIPSE_EVERY_S} s"),
                believed.map(|e| (e.pose.position(), e.covariance)),
                dt,
            ));
    }
    panel.view = view;
    panel
}

/// Drive panels side by side, each titled `name, ` and its own title, under one view (on fine
/// grids, around every run's true and believed poses and its plan, `margin_m` wider) so that
/// they compare cell for cell.
pub fn side_by_side(
    world: &World,
    case: &Case,
    problem: &Problem,
    runs: &[(String, DriveRun)],
    margin_m: f64,
) -> Vec<Panel> {
    let spec = problem.grid.spec();
    let mut seen = Vec::new();
    let mut panels = Vec::new();
    for (name, run) in runs {
        seen.extend(run.poses().map(|p| p.position()));
        seen.extend(run.estimates.iter().map(|e| e.pose.position()));
        seen.extend(run.planned.iter().map(|&c| spec.cell_to_world(c)));
        let mut panel = drive_panel(world, case, problem, run);
        panel.title = format!("{name}, {}", panel.title);
        panels.push(panel);
    }
    let view = (spec.cell_m() < 0.5).then(|| view_around(spec, &seen, margin_m));
    for p in &mut panels {
        p.view = view;
    }
    panels
}

/// A view of `spec` around `points`, `margin_m` wider on every side, on cell edges and inside
/// the bounds: figures of fine grids zoom on what happened.
pub fn view_around(
    spec: &crate::grid::GridSpec,
    points: &[crate::geometry::Point],
    margin_m: f64,
) -> crate::grid::Bounds {
    let b = spec.bounds();
    let r = spec.cell_m();
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        x0 = x0.min(p.x);
        x1 = x1.max(p.x);
        y0 = y0.min(p.y);
        y1 = y1.max(p.y);
    }
    if !x0.is_finite() {
        return b;
    }
    let snap_down = |v: f64, min: f64| (min + ((v - min) / r).floor() * r).max(min);
    let snap_up = |v: f64, min: f64, max: f64| (min + ((v - min) / r).ceil() * r).min(max);
    let (x0, x1) = (snap_down(x0 - margin_m, b.xmin), snap_up(x1 + margin_m, b.xmin, b.xmax));
    let (y0, y1) = (snap_down(y0 - margin_m, b.ymin), snap_up(y1 + margin_m, b.ymin, b.ymax));
    crate::grid::Bounds { xmin: x0, xmax: x1, ymin: y0, ymax: y1 }
}

/// Grows every panel's view to the widest and the tallest of them, about its own middle, inside
/// the map and on cell edges: panels side by side at one scale then share one size, with more
/// of the map where a run was narrow, instead of white space under it (Q10's B2, a run along a
/// row, filled a third of its column).
pub fn even_views(spec: &crate::grid::GridSpec, panels: &mut [Panel]) {
    let (b, r) = (spec.bounds(), spec.cell_m());
    // A view in whole cells from the map's corner: (first column, last column + 1, rows alike).
    let cells = |v: crate::grid::Bounds| {
        let at = |m: f64, min: f64| ((m - min) / r).round() as i64;
        (at(v.xmin, b.xmin), at(v.xmax, b.xmin), at(v.ymin, b.ymin), at(v.ymax, b.ymin))
    };
    let views: Vec<_> = panels.iter().filter_map(|p| p.view).map(cells).collect();
    let wide = views.iter().map(|v| v.1 - v.0).max().unwrap_or(0).min(spec.cols() as i64);
    let tall = views.iter().map(|v| v.3 - v.2).max().unwrap_or(0).min(spec.rows() as i64);
    // [lo, hi) grown to `want` cells, half on each side, then moved back inside [0, limit).
    let grow = |lo: i64, hi: i64, want: i64, limit: i64| {
        let lo = (lo - (want - (hi - lo)) / 2).clamp(0, limit - want);
        (lo, lo + want)
    };
    for p in panels.iter_mut() {
        if let Some(v) = p.view.map(cells) {
            let (c0, c1) = grow(v.0, v.1, wide, spec.cols() as i64);
            let (r0, r1) = grow(v.2, v.3, tall, spec.rows() as i64);
            let edge = |k: i64, min: f64| min + k as f64 * r;
            p.view = Some(crate::grid::Bounds {
                xmin: edge(c0, b.xmin),
                xmax: edge(c1, b.xmin),
                ymin: edge(r0, b.ymin),
                ymax: edge(r1, b.ymin),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Bounds, CellState, GridSpec, OccupancyGrid};

    #[test]
    fn even_views_share_one_size_and_keep_each_run_in_view_inside_the_map() {
        let spec = GridSpec::new(Bounds::new(-2.0, 5.0, -6.0, 6.0).unwrap(), 0.1).unwrap();
        let grid = OccupancyGrid::filled(spec, CellState::Free);
        let views = [
            Bounds::new(0.3, 3.1, -4.2, -0.9).unwrap(),
            Bounds::new(1.8, 5.0, -0.8, 0.9).unwrap(),
            Bounds::new(-1.2, 2.6, 0.8, 4.6).unwrap(),
            Bounds::new(-2.0, -1.0, 5.5, 6.0).unwrap(),
        ];
        let mut panels: Vec<Panel> = views
            .iter()
            .map(|&v| {
                let mut p = Panel::new("p", grid.clone());
                p.view = Some(v);
                p
            })
            .collect();
        even_views(&spec, &mut panels);
        let cells = |m: f64| m / 0.1;
        for (p, old) in panels.iter().zip(&views) {
            let v = p.view.unwrap();
            assert!((v.width() - 3.8).abs() < 1e-9 && (v.height() - 3.8).abs() < 1e-9, "{v:?}");
            assert!(v.xmin <= old.xmin + 1e-9 && v.xmax >= old.xmax - 1e-9, "{v:?} holds {old:?}");
            assert!(v.ymin <= old.ymin + 1e-9 && v.ymax >= old.ymax - 1e-9, "{v:?} holds {old:?}");
            assert!(v.xmin >= -2.0 - 1e-9 && v.xmax <= 5.0 + 1e-9, "{v:?}");
            assert!(v.ymin >= -6.0 - 1e-9 && v.ymax <= 6.0 + 1e-9, "{v:?}");
            for edge in [v.xmin + 2.0, v.xmax + 2.0, v.ymin + 6.0, v.ymax + 6.0] {
                assert!((cells(edge) - cells(edge).round()).abs() < 1e-6, "{v:?} on cell edges");
            }
        }
        // A view against the map's edge grows away from it.
        let corner = panels[3].view.unwrap();
        assert!((corner.xmin + 2.0).abs() < 1e-9 && (corner.ymax - 6.0).abs() < 1e-9, "{corner:?}");
    }
}
