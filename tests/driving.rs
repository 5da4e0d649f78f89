//! Driving: limits hold in every command, runs are reproducible by seed, every study case
//! reaches its goal without noise, and planning while driving recovers from being pushed off
//! its plan.

use gridnav::control::{AnyController, Limits, PurePursuit, StudyController};
use gridnav::plan::online::Replanner;
use gridnav::plan::{AStar, CostModel, Heuristic};
use gridnav::sim::{DriveConfig, DriveMode, DriveRun, NoiseLevels, drive, obeys_limits};
use gridnav::world::{Case, World};
use proptest::prelude::*;
use std::process::Command;

fn run_case(world: &World, case: &Case, config: &DriveConfig) -> DriveRun {
    let problem = case.problem(world).unwrap();
    let planner = Replanner::new(AStar::new(CostModel::default(), Heuristic::Chebyshev), problem.goal);
    drive(world, &problem, case.start, planner, StudyController::default(), config)
}

#[test]
fn every_study_case_reaches_its_goal_without_noise_in_both_modes() {
    let world = gridnav::world::builtin();
    for mode in [DriveMode::Follow, DriveMode::PlanWhileDriving] {
        for case in &world.cases {
            let run = run_case(&world, case, &DriveConfig { mode, ..DriveConfig::default() });
            assert!(run.reached(), "{} {mode:?}: {:?}", case.name, run.failure);
            let goal = case.problem(&world).unwrap().goal;
            assert_eq!(run.cells.last(), Some(&goal));
            assert!(obeys_limits(&run.trajectory, &Limits::default(), 0.1));
        }
    }
}

#[test]
fn pursuit_reaches_every_study_case_without_noise_in_both_modes_without_chatter() {
    let world = gridnav::world::builtin();
    for mode in [DriveMode::Follow, DriveMode::PlanWhileDriving] {
        for case in &world.cases {
            let problem = case.problem(&world).unwrap();
            let planner =
                Replanner::new(AStar::new(CostModel::default(), Heuristic::Chebyshev), problem.goal);
            let config = DriveConfig { mode, ..DriveConfig::default() };
            let run = drive(&world, &problem, case.start, planner, PurePursuit::default(), &config);
            assert!(run.reached(), "{} {mode:?}: {:?}", case.name, run.failure);
            assert!(obeys_limits(&run.trajectory, &Limits::default(), 0.1));
            // Turning one way then the other is fine; a command that flips every step is not.
            let signs: Vec<f64> = run
                .trajectory
                .iter()
                .map(|r| r.command.omega)
                .filter(|w| w.abs() > 1e-9)
                .map(f64::signum)
                .collect();
            // The longest run of steps each flipping the sign of the one before (chatter). The
            // count of flips alone grows with the turns of the path: B2 planning while driving,
            // round the top of both zones, turns one way then the other 40 times in 327 steps,
            // never more than 3 steps in a row.
            let longest = signs
                .windows(2)
                .scan(0usize, |run, w| {
                    *run = if w[0] != w[1] { *run + 1 } else { 0 };
                    Some(*run)
                })
                .max()
                .unwrap_or(0);
            assert!(longest <= 5, "{} {mode:?}: omega flips sign {longest} steps in a row", case.name);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    /// Long, very noisy drives with random limits never give a command beyond them.
    #[test]
    fn no_command_ever_breaks_the_acceleration_limits(
        seed in 0u64..1_000_000,
        case_index in 0usize..6,
        dv_max in 0.05f64..1.0,
        dw_max in 0.5f64..8.0,
        noise in 0.0f64..0.5,
        follow in prop::bool::ANY,
        pursuit in prop::bool::ANY,
    ) {
        let world = gridnav::world::builtin();
        let case = &world.cases[case_index];
        let problem = case.problem(&world).unwrap();
        let limits = Limits { dv_max, domega_max: dw_max, ..Limits::default() };
        let controller = if pursuit {
            AnyController::Pursuit(PurePursuit { limits, ..PurePursuit::default() })
        } else {
            AnyController::Study(StudyController { limits, ..StudyController::default() })
        };
        let mode = if follow { DriveMode::Follow } else { DriveMode::PlanWhileDriving };
        let config = DriveConfig { mode, noise: NoiseLevels::speeds(noise, noise), seed, max_time_s: Some(120.0), ..DriveConfig::default() };
        let planner = Replanner::new(AStar::new(CostModel::default(), Heuristic::Chebyshev), problem.goal);
        let run = drive(&world, &problem, case.start, planner, controller, &config);
        prop_assert!(obeys_limits(&run.trajectory, &limits, config.dt));
        for row in &run.trajectory {
            prop_assert!(row.command.v.abs() <= limits.v_max + 1e-12 && row.command.omega.abs() <= limits.omega_max + 1e-12);
        }
    }
}

#[test]
fn plan_while_driving_recovers_when_pushed_off_its_plan() {
    // Start facing away from the plan: the robot rolls backwards out of it while it turns.
    let world = gridnav::world::builtin();
    let case = world.case("B3").unwrap();
    let problem = case.problem(&world).unwrap();
    let config = DriveConfig { theta0: Some(-2.4), ..DriveConfig::default() };
    let run = run_case(&world, case, &config);
    assert!(run.reached(), "{:?}", run.failure);
    let off_plan = run.cells.iter().filter(|c| !run.planned.contains(c)).count();
    assert!(off_plan >= 2, "the test needs the robot off its first plan: {off_plan} cells");
    assert_eq!(run.cells.last(), Some(&problem.goal));
    // With noise as well, over a handful of seeds.
    for seed in 0..5 {
        let noisy = DriveConfig { noise: NoiseLevels::speeds(0.2, 0.2), seed, ..config };
        let r = run_case(&world, case, &noisy);
        assert!(r.reached(), "seed {seed}: {:?}", r.failure);
    }
}

fn drive_json(args: &[&str]) -> Vec<u8> {
    let out =
        Command::new(env!("CARGO_BIN_EXE_gridnav")).arg("drive").args(args).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    out.stdout
}

#[test]
fn the_same_seed_gives_the_same_bytes_and_another_seed_another_run() {
    let a = drive_json(&["--case", "B1", "--noise-v", "0.2", "--noise-w", "0.2", "--seed", "7"]);
    let b = drive_json(&["--case", "B1", "--noise-v", "0.2", "--noise-w", "0.2", "--seed", "7"]);
    let c = drive_json(&["--case", "B1", "--noise-v", "0.2", "--noise-w", "0.2", "--seed", "8"]);
    assert_eq!(a, b);
    assert_ne!(a, c);
    let v: serde_json::Value = serde_json::from_slice(&a).unwrap();
    for key in [
        "reached",
        "time_s",
        "steps",
        "distance_m",
        "replans",
        "expanded",
        "min_clearance_m",
        "time_in_occupied_s",
        "time_in_landmark_cells_s",
        "cells",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let rows = v["trajectory"].as_array().unwrap();
    assert_eq!(rows.len() as u64, v["steps"].as_u64().unwrap());
    assert_eq!(rows[0].as_array().unwrap().len(), 6, "[t, x, y, theta, v, w]");
}

#[test]
fn a_batch_is_the_same_whatever_the_thread_count() {
    let run = |threads: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_gridnav"))
            .args(["drive", "--case", "A2", "--noise-v", "0.2", "--noise-w", "0.2", "--runs", "12", "--json"])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(out.status.success());
        out.stdout
    };
    assert_eq!(run("1"), run("2"));
}

#[test]
fn a_drive_that_runs_out_of_time_says_so_and_keeps_its_trajectory() {
    let out = Command::new(env!("CARGO_BIN_EXE_gridnav"))
        .args(["drive", "--case", "A3", "--max-time", "3", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["reached"], false);
    assert_eq!(v["trajectory"].as_array().unwrap().len(), 30);
}

#[test]
fn dstar_lite_agrees_with_astar_while_noise_pushes_the_robot_around() {
    use gridnav::plan::online::OnlinePlannerKind;
    use gridnav::sim::DriveFailure;
    let world = gridnav::world::builtin();
    let mut plans = 0;
    for case in &world.cases {
        let problem = case.problem(&world).unwrap();
        for (seed, model) in (0..8)
            .zip([CostModel::default(), CostModel::Octile { corner_cutting: false }].into_iter().cycle())
        {
            let noise = NoiseLevels { v: 0.3, omega: 0.3, position: 0.01, heading: 0.05 };
            let config = DriveConfig { noise, seed, max_time_s: Some(200.0), ..DriveConfig::default() };
            let planner = OnlinePlannerKind::DStarLite.build(
                model,
                Heuristic::Study,
                *problem.grid.spec(),
                problem.goal,
                true,
            );
            let run = drive(&world, &problem, case.start, planner, StudyController::default(), &config);
            // A blocking model may leave a robot pushed deep into inflation with no way out:
            // that is a true "no path" (A* agrees, or `Verified` would say otherwise).
            if let Some(DriveFailure::NoPath {
                reason: reason @ gridnav::error::PlanError::Disagreement { .. },
                ..
            }) = &run.failure
            {
                panic!("{} {model:?} seed {seed}: {reason}", case.name);
            }
            plans += run.replans;
        }
    }
    assert!(plans > 1000, "only {plans} plans were checked");
}

/// Drives begun from a batch's start ([`BatchStart`]) are the runs each makes alone, recorded
/// plans included: both planners and both modes, with speed and pose noise, on pooled planners
/// that drove other cases before. A drive that does not fit the start made (another sensing
/// radius) plans its own.
#[test]
fn drives_begun_from_a_batch_start_are_the_runs_made_alone() {
    use gridnav::plan::online::{OnlinePlannerKind, PlannerPool};
    use gridnav::sim::BatchStart;
    let world = gridnav::world::builtin();
    let mut pool = PlannerPool::default();
    let model = CostModel::default();
    for kind in [OnlinePlannerKind::DStarLite, OnlinePlannerKind::Replan] {
        for mode in [DriveMode::PlanWhileDriving, DriveMode::Follow] {
            for case in world.cases.iter().take(3) {
                let problem = case.problem(&world).unwrap();
                let (spec, goal) = (*problem.grid.spec(), problem.goal);
                let begun = BatchStart::new();
                for (seed, sense_radius) in [(0, 1), (1, 1), (2, 1), (3, 2)] {
                    let noise = NoiseLevels { v: 0.2, omega: 0.2, position: 0.01, heading: 0.02 };
                    let config = DriveConfig {
                        mode,
                        noise,
                        seed,
                        sense_radius,
                        record: true,
                        ..DriveConfig::default()
                    };
                    let fresh = kind.build(model, Heuristic::Study, spec, goal, false);
                    let alone =
                        drive(&world, &problem, case.start, fresh, StudyController::default(), &config);
                    let pooled = pool.planner(kind, model, Heuristic::Study, spec, goal, false);
                    let run = begun.drive(
                        &world,
                        &problem,
                        case.start,
                        pooled,
                        StudyController::default(),
                        &config,
                    );
                    assert!(begun.is_made());
                    assert!(alone.replans > 0 && !alone.log.is_empty());
                    assert!(
                        run.known == alone.known,
                        "{kind:?} {mode:?} {} seed {seed} radius {sense_radius}",
                        case.name
                    );
                    assert_eq!(
                        without_identity(format!("{run:?}")),
                        without_identity(format!("{alone:?}")),
                        "{kind:?} {mode:?} {} seed {seed} radius {sense_radius}",
                        case.name
                    );
                }
            }
        }
    }
}

/// A drive's record without its known map's identity and revision (a copy of a map is a new
/// map), which is all of it that two equal runs may differ in.
fn without_identity(record: String) -> String {
    let at = record.find(", id: ").expect("the known map's identity");
    let end = at + record[at..].find(" }").expect("its end");
    format!("{}{}", &record[..at], &record[end..])
}
