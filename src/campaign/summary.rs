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
use crate::table::{TableWriter, plain_if_finite};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use std::path::Path;

/// File name of the job tree in a campaign folder.
pub const PLAN: &str = "plan.json";

/// A job as `plan.json` lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannedJob {
    /// Job name.
    pub name: String,
    /// The one stage it runs.
    pub kind: JobKind,
    /// Depth in the job tree (1, 2, 3).
    pub level: usize,
    /// Name of the job it branches from.
    pub parent: Option<String>,
    /// Density preset of its sample.
    pub density: String,
    /// Tags of the extra matrix axes.
    pub variant: String,
    /// Consolidation pressure, σ3, or net stress (Pa).
    pub pressure: Option<f64>,
    /// Suction of a triaxial test (Pa).
    pub suction: Option<f64>,
    /// Identity of the job.
    pub identity: String,
    /// Its seed on the replicate axis `sample.seed` (model.md §5.6), where the campaign has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replicate: Option<String>,
    /// With a replicate: the tags of the other extra axes, the matrix cell its replicates share.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell: Option<String>,
}

/// `plan.json`: the job tree and its estimate, written before any job runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    /// Campaign name.
    pub campaign: String,
    /// Program version that planned it.
    pub version: String,
    /// The campaign file.
    pub origin: String,
    /// The jobs, parents before children.
    pub jobs: Vec<PlannedJob>,
    /// The cost estimate, where one was made.
    pub estimate: Option<Estimate>,
}

impl PlanFile {
    /// The file of a plan.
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
                    replicate: j.replicate.clone(),
                    cell: j.replicate.as_ref().map(|_| j.cell.clone()),
                })
                .collect(),
            estimate,
        }
    }

    /// Write `dir/plan.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), CampaignError> {
        let path = dir.join(PLAN);
        let text = serde_json::to_string_pretty(self).expect("plan serialises");
        write_atomic(&path, text.as_bytes()).map_err(CampaignError::io(&path))
    }

    /// Read `dir/plan.json`.
    pub fn read(dir: &Path) -> Result<PlanFile, CampaignError> {
        let path = dir.join(PLAN);
        // A folder without a readable plan is no campaign folder: the user named the wrong one.
        let text = std::fs::read_to_string(&path).map_err(|e| CampaignError::Invalid {
            origin: dir.display().to_string(),
            message: format!(
                "not a campaign folder: looked for {} ({e}); give the --out folder of `unsatdem campaign`",
                path.display()
            ),
        })?;
        serde_json::from_str(&text).map_err(|e| CampaignError::Invalid {
            origin: path.display().to_string(),
            message: e.to_string(),
        })
    }
}

/// How a job stands, from its folder.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JobState {
    /// Job name.
    pub name: String,
    /// `finished`, `failed`, `running` (interrupted), `not run`, or `changed` (its folder holds another
    /// scenario or program version than the plan).
    pub status: String,
    /// Why it failed, if it did.
    pub error: Option<String>,
    /// Wall seconds over all its sittings, where known.
    pub wall_seconds: Option<f64>,
    /// Steps it ran, where known.
    pub steps: Option<u64>,
    /// The summary of its stage, when finished.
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
    let scenario = Scenario::from_resolved(&text, "scenario.toml").ok()?;
    Some(job_identity(version, &scenario.to_toml(), parent_identity))
}

/// How job `k` of a plan stands, from its folder under `dir`.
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

/// One row of campaign.csv (SI units): its fields are the columns, in order, as the report reads them.
/// The values from `e0` to `sr_residual` are those of the triaxial stage's summary (model.md §6); a
/// missing or non-finite number is an empty cell.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct TestRow {
    /// Job name.
    pub job: String,
    /// Density preset of its sample.
    pub density: String,
    /// Cell pressure σ3 (Pa).
    #[serde(serialize_with = "plain_if_finite")]
    pub sigma3: f64,
    /// Matric suction (Pa).
    #[serde(serialize_with = "plain_if_finite")]
    pub suction: f64,
    /// Void ratio at the start of shear.
    #[serde(serialize_with = "plain_if_finite")]
    pub e0: Option<f64>,
    /// Deviatoric stress q at the peak (Pa).
    #[serde(serialize_with = "plain_if_finite")]
    pub peak_q: Option<f64>,
    /// Axial strain at the peak.
    #[serde(serialize_with = "plain_if_finite")]
    pub peak_axial_strain: Option<f64>,
    /// q at the residual state (Pa).
    #[serde(serialize_with = "plain_if_finite")]
    pub residual_q: Option<f64>,
    /// Mean stress p at the peak (Pa).
    #[serde(serialize_with = "plain_if_finite")]
    pub p_peak: Option<f64>,
    /// p at the residual state (Pa).
    #[serde(serialize_with = "plain_if_finite")]
    pub p_residual: Option<f64>,
    /// Coordination number Z at the residual state.
    #[serde(serialize_with = "plain_if_finite")]
    pub z_residual: Option<f64>,
    /// χ at the start of shear.
    #[serde(serialize_with = "plain_if_finite")]
    pub chi_start: Option<f64>,
    /// Degree of saturation Sr at the start of shear.
    #[serde(serialize_with = "plain_if_finite")]
    pub sr_start: Option<f64>,
    /// χ at the residual state.
    #[serde(serialize_with = "plain_if_finite")]
    pub chi_residual: Option<f64>,
    /// Sr at the residual state.
    #[serde(serialize_with = "plain_if_finite")]
    pub sr_residual: Option<f64>,
    /// Tags of the extra matrix axes.
    pub variant: String,
    /// How the job stands (`JobState::status`).
    pub status: String,
    /// q at the final strain (Pa).
    #[serde(serialize_with = "plain_if_finite")]
    pub final_q: Option<f64>,
    /// Volumetric strain at the final strain.
    #[serde(serialize_with = "plain_if_finite")]
    pub final_volumetric_strain: Option<f64>,
    /// Coordination number Z at the peak.
    #[serde(serialize_with = "plain_if_finite")]
    pub z_peak: Option<f64>,
    /// χ at the peak.
    #[serde(serialize_with = "plain_if_finite")]
    pub chi_peak: Option<f64>,
    /// Its seed on the replicate axis `sample.seed`, where the campaign has one.
    pub replicate: String,
}

impl TestRow {
    /// The row of a triaxial job: its plan entry and the last stage of its summary.
    fn new(job: &PlannedJob, state: &JobState) -> Self {
        let stage = |name: &str| field(state.stage.as_ref(), name);
        TestRow {
            job: job.name.clone(),
            density: job.density.clone(),
            sigma3: job.pressure.unwrap_or(f64::NAN),
            suction: job.suction.unwrap_or(f64::NAN),
            e0: stage("void_ratio_start_of_shear"),
            peak_q: stage("peak_q"),
            peak_axial_strain: stage("peak_axial_strain"),
            residual_q: stage("residual_q"),
            p_peak: stage("p_peak"),
            p_residual: stage("p_residual"),
            z_residual: stage("z_residual"),
            chi_start: stage("chi_start"),
            sr_start: stage("sr_start"),
            chi_residual: stage("chi_residual"),
            sr_residual: stage("sr_residual"),
            variant: job.variant.clone(),
            status: state.status.clone(),
            final_q: stage("final_q"),
            final_volumetric_strain: stage("final_volumetric_strain"),
            z_peak: stage("z_peak"),
            chi_peak: stage("chi_peak"),
            replicate: job.replicate.clone().unwrap_or_default(),
        }
    }

    /// (p, q) at the peak state, where both exist.
    fn peak(&self) -> Option<(f64, f64)> {
        self.p_peak.zip(self.peak_q)
    }

    /// (p, q) at the residual state, where both exist.
    fn residual(&self) -> Option<(f64, f64)> {
        self.p_residual.zip(self.residual_q)
    }
}

fn group_label(density: &str, variant: &str) -> String {
    if variant.is_empty() {
        density.to_string()
    } else {
        format!("{density} ({variant})")
    }
}

/// The bytes of campaign.csv: the header of [`TestRow`]'s columns, one line per test.
fn campaign_csv(rows: &[TestRow]) -> Result<Vec<u8>, CampaignError> {
    let io = |e: std::io::Error| CampaignError::Other(format!("campaign.csv: {e}"));
    let mut table = TableWriter::new(Vec::new()).map_err(io)?;
    for r in rows {
        table.row(r).map_err(|e| io(e.into()))?;
    }
    table.finish().map_err(io)
}

/// The (density, variant) groups of the rows, in row order.
fn groups(rows: &[TestRow]) -> Vec<(String, String)> {
    let mut groups: Vec<(String, String)> = Vec::new();
    for r in rows {
        let g = (r.density.clone(), r.variant.clone());
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    groups
}

/// model.md §6 envelopes per density (and variant) at peak and residual states.
fn envelopes(rows: &[TestRow], groups: &[(String, String)]) -> Vec<Value> {
    let mut envelopes = Vec::new();
    for (d, v) in groups {
        for (state, p_q) in [
            ("peak", TestRow::peak as fn(&TestRow) -> _),
            ("residual", TestRow::residual),
        ] {
            let points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| &r.density == d && &r.variant == v)
                .filter_map(p_q)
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
    envelopes
}

/// Z at the residual state against suction, per group and σ3, by increasing suction.
fn z_curves(rows: &[TestRow], groups: &[(String, String)]) -> Vec<Value> {
    let mut z_curves = Vec::new();
    for (d, v) in groups {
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
                .filter_map(|r| Some((r.suction, r.z_residual?)))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            z_curves.push(json!({
                "density": d, "variant": v, "sigma3": s3, "points_suction_z": pts,
            }));
        }
    }
    z_curves
}

/// χ against Sr at the start of shear and at the residual state, per finished test.
fn chi_points(rows: &[TestRow]) -> Vec<Value> {
    rows.iter()
        .filter(|r| r.status == "finished")
        .map(|r| {
            json!({
                "job": r.job, "density": r.density, "sigma3": r.sigma3, "suction": r.suction,
                "sr_start": r.sr_start, "chi_start": r.chi_start,
                "sr_residual": r.sr_residual, "chi_residual": r.chi_residual,
            })
        })
        .collect()
}

/// The estimate of job `k` (steps, seconds), where the plan holds one for it.
fn estimated(plan: &PlanFile, k: usize) -> Option<(f64, f64)> {
    plan.estimate
        .as_ref()
        .and_then(|e| e.jobs.get(k))
        .filter(|(n, _, _)| *n == plan.jobs[k].name)
        .map(|(_, c, s)| (c.steps, *s))
}

/// Each job of the plan with its state and estimate, for campaign.json.
fn job_entries(plan: &PlanFile, states: &[JobState]) -> Vec<Value> {
    plan.jobs
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let st = &states[k];
            let est = estimated(plan, k);
            json!({
                "name": j.name, "kind": j.kind, "parent": j.parent, "density": j.density,
                "variant": j.variant, "pressure": j.pressure, "suction": j.suction,
                "identity": j.identity, "status": st.status, "error": st.error,
                "steps": st.steps, "wall_seconds": st.wall_seconds,
                "estimated_steps": est.map(|e| e.0), "estimated_seconds": est.map(|e| e.1),
            })
        })
        .collect()
}

/// Build `campaign.csv`, `campaign.json` and `report.html` in a campaign folder (one that `unsatdem
/// campaign` ran or one exported for a cluster, its job folders back in `jobs/`).
pub fn collect(dir: &Path) -> Result<Collected, CampaignError> {
    let plan = PlanFile::read(dir)?;
    let states: Vec<JobState> = (0..plan.jobs.len())
        .map(|k| job_state(dir, &plan, k))
        .collect();
    let rows: Vec<TestRow> = plan
        .jobs
        .iter()
        .zip(&states)
        .filter(|(j, _)| j.kind == JobKind::Triaxial)
        .map(|(j, st)| TestRow::new(j, st))
        .collect();
    let bytes = campaign_csv(&rows)?;
    let csv_path = dir.join("campaign.csv");
    write_atomic(&csv_path, &bytes).map_err(CampaignError::io(&csv_path))?;

    let cell_tags: Vec<String> = plan
        .jobs
        .iter()
        .filter(|j| j.kind == JobKind::Triaxial)
        .map(|j| j.cell.clone().unwrap_or_default())
        .collect();
    let replicated = rows.iter().any(|r| !r.replicate.is_empty());
    let stats_path = dir.join("campaign-stats.csv");
    if replicated {
        let text = crate::table::table_string(super::stats::cell_stats(&rows, &cell_tags))
            .map_err(|e| CampaignError::Other(format!("campaign-stats.csv: {e}")))?;
        write_atomic(&stats_path, text.as_bytes()).map_err(CampaignError::io(&stats_path))?;
    }
    let groups = groups(&rows);
    let envelopes = envelopes(&rows, &groups);
    let z_curves = z_curves(&rows, &groups);
    let chi = chi_points(&rows);
    let jobs = job_entries(&plan, &states);
    let count = |s: &str| states.iter().filter(|x| x.status == s).count();
    let measured: Vec<(f64, f64)> = (0..plan.jobs.len())
        .filter_map(|k| Some((estimated(&plan, k)?.1, states[k].wall_seconds?)))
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
    let mut doc = doc;
    if replicated {
        doc["envelope_replicates"] =
            Value::Array(super::stats::envelope_intervals(&rows, &cell_tags));
    }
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
    /// One row per triaxial test.
    pub rows: Vec<TestRow>,
    /// The state of every job.
    pub states: Vec<JobState>,
    /// Path of campaign.csv.
    pub csv: std::path::PathBuf,
    /// Path of campaign.json.
    pub json: std::path::PathBuf,
    /// Path of report.html.
    pub report: std::path::PathBuf,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn campaign_csv_bytes() {
        let rows = [
            TestRow {
                job: "tx_dense_s0".into(),
                density: "dense".into(),
                variant: String::new(),
                sigma3: 20e3,
                suction: 0.0,
                status: "finished".into(),
                e0: Some(0.6),
                peak_q: Some(123456.75),
                peak_axial_strain: Some(1e-5),
                p_peak: Some(1e20),
                z_residual: Some(f64::NAN),
                chi_start: Some(f64::INFINITY),
                sr_residual: Some(1.0),
                ..TestRow::default()
            },
            TestRow {
                job: "tx, \"quoted\"".into(),
                density: "loose".into(),
                variant: "mu=0.5".into(),
                sigma3: f64::NAN,
                suction: 1.0 / 3.0,
                status: "not run".into(),
                ..TestRow::default()
            },
        ];
        let bytes = campaign_csv(&rows).unwrap();
        assert_eq!(
            String::from_utf8(bytes).unwrap(),
            "job,density,sigma3,suction,e0,peak_q,peak_axial_strain,residual_q,p_peak,p_residual,\
             z_residual,chi_start,sr_start,chi_residual,sr_residual,variant,status,final_q,\
             final_volumetric_strain,z_peak,chi_peak,replicate\n\
             tx_dense_s0,dense,20000,0,0.6,123456.75,0.00001,,100000000000000000000,,,,,,1,,finished,,,,,\n\
             \"tx, \"\"quoted\"\"\",loose,,0.3333333333333333,,,,,,,,,,,,mu=0.5,not run,,,,,\n"
        );
    }
}
