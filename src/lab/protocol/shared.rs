//! What every protocol uses: the material defaults of a stage, the suction, the equilibrium tests of
//! model.md §5.2 and §3.7, the series rows and the common part of a stage's summary.

use super::{Driven, StageProgress};
use crate::dem::WallControl;
use crate::geometry::{Aabb, sphere_box_volume};
use crate::lab::run::{Run, RunError, RunIo};
use crate::lab::series::SeriesRow;
use crate::lab::summary::StageSummary;
use crate::scenario::{Equilibrium, StageKind};
use glam::DVec3;

/// Fewest steps between a capillary update and one that `update_at_rest` adds (model.md §3.7): about ten
/// times the time a stress wave takes to cross a 10,000-grain sample, so that the sample has answered the
/// forces of the last update before they are judged.
pub(crate) const REST_UPDATE_GAP: u64 = 1000;

/// What a snapshot takes from the stage that records it: the loading axis from which angular distributions
/// measure θ, and the reference positions of the displacements (None: zero displacements).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame<'a> {
    /// The loading axis (0, 1, 2).
    pub axis: usize,
    /// Reference positions of the displacements.
    pub reference: Option<&'a [DVec3]>,
}

impl Frame<'_> {
    /// The scenario's loading axis, without displacements.
    pub fn of_run(run: &Run) -> Frame<'static> {
        Frame {
            axis: run.scenario.dem.loading_axis.index(),
            reference: None,
        }
    }
}

impl Run {
    pub(crate) fn series_every(&self) -> u64 {
        self.scenario.output.series_every
    }

    /// The kind of the current stage.
    pub(crate) fn stage_kind(&self) -> StageKind {
        self.scenario.stages[self.stage].kind()
    }

    /// A stage's friction, or the material's.
    pub(crate) fn friction_or_material(&self, friction: Option<f64>) -> f64 {
        friction.unwrap_or(self.scenario.material.friction)
    }

    /// Set a stage's friction and damping (the material's where the stage sets none) and the same stress
    /// target on every wall pair.
    pub(crate) fn configure(&mut self, friction: f64, damping: Option<f64>, stress: f64) {
        self.world.law.set_friction(friction);
        self.world.damping = damping.unwrap_or(self.scenario.material.damping);
        self.world.walls.control = [WallControl::Stress { target: stress }; 3];
    }

    /// Change the suction; the held capillary forces follow at once (model.md §3.7).
    pub(crate) fn set_suction(&mut self, suction: f64) -> Result<(), RunError> {
        self.coupling
            .set_suction(&mut self.world, suction)
            .map_err(|e| RunError::Other(e.to_string()))
    }

    /// Every stress-controlled pair within `tol` of its target (model.md §5.2).
    pub(crate) fn stresses_within(&self, tol: f64) -> bool {
        (0..3).all(|a| match self.world.walls.control[a] {
            WallControl::Stress { target } => {
                (self.world.walls.pair_stress(a) - target).abs() <= tol * target.abs()
            }
            _ => true,
        })
    }

    /// Progress of an equilibrium (model.md §5.2): the mean stress of the stress-controlled pairs toward
    /// its target while a pair is outside the tolerance, then the UFR toward its tolerance. No end is known.
    pub(crate) fn equilibrium_progress(
        &self,
        phase: &'static str,
        stop: &Equilibrium,
    ) -> StageProgress {
        let walls = &self.world.walls;
        let (mut now, mut target, mut n) = (0.0, 0.0, 0.0);
        for a in 0..3 {
            if let WallControl::Stress { target: t } = walls.control[a] {
                now += walls.pair_stress(a);
                target += t;
                n += 1.0;
            }
        }
        let (what, now, target) = if n > 0.0 && !self.stresses_within(stop.stress_tolerance) {
            (Driven::Stress, now / n, target / n)
        } else {
            (Driven::Ufr, self.ufr(), stop.ufr_tolerance)
        };
        StageProgress {
            phase,
            suction: self.coupling.active().then_some(self.coupling.suction),
            part: None,
            what,
            now,
            target,
            fraction: None,
            steps_left: None,
        }
    }

    /// The unbalanced force ratio of the last monitored step.
    pub(crate) fn ufr(&self) -> f64 {
        self.world.stats.ufr(self.world.len())
    }

    /// An error once `stop.max_steps` steps have passed since `start` without equilibrium.
    pub(crate) fn not_converged(
        &self,
        start: u64,
        stop: &Equilibrium,
        what: &str,
    ) -> Result<(), RunError> {
        let steps = self.world.step - start;
        if steps < stop.max_steps {
            return Ok(());
        }
        Err(RunError::NotConverged {
            stage: self.stage,
            kind: self.stage_kind(),
            steps,
            detail: format!(
                "{what}: pair stresses {:.4e} / {:.4e} / {:.4e} Pa, UFR {:.3e}, suction {} Pa",
                self.world.walls.pair_stress(0),
                self.world.walls.pair_stress(1),
                self.world.walls.pair_stress(2),
                self.ufr(),
                self.coupling.suction
            ),
        })
    }

    /// Quasi-static at the stress targets (model.md §5.2): UFR and every stress-controlled pair within
    /// their tolerances.
    fn at_rest(&self, stop: &Equilibrium) -> bool {
        self.ufr() < stop.ufr_tolerance && self.stresses_within(stop.stress_tolerance)
    }

    /// model.md §3.7 / 5.2: quasi-static at the stress targets; under suction only when judged at a capillary
    /// update that changed Σ|F_c| by < 1 % and ε_v by < 1e-5.
    pub(crate) fn equilibrated(&self, stop: &Equilibrium, at_update: bool) -> bool {
        let mechanical = self.at_rest(stop);
        if !self.coupling.active() {
            return mechanical;
        }
        match (at_update, self.coupling.last_change) {
            (true, Some(c)) => mechanical && c.force_change < 0.01 && c.strain_change < 1e-5,
            _ => false,
        }
    }

    /// `equilibrated` at a check or a capillary update (`updated`), with `update_at_rest` (model.md §3.7): at a
    /// check between scheduled updates where the sample is at rest under suction, at least
    /// `REST_UPDATE_GAP` steps after the last update, the capillary forces are recomputed at once and the
    /// equilibrium is judged at that update.
    pub(crate) fn equilibrium_reached(
        &mut self,
        stop: &Equilibrium,
        updated: bool,
    ) -> Result<bool, RunError> {
        let step = self.world.step;
        let rest_update = stop.update_at_rest
            && !updated
            && self.coupling.active()
            && self
                .coupling
                .last_update
                .is_some_and(|last| step - last >= REST_UPDATE_GAP)
            && self.at_rest(stop);
        if rest_update {
            self.coupling
                .update_now(&mut self.world)
                .map_err(|e| RunError::Other(e.to_string()))?;
        }
        Ok(self.equilibrated(stop, updated || rest_update))
    }

    /// One step of an isotropic compression: a series row when due; then, at a check or a capillary update,
    /// the step limit. Returns None between checks, else whether this step is a check.
    pub(crate) fn isotropic_step(
        &mut self,
        start: u64,
        stop: &Equilibrium,
        updated: bool,
        io: &mut dyn RunIo,
    ) -> Result<Option<bool>, RunError> {
        let step = self.world.step;
        if step.is_multiple_of(self.series_every()) {
            let row = self.series_row();
            self.push_row(row, io)?;
        }
        let check = step.is_multiple_of(self.scenario.dem.check_every);
        if !(check || updated) {
            return Ok(None);
        }
        self.not_converged(start, stop, "isotropic compression")?;
        Ok(Some(check))
    }

    /// One step of a suction level (desaturation or triaxial path): a series row when due, then whether the
    /// level is equilibrated (model.md §3.7), judged at checks and capillary updates.
    pub(crate) fn level_equilibrated(
        &mut self,
        level_start: u64,
        stop: &Equilibrium,
        updated: bool,
        what: &str,
        io: &mut dyn RunIo,
    ) -> Result<bool, RunError> {
        let step = self.world.step;
        if step.is_multiple_of(self.series_every()) {
            let mut row = self.series_row();
            row.suction = Some(self.coupling.suction);
            self.push_row(row, io)?;
        }
        if !(step.is_multiple_of(self.scenario.dem.check_every) || updated) {
            return Ok(false);
        }
        self.not_converged(level_start, stop, what)?;
        self.equilibrium_reached(stop, updated)
    }

    /// Add a row to the series and tell `io`.
    pub(crate) fn push_row(&mut self, row: SeriesRow, io: &mut dyn RunIo) -> Result<(), RunError> {
        self.check_finite()?;
        self.series.push(row);
        io.series_row(self)
    }

    /// The series row of the current step from the cheap monitors (model.md §5.2, 2.4).
    pub(crate) fn series_row(&self) -> SeriesRow {
        let w = &self.world;
        let n = w.len() as f64;
        let stats = &w.stats;
        SeriesRow {
            stage: self.stage_kind(),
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
            // model.md §6: Z = 2·N_c/N_p, Z_w = (2·N_c + N_w)/N_p.
            z: 2.0 * stats.contacts as f64 / n,
            z_w: (2.0 * stats.contacts as f64 + stats.wall_contacts as f64) / n,
            ufr: self.ufr(),
            kinetic_energy: stats.kinetic_energy,
            ..SeriesRow::empty(self.stage_kind())
        }
    }

    /// Void ratio and porosity of the box 2·D_max inside the walls (model.md §5.2).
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

    /// What every stage reports at its end; the protocol adds its own fields.
    pub(crate) fn base_summary(
        &mut self,
        kind: StageKind,
        start_step: u64,
        frame: Frame,
    ) -> Result<StageSummary, RunError> {
        let (_, a) = self.analysed(frame)?;
        let row = self.series_row();
        let interior = self.interior_void_ratio();
        let w = &self.world;
        Ok(StageSummary {
            kind,
            steps: w.step - start_step,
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
            z: a.coordination.z,
            z_w: a.coordination.z_w,
            z_m: Some(a.coordination.z_m),
            rattler_fraction: Some(a.coordination.rattler_fraction),
            suction: self.coupling.suction,
            box_lo: w.walls.lo.to_array(),
            box_hi: w.walls.hi.to_array(),
            void_ratio_start_of_shear: None,
            suction_path: Vec::new(),
            peak_q: None,
            peak_axial_strain: None,
            residual_q: None,
            p_peak: None,
            p_residual: None,
            chi_start: None,
            chi_residual: None,
            sr_start: None,
            sr_residual: None,
            z_residual: None,
            capillary_updates: self.coupling.updates,
            friction_prep_trials: Vec::new(),
            seconds: self.compute_seconds - self.stage_seconds0,
            shear_seconds: None,
            shear_steps: None,
            final_q: None,
            final_volumetric_strain: None,
            z_peak: None,
            chi_peak: None,
        })
    }
}
