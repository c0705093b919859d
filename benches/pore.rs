//! Pore-morphology benchmarks (model.md §9): whole drainage curves over the 18 suctions of the PoreSpy reference
//! on its dense packing (open faces, no access and six inlet faces) at 1 and 0.5 µm, and the exact
//! distance transform alone. The side-by-side comparison with PoreSpy is `scripts/porespy_bench.py`; the
//! 10,000-sphere curve is timed with the `pm` command (see BENCHMARKS.md).

// criterion_group! defines a public function without a doc comment.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use std::hint::black_box;
use std::path::PathBuf;
use unsatdem::geometry::{Aabb, Packing, read_packing};
use unsatdem::pore::raw::{edt_sq, voxelize};
use unsatdem::pore::{Access, FaceBoundary, Grid, PmOptions, drainage_curve};

const SUCTIONS: [f64; 18] = [
    1e3, 2e3, 5e3, 10e3, 15e3, 20e3, 25e3, 30e3, 33e3, 40e3, 50e3, 60e3, 70e3, 80e3, 90e3, 100e3,
    200e3, 500e3,
];

fn dense() -> (Packing, Aabb) {
    let p = read_packing(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/pore/dense_box.csv"),
    )
    .unwrap();
    (p, Aabb::new(DVec3::ZERO, DVec3::splat(158e-6)))
}

fn curves(c: &mut Criterion) {
    let (p, b) = dense();
    let mut g = c.benchmark_group("pm_curve_dense");
    g.sample_size(10);
    for (h, tag) in [(1e-6, "1um"), (0.5e-6, "0.5um")] {
        for (access, mode) in [
            (Access::None, "noaccess"),
            (Access::Faces([true; 6]), "in6"),
        ] {
            let mut opts = PmOptions::new(h);
            opts.walls = FaceBoundary::Open;
            opts.access = access;
            g.bench_function(format!("{tag}_{mode}"), |bch| {
                bch.iter(|| black_box(drainage_curve(&p, &b, &SUCTIONS, 0.0728, &opts).unwrap()))
            });
        }
    }
    g.finish();
}

fn edt(c: &mut Criterion) {
    let (p, b) = dense();
    let grid = Grid::over(&b, 0.5e-6);
    let map = voxelize(&grid, &p.centres, &p.radii);
    let mut g = c.benchmark_group("edt_dense");
    g.sample_size(10);
    g.bench_function("0.5um_31.6M_voxels", |bch| {
        bch.iter(|| black_box(edt_sq(&map, &grid, [false; 6])))
    });
    g.finish();
}

criterion_group!(benches, curves, edt);
criterion_main!(benches);
