//! The study's six cases on the built-in world.

mod common;

use common::{reference_cost, same_cost};
use gridnav::plan::{AStar, CostModel, Heuristic, Planner};
use gridnav::report::{StudySettings, planning_figures, run_case, write_study};

#[test]
fn tighter_heuristics_never_expand_more_than_the_study_one() {
    let world = gridnav::world::builtin();
    let model = CostModel::default();
    for case in &world.cases {
        let p = case.problem(&world).unwrap();
        let study = AStar::new(model, Heuristic::Study)
            .plan(&p.grid, p.start, p.goal)
            .unwrap();
        let tight = AStar::new(model, Heuristic::Chebyshev)
            .plan(&p.grid, p.start, p.goal)
            .unwrap();
        let zero = AStar::new(model, Heuristic::Zero)
            .plan(&p.grid, p.start, p.goal)
            .unwrap();
        assert!(
            tight.expanded <= study.expanded,
            "{}: {} > {}",
            case.name,
            tight.expanded,
            study.expanded
        );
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
        assert!(
            run.online.reached(),
            "{}: {:?}",
            case.name,
            run.online.failure
        );
        assert_eq!(run.online.entered_occupied, 0, "{}", case.name);
        let offline = run.offline.unwrap();
        // Knowing less can never make the route shorter.
        assert!(
            run.online.cells.len() >= offline.cells.len(),
            "{}",
            case.name
        );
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
    let figures = planning_figures(&world, StudySettings::default()).unwrap();
    let names: Vec<_> = figures.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["q3", "q5", "q7"]);
    for (name, fig) in &figures {
        assert_eq!(fig.panels.len(), 3, "{name}");
        let svg = fig.to_svg();
        for needle in ["start", "goal", "landmark", "x [m]", "y [m]", "occupied"] {
            assert!(svg.contains(needle), "{name} lacks {needle}");
        }
        let png = fig.to_png().unwrap();
        assert_eq!(
            png,
            fig.to_png().unwrap(),
            "{name}: PNG bytes differ between renders"
        );
        let (w, _) = png_size(&png);
        let svg_w = (w as f32 / gridnav::figure::PNG_SCALE).round();
        assert!(
            svg.contains(&format!("width=\"{svg_w}\"")),
            "{name}: PNG and SVG sizes differ"
        );
    }
    let q7 = figures[2].1.to_svg();
    for needle in [
        "inflated cell",
        "never sensed",
        "sensed free cell",
        "traversed cells",
        "first plan",
    ] {
        assert!(q7.contains(needle), "q7 lacks {needle}");
    }
}

#[test]
fn report_writes_the_figures_and_keeps_other_files() {
    let dir = std::env::temp_dir().join(format!("gridnav-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let settings = StudySettings {
        runs: 4,
        ..StudySettings::default()
    };
    let written = write_study(&gridnav::world::builtin(), settings, &dir, &|_| {}).unwrap();
    assert_eq!(written.len(), 15);
    let csv = std::fs::read_to_string(dir.join("q11.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 6,
        "a header and one row per set-A case and grid:\n{csv}"
    );
    for name in ["q3", "q5", "q7", "q8", "q9", "q10", "q11"] {
        for ext in ["svg", "png"] {
            assert!(dir.join(format!("{name}.{ext}")).is_file());
        }
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "mine"
    );
    let stray: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
