//! Figures and tables of one run folder: series.csv, desaturation.csv, snapshots/*/analysis.json.

use super::data::{SnapshotAnalysis, SwccFit, Table};
use super::html::{num, opt, table};
use super::{ReportError, ReportFigure};
use crate::analysis::peak_and_residual;
use crate::output::plots::figures::{self, ChiPoint, Curve};
use crate::output::plots::{Chart, Series, Style, XyChart, range_with_min_span};
use crate::scenario::StageKind;
use serde_json::Value;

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

/// The legend of a triaxial stage: its name, σ3 and s (from the resolved scenario's stage of that kind and
/// rank, else from the stage's first row) and the initial void ratio e0 (the density of the sample sheared).
fn triaxial_labels(
    t: &Table,
    tri: &[(String, Vec<usize>)],
    scenario: Option<&Value>,
) -> Result<Vec<(String, Vec<usize>)>, ReportError> {
    let stages: &[Value] = scenario
        .and_then(|s| s.get("stages"))
        .and_then(Value::as_array)
        .map_or(&[], Vec::as_slice);
    let (sig3, suction, e) = (t.num("sigma_3")?, t.num("suction")?, t.num("void_ratio")?);
    let first = |col: &[Option<f64>], rows: &[usize]| rows.iter().find_map(|&k| col[k]);
    let mut out = Vec::new();
    for (rank, (name, rows)) in tri.iter().enumerate() {
        let same = tri[..rank].iter().filter(|(n, _)| n == name).count();
        let stage = stages
            .iter()
            .filter(|s| s.get("type").and_then(Value::as_str) == Some(name.as_str()))
            .nth(same);
        let setting = |key: &str| stage.and_then(|s| s.get(key)).and_then(Value::as_f64);
        let mut parts = Vec::new();
        if let Some(v) = setting("sigma3").or_else(|| first(&sig3, rows)) {
            parts.push(format!("σ3 = {} kPa", num(v * 1e-3)));
        }
        if let Some(v) = setting("suction").or_else(|| first(&suction, rows)) {
            parts.push(format!("s = {} kPa", num(v * 1e-3)));
        }
        if let Some(v) = first(&e, rows) {
            parts.push(format!("e0 = {v:.3}"));
        }
        let name = if name.is_empty() { "run" } else { name };
        let label = if parts.is_empty() {
            name.to_string()
        } else {
            format!("{name}: {}", parts.join(", "))
        };
        out.push((label, rows.clone()));
    }
    Ok(out)
}

/// series.csv: triaxial curves against axial strain (legends from `scenario`, summary.json's resolved
/// scenario), and the whole run against step.
pub fn series_figures(
    t: &Table,
    scenario: Option<&Value>,
) -> Result<(Vec<ReportFigure>, String), ReportError> {
    let axial = t.num("axial_strain")?;
    let tri = stages(t, |k| axial[k].is_some());
    let mut figs = Vec::new();
    let mut html = String::new();
    if !tri.is_empty() {
        let labelled = triaxial_labels(t, &tri, scenario)?;
        let q = curves(t, &labelled, "axial_strain", "q")?;
        if !q.is_empty() {
            figs.push(fig(
                "triaxial-q",
                "Deviator stress q = σ1 − σ3 (pair-mean wall stresses) against axial strain.",
                figures::deviator_stress(&q),
            ));
        }
        let ev = curves(t, &labelled, "axial_strain", "volumetric_strain")?;
        if !ev.is_empty() {
            figs.push(fig(
                "triaxial-ev",
                "Volumetric strain against axial strain (compression positive).",
                figures::volumetric_strain_axial(&ev),
            ));
        }
        let e = curves(t, &labelled, "axial_strain", "void_ratio")?;
        if !e.is_empty() {
            figs.push(fig(
                "triaxial-e",
                "Void ratio against axial strain.",
                figures::void_ratio_axial(&e),
            ));
        }
        html.push_str(&strength_table(t, &labelled, &axial)?);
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
            wall_stress_chart(&walls),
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
                "pᶜ at peak (kPa)",
                "residual q (kPa)",
                "residual pᶜ (kPa)",
            ],
            &rows,
        ));
    }
    Ok(html)
}

/// The smallest span of the wall-stress axis as a fraction of the largest stress drawn: a servo holds the
/// walls to about 0.1 % of their target, and that noise must not fill the plot.
pub const WALL_STRESS_MIN_SPAN: f64 = 0.2;

/// Wall stresses against step (kPa), the axis at least [`WALL_STRESS_MIN_SPAN`] of the largest stress wide.
fn wall_stress_chart(walls: &[Curve]) -> Chart {
    let mut chart = xy_step("Wall stresses", "net wall stress (kPa)", walls, 1e-3);
    if let Chart::Xy(c) = &mut chart {
        let ys = || c.series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
        let peak = ys()
            .filter(|y| y.is_finite())
            .fold(0.0_f64, |m, y| m.max(y.abs()));
        c.y_range = Some(range_with_min_span(ys(), 0.05, WALL_STRESS_MIN_SPAN * peak));
    }
    chart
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
        notes: Vec::new(),
    })
}

/// desaturation.csv (and the SWCC fit of summary.json, or why there is none: `fit_error`).
pub fn desaturation_figures(
    t: &Table,
    fit: Option<&SwccFit>,
    fit_error: Option<&str>,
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
        let all = t.pairs("suction", "sr", |_| true)?;
        figs.push(fig(
            "desat-sr",
            "Degree of saturation (pore-morphology method) against suction; hollow rings: extrapolated (r < 2h), from the van Genuchten fit.",
            figures::sr_suction(&all, &beyond),
        ));
        let n_resolved = resolved.iter().filter(|p| p.0 > 0.0).count();
        let curve = fit.map(|f| (&f.curve, f.points.unwrap_or(n_resolved)));
        figs.push(fig(
            "swcc",
            &swcc_caption(curve.map(|c| c.1), n_resolved, beyond.len(), fit_error),
            figures::swcc(&resolved, &beyond, curve),
        ));
    }
    let points = chi_points(t, &extrapolated)?;
    if points
        .iter()
        .any(|p| p.chi.is_some() || p.chi_cap.is_some())
    {
        figs.push(fig(
            "desat-chi",
            "Effective stress parameter against degree of saturation, with the line χ = Sr: χ from the contact stress (filled), χᶜᵃᵖ from the capillary stress (hollow); points at an extrapolated Sr in their own colours.",
            figures::chi_chi_cap_sr(&points),
        ));
    }
    figs.extend(grain_scale_figures(t)?);
    Ok((figs, desaturation_table(t)?))
}

/// The caption of the water-retention figure: what the points are, how many the fit used (`fit_points`),
/// or why there is no fit.
fn swcc_caption(
    fit_points: Option<usize>,
    n_resolved: usize,
    n_extrapolated: usize,
    fit_error: Option<&str>,
) -> String {
    let mut c = format!(
        "Soil-water characteristic curve: {n_resolved} pore-morphology points resolved by the voxels (filled)"
    );
    match fit_points {
        Some(k) => {
            c.push_str(&format!(
                " and the van Genuchten fit through {k} of them (model.md §4)"
            ));
            if n_extrapolated > 0 {
                c.push_str(&format!(
                    "; the {n_extrapolated} hollow point(s) beyond the voxel resolution (r < 2h) take their Sr from this curve"
                ));
            }
        }
        None => {
            c.push_str(&format!(
                "; no van Genuchten fit ({})",
                fit_error.unwrap_or("none in summary.json")
            ));
            if n_extrapolated > 0 {
                c.push_str(&format!(
                    "; {n_extrapolated} extrapolated point(s) (r < 2h) hollow"
                ));
            }
        }
    }
    c.push('.');
    c
}

/// The rows of desaturation.csv with an Sr as points of the χ–Sr plane.
fn chi_points(
    t: &Table,
    extrapolated: &dyn Fn(usize) -> bool,
) -> Result<Vec<ChiPoint>, ReportError> {
    let (sr, chi, cap) = (t.num("sr")?, t.num("chi")?, t.num("chi_cap")?);
    let finite = |v: Option<f64>| v.filter(|x| x.is_finite());
    Ok((0..t.rows.len())
        .filter_map(|k| {
            Some(ChiPoint {
                sr: finite(sr[k])?,
                chi: finite(chi[k]),
                chi_cap: finite(cap[k]),
                extrapolated: extrapolated(k),
            })
        })
        .collect())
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
        ("mean_contact_stress", "pᶜ (contact)"),
        ("mean_capillary_stress", "pᶜᵃᵖ (capillary)"),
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
            "χᶜᵃᵖ",
            "Z",
            "bridges",
            "fully wetted",
        ],
        &rows,
    );
    Ok(html)
}

/// The largest stress balance residual (relative, docs/analysis.md) of a snapshot in equilibrium: model.md §8
/// asks ≤ 2 %; above it the snapshot's stresses, χ and fabric describe a sample still moving.
pub const BALANCE_BOUND: f64 = 0.02;

/// Whether a snapshot's relative balance residual is above [`BALANCE_BOUND`].
pub fn residual_flagged(balance_relative: Option<f64>) -> bool {
    balance_relative.is_some_and(|r| r > BALANCE_BOUND || r.is_nan())
}

/// A warning paragraph per flagged snapshot (label, relative residual); empty when none is.
fn residual_warnings(flagged: &[(String, f64)]) -> String {
    flagged
        .iter()
        .map(|(label, r)| {
            format!(
                "<p class=\"warn\">⚠ Snapshot <code>{}</code>: stress balance residual {} %, above the {} % of model.md §8 (docs/analysis.md): the sample was not in equilibrium, so its stresses, χ and fabric are approximate.</p>\n",
                super::html::escape(label),
                num(r * 100.0),
                num(BALANCE_BOUND * 100.0)
            )
        })
        .collect()
}

/// The columns of the snapshot table, in the order of [`snapshot_row`].
const SNAPSHOT_COLUMNS: [&str; 15] = [
    "snapshot",
    "step",
    "s (kPa)",
    "pₙₑₜ (kPa)",
    "pᶜ (kPa)",
    "qᶜ (kPa)",
    "χ",
    "χᶜᵃᵖ",
    "Z",
    "Z_w",
    "Z_m",
    "rattlers",
    "a20 normals",
    "a20 forces (|f|-w.)",
    "balance residual (%)",
];

/// A snapshot's row of the snapshot table, stresses in kPa, the residual in % (⚠ above the bound).
fn snapshot_row(s: &SnapshotAnalysis) -> Vec<String> {
    let (a, st, an) = (&s.analysis, &s.analysis.stress, &s.analysis.anisotropy);
    vec![
        s.label.clone(),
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
        st.balance_relative.map_or("–".into(), |r| {
            let pct = num(r * 100.0);
            if residual_flagged(Some(r)) {
                format!("{pct} ⚠")
            } else {
                pct
            }
        }),
    ]
}

/// Per snapshot: force histograms and rose diagrams; a table of the key numbers with the snapshots whose
/// balance residual is above [`BALANCE_BOUND`] flagged (⚠ in the table, a warning above it).
pub fn snapshot_figures(snaps: &[SnapshotAnalysis]) -> (Vec<ReportFigure>, String) {
    let mut figs = Vec::new();
    let mut rows = Vec::new();
    let mut warnings = Vec::new();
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
        rows.push(snapshot_row(s));
        if residual_flagged(st.balance_relative) {
            warnings.push((l.clone(), st.balance_relative.unwrap_or(f64::NAN)));
        }
    }
    let html = if rows.is_empty() {
        String::new()
    } else {
        residual_warnings(&warnings) + &table(&SNAPSHOT_COLUMNS, &rows)
    };
    (figs, html)
}
