//! ROS map_server maps from ../shared/bench/ros: map_server's own test map loads to exactly what
//! Nav2's test expects (`nav2_map_server/test/test_constants.cpp`), every Nav2 map loads, and a
//! saved map reloads to the same data in every mode.

mod common;

use gridnav::grid::{CellState, DistanceField};
use gridnav::world::ros_map::{MapMode, RosMap, UnknownSpace, parse_yaml};
use std::path::PathBuf;

fn shared(name: &str) -> Option<PathBuf> {
    common::shared_bench(&format!("ros/{name}"))
}

/// Nav2's expected content, row-major from the lower-left pixel.
const VALID_IMAGE_CONTENT: [i8; 100] = [
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, //
    100, 100, 100, 100, 0, 0, 100, 100, 100, 0, //
    100, 100, 100, 100, 0, 0, 100, 100, 100, 0, //
    100, 0, 0, 0, 0, 0, 0, 0, 0, 0, //
    100, 0, 0, 0, 0, 0, 0, 0, 0, 0, //
    100, 0, 0, 0, 0, 0, 100, 100, 0, 0, //
    100, 0, 0, 0, 0, 0, 100, 100, 0, 0, //
    100, 0, 0, 0, 0, 0, 100, 100, 0, 0, //
    100, 0, 0, 0, 0, 0, 100, 100, 0, 0, //
    100, 0, 0, 0, 0, 0, 0, 0, 0, 0, //
];

#[test]
fn map_server_test_map_loads_as_in_nav2_from_png_pgm_and_bmp() {
    let Some(yaml) = shared("map_server_test/testmap.yaml") else { return };
    let text = std::fs::read_to_string(&yaml).unwrap();
    let dir = yaml.parent().unwrap();
    for image in ["testmap.png", "testmap.pgm", "testmap.bmp"] {
        let mut meta = parse_yaml(&text, "testmap.yaml", dir).unwrap();
        meta.image = dir.join(image);
        let bytes = std::fs::read(&meta.image).unwrap();
        let map = RosMap::from_image_bytes(meta, &bytes).unwrap();
        assert_eq!(map.data, VALID_IMAGE_CONTENT, "{image}");
        assert_eq!((map.spec.cols(), map.spec.rows(), map.spec.cell_m()), (10, 10, 0.1), "{image}");
        assert_eq!((map.spec.origin().x, map.spec.origin().y, map.spec.yaw()), (2.0, 3.0, 1.0), "{image}");
    }
    // Through the YAML file as written (it names the PNG), the yaw turns cell centres.
    let map = RosMap::load(&yaml).unwrap();
    let c = map.spec.cell_to_world(gridnav::grid::Cell::new(0, 0));
    let (s, co) = 1.0f64.sin_cos();
    assert!(
        (c.x - (2.0 + 0.05 * co - 0.05 * s)).abs() < 1e-12
            && (c.y - (3.0 + 0.05 * s + 0.05 * co)).abs() < 1e-12
    );
}

#[test]
fn a_missing_image_names_its_resolved_path() {
    let Some(yaml) = shared("map_server_test/invalid_image.yaml") else { return };
    let e = RosMap::load(&yaml).unwrap_err().to_string();
    assert!(e.contains("map_server_test/invalid.png"), "{e}");
}

#[test]
fn every_nav2_map_loads_and_reloads_to_the_same_data() {
    let maps = [
        ("depot.yaml", 604, 307),
        ("depot_speed.yaml", 604, 307),
        ("warehouse.yaml", 1006, 1674),
        ("tb3_sandbox.yaml", 384, 384),
        ("map_circular.yaml", 384, 384),
        ("smoothers_world.yaml", 300, 300),
    ];
    let out = std::env::temp_dir().join(format!("gridnav-ros-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    for (name, w, h) in maps {
        let Some(yaml) = shared(name) else { return };
        let map = RosMap::load(&yaml).unwrap();
        assert_eq!((map.spec.cols(), map.spec.rows()), (w, h), "{name}");
        let grid = map.grid(UnknownSpace::Blocked);
        assert!(grid.count(CellState::Occupied) > 0, "{name}");
        assert!(grid.count(CellState::Free) > 0, "{name}");
        if name == "map_circular.yaml" {
            assert!(grid.count(CellState::Unmapped) > 0, "{name} has unknown space around it");
        }
        if name == "depot_speed.yaml" {
            let graded = map.data.iter().filter(|v| (1..100).contains(*v)).count();
            assert!(graded > 0, "the speed mask has graded values");
        }
        let modes: &[MapMode] = if map.meta.mode == MapMode::Scale {
            &[MapMode::Scale, MapMode::Raw]
        } else {
            &[MapMode::Trinary, MapMode::Scale, MapMode::Raw]
        };
        for &mode in modes {
            let base = out.join(format!("{}-{}", name.trim_end_matches(".yaml"), mode.name()));
            let (saved_yaml, _) = gridnav::world::ros_map::save(&base, &map.spec, &map.data, mode).unwrap();
            let back = RosMap::load(&saved_yaml).unwrap();
            assert_eq!(back.spec, map.spec, "{name} saved as {mode:?}");
            assert!(back.data == map.data, "{name} saved as {mode:?} reloads to other data");
        }
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn the_robot_radius_zone_follows_the_inscribed_rule_on_a_real_map() {
    let Some(yaml) = shared("depot.yaml") else { return };
    let map = RosMap::load(&yaml).unwrap();
    let mut grid = map.grid(UnknownSpace::Blocked);
    let field = DistanceField::new(&grid);
    grid.inflate_cells(&field, 0.22);
    let spec = *grid.spec();
    // Every free cell is more than 0.22 m from every occupied cell centre; every inflated cell
    // is within it. Checked against the occupied cells near a sample of cells.
    let occupied: Vec<_> = grid.iter().filter(|(_, s)| *s == CellState::Occupied).map(|(c, _)| c).collect();
    for i in (0..spec.len()).step_by(97) {
        let c = spec.cell(i);
        let near = occupied
            .iter()
            .map(|o| spec.cell_to_world(*o).distance(spec.cell_to_world(c)))
            .fold(f64::INFINITY, f64::min);
        match grid.get(c) {
            CellState::Free => assert!(near > 0.22, "{c:?} {near}"),
            CellState::Inflated => assert!(near <= 0.22 + 1e-9, "{c:?} {near}"),
            _ => {}
        }
    }
}
