//! One full capillary update (neighbours, caps, isolation, toroidal bridges, lattice integration, model.md §3) on
//! a 1956-sphere part of the dense reference packing, P = 4001, at 20, 50 and 100 kPa.

// criterion_group! defines a public function without a doc comment.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::path::Path;
use unsatdem::capillary::{CapillaryModel, CapillaryOptions};
use unsatdem::geometry::read_packing;

fn update(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/capillary/packing2k.csv");
    let p = read_packing(&path).expect("bench packing");
    let model = CapillaryModel::new(CapillaryOptions::default()).unwrap();
    let mut g = c.benchmark_group("capillary_update_1956");
    g.sample_size(20);
    for s in [2e4, 5e4, 1e5] {
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("{}kPa", s / 1e3)),
            &s,
            |b, &s| b.iter(|| model.compute(&p.centres, &p.radii, s).unwrap()),
        );
    }
    g.finish();
}

criterion_group!(benches, update);
criterion_main!(benches);
