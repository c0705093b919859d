//! Figures and tables of one run folder: series.csv, desaturation.csv, snapshots/*/analysis.json.

use super::data::{SnapshotAnalysis, Table};
use super::html::{num, opt, table};
use super::{ReportError, ReportFigure};
use crate::analysis::{SwccSummary, peak_and_residual};
use crate::output::plots::figures::{self, Curve};
use crate::output::plots::{Chart, Series, Style, XyChart};
use crate::scenario::StageKind;

/// Rows of `t` grouped by `stage` in order of first appearance, restricted to `keep`.
fn stages(t: &Table, keep: impl Fn(usize) -> bool) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for (k, s) in t
        .text("stage")
        .into_iter()
        .enumerate()
        .filter(|(k, _)| keep(*k))
    {
        match out.iter_mut().find(|(n, _)| *n == s) {
            Some((_, rows)) => rows.push(k),
            None => out.push((s, vec![k])),
        }
    }
    out
}

fn curves(
    t: &Table,
    groups: &[(String, Vec<usize>)],
    x: &str,
    y: &str,
) -> Result<Vec<Curve>, ReportError> {
    groups
        .iter()
        .map(|(name, rows)| {
            let pts = t.pairs(x, y, |k| rows.contains(&k))?;
            Ok(Curve::new(if name.is_empty() { "run" } else { name }, pts))
        })
        .filter(|c: &Result<Curve, _>| c.as_ref().map_or(true, |c| !c.points.is_empty()))
        .collect()
}

fn fig(id: &str, caption: &str, chart: Chart) -> ReportFigure {
    ReportFigure {
        id: id.into(),
        caption: caption.into(),
        chart,
    }
}

/// series.csv: triaxial curves against axial strain, and the whole run against step.
pub fn series_figures(t: &Table) -> Result<(Vec<ReportFigure>, String), ReportError> {
    let axial = t.num("axial_strain")?;
    let tri = stages(t, |k| axial[k].is_some());
    let mut figs = Vec::new();
    let mut html = String::new();
    if !tri.is_empty() {
        let q = curves(t, &tri, "axial_strain", "q")?;
        if !q.is_empty() {
            figs.push(fig(
                "triaxial-q",
                "Deviator stress q = σ1 − σ3 (pair-mean wall stresses) against axial strain.",
                figures::deviator_stress(&q),
            ));
        }
        let ev = curves(t, &tri, "axial_strain", "volumetric_strain")?;
        if !ev.is_empty() {
            figs.push(fig(
                "triaxial-ev",
                "Volumetric strain against axial strain (compression positive).",
                figures::volumetric_strain_axial(&ev),
            ));
        }
        let e = curves(t, &tri, "axial_strain", "void_ratio")?;
        if !e.is_empty() {
            figs.push(fig(
                "triaxial-e",
                "Void ratio against axial strain.",
                figures::void_ratio_axial(&e),
            ));
        }
        html.push_str(&strength_table(t, &tri, &axial)?);
    }
    let all = stages(t, |_| true);
    let e_step = curves(t, &all, "step", "void_ratio")?;
    if !e_step.is_empty() {
        figs.push(fig(
            "run-void-ratio",
            "Void ratio over the whole run, per stage.",
            xy_step("Void ratio over the run", "void ratio e (–)", &e_step, 1.0),
        ));
    }
    let mut walls = Vec::new();
    for (col, name) in [("sigma_x", "σx"), ("sigma_y", "σy"), ("sigma_z", "σz")] {
        let pts = t.pairs("step", col, |_| true)?;
        if !pts.is_empty() {
            walls.push(Curve::new(name, pts));
        }
    }
    if !walls.is_empty() {
        figs.push(fig(
            "run-wall-stress",
            "Pair-mean net wall stresses over the whole run.",
            xy_step("Wall stresses", "net wall stress (kPa)", &walls, 1e-3),
        ));
    }
    Ok((figs, html))
}

/// The peak and residual of each triaxial stage `tri` as an HTML table under a heading; empty without one.
fn strength_table(
    t: &Table,
    tri: &[(String, Vec<usize>)],
    axial: &[Option<f64>],
) -> Result<String, ReportError> {
    let (q_col, p_col) = (t.num("q")?, t.num("mean_contact_stress")?);
    let mut rows = Vec::new();
    for (name, idx) in tri {
        let pts: Vec<_> = idx
            .iter()
            .filter_map(|&k| Some((axial[k]?, q_col[k]?, p_col[k]?)))
            .collect();
        if let Some(sp) = peak_and_residual(&pts) {
            rows.push(vec![
                name.clone(),
                num(sp.peak_q * 1e-3),
                num(sp.peak_axial_strain * 100.0),
                num(sp.p_peak * 1e-3),
                num(sp.residual_q * 1e-3),
                num(sp.p_residual * 1e-3),
            ]);
        }
    }
    let mut html = String::new();
    if !rows.is_empty() {
        html.push_str("<h3>Triaxial strength</h3>\n");
        html.push_str(&table(
            &[
                "stage",
                "peak q (kPa)",
                "at εa (%)",
                "p^c at peak (kPa)",
                "residual q (kPa)",
                "residual p^c (kPa)",
            ],
            &rows,
        ));
    }
    Ok(html)
}

fn xy_step(title: &str, y_label: &str, curves: &[Curve], y_scale: f64) -> Chart {
    Chart::Xy(XyChart {
        title: title.into(),
        x_label: "step".into(),
        y_label: y_label.into(),
        series: curves
            .iter()
            .map(|c| {
                let pts = c.points.iter().map(|&(x, y)| (x, y * y_scale)).collect();
                Series::new(c.label.clone(), pts, Style::Line)
            })
            .collect(),
        log_x: false,
        x_range: None,
        y_range: None,
    })
}

/// desaturation.csv (and the SWCC fit of summary.json).
pub fn desaturation_figures(
    t: &Table,
    fit: Option<&SwccSummary>,
) -> Result<(Vec<ReportFigure>, String), ReportError> {
    let mut figs = Vec::new();
    let one = |y: &str, label: &str| suction_curve(t, y, label);
    let ev = one("volumetric_strain", StageKind::Desaturation.as_str())?;
    if !ev.is_empty() {
        figs.push(fig(
            "desat-ev",
            "Volumetric strain against suction at constant net stress.",
            figures::volumetric_strain_suction(&ev),
        ));
    }
    let e = one("void_ratio", StageKind::Desaturation.as_str())?;
    if !e.is_empty() {
        figs.push(fig(
            "desat-e",
            "Void ratio against suction.",
            figures::void_ratio_suction(&e),
        ));
    }
    let flag = t.num("sr_extrapolated")?;
    let extrapolated = |k: usize| flag[k].is_some_and(|f| f != 0.0);
    let resolved = t.pairs("suction", "sr", |k| !extrapolated(k))?;
    let beyond = t.pairs("suction", "sr", extrapolated)?;
    if !resolved.is_empty() || !beyond.is_empty() {
        let sr_all: Vec<_> = resolved.iter().chain(&beyond).copied().collect();
        figs.push(fig(
            "desat-sr",
            "Degree of saturation (pore-morphology method) against suction.",
            figures::sr_suction(&[Curve::new("Sr", sr_all)]),
        ));
        figs.push(fig("swcc", "Soil-water characteristic curve: pore-morphology points and the van Genuchten fit (points beyond the voxel resolution come from the fit).", figures::swcc(&resolved, &beyond, fit)));
    }
    let mut chi = Vec::new();
    for (col, label) in [
        ("chi", "χ = (p^c − p_net)/s"),
        ("chi_cap", "χ_cap = −p^cap/s"),
    ] {
        let pts = t.pairs("sr", col, |_| true)?;
        if !pts.is_empty() {
            chi.push(Curve::new(label, pts));
        }
    }
    if !chi.is_empty() {
        figs.push(fig(
            "desat-chi",
            "Effective stress parameter against degree of saturation, with the line χ = Sr.",
            figures::chi_sr(&chi),
        ));
    }
    figs.extend(grain_scale_figures(t)?);
    Ok((figs, desaturation_table(t)?))
}

/// Column `y` of desaturation.csv against suction as one curve `label`; none when the column is empty.
fn suction_curve(t: &Table, y: &str, label: &str) -> Result<Vec<Curve>, ReportError> {
    let pts = t.pairs("suction", y, |_| true)?;
    Ok(if pts.is_empty() {
        vec![]
    } else {
        vec![Curve::new(label, pts)]
    })
}

/// desaturation.csv's grain-scale columns against suction: coordination, capillary forces, bridges,
/// mean stresses.
fn grain_scale_figures(t: &Table) -> Result<Vec<ReportFigure>, ReportError> {
    let mut figs = Vec::new();
    let one = |y: &str, label: &str| suction_curve(t, y, label);
    let mut z = Vec::new();
    for (col, label) in [
        ("z", "Z"),
        ("z_w", "Z_w (walls counted)"),
        ("z_m", "Z_m (no rattlers)"),
    ] {
        z.extend(one(col, label)?);
    }
    if !z.is_empty() {
        figs.push(fig(
            "desat-z",
            "Coordination numbers against suction.",
            figures::coordination_suction(&z),
        ));
    }
    let f = one("capillary_force_mean", "mean |F_cap|")?;
    if !f.is_empty() {
        figs.push(fig(
            "desat-fcap",
            "Mean capillary force magnitude against suction.",
            figures::against_suction("Capillary force", "mean capillary force (µN)", &f, 1e6),
        ));
    }
    let mut bridges = Vec::new();
    for (col, label) in [
        ("n_bridges", "all bridges"),
        ("n_hemisphere", "hemisphere"),
        ("n_toroidal", "toroidal"),
        ("n_ruptured", "ruptured"),
        ("n_hemisphere_fallback", "hemisphere fallback"),
        ("n_fully_wetted", "fully wetted particles"),
        ("n_dry", "dry particles"),
    ] {
        bridges.extend(one(col, label)?);
    }
    if !bridges.is_empty() {
        figs.push(fig(
            "desat-bridges",
            "Liquid bridges by model and wetted/dry particle counts against suction.",
            figures::against_suction("Bridges and wetting", "count", &bridges, 1.0),
        ));
    }
    let mut stress = Vec::new();
    for (col, label) in [
        ("mean_contact_stress", "p^c (contact)"),
        ("mean_capillary_stress", "p^cap (capillary)"),
    ] {
        stress.extend(one(col, label)?);
    }
    if !stress.is_empty() {
        figs.push(fig(
            "desat-stress",
            "Mean contact and capillary stresses against suction.",
            figures::against_suction("Mean stresses", "mean stress (kPa)", &stress, 1e-3),
        ));
    }
    Ok(figs)
}

/// desaturation.csv's key columns, one row per suction, as an HTML table.
fn desaturation_table(t: &Table) -> Result<String, ReportError> {
    let cols = [
        "suction",
        "volumetric_strain",
        "void_ratio",
        "sr",
        "chi",
        "chi_cap",
        "z",
        "n_bridges",
        "n_fully_wetted",
    ];
    let data: Vec<Vec<Option<f64>>> = cols.iter().map(|c| t.num(c)).collect::<Result<_, _>>()?;
    let rows: Vec<Vec<String>> = (0..t.rows.len())
        .map(|k| {
            let v = |c: usize, s: f64| opt(data[c][k].map(|x| x * s));
            vec![
                v(0, 1e-3),
                v(1, 100.0),
                v(2, 1.0),
                v(3, 1.0),
                v(4, 1.0),
                v(5, 1.0),
                v(6, 1.0),
                v(7, 1.0),
                v(8, 1.0),
            ]
        })
        .collect();
    let html = table(
        &[
            "s (kPa)",
            "εv (%)",
            "e",
            "Sr",
            "χ",
            "χ_cap",
            "Z",
            "bridges",
            "fully wetted",
        ],
        &rows,
    );
    Ok(html)
}

/// Per snapshot: force histograms and rose diagrams; a table of the key numbers.
pub fn snapshot_figures(snaps: &[SnapshotAnalysis]) -> (Vec<ReportFigure>, String) {
    let mut figs = Vec::new();
    let mut rows = Vec::new();
    for s in snaps {
        let a = &s.analysis;
        let l = &s.label;
        let id = |what: &str| format!("snap-{l}-{what}");
        figs.push(fig(
            &id("fc-hist"),
            &format!("Snapshot {l}: contact force magnitudes (1 µN bins)."),
            figures::force_histogram(&a.contact_force_histogram, "contact"),
        ));
        if a.capillary_force_histogram.n > 0 {
            figs.push(fig(
                &id("fcap-hist"),
                &format!(
                    "Snapshot {l}: capillary force magnitudes of wetted particles (1 µN bins)."
                ),
                figures::force_histogram(&a.capillary_force_histogram, "capillary"),
            ));
        }
        let an = &a.anisotropy;
        figs.push(fig(&id("rose-normals"), &format!("Snapshot {l}: angular distribution of contact normals (θ from the loading axis), number-weighted."), figures::rose(&an.contact_normals, "contact normals")));
        figs.push(fig(&id("rose-forces"), &format!("Snapshot {l}: angular distribution of contact force directions, weighted by magnitude."), figures::rose(&an.contact_forces_weighted, "contact forces (|f|-weighted)")));
        if an.capillary_forces.n > 0 {
            figs.push(fig(&id("rose-capillary"), &format!("Snapshot {l}: angular distribution of capillary force directions, number-weighted."), figures::rose(&an.capillary_forces, "capillary forces")));
        }
        let st = &a.stress;
        rows.push(vec![
            l.clone(),
            a.step.to_string(),
            num(a.suction * 1e-3),
            num(st.wall.mean * 1e-3),
            num(st.contact.mean * 1e-3),
            num(st.contact.q * 1e-3),
            opt(st.chi),
            opt(st.chi_cap),
            num(a.coordination.z),
            num(a.coordination.z_w),
            num(a.coordination.z_m),
            num(a.coordination.rattler_fraction),
            num(an.contact_normals.a20),
            num(an.contact_forces_weighted.a20),
            opt(st.balance_relative),
        ]);
    }
    let html = if rows.is_empty() {
        String::new()
    } else {
        table(
            &[
                "snapshot",
                "step",
                "s (kPa)",
                "p_net (kPa)",
                "p^c (kPa)",
                "q^c (kPa)",
                "χ",
                "χ_cap",
                "Z",
                "Z_w",
                "Z_m",
                "rattlers",
                "a20 normals",
                "a20 forces (|f|-w.)",
                "balance residual",
            ],
            &rows,
        )
    };
    (figs, html)
}
