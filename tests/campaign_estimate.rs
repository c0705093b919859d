//! The campaign estimate's shear under `rate_control = "inertial"` (model.md §5.4, issue 15 item 5): the
//! rate that holds the inertial number follows sqrt(p′), so on dry samples (p′ ∝ σ3) the shear steps scale
//! as 1/sqrt(σ3) where neither the ceiling nor the 10 %-per-row limit binds; suction adds its capillary
//! stress to p′ and shortens the test; the ceiling bounds the steps from below; a fixed rate stays the
//! target over the strain per step.

use std::path::Path;
use unsatdem::campaign::{CampaignSpec, JobKind, Plan, job_cost};
use unsatdem::scenario::Stage;

fn preset_text(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("campaigns")
        .join(name);
    std::fs::read_to_string(path).unwrap()
}

fn plan(text: &str) -> Plan {
    let spec = CampaignSpec::parse(text, "test.toml", Path::new(".")).unwrap();
    Plan::new(&spec).unwrap()
}

/// The paper's matrix with the rate controller (the lead's paper-fast preset has the same key).
fn paper_fast() -> Plan {
    let text = preset_text("paper.toml")
        .replace("[triaxial]\n", "[triaxial]\nrate_control = \"inertial\"\n");
    plan(&text)
}

fn shear(p: &Plan, job: &str) -> f64 {
    let j = &p.jobs[p.index(job).unwrap_or_else(|| panic!("no job {job}"))];
    job_cost(j).shear_steps
}

#[test]
fn dry_shear_steps_scale_as_one_over_the_root_of_sigma3() {
    let p = paper_fast();
    let (s10, s400) = (
        shear(&p, "triaxial-dense-10kPa-s0kPa"),
        shear(&p, "triaxial-dense-400kPa-s0kPa"),
    );
    // sqrt(400/10) = 6.3246, up to where the rows fall on the rise of p′ over the first 1 % of strain
    // (the rate is held over a row: 0.16 of that rise at 400 kPa, a lag worth ≈ 0.1 % of the steps).
    assert!(
        (s10 / s400 - 40f64.sqrt()).abs() < 3e-3 * 40f64.sqrt(),
        "{s10} / {s400}"
    );
    // The paper's fixed rate: 1e6 shear steps for 20 %; the controller at I = 5e-4 needs fewer at every σ3
    // above 10 kPa.
    assert!(s400 < 0.2e6, "{s400}");
}

#[test]
fn suction_shortens_the_shear_and_the_ceiling_bounds_it() {
    let p = paper_fast();
    for s3 in ["10kPa", "50kPa", "400kPa"] {
        let dry = shear(&p, &format!("triaxial-loose-{s3}-s0kPa"));
        let wet = shear(&p, &format!("triaxial-loose-{s3}-s40kPa"));
        assert!(wet < dry, "σ3 = {s3}: {wet} wet against {dry} dry");
    }
    for j in p.jobs.iter().filter(|j| j.kind == JobKind::Triaxial) {
        let Stage::Triaxial(t) = &j.scenario.stages[0] else {
            unreachable!()
        };
        let c = job_cost(j);
        assert!(
            c.shear_steps >= t.target_axial_strain / t.max_strain_per_step - 1e-6,
            "{}: {} steps beat the ceiling",
            j.name,
            c.shear_steps
        );
        assert!(c.shear_steps <= c.steps && c.shear_steps > 0.0);
    }
}

#[test]
fn a_fixed_rate_is_the_target_over_the_strain_per_step() {
    let p = plan(&preset_text("paper.toml"));
    for j in p.jobs.iter().filter(|j| j.kind == JobKind::Triaxial) {
        assert_eq!(job_cost(j).shear_steps, 0.2 / 2e-7, "{}", j.name);
    }
    let quick = plan(&preset_text("quick.toml"));
    let c = job_cost(&quick.jobs[quick.index("triaxial-dense-10kPa-s0kPa").unwrap()]);
    assert_eq!(c.shear_steps, 0.1 / 5e-7);
    // A dry test runs dry throughout: its suction "path" is one consolidation.
    assert_eq!(c.dry_steps, c.steps);
}
