//! A Moving AI map and its scenarios from ../shared: A* and JPS give every published optimal
//! length; the benchmarks' bookkeeping on tiny maps. The full benchmarks (`gridnav bench
//! movingai`, `gridnav bench online` on the default maps) are not part of the test suite.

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

#[test]
fn the_benchmark_checks_every_planner_in_its_own_pass_and_reports_a_wrong_length() {
    let dir = std::env::temp_dir().join(format!("gridnav-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("tiny.map"), "type octile\nheight 4\nwidth 5\nmap\n.....\n.@@..\n.....\n.....\n")
        .unwrap();
    // Three true lengths and one wrong (line 5: the true length is 4).
    let scen = "version 1\n\
        0\ttiny.map\t5\t4\t0\t0\t4\t0\t4\n\
        0\ttiny.map\t5\t4\t0\t0\t0\t3\t3\n\
        0\ttiny.map\t5\t4\t0\t2\t4\t2\t4\n\
        0\ttiny.map\t5\t4\t0\t3\t4\t3\t7\n";
    let path = dir.join("tiny.map.scen");
    std::fs::write(&path, scen).unwrap();
    let r = gridnav::bench::movingai::run_map(&path, 2).unwrap();
    assert_eq!((r.queries, r.subsample), (4, 2));
    // The wrong line is reported once by each of the three planners, and not by the peer, whose
    // subsample (lines 2 and 4) does not hold it.
    let mut wrong: Vec<_> = r.mismatches.iter().map(|m| (m.line, m.planner)).collect();
    wrong.sort();
    assert_eq!(wrong, [(5, "astar"), (5, "jps"), (5, "jps-scan")]);
    assert!(r.astar_us > 0.0 && r.jps_us > 0.0 && r.peer_us > 0.0 && r.ratio_astar > 0.0);
    // A subsample of two makes two rounds, one query each; each ratio is their median, within
    // their range.
    assert_eq!(r.ratio_rounds, 2);
    for (ratio, [low, high]) in [r.ratio_astar, r.ratio_jps, r.ratio_jps_scan].into_iter().zip(r.ratio_spread)
    {
        assert!(0.0 < low && low <= ratio && ratio <= high && high.is_finite(), "{ratio} {low} {high}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `bench online` with the planners kept over a map's queries walks the same steps, with the
/// same expansions, as with planners built for every query, and both agree at every step.
#[test]
fn bench_online_plans_the_same_with_planners_kept() {
    let dir = std::env::temp_dir().join(format!("gridnav-bench-online-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let map = "type octile\nheight 8\nwidth 12\nmap\n\
        ............\n\
        ..@@@@@@....\n\
        .......@....\n\
        .@@@@..@.@@.\n\
        ....@..@..@.\n\
        ..@.@.....@.\n\
        ..@...@@@.@.\n\
        ............\n";
    std::fs::write(dir.join("walls.map"), map).unwrap();
    let scen = "version 1\n\
        0\twalls.map\t12\t8\t0\t0\t11\t7\t0\n\
        0\twalls.map\t12\t8\t11\t0\t0\t7\t0\n\
        0\twalls.map\t12\t8\t5\t4\t11\t0\t0\n";
    let path = dir.join("walls.map.scen");
    std::fs::write(&path, scen).unwrap();
    let run = |keep: bool| {
        let mut args =
            vec!["bench", "online", "--json", "--bucket", "0", "--queries", "3", "--radius", "1,3"];
        if keep {
            args.push("--keep");
        }
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_gridnav"))
            .args(&args)
            .arg(&path)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["planners_kept"], keep);
        let rows: Vec<_> = v["maps"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                assert_eq!(m["mismatches"], 0, "{m}");
                assert_eq!(m["reached"], true, "{m}");
                (
                    m["map"].clone(),
                    m["sense_radius"].clone(),
                    m["steps"].clone(),
                    m["dstar_expanded"].clone(),
                    m["replan_expanded"].clone(),
                )
            })
            .collect();
        rows
    };
    let (built, kept) = (run(false), run(true));
    assert_eq!(built.len(), 4, "set B and the map, at two radii: {built:?}");
    assert_eq!(kept, built);
    std::fs::remove_dir_all(&dir).ok();
}

/// `gridnav bench warthog` against stand-ins for warthog's two programs (shell scripts printing
/// its table), on a small map written here: every query is read, the peers' costs checked
/// against the published ones (a peer that answers one wrongly is caught), the per-query
/// nanoseconds taken as its time, more rounds run while the searches are short, and a folder
/// without the programs refused by name.
#[cfg(unix)]
#[test]
fn the_warthog_bench_reads_and_checks_the_peers_answers() {
    use gridnav::bench::warthog::{Rounds, Warthog, run_map};
    use std::os::unix::fs::PermissionsExt;
    let dir = std::env::temp_dir().join(format!("gridnav-warthog-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("m.map"), "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n").unwrap();
    // Along the top row, round the wall, and corner to corner (no corner cutting past the wall:
    // straight moves only; rows from the top).
    let scen = "version 1\n0\tm.map\t4\t3\t0\t0\t3\t0\t3\n0\tm.map\t4\t3\t0\t1\t3\t1\t5\n0\tm.map\t4\t3\t0\t0\t3\t2\t5\n";
    std::fs::write(dir.join("m.map.scen"), scen).unwrap();
    let peer = |name: &str, lie: bool| {
        let body = format!(
            "#!/bin/sh\nwhile [ \"$1\" != --scen ]; do shift; done\necho mapfile=x\nprintf 'id\\talg\\texpanded\\tgenerated\\treopen\\tsurplus\\theapops\\tnanos\\tplen\\tpcost\\tscost\\tmap\\n'\nawk -v lie={} 'NR > 1 {{ c = $9 + (lie && NR == 2); printf \"%d\\tx\\t7\\t9\\t0\\t0\\t9\\t2000\\t3\\t%s\\t%s\\tm\\n\", NR - 2, c, $9 }}' \"$2\"\n",
            lie as u8
        );
        let path = dir.join(name);
        std::fs::write(&path, body).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    };
    let bins = dir.join("bin");
    std::fs::create_dir_all(&bins).unwrap();
    let bad = Warthog::in_dir(&bins).unwrap_err().to_string();
    assert!(bad.contains("no `warthog` program") && bad.contains("bin"), "{bad}");
    let (dir_bins, scen_path) = (dir.clone(), dir.join("m.map.scen"));
    peer("warthog", false);
    peer("warthog-jps", false);
    let honest = run_map(&scen_path, &Warthog::in_dir(&dir_bins).unwrap(), 1, Rounds::exactly(3)).unwrap();
    assert_eq!(honest.queries, 3);
    assert!(honest.mismatches.is_empty(), "{:?}", honest.mismatches);
    // 2,000 ns a query, and 7 expansions each.
    assert!((honest.warthog_astar_us - 2.0).abs() < 1e-9 && (honest.warthog_jps_us - 2.0).abs() < 1e-9);
    assert_eq!((honest.warthog_astar_expanded, honest.warthog_jps_expanded), (21, 21));
    assert!(honest.astar_us > 0.0 && honest.jps_search_us > 0.0 && honest.ratio_jps > 0.0);
    assert_eq!(honest.rounds, 3);
    // Short searches run more rounds, up to the most: none of these searches for a second.
    let long = Rounds { least: 2, most: 5, enough: std::time::Duration::from_secs(1) };
    assert_eq!(run_map(&scen_path, &Warthog::in_dir(&dir_bins).unwrap(), 1, long).unwrap().rounds, 5);
    let enough = Rounds { enough: std::time::Duration::ZERO, ..long };
    assert_eq!(run_map(&scen_path, &Warthog::in_dir(&dir_bins).unwrap(), 1, enough).unwrap().rounds, 2);
    // Every other query of the file: the subsample is what the peer is given too.
    let once = Rounds::exactly(1);
    assert_eq!(run_map(&scen_path, &Warthog::in_dir(&dir_bins).unwrap(), 2, once).unwrap().queries, 2);
    peer("warthog-jps", true);
    let caught = run_map(&scen_path, &Warthog::in_dir(&dir_bins).unwrap(), 1, once).unwrap();
    assert_eq!(caught.mismatches.len(), 1, "{:?}", caught.mismatches);
    assert_eq!((caught.mismatches[0].planner, caught.mismatches[0].line), ("warthog-jps2+", 2));
    let _ = std::fs::remove_dir_all(&dir);
}
