//! Online planning: at every step the plan's cost is the optimal cost on the map known then
//! (rebuilt here from the cells visited and the sensing radius), and the run reaches the goal
//! exactly when the true map allows it.

mod common;

use common::{MODELS, reference_cost, reference_plan, same_cost, same_length, ties_by_length};
use gridnav::grid::{Cell, CellState, GridSpec, OccupancyGrid};
use gridnav::plan::online::{DStarLite, OnlineConfig, OnlinePlanner, Replanner, run_online};
use gridnav::plan::{AStar, Heuristic};
use proptest::prelude::*;

/// The map known after visiting `visited`: the truth within `radius` of each, the prior cost
/// (0: free) elsewhere.
fn known_after(truth: &OccupancyGrid, visited: &[Cell], radius: u32, prior: u8) -> OccupancyGrid {
    let mut known = OccupancyGrid::filled(*truth.spec(), CellState::Free);
    for i in 0..truth.spec().len() {
        known.set_cost(truth.spec().cell(i), prior);
    }
    for (cell, _) in truth.iter() {
        if visited.iter().any(|v| v.chebyshev(cell) <= radius) {
            known.set_cost(cell, truth.cost(cell));
        }
    }
    known
}

fn random_world() -> impl Strategy<Value = (OccupancyGrid, Cell, Cell, u32, u8)> {
    (3u32..20, 3u32..20, 0.0f64..0.4, 1u32..4, prop::sample::select(vec![0u8, 0, 60, 252])).prop_flat_map(
        |(cols, rows, density, radius, prior)| {
            let n = (cols * rows) as usize;
            (prop::collection::vec(0.0f64..1.0, n), 0..cols, 0..rows, 0..cols, 0..rows).prop_map(
                move |(noise, sc, sr, gc, gr)| {
                    let spec = GridSpec::with_size(cols, rows, 0.5).unwrap();
                    let mut grid = OccupancyGrid::filled(spec, CellState::Free);
                    for (i, v) in noise.into_iter().enumerate() {
                        if v < density {
                            grid.set(spec.cell(i), CellState::Occupied);
                        } else if v < density + 0.4 {
                            // Graded cells: sensed as cost increases by the costmap model.
                            grid.set_cost(spec.cell(i), common::graded(v));
                        }
                    }
                    let (s, g) = (Cell::new(sc, sr), Cell::new(gc, gr));
                    grid.set(s, CellState::Free);
                    grid.set(g, CellState::Free);
                    (grid, s, g, radius, prior)
                },
            )
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(128), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_online_step_is_optimal_on_the_map_known_then((truth, start, goal, radius, prior) in random_world()) {
        for (model, planner_name) in MODELS.into_iter().flat_map(|m| [(m, "replan"), (m, "dstar-lite")]) {
            let h = Heuristic::tightest(&model);
            let planner: Box<dyn OnlinePlanner> = match planner_name {
                "replan" => Box::new(Replanner::new(AStar::new(model, h), goal)),
                _ => Box::new(DStarLite::new(model, h, *truth.spec(), goal)),
            };
            // A prior above the truth's costs makes sensing lower them: D* Lite repairs both ways.
            let config = OnlineConfig { sense_radius: radius, prior_cost: prior, record_plans: true, ..OnlineConfig::for_grid(&truth) };
            let run = run_online(&truth, start, goal, planner, config);
            let reachable = reference_cost(&truth, model, start, goal).is_some();
            prop_assert_eq!(run.reached(), reachable, "{} {:?} {:?} start {:?} goal {:?} cells {:?}\n{}", planner_name, model, run.failure, start, goal, run.cells, truth);
            if run.reached() {
                prop_assert_eq!(run.cells.last(), Some(&goal));
            }
            for (k, step) in run.steps.iter().enumerate() {
                prop_assert_eq!(step.cell, run.cells[k]);
                let known = known_after(&truth, &run.cells[..=k], radius, prior);
                let best = reference_plan(&known, model, step.cell, goal);
                prop_assert!(
                    best.is_some_and(|(b, _)| same_cost(b, step.plan_cost)),
                    "{} {:?} step {}: plan_cost {} vs optimal {:?}", planner_name, model, k, step.plan_cost, best
                );
                // Among the plans of least cost, one of least length.
                let length = gridnav::plan::Plan { cells: step.plan.clone(), cost: step.plan_cost, expanded: 0 }
                    .length_m(truth.spec());
                let shortest = best.map_or(f64::NAN, |(_, l)| l);
                prop_assert!(
                    !ties_by_length(model) || same_length(length, shortest),
                    "{} {:?} step {}: length {} vs shortest {}\n{}", planner_name, model, k, length, shortest, known
                );
            }
            // Consecutive cells are neighbours.
            prop_assert!(run.cells.windows(2).all(|w| w[0].chebyshev(w[1]) == 1));
        }
    }
}

#[test]
fn an_enclosed_goal_is_a_clear_failure_not_a_loop() {
    let spec = GridSpec::with_size(9, 9, 1.0).unwrap();
    let mut truth = OccupancyGrid::filled(spec, CellState::Free);
    for (dc, dr) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
        truth.set(spec.offset(Cell::new(6, 6), dc, dr).unwrap(), CellState::Occupied);
    }
    let model = MODELS[1];
    let planner = Replanner::new(AStar::new(model, Heuristic::Chebyshev), Cell::new(6, 6));
    let run = run_online(&truth, Cell::new(0, 0), Cell::new(6, 6), planner, OnlineConfig::for_grid(&truth));
    assert_eq!(run.failure, Some(gridnav::error::PlanError::NoPath));
    assert!(run.cells.len() < 40, "it gave up soon after seeing the wall: {} cells", run.cells.len());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(128), failure_persistence: None, ..ProptestConfig::default() })]

    /// D* Lite's paths (kept from step to step where they stay valid) cost what it says.
    #[test]
    fn dstar_lite_paths_are_walkable_and_cost_what_they_say((truth, start, goal, radius, prior) in random_world()) {
        use gridnav::plan::online::OnlineSession;
        for model in MODELS {
            let planner = DStarLite::new(model, Heuristic::tightest(&model), *truth.spec(), goal);
            let mut session = OnlineSession::with_prior(&truth, planner, radius, prior);
            let mut at = start;
            for _ in 0..4 * truth.spec().len() {
                session.sense(at);
                let Ok(plan) = session.plan_from(at) else { break };
                let walked = gridnav::plan::path_cost(&model, session.known(), &plan.cells);
                prop_assert!(walked.is_some_and(|c| same_cost(c, plan.cost)), "{model:?}: {walked:?} vs {}", plan.cost);
                prop_assert_eq!(plan.cells.last(), Some(&goal));
                if at == goal { break; }
                at = plan.cells[1];
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(128), failure_persistence: None, ..ProptestConfig::default() })]

    /// D* Lite planning from cells far apart, obstacles among them (noise can push a driven robot
    /// into one), agrees with A* from scratch on the map known then, at every plan.
    #[test]
    fn dstar_lite_from_any_cell_agrees_with_astar(
        (truth, start, goal, radius, prior) in random_world(),
        hops in prop::collection::vec((0u32..20, 0u32..20), 1..12),
    ) {
        use gridnav::plan::Planner;
        use gridnav::plan::online::OnlineSession;
        let spec = *truth.spec();
        for model in MODELS {
            let h = Heuristic::tightest(&model);
            let planner = DStarLite::new(model, h, spec, goal);
            let mut session = OnlineSession::with_prior(&truth, planner, radius, prior);
            let mut astar = AStar::new(model, h);
            let cells = std::iter::once(start).chain(hops.iter().map(|&(c, r)| Cell::new(c % spec.cols(), r % spec.rows())));
            for at in cells {
                session.sense(at);
                let length = |p: gridnav::plan::Plan| (p.cost, p.length_m(&spec));
                let d = session.plan_from(at).map(length);
                let a = astar.plan(session.known(), at, goal).map(length);
                match (&d, &a) {
                    (Ok(x), Ok(y)) => prop_assert!(
                        same_cost(x.0, y.0) && same_length(x.1, y.1),
                        "{model:?} from {at:?} (obstacle: {}): {x:?} vs {y:?}", truth.is_obstacle(at)
                    ),
                    _ => prop_assert_eq!(d.is_ok(), a.is_ok(), "{:?} from {:?}: {:?} vs {:?}", model, at, d, a),
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(128), failure_persistence: None, ..ProptestConfig::default() })]

    /// A planner given goal after goal on one map plans every run exactly as a new one would:
    /// the same cells, costs and expansions at every step.
    #[test]
    fn a_retargeted_planner_plans_as_a_new_one(
        (truth, start, goal, radius, prior) in random_world(),
        queries in prop::collection::vec((0u32..20, 0u32..20, 0u32..20, 0u32..20), 1..4),
    ) {
        let spec = *truth.spec();
        let on_grid = |c: u32, r: u32| Cell::new(c % spec.cols(), r % spec.rows());
        let queries: Vec<(Cell, Cell)> = std::iter::once((start, goal))
            .chain(queries.iter().map(|&(sc, sr, gc, gr)| (on_grid(sc, sr), on_grid(gc, gr))))
            .collect();
        for model in MODELS {
            let h = Heuristic::tightest(&model);
            let config = OnlineConfig { sense_radius: radius, prior_cost: prior, record_plans: true, ..OnlineConfig::for_grid(&truth) };
            let mut kept: [Box<dyn OnlinePlanner>; 2] = [
                Box::new(Replanner::new(AStar::new(model, h), goal)),
                Box::new(DStarLite::new(model, h, spec, goal)),
            ];
            for &(s, g) in &queries {
                for planner in kept.iter_mut() {
                    planner.retarget(g);
                    let fresh: Box<dyn OnlinePlanner> = match planner.name() {
                        "replan" => Box::new(Replanner::new(AStar::new(model, h), g)),
                        _ => Box::new(DStarLite::new(model, h, spec, g)),
                    };
                    let want = run_online(&truth, s, g, fresh, config);
                    let got = run_online(&truth, s, g, &mut *planner, config);
                    let trace = |r: &gridnav::plan::online::OnlineRun| {
                        r.steps.iter().map(|s| (s.cell, s.plan_cost, s.expanded)).collect::<Vec<_>>()
                    };
                    prop_assert_eq!(&got.cells, &want.cells, "{} {:?} from {:?} to {:?}", planner.name(), model, s, g);
                    prop_assert_eq!(trace(&got), trace(&want));
                    prop_assert_eq!(&got.failure, &want.failure);
                }
            }
        }
    }
}

/// Worlds where sensing lowers costs (the prior above the truth) so that a queued cell turns
/// from under- to overconsistent at the same `k1`: D* Lite once dropped such a cell as stale
/// and planned dearer than A* (3.31 against 3.20 on the first). Found by a search over a million
/// random worlds, of which 20 went wrong so.
#[test]
fn dstar_lite_keeps_a_cell_whose_class_flips_at_the_same_k1() {
    use gridnav::plan::Planner;
    use gridnav::plan::online::OnlineSession;
    struct World {
        cols: u32,
        rows: u32,
        costs: &'static [u8],
        goal: (u32, u32),
        prior: u8,
        radius: u32,
        hops: &'static [(u32, u32)],
        corner_cutting: bool,
        penalty: f64,
    }
    let worlds = [
        World {
            cols: 7,
            rows: 6,
            costs: &[
                133, 27, 0, 39, 0, 75, 185, 254, 142, 0, 0, 0, 70, 117, 0, 254, 153, 218, 0, 0, 152, 75, 116,
                0, 0, 0, 0, 65, 254, 0, 0, 89, 40, 0, 0, 254, 97, 0, 0, 0, 254, 0,
            ],
            goal: (2, 5),
            prior: 60,
            radius: 2,
            hops: &[(2, 0), (3, 2), (5, 4)],
            corner_cutting: false,
            penalty: 7.5,
        },
        World {
            cols: 4,
            rows: 11,
            costs: &[
                142, 0, 0, 0, 51, 0, 0, 0, 219, 0, 0, 0, 0, 153, 154, 0, 108, 36, 26, 254, 173, 0, 242, 0, 0,
                0, 0, 86, 143, 0, 122, 88, 0, 119, 0, 0, 254, 0, 0, 254, 192, 0, 0, 0,
            ],
            goal: (3, 1),
            prior: 120,
            radius: 2,
            hops: &[(1, 5), (1, 4), (0, 1)],
            corner_cutting: false,
            penalty: 7.5,
        },
    ];
    for w in worlds {
        let spec = GridSpec::with_size(w.cols, w.rows, 0.5).unwrap();
        let mut truth = OccupancyGrid::filled(spec, CellState::Free);
        for (i, &c) in w.costs.iter().enumerate() {
            truth.set_cost(spec.cell(i), c);
        }
        let model =
            gridnav::plan::CostModel::Costmap { corner_cutting: w.corner_cutting, penalty: w.penalty };
        let (h, goal) = (Heuristic::tightest(&model), Cell::new(w.goal.0, w.goal.1));
        let mut session =
            OnlineSession::with_prior(&truth, DStarLite::new(model, h, spec, goal), w.radius, w.prior);
        let mut astar = AStar::new(model, h);
        for &(c, r) in w.hops {
            let at = Cell::new(c, r);
            session.sense(at);
            let d = session.plan_from(at).map(|p| p.cost);
            let a = astar.plan(session.known(), at, goal).map(|p| p.cost);
            match (&d, &a) {
                (Ok(x), Ok(y)) => {
                    assert!(same_cost(*x, *y), "{}x{} from {at:?}: {x} against A*'s {y}", w.cols, w.rows)
                }
                _ => assert_eq!(d.is_ok(), a.is_ok(), "from {at:?}: {d:?} against {a:?}"),
            }
        }
    }
}

/// Found by the property test above once it compared lengths: after plans that found no path,
/// D* Lite handed back its last path unchecked (nothing changed since the failed plan), made on
/// the map known at the start; planning from an obstacle cell under the octile model without
/// corner cutting, its first move was a diagonal past a corner sensed blocked since, shorter
/// than any legal path, while its cost was the legal plan's.
#[test]
fn dstar_lite_from_an_obstacle_cell_plans_no_diagonal_past_a_blocked_corner() {
    use gridnav::plan::Planner;
    use gridnav::plan::online::OnlineSession;
    let spec = GridSpec::with_size(5, 9, 0.5).unwrap();
    let mut costs = vec![254u8; 45];
    for (i, c) in [(19, 0), (24, 145), (42, 6), (43, 97), (44, 0)] {
        costs[i] = c;
    }
    let truth = OccupancyGrid::from_costs(spec, costs).unwrap();
    let (start, goal) = (Cell::new(4, 8), Cell::new(4, 3));
    let model = gridnav::plan::CostModel::Octile { corner_cutting: false };
    let h = Heuristic::tightest(&model);
    let mut session = OnlineSession::with_prior(&truth, DStarLite::new(model, h, spec, goal), 2, 60);
    let mut astar = AStar::new(model, h);
    let hops = [(16, 3), (18, 2), (0, 2), (3, 8), (17, 12), (2, 8), (8, 9), (3, 4)];
    for at in std::iter::once(start).chain(hops.iter().map(|&(c, r)| Cell::new(c % 5, r % 9))) {
        session.sense(at);
        let d = session.plan_from(at);
        let a = astar.plan(session.known(), at, goal);
        if let (Ok(d), Ok(a)) = (&d, &a) {
            let walked = gridnav::plan::path_cost(&model, session.known(), &d.cells);
            assert!(
                walked.is_some_and(|c| same_cost(c, d.cost)),
                "from {at:?}: {:?} walks {walked:?}",
                d.cells
            );
            assert!(
                same_cost(d.cost, a.cost) && same_length(d.length_m(&spec), a.length_m(&spec)),
                "from {at:?}"
            );
        } else {
            assert_eq!(d.is_ok(), a.is_ok(), "from {at:?}");
        }
    }
}
