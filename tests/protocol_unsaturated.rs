//! Unsaturated protocols on small samples (model.md §3.7, 5.3–5.5, issue checks): the s = 0 path is the dry one,
//! suction strengthens, χ agrees with χ_cap at equilibrium, drying lowers Sr and the fully wetted count.

use std::sync::OnceLock;
use unsatdem::analysis::Analysis;
use unsatdem::lab::setup::initial_world;
use unsatdem::lab::{NoFiles, Run, RunError, RunIo};
use unsatdem::scenario::Scenario;
use unsatdem::snapshot::Snapshot;

const PREPARE: &str = r#"
[sample]
n = 300
seed = 21
initial_porosity = 0.8
[output]
series_every = 500
[[stages]]
type = "prepare"
pressure = "10 kPa"
ufr_tolerance = 5e-3
"#;

/// One dense sample, prepared once and branched by every test (model.md §5.5).
fn prepared() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let s = Scenario::from_toml(PREPARE, "prepare").unwrap();
        let world = initial_world(&s, std::path::Path::new(".")).unwrap();
        let mut run = Run::new(s, world);
        run.run_to_end(&mut NoFiles).unwrap();
        run
    })
}

fn branch(stages_and_options: &str) -> Run {
    let s = Scenario::from_toml(stages_and_options, "branch").unwrap();
    let mut run = Run::branch(s, prepared().clone());
    run.run_to_end(&mut NoFiles).unwrap();
    run
}

fn triaxial(suction_kpa: f64, extra: &str) -> Run {
    branch(&format!(
        r#"
        [output]
        series_every = 500
        [capillary]
        update_interval = 2000
        {extra}
        [[stages]]
        type = "triaxial"
        sigma3 = "10 kPa"
        suction = "{suction_kpa} kPa"
        suction_path = "jump"
        strain_per_step = 2e-6
        target_axial_strain = 0.04
        snapshots = []
        ufr_tolerance = 5e-3
        "#
    ))
}

fn bytes(run: &Run) -> (String, Vec<u8>) {
    let series = unsatdem::lab::series::series_csv(&run.series).unwrap();
    let state = postcard_like(run);
    (series, state)
}

/// Positions, velocities and tangential histories, bit for bit.
fn postcard_like(run: &Run) -> Vec<u8> {
    let w = &run.world;
    let mut out = Vec::new();
    for v in w
        .particles
        .pos
        .iter()
        .chain(&w.particles.vel)
        .chain(&w.particles.omega)
    {
        for c in v.to_array() {
            out.extend_from_slice(&c.to_bits().to_le_bytes());
        }
    }
    for p in &w.contacts.pairs {
        for c in p.shear.to_array() {
            out.extend_from_slice(&c.to_bits().to_le_bytes());
        }
    }
    out
}

#[test]
fn zero_suction_is_exactly_the_dry_path() {
    let plain = triaxial(0.0, "");
    let options = triaxial(
        0.0,
        "update = \"adaptive\"\nintegration = \"exact\"\ntorque = \"lattice\"\nno_toroidal_root = \"hemisphere\"",
    );
    assert_eq!(bytes(&plain), bytes(&options));
    assert_eq!(plain.coupling.updates, 0);
}

#[test]
fn suction_raises_the_peak_and_chi_matches_chi_cap() {
    let dry = triaxial(0.0, "");
    let wet = triaxial(40.0, "");
    let peak = |r: &Run| r.summaries.last().unwrap().peak_q.unwrap();
    assert!(
        peak(&wet) > peak(&dry),
        "peak q: s = 40 kPa {} vs dry {}",
        peak(&wet),
        peak(&dry)
    );
    // The start of shear follows equilibrium at a capillary update (model.md §3.7): χ from the contact stress and
    // χ_cap from the capillary stress agree there.
    let first = wet
        .series
        .iter()
        .find(|r| r.axial_strain == Some(0.0))
        .unwrap();
    let (chi, chi_cap) = (first.chi.unwrap(), first.chi_cap.unwrap());
    assert!(
        chi.is_finite() && (chi - chi_cap).abs() <= 0.02,
        "χ = {chi}, χ_cap = {chi_cap}"
    );
    assert!(dry.series.iter().all(|r| r.chi.is_none()));
}

#[test]
fn drying_lowers_saturation_and_the_fully_wetted_count() {
    let run = branch(
        r#"
        [capillary]
        update_interval = 2000
        [pm]
        voxel = "1 um"
        [[stages]]
        type = "desaturation"
        net_stress = "10 kPa"
        suctions = ["0 kPa", "20 kPa", "50 kPa", "100 kPa"]
        snapshots = false
        ufr_tolerance = 5e-3
        "#,
    );
    let rows = &run.desat_rows;
    assert_eq!(rows.len(), 4);
    // Where the voxel cannot resolve the cap radius Sr comes from the test's van Genuchten fit, which needs
    // 5 resolved points (model.md §4): with 3 here (r < 2h only at 100 kPa) an extrapolated row has no Sr.
    let resolved: Vec<_> = rows.iter().filter(|r| !r.sr_extrapolated).collect();
    assert!(resolved.len() >= 3, "{} resolved rows", resolved.len());
    assert!(
        rows.iter()
            .filter(|r| r.sr_extrapolated)
            .all(|r| r.sr.is_none())
    );
    for w in resolved.windows(2) {
        let (a, b) = (w[0].sr.unwrap(), w[1].sr.unwrap());
        assert!(
            b <= a + 1e-12,
            "Sr rose from {a} to {b} between {} and {} Pa",
            w[0].suction,
            w[1].suction
        );
    }
    assert_eq!(rows[0].sr, Some(1.0));
    // At s = 0 the sample is saturated: every grain under water, none dry (docs/outputs.md).
    assert_eq!(rows[0].n_dry, 0);
    assert_eq!(rows[0].n_fully_wetted, run.world.len());
    let wetted = |s: f64| rows.iter().find(|r| r.suction == s).unwrap().n_fully_wetted;
    assert!(
        wetted(100e3) < wetted(20e3),
        "fully wetted: {} at 20 kPa, {} at 100 kPa",
        wetted(20e3),
        wetted(100e3)
    );
    for r in rows.iter().filter(|r| r.suction > 0.0) {
        let (chi, chi_cap) = (r.chi.unwrap(), r.chi_cap.unwrap());
        assert!(
            chi.is_finite() && (chi - chi_cap).abs() <= 0.02,
            "s = {}: χ = {chi}, χ_cap = {chi_cap}",
            r.suction
        );
    }
}

/// Records the loading axis of every snapshot and its analysis.
#[derive(Default)]
struct Axes(Vec<(String, usize, usize)>);

impl RunIo for Axes {
    fn checkpoint(&mut self, _: &Run) -> Result<(), RunError> {
        Ok(())
    }
    fn stage_end(&mut self, _: &Run, _: usize) -> Result<(), RunError> {
        Ok(())
    }
    fn snapshot(
        &mut self,
        _: &Run,
        label: &str,
        snap: &Snapshot,
        a: &Analysis,
    ) -> Result<(), RunError> {
        self.0
            .push((label.to_string(), snap.loading_axis, a.loading_axis));
        Ok(())
    }
}

#[test]
fn snapshots_of_a_triaxial_test_follow_its_own_axis() {
    let s = Scenario::from_toml(
        r#"
        [output]
        series_every = 500
        [[stages]]
        type = "triaxial"
        sigma3 = "10 kPa"
        axis = "x"
        strain_per_step = 4e-6
        target_axial_strain = 0.004
        snapshots = [0.0, 0.004]
        ufr_tolerance = 5e-3
        "#,
        "axis",
    )
    .unwrap();
    assert_eq!(s.dem.loading_axis.index(), 1);
    let mut run = Run::branch(s, prepared().clone());
    let mut io = Axes::default();
    run.run_to_end(&mut io).unwrap();
    assert_eq!(io.0.len(), 2, "{:?}", io.0);
    for (label, snap_axis, analysis_axis) in &io.0 {
        assert_eq!((*snap_axis, *analysis_axis), (0, 0), "{label}");
    }
}
