//! Campaign files and their job trees (issue 8, model.md §5.5–5.6): the paper's Table 4 and the quick preset
//! expand to the right jobs with shared work done once; extra axes split the tree where they act; job
//! identities follow the scenario and its parents; bad campaign files are refused before any job starts,
//! naming the key.

mod campaign_support;

use campaign_support::*;
use std::path::Path;
use unsatdem::campaign::{CampaignSpec, JobKind, Plan, estimate, job_cost};
use unsatdem::scenario::{Scenario, Stage};

fn plan(text: &str) -> Plan {
    let spec = CampaignSpec::parse(text, "test.toml", Path::new(".")).unwrap();
    Plan::new(&spec).unwrap()
}

fn preset(name: &str) -> Plan {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("campaigns")
        .join(name);
    unsatdem::campaign::load_plan(&path).unwrap().1
}

fn count(p: &Plan, k: JobKind) -> usize {
    p.jobs.iter().filter(|j| j.kind == k).count()
}

#[test]
fn paper_preset_is_table_4() {
    let p = preset("paper.toml");
    assert_eq!(count(&p, JobKind::Prepare), 2);
    assert_eq!(count(&p, JobKind::Consolidate), 10);
    assert_eq!(count(&p, JobKind::Triaxial), 60);
    assert_eq!(count(&p, JobKind::Desaturation), 1);
    let mut tests = Vec::new();
    for j in &p.jobs {
        assert_eq!(j.scenario.stages.len(), 1, "{}: one stage per job", j.name);
        // Every job scenario is resolved: parsing it back gives the same text.
        assert_eq!(
            Scenario::from_toml(&j.toml, &j.name).unwrap().to_toml(),
            j.toml
        );
        let parent = j.parent.map(|k| &p.jobs[k]);
        match (&j.scenario.stages[0], j.kind) {
            (Stage::Prepare(st), JobKind::Prepare) => {
                assert_eq!(j.scenario.sample.n, 9977);
                assert_eq!(st.pressure.0, 10e3);
                let mu = if j.density == "dense" { 0.001 } else { 1.0 };
                assert_eq!(st.friction_prep, mu);
                assert!(parent.is_none());
            }
            (Stage::Consolidate(st), JobKind::Consolidate) => {
                let pj = parent.unwrap();
                assert_eq!(pj.kind, JobKind::Prepare);
                assert_eq!(pj.density, j.density);
                assert_eq!(Some(st.pressure.0), j.pressure);
                assert_eq!(
                    j.scenario.sample.from.as_deref(),
                    Some(format!("../{}", pj.name).as_str())
                );
            }
            (Stage::Triaxial(st), JobKind::Triaxial) => {
                let pj = parent.unwrap();
                assert_eq!(pj.kind, JobKind::Consolidate);
                assert_eq!(
                    (pj.density.as_str(), pj.pressure),
                    (j.density.as_str(), Some(st.sigma3.0))
                );
                assert_eq!(st.target_axial_strain, 0.2);
                assert_eq!(st.strain_per_step, 0.002 / 10_000.0);
                assert_eq!(j.scenario.capillary.update_interval, 10_000);
                tests.push((j.density.clone(), st.sigma3.0 / 1e3, st.suction.0 / 1e3));
            }
            (Stage::Desaturation(st), JobKind::Desaturation) => {
                assert_eq!(parent.unwrap().name, "consolidate-dense-100kPa");
                assert_eq!(st.net_stress.0, 100e3);
                let s: Vec<f64> = st.suctions.iter().map(|x| x.0 / 1e3).collect();
                let mut table4: Vec<f64> = (0..=10).map(|k| 10.0 * k as f64).collect();
                table4.extend((2..=9).map(|k| 100.0 * k as f64));
                assert_eq!(s, table4);
            }
            _ => panic!("{}: stage does not match the job kind", j.name),
        }
    }
    let mut want = Vec::new();
    for d in ["dense", "loose"] {
        for s3 in [10.0, 50.0, 100.0, 200.0, 400.0] {
            for s in [0.0, 20.0, 40.0, 60.0, 80.0, 100.0] {
                want.push((d.to_string(), s3, s));
            }
        }
    }
    assert_eq!(tests, want);
    assert!(p.index("triaxial-loose-400kPa-s60kPa").is_some());
    // model.md §5.6: ≈ 6e11 particle-steps; the shear alone is 60 × 9977 × 1e6.
    let e = estimate(&p, None, 2);
    let shear = 60.0 * 9977.0 * 1e6;
    assert!(
        e.particle_steps > shear && e.particle_steps < 1.2 * shear,
        "{:e}",
        e.particle_steps
    );
    let t = job_cost(&p.jobs[p.index("triaxial-dense-10kPa-s0kPa").unwrap()]);
    assert!((t.steps - 1e6).abs() / 1e6 < 0.01, "{}", t.steps);
}

#[test]
fn quick_preset_is_the_small_matrix() {
    let p = preset("quick.toml");
    assert_eq!(count(&p, JobKind::Prepare), 2);
    assert_eq!(count(&p, JobKind::Consolidate), 4);
    assert_eq!(count(&p, JobKind::Triaxial), 12);
    for j in &p.jobs {
        assert_eq!(j.scenario.sample.n, 1500);
        if let Stage::Triaxial(t) = &j.scenario.stages[0] {
            assert_eq!(t.target_axial_strain, 0.1);
            assert!([10e3, 100e3].contains(&t.sigma3.0));
            assert!([0.0, 40e3, 100e3].contains(&t.suction.0));
        }
    }
}

const SMALL: &str = r#"
name = "axes"
[base.sample]
n = 100
[matrix]
density = ["dense"]
sigma3 = ["10 kPa", "20 kPa"]
suction = [0, "40 kPa"]
"#;

#[test]
fn extra_axes_split_the_tree_where_they_act() {
    let base = plan(SMALL);
    assert_eq!(base.jobs.len(), 1 + 2 + 4);
    // A capillary field acts in the tests only: preparations and consolidations stay shared.
    let p = plan(&format!(
        "{SMALL}capillary.update_interval = [10000, 2000]\n"
    ));
    assert_eq!(
        (count(&p, JobKind::Prepare), count(&p, JobKind::Consolidate)),
        (1, 2)
    );
    assert_eq!(count(&p, JobKind::Triaxial), 8);
    let j = &p.jobs[p
        .index("triaxial-dense-20kPa-s40kPa-update_interval2000")
        .unwrap()];
    assert_eq!(j.scenario.capillary.update_interval, 2000);
    assert_eq!(j.variant, "update_interval2000");
    assert_eq!(p.jobs[0].scenario.capillary.update_interval, 10_000);
    // A consolidation field splits the consolidations, a sample field the preparations.
    let p = plan(&format!(
        "{SMALL}consolidate.ufr_tolerance = [1e-3, 2e-3]\n"
    ));
    assert_eq!(
        (count(&p, JobKind::Prepare), count(&p, JobKind::Consolidate)),
        (1, 4)
    );
    assert!(
        p.index("consolidate-dense-10kPa-ufr_tolerance0.002")
            .is_some()
    );
    let p = plan(&format!("{SMALL}sample.seed = [1, 2]\n"));
    assert_eq!(count(&p, JobKind::Prepare), 2);
    assert_eq!(count(&p, JobKind::Triaxial), 8);
    let j = &p.jobs[p.index("triaxial-dense-seed2-10kPa-s0kPa").unwrap()];
    assert_eq!(
        p.jobs[j.parent.unwrap()].name,
        "consolidate-dense-seed2-10kPa"
    );
    assert_eq!(j.scenario.sample.seed, 2);
}

#[test]
fn identities_follow_the_scenario_and_its_parents() {
    let a = plan(SMALL);
    assert_eq!(
        a.jobs.iter().map(|j| &j.identity).collect::<Vec<_>>(),
        plan(SMALL)
            .jobs
            .iter()
            .map(|j| &j.identity)
            .collect::<Vec<_>>()
    );
    let changed = |extra: &str| -> Vec<bool> {
        let b = plan(&format!("{SMALL}{extra}"));
        a.jobs
            .iter()
            .zip(&b.jobs)
            .map(|(x, y)| {
                assert_eq!(x.name, y.name);
                x.identity != y.identity
            })
            .collect()
    };
    // A test field changes the tests only; a preparation field changes every job below it.
    let t = changed("[triaxial]\ntarget_axial_strain = 0.1\n");
    assert_eq!(t, [false, false, false, true, true, true, true]);
    let p = changed("[prepare]\nufr_tolerance = 2e-3\n");
    assert!(p.iter().all(|&c| c));
}

/// Refused with exit code 2, naming `what`, before any job starts (the output folder is not created).
fn refused(text: &str, what: &str) {
    let root = tmp(&format!(
        "bad-{}",
        what.replace(|c: char| !c.is_alphanumeric(), "_")
    ));
    let file = root.join("bad.toml");
    std::fs::write(&file, text).unwrap();
    let out = root.join("out");
    let o = campaign(file.to_str().unwrap(), &out, &[]);
    assert_eq!(o.status.code(), Some(2), "{what}: {}", stderr(&o));
    assert!(
        stderr(&o).contains(what),
        "message does not name {what}: {}",
        stderr(&o)
    );
    assert!(!out.exists(), "{what}: the output folder was created");
}

/// A campaign file with the given matrix axes (TOML arrays) and extra matrix lines, 100 grains.
fn matrix_file(density: &str, sigma3: &str, suction: &str, extra: &str) -> String {
    format!(
        "[base.sample]\nn = 100\n[matrix]\ndensity = {density}\nsigma3 = {sigma3}\nsuction = {suction}\n{extra}"
    )
}

const OK_DENSITY: &str = "[\"dense\"]";
const OK_SIGMA3: &str = "[\"10 kPa\"]";
const OK_SUCTION: &str = "[0, \"40 kPa\"]";

#[test]
fn empty_matrix_axes_are_refused() {
    // Empty axes.
    refused(
        &matrix_file("[]", OK_SIGMA3, OK_SUCTION, ""),
        "matrix.density",
    );
    refused(
        &matrix_file(OK_DENSITY, "[]", OK_SUCTION, ""),
        "matrix.sigma3",
    );
    refused(
        &matrix_file(
            OK_DENSITY,
            OK_SIGMA3,
            OK_SUCTION,
            "capillary.update_interval = []",
        ),
        "matrix.capillary.update_interval",
    );
}

#[test]
fn duplicate_axis_values_are_refused_also_when_written_differently() {
    // Duplicate values, also when written differently.
    refused(
        &matrix_file("[\"dense\", \"dense\"]", OK_SIGMA3, OK_SUCTION, ""),
        "matrix.density",
    );
    refused(
        &matrix_file(OK_DENSITY, "[\"100 kPa\", 100000]", OK_SUCTION, ""),
        "matrix.sigma3",
    );
    refused(
        &matrix_file(OK_DENSITY, OK_SIGMA3, "[\"40kPa\", \"40 kPa\"]", ""),
        "matrix.suction",
    );
    refused(
        &matrix_file(
            OK_DENSITY,
            OK_SIGMA3,
            OK_SUCTION,
            "capillary.update_interval = [2000, 2000]",
        ),
        "matrix.capillary.update_interval",
    );
    refused(
        &matrix_file(
            OK_DENSITY,
            OK_SIGMA3,
            OK_SUCTION,
            "triaxial.strain_per_step = [1e-6, 0.000001]",
        ),
        "matrix.triaxial.strain_per_step",
    );
}

#[test]
fn unknown_campaign_fields_and_keys_are_refused() {
    // Unknown fields and keys.
    refused(
        &matrix_file(
            OK_DENSITY,
            OK_SIGMA3,
            OK_SUCTION,
            "capillary.update_intervl = [1, 2]",
        ),
        "update_intervl",
    );
    refused(
        &matrix_file(OK_DENSITY, OK_SIGMA3, OK_SUCTION, "nonsense.x = [1, 2]"),
        "matrix.nonsense.x",
    );
    refused(
        &format!(
            "{}[triaxial]\nstrain_per_stp = 1e-6\n",
            matrix_file(OK_DENSITY, OK_SIGMA3, OK_SUCTION, "")
        ),
        "triaxial.strain_per_stp",
    );
    refused(
        &format!(
            "colour = 1\n{}",
            matrix_file(OK_DENSITY, OK_SIGMA3, OK_SUCTION, "")
        ),
        "colour",
    );
    refused(
        &matrix_file("[\"medium\"]", OK_SIGMA3, OK_SUCTION, ""),
        "matrix.density[0]",
    );
    refused(
        "[base.sample]\nnn = 3\n[matrix]\ndensity = [\"dense\"]\nsigma3 = [1]\nsuction = [0]\n",
        "sample.nn",
    );
}

#[test]
fn bad_values_are_refused_since_every_generated_job_must_be_a_valid_scenario() {
    // Bad values: every generated job must be a valid scenario.
    refused(
        &matrix_file(OK_DENSITY, OK_SIGMA3, "[\"-5 kPa\"]", ""),
        "matrix.suction[0]",
    );
    refused(
        &matrix_file(OK_DENSITY, "[\"10 kPa\", \"0 kPa\"]", OK_SUCTION, ""),
        "matrix.sigma3[1]",
    );
    refused(
        &matrix_file(
            OK_DENSITY,
            OK_SIGMA3,
            OK_SUCTION,
            "capillary.update_interval = [0]",
        ),
        "capillary.update_interval",
    );
    refused(
        &format!(
            "{}[triaxial]\ntarget_axial_strain = 2.0\n",
            matrix_file(OK_DENSITY, OK_SIGMA3, OK_SUCTION, "")
        ),
        "triaxial.target_axial_strain",
    );
    refused(
        &format!(
            "{}[densities.dense]\nfriction_prep = -1\n",
            matrix_file(OK_DENSITY, OK_SIGMA3, OK_SUCTION, "")
        ),
        "prepare.friction_prep",
    );
}

#[test]
fn fields_the_campaign_sets_itself_are_refused() {
    // Fields the campaign sets itself.
    refused(
        &format!(
            "{}[triaxial]\nsuction = \"10 kPa\"\n",
            matrix_file(OK_DENSITY, OK_SIGMA3, OK_SUCTION, "")
        ),
        "triaxial.suction",
    );
    refused(
        &matrix_file(
            OK_DENSITY,
            OK_SIGMA3,
            OK_SUCTION,
            "consolidate.pressure = [1, 2]",
        ),
        "consolidate.pressure",
    );
}

#[test]
fn a_campaign_with_nothing_to_run_is_refused() {
    // Nothing to run.
    refused("[base.sample]\nn = 100\n", "nothing to run");
}
