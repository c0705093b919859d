//! Scenario parsing and refusal (model.md §7): units at the edges, defaults, unknown fields and impossible values.

use unsatdem::scenario::{Scenario, ScenarioError, Stage};

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml(text, "test.toml")
}

#[test]
fn empty_file_is_the_documented_default() {
    let s = parse("").unwrap();
    assert_eq!(s, Scenario::default());
}

#[test]
fn unit_strings_are_read_in_si() {
    let s = parse(
        r#"
        [sample]
        n = 300
        psd = [["11.7 um", 0], ["20um", 40], ["34.5 µm", 100]]
        [material]
        solid_density = "2710 kg/m3"
        kn_over_r = "150 MPa"
        [[stages]]
        type = "prepare"
        pressure = "10 kPa"
        [[stages]]
        type = "triaxial"
        sigma3 = "50kPa"
        suction = "40 kPa"
        "#,
    )
    .unwrap();
    assert_eq!(s.sample.n, 300);
    assert!((s.sample.psd[1].0.0 - 20e-6).abs() < 1e-20);
    assert_eq!(s.material.laws.radius_scaled.kn_over_r.0, 1.5e8);
    match &s.stages[1] {
        Stage::Triaxial(t) => {
            assert_eq!(t.sigma3.0, 5e4);
            assert_eq!(t.suction.0, 4e4);
        }
        other => panic!("{other:?}"),
    }
    // The resolved scenario reads back to the same values.
    assert_eq!(parse(&s.to_toml()).unwrap(), s);
}

fn refused(text: &str, field: &str) {
    let e = parse(text).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains(field), "message {msg:?} should name {field:?}");
}

#[test]
fn impossible_values_are_refused_naming_the_field() {
    refused("[sample]\nn = 0", "sample.n");
    refused(
        "[sample]\npsd = [[\"-1 um\", 0], [\"30 um\", 100]]",
        "sample.psd[0].diameter",
    );
    refused(
        "[sample]\npsd = [[\"40 um\", 0], [\"30 um\", 100]]",
        "sample.psd",
    );
    refused(
        "[sample]\npsd = [[\"10 um\", 0], [\"20 um\", 60], [\"30 um\", 50], [\"40 um\", 100]]",
        "sample.psd[2].percent",
    );
    refused("[material]\nfriction = -0.1", "material.friction");
    refused("[dem]\ntimestep_factor = 0.6", "dem.timestep_factor");
    refused("[dem]\ntimestep = \"1 s\"", "dem.timestep");
    refused(
        "[capillary]\nupdate_interval = 0",
        "capillary.update_interval",
    );
    refused(
        "[[stages]]\ntype = \"triaxial\"\nsigma3 = 0",
        "stages[0].sigma3",
    );
    refused(
        "[[stages]]\ntype = \"triaxial\"\ntarget_axial_strain = -0.1",
        "stages[0].target_axial_strain",
    );
    refused(
        "[[stages]]\ntype = \"triaxial\"\nsuction = \"-5 kPa\"",
        "stages[0].suction",
    );
    refused("[capillary]\nsuction = \"-5 kPa\"", "capillary.suction");
    refused(
        "[[stages]]\ntype = \"desaturation\"\nsuctions = [\"10 kPa\", \"-1 kPa\"]",
        "stages[0].suctions[1]",
    );
}

#[test]
fn unknown_fields_wrong_types_and_units_are_refused() {
    refused("[sample]\nnn = 3", "nn");
    refused(
        "[[stages]]\ntype = \"prepare\"\npresure = \"10 kPa\"",
        "presure",
    );
    refused("[[stages]]\ntype = \"shear\"", "shear");
    refused("[material]\nfriction = \"a lot\"", "material.friction");
    refused("[material]\nkn_over_r = \"150 MPaa\"", "material.kn_over_r");
    refused("[dem]\nloading_axis = \"w\"", "dem.loading_axis");
    refused("[capillary]\nline_cap = \"max\"", "capillary.line_cap");
}

#[test]
fn default_snapshots_stop_at_the_end_of_a_shorter_test() {
    let triaxial = |text: &str| match parse(text).map(|s| s.stages[0].clone()) {
        Ok(Stage::Triaxial(t)) => Ok(t),
        other => Err(format!("{other:?}")),
    };
    let t = triaxial("[[stages]]\ntype = \"triaxial\"\ntarget_axial_strain = 0.1").unwrap();
    assert_eq!(t.snapshots, [0.0, 0.02]);
    // Strains the user lists are checked against the test's end.
    let err =
        parse("[[stages]]\ntype = \"triaxial\"\ntarget_axial_strain = 0.1\nsnapshots = [0.0, 0.2]")
            .unwrap_err()
            .to_string();
    assert!(err.contains("stages[0].snapshots[1]"), "{err}");
}

#[test]
fn every_law_keeps_its_keys_in_material_in_the_written_order() {
    let s = parse("[material]\ncontact_law = \"global\"\nkn = \"2 kN/m\"\ngamma_n = \"3 Hz\"\n")
        .unwrap();
    assert_eq!(s.material.laws.global.kn.0, 2e3);
    assert_eq!(s.material.laws.global.gamma_n.0, 3.0);
    let text = s.to_toml();
    let section = text.split("[material]\n").nth(1).unwrap();
    let keys: Vec<&str> = section
        .lines()
        .take_while(|l| !l.is_empty())
        .map(|l| l.split(" = ").next().unwrap())
        .collect();
    assert_eq!(
        keys,
        [
            "solid_density",
            "density_scaling",
            "contact_law",
            "kn_over_r",
            "ks_over_kn",
            "friction",
            "damping",
            "normal_damping_ratio",
            "kn",
            "kt",
            "gamma_n",
            "gamma_t"
        ]
    );
    assert_eq!(parse(&text).unwrap(), s);
    // A stiffness must be positive only for the law in use; signs are checked for every law.
    refused(
        "[material]\ncontact_law = \"global\"\nkn = 0",
        "material.kn",
    );
    assert!(parse("[material]\nkn = 0").is_ok());
    refused("[material]\ngamma_t = -1", "material.gamma_t");
    refused("[material]\nkn_over_r = 0", "material.kn_over_r");
    refused("[material]\nkn_ovr_r = 1", "kn_ovr_r");
}

#[test]
fn an_error_inside_a_stage_carries_its_field_path_as_a_field() {
    let cases = [
        (
            "[[stages]]\ntype = \"triaxial\"\naxis = \"w\"\n",
            "stages[0].axis",
            "unknown variant `w`, expected one of `x`, `y`, `z`\nin `axis`\n",
        ),
        (
            "[[stages]]\ntype = \"prepare\"\n[[stages]]\ntype = \"bogus\"\n",
            "stages[1].type",
            "unknown stage type `bogus` (one of prepare, consolidate, desaturation, triaxial)",
        ),
        (
            "[[stages]]\ntype = 3\n",
            "stages[0].type",
            "`type` must be a string (one of prepare, consolidate, desaturation, triaxial)",
        ),
    ];
    for (text, want_field, want_message) in cases {
        let err = parse(text).unwrap_err();
        assert_eq!(
            err.to_string(),
            format!("test.toml: field `{want_field}`: {want_message}")
        );
        match err {
            ScenarioError::Field { field, message, .. } => {
                assert_eq!(field, want_field);
                assert_eq!(message, want_message);
            }
            other => panic!("not a field error: {other:?}"),
        }
    }
    // An error at the stage itself (no `type`) names the stage.
    let err = parse("[[stages]]\npressure = \"1 kPa\"\n").unwrap_err();
    assert!(
        matches!(&err, ScenarioError::Field { field, .. } if field == "stages[0]"),
        "{err:?}"
    );
    assert!(err.to_string().contains("missing field `type`"), "{err}");
}

#[test]
fn every_error_is_reported_once_each_with_its_origin() {
    let err = parse(
        "[sample]\ninitial_porosity = 2\n[dem]\nskin = -1\n[[stages]]\ntype = \"prepare\"\npressure = 0\n",
    )
    .unwrap_err();
    let ScenarioError::Several { errors } = &err else {
        panic!("expected several errors: {err}");
    };
    let fields: Vec<&str> = errors
        .iter()
        .map(|e| match e {
            ScenarioError::Invalid { field, origin, .. } => {
                assert_eq!(origin, "test.toml");
                field.as_str()
            }
            e => panic!("{e}"),
        })
        .collect();
    assert_eq!(
        fields,
        ["sample.initial_porosity", "dem.skin", "stages[0].pressure"]
    );
    assert_eq!(err.to_string().lines().count(), 3, "{err}");
    // One error stays that error.
    assert!(matches!(
        parse("[dem]\nskin = -1\n").unwrap_err(),
        ScenarioError::Invalid { .. }
    ));
}

#[test]
fn keys_that_override_each_other_conflict_only_when_both_are_written() {
    let text = "[[stages]]\ntype = \"prepare\"\n[[stages]]\ntype = \"triaxial\"\nstrain_rate = \"0.01/s\"\n";
    let s = parse(text).unwrap();
    let both = format!("{text}strain_per_step = 2e-7\n");
    let err = parse(&both).unwrap_err();
    assert!(
        matches!(&err, ScenarioError::Invalid { field, .. } if field == "stages[1].strain_per_step"),
        "{err}"
    );
    // The resolved text reads back as a user's scenario (the overridden key is not written) and as a
    // resolved one, to the same scenario.
    let resolved = s.to_toml();
    assert!(
        !resolved
            .lines()
            .any(|l| l.trim_start().starts_with("strain_per_step")),
        "{resolved}"
    );
    assert_eq!(parse(&resolved).unwrap(), s);
    assert_eq!(Scenario::from_resolved(&resolved, "r").unwrap(), s);
    // A resolved text that writes both keys (as this program did before) is accepted as resolved.
    assert!(Scenario::from_resolved(&both, "r").is_ok());
}

#[test]
fn differences_name_every_changed_field() {
    let a = parse("[[stages]]\ntype = \"prepare\"\npressure = \"10 kPa\"\n").unwrap();
    let b = parse("[output]\nvtk = false\n[[stages]]\ntype = \"prepare\"\npressure = \"20 kPa\"\n")
        .unwrap();
    let d = a.differences(&b);
    let fields: Vec<&str> = d.iter().map(|d| d.field.as_str()).collect();
    assert_eq!(fields, ["output.vtk", "stages[0].pressure"]);
    assert!(d[0].is_safe() && !d[1].is_safe());
    assert_eq!(d[1].to_string(), "`stages[0].pressure`: 10000.0 → 20000.0");
    assert!(a.differences(&a).is_empty());
}
