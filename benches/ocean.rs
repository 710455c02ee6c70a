//! The ocean (issue 27, item 4): building the table of transmission loss, first arrival and
//! delay spread over (source depth, receiver depth, range) for a 5 km × 200 m box at 25 kHz
//! (the bundled summer profile) on every core, one lookup in it, and a network-only run of
//! 1,000 nodes (bench-uan-200's setup, `scenarios/ocean-summer-swarm.toml` at 1,000 nodes
//! for 60 s) through the rays against the same run on straight lines, the table built before.
//!
//! cargo bench --bench ocean && python3 scripts/bench-readme.py ocean

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use shoal::acoustic::ocean::table::Table;
use shoal::metrics::NullSink;

fn ocean(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = shoal::scenario::SourceFile::load(&root.join("channel-models/ocean-summer.toml")).unwrap();
    let o =
        shoal::scenario::ocean::read(&mut shoal::scenario::Config::new(cfg, &[]).unwrap(), "ocean").unwrap();
    let mut g = c.benchmark_group("ocean");
    g.sample_size(10);
    g.bench_function("table_summer_5km_200m_25khz", |b| {
        b.iter(|| black_box(Table::build(&o, 25_000.0, 5_000.0, 200.0).tl_db.len()))
    });
    let t = Table::build(&o, 25_000.0, 5_000.0, 200.0);
    g.bench_function("path_lookup", |b| {
        b.iter(|| black_box(t.path(black_box(17.0), black_box(63.0), black_box(2345.0))))
    });
    for propagation in ["rays", "thorp"] {
        let set = [
            "nodes.count=1000".to_string(),
            "duration_s=60".to_string(),
            format!("channel.propagation=\"{propagation}\""),
        ];
        let sc = shoal::scenario::load(&root.join("scenarios/ocean-summer-swarm.toml"), &set).unwrap();
        // The first run builds the table (kept for the process, as for a sweep's runs).
        shoal::sim::run(&sc, &mut NullSink);
        g.bench_function(format!("{propagation}_nodes_1000_60s"), |b| {
            b.iter(|| black_box(shoal::sim::run(&sc, &mut NullSink).summary.events))
        });
    }
    g.finish();
}

criterion_group!(benches, ocean);
criterion_main!(benches);
