//! D* Lite over many small random worlds, every plan checked against the reference Dijkstra on
//! the map known then. Sensing lowers costs as well as raising them (a prior above the truth),
//! and the start hops across the map between plans (a robot relocalised, or pushed far by
//! noise) or walks the plan, pushed aside now and then, over several goals on one planner.
//!
//! `GRIDNAV_SOAK_WORLDS` sets how many worlds of each kind (default 1,500: a few seconds in a
//! debug build; a million: three minutes in a release build on two cores). A search like the
//! hopping one, over a million worlds, found a bug the property tests had missed: 20 worlds
//! planned dearer than the reference, all under the costmap model, until a requeue compared the
//! queued rank instead of `k1` alone. Without that fix the hopping test fails at seed 62,008.

mod common;

use common::{MODELS, reference_plan, same_cost, same_length, ties_by_length};
use gridnav::grid::{Cell, CellState, GridSpec, OccupancyGrid};
use gridnav::plan::Heuristic;
use gridnav::plan::online::{DStarLite, OnlinePlanner, OnlineSession};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn worlds() -> u64 {
    std::env::var("GRIDNAV_SOAK_WORLDS").ok().and_then(|v| v.parse().ok()).unwrap_or(1_500)
}

/// A world of 3-13 cells a side: obstacles, graded cells, a goal, a prior cost for the unsensed
/// cells, a sensing radius and a cost model.
struct World {
    truth: OccupancyGrid,
    goal: Cell,
    prior: u8,
    radius: u32,
    model: gridnav::plan::CostModel,
}

fn world(rng: &mut ChaCha8Rng) -> World {
    let (cols, rows) = (rng.random_range(3..14u32), rng.random_range(3..14u32));
    let spec = GridSpec::with_size(cols, rows, 0.5).unwrap();
    let mut truth = OccupancyGrid::filled(spec, CellState::Free);
    let density = rng.random_range(0.0..0.4);
    for i in 0..spec.len() {
        let v: f64 = rng.random();
        if v < density {
            truth.set(spec.cell(i), CellState::Occupied);
        } else if v < density + 0.4 {
            truth.set_cost(spec.cell(i), rng.random_range(1..=252u8));
        }
    }
    let goal = random_cell(rng, &spec);
    truth.set(goal, CellState::Free);
    let prior = [0, 60, 120, 200, 252][rng.random_range(0..5)];
    let radius = rng.random_range(1..4);
    let model = MODELS[rng.random_range(0..MODELS.len())];
    World { truth, goal, prior, radius, model }
}

fn random_cell(rng: &mut ChaCha8Rng, spec: &GridSpec) -> Cell {
    Cell::new(rng.random_range(0..spec.cols()), rng.random_range(0..spec.rows()))
}

/// The plan's cost, its length among the least-cost plans, and its cells' walk against the
/// reference on the map the session knows now.
fn check<P: OnlinePlanner>(
    session: &mut OnlineSession<'_, P>,
    at: Cell,
    goal: Cell,
    w: &World,
    seed: u64,
) -> Option<Vec<Cell>> {
    let plan = session.plan_from(at);
    let want = reference_plan(session.known(), w.model, at, goal);
    let spec = w.truth.spec();
    match (&plan, want) {
        (Ok(p), Some((c, length))) => {
            let walked = gridnav::plan::path_cost(&w.model, session.known(), &p.cells);
            assert!(
                same_cost(p.cost, c)
                    && (!ties_by_length(w.model) || same_length(p.length_m(spec), length))
                    && walked.is_some_and(|x| same_cost(x, c)),
                "seed {seed}, {:?}, {}x{}, prior {}, radius {}, from {at:?} to {goal:?}: cost {} length {} (walked {walked:?}) against the reference's {c} and {length}",
                w.model,
                spec.cols(),
                spec.rows(),
                w.prior,
                w.radius,
                p.cost,
                p.length_m(spec)
            )
        }
        (Err(_), None) => {}
        _ => panic!("seed {seed}, {:?}, from {at:?} to {goal:?}: {:?} against {want:?}", w.model, plan),
    }
    plan.ok().map(|p| p.cells)
}

#[test]
fn dstar_lite_agrees_with_the_reference_from_starts_hopping_across_the_map() {
    for seed in 0..worlds() {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let w = world(&mut rng);
        let spec = *w.truth.spec();
        let planner = DStarLite::new(w.model, Heuristic::tightest(&w.model), spec, w.goal);
        let mut session = OnlineSession::with_prior(&w.truth, planner, w.radius, w.prior);
        for _ in 0..rng.random_range(1..30) {
            let at = random_cell(&mut rng, &spec);
            session.sense(at);
            check(&mut session, at, w.goal, &w, seed);
        }
    }
}

#[test]
fn dstar_lite_agrees_with_the_reference_walking_its_plans_to_goal_after_goal() {
    for seed in 0..worlds() {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        let w = world(&mut rng);
        let spec = *w.truth.spec();
        let mut planner = DStarLite::new(w.model, Heuristic::tightest(&w.model), spec, w.goal);
        let mut goal = w.goal;
        for query in 0..rng.random_range(1..4) {
            if query > 0 {
                goal = random_cell(&mut rng, &spec);
                planner.retarget(goal);
            }
            let mut session = OnlineSession::with_prior(&w.truth, &mut planner, w.radius, w.prior);
            let mut at = random_cell(&mut rng, &spec);
            for _ in 0..4 * spec.len() {
                session.sense(at);
                let Some(cells) = check(&mut session, at, goal, &w, seed) else { break };
                if at == goal {
                    break;
                }
                at = cells[1];
                if rng.random_bool(0.1) {
                    // Pushed to a neighbour, an obstacle's cell perhaps.
                    let (dc, dr) = (rng.random_range(-1..=1), rng.random_range(-1..=1));
                    at = spec.offset(at, dc, dr).unwrap_or(at);
                }
            }
        }
    }
}
