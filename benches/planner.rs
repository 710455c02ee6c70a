//! DPC on the MovingAI benchmark random-32-32-10 (random-1 scenario, MAPF mode: 4-connected,
//! unit costs, no communication constraint) for k = 50 and 100 agents.
//!
//! cargo bench --bench planner

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use shoal::planner::{self, PlannerKind};

fn dpc(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("mapf");
    let mut g = c.benchmark_group("dpc_random_32_32_10");
    g.sample_size(10);
    for k in [50usize, 100] {
        let job = shoal::cli::plan::mapf_job(
            &dir.join("random-32-32-10.map"),
            &dir.join("random-32-32-10-random-1.scen"),
            k,
            4,
            None,
            shoal::planner::PiGraph::Chain,
        )
        .expect("the bundled MovingAI files (mapf/)");
        g.bench_function(format!("k{k}"), |b| {
            b.iter(|| black_box(planner::plan(&job.map, &job.problem, PlannerKind::Dpc).iterations))
        });
    }
    g.finish();
}

criterion_group!(benches, dpc);
criterion_main!(benches);
