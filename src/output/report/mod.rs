//! `unsatdem report DIR`: one self-contained HTML page (DIR/report.html, figures embedded as base64
//! PNG) from whatever a run or campaign folder holds — summary.json, series.csv, desaturation.csv,
//! snapshots/*/analysis.json, campaign.csv. Every figure is also written as DIR/plots/<id>.png and .svg.

mod campaign;
mod data;
mod html;
mod run;

pub use data::{SnapshotAnalysis, Summary, SwccFit, Table, read_snapshots, read_summary};
pub use run::{BALANCE_BOUND, WALL_STRESS_MIN_SPAN, residual_flagged};

use crate::atomic::write_atomic;
use crate::output::plots::{self, Chart, PlotError};
use html::{escape, num};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Why a report was not made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The path given is not a folder.
    #[error("{0}: not a folder")]
    NotAFolder(PathBuf),
    /// The folder holds none of the files a run or a campaign writes.
    #[error(
        "{}: not a run or campaign folder (looked for {}; none is there)",
        .0.display(),
        FOLDER_MARKS.join(", ")
    )]
    NotARun(PathBuf),
    /// A file of the folder does not parse.
    #[error("{file}: {reason}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file's path.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// A figure could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

impl ReportError {
    /// True when the folder's content is at fault (bad input), not the machine.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            ReportError::NotAFolder(_) | ReportError::NotARun(_) | ReportError::Parse { .. }
        )
    }
}

/// One figure of the report: `id` names its files and its HTML anchor (`fig-<id>`).
#[derive(Debug, Clone, PartialEq)]
pub struct ReportFigure {
    /// Names the figure's files and its anchor.
    pub id: String,
    /// Caption under the figure.
    pub caption: String,
    /// The chart drawn.
    pub chart: Chart,
}

/// What [`build_report`] made: the page and its figures in page order.
#[derive(Debug, Clone)]
pub struct Report {
    /// The whole HTML page.
    pub html: String,
    /// The figures, in page order.
    pub figures: Vec<ReportFigure>,
}

/// A file-name-safe form of a figure id.
fn slug(id: &str) -> String {
    id.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn section(out: &mut String, id: &str, title: &str, body: &str) {
    let _ = write!(out, "<h2 id=\"{id}\">{}</h2>\n{body}", escape(title));
}

/// What makes a folder a run's or a campaign's: any one of these (`snapshots/` counts with an analysis in it).
pub const FOLDER_MARKS: [&str; 9] = [
    "summary.json",
    "series.csv",
    "desaturation.csv",
    "scenario.toml",
    "checkpoint.bin",
    "snapshots/*/analysis.json",
    "campaign.csv",
    "campaign.toml",
    "plan.json",
];

/// Whether `dir` holds one of [`FOLDER_MARKS`].
fn is_run_or_campaign(dir: &Path) -> bool {
    let snapshot = || {
        std::fs::read_dir(dir.join("snapshots")).is_ok_and(|entries| {
            entries
                .flatten()
                .any(|e| e.path().join("analysis.json").is_file())
        })
    };
    FOLDER_MARKS
        .iter()
        .filter(|m| !m.contains('*'))
        .any(|m| dir.join(m).is_file())
        || snapshot()
}

/// Build the report of `dir` and write its figures to `dir/plots/`; the page is returned, not written.
/// A folder that holds none of the files of a run or a campaign is refused (nothing written).
pub fn build_report(dir: &Path) -> Result<Report, ReportError> {
    if !dir.is_dir() {
        return Err(ReportError::NotAFolder(dir.to_path_buf()));
    }
    if !is_run_or_campaign(dir) {
        return Err(ReportError::NotARun(dir.to_path_buf()));
    }
    let summary = read_summary(dir)?;
    let mut figures = Vec::new();
    let mut results = summary_tables(summary.as_ref());
    let mut notes = Vec::new();
    let fit = summary.as_ref().and_then(|s| s.swcc_fit);
    let fit_error = summary.as_ref().and_then(|s| s.swcc_fit_error.as_deref());
    let scenario = summary.as_ref().and_then(|s| s.scenario.as_ref());
    match data::Table::read(&dir.join("series.csv"))? {
        Some(t) => {
            let (f, h) = run::series_figures(&t, scenario)?;
            figures.extend(f);
            results.push_str(&h);
        }
        None => notes.push("no series.csv"),
    }
    let mut desat_html = String::new();
    if let Some(t) = data::Table::read(&dir.join("desaturation.csv"))? {
        let (f, h) = run::desaturation_figures(&t, fit.as_ref(), fit_error)?;
        figures.extend(f);
        desat_html = h;
    }
    let snaps = read_snapshots(dir)?;
    let (snap_figs, snap_html) = run::snapshot_figures(&snaps);
    if !snap_html.is_empty() {
        results.push_str("<h3>Snapshots (model.md §6 analysis)</h3>\n");
        results.push_str(&snap_html);
    }
    let mut campaign_html = String::new();
    if let Some(t) = data::Table::read(&dir.join("campaign.csv"))? {
        let (f, h) = campaign::campaign_figures(dir, &t)?;
        figures.extend(f);
        campaign_html = h;
    }
    figures.extend(snap_figs);

    let (fig_list, fig_html) = write_figures(dir, &figures)?;

    let mut page = page_head(dir, summary.as_ref(), &notes);
    if !results.is_empty() {
        section(&mut page, "results", "Key results", &results);
    }
    if !campaign_html.is_empty() {
        section(&mut page, "campaign", "Campaign", &campaign_html);
    }
    if !desat_html.is_empty() {
        section(&mut page, "desaturation", "Desaturation test", &desat_html);
    }
    if !figures.is_empty() {
        section(
            &mut page,
            "figures",
            "Figures",
            &format!("{fig_list}{fig_html}"),
        );
    }
    let scenario_html = scenario_html(summary.as_ref());
    section(&mut page, "scenario", "Resolved scenario", &scenario_html);
    page.push_str("</body>\n</html>\n");
    Ok(Report {
        html: page,
        figures,
    })
}

/// A final-state value of summary.json in the report's units: its label with the unit and the factor
/// from SI (stresses in kPa, times in s); unknown keys are shown as they are.
fn final_quantity(key: &str) -> (String, f64) {
    let (label, scale) = match key {
        "step" => ("step", 1.0),
        "time_s" => ("time (s)", 1.0),
        "sigma_x" => ("σx, net wall stress (kPa)", 1e-3),
        "sigma_y" => ("σy, net wall stress (kPa)", 1e-3),
        "sigma_z" => ("σz, net wall stress (kPa)", 1e-3),
        "void_ratio" => ("void ratio e (–)", 1.0),
        "porosity" => ("porosity n (–)", 1.0),
        "void_ratio_interior" => ("void ratio of the interior (–)", 1.0),
        "porosity_interior" => ("porosity of the interior (–)", 1.0),
        "z" => ("coordination number Z (–)", 1.0),
        "z_w" => ("coordination number with walls Z_w (–)", 1.0),
        "ufr" => ("unbalanced force ratio (–)", 1.0),
        other => (other, 1.0),
    };
    (label.to_string(), scale)
}

/// The tables of summary.json: the final state (kPa) and the van Genuchten fit of the water-retention
/// curve, or why there is none.
fn summary_tables(summary: Option<&Summary>) -> String {
    let mut results = String::new();
    if let Some(fin) = summary.and_then(|s| s.final_values.as_ref()) {
        let rows: Vec<Vec<String>> = fin
            .iter()
            .map(|(k, v)| {
                let (label, scale) = final_quantity(k);
                let value = match v.as_f64() {
                    Some(x) if k == "step" => format!("{x}"),
                    Some(x) => html::sig(x * scale, 7),
                    None => v.to_string(),
                };
                vec![label, value]
            })
            .collect();
        results.push_str("<h3>Final state</h3>\n");
        results.push_str(&html::table(&["quantity", "value"], &rows));
    }
    if let Some(fit) = summary.and_then(|s| s.swcc_fit.as_ref()) {
        let f = &fit.curve;
        results.push_str("<h3>Water-retention curve (van Genuchten fit, model.md §4)</h3>\n");
        results.push_str(&html::table(
            &[
                "points fitted",
                "α (1/kPa)",
                "n",
                "m",
                "R²",
                "air-entry value (kPa)",
                "residual suction (kPa)",
            ],
            &[vec![
                fit.points.map_or("–".into(), |p| p.to_string()),
                num(f.alpha * 1e3),
                num(f.n),
                num(f.m),
                num(f.r2),
                num(f.air_entry * 1e-3),
                num(f.residual_suction * 1e-3),
            ]],
        ));
    } else if let Some(e) = summary.and_then(|s| s.swcc_fit_error.as_ref()) {
        let _ = writeln!(
            results,
            "<h3>Water-retention curve</h3>\n<p class=\"note\">No van Genuchten fit: {}.</p>",
            escape(e)
        );
    }
    results
}

/// Writes each figure as `dir/plots/<id>.png` and `.svg`; the page's list of figures and the figures' HTML.
fn write_figures(dir: &Path, figures: &[ReportFigure]) -> Result<(String, String), ReportError> {
    let plots_dir = dir.join("plots");
    if !figures.is_empty() {
        std::fs::create_dir_all(&plots_dir).map_err(|source| ReportError::Io {
            path: plots_dir.clone(),
            source,
        })?;
    }
    let mut fig_list = String::from("<ol class=\"figure-list\">\n");
    let mut fig_html = String::new();
    for (k, f) in figures.iter().enumerate() {
        let id = slug(&f.id);
        let (png, svg) = (format!("plots/{id}.png"), format!("plots/{id}.svg"));
        let bytes = plots::write_png(&f.chart, &dir.join(&png), plots::WIDTH, plots::HEIGHT)?;
        plots::write_svg(&f.chart, &dir.join(&svg), plots::WIDTH, plots::HEIGHT)?;
        let _ = writeln!(
            fig_list,
            "<li><a href=\"#fig-{id}\">Figure {}. {}</a></li>",
            k + 1,
            escape(&f.caption)
        );
        fig_html.push_str(&html::figure(
            &format!("fig-{id}"),
            k + 1,
            &f.caption,
            &bytes,
            &[png, svg],
        ));
    }
    fig_list.push_str("</ol>\n");
    Ok((fig_list, fig_html))
}

/// The page up to its sections: head, title, where the results come from, what was not found.
fn page_head(dir: &Path, summary: Option<&Summary>, notes: &[&str]) -> String {
    let mut page = String::new();
    let _ = write!(
        page,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>unsatdem report: {name}</title>\n<style>{style}</style>\n</head>\n<body>\n<h1>unsatdem report</h1>\n",
        name = escape(&dir.display().to_string()),
        style = html::STYLE
    );
    let version = summary
        .and_then(|s| s.version.as_ref())
        .map(|v| v.as_str().map_or_else(|| v.to_string(), str::to_string));
    let _ = writeln!(
        page,
        "<p>Folder <code>{}</code>; results written by unsatdem {}; report by unsatdem {}. Stresses are net stresses, positive in compression.</p>",
        escape(&dir.display().to_string()),
        escape(version.as_deref().unwrap_or("(unknown: no summary.json)")),
        crate::VERSION
    );
    if !notes.is_empty() {
        let _ = writeln!(
            page,
            "<p class=\"note\">Not found: {}.</p>",
            escape(&notes.join(", "))
        );
    }
    page
}

/// The resolved scenario of summary.json as pretty JSON, or a note that there is none.
fn scenario_html(summary: Option<&Summary>) -> String {
    let scenario = summary.and_then(|s| s.scenario.as_ref());
    match scenario {
        Some(v) => format!(
            "<pre>{}</pre>\n",
            escape(&serde_json::to_string_pretty(v).unwrap_or_default())
        ),
        None => "<p class=\"note\">No scenario recorded (summary.json missing or without <code>scenario</code>).</p>\n".into(),
    }
}

/// Write `dir/report.html` (and the figures under `dir/plots/`); returns the page's path.
pub fn write_report(dir: &Path) -> Result<PathBuf, ReportError> {
    let report = build_report(dir)?;
    let path = dir.join("report.html");
    write_atomic(&path, report.html.as_bytes()).map_err(|source| ReportError::Io {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}
