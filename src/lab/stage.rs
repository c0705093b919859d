//! The stage machines: what each stage sets up, when it is done, and what it records (model.md §5).

use super::record::DesatRow;
use super::run::{Run, RunError, RunIo};
use super::series::SeriesRow;
use crate::dem::WallControl;
use crate::geometry::{Aabb, sphere_box_volume};
use crate::scenario::{Equilibrium, Stage, SuctionPath, paper_suctions};
use serde::{Deserialize, Serialize};

/// Progress inside the current stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum StageState {
    /// Not yet configured.
    Start,
    /// Isotropic compression: phase 1 (μ_prep) or 2 (final μ) of a preparation, or a consolidation (phase 2).
    Isotropic {
        phase: u8,
        start_step: u64,
    },
    /// Desaturation: equilibrating suction step `index` since `level_start`.
    Desaturation {
        index: usize,
        start_step: u64,
        level_start: u64,
    },
    /// Triaxial: equilibrating suction `path[index]` at σ3 on every wall, then shearing.
    TriaxialPath {
        path: Vec<f64>,
        index: usize,
        start_step: u64,
        level_start: u64,
    },
    TriaxialShear(Shear),
}

/// Bisection of the preparation friction for a target void ratio (model.md §5.2 `target_void_ratio`): every
/// trial prepares the same initial cloud with another μ_prep, in log μ between `MU_RANGE`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Bisection {
    pub cloud: Box<crate::dem::World>,
    /// (μ_prep, void ratio) of every finished trial, in order.
    pub trials: Vec<(f64, f64)>,
    pub mu: f64,
    pub best: Option<Box<crate::dem::World>>,
}

/// μ_prep bounds of the bisection.
pub const MU_RANGE: (f64, f64) = (1e-4, 1.0);
/// A trial within this of the target void ratio ends the bisection.
pub const VOID_RATIO_TOLERANCE: f64 = 0.005;
/// Most trials of a bisection.
pub const MAX_TRIALS: usize = 10;

/// The shearing phase of a triaxial test (model.md §5.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shear {
    pub start_step: u64,
    pub shear_start: u64,
    pub axis: usize,
    /// Axial length and box volume at the start of shear.
    pub length0: f64,
    pub volume0: f64,
    pub void_ratio0: f64,
    /// Axial strain rate (1/s).
    pub rate: f64,
    /// Index of the next snapshot strain.
    pub next_snapshot: usize,
    pub warned_inertia: bool,
    /// The suctions the sample went through before shearing.
    pub path: Vec<f64>,
    /// Sr by pore morphology at the start of shear (1 at s = 0; None without PM).
    pub sr0: Option<f64>,
    /// Compute seconds of the run when shearing started.
    pub seconds0: f64,
}

/// What a finished stage reports (model.md §5.2–5.4). Every field is always serialised: the struct is part of
/// the binary checkpoint, whose format has no field names.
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
    pub z_m: Option<f64>,
    pub rattler_fraction: Option<f64>,
    pub suction: f64,
    pub box_lo: [f64; 3],
    pub box_hi: [f64; 3],
    /// Triaxial: void ratio at the start of shear, the suction path, peak and residual deviator stress.
    pub void_ratio_start_of_shear: Option<f64>,
    pub suction_path: Vec<f64>,
    pub peak_q: Option<f64>,
    pub peak_axial_strain: Option<f64>,
    pub residual_q: Option<f64>,
    /// Mean contact stress p^c at the peak and over the residual window (model.md §6).
    pub p_peak: Option<f64>,
    pub p_residual: Option<f64>,
    /// χ and Sr at the start of shear and over the residual window (end of the test for Sr).
    pub chi_start: Option<f64>,
    pub chi_residual: Option<f64>,
    pub sr_start: Option<f64>,
    pub sr_residual: Option<f64>,
    /// Mean Z over the residual window.
    pub z_residual: Option<f64>,
    /// Capillary updates so far in the run.
    pub capillary_updates: u64,
    /// (μ_prep, void ratio) of the trials of a `target_void_ratio` bisection.
    pub friction_prep_trials: Vec<(f64, f64)>,
    /// Wall-clock seconds of the stage, and of its shearing phase (timings, not reproducible).
    pub seconds: f64,
    pub shear_seconds: Option<f64>,
    pub shear_steps: Option<u64>,
}

/// The triaxial suction path to `target` from `current` (model.md §5.4): the desaturation steps in between,
/// then the target; or straight to it.
pub fn suction_path(current: f64, target: f64, how: SuctionPath) -> Vec<f64> {
    let mut path: Vec<f64> = match how {
        SuctionPath::Jump => Vec::new(),
        SuctionPath::Steps => paper_suctions()
            .iter()
            .map(|p| p.0)
            .filter(|&s| (s > current && s < target) || (s < current && s > target))
            .collect(),
    };
    if current > target {
        path.reverse();
    }
    path.push(target);
    path
}

impl Run {
    pub(crate) fn series_every(&self) -> u64 {
        self.scenario.output.series_every
    }

    pub(crate) fn current(&self) -> &Stage {
        &self.scenario.stages[self.stage]
    }

    fn friction_or_material(&self, v: Option<f64>) -> f64 {
        v.unwrap_or(self.scenario.material.friction)
    }

    fn damping_or_material(&self, v: Option<f64>) -> f64 {
        v.unwrap_or(self.scenario.material.damping)
    }

    fn stage_stop(&self) -> Equilibrium {
        match self.current() {
            Stage::Prepare(p) => p.stop(),
            Stage::Consolidate(c) => c.stop(),
            Stage::Desaturation(d) => d.stop(),
            Stage::Triaxial(t) => t.stop(),
        }
    }

    fn set_suction(&mut self, s: f64) -> Result<(), RunError> {
        self.coupling
            .set_suction(&mut self.world, s)
            .map_err(|e| RunError::Other(e.to_string()))
    }

    /// Configure the world for the current stage.
    pub(crate) fn begin_stage(&mut self) -> Result<(), RunError> {
        let step = self.world.step;
        self.volume_ref = self.world.walls.volume();
        self.stage_seconds0 = self.compute_seconds;
        let held = self.scenario.capillary.suction.0;
        match self.current().clone() {
            Stage::Prepare(p) => {
                let mut mu_prep = p.friction_prep;
                if p.target_void_ratio.is_some() {
                    let b = self.bisection.get_or_insert_with(|| Bisection {
                        cloud: Box::new(self.world.clone()),
                        trials: Vec::new(),
                        mu: MU_RANGE.0,
                        best: None,
                    });
                    mu_prep = b.mu;
                }
                self.world.law.set_friction(mu_prep);
                self.world.damping = self.damping_or_material(p.damping);
                self.world.walls.control = [WallControl::Stress {
                    target: p.pressure.0,
                }; 3];
                self.set_suction(held)?;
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
                if self.coupling.suction != held {
                    self.set_suction(held)?;
                }
                self.state = StageState::Isotropic {
                    phase: 2,
                    start_step: step,
                };
            }
            Stage::Desaturation(d) => {
                let mu = self.friction_or_material(d.friction);
                self.world.law.set_friction(mu);
                self.world.damping = self.damping_or_material(d.damping);
                self.world.walls.control = [WallControl::Stress {
                    target: d.net_stress.0,
                }; 3];
                self.displacement_ref = self.world.particles.pos.clone();
                self.set_suction(d.suctions[0].0)?;
                self.state = StageState::Desaturation {
                    index: 0,
                    start_step: step,
                    level_start: step,
                };
            }
            Stage::Triaxial(t) => {
                let mu = self.friction_or_material(t.friction);
                self.world.law.set_friction(mu);
                self.world.damping = self.damping_or_material(t.damping);
                self.world.walls.control = [WallControl::Stress { target: t.sigma3.0 }; 3];
                let path = suction_path(self.coupling.suction, t.suction.0, t.suction_path);
                self.set_suction(path[0])?;
                self.state = StageState::TriaxialPath {
                    path,
                    index: 0,
                    start_step: step,
                    level_start: step,
                };
            }
        }
        Ok(())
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

    pub(crate) fn ufr(&self) -> f64 {
        self.world.stats.ufr(self.world.len())
    }

    fn not_converged(&self, start: u64, stop: &Equilibrium, what: &str) -> Result<(), RunError> {
        let steps = self.world.step - start;
        if steps < stop.max_steps {
            return Ok(());
        }
        Err(RunError::NotConverged {
            stage: self.stage,
            kind: self.current().kind(),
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

    /// model.md §3.7 / 5.2: quasi-static at the stress targets; under suction only when judged at a capillary
    /// update that changed Σ|F_c| by < 1 % and ε_v by < 1e-5.
    fn equilibrated(&self, stop: &Equilibrium, at_update: bool) -> bool {
        let mechanical =
            self.ufr() < stop.ufr_tolerance && self.stresses_within(stop.stress_tolerance);
        if !self.coupling.active() {
            return mechanical;
        }
        match (at_update, self.coupling.last_change) {
            (true, Some(c)) => mechanical && c.force_change < 0.01 && c.strain_change < 1e-5,
            _ => false,
        }
    }

    /// Whether the next step needs the monitors (a check, a series row, a possible capillary update).
    pub(crate) fn monitor_next(&self) -> bool {
        let next = self.world.step + 1;
        let record = match &self.state {
            StageState::TriaxialShear(_) => self.record_every(),
            _ => self.series_every(),
        };
        next.is_multiple_of(self.scenario.dem.check_every)
            || next.is_multiple_of(record)
            || self.coupling.may_update_at(next)
    }

    fn record_every(&self) -> u64 {
        match self.current() {
            Stage::Triaxial(t) => t.record_every.unwrap_or(self.series_every()),
            _ => self.series_every(),
        }
    }

    /// After each step: stop criteria, rows and snapshots. Returns true when the stage has ended.
    pub(crate) fn after_step(
        &mut self,
        updated: bool,
        io: &mut dyn RunIo,
    ) -> Result<bool, RunError> {
        let step = self.world.step;
        let check = step.is_multiple_of(self.scenario.dem.check_every);
        let stop = self.stage_stop();
        match self.state.clone() {
            StageState::Start => Err(RunError::Other("stage not configured".into())),
            StageState::Isotropic { phase, start_step } => {
                if step.is_multiple_of(self.series_every()) {
                    let row = self.series_row();
                    self.push_row(row, io)?;
                }
                if !(check || updated) {
                    return Ok(false);
                }
                self.not_converged(start_step, &stop, "isotropic compression")?;
                if phase == 1 {
                    if check && self.stresses_within(stop.stress_tolerance) {
                        // model.md §5.2 stage 2: the final friction, until quasi-static.
                        let mu = match self.current() {
                            Stage::Prepare(p) => self.friction_or_material(p.friction),
                            _ => self.scenario.material.friction,
                        };
                        self.world.law.set_friction(mu);
                        self.state = StageState::Isotropic {
                            phase: 2,
                            start_step,
                        };
                    }
                    return Ok(false);
                }
                if !self.equilibrated(&stop, updated) {
                    return Ok(false);
                }
                match self.current() {
                    Stage::Prepare(p) if p.target_void_ratio.is_some() => self.next_trial(),
                    _ => Ok(true),
                }
            }
            StageState::Desaturation {
                index,
                start_step,
                level_start,
            } => {
                if !self.level_equilibrated(level_start, updated, "desaturation step", io)? {
                    return Ok(false);
                }
                self.record_desaturation(index, io)?;
                let suctions = match self.current() {
                    Stage::Desaturation(d) => d.suctions.iter().map(|p| p.0).collect::<Vec<_>>(),
                    _ => unreachable!(),
                };
                if index + 1 == suctions.len() {
                    return Ok(true);
                }
                self.set_suction(suctions[index + 1])?;
                self.state = StageState::Desaturation {
                    index: index + 1,
                    start_step,
                    level_start: step,
                };
                Ok(false)
            }
            StageState::TriaxialPath {
                path,
                index,
                start_step,
                level_start,
            } => {
                if !self.level_equilibrated(
                    level_start,
                    updated,
                    "suction path before shearing",
                    io,
                )? {
                    return Ok(false);
                }
                if index + 1 < path.len() {
                    self.set_suction(path[index + 1])?;
                    self.state = StageState::TriaxialPath {
                        path,
                        index: index + 1,
                        start_step,
                        level_start: step,
                    };
                    return Ok(false);
                }
                self.start_shear(start_step, path, io)?;
                Ok(false)
            }
            StageState::TriaxialShear(sh) => self.shear_step(sh, io),
        }
    }

    /// A bisection trial has reached equilibrium: record it, then start the next or keep the best.
    fn next_trial(&mut self) -> Result<bool, RunError> {
        let Stage::Prepare(p) = self.current().clone() else {
            unreachable!()
        };
        let target = p.target_void_ratio.expect("bisection only with a target");
        let e = self.void_ratio();
        let world = self.world.clone();
        let b = self.bisection.as_mut().expect("bisection started");
        b.trials.push((b.mu, e));
        let closest = b
            .trials
            .iter()
            .map(|t| (t.1 - target).abs())
            .fold(f64::INFINITY, f64::min);
        if (e - target).abs() <= closest {
            b.best = Some(Box::new(world));
        }
        let n = b.trials.len();
        let done = closest <= VOID_RATIO_TOLERANCE || n >= MAX_TRIALS;
        if n == 2 {
            // e grows with μ_prep: the two ends must bracket the target.
            let (lo, hi) = (b.trials[0].1, b.trials[1].1);
            if target < lo.min(hi) || target > lo.max(hi) {
                return Err(RunError::Other(format!(
                    "stages[{}].target_void_ratio = {target}: not reachable with friction_prep in [{}, {}] (e = {lo:.4} and {hi:.4})",
                    self.stage, MU_RANGE.0, MU_RANGE.1
                )));
            }
        }
        if done && n >= 2 {
            let best = b.best.take().expect("a best trial");
            let (step, time) = (self.world.step, self.world.time);
            self.world = *best;
            self.world.step = step;
            self.world.time = time;
            return Ok(true);
        }
        b.mu = if n == 1 {
            MU_RANGE.1
        } else {
            // Bisection in log μ between the closest trials below and above the target.
            let below = b
                .trials
                .iter()
                .filter(|t| t.1 <= target)
                .map(|t| t.0)
                .fold(MU_RANGE.0, f64::max);
            let above = b
                .trials
                .iter()
                .filter(|t| t.1 > target)
                .map(|t| t.0)
                .fold(MU_RANGE.1, f64::min);
            (below * above).sqrt()
        };
        // Start the next trial from the same cloud; the step counter keeps running.
        let (step, time) = (self.world.step, self.world.time);
        self.world = (*b.cloud).clone();
        self.world.step = step;
        self.world.time = time;
        self.state = StageState::Start;
        Ok(false)
    }

    /// One step of a suction level (desaturation or triaxial path): a series row when due, then whether the
    /// level is equilibrated (model.md §3.7), judged at checks and capillary updates.
    fn level_equilibrated(
        &mut self,
        level_start: u64,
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
        let stop = self.stage_stop();
        self.not_converged(level_start, &stop, what)?;
        Ok(self.equilibrated(&stop, updated))
    }

    fn push_row(&mut self, row: SeriesRow, io: &mut dyn RunIo) -> Result<(), RunError> {
        self.series.push(row);
        io.series_row(self)
    }

    fn record_desaturation(&mut self, index: usize, io: &mut dyn RunIo) -> Result<(), RunError> {
        let (snap, a) = self.analysed()?;
        let sat = self.saturation()?;
        let counts = a.capillary.unwrap_or_default();
        let row = DesatRow {
            step: self.world.step,
            suction: self.coupling.suction,
            volumetric_strain: self.volumetric_strain(),
            void_ratio: self.void_ratio(),
            sr: sat.map(|s| s.sr),
            sr_extrapolated: sat.is_some_and(|s| s.extrapolated),
            capillary_force_mean: a.capillary_force_histogram.mean,
            n_fully_wetted: counts.n_fully_wetted,
            n_dry: if self.coupling.active() {
                counts.n_dry
            } else {
                self.world.len()
            },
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
        };
        self.desat_rows.push(row);
        io.desaturation(self)?;
        let label = format!("desat-{index:02}-{}kPa", self.coupling.suction / 1e3);
        let write = match self.current() {
            Stage::Desaturation(d) => d.snapshots,
            _ => true,
        };
        if write {
            io.snapshot(self, &label, &snap, &a)?;
        }
        Ok(())
    }

    fn start_shear(
        &mut self,
        start_step: u64,
        path: Vec<f64>,
        io: &mut dyn RunIo,
    ) -> Result<(), RunError> {
        let Stage::Triaxial(t) = self.current().clone() else {
            unreachable!()
        };
        let axis = t.axis.unwrap_or(self.scenario.dem.loading_axis).index();
        let length0 = self.world.walls.size()[axis];
        let rate = t
            .strain_rate
            .map_or(t.strain_per_step / self.world.dt, |r| r.0);
        self.world.walls.control = [WallControl::Stress { target: t.sigma3.0 }; 3];
        self.world.walls.control[axis] = WallControl::Strain { rate, length0 };
        self.displacement_ref = self.world.particles.pos.clone();
        self.volume_ref = self.world.walls.volume();
        let sr0 = self.saturation()?.map(|x| x.sr);
        let sh = Shear {
            start_step,
            shear_start: self.world.step,
            axis,
            length0,
            volume0: self.volume_ref,
            void_ratio0: self.void_ratio(),
            rate,
            next_snapshot: 0,
            warned_inertia: false,
            path,
            sr0,
            seconds0: self.compute_seconds,
        };
        self.state = StageState::TriaxialShear(sh.clone());
        self.record_shear(sh, io)?;
        Ok(())
    }

    fn axial_strain(&self, sh: &Shear) -> f64 {
        1.0 - self.world.walls.size()[sh.axis] / sh.length0
    }

    /// Inertial number I = ε̇·d̄·sqrt(ρ_scaled/p) (model.md §2.4), p the mean net wall stress.
    fn inertial_number(&self, sh: &Shear) -> f64 {
        let w = &self.world;
        let d_mean = 2.0 * w.particles.radius.iter().sum::<f64>() / w.len() as f64;
        let rho = self.scenario.material.solid_density.0 * self.scenario.material.density_scaling;
        let p = (0..3).map(|a| w.walls.pair_stress(a)).sum::<f64>() / 3.0;
        sh.rate * d_mean * (rho / p.abs().max(f64::MIN_POSITIVE)).sqrt()
    }

    /// A row (and the snapshots due) of the shear phase.
    fn record_shear(&mut self, mut sh: Shear, io: &mut dyn RunIo) -> Result<(), RunError> {
        let eps = self.axial_strain(&sh);
        let (snap, a) = self.analysed()?;
        let mut row = self.analysed_row(&a);
        let s1 = self.world.walls.pair_stress(sh.axis);
        let lateral: Vec<usize> = (0..3).filter(|&k| k != sh.axis).collect();
        let s3 = 0.5
            * (self.world.walls.pair_stress(lateral[0]) + self.world.walls.pair_stress(lateral[1]));
        let inertial = self.inertial_number(&sh);
        row.axial_strain = Some(eps);
        row.sigma_1 = Some(s1);
        row.sigma_3 = Some(s3);
        row.q = Some(s1 - s3);
        row.inertial_number = Some(inertial);
        self.push_row(row, io)?;
        if inertial > 1e-3 && !sh.warned_inertia {
            tracing::warn!(
                "inertial number {inertial:.2e} > 1e-3 at axial strain {eps:.4}: shearing is not quasi-static"
            );
            sh.warned_inertia = true;
        }
        let targets = match self.current() {
            Stage::Triaxial(t) => t.snapshots.clone(),
            _ => Vec::new(),
        };
        while sh.next_snapshot < targets.len() && eps + 1e-12 >= targets[sh.next_snapshot] {
            let label = format!("triax-{:05.2}pct", 100.0 * targets[sh.next_snapshot]);
            io.snapshot(self, &label, &snap, &a)?;
            sh.next_snapshot += 1;
        }
        self.state = StageState::TriaxialShear(sh);
        Ok(())
    }

    fn shear_step(&mut self, sh: Shear, io: &mut dyn RunIo) -> Result<bool, RunError> {
        let Stage::Triaxial(t) = self.current().clone() else {
            unreachable!()
        };
        let eps = self.axial_strain(&sh);
        let done = eps >= t.target_axial_strain;
        let since = self.world.step - sh.shear_start;
        let snapshot_due = t
            .snapshots
            .get(sh.next_snapshot)
            .is_some_and(|&e| eps + 1e-12 >= e);
        if done || since.is_multiple_of(self.record_every()) || snapshot_due {
            self.record_shear(sh, io)?;
        }
        Ok(done)
    }

    /// The series row of the current step from the cheap monitors (model.md §5.2, 2.4).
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
            // model.md §6: Z = 2·N_c/N_p, Z_w = (2·N_c + N_w)/N_p.
            z: 2.0 * stats.contacts as f64 / n,
            z_w: (2.0 * stats.contacts as f64 + stats.wall_contacts as f64) / n,
            ufr: self.ufr(),
            kinetic_energy: stats.kinetic_energy,
            ..Default::default()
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

    pub(crate) fn stage_summary(&mut self) -> Result<StageSummary, RunError> {
        let start = match &self.state {
            StageState::Isotropic { start_step, .. }
            | StageState::Desaturation { start_step, .. }
            | StageState::TriaxialPath { start_step, .. } => *start_step,
            StageState::TriaxialShear(sh) => sh.start_step,
            StageState::Start => self.world.step,
        };
        let (_, a) = self.analysed()?;
        let row = self.series_row();
        let interior = self.interior_void_ratio();
        let w = &self.world;
        let mut s = StageSummary {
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
            z: a.coordination.z,
            z_w: a.coordination.z_w,
            z_m: Some(a.coordination.z_m),
            rattler_fraction: Some(a.coordination.rattler_fraction),
            suction: self.coupling.suction,
            box_lo: w.walls.lo.to_array(),
            box_hi: w.walls.hi.to_array(),
            capillary_updates: self.coupling.updates,
            friction_prep_trials: self
                .bisection
                .as_ref()
                .map(|b| b.trials.clone())
                .unwrap_or_default(),
            seconds: self.compute_seconds - self.stage_seconds0,
            ..Default::default()
        };
        if let StageState::TriaxialShear(sh) = &self.state {
            let points: Vec<(f64, f64, f64)> = self
                .series
                .iter()
                .filter(|r| r.step >= sh.shear_start && r.axial_strain.is_some())
                .map(|r| {
                    (
                        r.axial_strain.unwrap_or(0.0),
                        r.q.unwrap_or(0.0),
                        r.mean_contact_stress.unwrap_or(0.0),
                    )
                })
                .collect();
            s.void_ratio_start_of_shear = Some(sh.void_ratio0);
            s.shear_seconds = Some(self.compute_seconds - sh.seconds0);
            s.shear_steps = Some(self.world.step - sh.shear_start);
            s.suction_path = sh.path.clone();
            if let Some(sp) = crate::analysis::peak_and_residual(&points) {
                s.peak_q = Some(sp.peak_q);
                s.peak_axial_strain = Some(sp.peak_axial_strain);
                s.residual_q = Some(sp.residual_q);
                s.p_peak = Some(sp.p_peak);
                s.p_residual = Some(sp.p_residual);
            }
            let shear: Vec<&SeriesRow> = self
                .series
                .iter()
                .filter(|r| r.step >= sh.shear_start && r.axial_strain.is_some())
                .collect();
            let end = shear.last().and_then(|r| r.axial_strain).unwrap_or(0.0);
            let window: Vec<&&SeriesRow> = shear
                .iter()
                .filter(|r| {
                    r.axial_strain.unwrap_or(0.0)
                        >= end - crate::analysis::envelope::RESIDUAL_WINDOW
                })
                .collect();
            let mean = |f: &dyn Fn(&SeriesRow) -> Option<f64>| {
                let v: Vec<f64> = window.iter().filter_map(|r| f(r)).collect();
                (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
            };
            s.chi_start = shear.first().and_then(|r| r.chi);
            s.chi_residual = mean(&|r| r.chi);
            s.z_residual = mean(&|r| Some(r.z));
            s.sr_start = sh.sr0;
            s.sr_residual = self.saturation()?.map(|x| x.sr);
        }
        Ok(s)
    }
}
