//! The peak memory of a run, estimated from its scenario and the size of its sample before anything is
//! allocated (model.md §9), so that `check`, `run`, campaigns and the Python package can refuse a run that
//! would not fit instead of dying in an allocation.
//!
//! The estimate is the sum of four terms (bytes; n particles, P Verlet pairs per particle):
//! - the process: code, thread stacks and allocator arenas of a run of a few grains, measured;
//! - the DEM: the particles (5 vectors × 24 B + 4 scalars × 8 B), the per-particle contact arrays
//!   (reference positions 24 B, row sums 64 B, two row indices 8 B) and the Verlet pairs (history 56 B,
//!   output 48 B, slot, owner and ends 16 B), with P = 4 for a dense sample; plus two serialised copies of
//!   the state (180 B per particle and 56 B per pair): a checkpoint being encoded, or the old list beside the
//!   new one while the Verlet list is rebuilt, or a snapshot;
//! - the capillary model, when a stage has a suction: its lattice (84 B per point while it is built:
//!   points, order, sorted points, coordinates and index) and 3 KB per particle (an update's candidate
//!   pairs, caps, bridges and results, the forces held between updates), measured;
//! - the pore-morphology grid, when Sr is computed (`pm.enabled`, a triaxial or desaturation stage and a
//!   suction): the terms of `pore::memory_estimate_for` (9.5 B per voxel, 12 B per surface sample) at the
//!   voxel the run will use, on the box of a prepared sample, without that bound's allowance for a surface
//!   index of a quarter of the voxels.
//!
//! BENCHMARKS.md compares the estimate with the measured peak resident memory of the demo's runs and of a
//! 10,000-grain run (tests/reliability/resources.rs keeps those figures and checks the 30 % bound).

use crate::scenario::{Scenario, Stage};
use serde::Serialize;
use std::path::Path;

/// Resident memory of the process before its sample is built (code, stacks, arenas), measured on a run of
/// 20 grains (BENCHMARKS.md).
const PROCESS_BYTES: u64 = 7 << 20;
/// Verlet pairs per particle in a dense sample (3.4 in the demo's prepared sample), rounded up.
const PAIRS_PER_PARTICLE: u64 = 4;
/// The DEM's arrays per particle: particles 152 B, contact rows 96 B.
const DEM_PER_PARTICLE: u64 = 152 + 96;
/// The DEM's arrays per Verlet pair: history, output, slot, owner, ends.
const DEM_PER_PAIR: u64 = 56 + 48 + 16;
/// One serialised copy of the state: per particle and per pair.
const COPY_PER_PARTICLE: u64 = 180;
/// One serialised copy of the state, per Verlet pair.
const COPY_PER_PAIR: u64 = 56;
/// Copies of the state that may coexist with the world (see the module docs).
const COPIES: u64 = 2;
/// The capillary model per particle: an update's short-lived vectors (about 2 KB, BENCHMARKS.md), the
/// forces and torques it holds between updates and the allocator's slack; 3.1 KB measured above the DEM
/// in the 10,000-grain run of BENCHMARKS.md.
const CAPILLARY_PER_PARTICLE: u64 = 3072;
/// The capillary lattice while it is built, per point.
const LATTICE_PER_POINT: u64 = 84;
/// Porosity assumed for the box of a sample that is prepared in the same run (a dense silt: 0.36–0.42).
const PREPARED_POROSITY: f64 = 0.42;

/// What a run's sample is, as far as its memory goes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampleSize {
    /// Number of spheres.
    pub particles: u64,
    /// Smallest radius (m), which sets the default voxel of the pore morphology.
    pub r_min: f64,
    /// Volume of the solids (m³).
    pub solid_volume: f64,
    /// Volume of the box when the sample is already prepared (a packing or an earlier run), in m³;
    /// `None` for a generated cloud, whose prepared box is estimated.
    pub box_volume: Option<f64>,
}

impl SampleSize {
    /// The generated sample of `s`: `sample.n` spheres drawn from `sample.psd`.
    pub fn generated(s: &Scenario) -> Self {
        let psd: Vec<(f64, f64)> = s.sample.psd.iter().map(|(d, p)| (d.0, *p)).collect();
        // The mean d³ of the number distribution, by its quantiles (no sample is drawn).
        const K: usize = 512;
        let mean_d3 = (0..K)
            .map(|k| {
                crate::lab::generate::number_quantile(&psd, (k as f64 + 0.5) / K as f64).powi(3)
            })
            .sum::<f64>()
            / K as f64;
        let d_min = psd.first().map_or(0.0, |p| p.0);
        Self {
            particles: s.sample.n as u64,
            r_min: 0.5 * d_min,
            solid_volume: s.sample.n as f64 * std::f64::consts::PI / 6.0 * mean_d3,
            box_volume: None,
        }
    }

    /// The sample of scenario `s` (paths relative to `base`): an earlier run's (from its summary.json), a
    /// packing file's, or the generated cloud's.
    pub fn of(s: &Scenario, base: &Path) -> Result<Self, String> {
        if let Some(from) = &s.sample.from {
            return Self::of_run(&base.join(from))
                .map_err(|e| format!("sample.from = {from:?}: {e}"));
        }
        if let Some(file) = &s.sample.packing {
            let p = crate::geometry::read_packing(&base.join(file))
                .map_err(|e| format!("sample.packing = {file:?}: {e}"))?;
            let solid = p
                .radii
                .iter()
                .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
                .sum();
            return Ok(Self {
                particles: p.radii.len() as u64,
                r_min: p.radii.iter().copied().fold(f64::INFINITY, f64::min),
                solid_volume: solid,
                box_volume: p.bounds.map(|b| {
                    let e = b.hi - b.lo;
                    e.x * e.y * e.z
                }),
            });
        }
        Ok(Self::generated(s))
    }

    /// The final state of the run in folder `dir`, from the particle count, radius range, box and
    /// porosity its summary.json records.
    fn of_run(dir: &Path) -> Result<Self, String> {
        let path = dir.join("summary.json");
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let num = |p: &str| v.pointer(p).and_then(serde_json::Value::as_f64);
        let bad = || format!("{}: no particle count, radius range or box", path.display());
        let particles = v["particles"].as_u64().ok_or_else(bad)?;
        let r_min = num("/radius_range_m/0").ok_or_else(bad)?;
        let mut volume = 1.0;
        for a in 0..3 {
            let lo = num(&format!("/box/lo/{a}")).ok_or_else(bad)?;
            let hi = num(&format!("/box/hi/{a}")).ok_or_else(bad)?;
            volume *= hi - lo;
        }
        let porosity = num("/final/porosity").unwrap_or(PREPARED_POROSITY);
        Ok(Self {
            particles,
            r_min,
            solid_volume: volume * (1.0 - porosity),
            box_volume: Some(volume),
        })
    }
}

/// The terms of a run's peak memory (bytes), see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MemoryEstimate {
    /// Spheres of the sample.
    pub particles: u64,
    /// The process without its sample.
    pub process: u64,
    /// The DEM world and the copies of its state.
    pub dem: u64,
    /// The capillary model (0 when no stage has a suction).
    pub capillary: u64,
    /// The pore-morphology grid (0 when Sr is not computed).
    pub pm: u64,
    /// Voxels of that grid.
    pub pm_voxels: u64,
    /// The estimated peak: the sum of the terms.
    pub total: u64,
}

fn has_suction(s: &Scenario) -> bool {
    s.capillary.suction.0 > 0.0
        || s.stages.iter().any(|st| match st {
            Stage::Triaxial(t) => t.suction.0 > 0.0,
            Stage::Desaturation(d) => d.suctions.iter().any(|x| x.0 > 0.0),
            _ => false,
        })
}

fn computes_sr(s: &Scenario) -> bool {
    s.pm.enabled
        && s.stages
            .iter()
            .any(|st| matches!(st, Stage::Triaxial(_) | Stage::Desaturation(_)))
}

/// The peak memory of scenario `s` run on `sample`: pure arithmetic, in saturating integers, so that
/// absurd sizes (`n = 1e9`, a lattice of 10⁹ points) give an absurd estimate instead of an overflow.
pub fn estimate(s: &Scenario, sample: &SampleSize) -> MemoryEstimate {
    let n = sample.particles;
    let per_particle = DEM_PER_PARTICLE
        + PAIRS_PER_PARTICLE * DEM_PER_PAIR
        + COPIES * (COPY_PER_PARTICLE + PAIRS_PER_PARTICLE * COPY_PER_PAIR);
    let dem = n.saturating_mul(per_particle);
    let capillary = if has_suction(s) {
        n.saturating_mul(CAPILLARY_PER_PARTICLE)
            .saturating_add((s.capillary.lattice as u64).saturating_mul(LATTICE_PER_POINT))
    } else {
        0
    };
    let (pm, pm_voxels) = if computes_sr(s) && has_suction(s) {
        pm_grid(s, sample)
    } else {
        (0, 0)
    };
    MemoryEstimate {
        particles: n,
        process: PROCESS_BYTES,
        dem,
        capillary,
        pm,
        pm_voxels,
        total: PROCESS_BYTES
            .saturating_add(dem)
            .saturating_add(capillary)
            .saturating_add(pm),
    }
}

/// The pore-morphology bound (bytes, voxels) on a cube of the sample's prepared box at the run's voxel.
fn pm_grid(s: &Scenario, sample: &SampleSize) -> (u64, u64) {
    let volume = sample
        .box_volume
        .unwrap_or(sample.solid_volume / (1.0 - PREPARED_POROSITY));
    // model.md §4: the default voxel is R_min/6.
    let h = s.pm.voxel.map_or(sample.r_min / 6.0, |v| v.0);
    if !(h > 0.0 && volume > 0.0) {
        return (0, 0);
    }
    let side = (volume.cbrt() / h).round().max(1.0);
    let voxels = side.powi(3);
    if !voxels.is_finite() || voxels > 1e18 {
        return (u64::MAX, u64::MAX);
    }
    let voxels = voxels as u64;
    let face = (side * side) as u64;
    // The terms of pore::memory_estimate_for, without its list of radii: voxel arrays, the fill's
    // frontier, and per sphere its surface samples (4πr²/h², taken at the mean radius of the solid volume:
    // r² ≤ (r³)^(2/3) on average) and its per-step areas. That bound also counts a surface index of up to
    // a quarter of the voxels, which is what makes it an upper bound (1.6 × the measured peak of the
    // 1.27e8-voxel drainage in BENCHMARKS.md); the index holds about the surface samples, already counted.
    let mean_r3 =
        sample.solid_volume / (sample.particles.max(1) as f64 * 4.0 / 3.0 * std::f64::consts::PI);
    let samples_per_sphere =
        (4.0 * std::f64::consts::PI * mean_r3.powf(2.0 / 3.0) / (h * h)).ceil();
    let samples = (sample.particles as f64 * samples_per_sphere.max(101.0)) as u64;
    let bytes = voxels
        .saturating_mul(9)
        .saturating_add(voxels / 2)
        .saturating_add(samples.saturating_mul(12))
        .saturating_add(face.saturating_mul(24))
        .saturating_add(sample.particles.saturating_mul(44));
    (bytes, voxels)
}

/// Refuse `est` above `limit` bytes: the message gives the terms and a hint.
pub fn check(est: &MemoryEstimate, limit: u64) -> Result<(), String> {
    if est.total <= limit {
        return Ok(());
    }
    let gb = |b: u64| b as f64 / 1e9;
    let mut hint = Vec::new();
    if est.dem > limit / 2 {
        hint.push("fewer particles (sample.n)");
    }
    if est.capillary > limit / 2 {
        hint.push("a smaller capillary.lattice");
    }
    if est.pm > limit / 2 {
        hint.push("a larger pm.voxel, or pm.enabled = false");
    }
    hint.push("or a larger --max-memory if the machine has it");
    Err(format!(
        "estimated peak memory {:.3} GB (DEM {:.3} GB for {} particles, capillary model {:.3} GB, pore \
         morphology {:.3} GB for {} voxels) exceeds --max-memory {:.3} GB; use {}",
        gb(est.total),
        gb(est.dem),
        est.particles,
        gb(est.capillary),
        gb(est.pm),
        est.pm_voxels,
        gb(limit),
        hint.join(", ")
    ))
}

/// Bytes from a size with its unit: `8GB`, `512MiB`, `1.5 GB`, `4096` (B, kB, MB, GB, TB, KiB, MiB, GiB,
/// TiB; decimal and binary prefixes as written).
pub fn parse_bytes(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let factor = match unit.trim() {
        "" | "B" => 1.0,
        "kB" | "KB" | "k" | "K" => 1e3,
        "MB" | "M" => 1e6,
        "GB" | "G" => 1e9,
        "TB" | "T" => 1e12,
        "KiB" => 1024.0,
        "MiB" => 1024f64.powi(2),
        "GiB" => 1024f64.powi(3),
        "TiB" => 1024f64.powi(4),
        u => {
            return Err(format!(
                "unknown unit `{u}` (B, kB, MB, GB, TB, KiB, MiB, GiB, TiB)"
            ));
        }
    };
    let v: f64 = num.parse().map_err(|_| "not a number".to_string())?;
    if !(v.is_finite() && v > 0.0) {
        return Err("must be positive".into());
    }
    Ok((v * factor).min(u64::MAX as f64) as u64)
}

/// The memory available to a new process (MemAvailable of /proc/meminfo), if the system says.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_their_units() {
        assert_eq!(parse_bytes("8GB"), Ok(8_000_000_000));
        assert_eq!(parse_bytes("512MiB"), Ok(512 << 20));
        assert_eq!(parse_bytes(" 1.5 GB"), Ok(1_500_000_000));
        assert!(parse_bytes("0GB").is_err());
        assert!(parse_bytes("8 parsecs").unwrap_err().contains("unit"));
    }

    #[test]
    fn absurd_sizes_saturate_instead_of_overflowing() {
        let mut s = Scenario::default();
        s.sample.n = usize::MAX;
        s.capillary.lattice = usize::MAX;
        s.capillary.suction = crate::units::Pressure(1e3);
        let e = estimate(&s, &SampleSize::generated(&s));
        assert_eq!(e.total, u64::MAX);
        assert!(check(&e, 1 << 30).unwrap_err().contains("sample.n"));
    }
}
