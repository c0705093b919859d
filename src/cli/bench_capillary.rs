//! `unsatdem bench --capillary`: the time of one full capillary update (neighbours, caps, isolation,
//! toroidal bridges, lattice classification and forces; model.md §9) on a packing, per suction and thread count.

use super::bench_cmd::process_cpu_seconds;
use anyhow::Context;
use std::path::Path;
use std::time::Instant;
use unsatdem::capillary::{CapillaryModel, CapillaryOptions, Pendular};
use unsatdem::geometry::{Packing, read_packing};

/// Timed repetitions per case (after one untimed warm-up); the median is reported.
const REPEATS: usize = 7;

#[derive(serde::Serialize)]
struct Case {
    #[serde(serialize_with = "whole_as_integer")]
    suction_pa: f64,
    threads: usize,
    lattice: usize,
    particles: usize,
    /// How isolated bridges are recomputed (`toroidal`, `young_laplace`, `hemisphere`).
    pendular: &'static str,
    seconds_per_update: f64,
}

/// A whole number of pascals as a JSON integer (`50000`, as issue 3 writes it, which strict readers such as
/// integer fields accept), any other value as a float.
fn whole_as_integer<S: serde::Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.fract() == 0.0 && v.abs() < 9.0e15 {
        s.serialize_i64(*v as i64)
    } else {
        s.serialize_f64(*v)
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The timings of the repeated updates of one case.
struct Timings {
    /// Seconds of each update.
    total: Vec<f64>,
    /// Seconds of the interfaces and of the lattice part of each update.
    split: Vec<(f64, f64)>,
    /// Process CPU seconds of each update, where the platform tells them.
    cpu: Vec<f64>,
    /// Caps in all, the most caps of one particle, and the bridges.
    caps: (usize, usize, usize),
}

/// Time `REPEATS` full updates at `suction` (after one untimed warm-up) in the current rayon pool.
fn time_updates(model: &CapillaryModel, pk: &Packing, suction: f64) -> anyhow::Result<Timings> {
    let (c, r) = (&pk.centres[..], &pk.radii[..]);
    let (mut total, mut split, mut cpu) = (Vec::new(), Vec::new(), Vec::new());
    let mut caps = (0usize, 0usize, 0usize);
    for rep in 0..=REPEATS {
        let c0 = process_cpu_seconds();
        let t0 = Instant::now();
        let ifs = model.interfaces(c, r, suction)?;
        let t1 = Instant::now();
        let parts = model.integrate(&ifs, r, suction)?;
        let t2 = Instant::now();
        let c2 = process_cpu_seconds();
        if rep == 0 {
            let max = parts.iter().map(|p| p.n_caps as usize).max().unwrap_or(0);
            caps = (ifs.total_caps(), max, ifs.bridges.len());
            continue;
        }
        if let (Some(a), Some(b)) = (c0, c2) {
            cpu.push(b - a);
        }
        total.push((t2 - t0).as_secs_f64());
        split.push(((t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64()));
    }
    Ok(Timings {
        total,
        split,
        cpu,
        caps,
    })
}

impl Timings {
    /// One line of the text table; `secs` is the median update.
    fn print(&mut self, suction: f64, t: usize, lattice: usize, particles: usize, secs: f64) {
        let mut a: Vec<f64> = self.split.iter().map(|x| x.0).collect();
        let mut b: Vec<f64> = self.split.iter().map(|x| x.1).collect();
        let cpu_text = if self.cpu.is_empty() {
            String::new()
        } else {
            format!(", CPU {:.4} s", median(&mut self.cpu))
        };
        let caps = self.caps;
        println!(
            "suction {:>7.0} Pa  threads {t}  P {lattice}  particles {}: {:.4} s per update \
             (median of {REPEATS}; interfaces {:.4} s, lattice {:.4} s{cpu_text}); bridges {}, \
             caps per particle mean {:.2} max {}",
            suction,
            particles,
            secs,
            median(&mut a),
            median(&mut b),
            caps.2,
            caps.0 as f64 / particles.max(1) as f64,
            caps.1,
        );
    }
}

/// The pendular model named `name` (`toroidal`, `young_laplace`, `hemisphere`).
pub fn pendular_named(name: &str) -> anyhow::Result<Pendular> {
    [
        Pendular::Toroidal,
        Pendular::YoungLaplace,
        Pendular::Hemisphere,
    ]
    .into_iter()
    .find(|p| p.name() == name)
    .ok_or_else(|| {
        crate::cli::refuse(format!(
            "pendular {name:?}: must be toroidal, young_laplace or hemisphere"
        ))
    })
}

/// Time one full update of the packing at `packing` for every suction (Pa) × thread count, on a lattice of
/// `lattice` points, isolated bridges recomputed with `pendular` (the Young–Laplace table is built in the
/// untimed warm-up); print a text table, or with `json` an array of objects.
pub fn run(
    packing: &Path,
    suctions: &[f64],
    threads: &[usize],
    (lattice, pendular): (usize, Pendular),
    json: bool,
) -> anyhow::Result<()> {
    let pk = read_packing(packing)
        .with_context(|| format!("packing {}", packing.display()))
        .map_err(crate::cli::refuse)?;
    let opts = CapillaryOptions {
        lattice,
        pendular,
        ..CapillaryOptions::default()
    };
    let model = CapillaryModel::new(opts).map_err(crate::cli::refuse)?;
    if let Some(s) = suctions.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
        return Err(crate::cli::refuse(format!(
            "suction {s} Pa: must be finite and >= 0"
        )));
    }
    if threads.contains(&0) {
        return Err(crate::cli::refuse("threads: 0 is not a thread count"));
    }
    let mut cases = Vec::new();
    for &suction in suctions {
        for &t in threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let mut times = pool.install(|| time_updates(&model, &pk, suction))?;
            let secs = median(&mut times.total);
            if !json {
                times.print(suction, t, lattice, pk.radii.len(), secs);
            }
            cases.push(Case {
                suction_pa: suction,
                threads: t,
                lattice,
                particles: pk.radii.len(),
                pendular: pendular.name(),
                seconds_per_update: secs,
            });
        }
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&cases)?);
    }
    Ok(())
}
