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
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("another experiment"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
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

#[test]
fn a_runs_replay_command_drives_it_again() {
    for (name, extra) in
        [("replay", &[][..]), ("replay-ekf", &["--localize", "ekf,pf", "--sensor-noise", "1,3"][..])]
    {
        let dir = tmp(name);
        run(&dir, extra);
        let runs = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
        let header: Vec<&str> = runs.lines().next().unwrap().split(',').collect();
        let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
        for line in runs.lines().skip(1).step_by(17) {
            let cols: Vec<&str> = line.splitn(header.len(), ',').collect();
            let replay = cols[at("replay")].trim_matches('"');
            let args: Vec<&str> = replay.split(' ').skip(1).collect();
            let o = gridnav().args(&args).arg("--json").output().unwrap();
            let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            // (serde_json reads floats to within an ulp, so compare as numbers)
            let same = |j: &serde_json::Value, c: &str| {
                (j.as_f64().unwrap() - c.parse::<f64>().unwrap()).abs() <= 1e-12
            };
            for (field, column) in [("time_s", "time_s"), ("distance_m", "distance_m")] {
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
                Some(_) => {
                    assert!(same(&json["localisation_error"]["rmse_m"], cols[at("localisation_rmse_m")]))
                }
                None => assert_eq!(cols[at("localisation_rmse_m")], ""),
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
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
