//! `gridnav plan` end to end on worlds it has never seen: random UTIAS-format landmark files,
//! both inflation shapes, every cost model, 0.1 m and 1 m cells. The expected cost comes from an
//! independent rasterisation and an independent Dijkstra.

mod common;

use common::{reference_cost, same_cost};
use gridnav::grid::{Cell, CellState, GridSpec, OccupancyGrid};
use gridnav::plan::{CostModel, Obstacles};
use std::path::PathBuf;
use std::process::Command;

/// A tiny deterministic generator, so the worlds differ from each other but not between runs.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// SPEC's rule restated: a cell is an obstacle if its open interior meets the open inflated shape.
fn rasterise(spec: GridSpec, landmarks: &[(f64, f64)], rho: f64, disc: bool) -> OccupancyGrid {
    let mut g = OccupancyGrid::filled(spec, CellState::Free);
    let b = spec.bounds();
    let r = spec.cell_m();
    for i in 0..spec.len() {
        let c = spec.cell(i);
        let (x0, y0) = (b.xmin + c.col as f64 * r, b.ymin + c.row as f64 * r);
        let (x1, y1) = (x0 + r, y0 + r);
        for &(lx, ly) in landmarks {
            let contains = lx >= x0 && lx < x1 && ly >= y0 && ly < y1;
            let meets = rho > 0.0
                && if disc {
                    let dx = (x0 - lx).max(0.0).max(lx - x1);
                    let dy = (y0 - ly).max(0.0).max(ly - y1);
                    dx * dx + dy * dy < rho * rho
                } else {
                    x0 < lx + rho && x1 > lx - rho && y0 < ly + rho && y1 > ly - rho
                };
            if contains || meets {
                g.set(c, CellState::Occupied);
            }
        }
    }
    g
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gridnav-cli-worlds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn plan_matches_an_independent_implementation_on_random_worlds() {
    let mut rng = Lcg(7);
    let models: [(&[&str], CostModel); 4] = [
        (&["--cost", "unit"], CostModel::Unit { obstacles: Obstacles::Costly }),
        (&["--cost", "unit", "--obstacles", "blocked"], CostModel::Unit { obstacles: Obstacles::Blocked }),
        (&["--cost", "octile"], CostModel::Octile { corner_cutting: true }),
        (&["--cost", "octile", "--no-corner-cutting"], CostModel::Octile { corner_cutting: false }),
    ];
    let mut checked = 0;
    let mut found = 0;
    for world in 0..24 {
        let (w, h) = (4.0 + (rng.next() * 5.0).floor(), 4.0 + (rng.next() * 5.0).floor());
        let n = 3 + (rng.next() * 10.0) as usize;
        let landmarks: Vec<(f64, f64)> = (0..n)
            .map(|_| ((rng.next() * w * 1e8).round() / 1e8, (rng.next() * h * 1e8).round() / 1e8))
            .collect();
        let mut text = String::from("# random landmarks\n# Subject x y x_std y_std\n");
        for (k, (x, y)) in landmarks.iter().enumerate() {
            text.push_str(&format!("{}\t{x:.8}\t{y:.8}\t0.0001\t0.0001\n", k + 1));
        }
        let file = tmp(&format!("world{world}.dat"));
        std::fs::write(&file, text).unwrap();
        let fine = world % 2 == 0;
        let cell = if fine { 0.1 } else { 1.0 };
        let rho = if fine { [0.0, 0.15, 0.3][world % 3] } else { [0.0, 0.4][world % 2] };
        let disc = world % 4 < 2;
        let spec = GridSpec::new(gridnav::grid::Bounds::new(0.0, w, 0.0, h).unwrap(), cell).unwrap();
        let truth = rasterise(spec, &landmarks, rho, disc);
        let free: Vec<Cell> = truth.iter().filter(|(_, s)| !s.is_obstacle()).map(|(c, _)| c).collect();
        if free.len() < 2 {
            continue;
        }
        let pick = |rng: &mut Lcg| free[(rng.next() * free.len() as f64) as usize];
        let (s, g) = (pick(&mut rng), pick(&mut rng));
        let (sp, gp) = (spec.cell_to_world(s), spec.cell_to_world(g));
        for (flags, model) in &models {
            let out = Command::new(env!("CARGO_BIN_EXE_gridnav"))
                .args(["plan", "--json", "--landmarks"])
                .arg(&file)
                .arg(format!("--bounds=0,{w},0,{h}"))
                .arg(format!("--start={},{}", sp.x, sp.y))
                .arg(format!("--goal={},{}", gp.x, gp.y))
                .args(["--cell", &cell.to_string(), "--inflate", &rho.to_string()])
                .args(["--shape", if disc { "disc" } else { "square" }])
                .args(*flags)
                .output()
                .unwrap();
            let json: serde_json::Value = serde_json::from_slice(&out.stdout)
                .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
            let expected = reference_cost(&truth, *model, s, g);
            match expected {
                Some(best) => {
                    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
                    let cost = json["cost"].as_f64().unwrap();
                    assert!(same_cost(cost, best), "world {world} {model:?}: {cost} vs {best}\n{truth}");
                    found += 1;
                }
                None => {
                    assert_eq!(out.status.code(), Some(3), "world {world} {model:?}");
                    assert_eq!(json["found"], false);
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 80 && found >= 60, "checked {checked}, found {found}");
}

#[test]
fn online_json_has_one_entry_per_planning_step() {
    let out = Command::new(env!("CARGO_BIN_EXE_gridnav"))
        .args(["plan", "--case", "B2", "--online", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let steps = v["steps"].as_array().unwrap();
    let cells = v["cells"].as_array().unwrap();
    assert_eq!(steps.len() + 1, cells.len());
    assert_eq!(v["replans"].as_u64().unwrap() as usize, steps.len());
    let total: u64 = steps.iter().map(|s| s["expanded"].as_u64().unwrap()).sum();
    assert_eq!(v["expanded"].as_u64(), Some(total));
    assert_eq!(v["entered_occupied"], 0);
    assert!(v["discovered"].as_u64().unwrap() > 0);
    assert_eq!(cells.last(), Some(&v["goal_cell"]));
}

#[test]
fn negative_coordinates_are_accepted_in_both_spellings() {
    for args in [["--start=-0.5,5.5", "--goal=1.5,-3.5"], ["--start", "-0.5,5.5"]] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_gridnav"));
        cmd.arg("plan").args(args);
        if args[0] == "--start" {
            cmd.args(["--goal", "1.5,-3.5"]);
        }
        let out = cmd.arg("--json").output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["start_cell"], serde_json::json!([1, 11]));
    }
}

#[test]
fn no_path_exits_3_and_bad_input_exits_2() {
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_gridnav")).args(args).output().unwrap();
    // The goal cell (2, 6) holds landmark 14 on the 1 m grid: blocked, no path.
    let out = run(&[
        "plan",
        "--case",
        "A1",
        "--goal",
        "0.5,0.5",
        "--obstacles",
        "blocked",
        "--allow-occupied",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(3));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["found"], false);
    // By default an occupied goal is refused as bad input.
    assert_eq!(run(&["plan", "--case", "A1", "--goal", "0.5,0.5"]).status.code(), Some(2));
    assert_eq!(run(&["plan", "--case", "A1", "--goal", "9,9"]).status.code(), Some(2));
    assert_eq!(run(&["plan", "--case", "A1", "--cell", "0.3"]).status.code(), Some(2));
    assert_eq!(run(&["plan", "--case", "Z9"]).status.code(), Some(2));
    let out = run(&["plan", "--case", "A1", "--landmarks", "/nonexistent/lm.dat"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/lm.dat"));
}
