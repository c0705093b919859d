//! Capillary forces acting in the DEM (model.md §3.7): the capillary model is evaluated on the current positions,
//! its per-particle forces (and, with `torque = "lattice"`, torques) are held as external loads until the
//! next update — every `update_interval` steps, or adaptively when bridge gaps have changed. s = 0 is the
//! saturated state: no update ever runs and the step loop is exactly the dry one.

use crate::capillary::{
    CapillaryError, CapillaryModel, CapillaryOptions, CapillaryResult, TorqueMode,
};
use crate::dem::World;
use crate::geometry::pairs_within;
use crate::scenario::{Capillary, UpdateMode};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Steps between two evaluations of the adaptive criterion.
const ADAPTIVE_CHECK_EVERY: u64 = 10;

/// The options of the capillary model a scenario's `[capillary]` section gives.
pub fn model_options(c: &Capillary) -> CapillaryOptions {
    CapillaryOptions {
        surface_tension: c.surface_tension.0,
        lattice: c.lattice,
        integration: c.integration,
        no_toroidal_root: c.no_toroidal_root,
        line_cap: c.line_cap,
        torque: c.torque,
        contact_angle: c.contact_angle.0,
        pendular: c.pendular,
    }
}

/// A pair watched by the adaptive criterion, with its gap at the last update.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Watched {
    i: u32,
    j: u32,
    gap: f64,
}

/// What one update changed (model.md §3.7 equilibrium test (iii)).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateChange {
    /// Step of the update.
    pub step: u64,
    /// Σ_p |F_c,p| after the update (N).
    pub sum_force: f64,
    /// Relative change of Σ_p |F_c,p| since the previous update (infinite for the first at a suction).
    pub force_change: f64,
    /// Change of the volumetric strain since the previous update.
    pub strain_change: f64,
}

/// The coupling state; part of the checkpoint.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Coupling {
    /// Suction held (Pa); 0 is the saturated state.
    pub suction: f64,
    /// Options of the capillary model.
    pub options: CapillaryOptions,
    /// When updates run.
    pub update: UpdateMode,
    /// Most steps between two updates.
    pub update_interval: u64,
    /// f of the adaptive criterion (model.md §3.7).
    pub adaptive_fraction: f64,
    /// Step of the last update (None: none yet at this suction).
    pub last_update: Option<u64>,
    /// Updates so far.
    pub updates: u64,
    /// Seconds spent in updates (not part of the reproducible outputs).
    pub seconds: f64,
    /// The change the last update made.
    pub last_change: Option<UpdateChange>,
    /// Box volume at the last update (for the strain change).
    volume_at_update: f64,
    /// Positions and box at the last update (the result is recomputed from them after a restart).
    positions_at_update: Vec<DVec3>,
    box_at_update: (DVec3, DVec3),
    watched: Vec<Watched>,
    #[serde(skip)]
    model: Option<CapillaryModel>,
    #[serde(skip)]
    result: Option<CapillaryResult>,
}

/// A capillary update failed.
#[derive(Debug, thiserror::Error)]
pub enum CouplingError {
    /// The capillary model failed at this step.
    #[error("capillary update at step {step}: {source}")]
    Model {
        /// The step of the update.
        step: u64,
        /// What the model refused.
        source: CapillaryError,
    },
}

impl Coupling {
    /// The coupling a `[capillary]` section describes, at s = 0.
    pub fn new(c: &Capillary) -> Self {
        Self {
            suction: 0.0,
            options: model_options(c),
            update: c.update,
            update_interval: c.update_interval,
            adaptive_fraction: c.adaptive_fraction,
            last_update: None,
            updates: 0,
            seconds: 0.0,
            last_change: None,
            volume_at_update: 0.0,
            positions_at_update: Vec::new(),
            box_at_update: (DVec3::ZERO, DVec3::ZERO),
            watched: Vec::new(),
            model: None,
            result: None,
        }
    }

    /// Take the options of another scenario (a branched run); the held forces stay until the next update,
    /// which comes at once if the model changed.
    pub fn reconfigure(&mut self, c: &Capillary) {
        let options = model_options(c);
        if options != self.options {
            self.options = options;
            self.model = None;
            self.result = None;
            self.last_update = None;
        }
        self.update = c.update;
        self.update_interval = c.update_interval;
        self.adaptive_fraction = c.adaptive_fraction;
    }

    /// Capillary forces act (s > 0).
    pub fn active(&self) -> bool {
        self.suction > 0.0
    }

    /// Meniscus radius r = 2γ/s (model.md §3.1).
    pub fn meniscus_radius(&self) -> f64 {
        2.0 * self.options.surface_tension / self.suction
    }

    fn model(&mut self) -> Result<&CapillaryModel, CapillaryError> {
        if self.model.is_none() {
            self.model = Some(CapillaryModel::new(self.options)?);
        }
        Ok(self.model.as_ref().expect("just built"))
    }

    /// Change the suction: the held forces are recomputed at once (s = 0 clears them).
    pub fn set_suction(&mut self, world: &mut World, suction: f64) -> Result<(), CouplingError> {
        self.suction = suction;
        self.last_update = None;
        self.last_change = None;
        self.result = None;
        if suction > 0.0 {
            self.update_now(world)?;
        } else {
            world
                .particles
                .ext_force
                .iter_mut()
                .for_each(|f| *f = DVec3::ZERO);
            world
                .particles
                .ext_torque
                .iter_mut()
                .for_each(|t| *t = DVec3::ZERO);
        }
        Ok(())
    }

    /// Whether an update may run after step `step` (the monitors must then be computed in that step).
    pub fn may_update_at(&self, step: u64) -> bool {
        match (self.active(), self.update, self.last_update) {
            (false, _, _) => false,
            (true, _, None) => true,
            (true, UpdateMode::Interval, Some(last)) => step - last >= self.update_interval,
            (true, UpdateMode::Adaptive, Some(last)) => {
                step.is_multiple_of(ADAPTIVE_CHECK_EVERY) || step - last >= self.update_interval
            }
        }
    }

    /// After a step: update if due. Returns whether an update ran.
    pub fn after_step(&mut self, world: &mut World) -> Result<bool, CouplingError> {
        if !self.active() {
            return Ok(false);
        }
        let due = match (self.update, self.last_update) {
            (_, None) => true,
            (UpdateMode::Interval, Some(last)) => world.step - last >= self.update_interval,
            (UpdateMode::Adaptive, Some(last)) => {
                world.step - last >= self.update_interval
                    || (world.step.is_multiple_of(ADAPTIVE_CHECK_EVERY) && self.gaps_changed(world))
            }
        };
        if due {
            self.update_now(world)?;
        }
        Ok(due)
    }

    /// The adaptive criterion (model.md §3.7): a watched pair's gap changed by more than f·min(r, R_min), or
    /// the non-affine motion since the update could have brought an unwatched pair within 2r.
    fn gaps_changed(&self, world: &World) -> bool {
        let p = &world.particles;
        let threshold = self.adaptive_fraction * self.meniscus_radius().min(world.r_min);
        if self.watched.iter().any(|w| {
            let (i, j) = (w.i as usize, w.j as usize);
            let gap = (p.pos[j] - p.pos[i]).length() - p.radius[i] - p.radius[j];
            (gap - w.gap).abs() > threshold
        }) {
            return true;
        }
        // Unwatched pairs were at least 2·threshold beyond 2r: they can close that far only by a
        // non-affine displacement of more than `threshold` of one of the two, or by a large affine strain.
        let (lo0, hi0) = self.box_at_update;
        let (lo, hi) = (world.walls.lo, world.walls.hi);
        let stretch = (hi - lo) / (hi0 - lo0);
        let strain = (stretch - DVec3::ONE).abs().max_element();
        let reach = 2.0 * p.r_max() + 2.0 * self.meniscus_radius() + 2.0 * threshold;
        if strain * reach > threshold {
            return true;
        }
        p.pos.iter().zip(&self.positions_at_update).any(|(x, x0)| {
            let affine = lo + (*x0 - lo0) * stretch;
            (*x - affine).length() > 0.5 * threshold
        })
    }

    /// Evaluate the capillary model on the current positions and hold its forces (model.md §3.7).
    pub fn update_now(&mut self, world: &mut World) -> Result<(), CouplingError> {
        let started = std::time::Instant::now();
        let step = world.step;
        let suction = self.suction;
        let torque = self.options.torque == TorqueMode::Lattice;
        let result = self
            .model()
            .and_then(|m| m.compute(&world.particles.pos, &world.particles.radius, suction))
            .map_err(|source| CouplingError::Model { step, source })?;
        let p = &mut world.particles;
        for (k, iface) in result.particles.iter().enumerate() {
            p.ext_force[k] = iface.force;
            p.ext_torque[k] = if torque { iface.torque } else { DVec3::ZERO };
        }
        let sum_force: f64 = result.particles.iter().map(|i| i.force.length()).sum();
        let volume = world.walls.volume();
        let change = UpdateChange {
            step,
            sum_force,
            force_change: match self.last_change {
                Some(prev) if prev.sum_force > 0.0 => {
                    (sum_force - prev.sum_force).abs() / prev.sum_force
                }
                Some(prev) if prev.sum_force == sum_force => 0.0,
                _ => f64::INFINITY,
            },
            strain_change: if self.last_change.is_some() {
                (volume - self.volume_at_update).abs() / self.volume_at_update
            } else {
                f64::INFINITY
            },
        };
        self.last_change = Some(change);
        self.volume_at_update = volume;
        self.positions_at_update.clear();
        self.positions_at_update
            .extend_from_slice(&world.particles.pos);
        self.box_at_update = (world.walls.lo, world.walls.hi);
        if self.update == UpdateMode::Adaptive {
            let r = self.meniscus_radius();
            let threshold = self.adaptive_fraction * r.min(world.r_min);
            let pos = &world.particles.pos;
            let rad = &world.particles.radius;
            self.watched = pairs_within(pos, rad, 2.0 * r + 2.0 * threshold)
                .iter()
                .map(|(i, j)| Watched {
                    i: i as u32,
                    j: j as u32,
                    gap: (pos[j] - pos[i]).length() - rad[i] - rad[j],
                })
                .collect();
        }
        self.result = Some(result);
        self.last_update = Some(step);
        self.updates += 1;
        self.seconds += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// The interfaces behind the held forces (recomputed from the positions of the last update after a
    /// restart, so identical to what was computed then).
    pub fn result(&mut self, world: &World) -> Result<Option<&CapillaryResult>, CouplingError> {
        if !self.active() {
            return Ok(None);
        }
        if self.result.is_none() && !self.positions_at_update.is_empty() {
            let step = self.last_update.unwrap_or(world.step);
            let suction = self.suction;
            let pos = self.positions_at_update.clone();
            let r = self
                .model()
                .and_then(|m| m.compute(&pos, &world.particles.radius, suction))
                .map_err(|source| CouplingError::Model { step, source })?;
            self.result = Some(r);
        }
        Ok(self.result.as_ref())
    }
}
