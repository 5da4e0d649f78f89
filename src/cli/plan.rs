//! `gridnav plan`: one path, offline or online, as text, JSON and figures.

use super::{CaseArgs, EndpointArgs, OnlineArgs, OutputArgs, SearchArgs, WorldArgs};
use anyhow::Result;
use gridnav::error::PlanError;
use gridnav::figure::Figure;
use gridnav::grid::Cell;
use gridnav::plan::online::{OnlineConfig, run_online};
use gridnav::plan::{AStar, CostModel, Heuristic, Jps, Plan, Planner, path_cost};
use gridnav::report::{offline_panel, online_panel};
use serde_json::{Value, json};
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    #[command(flatten)]
    world: WorldArgs,
    #[command(flatten)]
    case: CaseArgs,
    #[command(flatten)]
    search: SearchArgs,
    /// Online A*: start knowing no obstacle, sense around the robot, replan after each step.
    #[arg(long)]
    online: bool,
    #[command(flatten)]
    online_args: OnlineArgs,
    /// Online step limit [default: 4 x the number of cells].
    #[arg(long, value_name = "N", requires = "online")]
    max_steps: Option<usize>,
    /// Write a replay of the online run: one self-contained HTML page (open it in a browser).
    #[arg(long, value_name = "FILE", requires = "online")]
    html: Option<std::path::PathBuf>,
    #[command(flatten)]
    endpoints: EndpointArgs,
    /// Offline: use A* even where Jump Point Search applies (octile, no corner cutting).
    #[arg(long)]
    no_jps: bool,
    #[command(flatten)]
    output: OutputArgs,
}

fn cell_json(c: Cell) -> Value {
    json!([c.col, c.row])
}

pub fn run(a: PlanArgs) -> Result<ExitCode> {
    let world = a.world.world()?;
    let case = a.case.case(&world)?;
    let model = a.search.model()?;
    let heuristic = a.search.heuristic(&model);
    let problem = a.world.problem(&world, &case, &a.endpoints, &model)?;
    let spec = *problem.grid.spec();
    let sense_radius = a.online_args.sense_cells(spec.cell_m());
    let mut out = json!({
        "case": case.name,
        "start": [case.start.x, case.start.y],
        "goal": [case.goal.x, case.goal.y],
        "start_cell": cell_json(problem.start_cell()),
        "goal_cell": cell_json(problem.goal),
        "cell_m": spec.cell_m(),
        "grid": [spec.cols(), spec.rows()],
        "inflation_m": case.inflation_m,
        "shape": case.shape,
        "robot_radius_m": a.world.robot_radius(),
        "cost_model": model.name(),
        "cost_penalty": matches!(model, CostModel::Costmap { .. }).then(|| model.penalty()),
        "inflation": a.world.inflation_layer(matches!(model, CostModel::Costmap { .. })),
        "heuristic": heuristic.name(),
        "online": a.online,
        "escape": problem.escape.as_ref().map(|e| json!({
            "cells": e.cells.iter().map(|&c| cell_json(c)).collect::<Vec<_>>(),
            "length_m": e.length_m,
        })),
    });
    let (found, figure, text) = if a.online {
        let mut config = OnlineConfig::for_grid(&problem.grid);
        config.sense_radius = sense_radius;
        if let Some(n) = a.max_steps {
            config.max_steps = n;
        }
        config.record_plans = a.html.is_some();
        let planner = a.online_args.planner(model, heuristic, spec, problem.goal);
        let mut run = run_online(&problem.grid, problem.start, problem.goal, planner, config);
        if let Some(e @ PlanError::Disagreement { .. }) = &run.failure {
            return Err(gridnav::error::Error::Plan(e.clone()).into());
        }
        if let Some(path) = &a.html {
            let title = format!(
                "{}: online planning ({} planner, {}), sensing radius {}",
                case.name,
                a.online_args.planner_name(),
                model.name(),
                sense_radius
            );
            let replay = gridnav::figure::replay::Replay::of_online(&world, &problem, &run, title);
            super::write_file(path, replay.to_html().as_bytes())?;
        }
        // The cost is that of the plan from the escape's end; the cells include the way out.
        let cost = path_cost(&model, &problem.grid, &run.cells);
        run.cells = with_escape(&problem, &run.cells);
        let waypoints: Vec<_> = run.cells.iter().map(|&c| spec.cell_to_world(c)).collect();
        let length = run.length_m();
        let fields = json!({
            "found": run.reached(),
            "planner": a.online_args.planner_name(),
            "sense_radius": sense_radius,
            "cost": cost,
            "length_m": length,
            "cells": run.cells.iter().map(|&c| cell_json(c)).collect::<Vec<_>>(),
            "waypoints": waypoints.iter().map(|p| json!([p.x, p.y])).collect::<Vec<_>>(),
            "expanded": run.expanded(),
            "replans": run.replans(),
            "discovered": run.discovered(),
            "entered_occupied": run.entered_occupied,
            "steps": run.steps.iter().map(|s| json!({
                "cell": cell_json(s.cell),
                "plan_cost": s.plan_cost,
                "expanded": s.expanded,
                "discovered": s.discovered,
                "sensed": s.sensed.len(),
            })).collect::<Vec<_>>(),
            "error": run.failure.as_ref().map(|e| e.to_string()),
        });
        super::merge(&mut out, fields);
        let text = match &run.failure {
            None => format!(
                "{}: online ({} planner, sensing radius {}) reached the goal in {} moves, {:.2} m, cost {}; {} replans, {} nodes expanded, {} obstacle cells discovered, {} moves into obstacles",
                case.name,
                a.online_args.planner_name(),
                sense_radius,
                run.cells.len() - 1,
                length,
                cost.map_or("n/a".to_string(), |c| format!("{c}")),
                run.replans(),
                run.expanded(),
                run.discovered(),
                run.entered_occupied
            ),
            Some(e) => {
                format!("{}: online planning failed after {} moves: {e}", case.name, run.cells.len() - 1)
            }
        };
        let first = gridnav::report::first_online_plan(&problem, model, heuristic);
        let panel = online_panel(&world, &case, &problem, &run, first.as_ref());
        (
            run.reached(),
            Figure::new(format!("online A*, {}, {} heuristic", model.name(), heuristic.name()), vec![panel]),
            text,
        )
    } else {
        // JPS where it applies: uniform octile costs without corner cutting, octile heuristic.
        let jps = !a.no_jps
            && model == (CostModel::Octile { corner_cutting: false })
            && heuristic == Heuristic::Octile;
        let result = if jps {
            Jps::new().plan(&problem.grid, problem.start, problem.goal)
        } else {
            AStar::new(model, heuristic).plan(&problem.grid, problem.start, problem.goal)
        };
        super::merge(&mut out, json!({ "planner": if jps { "jps" } else { "astar" } }));
        match result {
            Ok(mut plan) => {
                plan.cells = with_escape(&problem, &plan.cells);
                super::merge(&mut out, plan_json(&plan, &spec));
                let text = format!(
                    "{}: cost {}, {:.2} m, {} cells, {} nodes expanded",
                    case.name,
                    plan.cost,
                    plan.length_m(&spec),
                    plan.cells.len(),
                    plan.expanded
                );
                let panel = offline_panel(&world, &case, &problem, &plan);
                (
                    true,
                    Figure::new(format!("A*, {}, {} heuristic", model.name(), heuristic.name()), vec![panel]),
                    text,
                )
            }
            Err(e) => {
                super::merge(&mut out, json!({"found": false, "error": e.to_string()}));
                let text = format!("{}: {e}", case.name);
                let panel = gridnav::figure::Panel::new(format!("{}: {e}", case.name), problem.grid.clone())
                    .with_landmarks(world.landmark_points())
                    .with_endpoints(case.start, case.goal);
                (false, Figure::new("A*: no path", vec![panel]), text)
            }
        }
    };
    let figure = a.world.label_zone(figure).with_caption(world.citation());
    a.output.write_figure(&figure)?;
    if a.output.json {
        println!("{}", serde_json::to_string(&out)?);
    } else if found {
        println!("{text}");
    } else {
        eprintln!("gridnav: {text}");
    }
    Ok(if found { ExitCode::SUCCESS } else { ExitCode::from(3) })
}

/// The escape's cells (if the start had to leave the robot-radius zone) before `cells`, which
/// start where the escape ends.
pub fn with_escape(problem: &gridnav::world::Problem, cells: &[Cell]) -> Vec<Cell> {
    match &problem.escape {
        None => cells.to_vec(),
        Some(e) => e.cells[..e.cells.len() - 1].iter().chain(cells).copied().collect(),
    }
}

fn plan_json(plan: &Plan, spec: &gridnav::grid::GridSpec) -> Value {
    json!({
        "found": true,
        "cost": plan.cost,
        "length_m": plan.length_m(spec),
        "cells": plan.cells.iter().map(|&c| cell_json(c)).collect::<Vec<_>>(),
        "waypoints": plan.waypoints(spec).iter().map(|p| json!([p.x, p.y])).collect::<Vec<_>>(),
        "expanded": plan.expanded,
    })
}
