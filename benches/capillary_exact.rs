//! Exact-mode integration (SPEC 3.6b) on the caps of the 10,000-sphere reference packing, one
//! thread: the time of `exact::integrate` over every particle, i.e. the integration part of one
//! capillary update, at 20, 50 and 100 kPa.
//!
//! The caps are the hemisphere caps (SPEC 3.1) of every pair with gap < 2r, built here so that the
//! bench needs nothing but the packing; the model replaces isolated bridges by smaller toroidal caps
//! or drops them, so this is the upper end of the work per update.
//!
//! Packing: `$UNSATDEM_PACKING`, else `../shared/reference/peers/packing10k.csv` (skipped if absent).
//! Run: `cargo bench --bench capillary_exact`. With `UNSATDEM_BENCH_ONCE=1` each suction is run
//! once, without criterion (for instruction counts under callgrind); `UNSATDEM_BENCH_ONCE=50000`
//! runs only that suction.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use unsatdem::capillary::Cap;
use unsatdem::capillary::exact::Workspace;
use unsatdem::geometry::{Packing, pairs_within, read_packing};

const GAMMA: f64 = 0.0728;

/// Angle at A of the triangle with sides a = |AM|, b = |BM|, d = |AB| (SPEC 3.1): atan2 of the
/// height (Kahan's Heron) over the cosine, never acos.
fn angle_at_a(a: f64, b: f64, d: f64) -> f64 {
    let mut s = [a, b, d];
    s.sort_by(|x, y| y.total_cmp(x));
    let [x, y, z] = s;
    let area4 = ((x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z)))
        .max(0.0)
        .sqrt();
    let h = 0.5 * area4 / d;
    let cos = (a * a + d * d - b * b) / (2.0 * d * a);
    (h / a).atan2(cos)
}

/// All caps in one array, particle by particle (`starts[i]..starts[i + 1]`), as a model holds them.
struct CapSets {
    caps: Vec<Cap>,
    starts: Vec<usize>,
}

impl CapSets {
    fn of(&self, i: usize) -> &[Cap] {
        &self.caps[self.starts[i]..self.starts[i + 1]]
    }
}

fn hemisphere_caps(p: &Packing, suction: f64) -> CapSets {
    let r = 2.0 * GAMMA / suction;
    let mut caps = vec![Vec::new(); p.len()];
    for (i, j) in pairs_within(&p.centres, &p.radii, 2.0 * r).iter() {
        let (ri, rj) = (p.radii[i], p.radii[j]);
        let delta = p.centres[j] - p.centres[i];
        let d = delta.length();
        let axis: DVec3 = delta / d;
        caps[i].push(Cap {
            axis,
            theta: angle_at_a(ri + r, rj + r, d),
        });
        caps[j].push(Cap {
            axis: -axis,
            theta: angle_at_a(rj + r, ri + r, d),
        });
    }
    let mut starts = vec![0];
    for c in &caps {
        starts.push(starts.last().unwrap() + c.len());
    }
    CapSets {
        caps: caps.concat(),
        starts,
    }
}

fn packing_path() -> PathBuf {
    std::env::var_os("UNSATDEM_PACKING")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/reference/peers/packing10k.csv"))
}

fn update(ws: &mut Workspace, caps: &CapSets, radii: &[f64]) -> f64 {
    let mut acc = 0.0;
    for (i, r) in radii.iter().enumerate() {
        acc += ws.integrate(black_box(caps.of(i)), *r).area;
    }
    acc
}

fn bench(c: &mut Criterion) {
    let path = packing_path();
    let Ok(packing) = read_packing(&path) else {
        eprintln!(
            "capillary_exact: packing {} not found, skipped",
            path.display()
        );
        return;
    };
    if let Some(once) = std::env::var_os("UNSATDEM_BENCH_ONCE") {
        // A value in Pa picks one suction.
        let only: Option<f64> = once
            .to_str()
            .and_then(|v| v.parse().ok())
            .filter(|&v| v > 1.0);
        for suction in [20e3, 50e3, 100e3] {
            if only.is_some_and(|v| v != suction) {
                continue;
            }
            let caps = hemisphere_caps(&packing, suction);
            let t = std::time::Instant::now();
            black_box(update(&mut Workspace::new(), &caps, &packing.radii));
            eprintln!("{} kPa: one update {:?}", suction / 1e3, t.elapsed());
        }
        return;
    }
    let mut group = c.benchmark_group("exact_integrate_10k");
    group.sample_size(20);
    for suction in [20e3, 50e3, 100e3] {
        let caps = hemisphere_caps(&packing, suction);
        let counts: Vec<usize> = caps.starts.windows(2).map(|w| w[1] - w[0]).collect();
        let mean = counts.iter().sum::<usize>() as f64 / counts.len() as f64;
        let max = counts.iter().max().copied().unwrap_or(0);
        eprintln!(
            "{} particles at {} kPa: caps per particle mean {mean:.2}, max {max}",
            packing.len(),
            suction / 1e3
        );
        let mut ws = Workspace::new();
        group.bench_function(format!("{}kPa", suction / 1e3), |b| {
            b.iter(|| black_box(update(&mut ws, &caps, &packing.radii)))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
