//! Parsers return an error, never panic, on arbitrary text and on valid files with random edits.

mod common;

use gridnav::world::{BUILTIN_TOML, movingai, ros_map, scenario, utias};
use proptest::prelude::*;

const LANDMARKS: &str =
    "# c\n6 1.88032539 -5.57229508 0.00001974 0.00004067\n7 1.7764 -2.4438 0.00002 0.00003\n";
const MAP: &str = "type octile\nheight 3\nwidth 4\nmap\n.@..\n..T.\n....\n";
const SCEN: &str =
    "version 1\n0\tm.map\t4\t3\t0\t0\t3\t2\t3.41421356\n1\tm.map\t4\t3\t3\t0\t0\t2\t3.82842712\n";

const ROS_YAML: &str = "image: m.pgm\nmode: scale\nresolution: 0.05\norigin: [-1.0, 2.5, 0.3]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
const PGM: &[u8] = b"P5\n3 2\n255\n\x00\x80\xfe\xcd\x10\xff";

/// A valid text with some characters replaced, deleted or inserted.
fn mutated(base: &'static str) -> impl Strategy<Value = String> {
    let n = base.len();
    prop::collection::vec((0..n, 0u8..3, prop::char::any()), 1..8).prop_map(move |edits| {
        let mut chars: Vec<char> = base.chars().collect();
        for (at, kind, c) in edits {
            let at = at.min(chars.len().saturating_sub(1));
            match kind {
                0 if !chars.is_empty() => chars[at] = c,
                1 if !chars.is_empty() => {
                    chars.remove(at);
                }
                _ => chars.insert(at, c),
            }
        }
        chars.into_iter().collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: common::cases(256), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text(text in ".{0,400}") {
        let _ = utias::parse(&text, "x");
        let _ = scenario::parse(&text, "x");
        let _ = movingai::parse_map(&text, "x");
        let _ = movingai::parse_scen(&text, "x", 4, 3);
        let _ = ros_map::parse_yaml(&text, "x", std::path::Path::new(""));
    }

    #[test]
    fn arbitrary_bytes_as_lossy_text(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = utias::parse(&text, "x");
        let _ = movingai::parse_map(&text, "x");
    }

    #[test]
    fn edited_landmarks(text in mutated(LANDMARKS)) { let _ = utias::parse(&text, "x"); }

    #[test]
    fn edited_scenario(text in mutated(BUILTIN_TOML)) {
        if let Ok(world) = scenario::parse(&text, "x") {
            // What parses must also build its grids or fail cleanly.
            for case in &world.cases {
                let _ = case.problem(&world);
            }
        }
    }

    #[test]
    fn edited_ros_yaml_and_image(yaml in mutated(ROS_YAML), edits in prop::collection::vec((0usize..64, any::<u8>()), 0..6), cut in 0usize..40) {
        let mut image = PGM.to_vec();
        for (at, b) in edits {
            let at = at % image.len();
            image[at] = b;
        }
        image.truncate(image.len().min(cut.max(4)));
        if let Ok(meta) = ros_map::parse_yaml(&yaml, "x.yaml", std::path::Path::new("")) {
            if let Ok(map) = ros_map::RosMap::from_image_bytes(meta.clone(), &image) {
                let _ = map.grid(ros_map::UnknownSpace::Blocked);
            }
            let _ = ros_map::RosMap::from_image_bytes(meta, PGM);
        }
    }

    #[test]
    fn arbitrary_image_bytes(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let meta = ros_map::parse_yaml(ROS_YAML, "x.yaml", std::path::Path::new("")).unwrap();
        let _ = ros_map::RosMap::from_image_bytes(meta, &bytes);
    }

    #[test]
    fn edited_map_and_scenario(map in mutated(MAP), scen in mutated(SCEN)) {
        if let Ok(grid) = movingai::parse_map(&map, "x") {
            let _ = movingai::parse_scen(&scen, "x", grid.spec().cols(), grid.spec().rows());
        }
    }
}
