//! What a campaign will cost before it starts: particle-steps per job from its stage (shear steps exactly at
//! a fixed rate, by the rate controller's own rule under `rate_control = "inertial"`, equilibrium stages
//! from empirical step counts), capillary updates and pore-morphology evaluations, turned into seconds by a
//! short calibration of this machine at the campaign's own sample size, and a projected wall time for the
//! scheduler's slots (list scheduling along the job tree).

use super::CampaignError;
use super::plan::{Job, Plan};
use crate::dem::{WallControl, World};
use crate::lab::run::{NoFiles, Run};
use crate::lab::setup::{initial_world, scaled_density, timestep, world_from};
use crate::scenario::{Prepare, RateControl, Scenario, Stage, Triaxial, UpdateMode};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

// The step counts of the stages that wait for equilibrium, all in one place: measured on the quick
// campaign (BENCHMARKS.md, "The campaign estimate"); update them when the waiting changes.

/// Isotropic compression from the cloud: steps ≈ this·N^(1/3)·(1 + min(μ_prep, 1)). Measured: 1,500 silt
/// particles at 10 kPa, default tolerances: 219,800 steps at μ_prep = 0.001 and 446,200 at μ_prep = 1.
pub const PREPARE_STEPS_PER_CBRT_N: f64 = 19_000.0;
/// A consolidation from 10 kPa to a few hundred kPa (measured: 900 steps dense, 2,400 loose to 100 kPa at
/// 1,500 particles), with a margin.
pub const CONSOLIDATE_STEPS: f64 = 5_000.0;
/// Capillary update intervals per suction level before it counts as equilibrated (model.md §3.7: judged at an
/// update; measured: 2 at every level of a 1,500-particle dense path to 100 kPa), with a margin.
pub const UPDATES_PER_SUCTION_LEVEL: f64 = 2.5;
/// Steps per suction level with `update_at_rest` (model.md §3.7: the forces are recomputed as soon as the
/// sample is at rest; measured on 10,000 grains at an update interval of 10,000: 4,800 steps for 0 → 10 kPa,
/// 2,800 a level on 0 → 90 → 100 kPa and 3,500 a level on the path 0 → 40 kPa), with a margin.
pub const AT_REST_STEPS_PER_LEVEL: f64 = 5_000.0;
/// Steps between capillary updates assumed for `update = "adaptive"` (its interval depends on the motion).
pub const ADAPTIVE_INTERVAL_GUESS: f64 = 1_000.0;
/// Solid fraction assumed for the box volume of a prepared sample.
const SOLID_FRACTION: f64 = 0.6;

// The shear under `rate_control = "inertial"` (model.md §5.4): the rate follows p′, which rises from its
// value at the start of shear, σ3 + p_cap(s), as the deviator builds up. With σ3 net and the capillary
// stress p_cap held, p′ = (σ3 + p_cap) + q/3 and q = η·p′ give p′ = (σ3 + p_cap)/(1 − η/3). The quick
// campaign's series (1,500 grains, BENCHMARKS.md) show η = q/p′ near 1.0 for dense and 0.6–0.8 for loose
// samples, mobilised within about 1 % axial strain.

/// Stress ratio η = q/p′ of the shear assumed once mobilised.
pub const SHEAR_STRESS_RATIO: f64 = 0.9;
/// Axial strain over which η rises linearly from 0 to [`SHEAR_STRESS_RATIO`].
pub const SHEAR_MOBILISATION_STRAIN: f64 = 0.01;
/// Suctions at which the calibration measures the capillary stress p_cap(s) of its sample.
pub const CAPILLARY_LADDER: [f64; 7] = [10e3, 20e3, 40e3, 100e3, 200e3, 400e3, 1000e3];

/// The work of one job.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct JobCost {
    /// Particles of the sample.
    pub particles: usize,
    /// DEM steps (estimated).
    pub steps: f64,
    /// Capillary updates (estimated).
    pub capillary_updates: f64,
    /// Pore-morphology evaluations and the voxels of each.
    pub pm_evaluations: f64,
    /// Voxels of each pore-morphology evaluation.
    pub pm_voxels: f64,
    /// Of `steps`, those of a triaxial shear (the rest: equilibrium stages, the suction path).
    #[serde(default)]
    pub shear_steps: f64,
    /// Of `steps`, those run dry (s = 0): fewer contacts, a cheaper step.
    #[serde(default)]
    pub dry_steps: f64,
}

impl JobCost {
    /// Particles × steps: the measure of DEM work.
    pub fn particle_steps(&self) -> f64 {
        self.particles as f64 * self.steps
    }
}

/// This machine's speed, measured on a sample of the campaign's material and size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Threads the calibration ran on.
    pub threads: usize,
    /// Particles of the timed sample (`prepared_particles` × `tiles`³: the campaign's sample size).
    pub particles: usize,
    /// Steps timed (dry, then wet).
    pub steps: u64,
    /// Wall seconds per particle and step, wet (after a capillary update at 40 kPa).
    pub seconds_per_particle_step: f64,
    /// One capillary update, per particle (at 40 kPa).
    pub seconds_per_particle_update: f64,
    /// One pore-morphology evaluation, per voxel.
    pub seconds_per_voxel: f64,
    /// Wall time of the calibration itself.
    pub wall_seconds: f64,
    /// Wall seconds per particle and step, dry (0 in plans written before it was measured: the wet value).
    #[serde(default)]
    pub seconds_per_particle_step_dry: f64,
    /// Particles of the sample compressed from a cloud.
    #[serde(default)]
    pub prepared_particles: usize,
    /// Copies of the compressed sample along each axis in the timed one.
    #[serde(default)]
    pub tiles: usize,
    /// (s, p_cap): the mean capillary stress of the compressed sample at each suction of
    /// [`CAPILLARY_LADDER`] (Pa; zeros where not measured).
    #[serde(default)]
    pub capillary_stress: [(f64, f64); 7],
}

impl Calibration {
    /// Estimated wall seconds of a job of cost `c` on this machine.
    pub fn seconds(&self, c: &JobCost) -> f64 {
        let dry = if self.seconds_per_particle_step_dry > 0.0 {
            self.seconds_per_particle_step_dry
        } else {
            self.seconds_per_particle_step
        };
        let n = c.particles as f64;
        n * (c.steps - c.dry_steps) * self.seconds_per_particle_step
            + n * c.dry_steps * dry
            + n * c.capillary_updates * self.seconds_per_particle_update
            + c.pm_evaluations * c.pm_voxels * self.seconds_per_voxel
    }

    /// The capillary stress p_cap at suction `s` (Pa): linear in ln s between the measured suctions, at
    /// constant χ = p_cap/s below the first and constant beyond the last; the rule of
    /// [`capillary_stress_guess`] where nothing was measured.
    pub fn capillary_stress_at(&self, s: f64) -> f64 {
        let pts: Vec<(f64, f64)> = self
            .capillary_stress
            .iter()
            .copied()
            .filter(|&(x, p)| x > 0.0 && p.is_finite())
            .collect();
        interpolate_capillary_stress(&pts, s)
    }
}

/// p_cap(s) through the points `pts` (s ascending): see [`Calibration::capillary_stress_at`].
fn interpolate_capillary_stress(pts: &[(f64, f64)], s: f64) -> f64 {
    let (Some(first), Some(last)) = (pts.first(), pts.last()) else {
        return capillary_stress_guess(s);
    };
    if s <= 0.0 {
        return 0.0;
    }
    if s <= first.0 {
        return first.1 * s / first.0;
    }
    if s >= last.0 {
        return last.1;
    }
    let k = pts.partition_point(|p| p.0 <= s).max(1);
    let ((s0, p0), (s1, p1)) = (pts[k - 1], pts[k]);
    let t = (s / s0).ln() / (s1 / s0).ln();
    p0 + t * (p1 - p0)
}

/// The capillary stress without a calibration: χ = p_cap/s = 0.55 up to 40 kPa, then p_cap falling as
/// s^−0.3 (the start of shear in the quick campaign: p_cap ≈ 22 kPa at s = 40 kPa, 15–18 kPa at 100 kPa).
pub fn capillary_stress_guess(s: f64) -> f64 {
    const KNEE: f64 = 40e3;
    if s <= KNEE {
        0.55 * s.max(0.0)
    } else {
        0.55 * KNEE * (KNEE / s).powf(0.3)
    }
}

/// Mean sphere volume of a PSD linear in mass between rows (number density ∝ D⁻³ on each segment).
fn mean_sphere_volume(psd: &[(f64, f64)]) -> f64 {
    let (mut number, mut mass) = (0.0, 0.0);
    for w in psd.windows(2) {
        let ((a, pa), (b, pb)) = (w[0], w[1]);
        let g = (pb - pa) / (b - a);
        // ∫ g·D⁻³ dD and ∫ g·(π/6)·D³·D⁻³ dD over the segment.
        number += g * 0.5 * (a.powi(-2) - b.powi(-2));
        mass += g * std::f64::consts::PI / 6.0 * (b - a);
    }
    if number > 0.0 { mass / number } else { 0.0 }
}

/// Number-mean diameter d̄ of a PSD linear in mass between rows (number density ∝ D⁻³ on each segment),
/// the d̄ of the inertial number (model.md §5.4).
pub fn mean_diameter(psd: &[(f64, f64)]) -> f64 {
    let (mut number, mut sum) = (0.0, 0.0);
    for w in psd.windows(2) {
        let ((a, pa), (b, pb)) = (w[0], w[1]);
        let g = (pb - pa) / (b - a);
        // ∫ g·D⁻³ dD and ∫ g·D·D⁻³ dD over the segment.
        number += g * 0.5 * (a.powi(-2) - b.powi(-2));
        sum += g * (1.0 / a - 1.0 / b);
    }
    if number > 0.0 { sum / number } else { 0.0 }
}

fn particles(scenario: &Scenario) -> usize {
    if let Some(p) = &scenario.sample.packing
        && let Ok(pk) = crate::geometry::read_packing(Path::new(p))
    {
        return pk.radii.len();
    }
    scenario.sample.n
}

/// Steps between capillary updates.
fn interval(scenario: &Scenario) -> f64 {
    match scenario.capillary.update {
        UpdateMode::Interval => scenario.capillary.update_interval as f64,
        UpdateMode::Adaptive => ADAPTIVE_INTERVAL_GUESS,
    }
}

/// The rate controller of `rate_control = "inertial"` (model.md §5.4), replayed row by row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertialShear {
    /// Axial strain at which the shear ends.
    pub target: f64,
    /// Steps between rows (the controller acts at each).
    pub row_steps: f64,
    /// The ceiling `max_strain_per_step`.
    pub ceiling: f64,
    /// Strain per step before the first setting (`strain_per_step`): kept where p′ is not compressive.
    pub fixed: f64,
}

impl InertialShear {
    /// Steps to the target strain when the controller wants the strain per step `wanted(ε)` at axial
    /// strain ε: the first row sets it outright, each later row moves it by at most 10 % towards the
    /// wanted value, never above the ceiling; a non-finite or non-positive want keeps the 10 % growth.
    pub fn steps(&self, wanted: impl Fn(f64) -> f64) -> f64 {
        /// Rows replayed one by one; beyond, the rest at the last rate (a guard, not reached in practice).
        const MAX_ROWS: usize = 10_000_000;
        let valid = |w: f64| w.is_finite() && w > 0.0;
        let w0 = wanted(0.0);
        let mut rate = if valid(w0) { w0 } else { self.fixed }.min(self.ceiling);
        let (mut eps, mut steps) = (0.0, 0.0);
        for _ in 0..MAX_ROWS {
            let per_row = rate * self.row_steps;
            if eps + per_row >= self.target {
                break;
            }
            eps += per_row;
            steps += self.row_steps;
            let w = wanted(eps);
            let w = if valid(w) { w } else { f64::INFINITY };
            rate = w.clamp(0.9 * rate, 1.1 * rate).min(self.ceiling);
        }
        steps + (self.target - eps).max(0.0) / rate
    }
}

/// The mean effective stress p′ at axial strain `eps` of a shear that starts from `p0` = σ3 + p_cap:
/// p′ = p0/(1 − η/3), η rising linearly to [`SHEAR_STRESS_RATIO`] over [`SHEAR_MOBILISATION_STRAIN`].
pub fn shear_effective_stress(p0: f64, eps: f64) -> f64 {
    let eta = SHEAR_STRESS_RATIO * (eps / SHEAR_MOBILISATION_STRAIN).clamp(0.0, 1.0);
    p0 / (1.0 - eta / 3.0)
}

/// Shear steps of triaxial test `t` of `scenario` at time step `dt`: the target over the fixed strain per
/// step, or the rate controller replayed on p′(ε) of [`shear_effective_stress`] from σ3 + p_cap(s).
fn shear_steps(scenario: &Scenario, t: &Triaxial, dt: f64, p_cap: f64) -> f64 {
    let fixed = t.strain_rate.map_or(t.strain_per_step, |r| r.0 * dt);
    if t.rate_control == RateControl::Fixed {
        return t.target_axial_strain / fixed;
    }
    let psd: Vec<(f64, f64)> = scenario.sample.psd.iter().map(|(d, p)| (d.0, *p)).collect();
    let d_mean = mean_diameter(&psd);
    let rho = scaled_density(scenario);
    let p0 = t.sigma3.0 + p_cap;
    let shear = InertialShear {
        target: t.target_axial_strain,
        row_steps: t
            .record_every
            .unwrap_or(scenario.output.series_every)
            .max(1) as f64,
        ceiling: t.max_strain_per_step,
        fixed,
    };
    // model.md §5.4: ε̇ = I·sqrt(p′/ρ)/d̄, a strain of ε̇·Δt per step.
    shear.steps(|eps| {
        t.inertial_number * (shear_effective_stress(p0, eps) / rho).sqrt() / d_mean * dt
    })
}

/// The work of a job from its one stage, without a calibration (p_cap by [`capillary_stress_guess`]).
pub fn job_cost(job: &Job) -> JobCost {
    job_cost_with(job, None)
}

/// The work of a job from its one stage, p_cap(s) of a rate-controlled shear from `calibration` where
/// given.
pub fn job_cost_with(job: &Job, calibration: Option<&Calibration>) -> JobCost {
    let scenario = &job.scenario;
    let n = particles(scenario);
    let psd: Vec<(f64, f64)> = scenario.sample.psd.iter().map(|(d, p)| (d.0, *p)).collect();
    let (r_min, r_max) = (psd[0].0 / 2.0, psd[psd.len() - 1].0 / 2.0);
    let dt = timestep(scenario, r_min, r_max);
    let box_volume = n as f64 * mean_sphere_volume(&psd) / SOLID_FRACTION;
    let voxel = scenario.pm.voxel.map_or(r_min / 6.0, |v| v.0);
    let pm_voxels = if scenario.pm.enabled {
        box_volume / voxel.powi(3)
    } else {
        0.0
    };
    let per_level = UPDATES_PER_SUCTION_LEVEL * interval(scenario);
    let mut c = JobCost {
        particles: n,
        pm_voxels,
        ..Default::default()
    };
    match &scenario.stages[0] {
        Stage::Prepare(p) => {
            c.steps =
                PREPARE_STEPS_PER_CBRT_N * (n as f64).cbrt() * (1.0 + p.friction_prep.min(1.0))
        }
        Stage::Consolidate(_) => c.steps = CONSOLIDATE_STEPS,
        Stage::Desaturation(d) => {
            let wet = d.suctions.iter().filter(|x| x.0 > 0.0).count() as f64;
            let per = if d.update_at_rest {
                per_level.min(AT_REST_STEPS_PER_LEVEL)
            } else {
                per_level.max(CONSOLIDATE_STEPS)
            };
            c.steps = d.suctions.len() as f64 * per;
            c.dry_steps = (d.suctions.len() as f64 - wet) * per;
            c.capillary_updates = wet * UPDATES_PER_SUCTION_LEVEL;
            c.pm_evaluations = wet;
        }
        Stage::Triaxial(t) => {
            let s = t.suction.0;
            let p_cap = calibration.map_or_else(
                || capillary_stress_guess(s),
                |cal| cal.capillary_stress_at(s),
            );
            triaxial_cost(&mut c, scenario, t, dt, p_cap, per_level);
        }
    }
    c
}

/// A triaxial test: its suction path (a level per path suction, or one consolidation dry) and its shear.
fn triaxial_cost(
    c: &mut JobCost,
    scenario: &Scenario,
    t: &Triaxial,
    dt: f64,
    p_cap: f64,
    per_level: f64,
) {
    let path = crate::lab::protocol::suction_path(0.0, t.suction.0, t.suction_path);
    let wet = t.suction.0 > 0.0;
    let levels = if wet { path.len() as f64 } else { 1.0 };
    let path_steps = if wet && t.update_at_rest {
        levels * per_level.min(AT_REST_STEPS_PER_LEVEL)
    } else if wet {
        levels * per_level
    } else {
        CONSOLIDATE_STEPS
    };
    let shear = shear_steps(scenario, t, dt, p_cap);
    c.steps = path_steps + shear;
    c.shear_steps = shear;
    if wet {
        c.capillary_updates = levels * UPDATES_PER_SUCTION_LEVEL + shear / interval(scenario);
        c.pm_evaluations = 2.0;
    } else {
        c.dry_steps = c.steps;
    }
}

/// Largest particles of the sample compressed from a cloud by the calibration: a campaign's larger samples
/// are timed on copies of it side by side (tiles), so that the calibration stays short.
pub const CALIBRATION_MAX_PREPARED: usize = 2000;
/// Particle-steps timed per phase (dry, warm-up, wet), at least 1,000 and at most 3,000 steps.
pub const CALIBRATION_PARTICLE_STEPS: f64 = 1e7;

/// Tiles along each axis and particles of the compressed sample for a campaign of `n` particles: the
/// fewest tiles that keep the compressed sample at most [`CALIBRATION_MAX_PREPARED`] (at least 50).
pub fn calibration_size(n: usize) -> (usize, usize) {
    let n = n.max(50);
    let k = ((n as f64 / CALIBRATION_MAX_PREPARED as f64).cbrt().ceil() as usize).max(1);
    let prepared = ((n as f64 / (k * k * k) as f64).round() as usize).max(50);
    (k, prepared)
}

/// Steps of each timed phase at `n` particles.
pub fn calibration_steps(n: usize) -> u64 {
    (CALIBRATION_PARTICLE_STEPS / n.max(1) as f64).clamp(1000.0, 3000.0) as u64
}

/// The mean capillary stress p_cap = −tr(σ^cap)/3 of the held capillary forces (model.md §6: σ^cap =
/// Σ f ⊗ (x − x₀)/V over the particles, x₀ the box centre).
fn held_capillary_stress(w: &World) -> f64 {
    let centre = 0.5 * (w.walls.lo + w.walls.hi);
    let v = w.walls.volume();
    let p = &w.particles;
    let trace: f64 = p
        .ext_force
        .iter()
        .zip(&p.pos)
        .map(|(f, x)| f.dot(*x - centre))
        .sum();
    if v > 0.0 { -trace / (3.0 * v) } else { 0.0 }
}

/// The world of `k`³ copies of `w`'s spheres side by side (each copy shifted by whole box edges), at the
/// isotropic stress `pressure`: a sample of k³ times the particles with the same structure, seams aside.
fn tiled(s: &Scenario, w: &World, k: usize, pressure: f64) -> World {
    let size = w.walls.size();
    let p = &w.particles;
    let mut centres = Vec::with_capacity(p.pos.len() * k * k * k);
    let mut radii = Vec::with_capacity(centres.capacity());
    for (i, j, l) in (0..k).flat_map(|i| (0..k).flat_map(move |j| (0..k).map(move |l| (i, j, l)))) {
        let shift = size * DVec3::new(i as f64, j as f64, l as f64);
        centres.extend(p.pos.iter().map(|x| *x + shift));
        radii.extend_from_slice(&p.radius);
    }
    let lo = w.walls.lo;
    let mut world = world_from(s, centres, radii, lo, lo + size * k as f64);
    world.walls.control = [WallControl::Stress { target: pressure }; 3];
    world
}
/// The suction of the wet timings and of the pore-morphology evaluation timed.
const CALIBRATION_SUCTION: f64 = 40e3;

/// Time the DEM step (dry and wet), a capillary update and a pore-morphology evaluation on a sample of the
/// campaign's material at its own size with `threads` threads (as each job will run), and measure the
/// capillary stress p_cap(s) at the suctions of [`CAPILLARY_LADDER`]. A sample of up to
/// [`CALIBRATION_MAX_PREPARED`] particles is compressed fast to 10 kPa; a larger one is timed as `tiles`³
/// copies of such a sample side by side: the per-particle-step cost grows with the sample (its arrays
/// leave the caches), so timing a small stand-in would be short by up to 2× (BENCHMARKS.md).
pub fn calibrate(base: &Scenario, threads: usize) -> Result<Calibration, CampaignError> {
    let started = Instant::now();
    let (tiles, prepared) = calibration_size(particles(base));
    let mut s = base.clone();
    s.sample.n = prepared;
    s.sample.packing = None;
    s.sample.from = None;
    s.dem.max_wall_step = 1e-2;
    s.pm.voxel = None;
    let prep = Prepare {
        stress_tolerance: 0.05,
        ufr_tolerance: 0.05,
        max_steps: 300_000,
        ..Default::default()
    };
    let pressure = prep.pressure.0;
    s.stages = vec![Stage::Prepare(prep)];
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| CampaignError::Other(format!("thread pool: {e}")))?;
    pool.install(|| {
        let world = initial_world(&s, Path::new(".")).map_err(|e| fail(e.to_string()))?;
        let mut run = Run::new(s.clone(), world);
        run.run_to_end(&mut NoFiles)
            .map_err(|e| fail(e.to_string()))?;
        let capillary_stress = capillary_ladder(&mut run)?;
        run.coupling
            .set_suction(&mut run.world, CALIBRATION_SUCTION)
            .map_err(|e| fail(e.to_string()))?;
        let t2 = Instant::now();
        let sat = run.saturation().map_err(|e| fail(e.to_string()))?;
        let pm = t2.elapsed().as_secs_f64();
        let r_min = run.world.particles.r_min();
        let voxels = run.world.walls.volume() / (r_min / 6.0).powi(3);
        let mut big = s.clone();
        big.sample.n = prepared * tiles.pow(3);
        let world = tiled(&big, &run.world, tiles, pressure);
        let t = time_steps(big, world)?;
        Ok(Calibration {
            threads: threads.max(1),
            particles: t.particles,
            steps: t.steps,
            seconds_per_particle_step: t.wet,
            seconds_per_particle_update: t.update,
            seconds_per_voxel: if sat.is_some() { pm / voxels } else { 0.0 },
            wall_seconds: started.elapsed().as_secs_f64(),
            seconds_per_particle_step_dry: t.dry,
            prepared_particles: run.world.len(),
            tiles,
            capillary_stress,
        })
    })
}

fn fail(e: String) -> CampaignError {
    CampaignError::Other(format!("calibration: {e}"))
}

/// (s, p_cap) of the held capillary forces at each suction of [`CAPILLARY_LADDER`], the sample as it is.
fn capillary_ladder(run: &mut Run) -> Result<[(f64, f64); 7], CampaignError> {
    let mut out = [(0.0, 0.0); 7];
    for (slot, &s) in out.iter_mut().zip(&CAPILLARY_LADDER) {
        run.coupling
            .set_suction(&mut run.world, s)
            .map_err(|e| fail(e.to_string()))?;
        *slot = (s, held_capillary_stress(&run.world));
    }
    Ok(out)
}

/// What [`time_steps`] measured: seconds per particle-step dry and wet, per particle of an update.
struct Timings {
    particles: usize,
    steps: u64,
    dry: f64,
    wet: f64,
    update: f64,
}

/// Time the step of `world` dry, then wet at [`CALIBRATION_SUCTION`] after as many steps again for the
/// contacts to form (capillary forces draw the grains into a denser network, Z ≈ 4.5 against ≈ 3 dry, and
/// the step's cost follows the contacts), and a capillary update.
fn time_steps(s: Scenario, world: World) -> Result<Timings, CampaignError> {
    let mut run = Run::new(s, world);
    run.world.monitor = false;
    let n = run.world.len();
    let steps = calibration_steps(n);
    let dem = |run: &mut Run, k: u64| run.world.run(k).map_err(|e| fail(e.to_string()));
    // The first steps build the neighbour list of the fresh world: not timed.
    dem(&mut run, 100)?;
    let t0 = Instant::now();
    dem(&mut run, steps)?;
    let dry = t0.elapsed().as_secs_f64();
    run.coupling
        .set_suction(&mut run.world, CALIBRATION_SUCTION)
        .map_err(|e| fail(e.to_string()))?;
    dem(&mut run, steps)?;
    // The second update: the first also builds the model (lattice, tables) once per run.
    let t1 = Instant::now();
    run.coupling
        .update_now(&mut run.world)
        .map_err(|e| fail(e.to_string()))?;
    let update = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    dem(&mut run, steps)?;
    let wet = t2.elapsed().as_secs_f64();
    let per = n as f64 * steps as f64;
    Ok(Timings {
        particles: n,
        steps,
        dry: dry / per,
        wet: wet / per,
        update: update / n as f64,
    })
}

/// The cost of a campaign: per job and in total, with a projected wall time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Per job: its name, its cost and its estimated seconds.
    pub jobs: Vec<(String, JobCost, f64)>,
    /// Σ particles × steps over the jobs.
    pub particle_steps: f64,
    /// Σ job seconds (as if one job at a time).
    pub serial_seconds: f64,
    /// With `slots` jobs at a time along the job tree.
    pub projected_seconds: f64,
    /// Jobs at a time the projection assumes.
    pub slots: usize,
    /// The speed of this machine, where measured (without it, no seconds).
    pub calibration: Option<Calibration>,
}

/// Makespan of the plan on `slots` workers, each job taking `secs[k]`, longest path first.
pub fn makespan(plan: &Plan, secs: &[f64], slots: usize) -> f64 {
    let n = plan.jobs.len();
    let rank = critical_paths(plan, secs);
    let mut finish = vec![f64::NAN; n];
    let mut started = vec![false; n];
    let mut running: Vec<(f64, usize)> = Vec::new();
    let mut now = 0.0;
    let mut done = 0;
    while done < n {
        let mut ready: Vec<usize> = (0..n)
            .filter(|&k| !started[k] && plan.jobs[k].parent.is_none_or(|p| finish[p] <= now))
            .collect();
        ready.sort_by(|&a, &b| rank[b].total_cmp(&rank[a]).then(a.cmp(&b)));
        for k in ready {
            if running.len() >= slots.max(1) {
                break;
            }
            started[k] = true;
            running.push((now + secs[k], k));
        }
        // Advance to the next job end.
        let (i, &(t, k)) = running
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.0.total_cmp(&b.1.0))
            .expect("a job runs while some are left");
        running.swap_remove(i);
        now = t;
        finish[k] = t;
        done += 1;
    }
    now
}

/// Each job's seconds plus the longest chain of descendants after it.
pub fn critical_paths(plan: &Plan, secs: &[f64]) -> Vec<f64> {
    let mut rank = secs.to_vec();
    for k in (0..plan.jobs.len()).rev() {
        if let Some(p) = plan.jobs[k].parent {
            rank[p] = rank[p].max(secs[p] + rank[k]);
        }
    }
    rank
}

/// The cost of every job of a plan and, with a calibration, its seconds and the projected wall time.
pub fn estimate(plan: &Plan, calibration: Option<Calibration>, slots: usize) -> Estimate {
    let costs: Vec<JobCost> = plan
        .jobs
        .iter()
        .map(|j| job_cost_with(j, calibration.as_ref()))
        .collect();
    let secs: Vec<f64> = costs
        .iter()
        .map(|c| calibration.map_or(0.0, |cal| cal.seconds(c)))
        .collect();
    Estimate {
        jobs: plan
            .jobs
            .iter()
            .zip(&costs)
            .zip(&secs)
            .map(|((j, c), s)| (j.name.clone(), *c, *s))
            .collect(),
        particle_steps: costs.iter().map(JobCost::particle_steps).sum(),
        serial_seconds: secs.iter().sum(),
        projected_seconds: makespan(plan, &secs, slots),
        slots,
        calibration,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_stress_steps_are_the_target_over_the_inertial_rate() {
        // I = 5e-4, p′ = 100 kPa, ρ = 2.71e9 kg/m³, d̄ = 20 µm, Δt = 1e-7 s, by hand:
        // ε̇ = I·sqrt(p′/ρ)/d̄ = 5e-4 · 6.074567e-3 / 2e-5 = 0.1518642 /s, 1.518642e-8 per step;
        // 0.2 / 1.518642e-8 = 1.316966e7 steps.
        let sh = InertialShear {
            target: 0.2,
            row_steps: 1000.0,
            ceiling: 5e-6,
            fixed: 2e-7,
        };
        let rate = 5e-4 * (1e5f64 / 2.71e9).sqrt() / 2e-5 * 1e-7;
        let steps = sh.steps(|_| rate);
        assert!((steps - 1.316_966e7).abs() < 1e-6 * 1.316_966e7, "{steps}");
        assert!((steps - 0.2 / rate).abs() < 1e-9 * steps);
    }

    #[test]
    fn the_ceiling_binds() {
        let sh = InertialShear {
            target: 0.2,
            row_steps: 1000.0,
            ceiling: 5e-6,
            fixed: 2e-7,
        };
        // Wanted twice the ceiling throughout: 0.2 / 5e-6 steps.
        let steps = sh.steps(|_| 1e-5);
        assert!((steps - 40_000.0).abs() < 1e-6, "{steps}");
    }

    #[test]
    fn the_rate_ramps_by_ten_percent_a_row() {
        let sh = InertialShear {
            target: 1e-4 * (1.1f64.powi(5) - 1.0) / 0.1 + 0.5e-4 * 1.1f64.powi(5),
            row_steps: 1000.0,
            ceiling: 5e-6,
            fixed: 2e-7,
        };
        // The first row sets 1e-7 per step; the want then jumps tenfold, and the rate follows by 10 % a
        // row: rows of 1000·1e-7·1.1^k for k = 0..4, then half a row at 1.1^5: 5,500 steps.
        let steps = sh.steps(|eps| if eps == 0.0 { 1e-7 } else { 1e-6 });
        assert!((steps - 5_500.0).abs() < 1e-6, "{steps}");
        // Down by at most 10 % a row likewise: 1e-6, then 0.9e-6, 0.81e-6 ... towards 1e-8.
        let down = InertialShear {
            target: 1000.0 * (1e-6 + 0.9e-6 + 0.81e-6),
            ..sh
        };
        let steps = down.steps(|eps| if eps == 0.0 { 1e-6 } else { 1e-8 });
        assert!((steps - 3_000.0).abs() < 1e-6, "{steps}");
    }

    #[test]
    fn without_a_compressive_stress_the_rate_grows_from_the_fixed_one() {
        let sh = InertialShear {
            target: 1000.0 * 2e-7 * (1.0 + 1.1),
            row_steps: 1000.0,
            ceiling: 5e-6,
            fixed: 2e-7,
        };
        let steps = sh.steps(|_| f64::INFINITY);
        assert!((steps - 2_000.0).abs() < 1e-6, "{steps}");
    }

    #[test]
    fn effective_stress_rises_with_the_stress_ratio() {
        assert_eq!(shear_effective_stress(30e3, 0.0), 30e3);
        let full = 30e3 / (1.0 - SHEAR_STRESS_RATIO / 3.0);
        assert!((shear_effective_stress(30e3, 0.05) - full).abs() < 1e-9 * full);
        let half = 30e3 / (1.0 - 0.5 * SHEAR_STRESS_RATIO / 3.0);
        let mid = shear_effective_stress(30e3, 0.5 * SHEAR_MOBILISATION_STRAIN);
        assert!((mid - half).abs() < 1e-9 * half);
    }

    #[test]
    fn capillary_stress_between_and_beyond_the_measured_suctions() {
        let pts = [(10e3, 6e3), (40e3, 22e3), (100e3, 16e3)];
        assert_eq!(interpolate_capillary_stress(&pts, 40e3), 22e3);
        // Below the first: χ of the first (0.6); beyond the last: its value.
        assert!((interpolate_capillary_stress(&pts, 5e3) - 3e3).abs() < 1e-9);
        assert_eq!(interpolate_capillary_stress(&pts, 400e3), 16e3);
        // 20 kPa lies half-way between 10 and 40 kPa in ln s: 6 + 0.5·16 = 14 kPa.
        assert!((interpolate_capillary_stress(&pts, 20e3) - 14e3).abs() < 1e-6);
        assert_eq!(interpolate_capillary_stress(&pts, 0.0), 0.0);
        // Nothing measured: the rule of the quick campaign.
        assert_eq!(interpolate_capillary_stress(&[], 40e3), 0.55 * 40e3);
    }

    #[test]
    fn calibration_sizes() {
        assert_eq!(calibration_size(9977), (2, 1247));
        assert_eq!(calibration_size(1500), (1, 1500));
        assert_eq!(calibration_size(200), (1, 200));
        assert_eq!(calibration_size(10), (1, 50));
        assert_eq!(calibration_steps(1500), 3000);
        assert_eq!(calibration_steps(9976), 1002);
        assert_eq!(calibration_steps(100_000), 1000);
    }

    #[test]
    fn number_mean_diameter_of_a_uniform_segment() {
        // Mass uniform in D over [a, b]: number density ∝ D⁻³, d̄ = ∫D⁻² / ∫D⁻³ = 2ab/(a + b).
        let (a, b) = (10e-6, 30e-6);
        let d = mean_diameter(&[(a, 0.0), (b, 1.0)]);
        assert!((d - 2.0 * a * b / (a + b)).abs() < 1e-18, "{d}");
    }
}
