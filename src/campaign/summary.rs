//! The campaign summary (model.md §5.6, 6): `plan.json` (the job tree, written before any job runs),
//! `campaign.csv` (one row per triaxial test), `campaign.json` (job states, strength envelopes per density,
//! Z against suction per σ3, χ against Sr, estimate against measurement) and `report.html`, built from the
//! job folders wherever they ran.

use super::CampaignError;
use super::estimate::Estimate;
use super::identity::{JobStatus, job_identity, read_record};
use super::plan::{JobKind, Plan};
use super::schedule::job_dir;
use crate::analysis::{EnvelopeFit, fit_envelope};
use crate::atomic::write_atomic;
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use std::path::Path;

pub const PLAN: &str = "plan.json";

/// A job as `plan.json` lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedJob {
    pub name: String,
    pub kind: JobKind,
    pub level: usize,
    pub parent: Option<String>,
    pub density: String,
    pub variant: String,
    /// Consolidation pressure, σ3, or net stress (Pa).
    pub pressure: Option<f64>,
    pub suction: Option<f64>,
    pub identity: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    pub campaign: String,
    pub version: String,
    pub origin: String,
    pub jobs: Vec<PlannedJob>,
    pub estimate: Option<Estimate>,
}

impl PlanFile {
    pub fn new(plan: &Plan, estimate: Option<Estimate>) -> Self {
        PlanFile {
            campaign: plan.name.clone(),
            version: crate::VERSION.into(),
            origin: plan.origin.clone(),
            jobs: plan
                .jobs
                .iter()
                .map(|j| PlannedJob {
                    name: j.name.clone(),
                    kind: j.kind,
                    level: super::plan::level(j.kind),
                    parent: j.parent.map(|p| plan.jobs[p].name.clone()),
                    density: j.density.clone(),
                    variant: j.variant.clone(),
                    pressure: j.pressure,
                    suction: j.suction,
                    identity: j.identity.clone(),
                })
                .collect(),
            estimate,
        }
    }

    pub fn write(&self, dir: &Path) -> Result<(), CampaignError> {
        let path = dir.join(PLAN);
        let text = serde_json::to_string_pretty(self).expect("plan serialises");
        write_atomic(&path, text.as_bytes()).map_err(CampaignError::io(&path))
    }

    pub fn read(dir: &Path) -> Result<PlanFile, CampaignError> {
        let path = dir.join(PLAN);
        let text = std::fs::read_to_string(&path).map_err(CampaignError::io(&path))?;
        serde_json::from_str(&text).map_err(|e| CampaignError::Invalid {
            origin: path.display().to_string(),
            message: e.to_string(),
        })
    }
}

/// The columns of campaign.csv (SI units), as the report reads them.
pub const COLUMNS: [&str; 17] = [
    "job",
    "density",
    "sigma3",
    "suction",
    "e0",
    "peak_q",
    "peak_axial_strain",
    "residual_q",
    "p_peak",
    "p_residual",
    "z_residual",
    "chi_start",
    "sr_start",
    "chi_residual",
    "sr_residual",
    "variant",
    "status",
];

/// The columns that come from the triaxial stage's summary, COLUMNS[4..15].
fn stage_columns() -> &'static [&'static str] {
    &COLUMNS[4..15]
}

/// The stage summary field behind a column: the same name, but for `e0`.
fn stage_field(column: &str) -> &str {
    if column == "e0" {
        "void_ratio_start_of_shear"
    } else {
        column
    }
}

/// How a job stands, from its folder.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JobState {
    pub name: String,
    /// `finished`, `failed`, `running` (interrupted), `not run`, or `changed` (its folder holds another
    /// scenario or program version than the plan).
    pub status: String,
    pub error: Option<String>,
    pub wall_seconds: Option<f64>,
    pub steps: Option<u64>,
    pub stage: Option<Value>,
}

fn read_json(path: &Path) -> Option<Value> {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
}

/// The identity of what a job folder holds: its resolved scenario and the version that ran it.
fn folder_identity(dir: &Path, version: &str, parent_identity: Option<&str>) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("scenario.toml")).ok()?;
    let s = Scenario::from_toml(&text, "scenario.toml").ok()?;
    Some(job_identity(version, &s.to_toml(), parent_identity))
}

pub fn job_state(dir: &Path, plan: &PlanFile, k: usize) -> JobState {
    let job = &plan.jobs[k];
    let jd = job_dir(dir, &job.name);
    let record = read_record(&jd).ok().flatten();
    let summary = read_json(&jd.join("summary.json"));
    let finished = summary
        .as_ref()
        .and_then(|s| s.get("finished"))
        .and_then(Value::as_bool)
        .unwrap_or(false);
    let mut st = JobState {
        name: job.name.clone(),
        status: "not run".into(),
        error: record.as_ref().and_then(|r| r.error.clone()),
        wall_seconds: record.as_ref().map(|r| r.wall_seconds).filter(|&w| w > 0.0),
        steps: record.as_ref().and_then(|r| r.steps),
        stage: None,
    };
    if finished {
        let s = summary.as_ref().expect("finished implies a summary");
        let version = s.get("version").and_then(Value::as_str).unwrap_or_default();
        let parent_identity = job.parent.as_ref().and_then(|p| {
            plan.jobs
                .iter()
                .find(|j| &j.name == p)
                .map(|j| j.identity.clone())
        });
        if folder_identity(&jd, version, parent_identity.as_deref()).as_deref()
            == Some(job.identity.as_str())
        {
            st.status = "finished".into();
            st.stage = s
                .get("stages")
                .and_then(Value::as_array)
                .and_then(|a| a.last())
                .cloned();
            if st.steps.is_none() {
                st.steps = st
                    .stage
                    .as_ref()
                    .and_then(|v| v.get("steps"))
                    .and_then(Value::as_u64);
            }
        } else {
            st.status = "changed".into();
        }
    } else if let Some(r) = &record {
        st.status = match r.status {
            JobStatus::Failed => "failed",
            JobStatus::Running => "running",
            JobStatus::Finished | JobStatus::Exported => "not run",
        }
        .into();
    }
    st
}

fn field(stage: Option<&Value>, name: &str) -> Option<f64> {
    stage?.get(name)?.as_f64()
}

fn cell(v: Option<f64>) -> String {
    v.filter(|x| x.is_finite())
        .map_or_else(String::new, |x| format!("{x}"))
}

/// One row of campaign.csv.
#[derive(Debug, Clone, PartialEq)]
pub struct TestRow {
    pub job: String,
    pub density: String,
    pub variant: String,
    pub sigma3: f64,
    pub suction: f64,
    pub status: String,
    /// Values of the stage columns, in their order.
    pub values: [Option<f64>; 11],
}

impl TestRow {
    fn get(&self, column: &str) -> Option<f64> {
        stage_columns()
            .iter()
            .position(|c| *c == column)
            .and_then(|k| self.values[k])
    }
}

fn group_label(density: &str, variant: &str) -> String {
    if variant.is_empty() {
        density.to_string()
    } else {
        format!("{density} ({variant})")
    }
}

/// Build `campaign.csv`, `campaign.json` and `report.html` in a campaign folder (one that `unsatdem
/// campaign` ran or one exported for a cluster, its job folders back in `jobs/`).
pub fn collect(dir: &Path) -> Result<Collected, CampaignError> {
    let plan = PlanFile::read(dir)?;
    let states: Vec<JobState> = (0..plan.jobs.len())
        .map(|k| job_state(dir, &plan, k))
        .collect();
    let mut rows = Vec::new();
    for (k, j) in plan.jobs.iter().enumerate() {
        if j.kind != JobKind::Triaxial {
            continue;
        }
        let st = &states[k];
        let mut values = [None; 11];
        for (i, c) in stage_columns().iter().enumerate() {
            values[i] = field(st.stage.as_ref(), stage_field(c));
        }
        rows.push(TestRow {
            job: j.name.clone(),
            density: j.density.clone(),
            variant: j.variant.clone(),
            sigma3: j.pressure.unwrap_or(f64::NAN),
            suction: j.suction.unwrap_or(f64::NAN),
            status: st.status.clone(),
            values,
        });
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let io = |e: csv::Error| CampaignError::Other(format!("campaign.csv: {e}"));
    w.write_record(COLUMNS).map_err(io)?;
    for r in &rows {
        let mut rec = vec![
            r.job.clone(),
            r.density.clone(),
            cell(Some(r.sigma3)),
            cell(Some(r.suction)),
        ];
        rec.extend(r.values.iter().map(|v| cell(*v)));
        rec.push(r.variant.clone());
        rec.push(r.status.clone());
        w.write_record(&rec).map_err(io)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| CampaignError::Other(format!("campaign.csv: {e}")))?;
    let csv_path = dir.join("campaign.csv");
    write_atomic(&csv_path, &bytes).map_err(CampaignError::io(&csv_path))?;

    // model.md §6 envelopes per density (and variant) at peak and residual states.
    let mut groups: Vec<(String, String)> = Vec::new();
    for r in &rows {
        let g = (r.density.clone(), r.variant.clone());
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    let mut envelopes = Vec::new();
    for (d, v) in &groups {
        for (state, p, q) in [
            ("peak", "p_peak", "peak_q"),
            ("residual", "p_residual", "residual_q"),
        ] {
            let points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| &r.density == d && &r.variant == v)
                .filter_map(|r| Some((r.get(p)?, r.get(q)?)))
                .collect();
            if points.is_empty() {
                continue;
            }
            let fit: EnvelopeFit = fit_envelope(&points);
            envelopes.push(json!({
                "density": d, "variant": v, "label": group_label(d, v), "state": state,
                "points_p_q": points, "fit": fit,
            }));
        }
    }
    let mut z_curves = Vec::new();
    for (d, v) in &groups {
        let mut s3s: Vec<f64> = Vec::new();
        for r in rows.iter().filter(|r| &r.density == d && &r.variant == v) {
            if !s3s.contains(&r.sigma3) {
                s3s.push(r.sigma3);
            }
        }
        for s3 in s3s {
            let mut pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| &r.density == d && &r.variant == v && r.sigma3 == s3)
                .filter_map(|r| Some((r.suction, r.get("z_residual")?)))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            z_curves.push(json!({
                "density": d, "variant": v, "sigma3": s3, "points_suction_z": pts,
            }));
        }
    }
    let chi: Vec<Value> = rows
        .iter()
        .filter(|r| r.status == "finished")
        .map(|r| {
            json!({
                "job": r.job, "density": r.density, "sigma3": r.sigma3, "suction": r.suction,
                "sr_start": r.get("sr_start"), "chi_start": r.get("chi_start"),
                "sr_residual": r.get("sr_residual"), "chi_residual": r.get("chi_residual"),
            })
        })
        .collect();
    let estimated = |k: usize| {
        plan.estimate
            .as_ref()
            .and_then(|e| e.jobs.get(k))
            .filter(|(n, _, _)| *n == plan.jobs[k].name)
            .map(|(_, c, s)| (c.steps, *s))
    };
    let jobs: Vec<Value> = plan
        .jobs
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let st = &states[k];
            let est = estimated(k);
            json!({
                "name": j.name, "kind": j.kind, "parent": j.parent, "density": j.density,
                "variant": j.variant, "pressure": j.pressure, "suction": j.suction,
                "identity": j.identity, "status": st.status, "error": st.error,
                "steps": st.steps, "wall_seconds": st.wall_seconds,
                "estimated_steps": est.map(|e| e.0), "estimated_seconds": est.map(|e| e.1),
            })
        })
        .collect();
    let count = |s: &str| states.iter().filter(|x| x.status == s).count();
    let measured: Vec<(f64, f64)> = (0..plan.jobs.len())
        .filter_map(|k| Some((estimated(k)?.1, states[k].wall_seconds?)))
        .collect();
    let doc = json!({
        "program": "unsatdem",
        "version": crate::VERSION,
        "campaign": plan.campaign,
        "jobs_total": plan.jobs.len(),
        "jobs_finished": count("finished"),
        "jobs_failed": count("failed"),
        "jobs": jobs,
        "envelopes": envelopes,
        "z_against_suction": z_curves,
        "chi_against_sr": chi,
        "desaturation": plan.jobs.iter().filter(|j| j.kind == JobKind::Desaturation).map(|j| json!({
            "job": j.name, "density": j.density, "net_stress": j.pressure,
            "table": format!("jobs/{}/desaturation.csv", j.name),
        })).collect::<Vec<_>>(),
        "estimate": plan.estimate,
        "estimate_check": {
            "jobs_measured": measured.len(),
            "estimated_seconds": measured.iter().map(|m| m.0).sum::<f64>(),
            "wall_seconds": measured.iter().map(|m| m.1).sum::<f64>(),
        },
    });
    let json_path = dir.join("campaign.json");
    let text = serde_json::to_string_pretty(&doc).expect("summary serialises");
    write_atomic(&json_path, text.as_bytes()).map_err(CampaignError::io(&json_path))?;
    let report = crate::output::report::write_report(dir)
        .map_err(|e| CampaignError::Other(format!("report: {e}")))?;
    Ok(Collected {
        rows,
        states,
        csv: csv_path,
        json: json_path,
        report,
    })
}

/// What `collect` wrote.
#[derive(Debug, Clone)]
pub struct Collected {
    pub rows: Vec<TestRow>,
    pub states: Vec<JobState>,
    pub csv: std::path::PathBuf,
    pub json: std::path::PathBuf,
    pub report: std::path::PathBuf,
}
