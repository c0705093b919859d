//! Rate control of the triaxial shear (model.md §5.4): `rate_control = "inertial"` holds the inertial number
//! I = ε̇·d̄·sqrt(ρ_scaled/p′) at its target within 10 % on a steady shear and never exceeds the ceiling;
//! `fixed` shears at the strain per step asked. I is recomputed here from the series' own columns (strain
//! per step, mean contact stress) and the sample's radii, not taken from the controller.

use unsatdem::lab::setup::initial_world;
use unsatdem::lab::{NoFiles, Run};
use unsatdem::scenario::Scenario;

fn sheared(control: &str) -> Run {
    let text = format!(
        r#"[sample]
n = 300
seed = 8
initial_porosity = 0.8
[output]
series_every = 200
[[stages]]
type = "prepare"
pressure = "100 kPa"
ufr_tolerance = 5e-3
[[stages]]
type = "triaxial"
sigma3 = "100 kPa"
suction = "0 kPa"
target_axial_strain = 0.006
snapshots = []
ufr_tolerance = 5e-3
{control}
"#
    );
    let s = Scenario::from_toml(&text, "test").unwrap();
    let world = initial_world(&s, std::path::Path::new(".")).unwrap();
    let mut run = Run::new(s, world);
    run.run_to_end(&mut NoFiles).unwrap();
    run
}

/// (strain per step, mean contact stress) of every shear row.
fn shear_rows(run: &Run) -> Vec<(f64, f64)> {
    run.series
        .iter()
        .filter(|r| r.axial_strain.is_some())
        .map(|r| (r.strain_per_step.unwrap(), r.mean_contact_stress.unwrap()))
        .collect()
}

fn inertial_number(run: &Run, strain_per_step: f64, p: f64) -> f64 {
    let r = &run.world.particles.radius;
    let d_mean = 2.0 * r.iter().sum::<f64>() / r.len() as f64;
    let m = &run.scenario.material;
    let rho = m.solid_density.0 * m.density_scaling;
    strain_per_step / run.world.dt * d_mean * (rho / p).sqrt()
}

#[test]
fn inertial_control_holds_the_target_within_ten_percent() {
    // A ceiling far above the rate the target needs, so that only the target sets it.
    let run =
        sheared("rate_control = \"inertial\"\ninertial_number = 5e-4\nmax_strain_per_step = 1e-3");
    let rows = shear_rows(&run);
    assert!(rows.len() > 10, "{} shear rows", rows.len());
    // The first row sets the rate; from the second on each row shows the rate set at the row before.
    for (k, &(sps, p)) in rows.iter().enumerate().skip(1) {
        let i = inertial_number(&run, sps, p);
        assert!(
            (i / 5e-4 - 1.0).abs() <= 0.1,
            "row {k}: I = {i:.3e} (strain per step {sps:.3e}, p′ = {p:.4e} Pa)"
        );
    }
}

#[test]
fn inertial_control_never_exceeds_the_ceiling() {
    let ceiling = 2e-6;
    let run = sheared(&format!(
        "rate_control = \"inertial\"\ninertial_number = 1e-2\nmax_strain_per_step = {ceiling}"
    ));
    let rows = shear_rows(&run);
    assert!(!rows.is_empty());
    for &(sps, p) in &rows {
        assert!(
            sps <= ceiling * (1.0 + 1e-12),
            "strain per step {sps:e} above {ceiling:e}"
        );
        // I = 1e-2 needs far more than the ceiling here: the ceiling is what shears.
        assert!(inertial_number(&run, sps, p) < 1e-2);
    }
    assert!(
        rows.iter()
            .skip(1)
            .all(|&(sps, _)| (sps / ceiling - 1.0).abs() < 1e-12),
        "the ceiling binds from the second row on"
    );
}

#[test]
fn fixed_rate_shears_at_the_strain_per_step_asked() {
    let run = sheared("strain_per_step = 3e-6");
    for (sps, _) in shear_rows(&run) {
        assert!((sps / 3e-6 - 1.0).abs() < 1e-12, "strain per step {sps:e}");
    }
}
