//! The desaturation test (model.md §5.3): suction steps at constant net stress, each held until equilibrium,
//! then recorded as a row of `desaturation.csv` (and a snapshot).

use super::settings_as_toml;
use super::shared::Frame;
use super::{Flow, Part, StageProgress};
use crate::lab::record::{DesatRow, swcc_fit};
use crate::lab::run::{Run, RunError, RunIo};
use crate::lab::summary::StageSummary;
use crate::pore::vg_saturation;
use crate::scenario::{Desaturation, StageKind};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A running desaturation test.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DesaturationRun {
    /// The stage's settings.
    #[serde(with = "settings_as_toml")]
    pub settings: Desaturation,
    /// The suction step being equilibrated (index into `settings.suctions`).
    pub index: usize,
    /// Step at which the stage began.
    pub start_step: u64,
    /// Step at which the current suction was set.
    pub level_start: u64,
    /// Positions at the start of the test (reference of the snapshots' displacements).
    pub displacement_ref: Vec<DVec3>,
}

impl DesaturationRun {
    pub(super) fn begin(settings: Desaturation, run: &mut Run) -> Result<Self, RunError> {
        let mu = run.friction_or_material(settings.friction);
        run.configure(mu, settings.damping, settings.net_stress.0);
        let displacement_ref = run.world.particles.pos.clone();
        run.set_suction(settings.suctions[0].0)?;
        let step = run.world.step;
        Ok(Self {
            settings,
            index: 0,
            start_step: step,
            level_start: step,
            displacement_ref,
        })
    }

    pub(super) fn after_step(
        &mut self,
        run: &mut Run,
        updated: bool,
        io: &mut dyn RunIo,
    ) -> Result<Flow, RunError> {
        let stop = self.settings.stop();
        if !run.level_equilibrated(self.level_start, &stop, updated, "desaturation step", io)? {
            return Ok(Flow::Continue);
        }
        self.record(run, io)?;
        let Some(next) = self.settings.suctions.get(self.index + 1) else {
            return Ok(Flow::Done);
        };
        run.set_suction(next.0)?;
        self.index += 1;
        self.level_start = run.world.step;
        Ok(Flow::Continue)
    }

    pub(super) fn frame(&self, run: &Run) -> Frame<'_> {
        Frame {
            reference: Some(&self.displacement_ref),
            ..Frame::of_run(run)
        }
    }

    /// The row (and the snapshot) of an equilibrated suction step.
    fn record(&self, run: &mut Run, io: &mut dyn RunIo) -> Result<(), RunError> {
        let (snap, a) = run.analysed(self.frame(run))?;
        let sat = run.saturation()?;
        let counts = a.capillary.unwrap_or_default();
        // s = 0 is the saturated state (model.md §3.7): no interfaces, every grain under water.
        let saturated = !run.coupling.active();
        let row = DesatRow {
            step: run.world.step,
            suction: run.coupling.suction,
            volumetric_strain: run.volumetric_strain(),
            void_ratio: run.void_ratio(),
            sr: sat.and_then(|s| {
                // model.md §4: beyond the voxel resolution Sr comes from the test's own curve (the one
                // reported and drawn), not from a fit of this packing alone; none below enough points.
                if s.extrapolated {
                    let fit = swcc_fit(&run.desat_rows).ok()?;
                    Some(vg_saturation(run.coupling.suction, fit.alpha, fit.n))
                } else {
                    Some(s.sr)
                }
            }),
            sr_extrapolated: sat.is_some_and(|s| s.extrapolated),
            capillary_force_mean: a.capillary_force_histogram.mean,
            n_fully_wetted: if saturated {
                run.world.len()
            } else {
                counts.n_fully_wetted
            },
            n_dry: if saturated { 0 } else { counts.n_dry },
            n_bridges: counts.n_bridges,
            n_hemisphere: counts.n_hemisphere,
            n_toroidal: counts.n_toroidal,
            n_ruptured: counts.n_ruptured,
            n_hemisphere_fallback: counts.n_hemisphere_fallback,
            mean_contact_stress: a.stress.contact.mean,
            mean_capillary_stress: a.stress.capillary.symmetric.mean,
            chi: a.stress.chi,
            chi_cap: a.stress.chi_cap,
            z: a.coordination.z,
            z_w: a.coordination.z_w,
            z_m: a.coordination.z_m,
            wetted_area: counts.wetted_area,
            wetted_area_pm: sat.map(|s| s.wetted_area).filter(|x| x.is_finite()),
            n_young_laplace: counts.n_young_laplace,
            n_pendular_hemisphere: counts.n_pendular_hemisphere,
            pendular_volume: counts.pendular_volume,
        };
        run.desat_rows.push(row);
        io.desaturation(run)?;
        if self.settings.snapshots {
            let label = format!("desat-{:02}-{}kPa", self.index, run.coupling.suction / 1e3);
            io.snapshot(run, &label, &snap, &a)?;
        }
        Ok(())
    }

    pub(super) fn progress(&self, run: &Run) -> StageProgress {
        StageProgress {
            suction: Some(run.coupling.suction),
            part: Some(Part {
                word: "step",
                index: self.index + 1,
                count: self.settings.suctions.len(),
            }),
            ..run.equilibrium_progress("suction step", &self.settings.stop())
        }
    }

    pub(super) fn summary(&self, run: &mut Run) -> Result<StageSummary, RunError> {
        run.base_summary(StageKind::Desaturation, self.start_step, self.frame(run))
    }
}
