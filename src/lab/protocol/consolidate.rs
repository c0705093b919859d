//! Isotropic (re)consolidation to a pressure at the stage's friction, until quasi-static (model.md §5.2).

use super::settings_as_toml;
use super::shared::Frame;
use super::{Flow, StageProgress};
use crate::lab::run::{Run, RunError, RunIo};
use crate::lab::summary::StageSummary;
use crate::scenario::{Consolidate, StageKind};
use serde::{Deserialize, Serialize};

/// A running consolidation.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ConsolidateRun {
    /// The stage's settings.
    #[serde(with = "settings_as_toml")]
    pub settings: Consolidate,
    /// Step at which the stage began.
    pub start_step: u64,
}

impl ConsolidateRun {
    pub(super) fn begin(settings: Consolidate, run: &mut Run) -> Result<Self, RunError> {
        let mu = run.friction_or_material(settings.friction);
        run.configure(mu, settings.damping, settings.pressure.0);
        let held = run.scenario.capillary.suction.0;
        if run.coupling.suction != held {
            run.set_suction(held)?;
        }
        Ok(Self {
            settings,
            start_step: run.world.step,
        })
    }

    pub(super) fn after_step(
        &mut self,
        run: &mut Run,
        updated: bool,
        io: &mut dyn RunIo,
    ) -> Result<Flow, RunError> {
        let stop = self.settings.stop();
        if run
            .isotropic_step(self.start_step, &stop, updated, io)?
            .is_some()
            && run.equilibrium_reached(&stop, updated)?
        {
            return Ok(Flow::Done);
        }
        Ok(Flow::Continue)
    }

    pub(super) fn progress(&self, run: &Run) -> StageProgress {
        run.equilibrium_progress("consolidation", &self.settings.stop())
    }

    pub(super) fn summary(&self, run: &mut Run) -> Result<StageSummary, RunError> {
        run.base_summary(StageKind::Consolidate, self.start_step, Frame::of_run(run))
    }
}
