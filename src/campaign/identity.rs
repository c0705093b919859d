//! Job identity (model.md §5.6): a hash of the program version, the resolved scenario and the parent job's
//! identity (a branched job's result depends on its parent's state, which `sample.from` only names), and
//! the record `job.json` that carries it in the job folder.

use super::CampaignError;
use super::plan::{Job, JobKind, Plan};
use crate::atomic::write_atomic;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name of the job record in a job folder.
pub const RECORD: &str = "job.json";

/// FNV-1a, 128 bits: stable across releases and platforms (unlike std's hasher); collisions between the
/// few hundred scenarios of a campaign are not a concern.
pub fn fnv1a128(bytes: &[u8]) -> u128 {
    let mut h: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    for &b in bytes {
        h ^= b as u128;
        h = h.wrapping_mul(0x0000_0000_0100_0000_0000_0000_0000_013b);
    }
    h
}

/// The identity of a job: 32 hex digits.
pub fn job_identity(version: &str, resolved_toml: &str, parent: Option<&str>) -> String {
    let text = format!(
        "unsatdem {version}\nparent {}\n{resolved_toml}",
        parent.unwrap_or("-")
    );
    format!("{:032x}", fnv1a128(text.as_bytes()))
}

/// Where a job stands, as its `job.json` records it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JobStatus {
    /// Written by an export: the job has not run here.
    Exported,
    /// Started and not finished (running, or interrupted).
    Running,
    /// Finished: its results are complete.
    Finished,
    /// Stopped by an error (see `error`).
    Failed,
}

/// `job.json`: what a job is and how it went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JobRecord {
    /// Job name (its folder under `jobs/`).
    pub job: String,
    /// Stage kind of its one stage.
    pub kind: JobKind,
    /// Identity of the job (plan.rs: `Job::identity`).
    pub identity: String,
    /// Program version that wrote the record.
    pub version: String,
    /// Name of the job it branches from.
    pub parent: Option<String>,
    /// Identity of that job.
    pub parent_identity: Option<String>,
    /// How the job went.
    pub status: JobStatus,
    /// Why the job failed, if it did.
    #[serde(default)]
    pub error: Option<String>,
    /// Threads of its last sitting.
    #[serde(default)]
    pub threads: Option<usize>,
    /// Wall-clock seconds over all sittings (timing, not reproducible).
    #[serde(default)]
    pub wall_seconds: f64,
    /// DEM steps this job ran (its own, not its parent's).
    #[serde(default)]
    pub steps: Option<u64>,
    /// Sittings: 1 for an uninterrupted job.
    #[serde(default)]
    pub sittings: u32,
    /// World step at which the job began (its parent's last step; 0 for a preparation).
    #[serde(default)]
    pub start_step: u64,
}

impl JobRecord {
    /// The record of job `job` of `plan` before it has run: status `status`, no sittings yet, beginning at
    /// world step `start_step`.
    pub fn new(plan: &Plan, job: &Job, status: JobStatus, start_step: u64) -> Self {
        Self {
            job: job.name.clone(),
            kind: job.kind,
            identity: job.identity.clone(),
            version: crate::VERSION.to_string(),
            parent: job.parent.map(|p| plan.jobs[p].name.clone()),
            parent_identity: job.parent.map(|p| plan.jobs[p].identity.clone()),
            status,
            error: None,
            threads: None,
            wall_seconds: 0.0,
            steps: None,
            sittings: 0,
            start_step,
        }
    }
}

/// The record in a job folder; `None` where the folder has none.
pub fn read_record(dir: &Path) -> Result<Option<JobRecord>, CampaignError> {
    let path = dir.join(RECORD);
    if !path.is_file() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(CampaignError::io(&path))?;
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| CampaignError::Other(format!("{}: {e}", path.display())))
}

/// Write a job folder's record atomically.
pub fn write_record(dir: &Path, r: &JobRecord) -> Result<(), CampaignError> {
    let path = dir.join(RECORD);
    let text = serde_json::to_string_pretty(r).expect("record serialises");
    write_atomic(&path, text.as_bytes()).map_err(CampaignError::io(&path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_reference_values_and_identity_depends_on_every_input() {
        // Published FNV-1a 128 test vectors.
        assert_eq!(fnv1a128(b""), 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d);
        assert_eq!(fnv1a128(b"a"), 0xd228_cb69_6f1a_8caf_7891_2b70_4e4a_8964);
        let a = job_identity("1", "x = 1\n", None);
        assert_ne!(a, job_identity("2", "x = 1\n", None));
        assert_ne!(a, job_identity("1", "x = 2\n", None));
        assert_ne!(a, job_identity("1", "x = 1\n", Some("p")));
        assert_eq!(a.len(), 32);
    }

    #[test]
    fn a_run_folder_knows_the_files_a_job_folder_starts_with() {
        // A job folder holding only these is taken as empty by `start_run`.
        let job_files = crate::output::run_dir::JOB_FILES;
        assert!(job_files.contains(&RECORD) && job_files.contains(&super::super::JOB_SCENARIO));
    }
}
