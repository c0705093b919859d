//! Figures and tables of a campaign folder: campaign.csv (one row per test) and, where the job folders
//! are found, the stress–strain curves of every test side by side; with a replicate axis, the cells'
//! means and intervals (`replicates`).

mod replicates;

use super::data::Table;
use super::html::{opt, table};
use super::{ReportError, ReportFigure};
use crate::analysis::{EnvelopeFit, fit_envelope};
use crate::output::plots::figures::{self, Curve, EnvelopeGroup};
use std::path::{Path, PathBuf};

fn group_by(keys: &[String]) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for (k, s) in keys.iter().enumerate() {
        match out.iter_mut().find(|(n, _)| n == s) {
            Some((_, rows)) => rows.push(k),
            None => out.push((s.clone(), vec![k])),
        }
    }
    out
}

fn density_label(d: &str) -> String {
    if d.is_empty() {
        "sample".into()
    } else {
        d.into()
    }
}

fn fit_cells(f: &EnvelopeFit) -> Vec<String> {
    let o = f.through_origin;
    let c = f.with_intercept;
    vec![
        f.n.to_string(),
        opt(o.map(|l| l.m)),
        opt(o.and_then(|l| l.r2)),
        opt(o.and_then(|l| l.phi_deg)),
        opt(c.map(|l| l.m)),
        opt(c.map(|l| l.c * 1e-3)),
        opt(c.and_then(|l| l.r2)),
        opt(c.and_then(|l| l.phi_deg)),
    ]
}

/// The folder of a job: DIR/<job> or DIR/jobs/<job>, whichever holds a series.csv.
fn job_folder(dir: &Path, job: &str) -> Option<PathBuf> {
    if job.is_empty() || job.contains("..") {
        return None;
    }
    [dir.join(job), dir.join("jobs").join(job)]
        .into_iter()
        .find(|p| p.join("series.csv").is_file())
}

/// campaign.csv (and the jobs' folders under `dir`): strength envelopes, state figures, the curves of the
/// jobs, their desaturation tests, and the table of tests.
pub fn campaign_figures(dir: &Path, t: &Table) -> Result<(Vec<ReportFigure>, String), ReportError> {
    // Tests of the extra matrix axes of a campaign (column `variant`) are grouped apart.
    let dens: Vec<String> = t
        .text("density")
        .into_iter()
        .zip(t.text("variant"))
        .map(|(d, v)| {
            if v.is_empty() {
                d
            } else {
                format!("{d} ({v})")
            }
        })
        .collect();
    let groups = group_by(&dens);
    let (mut figs, mut html) = envelopes(t, &groups)?;
    if let Some((f, h)) = replicates::section(dir, t)? {
        figs.extend(f);
        html.push_str(&h);
    }
    figs.extend(state_figures(t, &dens)?);
    figs.extend(curves_of_jobs(dir, t, &groups)?);
    let (desat_figs, desat_html) = desaturation_jobs(dir)?;
    figs.extend(desat_figs);
    html.push_str(&tests_table(t, &dens)?);
    html.push_str(&desat_html);
    Ok((figs, html))
}

/// Strength envelopes at the peak and residual states per group of tests: figures and a table of the fits.
fn envelopes(
    t: &Table,
    groups: &[(String, Vec<usize>)],
) -> Result<(Vec<ReportFigure>, String), ReportError> {
    let mut figs = Vec::new();
    let mut html = String::new();
    let mut fit_rows = Vec::new();
    for (state, p, q) in [
        ("peak", "p_peak", "peak_q"),
        ("residual", "p_residual", "residual_q"),
    ] {
        let mut env = Vec::new();
        for (d, rows) in groups {
            let pts = t.pairs(p, q, |k| rows.contains(&k))?;
            if pts.is_empty() {
                continue;
            }
            let fit = fit_envelope(&pts);
            let mut r = vec![density_label(d), state.to_string()];
            r.extend(fit_cells(&fit));
            fit_rows.push(r);
            env.push(EnvelopeGroup {
                label: density_label(d),
                points: pts,
                fit,
            });
        }
        if !env.is_empty() {
            figs.push(ReportFigure {
                id: format!("envelope-{state}"),
                caption: format!("Strength envelope at {state} state per sample density: q against the mean contact stress p^c, lines q = M·p (solid) and q = M·p + c (dashed)."),
                chart: figures::strength_envelope(&format!("Strength envelope ({state})"), &env),
            });
        }
    }
    if !fit_rows.is_empty() {
        html.push_str("<h3>Strength envelopes</h3>\n");
        html.push_str(&table(
            &[
                "density",
                "state",
                "tests",
                "M (q = M·p)",
                "R²",
                "φ′ (°)",
                "M (q = M·p + c)",
                "c (kPa)",
                "R²",
                "φ′ (°)",
            ],
            &fit_rows,
        ));
    }
    Ok((figs, html))
}

/// The residual coordination number against suction and χ against Sr over the campaign's tests; `dens`
/// is each test's density group.
fn state_figures(t: &Table, dens: &[String]) -> Result<Vec<ReportFigure>, ReportError> {
    let mut figs = Vec::new();
    let s3 = t.num("sigma3")?;
    let keys: Vec<String> = (0..t.rows.len())
        .map(|k| {
            format!(
                "{}, σ3 = {} kPa",
                density_label(&dens[k]),
                opt(s3[k].map(|v| v * 1e-3))
            )
        })
        .collect();
    let mut z = Vec::new();
    for (key, rows) in group_by(&keys) {
        let mut pts = t.pairs("suction", "z_residual", |k| rows.contains(&k))?;
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !pts.is_empty() {
            z.push(Curve::new(key, pts));
        }
    }
    if !z.is_empty() {
        figs.push(ReportFigure {
            id: "campaign-z".into(),
            caption:
                "Coordination number Z at the residual state against suction, per density and σ3."
                    .into(),
            chart: figures::coordination_suction(&z),
        });
    }
    let mut chi = Vec::new();
    for (x, y, label) in [
        ("sr_start", "chi_start", "start of shear"),
        ("sr_residual", "chi_residual", "residual state"),
    ] {
        let pts = t.pairs(x, y, |_| true)?;
        if !pts.is_empty() {
            chi.push(Curve::new(label, pts));
        }
    }
    if !chi.is_empty() {
        figs.push(ReportFigure {
            id: "campaign-chi".into(),
            caption:
                "Effective stress parameter χ against Sr for every test, with the line χ = Sr."
                    .into(),
            chart: figures::chi_sr(&chi),
        });
    }
    Ok(figs)
}

/// The table of tests, one row per campaign.csv row; `dens` is each test's density group.
fn tests_table(t: &Table, dens: &[String]) -> Result<String, ReportError> {
    let mut html = String::new();
    let data: Vec<_> = TEST_TABLE
        .iter()
        .map(|(column, _, _)| t.num(column))
        .collect::<Result<Vec<_>, _>>()?;
    let jobs = t.text("job");
    let rows: Vec<Vec<String>> = (0..t.rows.len())
        .map(|k| {
            let mut r = vec![jobs[k].clone(), dens[k].clone()];
            r.extend(
                TEST_TABLE
                    .iter()
                    .zip(&data)
                    .map(|((_, _, scale), values)| opt(values[k].map(|v| v * scale))),
            );
            r
        })
        .collect();
    let mut headings = vec!["job", "density"];
    headings.extend(TEST_TABLE.iter().map(|(_, heading, _)| *heading));
    html.push_str("<h3>Tests</h3>\n");
    html.push_str(&table(&headings, &rows));
    Ok(html)
}

/// The report's table of tests: a campaign.csv column by name, its heading, and the factor from the
/// column's SI unit to the heading's.
const TEST_TABLE: [(&str, &str, f64); 13] = [
    ("sigma3", "σ3 (kPa)", 1e-3),
    ("suction", "s (kPa)", 1e-3),
    ("e0", "e0", 1.0),
    ("peak_q", "peak q (kPa)", 1e-3),
    ("peak_axial_strain", "at εa (%)", 100.0),
    ("residual_q", "residual q (kPa)", 1e-3),
    ("p_peak", "p^c peak (kPa)", 1e-3),
    ("p_residual", "p^c residual (kPa)", 1e-3),
    ("z_residual", "Z residual", 1.0),
    ("chi_start", "χ start", 1.0),
    ("sr_start", "Sr start", 1.0),
    ("chi_residual", "χ residual", 1.0),
    ("sr_residual", "Sr residual", 1.0),
];

/// The desaturation tests of a campaign: every DIR/jobs/<job>/desaturation.csv, figures named after the job.
fn desaturation_jobs(dir: &Path) -> Result<(Vec<ReportFigure>, String), ReportError> {
    let Ok(entries) = std::fs::read_dir(dir.join("jobs")) else {
        return Ok((Vec::new(), String::new()));
    };
    let mut folders: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("desaturation.csv").is_file())
        .collect();
    folders.sort();
    let (mut figs, mut html) = (Vec::new(), String::new());
    for folder in folders {
        let job = folder
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let Some(t) = Table::read(&folder.join("desaturation.csv"))? else {
            continue;
        };
        let fit = super::read_summary(&folder)?.and_then(|s| s.swcc_fit);
        let (f, h) = super::run::desaturation_figures(&t, fit.as_ref(), None)?;
        figs.extend(f.into_iter().map(|mut x| {
            x.id = format!("{job}-{}", x.id);
            x.caption = format!("{job}: {}", x.caption);
            x
        }));
        html.push_str(&format!(
            "<h3>Desaturation test <code>{}</code></h3>\n{h}",
            super::html::escape(&job)
        ));
    }
    Ok((figs, html))
}

/// q–εa and εv–εa of every job whose folder holds a series.csv, one figure pair per density.
fn curves_of_jobs(
    dir: &Path,
    t: &Table,
    groups: &[(String, Vec<usize>)],
) -> Result<Vec<ReportFigure>, ReportError> {
    let jobs = t.text("job");
    let (s3, suction) = (t.num("sigma3")?, t.num("suction")?);
    let mut figs = Vec::new();
    for (gi, (d, rows)) in groups.iter().enumerate() {
        let (mut q, mut ev) = (Vec::new(), Vec::new());
        for &k in rows {
            let Some(folder) = job_folder(dir, &jobs[k]) else {
                continue;
            };
            let Some(series) = Table::read(&folder.join("series.csv"))? else {
                continue;
            };
            let label = format!(
                "σ3 = {} kPa, s = {} kPa",
                opt(s3[k].map(|v| v * 1e-3)),
                opt(suction[k].map(|v| v * 1e-3))
            );
            let axial = series.num("axial_strain")?;
            let tri = |r: usize| axial[r].is_some();
            q.push(Curve::new(
                label.clone(),
                series.pairs("axial_strain", "q", tri)?,
            ));
            ev.push(Curve::new(
                label,
                series.pairs("axial_strain", "volumetric_strain", tri)?,
            ));
        }
        if q.iter().all(|c| c.points.is_empty()) {
            continue;
        }
        let dl = density_label(d);
        figs.push(ReportFigure {
            id: format!("campaign-q-{gi}"),
            caption: format!(
                "Deviator stress against axial strain, all tests of the {dl} samples."
            ),
            chart: figures::deviator_stress(&q),
        });
        figs.push(ReportFigure {
            id: format!("campaign-ev-{gi}"),
            caption: format!(
                "Volumetric strain against axial strain, all tests of the {dl} samples."
            ),
            chart: figures::volumetric_strain_axial(&ev),
        });
    }
    Ok(figs)
}
