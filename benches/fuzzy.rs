//! Evaluations per second of the baselines' fuzzy controller (single thread), on the baselines' inputs:
//! the first 10 000 of their 100 000 rows, shipped in `tests/data/peers/fuzzy_inputs_first10000.csv`
//! (see `tests/data/README.md`).
#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;
use std::path::Path;

use animat::driver::bench::{fuzzy_inputs, peer_controller};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn fuzzy(c: &mut Criterion) {
    let sys = peer_controller().unwrap();
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/peers/fuzzy_inputs_first10000.csv");
    // Read the file itself: `fuzzy_inputs` would silently generate rows for a missing path.
    assert!(path.exists(), "{} is missing", path.display());
    let (rows, _) = fuzzy_inputs(&sys, Some(&path)).unwrap();
    assert_eq!(rows.len(), 10_000, "{}", path.display());
    let rows = &rows[..];
    let mut g = c.benchmark_group("fuzzy-peer");
    g.throughput(Throughput::Elements(rows.len() as u64));
    for tolerance in [0.0, animat::fuzzy::FUZZYLITE_TOLERANCE] {
        let mut s = sys.clone();
        s.tolerance = tolerance;
        let mut e = s.engine().unwrap();
        let mut out = [0.0];
        let id = if tolerance == 0.0 {
            "plain"
        } else {
            "fuzzylite-compatible"
        };
        g.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for r in rows {
                    e.eval(r, &mut out).unwrap();
                    acc += out[0];
                }
                black_box(acc)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, fuzzy);
criterion_main!(benches);
