//! `unsatdem report DIR` on a hand-made run folder and a campaign folder: the page embeds every
//! figure it lists, writes each as PNG and SVG, and shows the scenario and the key tables.

mod analysis_support;

use base64::Engine;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use unsatdem::analysis::{AnalysisOptions, analyse};
use unsatdem::output::report::{BALANCE_BOUND, build_report, residual_flagged, write_report};
use unsatdem::output::snapshot_files::write_snapshot;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unsatdem-report-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const SERIES_HEADER: &str = "stage,step,time,sigma_x,sigma_y,sigma_z,volumetric_strain,void_ratio,porosity,z,z_w,z_m,ufr,kinetic_energy,suction,axial_strain,sigma_1,sigma_3,q,p_net,mean_contact_stress,chi,chi_cap,capillary_force_mean,inertial_number";

/// A triaxial series: q rises to a peak of `peak` (Pa) at 3 % and softens to 0.8·peak.
fn series_csv(sigma3: f64, peak: f64) -> String {
    let mut s = format!("{SERIES_HEADER}\n");
    for k in 0..5 {
        let _ = writeln!(
            s,
            "prepare,{},{},{sigma3},{sigma3},{sigma3},{},{},0.4,4.1,4.3,5.1,1e-3,1e-9,,,,,,{sigma3},{sigma3},,,,",
            k * 1000,
            k as f64 * 0.01,
            0.001 * k as f64,
            0.70 - 0.01 * k as f64
        );
    }
    for k in 0..=50 {
        let e = k as f64 * 0.002;
        let q = if e < 0.03 {
            peak * e / 0.03
        } else {
            peak * (1.0 - 0.2 * ((e - 0.03) / 0.07))
        };
        let _ = writeln!(
            s,
            "triaxial,{},{},{sigma3},{},{sigma3},{},{},0.4,4.0,4.2,5.0,1e-3,1e-9,40000,{e},{},{sigma3},{q},{},{},0.3,0.31,2e-6,3e-4",
            5000 + k * 100,
            0.05 + k as f64 * 0.001,
            sigma3 + q,
            0.5 * e - 5.0 * e * e,
            0.66 + 0.1 * e,
            sigma3 + q,
            sigma3 + q / 3.0,
            sigma3 + q / 3.0 + 12e3,
        );
    }
    s
}

fn desaturation_csv() -> String {
    let mut s = String::from(
        "suction,volumetric_strain,void_ratio,sr,sr_extrapolated,capillary_force_mean,n_fully_wetted,n_dry,n_bridges,n_hemisphere,n_toroidal,n_ruptured,n_hemisphere_fallback,mean_contact_stress,mean_capillary_stress,chi,chi_cap,z,z_w,z_m,wetted_area\n",
    );
    for (k, suction) in [0.0, 10e3, 20e3, 50e3, 100e3, 200e3]
        .into_iter()
        .enumerate()
    {
        let sr = (1.0 + (suction / 25e3_f64).powf(2.5)).powf(-0.6);
        let (chi, chi_cap) = if suction > 0.0 {
            (format!("{}", 0.9 * sr), format!("{}", 0.91 * sr))
        } else {
            (String::new(), String::new())
        };
        let _ = writeln!(
            s,
            "{suction},{},{},{sr},{},{},{},{},{},{},{},{},0,{},{},{chi},{chi_cap},4.1,4.3,5.1,{}",
            1e-4 * k as f64,
            0.66 - 0.001 * k as f64,
            if suction > 60e3 { "true" } else { "false" },
            if suction > 0.0 { 5e-6 } else { 0.0 },
            300 - 50 * k,
            10 * k,
            4000 - 300 * k,
            3500 - 300 * k,
            400,
            100,
            100e3 + suction * 0.3,
            -suction * 0.3,
            1e-6 * (6 - k) as f64,
        );
    }
    s
}

const SUMMARY: &str = r#"{"version": "0.1.0-test", "scenario": {"sample": {"particles": 27, "seed": 42}, "protocol": "triaxial_marker_value"},
 "final": {"peak_q": 51234.5, "void_ratio": 0.684, "label": "done"},
 "swcc_fit": {"alpha": 4e-5, "n": 2.5, "m": 0.6, "r2": 0.996, "air_entry": 12000.0, "residual_suction": 120000.0}}"#;

fn make_run(dir: &Path) {
    std::fs::write(dir.join("summary.json"), SUMMARY).unwrap();
    std::fs::write(dir.join("series.csv"), series_csv(10e3, 50e3)).unwrap();
    std::fs::write(dir.join("desaturation.csv"), desaturation_csv()).unwrap();
    let mut snap = analysis_support::wetted_lattice();
    for label in ["s0", "s1"] {
        let a = analyse(&snap, &AnalysisOptions::default());
        write_snapshot(dir, label, &snap, &a, false).unwrap();
        snap.step += 1000;
        snap.time *= 2.0;
    }
}

/// (href targets of the figure list, ids of <figure> elements with an embedded PNG).
fn figure_refs(html: &str) -> (Vec<String>, Vec<String>) {
    let list = html
        .split("<ol class=\"figure-list\">")
        .nth(1)
        .unwrap_or("");
    let list = list.split("</ol>").next().unwrap();
    let hrefs = list
        .split("href=\"#")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().to_string())
        .collect();
    let mut ids = Vec::new();
    for part in html.split("<figure id=\"").skip(1) {
        let id = part.split('"').next().unwrap().to_string();
        let body = part.split("</figure>").next().unwrap();
        let data = body
            .split("data:image/png;base64,")
            .nth(1)
            .expect("embedded PNG");
        let data = data.split('"').next().unwrap();
        let png = base64::engine::general_purpose::STANDARD
            .decode(data)
            .unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "figure {id}");
        ids.push(id);
    }
    (hrefs, ids)
}

#[test]
fn run_folder_report_embeds_every_listed_figure() {
    let dir = temp_dir("run");
    make_run(&dir);
    let path = write_report(&dir).unwrap();
    assert_eq!(path, dir.join("report.html"));
    let html = std::fs::read_to_string(&path).unwrap();
    let (hrefs, ids) = figure_refs(&html);
    assert!(!hrefs.is_empty());
    assert_eq!(hrefs, ids, "the list and the figures agree, in order");
    for id in &ids {
        let stem = id.strip_prefix("fig-").unwrap();
        assert!(
            dir.join(format!("plots/{stem}.png")).is_file(),
            "{stem}.png"
        );
        assert!(
            dir.join(format!("plots/{stem}.svg")).is_file(),
            "{stem}.svg"
        );
        assert!(html.contains(&format!("plots/{stem}.png")));
    }
    let n_plots = std::fs::read_dir(dir.join("plots")).unwrap().count();
    assert_eq!(
        n_plots,
        2 * ids.len(),
        "no figure written that the page does not show"
    );
    for want in [
        "triaxial-q",
        "triaxial-ev",
        "triaxial-e",
        "run-void-ratio",
        "desat-ev",
        "desat-sr",
        "swcc",
        "desat-chi",
        "desat-z",
        "snap-s0-fc-hist",
        "snap-s0-fcap-hist",
        "snap-s0-rose-normals",
        "snap-s1-rose-capillary",
    ] {
        assert!(
            ids.contains(&format!("fig-{want}")),
            "figure {want} missing: {ids:?}"
        );
    }
    // The resolved scenario, the final values and the SWCC fit appear as text.
    assert!(html.contains("triaxial_marker_value") && html.contains("&quot;seed&quot;: 42"));
    assert!(html.contains("<td>peak_q</td><td>51234.5</td>"));
    assert!(html.contains("<td>label</td><td>&quot;done&quot;</td>"));
    assert!(html.contains("0.1.0-test"));
    assert!(html.contains("Water-retention curve"));
    // Triaxial strength table: peak 50 kPa at 3 %.
    assert!(
        html.contains(
            "<td>triaxial: σ3 = 10 kPa, s = 40 kPa, e0 = 0.660</td><td>50</td><td>3</td>"
        ),
        "strength row, its stage named with σ3, s and e0"
    );
    // Nothing external: every image is a data URI.
    assert!(!html.contains("<img alt=\"") || !html.contains("src=\"plots/"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn campaign_folder_report_has_envelopes_and_curves() {
    let dir = temp_dir("campaign");
    let mut csv = String::from(
        "job,density,sigma3,suction,e0,peak_q,peak_axial_strain,residual_q,p_peak,p_residual,z_residual,chi_start,sr_start,chi_residual,sr_residual\n",
    );
    let mut k = 0;
    for (density, m) in [("dense", 1.4), ("loose", 1.1)] {
        for s3 in [10e3, 100e3] {
            for s in [0.0, 40e3] {
                let p = s3 + 10e3 + s * 0.3;
                let q = m * p;
                let job = format!("{density}-{}-{}", s3 / 1e3, s / 1e3);
                let _ = writeln!(
                    csv,
                    "{job},{density},{s3},{s},0.66,{q},0.03,{},{p},{},{},0.4,0.5,0.3,0.45",
                    0.8 * q,
                    0.9 * p,
                    4.0 + s / 1e5
                );
                if k % 2 == 0 {
                    let jd = dir.join("jobs").join(&job);
                    std::fs::create_dir_all(&jd).unwrap();
                    std::fs::write(jd.join("series.csv"), series_csv(s3, q)).unwrap();
                }
                k += 1;
            }
        }
    }
    std::fs::write(dir.join("campaign.csv"), csv).unwrap();
    let report = build_report(&dir).unwrap();
    let (hrefs, ids) = figure_refs(&report.html);
    assert_eq!(hrefs, ids);
    for want in [
        "envelope-peak",
        "envelope-residual",
        "campaign-z",
        "campaign-chi",
        "campaign-q-0",
        "campaign-ev-1",
    ] {
        assert!(
            ids.contains(&format!("fig-{want}")),
            "{want} missing: {ids:?}"
        );
    }
    // Collinear synthetic points: the envelope table shows M = 1.4 exactly with R² = 1.
    assert!(
        report
            .html
            .contains("<td>dense</td><td>peak</td><td>4</td><td>1.4</td><td>1</td>")
    );
    assert!(report.html.contains("No scenario recorded"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn cli_report_writes_the_page_and_refuses_bad_input() {
    let exe = env!("CARGO_BIN_EXE_unsatdem");
    let dir = temp_dir("cli");
    std::fs::write(dir.join("summary.json"), SUMMARY).unwrap();
    std::fs::write(dir.join("series.csv"), series_csv(10e3, 30e3)).unwrap();
    let out = Command::new(exe).arg("report").arg(&dir).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("report.html"));
    assert!(dir.join("report.html").is_file());

    let missing = dir.join("no-such-folder");
    let out = Command::new(exe)
        .arg("report")
        .arg(&missing)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a folder"));

    // A folder that is neither a run nor a campaign is refused, saying what was looked for, and nothing
    // is written into it.
    let foreign = dir.join("holiday-photos");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "not a run").unwrap();
    let out = Command::new(exe)
        .arg("report")
        .arg(&foreign)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("not a run or campaign folder")
            && err.contains("summary.json")
            && err.contains("campaign.csv"),
        "{err}"
    );
    let left: Vec<_> = std::fs::read_dir(&foreign).unwrap().flatten().collect();
    assert_eq!(left.len(), 1, "report wrote into a foreign folder");
    // One analysed snapshot is enough to be a run folder.
    std::fs::create_dir_all(foreign.join("snapshots/s")).unwrap();
    std::fs::write(foreign.join("snapshots/s/notes.txt"), "").unwrap();
    assert!(matches!(
        unsatdem::output::report::build_report(&foreign),
        Err(unsatdem::output::report::ReportError::NotARun(_))
    ));
    std::fs::remove_dir_all(&foreign).unwrap();

    let mut bad = series_csv(10e3, 30e3);
    bad = bad.replacen(",0.7,0.4,", ",seven,0.4,", 1);
    std::fs::write(dir.join("series.csv"), bad).unwrap();
    let out = Command::new(exe).arg("report").arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("series.csv") && err.contains("void_ratio") && err.contains("seven"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Sets `stress.balance_relative` of snapshot `label`'s analysis.json to `r`.
fn set_residual(dir: &Path, label: &str, r: f64) {
    let path = dir.join("snapshots").join(label).join("analysis.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    v["stress"]["balance_relative"] = serde_json::json!(r);
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
}

#[test]
fn snapshots_above_the_balance_bound_are_flagged() {
    assert_eq!(BALANCE_BOUND, 0.02, "docs/analysis.md's bound");
    assert!(!residual_flagged(Some(0.0195)) && !residual_flagged(Some(0.02)));
    assert!(residual_flagged(Some(0.047)) && residual_flagged(Some(f64::NAN)));
    assert!(
        !residual_flagged(None),
        "no residual (no wall stress): nothing to flag"
    );
    let dir = temp_dir("residual");
    make_run(&dir);
    set_residual(&dir, "s0", 0.0123);
    set_residual(&dir, "s1", 0.0487);
    let html = build_report(&dir).unwrap().html;
    assert!(
        html.contains(
            "<p class=\"warn\">⚠ Snapshot <code>s1</code>: stress balance residual 4.87 %"
        ),
        "warning naming the snapshot and its residual"
    );
    assert!(
        !html.contains("<code>s0</code>: stress balance"),
        "s0 within the bound"
    );
    assert!(html.contains("<td>4.87 ⚠</td>") && html.contains("<td>1.23</td>"));
    assert!(html.contains("balance residual (%)"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn report_tables_in_kpa_and_a_refused_fit_says_why() {
    let dir = temp_dir("kpa");
    let summary = r#"{"version": "0.1.0-test",
 "final": {"sigma_x": 10197.0, "sigma_y": 56796.2, "sigma_z": 10238.0, "step": 471901, "void_ratio": 0.76},
 "swcc_fit": null, "swcc_fit_error": "3 resolved points with s > 0, at least 5 needed for a fit"}"#;
    std::fs::write(dir.join("summary.json"), summary).unwrap();
    std::fs::write(dir.join("desaturation.csv"), desaturation_csv()).unwrap();
    let report = build_report(&dir).unwrap();
    let html = &report.html;
    assert!(
        html.contains("<td>σy, net wall stress (kPa)</td><td>56.7962</td>"),
        "kPa"
    );
    assert!(html.contains("<td>step</td><td>471901</td>"));
    assert!(!html.contains("(SI units)"));
    assert!(
        html.contains("No van Genuchten fit: 3 resolved points with s &gt; 0, at least 5 needed")
    );
    // The SWCC figure draws no curve and says so under the plot; its caption says why.
    let swcc = report.figures.iter().find(|f| f.id == "swcc").unwrap();
    assert!(
        swcc.caption
            .contains("no van Genuchten fit (3 resolved points"),
        "{}",
        swcc.caption
    );
    let unsatdem::output::plots::Chart::Xy(c) = &swcc.chart else {
        panic!("x–y chart")
    };
    assert!(
        c.series
            .iter()
            .all(|s| !s.label.starts_with("van Genuchten"))
    );
    assert!(
        c.notes.iter().any(|n| n.contains("No van Genuchten fit")),
        "{:?}",
        c.notes
    );
    // Extrapolated points (100 and 200 kPa) are hollow in the SWCC and the Sr–s figure, and χ at them is
    // drawn apart.
    let hollow = |id: &str| {
        let f = report.figures.iter().find(|f| f.id == id).unwrap();
        let unsatdem::output::plots::Chart::Xy(c) = &f.chart else {
            panic!("x–y chart")
        };
        c.series
            .iter()
            .filter(|s| s.style == unsatdem::output::plots::Style::Hollow)
            .map(|s| (s.label.clone(), s.points.len()))
            .collect::<Vec<_>>()
    };
    assert!(
        hollow("swcc")
            .iter()
            .any(|(l, n)| l.contains("extrapolated") && *n == 2)
    );
    assert!(
        hollow("desat-sr")
            .iter()
            .any(|(l, n)| l.contains("extrapolated") && *n == 2)
    );
    assert!(
        hollow("desat-chi")
            .iter()
            .any(|(l, n)| l.contains("extrapolated") && *n == 2)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
