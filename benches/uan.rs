//! The network-only benchmarks of issue 3: bench-uan-50 (3600 s) and bench-uan-200 (300 s),
//! outputs dropped. Throughput is in events; simulated seconds per wall second follow from
//! the time per run.
//!
//! cargo bench --bench uan

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shoal::metrics::NullSink;

fn uan(c: &mut Criterion) {
    let mut g = c.benchmark_group("uan");
    g.sample_size(10);
    for name in ["bench-uan-50", "bench-uan-200"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/{name}.toml"));
        let sc = shoal::scenario::load(&path, &[]).expect("bundled scenario");
        let events = shoal::sim::run(&sc, &mut NullSink).summary.events;
        g.throughput(Throughput::Elements(events));
        g.bench_function(name, |b| {
            b.iter(|| black_box(shoal::sim::run(&sc, &mut NullSink).summary.events))
        });
    }
    g.finish();
}

criterion_group!(benches, uan);
criterion_main!(benches);
