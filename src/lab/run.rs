//! A run: the scenario's stages driven over one DEM world, step by step, as small state machines. The whole
//! `Run` is the checkpoint: resuming it gives bitwise the result of an uninterrupted run.

use super::coupling::Coupling;
use super::protocol::{ActiveStage, Flow};
use super::record::DesatRow;
use super::series::SeriesRow;
use super::summary::StageSummary;
use crate::analysis::Analysis;
use crate::dem::{DemError, World};
use crate::scenario::{Scenario, StageKind};
use crate::snapshot::Snapshot;
use serde::{Deserialize, Serialize};

/// Why a run stopped before its end.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The DEM step failed.
    #[error(transparent)]
    Dem(#[from] DemError),
    /// A stage ran out of steps before its stop criteria held.
    #[error(
        "stage {stage} ({kind}) did not reach its stop criteria within {steps} steps ({detail})"
    )]
    NotConverged {
        /// Index of the stage.
        stage: usize,
        /// Its kind.
        kind: StageKind,
        /// Steps it ran.
        steps: u64,
        /// The state when it gave up.
        detail: String,
    },
    /// Writing an output failed.
    #[error("output: {0}")]
    Io(#[from] std::io::Error),
    /// The `RunIo` asked to stop after this step (`Control::Stop`): nothing was written after the step.
    #[error("stopped after step {step} as asked")]
    Stopped {
        /// The last step run.
        step: u64,
    },
    /// A particle's state became NaN or infinite: the run stops there, before the state reaches a file.
    #[error(
        "step {step}: particle {particle} has a non-finite {what} (the run diverged: try a smaller \
         dem.timestep_factor, more damping or a slower loading)"
    )]
    NonFinite {
        /// The step at which it was found.
        step: u64,
        /// The first such particle (index in the run's particle order).
        particle: usize,
        /// Which quantity: `position`, `velocity`, `angular velocity` or `capillary force`.
        what: &'static str,
    },
    /// Any other failure, with its message.
    #[error("{0}")]
    Other(String),
}

/// Whether a run goes on after a step (`RunIo::after_step`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop at once, writing nothing more: `run_to_end` returns `RunError::Stopped`.
    Stop,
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
    /// A time frame is due (`output.vtk_every`): write the state at this step, `axial_strain` that of a
    /// triaxial shear.
    fn frame(
        &mut self,
        _run: &Run,
        _snap: &Snapshot,
        _axial_strain: Option<f64>,
    ) -> Result<(), RunError> {
        Ok(())
    }
    /// Called after every check of the stop criteria.
    fn progress(&mut self, _run: &Run) {}
    /// Called right after the DEM step `step`, before anything records it.
    fn after_step(&mut self, _step: u64) -> Control {
        Control::Continue
    }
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
    /// The writer.
    pub io: I,
    /// Called at every progress check, after the writer's own `progress`.
    pub on_progress: F,
}

/// The `RunIo` methods that a wrapper hands to its writer `self.io` unchanged (every one but the
/// wrapper's own `progress` and `after_step`).
macro_rules! forward_writes {
    () => {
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
        fn frame(
            &mut self,
            run: &Run,
            snap: &Snapshot,
            axial_strain: Option<f64>,
        ) -> Result<(), RunError> {
            self.io.frame(run, snap, axial_strain)
        }
    };
}

impl<I: RunIo, F: FnMut(&Run)> RunIo for WithProgress<I, F> {
    forward_writes!();
    fn progress(&mut self, run: &Run) {
        self.io.progress(run);
        (self.on_progress)(run);
    }
    fn after_step(&mut self, step: u64) -> Control {
        self.io.after_step(step)
    }
}

/// A `RunIo` that writes through `io` and stops the run right after step `step`, as if the process were killed
/// there (tests of resuming: the folder holds what the last checkpoint wrote).
pub struct StopAt<I> {
    /// The writer.
    pub io: I,
    /// The last step to run.
    pub step: u64,
}

impl<I: RunIo> RunIo for StopAt<I> {
    forward_writes!();
    fn progress(&mut self, run: &Run) {
        self.io.progress(run);
    }
    fn after_step(&mut self, step: u64) -> Control {
        if step == self.step {
            return Control::Stop;
        }
        self.io.after_step(step)
    }
}

/// Keep the scenario as TOML text inside the binary checkpoint (its unit fields need a self-describing format).
mod scenario_as_toml {
    use crate::scenario::Scenario;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(scenario: &Scenario, ser: S) -> Result<S::Ok, S::Error> {
        ser.serialize_str(&scenario.to_toml())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(de: D) -> Result<Scenario, D::Error> {
        let text = String::deserialize(de)?;
        Scenario::from_resolved(&text, "checkpoint").map_err(serde::de::Error::custom)
    }
}

/// A run of a scenario's stages over one DEM world; the whole `Run` is the checkpoint.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Run {
    /// The resolved scenario.
    #[serde(with = "scenario_as_toml")]
    pub scenario: Scenario,
    /// The DEM state.
    pub world: World,
    /// Index of the current stage.
    pub stage: usize,
    /// The current stage's protocol. None before a stage has begun: it begins at the next step. While a
    /// protocol handles a step it is out of the run, so `RunIo` calls made then see None here.
    pub active: Option<ActiveStage>,
    /// The rows of `series.csv`.
    pub series: Vec<SeriesRow>,
    /// What every finished stage reported.
    pub summaries: Vec<StageSummary>,
    /// Box volume at the start of the current stage (reference of the volumetric strain).
    pub volume_ref: f64,
    /// Σ 4/3·π·R³.
    pub solid_volume: f64,
    /// Every stage has ended.
    pub finished: bool,
    /// Capillary forces held by the DEM (model.md §3.7).
    pub coupling: Coupling,
    /// Equilibrated desaturation steps (the rows of `desaturation.csv`).
    pub desat_rows: Vec<DesatRow>,
    /// `compute_seconds` when the current stage began.
    pub stage_seconds0: f64,
    /// Wall-clock seconds spent stepping, over all sittings (not part of the bitwise-reproducible outputs).
    pub compute_seconds: f64,
}

impl Run {
    /// Refuse a state with a non-finite particle (`RunError::NonFinite`), naming the first one; checked at
    /// every series row, a pass over the particles every `series_every` steps.
    pub fn check_finite(&self) -> Result<(), RunError> {
        let p = &self.world.particles;
        let fields: [(&'static str, &[glam::DVec3]); 4] = [
            ("position", &p.pos),
            ("velocity", &p.vel),
            ("angular velocity", &p.omega),
            ("capillary force", &p.ext_force),
        ];
        for (what, values) in fields {
            if let Some(particle) = values.iter().position(|v| !v.is_finite()) {
                return Err(RunError::NonFinite {
                    step: self.world.step,
                    particle,
                    what,
                });
            }
        }
        Ok(())
    }

    /// A run of `scenario` from `world`.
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
            active: None,
            series: Vec::new(),
            summaries: Vec::new(),
            volume_ref,
            solid_volume,
            finished: false,
            coupling,
            desat_rows: Vec::new(),
            stage_seconds0: 0.0,
            compute_seconds: 0.0,
        }
    }

    /// Void ratio of the box.
    pub fn void_ratio(&self) -> f64 {
        (self.world.walls.volume() - self.solid_volume) / self.solid_volume
    }

    /// Porosity of the box.
    pub fn porosity(&self) -> f64 {
        1.0 - self.solid_volume / self.world.walls.volume()
    }

    /// Volumetric strain since the start of the stage, compression positive.
    pub fn volumetric_strain(&self) -> f64 {
        1.0 - self.world.walls.volume() / self.volume_ref
    }

    /// The axial strain of a triaxial test that is shearing (for progress displays).
    pub fn axial_strain(&self) -> Option<f64> {
        self.active.as_ref().and_then(|a| a.axial_strain(self))
    }

    /// Drive every remaining stage to its end, or until `io` says stop (`RunError::Stopped`).
    pub fn run_to_end(&mut self, io: &mut dyn RunIo) -> Result<(), RunError> {
        let checkpoint_every = self.scenario.output.checkpoint_every;
        let check_every = self.scenario.dem.check_every;
        let vtk_every = self.scenario.output.vtk_every;
        let started = std::time::Instant::now();
        let base_seconds = self.compute_seconds;
        // Compute time over all sittings, brought up to date before anything that records it.
        let clock =
            |run: &mut Run| run.compute_seconds = base_seconds + started.elapsed().as_secs_f64();
        while !self.finished {
            let mut stage = match self.active.take() {
                Some(stage) => stage,
                None => self.begin_stage()?,
            };
            let mut flow = self.step(&mut stage, io);
            let step = self.world.step;
            // By the step number alone, so that a resumed run writes the frames of an uninterrupted one.
            if vtk_every > 0 && step.is_multiple_of(vtk_every) && flow.is_ok() {
                flow = self.frame(&stage, io).and(flow);
            }
            match flow {
                Ok(Flow::Continue) => self.active = Some(stage),
                Ok(Flow::Done) => {
                    let done = self.stage;
                    clock(self);
                    self.end_stage(stage)?;
                    io.stage_end(self, done)?;
                    io.checkpoint(self)?;
                }
                Err(e) => {
                    self.active = Some(stage);
                    return Err(e);
                }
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

    /// One DEM step, the capillary update if due, then the stage's own step.
    fn step(&mut self, stage: &mut ActiveStage, io: &mut dyn RunIo) -> Result<Flow, RunError> {
        // Monitors (UFR, energy) only where a check, a row or a capillary update reads them.
        self.world.monitor = self.monitor_next(stage);
        self.world.step()?;
        let step = self.world.step;
        if io.after_step(step) == Control::Stop {
            return Err(RunError::Stopped { step });
        }
        let updated = self
            .coupling
            .after_step(&mut self.world)
            .map_err(|e| RunError::Other(e.to_string()))?;
        stage.after_step(self, updated, io)
    }

    /// The time frame of this step, without analysis: the state seen from the stage, with the bridges of
    /// the last capillary update (recomputed from its positions after a restart, as for a snapshot).
    fn frame(&mut self, stage: &ActiveStage, io: &mut dyn RunIo) -> Result<(), RunError> {
        let snap = self.snapshot(stage.frame(self))?;
        io.frame(self, &snap, stage.axial_strain(self))
    }

    /// Whether the next step needs the monitors (a check, a series row, a possible capillary update).
    fn monitor_next(&self, stage: &ActiveStage) -> bool {
        let next = self.world.step + 1;
        next.is_multiple_of(self.scenario.dem.check_every)
            || next.is_multiple_of(stage.record_every(self))
            || self.coupling.may_update_at(next)
    }

    /// Configure the world for the current stage.
    fn begin_stage(&mut self) -> Result<ActiveStage, RunError> {
        self.volume_ref = self.world.walls.volume();
        self.stage_seconds0 = self.compute_seconds;
        let settings = self.scenario.stages[self.stage].clone();
        ActiveStage::begin(settings, self)
    }

    fn end_stage(&mut self, stage: ActiveStage) -> Result<(), RunError> {
        let summary = stage.summary(self)?;
        self.summaries.push(summary);
        self.stage += 1;
        if self.stage >= self.scenario.stages.len() {
            self.finished = true;
        }
        Ok(())
    }
}
