//! The study's six cases on the built-in world.

mod common;

use common::{reference_cost, same_cost};
use gridnav::plan::{AStar, CostModel, Heuristic, Planner};
use gridnav::report::{StudySettings, planning, run_case, write_study};

#[test]
fn tighter_heuristics_never_expand_more_than_the_study_one() {
    let world = gridnav::world::builtin();
    let model = CostModel::default();
    for case in &world.cases {
        let p = case.problem(&world).unwrap();
        let study = AStar::new(model, Heuristic::Study).plan(&p.grid, p.start, p.goal).unwrap();
        let tight = AStar::new(model, Heuristic::Chebyshev).plan(&p.grid, p.start, p.goal).unwrap();
        let zero = AStar::new(model, Heuristic::Zero).plan(&p.grid, p.start, p.goal).unwrap();
        assert!(tight.expanded <= study.expanded, "{}: {} > {}", case.name, tight.expanded, study.expanded);
        assert!(study.expanded <= zero.expanded, "{}", case.name);
        assert_eq!(study.cost, tight.cost, "{}", case.name);
        let best = reference_cost(&p.grid, model, p.start, p.goal).unwrap();
        assert!(same_cost(study.cost, best));
    }
}

#[test]
fn every_study_case_reaches_its_goal_online_without_entering_an_obstacle() {
    let world = gridnav::world::builtin();
    for case in &world.cases {
        let run = run_case(&world, case, StudySettings::default()).unwrap();
        assert!(run.online.reached(), "{}: {:?}", case.name, run.online.failure);
        assert_eq!(run.online.entered_occupied, 0, "{}", case.name);
        let offline = run.offline.unwrap();
        // Knowing less can never make the route shorter.
        assert!(run.online.cells.len() >= offline.cells.len(), "{}", case.name);
    }
}

fn png_size(png: &[u8]) -> (u32, u32) {
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let be = |i: usize| u32::from_be_bytes(png[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn study_figures_show_every_layer_and_render_identically() {
    let world = gridnav::world::builtin();
    let figures = planning(&world, StudySettings::default()).unwrap().figures;
    let names: Vec<_> = figures.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["q1", "q3", "q5", "q7"]);
    for (name, fig) in &figures[1..] {
        assert_eq!(fig.panels.len(), 3, "{name}");
        let svg = fig.to_svg();
        for needle in ["start", "goal", "landmark", "x [m]", "y [m]", "occupied"] {
            assert!(svg.contains(needle), "{name} lacks {needle}");
        }
        let png = fig.to_png().unwrap();
        assert_eq!(png, fig.to_png().unwrap(), "{name}: PNG bytes differ between renders");
        let (w, _) = png_size(&png);
        let svg_w = (w as f32 / gridnav::figure::PNG_SCALE).round();
        assert!(svg.contains(&format!("width=\"{svg_w}\"")), "{name}: PNG and SVG sizes differ");
    }
    let q7 = figures[3].1.to_svg();
    for needle in ["inflated cell", "never sensed", "sensed free cell", "traversed cells", "first plan"] {
        assert!(q7.contains(needle), "q7 lacks {needle}");
    }
}

fn quick() -> StudySettings {
    StudySettings { runs: 4, q12_runs: 3, ..StudySettings::default() }
}

fn write(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    std::fs::create_dir_all(dir).unwrap();
    write_study(&gridnav::world::builtin(), quick(), dir, &|_| {}).unwrap()
}

#[test]
fn report_writes_the_page_its_data_and_figures_and_keeps_other_files() {
    let dir = std::env::temp_dir().join(format!("gridnav-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let written = write(&dir);
    let names =
        ["q1", "q3", "q5", "q7", "q8", "q9", "q10", "q11", "q12", "q12-controllers", "q12-localisation"];
    // The figures as SVG and PNG, q11.csv, report.json, index.html, and a replay page per case
    // of Q5 and Q7 (online runs), Q10 (drives) and Q11 (drives on both grids), each linked.
    let replays: Vec<String> =
        ["q5-A1", "q5-A2", "q5-A3", "q7-B1", "q7-B2", "q7-B3", "q10-B1", "q10-B2", "q10-B3"]
            .iter()
            .map(|s| s.to_string())
            .chain(
                ["A1", "A2", "A3"].iter().flat_map(|c| [format!("q11-{c}-fine"), format!("q11-{c}-coarse")]),
            )
            .collect();
    assert_eq!(written.len(), 2 * names.len() + 3 + replays.len());
    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for name in &replays {
        let page = std::fs::read_to_string(dir.join(format!("{name}.html"))).unwrap();
        assert!(page.contains("id=\"slider\"") && page.contains("application/json"), "{name}");
        assert!(!page.contains("http://") && !page.contains("https://"), "{name} names a network address");
        assert!(index.contains(&format!("href=\"{name}.html\"")), "index.html does not link {name}");
    }
    for name in names {
        for ext in ["svg", "png"] {
            assert!(dir.join(format!("{name}.{ext}")).is_file());
        }
    }
    let csv = std::fs::read_to_string(dir.join("q11.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6, "a header and one row per set-A case and grid:\n{csv}");
    assert_eq!(std::fs::read_to_string(dir.join("notes.txt")).unwrap(), "mine");
    let stray: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");

    let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for q in 1..=12 {
        assert!(page.contains(&format!("<h2>Q{q}.")), "no section Q{q}");
    }
    for name in names {
        assert!(page.contains(&format!("src=\"{name}.png\"")), "the page does not show {name}");
    }
    assert!(!page.contains("http://") && !page.contains("https://"), "the page must work offline");
    // The page quotes report.json's numbers.
    let data: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    for row in data["planning"].as_array().unwrap() {
        let expanded = row["offline_expanded"].as_u64().unwrap();
        assert!(
            page.contains(&format!("<td>{expanded}</td>")),
            "offline expansions {expanded} not on the page"
        );
        let length = row["online_length_m"].as_f64().unwrap();
        assert!(page.contains(&format!("<td>{length:.2}</td>")), "online length {length:.2} not on the page");
    }
    for row in data["drives"].as_array().unwrap() {
        let t = row["time_s"].as_f64().unwrap();
        assert!(page.contains(&format!("<td>{t:.1}</td>")), "drive time {t:.1} not on the page");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_same_seed_writes_the_same_bytes() {
    let base = std::env::temp_dir().join(format!("gridnav-twice-{}", std::process::id()));
    let (a, b) = (base.join("a"), base.join("b"));
    write(&a);
    write(&b);
    for entry in std::fs::read_dir(&a).unwrap() {
        let name = entry.unwrap().file_name();
        assert_eq!(
            std::fs::read(a.join(&name)).unwrap(),
            std::fs::read(b.join(&name)).unwrap(),
            "{name:?} differs"
        );
    }
    std::fs::remove_dir_all(&base).unwrap();
}

/// A report that cannot be written whole (a full disk, simulated by a file-size limit) leaves the
/// folder exactly as it was: no new figure beside an old page, no temporary file.
#[test]
fn a_report_that_fails_part_way_leaves_the_folder_as_it_was() {
    let dir = std::env::temp_dir().join(format!("gridnav-full-disk-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let bin = env!("CARGO_BIN_EXE_gridnav");
    let ok =
        std::process::Command::new(bin).args(["report", "--runs", "3", "--out"]).arg(&dir).output().unwrap();
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let snapshot = common::snapshot;
    let before = snapshot(&dir);
    // 300 KB per file at most, and SIGXFSZ ignored: the write fails with EFBIG instead.
    let script = format!(
        "ulimit -f 300; trap '' XFSZ; exec '{bin}' report --runs 3 --seed 9 --out '{}'",
        dir.display()
    );
    let failed = std::process::Command::new("sh").args(["-c", &script]).output().unwrap();
    assert_eq!(failed.status.code(), Some(1), "{}", String::from_utf8_lossy(&failed.stderr));
    assert!(String::from_utf8_lossy(&failed.stderr).contains("cannot write"));
    assert_eq!(snapshot(&dir), before, "the folder changed");
    let _ = std::fs::remove_dir_all(&dir);
}
