//! Reliability cases: inputs refused before any work (issue 17 item 4), every error of a scenario at once,
//! and no NaN in an output (item 5). Each refusal exits with code 2, names the field and its value, and
//! writes nothing: not even the output folder.

use super::support::{SMALL, bin, expect_code, listing, scratch, stderr, write};
use std::path::{Path, PathBuf};
use std::process::Output;

/// `unsatdem ARGS…` in `dir`.
fn unsatdem(dir: &Path, args: &[&str]) -> Output {
    bin().current_dir(dir).args(args).output().unwrap()
}

/// `run` and `check` of `text` both refuse it with code 2, naming every one of `fields` (and each
/// `value`), and leave nothing behind but the scenario file.
fn refused(case: &str, text: &str, expected: &[&str]) -> String {
    let dir = scratch(&format!("refusals-{case}"));
    write(&dir, "s.toml", text);
    let before = listing(&dir);
    let run = unsatdem(&dir, &["run", "s.toml", "--out", "out"]);
    expect_code(&run, 2);
    let message = stderr(&run);
    for e in expected {
        assert!(
            message.contains(e),
            "{case}: run's message lacks {e:?}:\n{message}"
        );
    }
    assert!(
        !dir.join("out").exists(),
        "{case}: the output folder was created"
    );
    assert_eq!(listing(&dir), before, "{case}: run wrote files");
    let check = unsatdem(&dir, &["check", "s.toml"]);
    expect_code(&check, 2);
    for e in expected {
        assert!(
            stderr(&check).contains(e),
            "{case}: check's message lacks {e:?}:\n{}",
            stderr(&check)
        );
    }
    assert!(check.stdout.is_empty(), "{case}: check printed a scenario");
    message
}

/// A packing file of a 3×3×3 lattice of 10 µm spheres 25 µm apart in a 75 µm box, the sphere `moved`
/// (if any) shifted by `dx`.
fn lattice_packing(dir: &Path, name: &str, moved: Option<(usize, f64)>) -> PathBuf {
    let mut text = String::from("# box 0,0,0,7.5e-5,7.5e-5,7.5e-5\nx,y,z,radius\n");
    for k in 0..27 {
        let (i, j, l) = (k % 3, (k / 3) % 3, k / 9);
        let mut x = 12.5e-6 + 25e-6 * i as f64;
        if let Some((m, dx)) = moved
            && m == k
        {
            x += dx;
        }
        let y = 12.5e-6 + 25e-6 * j as f64;
        let z = 12.5e-6 + 25e-6 * l as f64;
        text.push_str(&format!("{x:e},{y:e},{z:e},1e-5\n"));
    }
    write(dir, name, &text)
}

#[test]
fn check_and_run_report_every_error_of_a_scenario_each_naming_its_field() {
    let text = "[sample]\nn = 300\ninitial_porosity = 0.2\n[material]\nfriction = -0.5\n\
                [capillary]\nlattice = 100\n[[stages]]\ntype = \"prepare\"\npressure = \"-1 kPa\"\n";
    let message = refused(
        "all-errors",
        text,
        &[
            "sample.initial_porosity` = 0.2",
            "material.friction` = -0.5",
            "capillary.lattice` = 100",
            "stages[0].pressure` = -1000",
        ],
    );
    // One line per error.
    assert!(
        message.lines().filter(|l| l.contains("field `")).count() >= 4,
        "{message}"
    );
}

#[test]
fn a_parse_error_of_the_toml_stays_one_error() {
    let dir = scratch("refusals-toml");
    write(&dir, "s.toml", "[sample\nn = 3\n");
    let o = unsatdem(&dir, &["check", "s.toml"]);
    expect_code(&o, 2);
    assert_eq!(stderr(&o).matches("s.toml").count(), 1, "{}", stderr(&o));
}

#[test]
fn sample_from_must_name_a_finished_run() {
    let message = refused(
        "from-missing",
        "[sample]\nfrom = \"no-such-run\"\n[material]\nfriction = -1\n[[stages]]\ntype = \"triaxial\"\n",
        &["sample.from` = \"no-such-run\"", "material.friction` = -1"],
    );
    assert!(message.contains("no finished run"), "{message}");
    // An interrupted run is not a sample either.
    let dir = scratch("refusals-from-unfinished");
    write(&dir, "p.toml", SMALL);
    expect_code(
        &unsatdem(
            &dir,
            &["run", "p.toml", "--out", "p", "--abort-at-step", "3500"],
        ),
        137,
    );
    write(
        &dir,
        "t.toml",
        "[sample]\nfrom = \"p\"\n[[stages]]\ntype = \"triaxial\"\n",
    );
    let o = unsatdem(&dir, &["check", "t.toml"]);
    expect_code(&o, 2);
    assert!(
        stderr(&o).contains("sample.from") && stderr(&o).contains("not finished"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn sample_packing_must_exist_and_parse() {
    refused(
        "packing-missing",
        "[sample]\npacking = \"nowhere.csv\"\n",
        &["sample.packing` = \"nowhere.csv\""],
    );
    let dir = scratch("refusals-packing-bad");
    write(&dir, "p.csv", "x,y,z,radius\n0,0,0,oops\n");
    write(&dir, "s.toml", "[sample]\npacking = \"p.csv\"\n");
    let o = unsatdem(&dir, &["check", "s.toml"]);
    expect_code(&o, 2);
    assert!(
        stderr(&o).contains("sample.packing") && stderr(&o).contains("line 2"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_packing_sphere_outside_its_box_is_refused_before_work() {
    let dir = scratch("refusals-outside");
    lattice_packing(&dir, "p.csv", Some((5, 20e-6)));
    write(
        &dir,
        "s.toml",
        "[sample]\npacking = \"p.csv\"\n[[stages]]\ntype = \"prepare\"\n",
    );
    let o = unsatdem(&dir, &["run", "s.toml", "--out", "out"]);
    expect_code(&o, 2);
    let m = stderr(&o);
    assert!(
        m.contains("sample.packing") && m.contains("not inside the box"),
        "{m}"
    );
    assert!(
        m.contains("sphere 5"),
        "the first sphere outside is named: {m}"
    );
    assert!(!dir.join("out").exists());
    // The same spheres inside the box start a triaxial stage directly (a packing is a prepared sample).
    lattice_packing(&dir, "q.csv", None);
    write(
        &dir,
        "t.toml",
        "[sample]\npacking = \"q.csv\"\n[[stages]]\ntype = \"triaxial\"\n",
    );
    expect_code(&unsatdem(&dir, &["check", "t.toml"]), 0);
}

#[test]
fn too_few_particles_are_refused_and_the_minimum_equilibrates() {
    for n in [0, 1, 19] {
        refused(
            &format!("n{n}"),
            &format!("[sample]\nn = {n}\n"),
            &[&format!("sample.n` = {n}"), "at least 20"],
        );
    }
    let dir = scratch("refusals-packing-few");
    write(
        &dir,
        "p.csv",
        "# box 0,0,0,1e-4,1e-4,1e-4\nx,y,z,radius\n5e-5,5e-5,5e-5,1e-5\n",
    );
    write(&dir, "s.toml", "[sample]\npacking = \"p.csv\"\n");
    let o = unsatdem(&dir, &["run", "s.toml", "--out", "out"]);
    expect_code(&o, 2);
    assert!(stderr(&o).contains("holds 1 spheres"), "{}", stderr(&o));
    assert!(!dir.join("out").exists());
    // The stated minimum (scenario::MIN_PARTICLES) reaches the prepare stage's equilibrium.
    let dir = scratch("refusals-n20");
    write(
        &dir,
        "s.toml",
        "[sample]\nn = 20\nseed = 3\n[[stages]]\ntype = \"prepare\"\npressure = \"10 kPa\"\n",
    );
    let o = unsatdem(&dir, &["--threads", "1", "run", "s.toml", "--out", "out"]);
    expect_code(&o, 0);
    let summary = std::fs::read_to_string(dir.join("out/summary.json")).unwrap();
    assert!(summary.contains("prepare"), "{summary}");
}

#[test]
fn a_first_stage_that_needs_a_prepared_sample_is_refused_on_a_cloud() {
    for kind in ["triaxial", "desaturation", "consolidate"] {
        let m = refused(
            &format!("first-{kind}"),
            &format!("[sample]\nn = 100\n[[stages]]\ntype = \"{kind}\"\n"),
            &[&format!("stages[0].type` = \"{kind}\""), "prepared sample"],
        );
        assert!(
            m.contains("sample.from"),
            "the message says what to do: {m}"
        );
    }
}

#[test]
fn options_that_override_each_other_are_refused_when_both_are_written() {
    let cases = [
        (
            "strain",
            "[[stages]]\ntype = \"prepare\"\n[[stages]]\ntype = \"triaxial\"\nstrain_per_step = 1e-7\nstrain_rate = \"1e-3/s\"\n",
            "stages[1].strain_per_step` = ",
        ),
        (
            "timestep",
            "[dem]\ntimestep = \"1e-9 s\"\ntimestep_factor = 0.1\n",
            "dem.timestep_factor` = 0.1: conflicts with dem.timestep",
        ),
        (
            "packing-n",
            "[sample]\npacking = \"p.csv\"\nn = 500\n",
            "sample.n` = 500: conflicts with sample.packing",
        ),
        (
            "void-ratio",
            "[[stages]]\ntype = \"prepare\"\ntarget_void_ratio = 0.8\nfriction_prep = 0.1\n",
            "stages[0].friction_prep` = 0.1: conflicts with stages[0].target_void_ratio",
        ),
    ];
    for (case, text, expected) in cases {
        let m = refused(&format!("conflict-{case}"), text, &[expected]);
        assert!(m.contains("give only one of them"), "{m}");
    }
    refused(
        "conflict-strain-names",
        cases[0].1,
        &["conflicts with stages[1].strain_rate = \"1e-3/s\""],
    );
    // Either key alone is fine, and so is a default left unwritten.
    let dir = scratch("refusals-conflict-ok");
    lattice_packing(&dir, "p.csv", None);
    write(
        &dir,
        "s.toml",
        "[sample]\npacking = \"p.csv\"\n[dem]\ntimestep_factor = 0.1\n",
    );
    expect_code(&unsatdem(&dir, &["check", "s.toml"]), 0);
}

#[test]
fn a_voxel_coarser_than_the_spheres_or_the_box_is_refused() {
    // The default PSD's smallest diameter is 11.7 µm: 5 µm gives 2.3 voxels across it.
    refused(
        "voxel-coarse",
        "[pm]\nvoxel = \"5 um\"\n",
        &[
            "pm.voxel` = ",
            "voxels across the smallest diameter",
            "at least 4",
        ],
    );
    let dir = scratch("refusals-voxel-box");
    lattice_packing(&dir, "p.csv", None);
    write(
        &dir,
        "s.toml",
        "[sample]\npacking = \"p.csv\"\n[pm]\nvoxel = \"1 m\"\n",
    );
    let o = unsatdem(&dir, &["check", "s.toml"]);
    expect_code(&o, 2);
    assert!(
        stderr(&o).contains("pm.voxel") && stderr(&o).contains("larger than the box"),
        "{}",
        stderr(&o)
    );
    write(&dir, "t.toml", "[pm]\nvoxel = \"2 um\"\n");
    expect_code(&unsatdem(&dir, &["check", "t.toml"]), 0);
    // `pm --voxel 1m` gave Sr = NaN with exit code 0.
    let o = unsatdem(
        &dir,
        &[
            "pm",
            "--packing",
            "p.csv",
            "--voxel",
            "1m",
            "--suctions",
            "10kPa",
            "--out",
            "swcc.csv",
        ],
    );
    expect_code(&o, 2);
    assert!(
        stderr(&o).contains("--voxel 1e0 m") && stderr(&o).contains("larger than the box"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("swcc.csv").exists() && !dir.join("swcc.json").exists());
}

/// Run SMALL into `dir/run` and kill it after its first checkpoint.
fn interrupted(case: &str) -> PathBuf {
    let dir = scratch(case);
    write(&dir, "s.toml", SMALL);
    let o = unsatdem(
        &dir,
        &["run", "s.toml", "--out", "run", "--abort-at-step", "3500"],
    );
    expect_code(&o, 137);
    dir.join("run")
}

/// Replace `from` by `to` in the run folder's scenario.toml.
fn edit(run: &Path, from: &str, to: &str) {
    let file = run.join("scenario.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains(from), "{from:?} not in {text}");
    std::fs::write(&file, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn resume_refuses_an_edited_scenario_unless_the_edit_is_accepted_and_safe() {
    let run = interrupted("refusals-resume-edit");
    let before = listing(&run);
    edit(&run, "pressure = 10000.0", "pressure = 20000.0");
    for extra in [&[][..], &["--accept-edit"][..]] {
        let mut args = vec!["resume", "run"];
        args.extend(extra);
        let o = unsatdem(run.parent().unwrap(), &args);
        expect_code(&o, 2);
        let m = stderr(&o);
        assert!(m.contains("`stages[0].pressure`: 10000.0 → 20000.0"), "{m}");
        assert_eq!(listing(&run), before, "a refused resume wrote files");
    }
    // An output setting is safe, but only with --accept-edit.
    edit(&run, "pressure = 20000.0", "pressure = 10000.0");
    edit(&run, "vtk = true", "vtk = false");
    let o = unsatdem(run.parent().unwrap(), &["resume", "run"]);
    expect_code(&o, 2);
    assert!(
        stderr(&o).contains("`output.vtk`: true → false") && stderr(&o).contains("--accept-edit"),
        "{}",
        stderr(&o)
    );
    let o = unsatdem(run.parent().unwrap(), &["resume", "run", "--accept-edit"]);
    expect_code(&o, 0);
    assert!(stderr(&o).contains("output.vtk"), "{}", stderr(&o));
    assert!(run.join("summary.json").exists());
}

#[test]
fn path_errors_exit_2() {
    let dir = scratch("refusals-paths");
    write(&dir, "s.toml", SMALL);
    write(&dir, "a-file", "not a folder");
    let o = unsatdem(&dir, &["run", "s.toml", "--out", "a-file"]);
    expect_code(&o, 2);
    assert!(
        stderr(&o).contains("--out") && stderr(&o).contains("a-file"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("a-file")).unwrap(),
        "not a folder"
    );
    // An unreadable scenario.
    let o = unsatdem(&dir, &["check", "missing.toml"]);
    expect_code(&o, 2);
    assert!(stderr(&o).contains("missing.toml"), "{}", stderr(&o));
    // A campaign whose base file is missing.
    write(
        &dir,
        "c.toml",
        "base = \"no-base.toml\"\n[matrix]\ndensity = [\"dense\"]\nsigma3 = [\"10 kPa\"]\nsuction = [\"0 kPa\"]\n",
    );
    let o = unsatdem(&dir, &["campaign", "c.toml", "--out", "camp"]);
    expect_code(&o, 2);
    assert!(stderr(&o).contains("no-base.toml"), "{}", stderr(&o));
    assert!(!dir.join("camp").exists());
    // A missing campaign file, and --collect on a folder that is no campaign.
    let o = unsatdem(&dir, &["campaign", "nothing.toml", "--out", "camp"]);
    expect_code(&o, 2);
    std::fs::create_dir_all(dir.join("plain")).unwrap();
    let o = unsatdem(&dir, &["campaign", "--collect", "plain"]);
    expect_code(&o, 2);
    assert!(
        stderr(&o).contains("not a campaign folder") && stderr(&o).contains("plan.json"),
        "{}",
        stderr(&o)
    );
    assert!(listing(&dir.join("plain")).is_empty());
}

#[test]
fn a_non_finite_particle_stops_the_run_naming_the_step_and_the_particle() {
    use unsatdem::lab::{Run, RunError, setup::initial_world};
    use unsatdem::scenario::Scenario;
    let s = Scenario::from_toml(SMALL, "small").unwrap();
    let world = initial_world(&s, Path::new(".")).unwrap();
    let mut run = Run::new(s, world);
    assert!(run.check_finite().is_ok());
    run.world.particles.vel[17].y = f64::NAN;
    run.world.particles.pos[42].x = f64::INFINITY;
    let e = run.check_finite().unwrap_err();
    assert!(
        matches!(
            e,
            RunError::NonFinite {
                step: 0,
                particle: 42,
                what: "position"
            }
        ),
        "{e}"
    );
    run.world.particles.pos[42].x = 0.0;
    let e = run.check_finite().unwrap_err();
    assert!(
        matches!(
            e,
            RunError::NonFinite {
                particle: 17,
                what: "velocity",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("particle 17"), "{e}");
    // A non-finite capillary force (held between updates) is found too.
    run.world.particles.vel[17].y = 0.0;
    run.world.particles.ext_force[3].z = f64::NAN;
    let e = run.check_finite().unwrap_err();
    assert!(
        matches!(
            e,
            RunError::NonFinite {
                particle: 3,
                what: "capillary force",
                ..
            }
        ),
        "{e}"
    );
    // In a run, the DEM step itself stops at the first non-finite particle, naming the step and the particle.
    run.world.particles.ext_force[3].z = 0.0;
    run.world.particles.vel[17].y = f64::NAN;
    let mut io = unsatdem::lab::NoFiles;
    let e = run.run_to_end(&mut io).unwrap_err().to_string();
    assert!(
        e.contains("step 0") && e.contains("particle 17") && e.contains("non-finite"),
        "{e}"
    );
}

#[test]
fn a_series_table_refuses_a_non_finite_cell_naming_row_and_column() {
    use unsatdem::lab::series::{SeriesRow, series_csv};
    use unsatdem::scenario::StageKind;
    let mut rows = vec![SeriesRow::empty(StageKind::Prepare); 3];
    rows[1].void_ratio = f64::NAN;
    let e = series_csv(&rows).unwrap_err().to_string();
    assert!(
        e.contains("data row 2") && e.contains("`void_ratio`"),
        "{e}"
    );
    rows[1].void_ratio = 0.7;
    rows[1].chi_cap = Some(f64::INFINITY);
    let e = series_csv(&rows).unwrap_err().to_string();
    assert!(e.contains("`chi_cap`") && e.contains("inf"), "{e}");
    rows[1].chi_cap = None;
    assert!(series_csv(&rows).is_ok());
}
