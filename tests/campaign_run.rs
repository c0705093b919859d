//! A tiny campaign end to end (issue 8, model.md §5.6): its summary has one row per test with the values of the
//! job folders; a rerun does nothing; a campaign killed mid-job completes on rerun with results bitwise
//! equal to an uninterrupted one; jobs whose scenario changed are refused without --force.

mod campaign_support;

use campaign_support::*;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use unsatdem::analysis::fit_envelope;
use unsatdem::campaign::TestRow;
use unsatdem::table::columns;

/// The uninterrupted tiny campaign, run once for all tests of this file.
fn baseline() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let out = tmp("baseline").join("out");
        ok(campaign(TINY, &out, &[]));
        out
    })
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn num(s: &str) -> Option<f64> {
    (!s.is_empty()).then(|| s.parse().unwrap())
}

#[test]
fn summary_has_one_row_per_test_with_the_job_values() {
    let dir = baseline();
    let (header, rows) = read_csv(&dir.join("campaign.csv"));
    assert_eq!(header, columns::<TestRow>());
    assert_eq!(rows.len(), 2, "one row per triaxial test");
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (row, (job, suction)) in rows.iter().zip([(TINY_JOBS[2], 0.0), (TINY_JOBS[3], 40e3)]) {
        assert_eq!(row[col("job")], job);
        assert_eq!(row[col("density")], "dense");
        assert_eq!(num(&row[col("sigma3")]), Some(20e3));
        assert_eq!(num(&row[col("suction")]), Some(suction));
        assert_eq!(row[col("status")], "finished");
        // Every value is the job's own summary (model.md §6 quantities of its triaxial stage).
        let summary = json(&dir.join("jobs").join(job).join("summary.json"));
        let stage = &summary["stages"][0];
        assert_eq!(stage["kind"], "triaxial");
        for (c, f) in [
            ("e0", "void_ratio_start_of_shear"),
            ("peak_q", "peak_q"),
            ("peak_axial_strain", "peak_axial_strain"),
            ("residual_q", "residual_q"),
            ("p_peak", "p_peak"),
            ("p_residual", "p_residual"),
            ("z_residual", "z_residual"),
            ("chi_start", "chi_start"),
            ("sr_start", "sr_start"),
            ("chi_residual", "chi_residual"),
            ("sr_residual", "sr_residual"),
        ] {
            assert_eq!(num(&row[col(c)]), stage[f].as_f64(), "{job}: {c}");
        }
        let strain = num(&row[col("peak_axial_strain")]).unwrap();
        assert!((0.0..=0.03 + 1e-9).contains(&strain));
    }
    // s = 0 is saturated (Sr = 1, no χ); at 40 kPa χ and Sr exist and suction strengthens the sample.
    assert_eq!(num(&rows[0][col("sr_start")]), Some(1.0));
    assert_eq!(num(&rows[0][col("chi_start")]), None);
    let chi = num(&rows[1][col("chi_start")]).unwrap();
    let sr = num(&rows[1][col("sr_start")]).unwrap();
    assert!(
        chi.is_finite() && (0.0..1.0).contains(&sr),
        "χ = {chi}, Sr = {sr}"
    );
    let peak = |r: &Vec<String>| num(&r[col("peak_q")]).unwrap();
    assert!(peak(&rows[1]) > peak(&rows[0]));

    // campaign.json: the model.md §6 envelope fits of those rows, Z against suction per σ3, χ against Sr.
    let doc = json(&dir.join("campaign.json"));
    assert_eq!(doc["jobs_finished"], 4);
    let env = doc["envelopes"].as_array().unwrap();
    assert_eq!(env.len(), 2);
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (num(&r[col("p_peak")]).unwrap(), peak(r)))
        .collect();
    let fit = fit_envelope(&points);
    assert_eq!(env[0]["state"], "peak");
    assert_eq!(env[0]["fit"], serde_json::to_value(fit).unwrap());
    let z = &doc["z_against_suction"][0];
    assert_eq!(z["sigma3"].as_f64(), Some(20e3));
    assert_eq!(z["points_suction_z"].as_array().unwrap().len(), 2);
    assert_eq!(doc["chi_against_sr"].as_array().unwrap().len(), 2);
    // Every job folder carries its identity.
    for job in TINY_JOBS {
        let rec = json(&dir.join("jobs").join(job).join("job.json"));
        assert_eq!(rec["status"], "finished");
        assert_eq!(rec["identity"].as_str().unwrap().len(), 32);
    }
    let report = std::fs::read_to_string(dir.join("report.html")).unwrap();
    for id in [
        "fig-envelope-peak",
        "fig-envelope-residual",
        "fig-campaign-z",
        "fig-campaign-chi",
    ] {
        assert!(report.contains(id), "report lacks {id}");
    }
}

#[test]
fn a_rerun_does_nothing() {
    let dir = baseline();
    let before = (tree(dir), mtimes(dir));
    let o = ok(campaign(TINY, dir, &[]));
    assert!(stderr(&o).contains("nothing to run"), "{}", stderr(&o));
    assert!(before == (tree(dir), mtimes(dir)), "a rerun changed files");
}

#[test]
fn a_killed_campaign_completes_on_rerun_with_identical_results() {
    let out = tmp("killed").join("out");
    let killed = campaign(
        TINY,
        &out,
        &["--abort-job", TINY_JOBS[3], "--abort-at-step", "5000"],
    );
    assert!(!killed.status.success());
    let job = out.join("jobs").join(TINY_JOBS[3]);
    // Killed mid-job: a checkpoint, an unfinished record, no summary of the campaign yet.
    assert_eq!(json(&job.join("job.json"))["status"], "running");
    assert!(job.join("checkpoint.bin").is_file());
    assert!(!job.join("summary.json").is_file());
    assert!(!out.join("campaign.csv").exists());

    let o = ok(campaign(TINY, &out, &[]));
    assert!(stderr(&o).contains("resumed"), "{}", stderr(&o));
    assert_same_results(baseline(), &out, &TINY_JOBS);
    assert_eq!(
        std::fs::read(baseline().join("campaign.csv")).unwrap(),
        std::fs::read(out.join("campaign.csv")).unwrap()
    );
    assert_eq!(json(&job.join("job.json"))["sittings"], 2);
}

#[test]
fn changed_jobs_are_refused_without_force_and_rerun_with_it() {
    let root = tmp("changed");
    let out = root.join("out");
    copy_dir(baseline(), &out);
    let file = root.join("tiny-changed.toml");
    let text = std::fs::read_to_string(TINY).unwrap();
    assert!(text.contains("target_axial_strain = 0.03"));
    std::fs::write(
        &file,
        text.replace("target_axial_strain = 0.03", "target_axial_strain = 0.02")
            .replace("snapshots = [0.0, 0.03]", "snapshots = [0.0, 0.02]"),
    )
    .unwrap();
    let file = file.to_str().unwrap();
    let before = tree(&out);
    let refused = campaign(file, &out, &[]);
    assert_eq!(refused.status.code(), Some(2), "{}", stderr(&refused));
    let msg = stderr(&refused);
    assert!(msg.contains(TINY_JOBS[2]) && msg.contains(TINY_JOBS[3]) && msg.contains("--force"));
    assert!(
        !msg.contains(TINY_JOBS[0]),
        "unchanged jobs are not named: {msg}"
    );
    assert!(before == tree(&out), "a refused campaign wrote files");

    let shared = mtimes(&out.join("jobs").join(TINY_JOBS[0]));
    ok(campaign(file, &out, &["--force"]));
    assert_eq!(
        shared,
        mtimes(&out.join("jobs").join(TINY_JOBS[0])),
        "the preparation ran again"
    );
    for job in &TINY_JOBS[2..] {
        let s = json(&out.join("jobs").join(job).join("summary.json"));
        let end = s["stages"][0]["peak_axial_strain"].as_f64().unwrap();
        assert!(end <= 0.02 + 1e-9, "{job} sheared to the old target");
        assert_eq!(s["scenario"]["stages"][0]["target_axial_strain"], 0.02);
    }
    let (header, rows) = read_csv(&out.join("campaign.csv"));
    let status = header.iter().position(|h| h == "status").unwrap();
    assert!(rows.iter().all(|r| r[status] == "finished"));
}
