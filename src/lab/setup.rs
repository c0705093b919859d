//! Building the DEM world a scenario describes: a generated cloud, a packing file, or an earlier run.

use super::generate::{GenerateError, random_cloud, spatial_order};
use crate::dem::{Particles, WallLaw, Walls, World, timestep_scale};
use crate::geometry::{Packing, PackingError, read_packing};
use crate::scenario::{
    MIN_PARTICLES, Scenario, ScenarioError, StageKind, check_voxel, contact_law,
};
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
    /// The sample cannot run the scenario's stages (every reason, one per line).
    #[error(transparent)]
    Refused(#[from] ScenarioError),
}

/// A refusal of `field` = `value`, in the scenario's words.
fn refusal(field: &str, value: impl std::fmt::Display, reason: String) -> ScenarioError {
    ScenarioError::Invalid {
        origin: String::new(),
        field: field.to_string(),
        value: value.to_string(),
        reason,
    }
}

/// Why the spheres of `sample.packing` (`file`) cannot start the scenario: too few of them, spheres that
/// are not inside the box, a pore-morphology voxel too coarse for them or larger than the box.
pub fn packing_errors(scenario: &Scenario, file: &str, p: &Packing) -> Vec<ScenarioError> {
    let mut errors = Vec::new();
    let value = format!("{file:?}");
    if p.radii.len() < MIN_PARTICLES {
        errors.push(refusal(
            "sample.packing",
            &value,
            format!(
                "holds {} spheres; at least {MIN_PARTICLES} are needed for the stress-controlled \
                 equilibrium of a stage (model.md §5.1)",
                p.radii.len()
            ),
        ));
    }
    let Some(b) = p.bounds else {
        errors.push(refusal(
            "sample.packing",
            &value,
            "the file has no `# box` line and no box could be derived".into(),
        ));
        return errors;
    };
    // A sphere that pokes through a wall starts with an overlap the wall springs cannot resolve (model.md §2.3).
    let outside = p
        .centres
        .iter()
        .zip(&p.radii)
        .enumerate()
        .find(|(_, (c, r))| (**c - **r).cmplt(b.lo).any() || (**c + **r).cmpgt(b.hi).any());
    if let Some((k, (c, r))) = outside {
        let count = p
            .centres
            .iter()
            .zip(&p.radii)
            .filter(|(c, r)| (**c - **r).cmplt(b.lo).any() || (**c + **r).cmpgt(b.hi).any())
            .count();
        errors.push(refusal(
            "sample.packing",
            &value,
            format!(
                "{count} spheres are not inside the box [{:e}, {:e}, {:e}] – [{:e}, {:e}, {:e}] m; the \
                 first is sphere {k} (data row {}: centre ({:e}, {:e}, {:e}) m, radius {r:e} m)",
                b.lo.x,
                b.lo.y,
                b.lo.z,
                b.hi.x,
                b.hi.y,
                b.hi.z,
                k + 1,
                c.x,
                c.y,
                c.z
            ),
        ));
    }
    if let Some(v) = scenario.pm.voxel {
        let d_min = 2.0 * p.radii.iter().copied().fold(f64::INFINITY, f64::min);
        let side = (b.hi - b.lo).min_element();
        if let Err(e) = check_voxel("pm.voxel", v.0, d_min, Some(side)) {
            errors.push(e);
        }
    }
    errors
}

/// Why the scenario's first stage cannot start from its sample: on a generated cloud (no `sample.from`,
/// no `sample.packing`) only a `prepare` stage can run, the others need a prepared sample (model.md §5.5).
pub fn first_stage_error(scenario: &Scenario) -> Option<ScenarioError> {
    let s = &scenario.sample;
    let kind = scenario.stages.first()?.kind();
    if s.from.is_some() || s.packing.is_some() || kind == StageKind::Prepare {
        return None;
    }
    Some(refusal(
        "stages[0].type",
        format!("{kind:?}", kind = kind.as_str()),
        format!(
            "a {kind} stage needs a prepared sample, but the sample is a generated cloud (porosity {}): \
             put a `prepare` stage first, or start from a prepared run with sample.from or a packing with \
             sample.packing",
            s.initial_porosity
        ),
    ))
}

/// Every reason the scenario's sample cannot start its stages that needs the files it names (read from
/// `base`): the packing exists, parses and fits its box, the first stage has a prepared sample. A
/// `sample.from` folder is the output layer's to check (it holds a checkpoint).
pub fn sample_errors(scenario: &Scenario, base: &Path) -> Vec<ScenarioError> {
    let mut errors: Vec<ScenarioError> = first_stage_error(scenario).into_iter().collect();
    if let Some(file) = &scenario.sample.packing {
        match read_packing(&base.join(file)) {
            Ok(p) => errors.extend(packing_errors(scenario, file, &p)),
            Err(e) => errors.push(refusal(
                "sample.packing",
                format!("{file:?}"),
                e.to_string(),
            )),
        }
    }
    errors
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
/// Refused before anything is built: a first stage that needs a prepared sample, a packing that cannot
/// start the stages (`packing_errors`).
pub fn initial_world(scenario: &Scenario, base: &Path) -> Result<World, SetupError> {
    let mut errors: Vec<ScenarioError> = first_stage_error(scenario).into_iter().collect();
    if let Some(file) = &scenario.sample.packing {
        let path = base.join(file);
        let p: Packing = read_packing(&path)?;
        errors.extend(packing_errors(scenario, file, &p));
        ScenarioError::from_list(errors)?;
        let b = p.bounds.ok_or(SetupError::NoBox)?;
        return Ok(world_from(scenario, p.centres, p.radii, b.lo, b.hi));
    }
    ScenarioError::from_list(errors)?;
    let psd: Vec<(f64, f64)> = scenario.sample.psd.iter().map(|(d, p)| (d.0, *p)).collect();
    let (centres, radii, b) = random_cloud(
        &psd,
        scenario.sample.n,
        scenario.sample.seed,
        scenario.sample.initial_porosity,
    )?;
    Ok(world_from(scenario, centres, radii, b.lo, b.hi))
}
