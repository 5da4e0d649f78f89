//! A Moving AI map and its scenarios from ../shared: A* and JPS give every published optimal
//! length. The full benchmark (`gridnav bench movingai`) is not part of the test suite.

use gridnav::bench::movingai::{TOLERANCE, peer_astar};
use gridnav::plan::{AStar, CostModel, Heuristic, Jps, Planner};
use std::path::Path;

#[test]
fn arena_scenarios_match_their_published_lengths() {
    let scen = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/bench/movingai/arena.map.scen");
    if !scen.exists() {
        eprintln!(
            "skipped: {} is absent (the Moving AI files live in ../shared, not in the repo)",
            scen.display()
        );
        return;
    }
    let (grid, queries) = gridnav::world::movingai::load_scen(&scen).unwrap();
    assert!(queries.len() > 100);
    let mut astar = AStar::new(CostModel::Octile { corner_cutting: false }, Heuristic::Octile);
    let mut jps = Jps::new();
    for q in &queries {
        let close = |c: f64| (c - q.optimal).abs() <= TOLERANCE * q.optimal.max(1.0);
        let a = astar.plan(&grid, q.start, q.goal).unwrap();
        let j = jps.plan(&grid, q.start, q.goal).unwrap();
        assert!(close(a.cost), "line {}: A* {} vs {}", q.line, a.cost, q.optimal);
        assert!(close(j.cost), "line {}: JPS {} vs {}", q.line, j.cost, q.optimal);
        assert_eq!(j.cells.first(), Some(&q.start));
        assert_eq!(j.cells.last(), Some(&q.goal));
    }
    // The peer agrees too, on a few.
    for q in queries.iter().step_by(20) {
        let p = peer_astar(&grid, q.start, q.goal).unwrap();
        assert!((p - q.optimal).abs() <= TOLERANCE * q.optimal.max(1.0));
    }
}
