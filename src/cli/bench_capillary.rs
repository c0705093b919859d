//! `unsatdem bench --capillary`: the time of one full capillary update (neighbours, caps, isolation,
//! toroidal bridges, lattice classification and forces; model.md §9) on a packing, per suction and thread count.

use super::bench_cmd::process_cpu_seconds;
use anyhow::Context;
use std::path::Path;
use std::time::Instant;
use unsatdem::capillary::{CapillaryModel, CapillaryOptions, interfaces};
use unsatdem::geometry::read_packing;

/// Timed repetitions per case (after one untimed warm-up); the median is reported.
const REPEATS: usize = 7;

#[derive(serde::Serialize)]
struct Case {
    #[serde(serialize_with = "whole_as_integer")]
    suction_pa: f64,
    threads: usize,
    lattice: usize,
    particles: usize,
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

/// Time one full update of the packing at `packing` for every suction (Pa) × thread count, on a lattice of
/// `lattice` points; print a text table, or with `json` an array of objects.
pub fn run(
    packing: &Path,
    suctions: &[f64],
    threads: &[usize],
    lattice: usize,
    json: bool,
) -> anyhow::Result<()> {
    let pk = read_packing(packing)
        .with_context(|| format!("packing {}", packing.display()))
        .map_err(crate::cli::refuse)?;
    let opts = CapillaryOptions {
        lattice,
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
    let gamma = opts.surface_tension;
    let (c, r) = (&pk.centres[..], &pk.radii[..]);
    let mut cases = Vec::new();
    for &s in suctions {
        for &t in threads {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
            let (mut total, mut split, mut cpu) = (Vec::new(), Vec::new(), Vec::new());
            let mut caps = (0usize, 0usize, 0usize);
            pool.install(|| -> anyhow::Result<()> {
                for rep in 0..=REPEATS {
                    let c0 = process_cpu_seconds();
                    let t0 = Instant::now();
                    let ifs = interfaces(c, r, s, gamma, opts.no_toroidal_root)?;
                    let t1 = Instant::now();
                    let parts = model.integrate(&ifs, r, s)?;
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
                Ok(())
            })?;
            let secs = median(&mut total);
            let mut a: Vec<f64> = split.iter().map(|x| x.0).collect();
            let mut b: Vec<f64> = split.iter().map(|x| x.1).collect();
            if !json {
                let cpu_text = if cpu.is_empty() {
                    String::new()
                } else {
                    format!(", CPU {:.4} s", median(&mut cpu))
                };
                println!(
                    "suction {:>7.0} Pa  threads {t}  P {lattice}  particles {}: {:.4} s per update \
                     (median of {REPEATS}; interfaces {:.4} s, lattice {:.4} s{cpu_text}); bridges {}, \
                     caps per particle mean {:.2} max {}",
                    s,
                    r.len(),
                    secs,
                    median(&mut a),
                    median(&mut b),
                    caps.2,
                    caps.0 as f64 / r.len().max(1) as f64,
                    caps.1,
                );
            }
            cases.push(Case {
                suction_pa: s,
                threads: t,
                lattice,
                particles: r.len(),
                seconds_per_update: secs,
            });
        }
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&cases)?);
    }
    Ok(())
}
