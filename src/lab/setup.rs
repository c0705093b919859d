//! Building the DEM world a scenario describes: a generated cloud, a packing file, or an earlier run.

use super::generate::{GenerateError, random_cloud, spatial_order};
use crate::dem::{Particles, WallLaw, Walls, World, timestep_scale};
use crate::geometry::{Packing, PackingError, read_packing};
use crate::scenario::{Scenario, contact_law};
use glam::DVec3;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error(transparent)]
    Generate(#[from] GenerateError),
    #[error("sample.packing: {0}")]
    Packing(#[from] PackingError),
    #[error("sample.packing: the file has no `# box` line and no box could be derived")]
    NoBox,
}

/// Scaled density ρ·scaling (model.md §2.1).
pub fn scaled_density(s: &Scenario) -> f64 {
    s.material.solid_density.0 * s.material.density_scaling
}

/// The time step of a scenario for spheres with radii in [r_min, r_max] (model.md §2.4).
pub fn timestep(s: &Scenario, r_min: f64, r_max: f64) -> f64 {
    match s.dem.timestep {
        Some(dt) => dt.0,
        None => {
            s.dem.timestep_factor * timestep_scale(&contact_law(s), scaled_density(s), r_min, r_max)
        }
    }
}

/// Sphere–wall stiffness law matching the contact law (model.md §2.3).
pub fn wall_law(s: &Scenario) -> WallLaw {
    contact_law(s).wall()
}

/// A world around the given spheres and walls, with the scenario's material and integration settings.
pub fn world_from(
    s: &Scenario,
    mut centres: Vec<DVec3>,
    mut radii: Vec<f64>,
    lo: DVec3,
    hi: DVec3,
) -> World {
    let r_min = radii.iter().cloned().fold(f64::INFINITY, f64::min);
    let r_max = radii.iter().cloned().fold(0.0, f64::max);
    if s.dem.sort_particles {
        let order = spatial_order(&centres, 2.0 * r_max);
        centres = order.iter().map(|&k| centres[k]).collect();
        radii = order.iter().map(|&k| radii[k]).collect();
    }
    let r_mean = radii.iter().sum::<f64>() / radii.len() as f64;
    let wl = wall_law(s);
    let walls = Walls::new(lo, hi, wl.stiffness(r_mean), s.dem.max_wall_step * r_min);
    let mut walls = walls;
    walls.servo_gain = s.dem.servo_gain;
    let particles = Particles::new(centres, radii, scaled_density(s));
    World::new(
        particles,
        walls,
        contact_law(s),
        wl,
        timestep(s, r_min, r_max),
        s.material.damping,
        s.dem.skin * r_min,
    )
}

/// The initial world: the random cloud of `sample`, or the geometry of `sample.packing`.
pub fn initial_world(s: &Scenario, base: &Path) -> Result<World, SetupError> {
    if let Some(file) = &s.sample.packing {
        let path = base.join(file);
        let p: Packing = read_packing(&path)?;
        let b = p.bounds.ok_or(SetupError::NoBox)?;
        return Ok(world_from(s, p.centres, p.radii, b.lo, b.hi));
    }
    let psd: Vec<(f64, f64)> = s.sample.psd.iter().map(|(d, p)| (d.0, *p)).collect();
    let (centres, radii, b) =
        random_cloud(&psd, s.sample.n, s.sample.seed, s.sample.initial_porosity)?;
    Ok(world_from(s, centres, radii, b.lo, b.hi))
}
