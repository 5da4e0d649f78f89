#![no_main]
//! ROS map_server maps: the first byte splits the input into the YAML text and the image bytes.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&split, rest)) = data.split_first() else { return };
    let at = (split as usize * rest.len()) / 256;
    let (yaml, image) = rest.split_at(at);
    let Ok(yaml) = std::str::from_utf8(yaml) else { return };
    if let Ok(meta) = gridnav::world::ros_map::parse_yaml(yaml, "fuzz.yaml", std::path::Path::new(""))
        && let Ok(map) = gridnav::world::ros_map::RosMap::from_image_bytes(meta, image)
    {
        let grid = map.grid(gridnav::world::ros_map::UnknownSpace::Blocked);
        let _ = gridnav::world::ros_map::encode(&map.spec, &map.data, map.meta.mode, "fuzz.pgm");
        let _ = grid.count(gridnav::grid::CellState::Occupied);
    }
});
