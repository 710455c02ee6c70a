//! One full run of the paper's formation scenario (300 simulated seconds, 6 agents), outputs
//! dropped. Throughput is in events; criterion reports events per second.
//!
//! cargo bench --bench scenario

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shoal::metrics::NullSink;

fn paper_formation(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper-formation.toml");
    let sc = shoal::scenario::load(&path, &[]).expect("bundled scenario");
    let events = shoal::sim::run(&sc, &mut NullSink).summary.events;
    let mut g = c.benchmark_group("scenario");
    g.throughput(Throughput::Elements(events));
    g.bench_function("paper_formation_300s", |b| {
        b.iter(|| black_box(shoal::sim::run(&sc, &mut NullSink).summary.events))
    });
    g.finish();
}

criterion_group!(benches, paper_formation);
criterion_main!(benches);
