//! The ocean (issue 27, item 4): building the table of transmission loss, first arrival and
//! delay spread over (source depth, receiver depth, range) for a 5 km × 200 m box at 25 kHz
//! (the bundled summer profile) on every core, one lookup in it, and a network-only run of
//! 1,000 nodes (bench-uan-200's setup, `scenarios/ocean-summer-swarm.toml` at 1,000 nodes
//! for 60 s) through the rays against the same run on straight lines, the table built before;
//! the Munk ocean's table over 5 km at 25 kHz;
//! and the table of a CTD cast of 10 points against one of 10,000 points of the same
//! thermocline (issue 47: the fine cast is traced as its shape needs, `Profile::simplified`).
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
    // The Munk ocean's table (channel-models/ocean-munk.toml) over 5 km of range and its
    // whole 5000 m of water, at 25 kHz (issue 48's bound: 1 s).
    let munk = {
        let cfg = shoal::scenario::SourceFile::load(&root.join("channel-models/ocean-munk.toml")).unwrap();
        shoal::scenario::ocean::read(&mut shoal::scenario::Config::new(cfg, &[]).unwrap(), "ocean").unwrap()
    };
    g.bench_function("table_munk_5km_5000m_25khz", |b| {
        b.iter(|| black_box(Table::build(&munk, 25_000.0, 5_000.0, 5_000.0).tl_db.len()))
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
    // Fifty nodes over the ridge (a grid bathymetry: each link traced over the section under
    // it, its rows built in the run, as every run builds them) against the same nodes over
    // the flat summer ocean (its table built before) and on straight lines.
    for (name, set) in [
        ("ridge_rows_nodes_50_600s", None),
        (
            "ridge_flat_nodes_50_600s",
            Some("channel.file=\"../channel-models/ocean-summer.toml\""),
        ),
        ("ridge_thorp_nodes_50_600s", Some("channel.propagation=\"thorp\"")),
    ] {
        let set: Vec<String> = set.into_iter().map(String::from).collect();
        let sc = shoal::scenario::load(&root.join("scenarios/ocean-ridge-swarm.toml"), &set).unwrap();
        shoal::sim::run(&sc, &mut NullSink);
        g.bench_function(name, |b| {
            b.iter(|| black_box(shoal::sim::run(&sc, &mut NullSink).summary.events))
        });
    }
    for n in [10, 10_000] {
        let o = cast(n);
        g.bench_function(format!("table_cast_{n}_points_5km_100m"), |b| {
            b.iter(|| black_box(Table::build(&o, 25_000.0, 5_000.0, 100.0).tl_db.len()))
        });
    }
    g.finish();
}

/// An ocean of 100 m whose profile is a CTD cast of `n` points (°C, psu) through a
/// thermocline (tanh), with 0.002 °C of sensor noise when fine, as the scenario reader takes it.
fn cast(n: usize) -> shoal::acoustic::ocean::Ocean {
    let rows: Vec<String> = (0..n)
        .map(|i| {
            let z = 100.0 * i as f64 / (n - 1) as f64;
            let noise = if n > 10 {
                0.002 * (((i * 7919) % 13) as f64 / 6.0 - 1.0)
            } else {
                0.0
            };
            format!(
                "[{z:.6}, {:.5}, 35.0]",
                16.0 - 4.0 * ((z - 30.0) / 10.0).tanh() + noise
            )
        })
        .collect();
    let text = format!(
        "[ocean]\ndepth_m = 100.0\nsound_speed = [{}]\nbottom = {{ sound_speed_mps = 1600.0, density_kg_m3 = 1600.0 }}\n",
        rows.join(", ")
    );
    let file = shoal::scenario::SourceFile::parse(Path::new("cast.toml"), text).unwrap();
    shoal::scenario::ocean::read(&mut shoal::scenario::Config::new(file, &[]).unwrap(), "ocean").unwrap()
}

criterion_group!(benches, ocean);
criterion_main!(benches);
