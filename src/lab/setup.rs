//! Building the DEM world a scenario describes: a generated cloud, a packing file, or an earlier run.

use super::generate::{GenerateError, random_cloud, spatial_order};
use crate::dem::{Particles, WallLaw, Walls, World, timestep_scale};
use crate::geometry::{Packing, PackingError, read_packing};
use crate::scenario::{Scenario, contact_law};
use glam::DVec3;
use std::path::Path;

/// Why the initial world cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The random cloud.
    #[error(transparent)]
    Generate(#[from] GenerateError),
    /// The packing file.
    #[error("sample.packing: {0}")]
    Packing(#[from] PackingError),
    /// The packing file has no box.
    #[error("sample.packing: the file has no `# box` line and no box could be derived")]
    NoBox,
}

/// Scaled density ρ·scaling (model.md §2.1).
pub fn scaled_density(scenario: &Scenario) -> f64 {
    scenario.material.solid_density.0 * scenario.material.density_scaling
}

/// The time step of a scenario for spheres with radii in [r_min, r_max] (model.md §2.4).
pub fn timestep(scenario: &Scenario, r_min: f64, r_max: f64) -> f64 {
    match scenario.dem.timestep {
        Some(dt) => dt.0,
        None => {
            scenario.dem.timestep_factor
                * timestep_scale(
                    &contact_law(scenario),
                    scaled_density(scenario),
                    r_min,
                    r_max,
                )
        }
    }
}

/// Sphere–wall stiffness law matching the contact law (model.md §2.3).
pub fn wall_law(s: &Scenario) -> WallLaw {
    contact_law(s).wall()
}

/// A world around the given spheres and walls, with the scenario's material and integration settings.
pub fn world_from(
    scenario: &Scenario,
    mut centres: Vec<DVec3>,
    mut radii: Vec<f64>,
    lo: DVec3,
    hi: DVec3,
) -> World {
    let r_min = radii.iter().cloned().fold(f64::INFINITY, f64::min);
    let r_max = radii.iter().cloned().fold(0.0, f64::max);
    if scenario.dem.sort_particles {
        let order = spatial_order(&centres, 2.0 * r_max);
        centres = order.iter().map(|&k| centres[k]).collect();
        radii = order.iter().map(|&k| radii[k]).collect();
    }
    let r_mean = radii.iter().sum::<f64>() / radii.len() as f64;
    let wl = wall_law(scenario);
    let walls = Walls::new(
        lo,
        hi,
        wl.stiffness(r_mean),
        scenario.dem.max_wall_step * r_min,
    );
    let mut walls = walls;
    walls.servo_gain = scenario.dem.servo_gain;
    let particles = Particles::new(centres, radii, scaled_density(scenario));
    World::new(
        particles,
        walls,
        contact_law(scenario),
        wl,
        timestep(scenario, r_min, r_max),
        scenario.material.damping,
        scenario.dem.skin * r_min,
    )
}

/// The initial world: the random cloud of `sample`, or the geometry of `sample.packing`.
pub fn initial_world(scenario: &Scenario, base: &Path) -> Result<World, SetupError> {
    if let Some(file) = &scenario.sample.packing {
        let path = base.join(file);
        let p: Packing = read_packing(&path)?;
        let b = p.bounds.ok_or(SetupError::NoBox)?;
        return Ok(world_from(scenario, p.centres, p.radii, b.lo, b.hi));
    }
    let psd: Vec<(f64, f64)> = scenario.sample.psd.iter().map(|(d, p)| (d.0, *p)).collect();
    let (centres, radii, b) = random_cloud(
        &psd,
        scenario.sample.n,
        scenario.sample.seed,
        scenario.sample.initial_porosity,
    )?;
    Ok(world_from(scenario, centres, radii, b.lo, b.hi))
}
