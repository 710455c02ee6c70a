//! The scaling series (issue 8): scenarios/scale-{10,100,1000,10000}.toml, formation control
//! on, 1 Hz beacons over a 15 m range. scale-10000 runs 60 of its 600 simulated seconds per
//! iteration to keep the bench short; every row reports simulated seconds per wall second
//! through the time per iteration (criterion) and events per second (throughput).
//!
//! cargo bench --bench scale

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shoal::metrics::NullSink;

fn scale(c: &mut Criterion) {
    let mut g = c.benchmark_group("scale");
    g.sample_size(10);
    for (n, duration) in [(10, 600), (100, 600), (1000, 600), (10000, 60)] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/scale-{n}.toml"));
        let sc = shoal::scenario::load(&path, &[format!("duration_s={duration}")]).expect("bundled scenario");
        let events = shoal::sim::run(&sc, &mut NullSink).summary.events;
        g.throughput(Throughput::Elements(events));
        g.bench_function(format!("scale_{n}_{duration}s"), |b| {
            b.iter(|| black_box(shoal::sim::run(&sc, &mut NullSink).summary.events))
        });
    }
    g.finish();
}

criterion_group!(benches, scale);
criterion_main!(benches);
