//! The replicates of a campaign with a `sample.seed` axis (model.md §5.6): campaign-stats.csv's means and
//! 95 % intervals against σ3 with every seed faint behind them, the replicate-mean q–εa and εv–εa curves of
//! each cell with their 95 % bands, and the tables of the cells and of the envelopes fitted once per seed.

use super::super::data::{Table, read_json};
use super::super::html::{num, table};
use super::super::{ReportError, ReportFigure};
use super::{density_label, job_folder};
use crate::analysis::Interval;
use crate::output::plots::figures::{self, MeanBand, ReplicateSeries};
use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;

/// Points of the common axial-strain grid of a cell's mean curves.
const GRID: usize = 101;

/// A matrix cell: density, σ3 (bits), s (bits) and the tags of the other axes.
type CellKey = (String, u64, u64, String);

/// One row of campaign-stats.csv with the campaign.csv rows of its replicates.
struct Cell {
    key: CellKey,
    sigma3: f64,
    suction: f64,
    row: usize,
    members: Vec<usize>,
}

/// The group of a cell in the figures: its density and the tags of its other axes.
fn group_of(density: &str, variant: &str) -> String {
    let d = density_label(density);
    if variant.is_empty() {
        d
    } else {
        format!("{d} ({variant})")
    }
}

/// The replicate section, where campaign.csv has replicates and campaign-stats.csv is there.
pub fn section(dir: &Path, t: &Table) -> Result<Option<(Vec<ReportFigure>, String)>, ReportError> {
    if t.text("replicate").iter().all(String::is_empty) {
        return Ok(None);
    }
    let Some(stats) = Table::read(&dir.join("campaign-stats.csv"))? else {
        return Ok(None);
    };
    let cells = cells(dir, t, &stats)?;
    let mut figs = mean_figures(t, &stats, &cells)?;
    figs.extend(curve_figures(dir, t, &stats, &cells)?);
    let mut html = String::from("<h3>Replicates (model.md §5.6)</h3>\n");
    html.push_str(
        "<p>Each cell of the matrix over its seeds (<code>campaign-stats.csv</code>): n finished replicates, \
         mean ± the half-width of the 95 % confidence interval of the mean (Student t with n − 1 degrees of \
         freedom).</p>\n",
    );
    html.push_str(&stats_table(&stats)?);
    if let Some(doc) = read_json(&dir.join("campaign.json"))?
        && let Some(env) = doc.get("envelope_replicates").and_then(Value::as_array)
    {
        html.push_str(&envelope_table(env));
    }
    Ok(Some((figs, html)))
}

/// The cells of campaign-stats.csv and the finished campaign.csv rows of each (the job's cell from
/// plan.json; without it, the rows of the same density, σ3 and s).
fn cells(dir: &Path, t: &Table, stats: &Table) -> Result<Vec<Cell>, ReportError> {
    let plan_cells: Option<HashMap<String, String>> =
        read_json(&dir.join("plan.json"))?.map(|plan| {
            plan.get("jobs")
                .and_then(Value::as_array)
                .map(|jobs| {
                    jobs.iter()
                        .filter_map(|j| {
                            let name = j.get("name")?.as_str()?.to_string();
                            let cell = j.get("cell").and_then(Value::as_str).unwrap_or_default();
                            Some((name, cell.to_string()))
                        })
                        .collect()
                })
                .unwrap_or_default()
        });
    let (jobs, dens, status) = (t.text("job"), t.text("density"), t.text("status"));
    let (s3, s) = (t.num("sigma3")?, t.num("suction")?);
    let row_key = |k: usize| -> Option<CellKey> {
        let cell = match &plan_cells {
            Some(m) => m.get(&jobs[k])?.clone(),
            None => String::new(),
        };
        Some((dens[k].clone(), s3[k]?.to_bits(), s[k]?.to_bits(), cell))
    };
    let (sd, sv) = (stats.text("density"), stats.text("variant"));
    let (ss3, ss) = (stats.num("sigma3")?, stats.num("suction")?);
    let mut out = Vec::new();
    for r in 0..stats.rows.len() {
        let (Some(sigma3), Some(suction)) = (ss3[r], ss[r]) else {
            continue;
        };
        let variant = if plan_cells.is_some() {
            sv[r].clone()
        } else {
            String::new()
        };
        let key = (sd[r].clone(), sigma3.to_bits(), suction.to_bits(), variant);
        let members = (0..t.rows.len())
            .filter(|&k| status[k] == "finished" && row_key(k).as_ref() == Some(&key))
            .collect();
        out.push(Cell {
            key,
            sigma3,
            suction,
            row: r,
            members,
        });
    }
    Ok(out)
}

/// The cells grouped into series: per group and suction, in order of first appearance, σ3 ascending.
fn series_of(stats: &Table, cells: &[Cell]) -> Vec<(String, Vec<usize>)> {
    let (sd, sv) = (stats.text("density"), stats.text("variant"));
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for (c, cell) in cells.iter().enumerate() {
        let label = format!(
            "{}, s = {} kPa",
            group_of(&sd[cell.row], &sv[cell.row]),
            num(cell.suction * 1e-3)
        );
        match out.iter_mut().find(|(l, _)| *l == label) {
            Some((_, v)) => v.push(c),
            None => out.push((label, vec![c])),
        }
    }
    for (_, v) in &mut out {
        v.sort_by(|&a, &b| cells[a].sigma3.total_cmp(&cells[b].sigma3));
    }
    out
}

/// Peak q and εv at the final strain against σ3: replicate means with 95 % error bars, seeds faint.
fn mean_figures(
    t: &Table,
    stats: &Table,
    cells: &[Cell],
) -> Result<Vec<ReportFigure>, ReportError> {
    let series = series_of(stats, cells);
    let mut figs = Vec::new();
    for (quantity, id, title, y_label, scale) in [
        (
            "peak_q",
            "replicates-peak-q",
            "Peak deviator stress over the replicates",
            "peak deviator stress q (kPa)",
            1e-3,
        ),
        (
            "final_volumetric_strain",
            "replicates-final-ev",
            "Volumetric strain at the final strain over the replicates",
            "final volumetric strain εv (%, compression +)",
            100.0,
        ),
    ] {
        let (mean, lo, hi) = (
            stats.num(&format!("{quantity}_mean"))?,
            stats.num(&format!("{quantity}_ci95_lo"))?,
            stats.num(&format!("{quantity}_ci95_hi"))?,
        );
        let values = t.num(quantity)?;
        let groups: Vec<ReplicateSeries> = series
            .iter()
            .map(|(label, members)| ReplicateSeries {
                label: label.clone(),
                means: members
                    .iter()
                    .filter_map(|&c| {
                        let r = cells[c].row;
                        Some((cells[c].sigma3, mean[r]?, lo[r].zip(hi[r])))
                    })
                    .collect(),
                values: members
                    .iter()
                    .flat_map(|&c| cells[c].members.iter().map(move |&k| (c, k)))
                    .filter_map(|(c, k)| Some((cells[c].sigma3, values[k]?)))
                    .collect(),
            })
            .filter(|g| !g.means.is_empty())
            .collect();
        if groups.is_empty() {
            continue;
        }
        figs.push(ReportFigure {
            id: id.into(),
            caption: format!(
                "{title}: the mean of each cell with its 95 % confidence interval (Student t), one line per density and suction; every replicate faint behind its mean."
            ),
            chart: figures::replicate_means(title, y_label, &groups, scale),
        });
    }
    Ok(figs)
}

/// (εa, y) of a shear in series.csv, by increasing εa.
fn shear_curve(series: &Table, y: &str) -> Result<Vec<(f64, f64)>, ReportError> {
    let mut pts = series.pairs("axial_strain", y, |_| true)?;
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(pts)
}

/// Linear interpolation of sorted points at `x` (inside their range).
fn interpolate(pts: &[(f64, f64)], x: f64) -> Option<f64> {
    let k = pts.partition_point(|p| p.0 < x);
    if k == 0 {
        return pts.first().filter(|p| p.0 == x).map(|p| p.1);
    }
    let (a, b) = (pts[k - 1], *pts.get(k)?);
    let w = if b.0 > a.0 {
        (x - a.0) / (b.0 - a.0)
    } else {
        0.0
    };
    Some(a.1 + w * (b.1 - a.1))
}

/// The mean curve of `curves` on a common εa grid up to the smallest final strain, with the 95 % interval
/// of the mean at each point (the mean itself where there is a single curve).
fn mean_band(label: String, curves: &[Vec<(f64, f64)>]) -> Option<MeanBand> {
    let end = curves
        .iter()
        .map(|c| c.last().map_or(0.0, |p| p.0))
        .fold(f64::INFINITY, f64::min);
    let start = curves
        .iter()
        .map(|c| c.first().map_or(f64::INFINITY, |p| p.0))
        .fold(0.0, f64::max);
    if curves.is_empty() || end.partial_cmp(&start) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let points = (0..GRID)
        .filter_map(|i| {
            let x = start + (end - start) * i as f64 / (GRID - 1) as f64;
            let iv = Interval::of(curves.iter().filter_map(|c| interpolate(c, x)));
            let m = iv.mean?;
            Some((x, m, iv.lo().unwrap_or(m), iv.hi().unwrap_or(m)))
        })
        .collect();
    Some(MeanBand { label, points })
}

/// q–εa and εv–εa of each cell as the replicate mean with its 95 % band, one figure pair per group.
fn curve_figures(
    dir: &Path,
    t: &Table,
    stats: &Table,
    cells: &[Cell],
) -> Result<Vec<ReportFigure>, ReportError> {
    let jobs = t.text("job");
    let mut groups: Vec<(String, Vec<MeanBand>, Vec<MeanBand>)> = Vec::new();
    for cell in cells {
        let (mut q, mut ev) = (Vec::new(), Vec::new());
        for &k in &cell.members {
            let Some(folder) = job_folder(dir, &jobs[k]) else {
                continue;
            };
            let Some(series) = Table::read(&folder.join("series.csv"))? else {
                continue;
            };
            q.push(shear_curve(&series, "q")?);
            ev.push(shear_curve(&series, "volumetric_strain")?);
        }
        let label = format!(
            "σ3 = {} kPa, s = {} kPa (n = {})",
            num(cell.sigma3 * 1e-3),
            num(cell.suction * 1e-3),
            q.len()
        );
        let (Some(mq), Some(mev)) = (mean_band(label.clone(), &q), mean_band(label, &ev)) else {
            continue;
        };
        let group = group_of(&cell.key.0, &stats.text("variant")[cell.row]);
        match groups.iter_mut().find(|g| g.0 == group) {
            Some(g) => {
                g.1.push(mq);
                g.2.push(mev);
            }
            None => groups.push((group, vec![mq], vec![mev])),
        }
    }
    let mut figs = Vec::new();
    for (gi, (group, q, ev)) in groups.iter().enumerate() {
        figs.push(ReportFigure {
            id: format!("replicates-q-{gi}"),
            caption: format!("Deviator stress against axial strain, {group}: the replicate mean of each cell with its 95 % band (Student t at each strain)."),
            chart: figures::replicate_curves("Deviator stress, replicate means", "deviator stress q (kPa)", q, 1e-3),
        });
        figs.push(ReportFigure {
            id: format!("replicates-ev-{gi}"),
            caption: format!("Volumetric strain against axial strain, {group}: the replicate mean of each cell with its 95 % band."),
            chart: figures::replicate_curves("Volumetric strain, replicate means", "volumetric strain εv (%, compression +)", ev, 100.0),
        });
    }
    Ok(figs)
}

/// "mean ± half-width" in display units (the mean alone without an interval, – without a mean).
fn plus_minus(mean: Option<f64>, hi: Option<f64>, scale: f64) -> String {
    match (mean, hi) {
        (Some(m), Some(h)) => format!("{} ± {}", num(m * scale), num((h - m) * scale)),
        (Some(m), None) => num(m * scale),
        _ => "–".into(),
    }
}

/// The quantities of the cells' table: a campaign-stats.csv quantity, its heading and the factor from SI.
const STATS_TABLE: [(&str, &str, f64); 7] = [
    ("peak_q", "peak q (kPa)", 1e-3),
    ("peak_axial_strain", "at εa (%)", 100.0),
    ("final_q", "final q (kPa)", 1e-3),
    ("final_volumetric_strain", "final εv (%)", 100.0),
    ("e0", "e0", 1.0),
    ("z_peak", "Z at peak", 1.0),
    ("chi_peak", "χ at peak", 1.0),
];

/// campaign-stats.csv as a table: per cell n, the seeds and mean ± 95 % half-width of each quantity.
fn stats_table(stats: &Table) -> Result<String, ReportError> {
    type Column = Vec<Option<f64>>;
    let cols: Vec<(Column, Column)> = STATS_TABLE
        .iter()
        .map(|(q, _, _)| {
            Ok((
                stats.num(&format!("{q}_mean"))?,
                stats.num(&format!("{q}_ci95_hi"))?,
            ))
        })
        .collect::<Result<_, ReportError>>()?;
    let (d, v, n, seeds) = (
        stats.text("density"),
        stats.text("variant"),
        stats.text("n"),
        stats.text("seeds"),
    );
    let (s3, s) = (stats.num("sigma3")?, stats.num("suction")?);
    let rows: Vec<Vec<String>> = (0..stats.rows.len())
        .map(|r| {
            let mut row = vec![
                group_of(&d[r], &v[r]),
                s3[r].map_or("–".into(), |x| num(x * 1e-3)),
                s[r].map_or("–".into(), |x| num(x * 1e-3)),
                n[r].clone(),
                seeds[r].clone(),
            ];
            row.extend(
                STATS_TABLE
                    .iter()
                    .zip(&cols)
                    .map(|((_, _, scale), (m, hi))| plus_minus(m[r], hi[r], *scale)),
            );
            row
        })
        .collect();
    let mut headings = vec!["density", "σ3 (kPa)", "s (kPa)", "n", "seeds"];
    headings.extend(STATS_TABLE.iter().map(|(_, h, _)| *h));
    Ok(table(&headings, &rows))
}

/// An interval of campaign.json's `envelope_replicates` as "mean ± half-width".
fn json_interval(v: &Value, scale: f64) -> String {
    let mean = v.get("mean").and_then(Value::as_f64);
    let hi = v
        .get("ci95")
        .and_then(Value::as_array)
        .and_then(|a| a.get(1))
        .and_then(Value::as_f64);
    plus_minus(mean, hi, scale)
}

/// The envelopes over the seeds: M, c and R² as mean ± 95 % half-width of one fit per seed.
fn envelope_table(env: &[Value]) -> String {
    let text = |e: &Value, k: &str| e.get(k).and_then(Value::as_str).unwrap_or("").to_string();
    let rows: Vec<Vec<String>> = env
        .iter()
        .map(|e| {
            vec![
                group_of(&text(e, "density"), &text(e, "variant")),
                text(e, "state"),
                e.get("seeds").map_or("–".into(), Value::to_string),
                json_interval(&e["m_origin"], 1.0),
                json_interval(&e["m"], 1.0),
                json_interval(&e["c"], 1e-3),
                json_interval(&e["r2"], 1.0),
            ]
        })
        .collect();
    format!(
        "<h4>Strength envelopes over the seeds</h4>\n<p>One fit of model.md §6 per seed, then mean ± the half-width of the 95 % confidence interval over the seeds (<code>campaign.json</code>, <code>envelope_replicates</code>).</p>\n{}",
        table(
            &[
                "density",
                "state",
                "seeds",
                "M (q = M·p)",
                "M (q = M·p + c)",
                "c (kPa)",
                "R² (q = M·p + c)",
            ],
            &rows,
        )
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_inside_and_outside() {
        let pts = [(0.0, 0.0), (1.0, 10.0), (3.0, 30.0)];
        assert_eq!(interpolate(&pts, 0.0), Some(0.0));
        assert_eq!(interpolate(&pts, 0.5), Some(5.0));
        assert_eq!(interpolate(&pts, 2.0), Some(20.0));
        assert_eq!(interpolate(&pts, 3.0), Some(30.0));
        assert_eq!(interpolate(&pts, 3.5), None);
        assert_eq!(interpolate(&pts, -1.0), None);
    }

    #[test]
    fn mean_band_of_two_lines() {
        // y = x and y = 3x: mean 2x, std √2·x, half-width t(1)·std/√2 = 12.7062·x.
        let a = vec![(0.0, 0.0), (1.0, 1.0)];
        let b = vec![(0.0, 0.0), (0.5, 1.5), (1.0, 3.0)];
        let band = mean_band("x".into(), &[a, b]).unwrap();
        assert_eq!(band.points.len(), GRID);
        let (x, m, lo, hi) = band.points[50];
        assert!((x - 0.5).abs() < 1e-12);
        assert!((m - 1.0).abs() < 1e-12);
        assert!((hi - m - 12.7062 * 0.5).abs() < 1e-9, "{hi}");
        assert!((m - lo - 12.7062 * 0.5).abs() < 1e-9, "{lo}");
    }

    #[test]
    fn plus_minus_cells() {
        assert_eq!(plus_minus(Some(1000.0), Some(1500.0), 1e-3), "1 ± 0.5");
        assert_eq!(plus_minus(Some(2.0), None, 1.0), "2");
        assert_eq!(plus_minus(None, Some(1.0), 1.0), "–");
    }
}
