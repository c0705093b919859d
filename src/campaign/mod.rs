//! Campaigns (model.md §5.6): a matrix of laboratory tests — sample densities × confining stresses × suctions ×
//! any other scenario field — run as a tree of one-stage jobs over shared work (each density prepared once,
//! consolidated once per pressure, each test branching from its consolidation with `sample.from`), on one
//! machine (`run_plan`, parallel and resumable) or as Slurm job arrays (`export_slurm`), and summarised
//! from the job folders (`collect`). See docs/campaign.md.

mod estimate;
mod identity;
mod plan;
mod schedule;
mod slurm;
mod spec;
pub mod stats;
mod summary;
mod toml_path;

pub use estimate::{
    Calibration, Estimate, JobCost, calibrate, critical_paths, estimate, job_cost, makespan,
};
pub use identity::{JobRecord, JobStatus, RECORD, fnv1a128, job_identity, read_record};
pub use plan::{Job, JobKind, Plan, kpa};
pub use schedule::{
    Action, Observer, Options, Outcome, actions, describe, job_dir, lock, run_plan,
};
pub use slurm::{JOB_SCENARIO, SCRIPT, export_slurm, script, slurm_time};
pub use spec::{Axis, CampaignSpec, DesatSpec, Level, Matrix, Templates};
pub use summary::{Collected, JobState, PLAN, PlanFile, PlannedJob, TestRow, collect};

use std::path::PathBuf;

/// Why a campaign cannot be planned, run or collected.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// A bad campaign file (refused before any job starts).
    #[error("{origin}: {message}")]
    Invalid {
        /// The file (or the part of it) at fault.
        origin: String,
        /// What is wrong, naming the key as written.
        message: String,
    },
    /// Job folders that hold another scenario's results (refused without --force).
    #[error("{0}")]
    Conflict(String),
    /// A file or folder that could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The error of the operating system.
        source: std::io::Error,
    },
    /// Any other failure, in words.
    #[error("{0}")]
    Other(String),
}

impl CampaignError {
    /// True when the input is at fault (exit code 2), not the machine.
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            CampaignError::Invalid { .. } | CampaignError::Conflict(_)
        )
    }

    /// For `map_err`: an I/O error on `path`.
    pub fn io(path: &std::path::Path) -> impl Fn(std::io::Error) -> CampaignError + '_ {
        move |source| CampaignError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// Read a campaign file and expand it into its checked jobs.
pub fn load_plan(path: &std::path::Path) -> Result<(CampaignSpec, Plan), CampaignError> {
    let spec = CampaignSpec::load(path)?;
    let plan = Plan::new(&spec)?;
    Ok((spec, plan))
}
