#![no_main]
//! Moving AI maps and scenarios: the first byte splits the input into a map and a scenario.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&split, rest)) = data.split_first() else { return };
    let at = (split as usize * rest.len()) / 256;
    let (map, scen) = rest.split_at(at);
    if let (Ok(map), Ok(scen)) = (std::str::from_utf8(map), std::str::from_utf8(scen))
        && let Ok(grid) = gridnav::world::movingai::parse_map(map, "fuzz")
    {
        let _ = gridnav::world::movingai::parse_scen(scen, "fuzz", grid.spec().cols(), grid.spec().rows());
    }
});
