//! Particle state as structure of arrays (model.md §2.1): each quantity one contiguous array, indexed by particle.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Every particle's state and fixed properties, one array per quantity (structure of arrays).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Particles {
    /// Centre x^n (m).
    pub pos: Vec<DVec3>,
    /// Half-step velocity v^{n−1/2} (m/s).
    pub vel: Vec<DVec3>,
    /// Half-step angular velocity ω^{n−1/2} (rad/s).
    pub omega: Vec<DVec3>,
    /// Radius (m).
    pub radius: Vec<f64>,
    /// Mass with density scaling (kg).
    pub mass: Vec<f64>,
    /// 1 / mass (1/kg).
    pub inv_mass: Vec<f64>,
    /// 1 / (2/5·m·R²).
    pub inv_inertia: Vec<f64>,
    /// Held external force (capillary, model.md §3.7) and torque; constant between updates.
    pub ext_force: Vec<DVec3>,
    /// Held external torque (model.md §3.7; zero unless `torque = "lattice"`) (N·m).
    pub ext_torque: Vec<DVec3>,
}

impl Particles {
    /// Spheres at rest; `density` is the scaled density (solid density × scaling factor).
    pub fn new(pos: Vec<DVec3>, radius: Vec<f64>, density: f64) -> Self {
        let n = pos.len();
        assert_eq!(radius.len(), n);
        // model.md §2.1: m = ρ·4/3·π·R³, I = 2/5·m·R².
        let mass: Vec<f64> = radius
            .iter()
            .map(|r| density * 4.0 / 3.0 * PI * r * r * r)
            .collect();
        let inv_mass = mass.iter().map(|m| 1.0 / m).collect();
        let inv_inertia = mass
            .iter()
            .zip(&radius)
            .map(|(m, r)| 1.0 / (0.4 * m * r * r))
            .collect();
        Self {
            pos,
            vel: vec![DVec3::ZERO; n],
            omega: vec![DVec3::ZERO; n],
            radius,
            mass,
            inv_mass,
            inv_inertia,
            ext_force: vec![DVec3::ZERO; n],
            ext_torque: vec![DVec3::ZERO; n],
        }
    }

    /// The number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True without particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// The smallest radius (m); infinite without particles.
    pub fn r_min(&self) -> f64 {
        self.radius.iter().cloned().fold(f64::INFINITY, f64::min)
    }

    /// The largest radius (m); zero without particles.
    pub fn r_max(&self) -> f64 {
        self.radius.iter().cloned().fold(0.0, f64::max)
    }

    /// Σ 4/3·π·R³.
    pub fn solid_volume(&self) -> f64 {
        self.radius.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum()
    }

    /// Reorder every array by `order` (new index k takes old index order[k]).
    pub fn permute(&mut self, order: &[usize]) {
        fn p<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
            *v = order.iter().map(|&k| v[k]).collect();
        }
        p(&mut self.pos, order);
        p(&mut self.vel, order);
        p(&mut self.omega, order);
        p(&mut self.radius, order);
        p(&mut self.mass, order);
        p(&mut self.inv_mass, order);
        p(&mut self.inv_inertia, order);
        p(&mut self.ext_force, order);
        p(&mut self.ext_torque, order);
    }
}
