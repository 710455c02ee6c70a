//! The network-only benchmarks of issue 3: bench-uan-50 (3600 s), bench-uan-200 (300 s) and
//! the same setup with 1,000 nodes (60 s), outputs dropped. Throughput is in receptions
//! (link-level attempts decided, `packets_sent`); simulated seconds per wall second follow
//! from the time per run (bench ids end in the simulated seconds, for scripts/bench-readme.py).
//!
//! cargo bench --bench uan

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shoal::metrics::NullSink;

fn uan(c: &mut Criterion) {
    let mut g = c.benchmark_group("uan");
    g.sample_size(10);
    let cases: [(&str, &[&str]); 3] = [
        ("bench-uan-50", &[]),
        ("bench-uan-200", &[]),
        ("bench-uan-200", &["nodes.count=1000", "duration_s=60"]),
    ];
    for (name, set) in cases {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.toml"));
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let sc = shoal::scenario::load(&path, &set).expect("bundled scenario");
        let receptions = shoal::sim::run(&sc, &mut NullSink).summary.packets_sent;
        g.throughput(Throughput::Elements(receptions));
        let id = format!(
            "{}_nodes_{}_{}s",
            name,
            sc.agents.len(),
            sc.duration.as_secs_f64()
        );
        g.bench_function(id, |b| {
            b.iter(|| black_box(shoal::sim::run(&sc, &mut NullSink).summary.events))
        });
    }
    g.finish();
}

criterion_group!(benches, uan);
criterion_main!(benches);
