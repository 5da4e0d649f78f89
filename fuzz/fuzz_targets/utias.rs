#![no_main]
//! UTIAS landmark files: any bytes parse or fail, never panic.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = gridnav::world::utias::parse(text, "fuzz");
    }
});
