//! Exact-mode integration (model.md §3.8) on the 10,000-sphere reference packing, one thread.
//!
//! - `model_caps_10k/{exact,lattice4001}/<s>`: the caps of the capillary model (hemisphere caps,
//!   isolated bridges toroidal, ruptured ones dropped) integrated over every particle exactly and by the
//!   4001-point lattice: the integration part of one update, side by side.
//! - `hemisphere_caps_10k/<s>`: exact integration of the hemisphere caps of every pair with gap < 2r
//!   (no isolation test): the upper end of the work per update.
//!
//! Packing: `$UNSATDEM_PACKING`, else `tests/data/analysis/packing10k.csv`, the reference packing (skipped if absent).
//! Run: `cargo bench --bench capillary_exact`. Environment modes instead of criterion:
//! - `UNSATDEM_BENCH_ONCE=1` (or a suction in Pa): one update of each kind, timed once (for callgrind);
//! - `UNSATDEM_EXACT_ERRORS=1`: the lattice's force error against the exact mode (median, 90th
//!   percentile, max over particles) for P = 1001, 4001, 16001 at 20, 50, 100 kPa, as a markdown table.

// criterion_group! defines a public function without a doc comment.
#![allow(missing_docs)]

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use unsatdem::capillary::exact::Workspace;
use unsatdem::capillary::{
    Cap, Interfaces, Lattice, LatticeScratch, LineCap, NoToroidalRoot, interfaces,
    lattice_interface_in,
};
use unsatdem::geometry::{Packing, pairs_within, read_packing};

const GAMMA: f64 = 0.0728;
const SUCTIONS: [f64; 3] = [20e3, 50e3, 100e3];

/// Angle at A of the triangle with sides a = |AM|, b = |BM|, d = |AB| (model.md §3.1): atan2 of the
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

/// All caps in one array, particle by particle (`starts[i]..starts[i + 1]`).
struct CapSets {
    caps: Vec<Cap>,
    starts: Vec<usize>,
}

impl CapSets {
    fn of(&self, i: usize) -> &[Cap] {
        &self.caps[self.starts[i]..self.starts[i + 1]]
    }

    fn from_interfaces(ifs: &Interfaces) -> Self {
        let mut sets = Self {
            caps: Vec::new(),
            starts: vec![0],
        };
        for p in 0..ifs.particles() {
            sets.caps.extend_from_slice(ifs.caps(p));
            sets.starts.push(sets.caps.len());
        }
        sets
    }

    fn hemisphere(p: &Packing, suction: f64) -> Self {
        let r = 2.0 * GAMMA / suction;
        let mut caps = vec![Vec::new(); p.len()];
        for (i, j) in pairs_within(&p.centres, &p.radii, 2.0 * r).iter() {
            let (ri, rj) = (p.radii[i], p.radii[j]);
            let delta = p.centres[j] - p.centres[i];
            let d = delta.length();
            let axis: DVec3 = delta / d;
            let theta = angle_at_a(ri + r, rj + r, d);
            caps[i].push(Cap { axis, theta });
            let theta = angle_at_a(rj + r, ri + r, d);
            caps[j].push(Cap { axis: -axis, theta });
        }
        let mut starts = vec![0];
        for c in &caps {
            starts.push(starts.last().unwrap() + c.len());
        }
        Self {
            caps: caps.concat(),
            starts,
        }
    }

    fn describe(&self, label: &str) {
        let counts: Vec<usize> = self.starts.windows(2).map(|w| w[1] - w[0]).collect();
        let mean = counts.iter().sum::<usize>() as f64 / counts.len() as f64;
        let max = counts.iter().max().copied().unwrap_or(0);
        eprintln!("{label}: caps per particle mean {mean:.2}, max {max}");
    }
}

fn exact_update(ws: &mut Workspace, caps: &CapSets, radii: &[f64]) -> f64 {
    let mut acc = 0.0;
    for (i, r) in radii.iter().enumerate() {
        acc += ws.integrate(black_box(caps.of(i)), *r).area;
    }
    acc
}

fn lattice_update(
    scratch: &mut LatticeScratch,
    lattice: &Lattice,
    caps: &CapSets,
    radii: &[f64],
    suction: f64,
) -> f64 {
    let mut acc = 0.0;
    for (i, r) in radii.iter().enumerate() {
        let caps = black_box(caps.of(i));
        acc +=
            lattice_interface_in(scratch, lattice, caps, *r, suction, GAMMA, LineCap::Deepest).area;
    }
    acc
}

fn model_caps(p: &Packing, suction: f64) -> CapSets {
    let ifs = interfaces(&p.centres, &p.radii, suction, GAMMA, NoToroidalRoot::Drop).unwrap();
    CapSets::from_interfaces(&ifs)
}

fn packing_path() -> PathBuf {
    std::env::var_os("UNSATDEM_PACKING")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/data/analysis/packing10k.csv"
            ))
        })
}

/// CPU time of the calling thread (s), from the scheduler's statistics: unlike wall time it does not
/// grow when other jobs share the cores. None where /proc is not available.
fn thread_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(stat.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}

/// Wall and CPU time of `f`, in ms.
fn timed(f: impl FnOnce()) -> (f64, f64) {
    let (t, c) = (Instant::now(), thread_cpu_seconds());
    f();
    let cpu = c.zip(thread_cpu_seconds()).map_or(f64::NAN, |(a, b)| b - a);
    (t.elapsed().as_secs_f64() * 1e3, cpu * 1e3)
}

fn once(p: &Packing, only: Option<f64>) {
    let lattice = Lattice::new(4001);
    let mut scratch = LatticeScratch::new(&lattice);
    for s in SUCTIONS
        .into_iter()
        .filter(|&s| only.is_none_or(|v| v == s))
    {
        let model = model_caps(p, s);
        let hemi = CapSets::hemisphere(p, s);
        // Warm-up: first touch of the caps and of the workspace.
        let mut ws = Workspace::new();
        black_box(exact_update(&mut ws, &hemi, &p.radii));
        let te = timed(|| {
            black_box(exact_update(&mut ws, &model, &p.radii));
        });
        let tl = timed(|| {
            black_box(lattice_update(&mut scratch, &lattice, &model, &p.radii, s));
        });
        let th = timed(|| {
            black_box(exact_update(&mut ws, &hemi, &p.radii));
        });
        eprintln!(
            "{} kPa (wall / CPU ms): model caps exact {:.2} / {:.2}, lattice 4001 {:.2} / {:.2}; \
             hemisphere caps exact {:.2} / {:.2}",
            s / 1e3,
            te.0,
            te.1,
            tl.0,
            tl.1,
            th.0,
            th.1
        );
    }
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[k]
}

/// |F_lattice − F_exact| over particles with caps, in units of the model.md §8 force scale
/// s·π·R² + 2π·γ·R, and relative to |F_exact| where that is at least a tenth of the scale.
fn error_table(p: &Packing) {
    println!("| s (kPa) | P | |ΔF|/scale: median / 90 % / max | |ΔF|/|F|: median / 90 % / max |");
    println!("|---|---|---|---|");
    for s in SUCTIONS {
        let caps = model_caps(p, s);
        let mut ws = Workspace::new();
        let exact: Vec<DVec3> = (0..p.len())
            .map(|i| {
                let u = ws.integrate(caps.of(i), p.radii[i]);
                s * u.vector_area + GAMMA * u.tension
            })
            .collect();
        for n in [1001, 4001, 16001] {
            let lattice = Lattice::new(n);
            let mut scratch = LatticeScratch::new(&lattice);
            let (mut by_scale, mut by_force) = (Vec::new(), Vec::new());
            for i in (0..p.len()).filter(|&i| !caps.of(i).is_empty()) {
                let r = p.radii[i];
                let lat = lattice_interface_in(
                    &mut scratch,
                    &lattice,
                    caps.of(i),
                    r,
                    s,
                    GAMMA,
                    LineCap::Deepest,
                );
                let err = (lat.force - exact[i]).length();
                let scale =
                    s * std::f64::consts::PI * r * r + 2.0 * std::f64::consts::PI * GAMMA * r;
                by_scale.push(err / scale);
                if exact[i].length() >= 0.1 * scale {
                    by_force.push(err / exact[i].length());
                }
            }
            by_scale.sort_by(f64::total_cmp);
            by_force.sort_by(f64::total_cmp);
            let fmt = |v: &[f64]| {
                format!(
                    "{:.2e} / {:.2e} / {:.2e}",
                    percentile(v, 0.5),
                    percentile(v, 0.9),
                    v[v.len() - 1]
                )
            };
            println!(
                "| {} | {n} | {} | {} |",
                s / 1e3,
                fmt(&by_scale),
                fmt(&by_force)
            );
        }
    }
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
    if let Some(v) = std::env::var_os("UNSATDEM_BENCH_ONCE") {
        let only = v
            .to_str()
            .and_then(|v| v.parse().ok())
            .filter(|&v: &f64| v > 1.0);
        return once(&packing, only);
    }
    if std::env::var_os("UNSATDEM_EXACT_ERRORS").is_some() {
        return error_table(&packing);
    }
    let lattice = Lattice::new(4001);
    let mut scratch = LatticeScratch::new(&lattice);
    let mut ws = Workspace::new();
    let mut group = c.benchmark_group("model_caps_10k");
    group.sample_size(20);
    for s in SUCTIONS {
        let caps = model_caps(&packing, s);
        caps.describe(&format!("model caps at {} kPa", s / 1e3));
        group.bench_function(format!("exact/{}kPa", s / 1e3), |b| {
            b.iter(|| black_box(exact_update(&mut ws, &caps, &packing.radii)))
        });
        group.bench_function(format!("lattice4001/{}kPa", s / 1e3), |b| {
            b.iter(|| {
                black_box(lattice_update(
                    &mut scratch,
                    &lattice,
                    &caps,
                    &packing.radii,
                    s,
                ))
            })
        });
    }
    group.finish();
    let mut group = c.benchmark_group("hemisphere_caps_10k");
    group.sample_size(20);
    for s in SUCTIONS {
        let caps = CapSets::hemisphere(&packing, s);
        caps.describe(&format!("hemisphere caps at {} kPa", s / 1e3));
        group.bench_function(format!("{}kPa", s / 1e3), |b| {
            b.iter(|| black_box(exact_update(&mut ws, &caps, &packing.radii)))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // No plots: the summary plot of a group needs system fonts, which build machines may lack.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
