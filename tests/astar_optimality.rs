//! A* gives the same cost as an independent Dijkstra on random grids (with graded costs), for
//! every cost model and every heuristic admissible for it, and among the least-cost paths one
//! of least length.

mod common;

use common::{MODELS, reference_cost, reference_plan, same_cost, same_length, ties_by_length};
use gridnav::grid::{Cell, CellState, GridSpec, OccupancyGrid};
use gridnav::plan::{AStar, CostModel, GoalFloor, Heuristic, Jps, Planner, Precompute, path_cost};
use proptest::prelude::*;

fn random_grid() -> impl Strategy<Value = (OccupancyGrid, Cell, Cell)> {
    (2u32..24, 2u32..24, 0.0f64..0.45, prop::bool::ANY).prop_flat_map(|(cols, rows, density, fine)| {
        let n = (cols * rows) as usize;
        (
            // Uniform on [0, 1): `f64::POSITIVE`'s fractional part, used before, is 0 for nearly
            // every value it draws (most positive doubles are whole), which walled in almost
            // every start (of the JPS test's 600 plans, 219 found a path, none over 3 cells).
            prop::collection::vec(0.0f64..1.0, n),
            0..cols,
            0..rows,
            0..cols,
            0..rows,
        )
            .prop_map(move |(noise, sc, sr, gc, gr)| {
                let spec = GridSpec::with_size(cols, rows, if fine { 0.1 } else { 1.0 }).unwrap();
                let mut grid = OccupancyGrid::filled(spec, CellState::Free);
                for (i, v) in noise.into_iter().enumerate() {
                    if v < density {
                        let state = if v < density / 2.0 { CellState::Occupied } else { CellState::Inflated };
                        grid.set(spec.cell(i), state);
                    } else if v < density + 0.35 {
                        // Graded cells: free to every model but the costmap one, which prices them.
                        grid.set_cost(spec.cell(i), common::graded(v));
                    }
                }
                (grid, Cell::new(sc, sr), Cell::new(gc, gr))
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(160), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn astar_cost_equals_dijkstra((grid, start, goal) in random_grid()) {
        for model in MODELS {
            let reference = reference_plan(&grid, model, start, goal);
            for h in Heuristic::ALL.into_iter().filter(|h| h.is_admissible_for(&model)) {
                let mut astar = AStar::new(model, h);
                let result = astar.plan(&grid, start, goal);
                // The second query on the same grid reads the move masks built for it: the
                // same search, to the expansion.
                prop_assert_eq!(&astar.plan(&grid, start, goal), &result, "{:?} {:?}, again\n{}", model, h, grid);
                match (reference, result) {
                    (None, Err(_)) => {}
                    (Some((best, shortest)), Ok(plan)) => {
                        prop_assert!(same_cost(plan.cost, best), "{model:?} {h:?}: {} vs {best}\n{grid}", plan.cost);
                        let length = plan.length_m(grid.spec());
                        prop_assert!(
                            !ties_by_length(model) || same_length(length, shortest),
                            "{model:?} {h:?}: length {length} vs {shortest}\n{grid}"
                        );
                        prop_assert_eq!(plan.cells.first(), Some(&start));
                        prop_assert_eq!(plan.cells.last(), Some(&goal));
                        // The path is connected, legal, and costs what the plan says.
                        let walked = path_cost(&model, &grid, &plan.cells);
                        prop_assert!(walked.is_some_and(|c| same_cost(c, plan.cost)), "{walked:?}");
                    }
                    (r, p) => prop_assert!(false, "{model:?} {h:?}: reference {r:?}, A* {p:?}\n{grid}"),
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(160), failure_persistence: None, ..ProptestConfig::default() })]

    /// Under the costmap model A*'s estimate, the heuristic's plus the goal's cost floor, is
    /// consistent in ticks on every allowed move (no more than the move's cost plus the estimate
    /// beyond it) and 0 at the goal, at any reach: A* then expands each cell once and returns a
    /// least-cost path (which the test above checks against Dijkstra).
    #[test]
    fn the_goal_floor_keeps_the_estimate_consistent((grid, start, goal) in random_grid()) {
        let spec = *grid.spec();
        let mut floor = GoalFloor::new();
        for model in MODELS.into_iter().filter(|m| matches!(m, CostModel::Costmap { .. })) {
            let ticks = model.step_ticks(&spec);
            floor.build(&grid, goal, start.chebyshev(goal), ticks.per_cost_straight);
            for h in Heuristic::ALL.into_iter().filter(|h| h.is_admissible_for(&model)) {
                let estimate = |c: Cell| {
                    let (dx, dy) = (c.col.abs_diff(goal.col), c.row.abs_diff(goal.row));
                    h.ticks(&model, dx, dy, &ticks) + floor.at(dx.max(dy))
                };
                prop_assert_eq!(estimate(goal), 0);
                for i in 0..spec.len() {
                    let c = spec.cell(i);
                    let moves = model.neighbours::<u64>(&grid, ticks, i, c.col as usize, c.row as usize);
                    for (_, j, cost) in moves.iter() {
                        let next = spec.cell(j);
                        prop_assert!(
                            estimate(c) <= cost + estimate(next),
                            "{model:?} {h:?}: {c:?} -> {next:?}, {} > {cost} + {}\n{grid}",
                            estimate(c),
                            estimate(next)
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn the_search_space_is_reused_without_leaking_between_queries() {
    let spec = GridSpec::with_size(12, 9, 1.0).unwrap();
    let mut grid = OccupancyGrid::filled(spec, CellState::Free);
    for row in 0..8 {
        grid.set(Cell::new(6, row), CellState::Occupied);
    }
    let model = MODELS[1];
    let mut astar = AStar::new(model, Heuristic::Chebyshev);
    for _ in 0..3 {
        for (s, g) in [(Cell::new(0, 0), Cell::new(11, 0)), (Cell::new(11, 8), Cell::new(0, 3))] {
            let plan = astar.plan(&grid, s, g).unwrap();
            assert!(same_cost(plan.cost, reference_cost(&grid, model, s, g).unwrap()));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(300), failure_persistence: None, ..ProptestConfig::default() })]

    /// JPS finds A*'s cost under the Moving AI rule, scanning or with its jump table, and its
    /// unfolded path is legal; scanning and the table return the same cells (the table is a
    /// speed-up, and one that picked another path of the same cost would move plans).
    #[test]
    fn jps_cost_equals_dijkstra((grid, start, goal) in random_grid()) {
        let model = gridnav::plan::CostModel::Octile { corner_cutting: false };
        let reference = reference_plan(&grid, model, start, goal);
        let [scanned, tabled] =
            [Precompute::Never, Precompute::Always].map(|p| Jps::with_precompute(p).plan(&grid, start, goal));
        let cells = |r: &Result<gridnav::plan::Plan, _>| r.as_ref().ok().map(|p| p.cells.clone());
        prop_assert_eq!(cells(&scanned), cells(&tabled), "scanning and the table differ\n{}", grid);
        for (precompute, result) in [(Precompute::Never, scanned), (Precompute::Always, tabled)] {
            match (reference, result) {
                (None, Err(_)) => {}
                (Some((best, shortest)), Ok(plan)) => {
                    prop_assert!(same_cost(plan.cost, best), "{precompute:?}: {} vs {best}\n{grid}", plan.cost);
                    prop_assert!(same_length(plan.length_m(grid.spec()), shortest), "{precompute:?}: length\n{grid}");
                    let walked = path_cost(&model, &grid, &plan.cells);
                    prop_assert!(walked.is_some_and(|c| same_cost(c, plan.cost)), "{walked:?} {:?}", plan.cells);
                    prop_assert_eq!(plan.cells.first(), Some(&start));
                    prop_assert_eq!(plan.cells.last(), Some(&goal));
                }
                (r, p) => prop_assert!(false, "{precompute:?}: reference {r:?}, JPS {p:?}\n{grid}"),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(4000), failure_persistence: None, ..ProptestConfig::default() })]

    /// From a blocked start (noise can put a robot there) scanning and the table return the same
    /// cells too (4,000 cases: a grid that tells them apart is rare): the table's forced-neighbour
    /// test, which takes the cell behind a node to be free, does not hold beside it.
    #[test]
    fn jps_from_a_blocked_start_plans_the_same_cells_with_its_table((mut grid, start, goal) in random_grid()) {
        grid.set(start, CellState::Occupied);
        let scanned = Jps::with_precompute(Precompute::Never).plan(&grid, start, goal).ok().map(|p| p.cells);
        let tabled = Jps::with_precompute(Precompute::Always).plan(&grid, start, goal).ok().map(|p| p.cells);
        prop_assert_eq!(scanned, tabled, "scanning and the table differ\n{}", grid);
    }
}

/// Two queries of the same planner on `grid` (the second may read a jump table) cost what the
/// reference says.
fn jps_agrees_twice(
    jps: &mut Jps,
    grid: &OccupancyGrid,
    start: Cell,
    goal: Cell,
    reference: Option<f64>,
) -> Result<(), TestCaseError> {
    for _ in 0..2 {
        let got = jps.plan(grid, start, goal).ok().map(|p| p.cost);
        prop_assert_eq!(reference.is_some(), got.is_some(), "{:?} vs {:?}\n{}", reference, got, grid);
        if let (Some(a), Some(b)) = (reference, got) {
            prop_assert!(same_cost(a, b), "{} vs {}\n{}", a, b, grid);
        }
    }
    Ok(())
}

/// Grids whose width or height sits at JPS's 64-cell word boundaries.
fn wide_grid() -> impl Strategy<Value = (OccupancyGrid, Cell, Cell)> {
    (
        prop::sample::select(vec![1u32, 63, 64, 65, 127, 128, 129]),
        prop::sample::select(vec![2u32, 63, 64, 65]),
        0.0f64..0.4,
    )
        .prop_flat_map(|(cols, rows, density)| {
            let n = (cols * rows) as usize;
            (prop::collection::vec(0.0f64..1.0, n), 0..cols, 0..rows, 0..cols, 0..rows).prop_map(
                move |(noise, sc, sr, gc, gr)| {
                    let spec = GridSpec::with_size(cols, rows, 1.0).unwrap();
                    let mut grid = OccupancyGrid::filled(spec, CellState::Free);
                    for (i, v) in noise.into_iter().enumerate() {
                        if v < density {
                            grid.set(spec.cell(i), CellState::Occupied);
                        }
                    }
                    (grid, Cell::new(sc, sr), Cell::new(gc, gr))
                },
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(120), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn jps_is_exact_across_word_boundaries((grid, start, goal) in wide_grid()) {
        let model = gridnav::plan::CostModel::Octile { corner_cutting: false };
        let reference = reference_cost(&grid, model, start, goal);
        // The default planner scans on the first query and reads its table on the second.
        let mut jps = Jps::new();
        jps_agrees_twice(&mut jps, &grid, start, goal, reference)?;
        // The same planner again on a changed grid must not reuse stale bit rows or table: a
        // wall across the middle column, open at one cell, moves the path.
        let mut changed = grid.clone();
        let gap = changed.spec().rows() / 2;
        let wall = changed.spec().cols() / 2;
        for row in (0..changed.spec().rows()).filter(|&r| r != gap) {
            changed.set(Cell::new(wall, row), CellState::Occupied);
        }
        let reference = reference_cost(&changed, model, start, goal);
        jps_agrees_twice(&mut jps, &changed, start, goal, reference)?;
    }
}
