//! The preparation (model.md §5.2): isotropic compression of the random cloud at μ_prep to the pressure, then
//! the final μ until quasi-static; with `target_void_ratio`, a bisection of μ_prep over trials from the same
//! cloud.

use super::settings_as_toml;
use super::shared::Frame;
use super::{Flow, Part, StageProgress};
use crate::dem::World;
use crate::lab::run::{Run, RunError, RunIo};
use crate::lab::summary::StageSummary;
use crate::scenario::{Prepare, StageKind};
use serde::{Deserialize, Serialize};

/// μ_prep bounds of the bisection.
pub const MU_RANGE: (f64, f64) = (1e-4, 1.0);
/// A trial within this of the target void ratio ends the bisection.
pub const VOID_RATIO_TOLERANCE: f64 = 0.005;
/// Most trials of a bisection.
pub const MAX_TRIALS: usize = 10;

/// The two phases of a preparation (model.md §5.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PreparePhase {
    /// Compression at μ_prep until every pair is at the pressure.
    Compress,
    /// At the final μ until quasi-static.
    Settle,
}

/// Bisection of the preparation friction for a target void ratio (model.md §5.2 `target_void_ratio`): every
/// trial prepares the same initial cloud with another μ_prep, in log μ between `MU_RANGE`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Bisection {
    /// The cloud every trial starts from.
    pub cloud: Box<World>,
    /// (μ_prep, void ratio) of every finished trial, in order.
    pub trials: Vec<(f64, f64)>,
    /// μ_prep of the running trial.
    pub mu: f64,
    /// The finished trial closest to the target so far.
    pub best: Option<Box<World>>,
}

/// A running preparation.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PrepareRun {
    /// The stage's settings.
    #[serde(with = "settings_as_toml")]
    pub settings: Prepare,
    /// Where the (current trial's) compression is.
    pub phase: PreparePhase,
    /// Step at which the current trial began.
    pub start_step: u64,
    /// The bisection, with `target_void_ratio`.
    pub bisection: Option<Bisection>,
}

impl PrepareRun {
    pub(super) fn begin(settings: Prepare, run: &mut Run) -> Result<Self, RunError> {
        let bisection = settings.target_void_ratio.map(|_| Bisection {
            cloud: Box::new(run.world.clone()),
            trials: Vec::new(),
            mu: MU_RANGE.0,
            best: None,
        });
        let mut prepare = Self {
            settings,
            phase: PreparePhase::Compress,
            start_step: run.world.step,
            bisection,
        };
        prepare.start_trial(run)?;
        Ok(prepare)
    }

    /// Compression at this trial's μ_prep, at the suction the scenario holds.
    fn start_trial(&mut self, run: &mut Run) -> Result<(), RunError> {
        let mu_prep = self
            .bisection
            .as_ref()
            .map_or(self.settings.friction_prep, |b| b.mu);
        run.configure(mu_prep, self.settings.damping, self.settings.pressure.0);
        run.set_suction(run.scenario.capillary.suction.0)?;
        self.phase = PreparePhase::Compress;
        self.start_step = run.world.step;
        Ok(())
    }

    pub(super) fn after_step(
        &mut self,
        run: &mut Run,
        updated: bool,
        io: &mut dyn RunIo,
    ) -> Result<Flow, RunError> {
        let stop = self.settings.stop();
        let Some(check) = run.isotropic_step(self.start_step, &stop, updated, io)? else {
            return Ok(Flow::Continue);
        };
        match self.phase {
            PreparePhase::Compress => {
                if check && run.stresses_within(stop.stress_tolerance) {
                    // model.md §5.2 stage 2: the final friction, until quasi-static.
                    let mu = run.friction_or_material(self.settings.friction);
                    run.world.law.set_friction(mu);
                    self.phase = PreparePhase::Settle;
                }
                Ok(Flow::Continue)
            }
            PreparePhase::Settle if !run.equilibrium_reached(&stop, updated)? => Ok(Flow::Continue),
            PreparePhase::Settle => match self.settings.target_void_ratio {
                Some(target) => self.next_trial(run, target),
                None => Ok(Flow::Done),
            },
        }
    }

    /// A bisection trial has reached equilibrium: record it, then start the next or keep the best.
    fn next_trial(&mut self, run: &mut Run, target: f64) -> Result<Flow, RunError> {
        let e = run.void_ratio();
        let b = self
            .bisection
            .as_mut()
            .ok_or_else(|| RunError::Other("a target void ratio without its bisection".into()))?;
        b.trials.push((b.mu, e));
        let closest = b
            .trials
            .iter()
            .map(|t| (t.1 - target).abs())
            .fold(f64::INFINITY, f64::min);
        if (e - target).abs() <= closest {
            b.best = Some(Box::new(run.world.clone()));
        }
        let n = b.trials.len();
        let done = closest <= VOID_RATIO_TOLERANCE || n >= MAX_TRIALS;
        if n == 2 {
            // e grows with μ_prep: the two ends must bracket the target.
            let (lo, hi) = (b.trials[0].1, b.trials[1].1);
            if target < lo.min(hi) || target > lo.max(hi) {
                return Err(RunError::Other(format!(
                    "stages[{}].target_void_ratio = {target}: not reachable with friction_prep in [{}, {}] (e = {lo:.4} and {hi:.4})",
                    run.stage, MU_RANGE.0, MU_RANGE.1
                )));
            }
        }
        if done
            && n >= 2
            && let Some(best) = b.best.take()
        {
            restore(run, *best);
            return Ok(Flow::Done);
        }
        b.mu = next_mu(&b.trials, target);
        // Start the next trial from the same cloud; the step counter keeps running.
        restore(run, (*b.cloud).clone());
        run.volume_ref = run.world.walls.volume();
        self.start_trial(run)?;
        Ok(Flow::Continue)
    }

    pub(super) fn progress(&self, run: &Run) -> StageProgress {
        let phase = match self.phase {
            PreparePhase::Compress => "compression",
            PreparePhase::Settle => "settling",
        };
        StageProgress {
            part: self.bisection.as_ref().map(|b| Part {
                word: "trial",
                index: b.trials.len() + 1,
                count: MAX_TRIALS,
            }),
            ..run.equilibrium_progress(phase, &self.settings.stop())
        }
    }

    pub(super) fn summary(&self, run: &mut Run) -> Result<StageSummary, RunError> {
        let mut summary =
            run.base_summary(StageKind::Prepare, self.start_step, Frame::of_run(run))?;
        if let Some(b) = &self.bisection {
            summary.friction_prep_trials = b.trials.clone();
        }
        Ok(summary)
    }
}

/// μ_prep of the next trial: the upper bound after the first, then bisection in log μ between the closest
/// trials below and above the target.
fn next_mu(trials: &[(f64, f64)], target: f64) -> f64 {
    if trials.len() == 1 {
        return MU_RANGE.1;
    }
    let below = trials
        .iter()
        .filter(|t| t.1 <= target)
        .map(|t| t.0)
        .fold(MU_RANGE.0, f64::max);
    let above = trials
        .iter()
        .filter(|t| t.1 > target)
        .map(|t| t.0)
        .fold(MU_RANGE.1, f64::min);
    (below * above).sqrt()
}

/// Put `world` in place of the run's, keeping the step counter and the clock running.
fn restore(run: &mut Run, mut world: World) {
    world.step = run.world.step;
    world.time = run.world.time;
    run.world = world;
}
