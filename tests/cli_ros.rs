//! ROS maps end to end through the command line: the study's world saved as a map_server map and
//! read back, plans on Nav2's maps checked against an independent Dijkstra, drives on each of
//! them, and the escape of a start parked against a wall.

mod common;

use gridnav::grid::{CellState, DistanceField, Inflation};
use gridnav::plan::CostModel;
use gridnav::world::ros_map::{RosMap, UnknownSpace};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn gridnav(args: &[&str]) -> (i32, Value, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gridnav")).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let json = serde_json::from_slice(&out.stdout).unwrap_or(Value::Null);
    (out.status.code().unwrap_or(-1), json, stderr)
}

/// `cmd --map yaml --start --goal` with a 0.22 m robot radius and octile costs.
fn on_map<'a>(cmd: &'a str, yaml: &'a str, start: &'a str, goal: &'a str) -> Vec<&'a str> {
    vec![cmd, "--map", yaml, "--start", start, "--goal", goal, "--robot-radius", "0.22", "--cost", "octile"]
}

fn tmp() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gridnav-cli-ros-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn shared(name: &str) -> Option<PathBuf> {
    common::shared_bench(&format!("ros/{name}"))
}

#[test]
fn the_study_world_saved_as_a_ros_map_reads_back_as_its_grid() {
    let out = tmp().join("ds1");
    let out_s = out.to_str().unwrap();
    let (code, _, err) = gridnav(&["map", "--cell", "0.1", "--inflate", "0.3", "--save", out_s]);
    assert_eq!(code, 0, "{err}");
    let yaml = out.with_extension("yaml");
    let text = std::fs::read_to_string(&yaml).unwrap();
    assert!(text.contains("image: ds1.pgm") && text.contains("origin: [-2, -6, 0]"), "{text}");
    let (code, back, err) = gridnav(&["map", yaml.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let world = gridnav::world::builtin();
    let grid = world.grid(0.1, Inflation::new(0.3, Default::default()).unwrap()).unwrap();
    assert_eq!((back["width"].as_u64(), back["height"].as_u64()), (Some(70), Some(120)));
    let data: Vec<i64> = back["data"].as_array().unwrap().iter().map(|v| v.as_i64().unwrap()).collect();
    for (i, &v) in data.iter().enumerate() {
        let s = grid.at(i);
        // Trinary keeps what blocks a robot: occupied and inflated cells both read back occupied.
        let want = if s.is_obstacle() { 100 } else { 0 };
        assert_eq!(v, want, "cell {i}");
    }
    // Raw keeps the inflation apart (99), and reads back exactly.
    let (code, _, err) = gridnav(&["map", "--case", "B1", "--save", out_s, "--mode", "raw"]);
    assert_eq!(code, 0, "{err}");
    let (_, raw, _) = gridnav(&["map", yaml.to_str().unwrap(), "--json"]);
    let (_, direct, _) = gridnav(&["map", "--case", "B1", "--json"]);
    assert_eq!(raw["data"], direct["data"]);
    assert_eq!(raw["counts"]["inflated"], 0, "a loaded map's 99 is a value, not a zone");
}

/// Free cells of `grid`, spread over it by a fixed stride.
fn free_cells(grid: &gridnav::grid::OccupancyGrid, n: usize) -> Vec<gridnav::grid::Cell> {
    let free: Vec<_> = grid.iter().filter(|(_, s)| *s == CellState::Free).map(|(c, _)| c).collect();
    (0..n).map(|k| free[(k * 7919 + 13) % free.len()]).collect()
}

#[test]
fn plans_on_nav2_maps_match_an_independent_dijkstra() {
    for name in ["depot.yaml", "tb3_sandbox.yaml", "smoothers_world.yaml", "map_circular.yaml"] {
        let Some(yaml) = shared(name) else { return };
        let map = RosMap::load(&yaml).unwrap();
        let mut grid = map.grid(UnknownSpace::Blocked);
        grid.inflate_cells(&DistanceField::new(&grid), 0.22);
        let spec = *grid.spec();
        let cells = free_cells(&grid, 6);
        for pair in cells.chunks(2) {
            let (s, g) = (spec.cell_to_world(pair[0]), spec.cell_to_world(pair[1]));
            let (start, goal) = (format!("{},{}", s.x, s.y), format!("{},{}", g.x, g.y));
            let want =
                common::reference_cost(&grid, CostModel::Octile { corner_cutting: false }, pair[0], pair[1]);
            for extra in [&[][..], &["--no-jps"][..]] {
                let mut args = on_map("plan", yaml.to_str().unwrap(), &start, &goal);
                args.extend_from_slice(&["--no-corner-cutting", "--json"]);
                args.extend_from_slice(extra);
                let (code, out, err) = gridnav(&args);
                match want {
                    Some(w) => {
                        assert_eq!(code, 0, "{name} {start} -> {goal}: {err}");
                        assert!(
                            common::same_cost(out["cost"].as_f64().unwrap(), w),
                            "{name} {start} -> {goal} {extra:?}: {} vs {w}",
                            out["cost"]
                        );
                        assert_eq!(out["planner"], if extra.is_empty() { "jps" } else { "astar" });
                    }
                    None => assert_eq!(code, 3, "{name} {start} -> {goal}: no path expected"),
                }
            }
        }
    }
}

#[test]
fn every_nav2_map_is_driven_in_both_modes() {
    let maps = [
        "depot.yaml",
        "warehouse.yaml",
        "tb3_sandbox.yaml",
        "map_circular.yaml",
        "smoothers_world.yaml",
        "depot_speed.yaml",
    ];
    for name in maps {
        let Some(yaml) = shared(name) else { return };
        let y = yaml.to_str().unwrap();
        let map = RosMap::load(&yaml).unwrap();
        let mut grid = map.grid(UnknownSpace::Blocked);
        grid.inflate_cells(&DistanceField::new(&grid), 0.22);
        let spec = *grid.spec();
        // The first pair of free cells away from the map's edge (which the study's controller,
        // wobbling, may cross), with a path between them, at least 2 m apart.
        let inside = |c: &gridnav::grid::Cell| {
            c.col >= 10 && c.row >= 10 && c.col + 10 < spec.cols() && c.row + 10 < spec.rows()
        };
        let cells: Vec<_> = free_cells(&grid, 200).into_iter().filter(inside).collect();
        let pair = cells
            .chunks(2)
            .find(|p| {
                spec.cell_to_world(p[0]).distance(spec.cell_to_world(p[1])) > 2.0
                    && gridnav::plan::Planner::plan(
                        &mut gridnav::plan::AStar::new(
                            CostModel::Octile { corner_cutting: false },
                            gridnav::plan::Heuristic::Octile,
                        ),
                        &grid,
                        p[0],
                        p[1],
                    )
                    .is_ok()
            })
            .unwrap_or_else(|| panic!("{name}: no connected pair"));
        let (s, g) = (spec.cell_to_world(pair[0]), spec.cell_to_world(pair[1]));
        let (start, goal) = (format!("{},{}", s.x, s.y), format!("{},{}", g.x, g.y));
        for mode in ["follow", "plan-while-driving"] {
            let mut args = on_map("drive", y, &start, &goal);
            args.extend_from_slice(&[
                "--sense-radius",
                "0.5m",
                "--mode",
                mode,
                "--noise-v",
                "0.02",
                "--noise-w",
                "0.02",
                "--json",
            ]);
            let (code, out, err) = gridnav(&args);
            assert_eq!(code, 0, "{name} {mode} {start} -> {goal}: {err}");
            assert_eq!(out["reached"], true, "{name} {mode}");
            let clearance = out["min_clearance_m"].as_f64().unwrap();
            assert!(
                clearance.is_finite() && clearance > 0.0,
                "{name} {mode}: clearance to the walls, {clearance}"
            );
            assert!(out["max_time_s"].as_f64().unwrap() >= 300.0);
        }
    }
}

#[test]
fn a_start_against_a_wall_drives_out_of_the_zone_first() {
    let Some(yaml) = shared("depot.yaml") else { return };
    let y = yaml.to_str().unwrap();
    let base = [
        "--map",
        y,
        "--start",
        "0.17,2.02",
        "--goal",
        "3,2",
        "--robot-radius",
        "0.22",
        "--cost",
        "octile",
        "--json",
    ];
    let (code, plan, err) = gridnav(&[&["plan"][..], &base[..]].concat());
    assert_eq!(code, 0, "{err}");
    let escape = plan["escape"]["cells"].as_array().unwrap();
    assert!(escape.len() >= 2);
    assert_eq!(plan["cells"][0], escape[0]);
    assert_eq!(plan["start_cell"], escape[0]);
    assert_eq!(
        plan["cells"][escape.len() - 1],
        escape[escape.len() - 1],
        "the plan goes on where the escape ends"
    );
    for mode in ["follow", "plan-while-driving"] {
        let (code, drive, err) = gridnav(&[&["drive", "--mode", mode][..], &base[..]].concat());
        assert_eq!(code, 0, "{mode}: {err}");
        assert_eq!(drive["reached"], true, "{mode}");
        assert_eq!(drive["planned"][0], escape[0], "{mode}");
    }
    let (code, _, err) = gridnav(&[&["plan", "--no-escape"][..], &base[..]].concat());
    assert_eq!(code, 2);
    assert!(err.contains("the way out to the nearest free cell"), "{err}");
}

#[test]
fn a_reader_recomputes_a_costmap_plan_from_the_costmap_json() {
    let Some(yaml) = shared("depot.yaml") else { return };
    let y = yaml.to_str().unwrap();
    let layer = ["--robot-radius", "0.22", "--inflation-radius", "0.55", "--cost-scaling-factor", "3"];
    let (code, map, err) = gridnav(&[&["map", y, "--costmap", "--json"][..], &layer[..]].concat());
    assert_eq!(code, 0, "{err}");
    let width = map["width"].as_u64().unwrap() as usize;
    let r = map["resolution"].as_f64().unwrap();
    let costs: Vec<u64> = map["costs"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    let plan_args = [
        "plan",
        "--map",
        y,
        "--start",
        "0.62,7",
        "--goal",
        "28,3",
        "--cost",
        "costmap",
        "--cost-penalty",
        "2",
        "--json",
    ];
    let (code, plan, err) = gridnav(&[&plan_args[..], &layer[..]].concat());
    assert_eq!(code, 0, "{err}");
    assert_eq!(plan["planner"], "astar", "JPS does not apply to graded costs");
    let cells: Vec<(i64, i64)> = plan["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c[0].as_i64().unwrap(), c[1].as_i64().unwrap()))
        .collect();
    let mut total = 0.0;
    let mut graded = 0;
    for w in cells.windows(2) {
        let ((c0, r0), (c1, r1)) = (w[0], w[1]);
        let length = if c0 != c1 && r0 != r1 { r * std::f64::consts::SQRT_2 } else { r };
        let cost = costs[r1 as usize * width + c1 as usize];
        assert!(cost < 253, "the path enters a cell of cost {cost}");
        graded += (cost > 0) as usize;
        total += length * (1.0 + 2.0 * cost as f64 / 252.0);
    }
    let said = plan["cost"].as_f64().unwrap();
    assert!((total - said).abs() < 1e-6 * said, "recomputed {total}, the plan says {said}");
    assert!(graded > 0, "the path crosses some graded cells");
}
