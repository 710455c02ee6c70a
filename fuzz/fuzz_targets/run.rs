//! The whole `run` path: a scenario file read and, when it loads, its first 4,096 events run
//! (a stopped watch ends the run at its first look); never a panic or a hang. The file sits
//! in `scenarios/`, so its includes resolve against the bundled ones. `cargo test` runs a
//! fixed set of mutants of the same path on stable Rust (tests/it/bad_input.rs).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/fuzzed.toml"));
    if let Ok(sc) = shoal::scenario::load_text(path, text, &[]) {
        let watch = shoal::sim::Watch::stopped();
        let _ = shoal::sim::World::new(&sc).run_until_stopped(&mut shoal::metrics::NullSink, Some(&watch));
    }
});
