//! What a campaign will cost before it starts: particle-steps per job from its stage (shear steps exactly,
//! equilibrium stages from empirical step counts), capillary updates and pore-morphology evaluations, turned
//! into seconds by a short calibration of this machine, and a projected wall time for the scheduler's
//! slots (list scheduling along the job tree).

use super::CampaignError;
use super::plan::{Job, Plan};
use crate::lab::run::{NoFiles, Run};
use crate::lab::setup::{initial_world, timestep};
use crate::scenario::{Prepare, Scenario, Stage, UpdateMode};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// Isotropic compression from the cloud: steps ≈ this·N^(1/3)·(1 + min(μ_prep, 1)). Measured: 1,500 silt
/// particles at 10 kPa, default tolerances: 219,800 steps at μ_prep = 0.001 and 446,200 at μ_prep = 1.
pub const PREPARE_STEPS_PER_CBRT_N: f64 = 19_000.0;
/// A consolidation from 10 kPa to a few hundred kPa (measured: 900 steps dense, 2,400 loose to 100 kPa at
/// 1,500 particles), with a margin.
pub const CONSOLIDATE_STEPS: f64 = 5_000.0;
/// Capillary update intervals per suction level before it counts as equilibrated (model.md §3.7: judged at an
/// update; measured: 2 at every level of a 1,500-particle dense path to 100 kPa), with a margin.
pub const UPDATES_PER_SUCTION_LEVEL: f64 = 2.5;
/// Steps between capillary updates assumed for `update = "adaptive"` (its interval depends on the motion).
pub const ADAPTIVE_INTERVAL_GUESS: f64 = 1_000.0;
/// Solid fraction assumed for the box volume of a prepared sample.
const SOLID_FRACTION: f64 = 0.6;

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
}

impl JobCost {
    /// Particles × steps: the measure of DEM work.
    pub fn particle_steps(&self) -> f64 {
        self.particles as f64 * self.steps
    }
}

/// This machine's speed, measured on a small sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Threads the calibration ran on.
    pub threads: usize,
    /// Particles of the calibration sample.
    pub particles: usize,
    /// Steps of the calibration run.
    pub steps: u64,
    /// Wall seconds per particle and step.
    pub seconds_per_particle_step: f64,
    /// One capillary update, per particle (at 40 kPa).
    pub seconds_per_particle_update: f64,
    /// One pore-morphology evaluation, per voxel.
    pub seconds_per_voxel: f64,
    /// Wall time of the calibration itself.
    pub wall_seconds: f64,
}

impl Calibration {
    /// Estimated wall seconds of a job of cost `c` on this machine.
    pub fn seconds(&self, c: &JobCost) -> f64 {
        c.particle_steps() * self.seconds_per_particle_step
            + c.particles as f64 * c.capillary_updates * self.seconds_per_particle_update
            + c.pm_evaluations * c.pm_voxels * self.seconds_per_voxel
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

/// The work of a job from its one stage.
pub fn job_cost(job: &Job) -> JobCost {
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
            c.steps = d.suctions.len() as f64 * per_level.max(CONSOLIDATE_STEPS);
            c.capillary_updates = wet * UPDATES_PER_SUCTION_LEVEL;
            c.pm_evaluations = wet;
        }
        Stage::Triaxial(t) => {
            let path = crate::lab::protocol::suction_path(0.0, t.suction.0, t.suction_path);
            let wet = t.suction.0 > 0.0;
            let levels = if wet { path.len() as f64 } else { 1.0 };
            let path_steps = if wet {
                levels * per_level
            } else {
                CONSOLIDATE_STEPS
            };
            let per_step = t.strain_rate.map_or(t.strain_per_step, |r| r.0 * dt);
            let shear = t.target_axial_strain / per_step;
            c.steps = path_steps + shear;
            if wet {
                c.capillary_updates =
                    levels * UPDATES_PER_SUCTION_LEVEL + shear / interval(scenario);
                c.pm_evaluations = 2.0;
            }
        }
    }
    c
}

/// Particles of the calibration sample.
pub const CALIBRATION_PARTICLES: usize = 1000;
/// DEM steps timed on it.
pub const CALIBRATION_STEPS: u64 = 3_000;

/// Time the DEM step, a capillary update and a pore-morphology evaluation on a small sample of the
/// campaign's material, compressed fast to 10 kPa, with `threads` threads (as each job will run).
pub fn calibrate(base: &Scenario, threads: usize) -> Result<Calibration, CampaignError> {
    let started = Instant::now();
    let mut s = base.clone();
    s.sample.n = CALIBRATION_PARTICLES.min(s.sample.n.max(50));
    s.sample.packing = None;
    s.sample.from = None;
    s.dem.max_wall_step = 1e-2;
    s.pm.voxel = None;
    s.stages = vec![Stage::Prepare(Prepare {
        stress_tolerance: 0.05,
        ufr_tolerance: 0.05,
        max_steps: 300_000,
        ..Default::default()
    })];
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| CampaignError::Other(format!("thread pool: {e}")))?;
    let fail = |e: String| CampaignError::Other(format!("calibration: {e}"));
    pool.install(|| {
        let world = initial_world(&s, Path::new(".")).map_err(|e| fail(e.to_string()))?;
        let mut run = Run::new(s.clone(), world);
        run.run_to_end(&mut NoFiles)
            .map_err(|e| fail(e.to_string()))?;
        let n = run.world.len();
        run.world.monitor = false;
        run.coupling
            .set_suction(&mut run.world, 40e3)
            .map_err(|e| fail(e.to_string()))?;
        // Most tests of a matrix are wet: capillary forces draw the grains into a denser contact network
        // (Z ≈ 4.5 against ≈ 3 dry), and the step's cost follows the contacts, so the step is timed wet.
        run.world
            .run(CALIBRATION_STEPS)
            .map_err(|e| fail(e.to_string()))?;
        // The second update: the first also builds the model (lattice, tables) once per run.
        let t1 = Instant::now();
        run.coupling
            .update_now(&mut run.world)
            .map_err(|e| fail(e.to_string()))?;
        let cap = t1.elapsed().as_secs_f64();
        let t0 = Instant::now();
        run.world
            .run(CALIBRATION_STEPS)
            .map_err(|e| fail(e.to_string()))?;
        let dem = t0.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let sat = run.saturation().map_err(|e| fail(e.to_string()))?;
        let pm = t2.elapsed().as_secs_f64();
        let r_min = run.world.particles.r_min();
        let voxels = run.world.walls.volume() / (r_min / 6.0).powi(3);
        Ok(Calibration {
            threads: threads.max(1),
            particles: n,
            steps: CALIBRATION_STEPS,
            seconds_per_particle_step: dem / (n as f64 * CALIBRATION_STEPS as f64),
            seconds_per_particle_update: cap / n as f64,
            seconds_per_voxel: if sat.is_some() { pm / voxels } else { 0.0 },
            wall_seconds: started.elapsed().as_secs_f64(),
        })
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
    let costs: Vec<JobCost> = plan.jobs.iter().map(job_cost).collect();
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
