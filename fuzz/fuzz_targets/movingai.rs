//! A MovingAI map and scenario list, separated by the first NUL byte: read or refused,
//! never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let (map_text, scen_text) = text.split_once('\0').unwrap_or((text, ""));
    let path = std::path::Path::new("fuzzed");
    if let Ok(map) = shoal::planner::GridMap::parse_map(path, map_text) {
        let _ = shoal::planner::parse_scen(path, scen_text, 8, &map);
    }
});
