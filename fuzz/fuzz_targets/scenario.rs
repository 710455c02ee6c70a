//! A scenario file: read and validated, or refused with an error; never a panic or a hang.
//! The file sits in `scenarios/`, so its includes resolve against the bundled ones.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/fuzzed.toml"));
    let _ = shoal::scenario::load_text(path, text, &[]);
});
