//! The stages of a run as protocols (model.md §5): each kind of stage is one type, in its own file, that owns
//! its settings and its progress. `ActiveStage` is the one place that lists them; a new kind of stage is a new
//! file here and one arm of each `match` below.

mod consolidate;
mod desaturation;
mod prepare;
pub(crate) mod shared;
pub mod triaxial;

pub use consolidate::ConsolidateRun;
pub use desaturation::DesaturationRun;
pub use prepare::{Bisection, PreparePhase, PrepareRun};
pub use triaxial::{Shear, TriaxialPhase, TriaxialRun, suction_path};

use super::run::{Run, RunError, RunIo};
use super::summary::StageSummary;
use crate::scenario::{Stage, StageKind};
use serde::{Deserialize, Serialize};

/// What a stage says after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// The stage goes on.
    Continue,
    /// The stage has reached its end.
    Done,
}

/// The quantity a stage drives toward its target, for progress displays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Driven {
    /// The axial strain of a triaxial shear (a fraction; displayed in %).
    AxialStrain,
    /// The mean stress of the stress-controlled wall pairs (Pa; displayed in kPa).
    Stress,
    /// The unbalanced force ratio, down to its tolerance.
    Ufr,
}

/// One of a series of parts of a stage: the third of six suction steps, the second bisection trial of at most
/// ten.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Part {
    /// What the parts are ("step", "trial").
    pub word: &'static str,
    /// Which runs, from 1.
    pub index: usize,
    /// How many there are (at most).
    pub count: usize,
}

/// Where a stage is on its way (read-only, for progress displays): what it drives, from where to where, and
/// how far it is where its end is known in advance. Equilibria have no known end: their `fraction` and
/// `steps_left` are None.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageProgress {
    /// What the stage does now, in words ("compression", "settling", "suction step", "shearing").
    pub phase: &'static str,
    /// The suction the stage holds (Pa), where it sets one.
    pub suction: Option<f64>,
    /// Which of a series of parts (suction steps, bisection trials) runs.
    pub part: Option<Part>,
    /// The quantity driven.
    pub what: Driven,
    /// Its value now.
    pub now: f64,
    /// Its target.
    pub target: f64,
    /// Fraction of the way to the target, where the stage's end is known (a strain target).
    pub fraction: Option<f64>,
    /// DEM steps to the target at the stage's prescribed rate, where known.
    pub steps_left: Option<f64>,
}

/// The stage being run, with its settings and its progress; part of the checkpoint.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum ActiveStage {
    /// An isotropic preparation.
    Prepare(PrepareRun),
    /// An isotropic consolidation.
    Consolidate(ConsolidateRun),
    /// A desaturation test.
    Desaturation(DesaturationRun),
    /// A triaxial test.
    Triaxial(TriaxialRun),
}

impl ActiveStage {
    /// Configure the world for the stage `settings` describes and start it.
    pub(crate) fn begin(settings: Stage, run: &mut Run) -> Result<Self, RunError> {
        Ok(match settings {
            Stage::Prepare(p) => Self::Prepare(PrepareRun::begin(p, run)?),
            Stage::Consolidate(c) => Self::Consolidate(ConsolidateRun::begin(c, run)?),
            Stage::Desaturation(d) => Self::Desaturation(DesaturationRun::begin(d, run)?),
            Stage::Triaxial(t) => Self::Triaxial(TriaxialRun::begin(t, run)?),
        })
    }

    /// After each step (`updated`: a capillary update ran): stop criteria, rows and snapshots.
    pub(crate) fn after_step(
        &mut self,
        run: &mut Run,
        updated: bool,
        io: &mut dyn RunIo,
    ) -> Result<Flow, RunError> {
        match self {
            Self::Prepare(p) => p.after_step(run, updated, io),
            Self::Consolidate(c) => c.after_step(run, updated, io),
            Self::Desaturation(d) => d.after_step(run, updated, io),
            Self::Triaxial(t) => t.after_step(run, updated, io),
        }
    }

    /// What the stage reports at its end.
    pub(crate) fn summary(&self, run: &mut Run) -> Result<StageSummary, RunError> {
        match self {
            Self::Prepare(p) => p.summary(run),
            Self::Consolidate(c) => c.summary(run),
            Self::Desaturation(d) => d.summary(run),
            Self::Triaxial(t) => t.summary(run),
        }
    }

    /// The stage's kind.
    pub fn kind(&self) -> StageKind {
        match self {
            Self::Prepare(_) => StageKind::Prepare,
            Self::Consolidate(_) => StageKind::Consolidate,
            Self::Desaturation(_) => StageKind::Desaturation,
            Self::Triaxial(_) => StageKind::Triaxial,
        }
    }

    /// Steps between two rows of `series.csv` now.
    pub(crate) fn record_every(&self, run: &Run) -> u64 {
        match self {
            Self::Triaxial(t) => t.record_every(run),
            Self::Prepare(_) | Self::Consolidate(_) | Self::Desaturation(_) => run.series_every(),
        }
    }

    /// What a snapshot of the stage sees now: its loading axis and the reference of its displacements.
    pub(crate) fn frame(&self, run: &Run) -> shared::Frame<'_> {
        match self {
            Self::Triaxial(t) => t.frame(run),
            Self::Desaturation(d) => d.frame(run),
            Self::Prepare(_) | Self::Consolidate(_) => shared::Frame::of_run(run),
        }
    }

    /// What the stage drives now and how far it is (for progress displays; changes nothing).
    pub fn progress(&self, run: &Run) -> StageProgress {
        match self {
            Self::Prepare(p) => p.progress(run),
            Self::Consolidate(c) => c.progress(run),
            Self::Desaturation(d) => d.progress(run),
            Self::Triaxial(t) => t.progress(run),
        }
    }

    /// The axial strain of a triaxial test that is shearing (for progress displays).
    pub fn axial_strain(&self, run: &Run) -> Option<f64> {
        match self {
            Self::Triaxial(t) => t.axial_strain(run),
            Self::Prepare(_) | Self::Consolidate(_) | Self::Desaturation(_) => None,
        }
    }
}

/// A stage's settings inside the binary checkpoint: as TOML text, like the scenario (their unit fields need a
/// self-describing format).
mod settings_as_toml {
    use serde::de::{DeserializeOwned, Error as _};
    use serde::ser::Error as _;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<T: Serialize, S: Serializer>(settings: &T, ser: S) -> Result<S::Ok, S::Error> {
        ser.serialize_str(&toml::to_string(settings).map_err(S::Error::custom)?)
    }

    pub fn deserialize<'de, T: DeserializeOwned, D: Deserializer<'de>>(
        de: D,
    ) -> Result<T, D::Error> {
        let text = String::deserialize(de)?;
        toml::from_str(&text).map_err(D::Error::custom)
    }
}
