//! The bundled loss sweep (scenarios/loss-sweep.toml) at 10 replications (400 runs of the
//! 300 s formation; the experiment itself runs 30) with one and with two jobs; runs per
//! second and the speed-up follow from the times.
//!
//! cargo bench --bench sweep

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use shoal::runner::Tokio;
use shoal::sweep;

fn loss_sweep(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/loss-sweep.toml");
    let mut spec = sweep::load(&path).expect("bundled sweep");
    spec.replications = 10;
    let runs = sweep::expand(&spec).len() as u64;
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.throughput(Throughput::Elements(runs));
    for jobs in [1usize, 2] {
        g.bench_function(format!("loss_sweep_jobs_{jobs}"), |b| {
            b.iter(|| {
                let out = std::env::temp_dir().join(format!("shoal-bench-sweep-{jobs}"));
                let _ = std::fs::remove_dir_all(&out);
                let opts = sweep::Options {
                    out: out.clone(),
                    jobs,
                    shard: None,
                    resume: false,
                };
                let report = sweep::run(&spec, &opts, &Tokio { progress: false }).expect("sweep runs");
                assert_eq!(report.ran as u64, runs);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, loss_sweep);
criterion_main!(benches);
