//! A run: the scenario's stages driven over one DEM world, step by step, as small state machines. The whole
//! `Run` is the checkpoint: resuming it gives bitwise the result of an uninterrupted run.

use super::coupling::Coupling;
use super::record::DesatRow;
use super::series::SeriesRow;
use super::stage::{StageState, StageSummary};
use crate::analysis::Analysis;
use crate::dem::{DemError, World};
use crate::scenario::Scenario;
use crate::snapshot::Snapshot;
use glam::DVec3;
use serde::{Deserialize, Serialize};

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Dem(#[from] DemError),
    #[error(
        "stage {stage} ({kind}) did not reach its stop criteria within {steps} steps ({detail})"
    )]
    NotConverged {
        stage: usize,
        kind: &'static str,
        steps: u64,
        detail: String,
    },
    #[error("output: {0}")]
    Io(#[from] std::io::Error),
    #[error("{0}")]
    Other(String),
}

/// What a run needs from the outside world: files and a progress display.
pub trait RunIo {
    /// Persist the complete state.
    fn checkpoint(&mut self, run: &Run) -> Result<(), RunError>;
    /// A stage has ended: write its results.
    fn stage_end(&mut self, run: &Run, stage: usize) -> Result<(), RunError>;
    /// A row was added to the series.
    fn series_row(&mut self, _run: &Run) -> Result<(), RunError> {
        Ok(())
    }
    /// A desaturation step was recorded.
    fn desaturation(&mut self, _run: &Run) -> Result<(), RunError> {
        Ok(())
    }
    /// A snapshot is due: write its files.
    fn snapshot(
        &mut self,
        _run: &Run,
        _label: &str,
        _snap: &Snapshot,
        _analysis: &Analysis,
    ) -> Result<(), RunError> {
        Ok(())
    }
    /// Called after every check of the stop criteria.
    fn progress(&mut self, _run: &Run) {}
}

/// A `RunIo` that writes nothing: runs kept in memory (calibrations, benchmarks, tests).
pub struct NoFiles;

impl RunIo for NoFiles {
    fn checkpoint(&mut self, _: &Run) -> Result<(), RunError> {
        Ok(())
    }
    fn stage_end(&mut self, _: &Run, _: usize) -> Result<(), RunError> {
        Ok(())
    }
}

/// A `RunIo` that writes through `io` and also hands every progress check to `on_progress` (a terminal bar,
/// a campaign's overview), so the writers are never wrapped method by method.
pub struct WithProgress<I, F> {
    pub io: I,
    pub on_progress: F,
}

impl<I: RunIo, F: FnMut(&Run)> RunIo for WithProgress<I, F> {
    fn checkpoint(&mut self, run: &Run) -> Result<(), RunError> {
        self.io.checkpoint(run)
    }
    fn stage_end(&mut self, run: &Run, stage: usize) -> Result<(), RunError> {
        self.io.stage_end(run, stage)
    }
    fn series_row(&mut self, run: &Run) -> Result<(), RunError> {
        self.io.series_row(run)
    }
    fn desaturation(&mut self, run: &Run) -> Result<(), RunError> {
        self.io.desaturation(run)
    }
    fn snapshot(
        &mut self,
        run: &Run,
        label: &str,
        snap: &Snapshot,
        analysis: &Analysis,
    ) -> Result<(), RunError> {
        self.io.snapshot(run, label, snap, analysis)
    }
    fn progress(&mut self, run: &Run) {
        self.io.progress(run);
        (self.on_progress)(run);
    }
}

/// Keep the scenario as TOML text inside the binary checkpoint (its unit fields need a self-describing format).
mod scenario_as_toml {
    use crate::scenario::Scenario;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(s: &Scenario, ser: S) -> Result<S::Ok, S::Error> {
        ser.serialize_str(&s.to_toml())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(de: D) -> Result<Scenario, D::Error> {
        let text = String::deserialize(de)?;
        Scenario::from_toml(&text, "checkpoint").map_err(serde::de::Error::custom)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Run {
    #[serde(with = "scenario_as_toml")]
    pub scenario: Scenario,
    pub world: World,
    /// Index of the current stage.
    pub stage: usize,
    pub state: StageState,
    pub series: Vec<SeriesRow>,
    pub summaries: Vec<StageSummary>,
    /// Box volume at the start of the current stage (reference of the volumetric strain).
    pub volume_ref: f64,
    /// Σ 4/3·π·R³.
    pub solid_volume: f64,
    pub finished: bool,
    /// Capillary forces held by the DEM (model.md §3.7).
    pub coupling: Coupling,
    /// Equilibrated desaturation steps.
    pub desat_rows: Vec<DesatRow>,
    /// Reference positions of the displacements (start of the current test).
    pub displacement_ref: Vec<DVec3>,
    /// A running `target_void_ratio` bisection of the preparation.
    pub bisection: Option<super::stage::Bisection>,
    /// `compute_seconds` when the current stage began.
    pub stage_seconds0: f64,
    /// Wall-clock seconds spent stepping, over all sittings (not part of the bitwise-reproducible outputs).
    pub compute_seconds: f64,
}

impl Run {
    pub fn new(scenario: Scenario, world: World) -> Self {
        let coupling = Coupling::new(&scenario.capillary);
        Self::start(scenario, world, coupling)
    }

    /// A new run of `scenario` that starts from the final state of `previous` (model.md §5.5 `sample.from`):
    /// the complete mechanical state, contact histories and held capillary forces included, so that the
    /// branched test is the same as the chained run.
    pub fn branch(scenario: Scenario, previous: Run) -> Self {
        let mut coupling = previous.coupling;
        coupling.reconfigure(&scenario.capillary);
        Self::start(scenario, previous.world, coupling)
    }

    fn start(scenario: Scenario, world: World, coupling: Coupling) -> Self {
        let solid_volume = world.particles.solid_volume();
        let volume_ref = world.walls.volume();
        Self {
            scenario,
            world,
            stage: 0,
            state: StageState::Start,
            series: Vec::new(),
            summaries: Vec::new(),
            volume_ref,
            solid_volume,
            finished: false,
            coupling,
            desat_rows: Vec::new(),
            displacement_ref: Vec::new(),
            bisection: None,
            stage_seconds0: 0.0,
            compute_seconds: 0.0,
        }
    }

    pub fn void_ratio(&self) -> f64 {
        (self.world.walls.volume() - self.solid_volume) / self.solid_volume
    }

    pub fn porosity(&self) -> f64 {
        1.0 - self.solid_volume / self.world.walls.volume()
    }

    /// Volumetric strain since the start of the stage, compression positive.
    pub fn volumetric_strain(&self) -> f64 {
        1.0 - self.world.walls.volume() / self.volume_ref
    }

    /// Drive every remaining stage to its end. `abort_at_step` stops the process abruptly at that step
    /// (for testing resume: as if the run were killed).
    pub fn run_to_end(
        &mut self,
        io: &mut dyn RunIo,
        abort_at_step: Option<u64>,
    ) -> Result<(), RunError> {
        let checkpoint_every = self.scenario.output.checkpoint_every;
        let check_every = self.scenario.dem.check_every;
        let started = std::time::Instant::now();
        let base_seconds = self.compute_seconds;
        // Compute time over all sittings, brought up to date before anything that records it.
        let clock =
            |run: &mut Run| run.compute_seconds = base_seconds + started.elapsed().as_secs_f64();
        while !self.finished {
            if matches!(self.state, StageState::Start) {
                self.begin_stage()?;
            }
            // Monitors (UFR, energy) only where a check, a row or a capillary update reads them.
            self.world.monitor = self.monitor_next();
            self.world.step()?;
            let step = self.world.step;
            if abort_at_step == Some(step) {
                std::process::exit(137);
            }
            let updated = self
                .coupling
                .after_step(&mut self.world)
                .map_err(|e| RunError::Other(e.to_string()))?;
            if self.after_step(updated, io)? {
                let done = self.stage;
                clock(self);
                self.end_stage()?;
                io.stage_end(self, done)?;
                io.checkpoint(self)?;
            }
            if step.is_multiple_of(check_every) {
                clock(self);
                io.progress(self);
            }
            if checkpoint_every > 0 && step.is_multiple_of(checkpoint_every) && !self.finished {
                clock(self);
                io.checkpoint(self)?;
            }
        }
        clock(self);
        Ok(())
    }

    fn end_stage(&mut self) -> Result<(), RunError> {
        let summary = self.stage_summary()?;
        self.summaries.push(summary);
        self.bisection = None;
        self.stage += 1;
        self.state = StageState::Start;
        if self.stage >= self.scenario.stages.len() {
            self.finished = true;
        }
        Ok(())
    }
}
