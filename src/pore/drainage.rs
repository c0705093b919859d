//! [`drainage_curve`]: validation, set-up (voxels, distance map, surface samples), the drainage steps and
//! the van Genuchten fit, assembled into a [`PmCurve`].

use super::area::{Samples, sample_surfaces};
use super::bits::BitGrid;
use super::edt::{MAX_DIM, edt_sq};
use super::grid::Grid;
use super::opening::opening_gas;
use super::stats::{StepCounts, SurfaceIndex, liquid_in_levels, step_counts};
use super::thickness::paint_levels;
use super::van_genuchten::{fit_van_genuchten, vg_saturation};
use super::voxel::{SOLID, voxelize};
use super::vti::{PHASE_GAS, PHASE_LIQUID, PHASE_SOLID, write_phase_vti};
use super::{
    Access, FaceBoundary, MemoryEstimate, Opening, PmCurve, PmError, PmOptions, PmStep, VgFit,
    memory_estimate,
};
use crate::geometry::{Aabb, Packing};
use rayon::prelude::*;
use std::time::Instant;

/// Most suction steps of one curve (levels are stored in one byte).
pub const MAX_STEPS: usize = 240;
/// Support suctions added for the fit when a requested suction is beyond the resolution...
const SUPPORT: usize = 8;
/// ...and fewer requested suctions than this are resolved.
const MIN_RESOLVED: usize = 6;

pub(super) fn invalid(field: &'static str, value: impl std::fmt::Display, reason: &str) -> PmError {
    PmError::Invalid {
        field,
        value: value.to_string(),
        reason: reason.to_string(),
    }
}

/// Check every input before any work.
pub(super) fn validate(
    packing: &Packing,
    bounds: &Aabb,
    suctions: &[f64],
    gamma: f64,
    opts: &PmOptions,
) -> Result<(), PmError> {
    let h = opts.voxel;
    if !(h.is_finite() && h > 0.0) {
        return Err(invalid("voxel", h, "must be a positive length"));
    }
    let finite_box = bounds.lo.is_finite() && bounds.hi.is_finite();
    if !finite_box || !bounds.is_valid() {
        return Err(invalid(
            "box",
            format!("{:?}..{:?}", bounds.lo, bounds.hi),
            "needs x0 < x1, y0 < y1, z0 < z1, finite",
        ));
    }
    if !(gamma.is_finite() && gamma > 0.0) {
        return Err(invalid(
            "gamma",
            gamma,
            "must be a positive surface tension",
        ));
    }
    if suctions.is_empty() {
        return Err(invalid("suctions", "[]", "give at least one suction"));
    }
    if let Some(&s) = suctions.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
        return Err(invalid("suctions", s, "suctions must be finite and ≥ 0"));
    }
    if suctions.len() > MAX_STEPS - SUPPORT {
        return Err(invalid(
            "suctions",
            suctions.len(),
            &format!("at most {} suctions per curve", MAX_STEPS - SUPPORT),
        ));
    }
    let t = opts.contact_angle;
    if !(t.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&t)) {
        return Err(invalid(
            "contact_angle",
            format!("{t} rad"),
            "must be finite, at least 0 and below 90 deg",
        ));
    }
    let sp = opts.sample_spacing;
    if !(sp.is_finite() && sp > 0.0) {
        return Err(invalid("sample_spacing", sp, "must be positive"));
    }
    if let Access::Faces(f) = opts.access
        && !f.iter().any(|&x| x)
    {
        return Err(invalid("access", "faces=", "name at least one inlet face"));
    }
    if opts.opening == Opening::Thickness && opts.access != Access::None {
        return Err(invalid(
            "opening",
            "thickness",
            "the local-thickness opening has no access limitation; use the ball opening",
        ));
    }
    for img in &opts.images {
        if !suctions.contains(&img.suction) {
            return Err(invalid(
                "images",
                img.suction,
                "an image suction must be one of the curve's suctions",
            ));
        }
    }
    validate_packing(packing, bounds, h)
}

/// Check the spheres and the grid size of voxel size `h` over `bounds`.
fn validate_packing(packing: &Packing, bounds: &Aabb, h: f64) -> Result<(), PmError> {
    for (i, (c, &r)) in packing.centres.iter().zip(&packing.radii).enumerate() {
        if !(c.is_finite() && r.is_finite() && r > 0.0) {
            return Err(invalid(
                "packing",
                format!("sphere {i}: centre {c:?}, radius {r}"),
                "centres must be finite and radii positive",
            ));
        }
    }
    let size = bounds.size();
    for a in 0..3 {
        let n = (size[a] / h).round();
        if n > MAX_DIM as f64 {
            return Err(invalid(
                "voxel",
                h,
                &format!(
                    "gives {n} voxels along {}; at most {MAX_DIM}",
                    ["x", "y", "z"][a]
                ),
            ));
        }
    }
    Ok(())
}

/// γ·cos θ: with it for γ, the curve at a contact angle θ is the perfectly wetting one (model.md §4:
/// r = 2γ·cos θ/s).
pub(super) fn wetting_gamma(gamma: f64, opts: &PmOptions) -> f64 {
    if opts.contact_angle == 0.0 {
        gamma
    } else {
        gamma * opts.contact_angle.cos()
    }
}

/// The steps of a curve over a distance map: its suction levels and their squared meniscus radii.
pub(super) struct Levels {
    /// The largest inscribed radius (m).
    pub(super) max_pore_radius: f64,
    /// [`suction_levels`].
    pub(super) levels: Vec<f64>,
    /// (r/h)² of each level (voxels²).
    pub(super) r2: Vec<f64>,
}

/// The levels of `suctions` over the squared distances `d2` (voxels²) at voxel `h`; `gamma` is γ·cos θ.
pub(super) fn levels_of(d2: &[i32], suctions: &[f64], gamma: f64, h: f64) -> Levels {
    let d2_max = d2.par_iter().copied().max().unwrap_or(0);
    let levels = suction_levels(suctions, gamma, h, d2_max);
    let r2 = levels
        .iter()
        .map(|&s| (meniscus_radius(s, gamma) / h).powi(2))
        .collect();
    Levels {
        max_pore_radius: (d2_max as f64).sqrt() * h,
        levels,
        r2,
    }
}

/// Meniscus radius r = 2γ/s (model.md §4), infinite at s = 0; `gamma` is γ·cos θ for a contact angle θ.
pub(super) fn meniscus_radius(suction: f64, gamma: f64) -> f64 {
    if suction > 0.0 {
        2.0 * gamma / suction
    } else {
        f64::INFINITY
    }
}

/// The drainage curve of `packing` in `bounds` at `suctions` (Pa, any order), surface tension `gamma`
/// (N/m). See the module doc and `docs/pore.md`.
pub fn drainage_curve(
    packing: &Packing,
    bounds: &Aabb,
    suctions: &[f64],
    gamma: f64,
    opts: &PmOptions,
) -> Result<PmCurve, PmError> {
    let t0 = Instant::now();
    validate(packing, bounds, suctions, gamma, opts)?;
    let gamma = wetting_gamma(gamma, opts);
    let h = opts.voxel;
    let Voxels {
        memory,
        grid,
        mut map,
        d2,
        samples,
        surface,
    } = voxelised(packing, bounds, suctions.len(), opts)?;
    let Levels {
        max_pore_radius,
        levels,
        r2,
    } = levels_of(&d2, suctions, gamma, h);
    let setup_seconds = t0.elapsed().as_secs_f64();

    let stepper = Stepper {
        grid: &grid,
        d2: &d2,
        surface: &surface,
        samples: &samples,
        levels: &levels,
        r2: &r2,
        opts,
    };
    let (counts, step_seconds) = match (opts.access, opts.opening) {
        (Access::None, Opening::Thickness) => stepper.thickness(&mut map)?,
        (Access::None, Opening::Balls) => stepper.opening(&map, None)?,
        (Access::Faces(f), _) => stepper.opening(&map, Some(f))?,
    };

    let setup = Setup {
        t0,
        setup_seconds,
        memory,
        max_pore_radius,
    };
    Ok(stepper.assemble(
        suctions,
        (&counts, &step_seconds),
        &packing.radii,
        gamma,
        setup,
    ))
}

/// The voxel images of a packing and what is derived from them once for every step.
pub(super) struct Voxels {
    pub(super) memory: MemoryEstimate,
    pub(super) grid: Grid,
    /// Phase (solid or pore) per voxel; the local-thickness opening writes drainage levels into it.
    pub(super) map: Vec<u8>,
    /// Squared distance to the solid per voxel (voxels²).
    pub(super) d2: Vec<i32>,
    pub(super) samples: Samples,
    pub(super) surface: SurfaceIndex,
}

/// Voxelises the packing for a curve of `n_suctions` suctions, refusing a grid over the memory limit or
/// of more than 2³² voxels.
pub(super) fn voxelised(
    packing: &Packing,
    bounds: &Aabb,
    n_suctions: usize,
    opts: &PmOptions,
) -> Result<Voxels, PmError> {
    let h = opts.voxel;
    let memory = memory_estimate(packing, bounds, n_suctions + SUPPORT, opts);
    if let Some(limit) = opts.memory_limit
        && memory.bytes > limit
    {
        return Err(PmError::TooLarge {
            dims: memory.dims,
            voxels: memory.voxels,
            bytes: memory.bytes,
            limit,
            suggested_voxel: memory.suggested_voxel(h, limit),
        });
    }
    let grid = Grid::over(bounds, h);
    if grid.len() > u32::MAX as usize {
        return Err(invalid("voxel", h, "more than 2³² voxels"));
    }
    // Gas enters through the inlet faces, so they are open even between solid walls.
    let mut walls = [opts.walls == FaceBoundary::Solid; 6];
    if let Access::Faces(f) = opts.access {
        for (w, inlet) in walls.iter_mut().zip(f) {
            *w &= !inlet;
        }
    }
    let (centres, radii) = (&packing.centres, &packing.radii);
    let map = voxelize(&grid, centres, radii);
    let d2 = edt_sq(&map, &grid, walls);
    let samples = sample_surfaces(&grid, &map, bounds, centres, radii, opts.sample_spacing * h);
    let surface = SurfaceIndex::build(&map, &grid);
    Ok(Voxels {
        memory,
        grid,
        map,
        d2,
        samples,
        surface,
    })
}

/// Whether the grid of voxel size `h` resolves suction `suction`: r = 2γ/s ≥ 2h (model.md §4).
pub(super) fn resolved(suction: f64, gamma: f64, h: f64) -> bool {
    meniscus_radius(suction, gamma) >= 2.0 * h
}

/// Liquid voxels / pore voxels of a step (0 without pore).
pub(super) fn sr_voxel(c: &StepCounts, pore: u64) -> f64 {
    if pore == 0 {
        0.0
    } else {
        c.liquid as f64 / pore as f64
    }
}

/// The suction levels of the steps: the distinct suctions ascending (radii descending), with support points
/// for the fit when some requested suction is beyond the resolution (r < 2h) and few requested ones are
/// resolved. `d2_max` is the largest squared distance to the solid (voxels²).
pub(super) fn suction_levels(suctions: &[f64], gamma: f64, h: f64, d2_max: i32) -> Vec<f64> {
    let mut levels: Vec<f64> = suctions.to_vec();
    let beyond = suctions
        .iter()
        .any(|&s| meniscus_radius(s, gamma) < 2.0 * h);
    let resolved_requested = suctions
        .iter()
        .filter(|&&s| s > 0.0 && meniscus_radius(s, gamma) >= 2.0 * h)
        .count();
    let d_max = (d2_max as f64).sqrt();
    if beyond && resolved_requested < MIN_RESOLVED && d_max > 2.0 {
        for j in 0..SUPPORT {
            // Radii from the largest pore down to 2h, geometric.
            let t = j as f64 / (SUPPORT - 1) as f64;
            let r = 2.0 * h * (d_max / 2.0).powf(1.0 - t);
            levels.push(2.0 * gamma / r);
        }
    }
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    levels
}

/// What the drainage steps share: the grid and its distance map, surface indices, the levels.
pub(super) struct Stepper<'a> {
    pub(super) grid: &'a Grid,
    /// Squared distance to the solid per voxel (voxels²).
    pub(super) d2: &'a [i32],
    pub(super) surface: &'a SurfaceIndex,
    pub(super) samples: &'a Samples,
    /// Suctions of the steps (Pa), ascending.
    pub(super) levels: &'a [f64],
    /// Squared meniscus radius per level (voxels²).
    pub(super) r2: &'a [f64],
    pub(super) opts: &'a PmOptions,
}

/// Counts and seconds per level.
pub(super) type StepRows = (Vec<StepCounts>, Vec<f64>);

impl Stepper<'_> {
    /// The curve from the counts and seconds per level: the fit of the resolved levels, the steps at the
    /// requested `suctions`, the solid area and what the curve was computed on.
    pub(super) fn assemble(
        &self,
        suctions: &[f64],
        (counts, step_seconds): (&[StepCounts], &[f64]),
        radii: &[f64],
        gamma: f64,
        setup: Setup,
    ) -> PmCurve {
        let (grid, samples, surface) = (self.grid, self.samples, self.surface);
        let h = self.opts.voxel;
        let pore = surface.pore;
        let face_area = h * h;
        let point_area: Vec<f64> = (0..radii.len())
            .map(|sphere| samples.point_area(sphere, radii[sphere]))
            .collect();
        let fit_points: Vec<(f64, f64)> = self
            .levels
            .iter()
            .zip(counts)
            .filter(|(s, _)| **s > 0.0 && resolved(**s, gamma, h))
            .map(|(&s, c)| (s, sr_voxel(c, pore)))
            .collect();
        let (fit, fit_error) = match fit_van_genuchten(&fit_points) {
            Ok(f) => (Some(f), None),
            Err(e) => (None, Some(e.to_string())),
        };
        let steps = self.curve_steps(suctions, (counts, step_seconds), &point_area, fit, gamma);
        let solid_area: f64 = (0..radii.len())
            .map(|sphere| samples.points(sphere) as f64 * point_area[sphere])
            .sum();
        PmCurve {
            steps,
            dims: grid.dims,
            origin: grid.origin.to_array(),
            voxel: h,
            pore_voxels: pore,
            porosity: pore as f64 / grid.len() as f64,
            max_pore_radius: setup.max_pore_radius,
            solid_area,
            solid_area_faces: surface.faces_total as f64 * face_area,
            surface_samples: samples.total(),
            fit,
            fit_error,
            fit_points,
            setup_seconds: setup.setup_seconds,
            seconds: setup.t0.elapsed().as_secs_f64(),
            memory: setup.memory,
        }
    }
}

/// What a curve was computed on besides its steps (for [`Stepper::assemble`]).
pub(super) struct Setup {
    /// When the curve's work began.
    pub(super) t0: Instant,
    /// Voxelisation, distance transform and surface sampling (s).
    pub(super) setup_seconds: f64,
    /// The memory estimate.
    pub(super) memory: MemoryEstimate,
    /// D_max·h (m).
    pub(super) max_pore_radius: f64,
}

impl Stepper<'_> {
    /// Writes the phase images asked for at suction `suction`, `phase(v)` the phase of voxel v.
    pub(super) fn write_images(
        &self,
        suction: f64,
        phase: &dyn Fn(usize) -> u8,
    ) -> Result<(), PmError> {
        for img in self.opts.images.iter().filter(|i| i.suction == suction) {
            write_phase_vti(&img.path, self.grid, phase, suction).map_err(|source| {
                PmError::Io {
                    path: img.path.display().to_string(),
                    source,
                }
            })?;
        }
        Ok(())
    }

    /// The steps from one local-thickness map: `map` gets each pore voxel's drainage level.
    fn thickness(&self, map: &mut [u8]) -> Result<StepRows, PmError> {
        let mut work = vec![0; self.grid.len()];
        let mut secs = paint_levels(map, self.d2, &mut work, self.grid, self.r2);
        drop(work);
        let mut rows = Vec::with_capacity(self.levels.len());
        for (k, sec) in secs.iter_mut().enumerate() {
            let t = Instant::now();
            let k = k as u8;
            let liquid = liquid_in_levels(map, k);
            rows.push(step_counts(
                liquid,
                |v| map[v] > k,
                self.surface,
                self.samples,
            ));
            *sec += t.elapsed().as_secs_f64();
            let level = &*map;
            self.write_images(self.levels[k as usize], &|v| match level[v] {
                SOLID => PHASE_SOLID,
                l if l <= k => PHASE_GAS,
                _ => PHASE_LIQUID,
            })?;
        }
        Ok((rows, secs))
    }

    /// The curve's steps at the requested `suctions` from the counts and seconds per level; Sr from the
    /// van Genuchten `fit` where the grid does not resolve the suction.
    pub(super) fn curve_steps(
        &self,
        suctions: &[f64],
        (counts, step_seconds): (&[StepCounts], &[f64]),
        point_area: &[f64],
        fit: Option<VgFit>,
        gamma: f64,
    ) -> Vec<PmStep> {
        let (h, pore) = (self.opts.voxel, self.surface.pore);
        suctions
            .iter()
            .map(|&suction| {
                let k = self
                    .levels
                    .iter()
                    .position(|&l| l == suction)
                    .expect("every suction is a level");
                let c = &counts[k];
                let particle_area: Vec<f64> = c
                    .wet
                    .iter()
                    .zip(point_area)
                    .map(|(&w, &a)| w as f64 * a)
                    .collect();
                let extrapolated = !resolved(suction, gamma, h);
                let srv = sr_voxel(c, pore);
                let sr = if !extrapolated {
                    srv
                } else {
                    fit.map_or(f64::NAN, |f| vg_saturation(suction, f.alpha, f.n))
                };
                PmStep {
                    suction,
                    radius: meniscus_radius(suction, gamma),
                    sr,
                    sr_voxel: srv,
                    extrapolated,
                    liquid_voxels: c.liquid,
                    interface_area: particle_area.iter().sum(),
                    interface_area_faces: c.faces as f64 * (h * h),
                    particle_area,
                    seconds: step_seconds[k],
                }
            })
            .collect()
    }

    /// The steps by opening the pore with balls at each level, gas entering through `inlets` if given.
    fn opening(&self, map: &[u8], inlets: Option<[bool; 6]>) -> Result<StepRows, PmError> {
        let grid = self.grid;
        let pore_bits = BitGrid::from_fn(grid, map, |&m| m != SOLID);
        // Voxel indices as bit positions, computed once.
        let pos = |v: u32| pore_bits.position(grid, v);
        let (surface_b, samples_b) = (self.surface.remapped(pos), self.samples.remapped(pos));
        let mut rows = Vec::with_capacity(self.levels.len());
        let mut secs = Vec::with_capacity(self.levels.len());
        let mut work: Vec<i32> = Vec::new();
        for (k, &r2k) in self.r2.iter().enumerate() {
            let t = Instant::now();
            let gas = opening_gas(self.d2, &pore_bits, grid, r2k, inlets, &mut work);
            let liquid = pore_bits.count_minus(&gas);
            let is_liquid = |p: usize| !gas.test(p as u32);
            rows.push(step_counts(liquid, is_liquid, &surface_b, &samples_b));
            secs.push(t.elapsed().as_secs_f64());
            self.write_images(self.levels[k], &|v| {
                if map[v] == SOLID {
                    PHASE_SOLID
                } else if gas.test(pore_bits.position(grid, v as u32)) {
                    PHASE_GAS
                } else {
                    PHASE_LIQUID
                }
            })?;
        }
        Ok((rows, secs))
    }
}
