//! `gridnav eval`: the same experiment gives the same bytes whether it runs whole, stops and
//! resumes (cut mid-row, or killed), runs on one thread, or runs in shards that are merged; a
//! run's `replay` command reproduces it; bad experiments are refused and change nothing.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn gridnav() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gridnav"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gridnav-eval-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

const AXES: [&str; 8] =
    ["--case", "A1,B2", "--mode", "follow,plan-while-driving", "--noise", "0,0.2", "--seeds", "15"];

fn run(out: &Path, extra: &[&str]) -> std::process::Output {
    let o =
        gridnav().arg("eval").args(AXES).arg("--out").arg(out).args(extra).arg("--quiet").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// The command was refused as the user's mistake (exit 2), saying `why`.
fn assert_refused(o: &std::process::Output, why: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(why), "{err}");
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    common::snapshot(dir)
}

#[test]
fn whole_resumed_one_thread_and_sharded_runs_write_the_same_bytes() {
    let whole = tmp("whole");
    run(&whole, &[]);
    let reference = files(&whole);
    let names: Vec<&str> = reference.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "experiment.json",
            "runs.csv",
            "success.png",
            "success.svg",
            "summary.csv",
            "summary.json",
            "time.png",
            "time.svg"
        ]
    );
    let runs = String::from_utf8(reference[1].1.clone()).unwrap();
    assert_eq!(runs.lines().count(), 1 + 2 * 2 * 2 * 15);

    // Stopped mid-row: the rows before the cut stay, the cut one is run again.
    let resumed = tmp("resumed");
    std::fs::create_dir_all(&resumed).unwrap();
    std::fs::copy(whole.join("experiment.json"), resumed.join("experiment.json")).unwrap();
    let bytes = &reference.iter().find(|(n, _)| n == "runs.csv").unwrap().1;
    std::fs::write(resumed.join("runs.csv"), &bytes[..bytes.len() / 2 + 17]).unwrap();
    let refused =
        gridnav().arg("eval").args(AXES).arg("--out").arg(&resumed).arg("--quiet").output().unwrap();
    assert_eq!(refused.status.code(), Some(2), "an earlier run's folder needs --resume");
    run(&resumed, &["--resume"]);
    assert_eq!(files(&resumed), reference);

    let one_thread = tmp("one-thread");
    let o = gridnav()
        .env("RAYON_NUM_THREADS", "1")
        .arg("eval")
        .args(AXES)
        .arg("--out")
        .arg(&one_thread)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(files(&one_thread), reference);

    let shards: Vec<PathBuf> = (1..=3).map(|k| tmp(&format!("shard{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        run(dir, &["--shard", &format!("{}/3", k + 1)]);
    }
    let merged = tmp("merged");
    // Two of three shards are refused, and nothing is written.
    let o = gridnav().args(["eval", "merge"]).args(&shards[..2]).arg("--out").arg(&merged).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!merged.exists());
    // A shard of another experiment is refused too.
    let other = tmp("other");
    let o = gridnav()
        .arg("eval")
        .args(["--case", "A1", "--seeds", "3", "--shard", "3/3", "--quiet", "--out"])
        .arg(&other)
        .output()
        .unwrap();
    assert!(o.status.success());
    let o = gridnav()
        .args(["eval", "merge"])
        .args(&shards[..2])
        .arg(&other)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert_refused(&o, "another experiment");
    assert!(!merged.exists());
    let _ = std::fs::remove_dir_all(&other);
    let o = gridnav().args(["eval", "merge"]).args(&shards).arg("--out").arg(&merged).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(files(&merged), reference);
    for d in [whole, resumed, one_thread, merged].iter().chain(&shards) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_killed_run_resumes_to_the_same_bytes() {
    let axes = ["--case", "A1,A2,A3", "--mode", "plan-while-driving", "--noise", "0.1,0.2", "--seeds", "400"];
    let whole = tmp("kill-whole");
    let o = gridnav().arg("eval").args(axes).arg("--out").arg(&whole).arg("--quiet").output().unwrap();
    assert!(o.status.success());
    let killed = tmp("killed");
    let mut child = gridnav()
        .arg("eval")
        .args(axes)
        .arg("--out")
        .arg(&killed)
        .arg("--quiet")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(150));
    let _ = child.kill();
    let _ = child.wait();
    let o = gridnav()
        .arg("eval")
        .args(axes)
        .arg("--out")
        .arg(&killed)
        .arg("--resume")
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(files(&killed), files(&whole));
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&killed);
}

/// Drives every `step`-th run of `dir`'s runs.csv again with its `replay` command (from `cwd`)
/// and checks it measures what the row says.
fn check_replays(dir: &Path, cwd: &Path, step: usize) {
    let runs = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    let header: Vec<&str> = runs.lines().next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for line in runs.lines().skip(1).step_by(step) {
        let cols: Vec<&str> = line.splitn(header.len(), ',').collect();
        let replay = cols[at("replay")].trim_matches('"');
        let args: Vec<&str> = replay.split(' ').skip(1).collect();
        let o = gridnav().current_dir(cwd).args(&args).arg("--json").output().unwrap();
        let json: serde_json::Value = serde_json::from_slice(&o.stdout)
            .unwrap_or_else(|_| panic!("{replay}: {}", String::from_utf8_lossy(&o.stderr)));
        // (serde_json reads floats to within an ulp, so compare as numbers)
        let same =
            |j: &serde_json::Value, c: &str| (j.as_f64().unwrap() - c.parse::<f64>().unwrap()).abs() <= 1e-12;
        for (field, column) in [("time_s", "time_s"), ("distance_m", "distance_m"), ("expanded", "expanded")]
        {
            assert!(
                same(&json[field], cols[at(column)]),
                "{replay}: {} vs {}",
                json[field],
                cols[at(column)]
            );
        }
        assert_eq!(json["reached"].as_bool().unwrap().to_string(), cols[at("reached")]);
        assert_eq!(json["localize"].as_str().unwrap(), cols[at("localize")]);
        match json["localisation_error"]["rmse_m"].as_f64() {
            Some(_) => assert!(same(&json["localisation_error"]["rmse_m"], cols[at("localisation_rmse_m")])),
            None => assert_eq!(cols[at("localisation_rmse_m")], ""),
        }
    }
}

#[test]
fn a_runs_replay_command_drives_it_again() {
    for (name, extra) in [
        ("replay", &[][..]),
        ("replay-ekf", &["--localize", "ekf,pf", "--sensor-noise", "1,3"][..]),
        (
            "replay-axes",
            &["--sense-radius", "1,0.3m", "--cost", "unit,costmap", "--robot-radius", "0,0.15"][..],
        ),
    ] {
        let dir = tmp(name);
        run(&dir, extra);
        check_replays(&dir, Path::new("."), 17);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// A 40 x 24 Moving AI map of two rooms joined by a door, with a pillar.
fn two_rooms(dir: &Path) -> PathBuf {
    let mut rows = Vec::new();
    for y in 0..24 {
        let row: String = (0..40)
            .map(|x| {
                let wall = x == 20 && !(10..14).contains(&y);
                let pillar = (8..11).contains(&x) && (6..9).contains(&y);
                if wall || pillar { '@' } else { '.' }
            })
            .collect();
        rows.push(row);
    }
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("rooms.map");
    std::fs::write(&path, format!("type octile\nheight 24\nwidth 40\nmap\n{}\n", rows.join("\n"))).unwrap();
    path
}

#[test]
fn a_map_experiment_draws_its_pairs_once_shards_merge_and_replays_drive_again() {
    let root = tmp("map");
    let map = two_rooms(&root);
    let axes = [
        "--draw-pairs",
        "5",
        "--min-distance",
        "12",
        "--robot-radius",
        "0,1",
        "--cost",
        "unit,costmap",
        "--sense-radius",
        "1,3",
        "--controller",
        "study,pursuit",
        "--noise",
        "0.05",
        "--seeds",
        "3",
        "--quiet",
    ];
    let eval = |out: &str, extra: &[&str]| {
        let o = gridnav()
            .current_dir(&root)
            .args(["eval", "--map", "rooms.map"])
            .args(axes)
            .args(extra)
            .args(["--out", out])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    eval("whole", &[]);
    let whole = files(&root.join("whole"));
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root.join("whole/experiment.json")).unwrap()).unwrap();
    let pairs = meta["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 5);
    let grid = gridnav::world::movingai::load_map(&map).unwrap();
    for p in pairs {
        let point = |e: &serde_json::Value| {
            gridnav::geometry::Point::new(e["x"].as_f64().unwrap(), e["y"].as_f64().unwrap())
        };
        let (s, g) = (point(&p["start"]), point(&p["goal"]));
        assert!(s.distance(g) >= 12.0, "{p}");
        for q in [s, g] {
            let c = grid.spec().world_to_cell(q).unwrap();
            assert!(!grid.get(c).is_obstacle(), "{p} starts or ends on a wall");
            // Outside the 1 m zone: no wall among its 8 neighbours.
            for (dc, dr) in [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)] {
                if let Some(n) = grid.spec().offset(c, dc, dr) {
                    assert!(!grid.get(n).is_obstacle(), "{p} is inside the robot radius zone");
                }
            }
        }
    }
    // 5 pairs x 2 radii x 2 cost models x 2 sensing radii x 2 controllers, 3 seeds each.
    let runs = String::from_utf8(whole.iter().find(|(n, _)| n == "runs.csv").unwrap().1.clone()).unwrap();
    assert_eq!(runs.lines().count(), 1 + 5 * 2 * 2 * 2 * 2 * 3);
    for k in 1..=3 {
        eval(&format!("shard{k}"), &["--shard", &format!("{k}/3")]);
    }
    let o = gridnav()
        .current_dir(&root)
        .args(["eval", "merge", "shard3", "shard1", "shard2", "--out", "merged"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(files(&root.join("merged")), whole);
    check_replays(&root.join("whole"), &root, 7);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn bad_map_experiments_are_refused_and_write_nothing() {
    let root = tmp("bad-map");
    two_rooms(&root);
    let cases: [(&[&str], &str); 6] = [
        // The rooms join at the door: the map spans 46 m corner to corner.
        (&["--draw-pairs", "3", "--min-distance", "50"], "no two free cells"),
        // Beside the pillar, inside a 1 m robot radius.
        (&["--pair", "7.5,16.5,35.5,3.5", "--robot-radius", "1"], "p1"),
        (&["--pair", "2.5,16.5,35.5,3.5", "--robot-radius", "0", "--pair", "8.5,16.5,30,4"], "p2"),
        (&["--draw-pairs", "3", "--case", "A1"], "cases"),
        (&[], "pairs"),
        (&["--pair", "1,1,300,2"], "outside"),
    ];
    for (args, needle) in cases {
        let o = gridnav()
            .current_dir(&root)
            .args(["eval", "--map", "rooms.map", "--seeds", "2", "--out", "out"])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!root.join("out").exists(), "{args:?} wrote its folder");
    }
    // A map and a scenario are two worlds.
    std::fs::write(root.join("both.toml"), "map = \"rooms.map\"\nscenario = \"ds1.toml\"\nseeds = 1\n")
        .unwrap();
    let o = gridnav()
        .current_dir(&root)
        .args(["eval", "--experiment", "both.toml", "--out", "out"])
        .output()
        .unwrap();
    assert_refused(&o, "not both");
    assert!(!root.join("out").exists());
    // Pairs belong to maps.
    let o = gridnav()
        .args(["eval", "--seeds", "2", "--pair", "0,0,1,1", "--out"])
        .arg(root.join("out"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn bad_experiments_are_refused_and_change_nothing() {
    let dir = tmp("bad");
    let cases: [&[&str]; 6] = [
        &["--seeds", "0"],
        &["--seeds", "3", "--case", "Z9"],
        &["--seeds", "3", "--noise=-1"],
        &["--seeds", "3", "--shard", "0/3"],
        &["--seeds", "3", "--shard", "4/3"],
        &["--seeds", "3", "--cell", "0.3"],
    ];
    for args in cases {
        let o = gridnav().arg("eval").args(args).arg("--out").arg(&dir).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(!dir.join("runs.csv").exists(), "{args:?} left runs behind");
    }
    let file = std::env::temp_dir().join(format!("gridnav-eval-{}-bad.toml", std::process::id()));
    std::fs::write(&file, "seeds = 3\ncolour = \"red\"\n").unwrap();
    let o = gridnav().args(["eval", "--experiment"]).arg(&file).arg("--out").arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(":2") && err.contains("colour"), "{err}");
    // Resuming with another experiment's folder changes nothing.
    run(&dir, &[]);
    let before = files(&dir);
    let o =
        gridnav().args(["eval", "--seeds", "4", "--resume", "--quiet", "--out"]).arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(files(&dir), before);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&file);
}

/// The experiment files in scenarios/ read and plan: the study's sweep, and the two on Nav2's
/// maps (from ../shared/bench/ros, where the tests find Nav2's maps; said plainly when absent).
#[test]
fn the_shipped_experiments_plan() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let maps = root.join("../shared/bench/ros");
    for (file, groups, runs) in
        [("sweep.toml", 60, 12_000), ("depot.toml", 80, 800), ("warehouse.toml", 100, 1_000)]
    {
        let mut e = gridnav::eval::Experiment::load(&root.join("scenarios").join(file)).unwrap();
        if let Some(map) = &e.map {
            if !maps.exists() {
                assert!(std::env::var_os("CI").is_none(), "../shared is missing in CI");
                eprintln!("{file}: not planned, ../shared/bench/ros is absent");
                continue;
            }
            e.map = Some(maps.join(map.file_name().unwrap()));
        }
        let plan = e.open(file).unwrap_or_else(|err| panic!("{file}: {err}"));
        assert_eq!((plan.groups.len(), plan.runs_total()), (groups, runs), "{file}");
    }
}
