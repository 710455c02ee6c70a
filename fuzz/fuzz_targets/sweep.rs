//! A sweep file (its base scenario read from `scenarios/`): read or refused, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/fuzzed-sweep.toml"));
    let _ = shoal::sweep::spec::load_text(path, text);
});
