//! The stage machines: what each stage sets up, when it is done, and what it records.

use super::run::{Run, RunError};
use super::series::SeriesRow;
use crate::dem::WallControl;
use crate::geometry::{Aabb, sphere_box_volume};
use crate::scenario::{Equilibrium, Stage};
use serde::{Deserialize, Serialize};

/// Progress inside the current stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum StageState {
    /// Not yet configured.
    Start,
    /// Isotropic compression: phase 1 (μ_prep) or 2 (final μ) of a preparation, or a consolidation (phase 2).
    Isotropic { phase: u8, start_step: u64 },
}

/// What a finished stage reports (SPEC 5.2).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StageSummary {
    pub kind: String,
    pub steps: u64,
    pub end_step: u64,
    pub time: f64,
    /// Pair-mean wall stresses (Pa).
    pub sigma: [f64; 3],
    /// (σ₊ − σ₋)/σ̄ per pair.
    pub imbalance: [f64; 3],
    pub ufr: f64,
    pub void_ratio: f64,
    pub porosity: f64,
    /// Void ratio and porosity of the box 2·D_max inside every wall (None if the sample is too small).
    pub void_ratio_interior: Option<f64>,
    pub porosity_interior: Option<f64>,
    pub z: f64,
    pub z_w: f64,
    pub box_lo: [f64; 3],
    pub box_hi: [f64; 3],
}

impl Run {
    pub(crate) fn series_every(&self) -> u64 {
        self.scenario.output.series_every
    }

    fn current(&self) -> &Stage {
        &self.scenario.stages[self.stage]
    }

    fn friction_or_material(&self, v: Option<f64>) -> f64 {
        v.unwrap_or(self.scenario.material.friction)
    }

    fn damping_or_material(&self, v: Option<f64>) -> f64 {
        v.unwrap_or(self.scenario.material.damping)
    }

    /// Configure the world for the current stage.
    pub(crate) fn begin_stage(&mut self) -> Result<(), RunError> {
        let step = self.world.step;
        self.volume_ref = self.world.walls.volume();
        match self.current().clone() {
            Stage::Prepare(p) => {
                self.world.law.set_friction(p.friction_prep);
                self.world.damping = self.damping_or_material(p.damping);
                self.world.walls.control = [WallControl::Stress {
                    target: p.pressure.0,
                }; 3];
                self.state = StageState::Isotropic {
                    phase: 1,
                    start_step: step,
                };
            }
            Stage::Consolidate(c) => {
                let mu = self.friction_or_material(c.friction);
                self.world.law.set_friction(mu);
                self.world.damping = self.damping_or_material(c.damping);
                self.world.walls.control = [WallControl::Stress {
                    target: c.pressure.0,
                }; 3];
                self.state = StageState::Isotropic {
                    phase: 2,
                    start_step: step,
                };
            }
            Stage::Desaturation(_) | Stage::Triaxial(_) => {
                return Err(RunError::Other(format!(
                    "stage {} ({}) is not available in this build",
                    self.stage,
                    self.current().kind()
                )));
            }
        }
        Ok(())
    }

    /// Every stress-controlled pair within `tol` of its target (SPEC 5.2).
    pub(crate) fn stresses_within(&self, tol: f64) -> bool {
        (0..3).all(|a| match self.world.walls.control[a] {
            WallControl::Stress { target } => {
                (self.world.walls.pair_stress(a) - target).abs() <= tol * target.abs()
            }
            _ => true,
        })
    }

    fn ufr(&self) -> f64 {
        self.world.stats.ufr(self.world.len())
    }

    fn not_converged(&self, start: u64, stop: &Equilibrium) -> Option<RunError> {
        let steps = self.world.step - start;
        (steps >= stop.max_steps).then(|| RunError::NotConverged {
            stage: self.stage,
            kind: self.current().kind(),
            steps,
            detail: format!(
                "pair stresses {:.4e} / {:.4e} / {:.4e} Pa, UFR {:.3e}",
                self.world.walls.pair_stress(0),
                self.world.walls.pair_stress(1),
                self.world.walls.pair_stress(2),
                self.ufr()
            ),
        })
    }

    /// Evaluate the stop criteria; true when the stage has ended.
    pub(crate) fn check_stage(&mut self) -> Result<bool, RunError> {
        let stage = self.current().clone();
        match (&stage, self.state.clone()) {
            (Stage::Prepare(p), StageState::Isotropic { phase, start_step }) => {
                let stop = p.stop();
                if let Some(e) = self.not_converged(start_step, &stop) {
                    return Err(e);
                }
                if phase == 1 {
                    if self.stresses_within(stop.stress_tolerance) {
                        // SPEC 5.2 stage 2: the final friction, until quasi-static.
                        let mu = self.friction_or_material(p.friction);
                        self.world.law.set_friction(mu);
                        self.state = StageState::Isotropic {
                            phase: 2,
                            start_step,
                        };
                    }
                    Ok(false)
                } else {
                    Ok(self.stresses_within(stop.stress_tolerance)
                        && self.ufr() < stop.ufr_tolerance)
                }
            }
            (Stage::Consolidate(c), StageState::Isotropic { start_step, .. }) => {
                let stop = c.stop();
                if let Some(e) = self.not_converged(start_step, &stop) {
                    return Err(e);
                }
                Ok(self.stresses_within(stop.stress_tolerance) && self.ufr() < stop.ufr_tolerance)
            }
            _ => Err(RunError::Other(format!(
                "stage {} is in an unexpected state",
                self.stage
            ))),
        }
    }

    /// The series row of the current step (SPEC 5.2, 2.4 monitors).
    pub(crate) fn series_row(&self) -> SeriesRow {
        let w = &self.world;
        let n = w.len() as f64;
        let stats = &w.stats;
        SeriesRow {
            stage: self.current().kind().to_string(),
            step: w.step,
            time: w.time,
            sigma: [
                w.walls.pair_stress(0),
                w.walls.pair_stress(1),
                w.walls.pair_stress(2),
            ],
            volumetric_strain: self.volumetric_strain(),
            void_ratio: self.void_ratio(),
            porosity: self.porosity(),
            // SPEC 6: Z = 2·N_c/N_p, Z_w = (2·N_c + N_w)/N_p.
            z: 2.0 * stats.contacts as f64 / n,
            z_w: (2.0 * stats.contacts as f64 + stats.wall_contacts as f64) / n,
            ufr: self.ufr(),
            kinetic_energy: stats.kinetic_energy,
            ..Default::default()
        }
    }

    /// Void ratio and porosity of the box 2·D_max inside the walls (SPEC 5.2).
    pub fn interior_void_ratio(&self) -> Option<(f64, f64)> {
        let w = &self.world;
        let inner = Aabb::new(w.walls.lo, w.walls.hi).shrunk(4.0 * w.particles.r_max());
        if !inner.is_valid() {
            return None;
        }
        let solid: f64 = w
            .particles
            .pos
            .iter()
            .zip(&w.particles.radius)
            .map(|(c, &r)| sphere_box_volume(*c, r, &inner))
            .sum();
        let v = inner.volume();
        Some(((v - solid) / solid, 1.0 - solid / v))
    }

    pub(crate) fn stage_summary(&self) -> StageSummary {
        let w = &self.world;
        let start = match self.state {
            StageState::Isotropic { start_step, .. } => start_step,
            StageState::Start => w.step,
        };
        let row = self.series_row();
        let interior = self.interior_void_ratio();
        StageSummary {
            kind: self.current().kind().to_string(),
            steps: w.step - start,
            end_step: w.step,
            time: w.time,
            sigma: row.sigma,
            imbalance: [
                w.walls.pair_imbalance(0),
                w.walls.pair_imbalance(1),
                w.walls.pair_imbalance(2),
            ],
            ufr: row.ufr,
            void_ratio: row.void_ratio,
            porosity: row.porosity,
            void_ratio_interior: interior.map(|x| x.0),
            porosity_interior: interior.map(|x| x.1),
            z: row.z,
            z_w: row.z_w,
            box_lo: w.walls.lo.to_array(),
            box_hi: w.walls.hi.to_array(),
        }
    }
}
