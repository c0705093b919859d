//! The suction-controlled drained triaxial test (model.md §5.4): the suction path at σ3 on every wall, each
//! level held until equilibrium, then shearing at a constant axial strain rate with σ3 on the lateral pairs.

use super::settings_as_toml;
use super::shared::Frame;
use super::{Driven, Flow, Part, StageProgress};
use crate::dem::WallControl;
use crate::lab::run::{Run, RunError, RunIo};
use crate::lab::series::SeriesRow;
use crate::lab::summary::StageSummary;
use crate::scenario::{RateControl, StageKind, SuctionPath, Triaxial, paper_suctions};
use glam::DVec3;
use serde::{Deserialize, Serialize};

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

/// Where a triaxial test is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TriaxialPhase {
    /// Equilibrating suction `path[index]`, set at step `level_start`.
    Path {
        /// Index into the test's suction path.
        index: usize,
        /// Step at which the suction was set.
        level_start: u64,
    },
    /// Shearing.
    Shear(Shear),
}

/// The shearing phase of a triaxial test (model.md §5.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shear {
    /// Step at which shearing started.
    pub shear_start: u64,
    /// The loading axis (0, 1, 2).
    pub axis: usize,
    /// Axial length at the start of shear.
    pub length0: f64,
    /// Box volume at the start of shear.
    pub volume0: f64,
    /// Void ratio at the start of shear.
    pub void_ratio0: f64,
    /// Axial strain rate (1/s).
    pub rate: f64,
    /// Index of the next snapshot strain.
    pub next_snapshot: usize,
    /// The inertial number has been reported above 1e-3.
    pub warned_inertia: bool,
    /// Sr by pore morphology at the start of shear (1 at s = 0; None without PM).
    pub sr0: Option<f64>,
    /// Compute seconds of the run when shearing started.
    pub seconds0: f64,
    /// Positions at the start of shear (reference of the snapshots' displacements).
    pub displacement_ref: Vec<DVec3>,
    /// Under `rate_control = "inertial"`: the rate has been set from the inertial number at least once
    /// (the first setting is not limited to a 10 % change).
    #[serde(default)]
    pub rate_set: bool,
}

/// A running triaxial test.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TriaxialRun {
    /// The stage's settings.
    #[serde(with = "settings_as_toml")]
    pub settings: Triaxial,
    /// The suctions the sample goes through before shearing (Pa), the test's last.
    pub path: Vec<f64>,
    /// Step at which the stage began.
    pub start_step: u64,
    /// Suction path or shearing.
    pub phase: TriaxialPhase,
}

impl TriaxialRun {
    pub(super) fn begin(settings: Triaxial, run: &mut Run) -> Result<Self, RunError> {
        let mu = run.friction_or_material(settings.friction);
        run.configure(mu, settings.damping, settings.sigma3.0);
        let path = suction_path(
            run.coupling.suction,
            settings.suction.0,
            settings.suction_path,
        );
        run.set_suction(path[0])?;
        let step = run.world.step;
        Ok(Self {
            settings,
            path,
            start_step: step,
            phase: TriaxialPhase::Path {
                index: 0,
                level_start: step,
            },
        })
    }

    /// The loading axis: the test's own, or the scenario's.
    fn axis(&self, run: &Run) -> usize {
        self.settings
            .axis
            .unwrap_or(run.scenario.dem.loading_axis)
            .index()
    }

    pub(super) fn record_every(&self, run: &Run) -> u64 {
        match self.phase {
            TriaxialPhase::Shear(_) => self.settings.record_every.unwrap_or(run.series_every()),
            TriaxialPhase::Path { .. } => run.series_every(),
        }
    }

    pub(super) fn frame(&self, run: &Run) -> Frame<'_> {
        Frame {
            axis: self.axis(run),
            reference: match &self.phase {
                TriaxialPhase::Shear(sh) => Some(&sh.displacement_ref),
                TriaxialPhase::Path { .. } => None,
            },
        }
    }

    pub(super) fn axial_strain(&self, run: &Run) -> Option<f64> {
        match &self.phase {
            TriaxialPhase::Shear(sh) => Some(sh.axial_strain(run)),
            TriaxialPhase::Path { .. } => None,
        }
    }

    pub(super) fn progress(&self, run: &Run) -> StageProgress {
        match &self.phase {
            TriaxialPhase::Path { index, .. } => StageProgress {
                suction: Some(run.coupling.suction),
                part: Some(Part {
                    word: "step",
                    index: index + 1,
                    count: self.path.len(),
                }),
                ..run.equilibrium_progress("suction path", &self.settings.stop())
            },
            TriaxialPhase::Shear(sh) => {
                let eps = sh.axial_strain(run);
                let target = self.settings.target_axial_strain;
                // The strain grows by rate·dt a step (constant engineering strain rate, model.md §5.4).
                let per_step = sh.rate * run.world.dt;
                StageProgress {
                    phase: "shearing",
                    suction: run.coupling.active().then_some(run.coupling.suction),
                    part: None,
                    what: Driven::AxialStrain,
                    now: eps,
                    target,
                    fraction: (target > 0.0).then(|| (eps / target).clamp(0.0, 1.0)),
                    steps_left: (per_step > 0.0).then(|| ((target - eps) / per_step).max(0.0)),
                }
            }
        }
    }

    pub(super) fn after_step(
        &mut self,
        run: &mut Run,
        updated: bool,
        io: &mut dyn RunIo,
    ) -> Result<Flow, RunError> {
        let stop = self.settings.stop();
        let (index, level_start) = match &mut self.phase {
            TriaxialPhase::Shear(sh) => return sh.step(&self.settings, run, io),
            TriaxialPhase::Path { index, level_start } => (index, level_start),
        };
        let what = "suction path before shearing";
        if !run.level_equilibrated(*level_start, &stop, updated, what, io)? {
            return Ok(Flow::Continue);
        }
        if let Some(&next) = self.path.get(*index + 1) {
            run.set_suction(next)?;
            *index += 1;
            *level_start = run.world.step;
            return Ok(Flow::Continue);
        }
        self.start_shear(run, io)?;
        Ok(Flow::Continue)
    }

    /// Strain control on the loading axis, σ3 on the lateral pairs (model.md §5.4), and the first row.
    fn start_shear(&mut self, run: &mut Run, io: &mut dyn RunIo) -> Result<(), RunError> {
        let t = &self.settings;
        let axis = self.axis(run);
        let length0 = run.world.walls.size()[axis];
        let rate = t
            .strain_rate
            .map_or(t.strain_per_step / run.world.dt, |r| r.0);
        run.world.walls.control = [WallControl::Stress { target: t.sigma3.0 }; 3];
        run.world.walls.control[axis] = WallControl::Strain { rate, length0 };
        run.volume_ref = run.world.walls.volume();
        let sr0 = run.saturation()?.map(|x| x.sr);
        let mut shear = Shear {
            shear_start: run.world.step,
            axis,
            length0,
            volume0: run.volume_ref,
            void_ratio0: run.void_ratio(),
            rate,
            next_snapshot: 0,
            warned_inertia: false,
            sr0,
            seconds0: run.compute_seconds,
            displacement_ref: run.world.particles.pos.clone(),
            rate_set: false,
        };
        shear.record(t, run, io)?;
        self.phase = TriaxialPhase::Shear(shear);
        Ok(())
    }

    pub(super) fn summary(&self, run: &mut Run) -> Result<StageSummary, RunError> {
        let frame = self.frame(run);
        let mut summary = run.base_summary(StageKind::Triaxial, self.start_step, frame)?;
        summary.suction_path.clone_from(&self.path);
        if let TriaxialPhase::Shear(sh) = &self.phase {
            sh.summarise(run, &mut summary)?;
        }
        Ok(summary)
    }
}

impl Shear {
    fn axial_strain(&self, run: &Run) -> f64 {
        1.0 - run.world.walls.size()[self.axis] / self.length0
    }

    /// Inertial number I = ε̇·d̄·sqrt(ρ_scaled/p) (model.md §2.4), p the mean net wall stress.
    fn inertial_number(&self, run: &Run) -> f64 {
        let w = &run.world;
        let d_mean = 2.0 * w.particles.radius.iter().sum::<f64>() / w.len() as f64;
        let rho = run.scenario.material.solid_density.0 * run.scenario.material.density_scaling;
        let p = (0..3).map(|a| w.walls.pair_stress(a)).sum::<f64>() / 3.0;
        self.rate * d_mean * (rho / p.abs().max(f64::MIN_POSITIVE)).sqrt()
    }

    /// `rate_control = "inertial"` (model.md §5.4): the axial rate that gives the target inertial number
    /// I = ε̇·d̄·sqrt(ρ_scaled/p′) at the mean effective stress p′, changed by at most 10 % per row (the first
    /// setting excepted) and never above `max_strain_per_step`. Without a compressive p′ the rate grows by the
    /// 10 % step towards the ceiling.
    fn control_rate(&mut self, t: &Triaxial, run: &mut Run, p_eff: f64) {
        let w = &run.world;
        let ceiling = t.max_strain_per_step / w.dt;
        let d_mean = 2.0 * w.particles.radius.iter().sum::<f64>() / w.len() as f64;
        let rho = run.scenario.material.solid_density.0 * run.scenario.material.density_scaling;
        let wanted = if p_eff > 0.0 {
            t.inertial_number * (p_eff / rho).sqrt() / d_mean
        } else {
            f64::INFINITY
        };
        let rate = if self.rate_set {
            wanted.clamp(0.9 * self.rate, 1.1 * self.rate)
        } else if wanted.is_finite() {
            wanted
        } else {
            self.rate
        };
        self.rate = rate.min(ceiling);
        self.rate_set = true;
        if let WallControl::Strain { rate, .. } = &mut run.world.walls.control[self.axis] {
            *rate = self.rate;
        }
    }

    fn frame(&self) -> Frame<'_> {
        Frame {
            axis: self.axis,
            reference: Some(&self.displacement_ref),
        }
    }

    /// One step of shearing: a row when due (and at the end), and whether the target strain is reached.
    fn step(&mut self, t: &Triaxial, run: &mut Run, io: &mut dyn RunIo) -> Result<Flow, RunError> {
        let eps = self.axial_strain(run);
        let done = eps >= t.target_axial_strain;
        let since = run.world.step - self.shear_start;
        let snapshot_due = t
            .snapshots
            .get(self.next_snapshot)
            .is_some_and(|&e| eps + 1e-12 >= e);
        let every = t.record_every.unwrap_or(run.series_every());
        if done || since.is_multiple_of(every) || snapshot_due {
            self.record(t, run, io)?;
        }
        Ok(if done { Flow::Done } else { Flow::Continue })
    }

    /// A row (and the snapshots due) of the shear phase.
    fn record(&mut self, t: &Triaxial, run: &mut Run, io: &mut dyn RunIo) -> Result<(), RunError> {
        let eps = self.axial_strain(run);
        let (snap, a) = run.analysed(self.frame())?;
        let mut row = run.analysed_row(&a);
        let walls = &run.world.walls;
        let s1 = walls.pair_stress(self.axis);
        let lateral: Vec<usize> = (0..3).filter(|&k| k != self.axis).collect();
        let s3 = 0.5 * (walls.pair_stress(lateral[0]) + walls.pair_stress(lateral[1]));
        let inertial = self.inertial_number(run);
        row.axial_strain = Some(eps);
        row.sigma_1 = Some(s1);
        row.sigma_3 = Some(s3);
        row.q = Some(s1 - s3);
        row.inertial_number = Some(inertial);
        row.strain_per_step = Some(self.rate * run.world.dt);
        let p_eff = row.mean_contact_stress;
        run.push_row(row, io)?;
        if t.rate_control == RateControl::Inertial {
            self.control_rate(t, run, p_eff.unwrap_or(0.0));
        }
        if inertial > 1e-3 && !self.warned_inertia {
            tracing::warn!(
                "inertial number {inertial:.2e} > 1e-3 at axial strain {eps:.4}: shearing is not quasi-static"
            );
            self.warned_inertia = true;
        }
        let targets = &t.snapshots;
        while self.next_snapshot < targets.len() && eps + 1e-12 >= targets[self.next_snapshot] {
            let label = format!("triax-{:05.2}pct", 100.0 * targets[self.next_snapshot]);
            io.snapshot(run, &label, &snap, &a)?;
            self.next_snapshot += 1;
        }
        Ok(())
    }

    /// The shear's part of the stage summary: peak and residual (model.md §5.4, 6), χ, Sr and Z.
    fn summarise(&self, run: &mut Run, s: &mut StageSummary) -> Result<(), RunError> {
        let shear: Vec<&SeriesRow> = run
            .series
            .iter()
            .filter(|r| r.step >= self.shear_start && r.axial_strain.is_some())
            .collect();
        let points: Vec<(f64, f64, f64)> = shear
            .iter()
            .map(|r| {
                (
                    r.axial_strain.unwrap_or(0.0),
                    r.q.unwrap_or(0.0),
                    r.mean_contact_stress.unwrap_or(0.0),
                )
            })
            .collect();
        s.void_ratio_start_of_shear = Some(self.void_ratio0);
        s.shear_seconds = Some(run.compute_seconds - self.seconds0);
        s.shear_steps = Some(run.world.step - self.shear_start);
        if let Some(sp) = crate::analysis::peak_and_residual(&points) {
            s.peak_q = Some(sp.peak_q);
            s.peak_axial_strain = Some(sp.peak_axial_strain);
            s.residual_q = Some(sp.residual_q);
            s.p_peak = Some(sp.p_peak);
            s.p_residual = Some(sp.p_residual);
        }
        // The peak row as peak_and_residual picks it: the first of the largest q among complete rows.
        let complete = |r: &&&SeriesRow| {
            r.axial_strain.is_some_and(f64::is_finite)
                && r.q.is_some_and(f64::is_finite)
                && r.mean_contact_stress.is_some_and(f64::is_finite)
        };
        let peak_row = shear
            .iter()
            .filter(complete)
            .copied()
            .reduce(|a, b| if b.q > a.q { b } else { a });
        s.z_peak = peak_row.map(|r| r.z);
        s.chi_peak = peak_row.and_then(|r| r.chi);
        s.final_q = shear.last().and_then(|r| r.q);
        s.final_volumetric_strain = shear.last().map(|r| r.volumetric_strain);
        let end = shear.last().and_then(|r| r.axial_strain).unwrap_or(0.0);
        let window: Vec<&&SeriesRow> = shear
            .iter()
            .filter(|r| {
                r.axial_strain.unwrap_or(0.0) >= end - crate::analysis::envelope::RESIDUAL_WINDOW
            })
            .collect();
        let mean = |f: &dyn Fn(&SeriesRow) -> Option<f64>| {
            let v: Vec<f64> = window.iter().filter_map(|r| f(r)).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        s.chi_start = shear.first().and_then(|r| r.chi);
        s.chi_residual = mean(&|r| r.chi);
        s.z_residual = mean(&|r| Some(r.z));
        s.sr_start = self.sr0;
        s.sr_residual = run.saturation()?.map(|x| x.sr);
        Ok(())
    }
}
