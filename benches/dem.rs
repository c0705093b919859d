//! Criterion benches of the DEM hot paths (model.md §9): the contact kernel (the pair pass of a step), a whole
//! step, and the neighbour rebuild, on 10,648 spheres in a dense jittered lattice with the reference
//! workload's stiffness, friction, damping and time step. The side-by-side figures against the peers come
//! from `unsatdem bench` (see BENCHMARKS.md); these benches track the pieces from commit to commit.

// criterion_group! defines a public function without a doc comment.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use unsatdem::dem::{ContactLaw, Global, Particles, WallControl, WallLaw, Walls, World};

/// Lattice cells per side: 22³ = 10,648 spheres, close to the reference 10,000.
const SIDE: usize = 22;
/// Lattice spacing (m), about the mean diameter of the reference packing.
const SPACING: f64 = 2.3e-5;

/// A dense packing: spheres on a cubic lattice, jittered, with radii such that about two thirds of the
/// nearest-neighbour pairs overlap (the reference packing has 2.1 contacts and 3.7 Verlet pairs per
/// sphere); random small velocities and spins, then a few steps so that contacts carry tangential history.
fn world() -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut pos = Vec::new();
    let mut radius = Vec::new();
    for z in 0..SIDE {
        for y in 0..SIDE {
            for x in 0..SIDE {
                let jitter = DVec3::new(
                    rng.random_range(-0.03..0.03),
                    rng.random_range(-0.03..0.03),
                    rng.random_range(-0.03..0.03),
                );
                pos.push((DVec3::new(x as f64, y as f64, z as f64) + 0.5 + jitter) * SPACING);
                radius.push(rng.random_range(0.48..0.54) * SPACING);
            }
        }
    }
    let mut p = Particles::new(pos, radius, 2.71e9);
    for (v, w) in p.vel.iter_mut().zip(&mut p.omega) {
        *v = DVec3::new(rng.random(), rng.random(), rng.random()) * 1e-5;
        *w = DVec3::new(rng.random(), rng.random(), rng.random()) * 0.5;
    }
    let box_side = SIDE as f64 * SPACING;
    let mut walls = Walls::new(DVec3::ZERO, DVec3::splat(box_side), 1725.0, 1e-9);
    walls.control = [
        WallControl::Fixed,
        WallControl::Fixed,
        WallControl::Velocity { lo: 0.0, hi: 5e-5 },
    ];
    let law = ContactLaw::Global(Global {
        kn: 1725.0,
        kt: 1150.0,
        friction: 0.5,
        gamma_n: 2800.0,
        gamma_t: 2800.0,
    });
    let wall_law = WallLaw {
        kn_over_r: 0.0,
        kn: 1725.0,
    };
    let mut w = World::new(p, walls, law, wall_law, 5.9e-6, 0.0, 2e-6);
    w.run(20).expect("settling steps");
    w.monitor = false;
    w
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}

fn contact_kernel(c: &mut Criterion) {
    let mut w = world();
    let one = pool(1);
    c.bench_function("pair pass (contact kernel), 10648 spheres, 1 thread", |b| {
        one.install(|| b.iter(|| black_box(&mut w).contact_pass()))
    });
}

fn step(c: &mut Criterion) {
    for threads in [1, 2] {
        let mut w = world();
        let p = pool(threads);
        c.bench_function(&format!("step, 10648 spheres, {threads} thread(s)"), |b| {
            p.install(|| b.iter(|| black_box(&mut w).step().expect("step")))
        });
    }
}

fn rebuild(c: &mut Criterion) {
    let w = world();
    let mut contacts = w.contacts.clone();
    let one = pool(1);
    c.bench_function("neighbour rebuild, 10648 spheres, 1 thread", |b| {
        one.install(|| {
            b.iter(|| {
                contacts.rebuild(black_box(&w.particles.pos), &w.particles.radius);
            })
        })
    });
}

criterion_group! {
    name = benches;
    // The project's plotters build has no fonts for criterion's charts: text reports only.
    config = Criterion::default().without_plots();
    targets = contact_kernel, step, rebuild
}
criterion_main!(benches);
