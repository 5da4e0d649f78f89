//! Terrain: graded ground slows the robot by the speed law, and what the planner knows of it
//! decides whether the robot goes round.

use gridnav::control::StudyController;
use gridnav::grid::{Bounds, cost};
use gridnav::plan::online::OnlinePlannerKind;
use gridnav::plan::{CostModel, Heuristic};
use gridnav::report::StudySettings;
use gridnav::report::terrain::terrain_world;
use gridnav::sim::{DriveConfig, DriveMode, NoiseLevels, TerrainKnowledge, drive, terrain_speed_factor};
use gridnav::world::{Case, Region, Terrain, World};

fn drive_case(
    world: &World,
    case: &Case,
    model: CostModel,
    knowledge: TerrainKnowledge,
) -> gridnav::sim::DriveRun {
    let problem = case.problem(world).unwrap();
    let planner = OnlinePlannerKind::DStarLite.build(
        model,
        Heuristic::tightest(&model),
        *problem.grid.spec(),
        problem.goal,
        false,
    );
    let config = DriveConfig {
        mode: DriveMode::PlanWhileDriving,
        terrain: knowledge,
        noise: NoiseLevels::speeds(0.0, 0.0),
        max_time_s: Some(600.0),
        ..DriveConfig::default()
    };
    drive(world, &problem, case.start, planner, StudyController::default(), &config)
}

#[test]
fn ground_of_cost_c_moves_the_robot_at_1_minus_c_over_254() {
    assert_eq!(terrain_speed_factor(0), 1.0);
    assert!((terrain_speed_factor(127) - 0.5).abs() < 1e-12);
    // An empty world, then the same covered with ground of cost 127: the drive takes about twice
    // as long (the controller's speed depends on the distance left, so not exactly).
    let bounds = Bounds::new(0.0, 6.0, 0.0, 2.0).unwrap();
    let mut world = World {
        name: "strip".into(),
        source: "test".into(),
        bounds,
        landmarks: Vec::new(),
        terrain: Vec::new(),
        cases: Vec::new(),
        sensor: None,
    };
    let case = Case {
        name: "S".into(),
        start: gridnav::geometry::Point::new(0.5, 1.0),
        goal: gridnav::geometry::Point::new(5.5, 1.0),
        cell_m: 0.5,
        inflation_m: 0.0,
        shape: Default::default(),
    };
    let octile = CostModel::Octile { corner_cutting: true };
    let free = drive_case(&world, &case, octile, TerrainKnowledge::Sensed);
    world.terrain.push(Terrain { class: "terrain".into(), cost: 127, region: Region::Rect(bounds) });
    let slow = drive_case(&world, &case, octile, TerrainKnowledge::Sensed);
    assert!(free.reached() && slow.reached());
    let ratio = slow.time_s() / free.time_s();
    assert!((1.6..=2.4).contains(&ratio), "{} s against {} s", slow.time_s(), free.time_s());
    assert!(slow.time_on_terrain_s > 0.9 * slow.time_s(), "{}", slow.time_on_terrain_s);
    assert_eq!(free.time_on_terrain_s, 0.0);
}

#[test]
fn knowing_the_mud_goes_round_it_and_never_learning_it_goes_through() {
    let base = gridnav::world::builtin();
    let s = StudySettings::default();
    let (world, case) = terrain_world(&base, &s).unwrap();
    let model = CostModel::Costmap { corner_cutting: true, penalty: 2.0 };
    let known = drive_case(&world, &case, model, TerrainKnowledge::Known);
    let blind = drive_case(&world, &case, model, TerrainKnowledge::Blind);
    let driven = drive_case(&world, &case, model, TerrainKnowledge::Driven);
    assert!(known.reached() && blind.reached() && driven.reached());
    assert_eq!(known.time_on_terrain_s, 0.0, "the known mud is gone round");
    assert!(blind.time_on_terrain_s > 10.0, "{}", blind.time_on_terrain_s);
    assert!(known.time_s() < blind.time_s(), "{} against {}", known.time_s(), blind.time_s());
    // Learning by driving: the map it knows at the end has mud exactly where it drove.
    let problem = case.problem(&world).unwrap();
    let terrain = problem.terrain.as_ref().unwrap();
    let spec = *problem.grid.spec();
    for i in 0..spec.len() {
        let c = spec.cell(i);
        if terrain.costs[i] > 0 && driven.known.cost(c) > 0 && driven.known.cost(c) < cost::INSCRIBED {
            assert!(driven.cells.contains(&c), "{c:?} learned without being driven over");
        }
    }
    assert!(driven.cells.iter().any(|&c| driven.known.cost(c) == 180), "it drove over mud and knows it");
    // Blind to it, the known map holds no mud at all.
    assert!((0..spec.len()).all(|i| blind.known.cost_at(i) != 180));
}
