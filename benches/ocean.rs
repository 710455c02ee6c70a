//! The ocean's table (issue 27, item 4): transmission loss, first arrival and delay spread
//! over (source depth, receiver depth, range) for a 5 km × 200 m box at 25 kHz (the bundled
//! summer profile), built on every core; and one lookup.
//!
//! cargo bench --bench ocean

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use shoal::acoustic::ocean::table::Table;

fn ocean(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("channel-models/ocean-summer.toml");
    let mut cfg =
        shoal::scenario::Config::new(shoal::scenario::SourceFile::load(&path).unwrap(), &[]).unwrap();
    let o = shoal::scenario::ocean::read(&mut cfg, "ocean").unwrap();
    let mut g = c.benchmark_group("ocean");
    g.sample_size(10);
    g.bench_function("table_summer_5km_200m_25khz", |b| {
        b.iter(|| black_box(Table::build(&o, 25_000.0, 5_000.0).tl_db.len()))
    });
    let t = Table::build(&o, 25_000.0, 5_000.0);
    g.bench_function("path_lookup", |b| {
        b.iter(|| black_box(t.path(black_box(17.0), black_box(63.0), black_box(2345.0))))
    });
    g.finish();
}

criterion_group!(benches, ocean);
criterion_main!(benches);
