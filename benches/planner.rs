//! DPC in MAPF mode (4-connected, unit costs) on the bundled MovingAI files (mapf/):
//! random-32-32-10 with its random-1 scenario and no communication constraint, k = 50, 100
//! and 200; and with π = 10 binding (the chain k, k + 1) on the π-keeping instances of the
//! three bundled maps at k = 50 and 100, and of random-32-32-10 at k = 200; and two of them on
//! one and on two threads; and DPC on the channel's reach with 1-9 depth layers.
//!
//! cargo bench --bench planner && python3 scripts/bench-readme.py

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use shoal::planner::{self, PlannerKind};

fn dpc(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("mapf");
    let mut g = c.benchmark_group("dpc_random_32_32_10");
    g.sample_size(10);
    for k in [50usize, 100, 200] {
        let job = shoal::plan::mapf_job(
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
    let mut g = c.benchmark_group("dpc_pi10");
    g.sample_size(10);
    for (m, k) in [
        ("random-32-32-10", 50usize),
        ("random-32-32-10", 100),
        ("random-32-32-10", 200),
        ("room-32-32-4", 50),
        ("room-32-32-4", 100),
        ("warehouse-10-20-10-2-1", 50),
        ("warehouse-10-20-10-2-1", 100),
    ] {
        let scen = if k <= 100 {
            format!("{m}-pi10-1.scen")
        } else {
            format!("{m}-pi10-k200-1.scen")
        };
        let job = shoal::plan::mapf_job(
            &dir.join(format!("{m}.map")),
            &dir.join(scen),
            k,
            4,
            Some(10.0),
            shoal::planner::PiGraph::Chain,
        )
        .expect("the bundled MovingAI files (mapf/)");
        g.bench_function(format!("{m}_k{k}"), |b| {
            b.iter(|| black_box(planner::plan(&job.map, &job.problem, PlannerKind::Dpc).iterations))
        });
    }
    g.finish();
}

/// The same plans on one and on two threads (planner/responses.rs): random-32-32-10 at
/// K = 200 and the warehouse at K = 400 (its uniform instance), no π.
fn threads(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("mapf");
    let mut g = c.benchmark_group("dpc_threads");
    g.sample_size(10);
    for (m, scen, k) in [
        ("random-32-32-10", "random-32-32-10-random-1.scen", 200usize),
        (
            "warehouse-10-20-10-2-1",
            "warehouse-10-20-10-2-1-uniform-1.scen",
            400,
        ),
    ] {
        let mut job = shoal::plan::mapf_job(
            &dir.join(format!("{m}.map")),
            &dir.join(scen),
            k,
            4,
            None,
            shoal::planner::PiGraph::Chain,
        )
        .expect("the bundled MovingAI files (mapf/)");
        for threads in [1, 2] {
            job.problem.threads = threads;
            g.bench_function(format!("{m}_k{k}_t{threads}"), |b| {
                b.iter(|| black_box(planner::plan(&job.map, &job.problem, PlannerKind::Dpc).iterations))
            });
        }
    }
    g.finish();
}

/// DPC on the channel's reach in depth (scenarios/dpc-channel-depth.toml, issue 49): the
/// team's plan before launch with 1, 2, 3, 5 and 9 depth layers between 10 and 90 m (the
/// reach table built with the job, outside the timing).
fn layers(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/dpc-channel-depth.toml");
    let mut g = c.benchmark_group("dpc_layers");
    g.sample_size(10);
    for n in [1usize, 2, 3, 5, 9] {
        let depths: Vec<String> = (0..n)
            .map(|i| format!("{:.1}", 10.0 + 80.0 * i as f64 / (n - 1).max(1) as f64))
            .collect();
        let set = vec![format!("planner.depth_layers_m=[{}]", depths.join(", "))];
        let sc = shoal::scenario::load(&path, &set).expect("the bundled scenario");
        let job = shoal::plan::scenario_job(&sc).expect("a planner section");
        g.bench_function(format!("layers{n}"), |b| {
            b.iter(|| black_box(planner::plan(&job.map, &job.problem, PlannerKind::Dpc).iterations))
        });
    }
    g.finish();
}

criterion_group!(benches, dpc, threads, layers);
criterion_main!(benches);
