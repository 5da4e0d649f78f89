#![no_main]
//! Scenario TOML: any bytes parse or fail; what parses builds its grids or fails, never panics.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(world) = gridnav::world::scenario::parse(text, "fuzz")
    {
        for case in world.cases.iter().take(4) {
            let _ = case.problem(&world);
        }
    }
});
