//! `campaign`: a campaign file's jobs run in a folder and collected, as `unsatdem campaign FILE --out DIR`
//! does (without its live display), or only estimated (`--estimate`).

use crate::input_error;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use unsatdem::campaign::{self as c, Action, CampaignError, Observer, Options, Outcome, Plan};

/// The display of `unsatdem campaign` has no counterpart here: the jobs run silently.
struct Quiet;
impl Observer for Quiet {}

/// A campaign refusal as an `InputError`, any other failure as an `OSError`.
fn lift(py: Python<'_>, e: CampaignError) -> PyErr {
    if e.is_input_error() {
        input_error(py, None, e.to_string())
    } else {
        pyo3::exceptions::PyOSError::new_err(e.to_string())
    }
}

/// The estimate of `unsatdem campaign --estimate` as JSON text.
fn estimate_json(plan: &Plan, est: &c::Estimate) -> String {
    let jobs: Vec<_> = est
        .jobs
        .iter()
        .map(|(name, cost, secs)| serde_json::json!({"name": name, "steps": cost.steps, "seconds": secs}))
        .collect();
    serde_json::json!({
        "name": plan.name,
        "description": c::describe(plan),
        "particle_steps": est.particle_steps,
        "serial_seconds": est.serial_seconds,
        "projected_seconds": est.projected_seconds,
        "slots": est.slots,
        "jobs": jobs,
    })
    .to_string()
}

/// Run the jobs of `plan` that need it in `out` and collect (the steps of `unsatdem campaign`'s run).
fn run_jobs(
    file: &Path,
    plan: &Plan,
    out: &Path,
    force: bool,
    cores: usize,
    slots: usize,
) -> Result<Vec<String>, CampaignError> {
    let per_job = (cores / slots).max(1);
    let _lock = c::lock(out)?;
    let actions = c::actions(plan, out, force)?;
    if actions.iter().all(|a| *a == Action::Skip) {
        if !out.join("campaign.csv").is_file() {
            c::collect(out)?;
        }
        return Ok(Vec::new());
    }
    let cal = c::calibrate(&plan.jobs[0].scenario, per_job)?;
    let est = c::estimate(plan, Some(cal), slots);
    std::fs::create_dir_all(out).map_err(CampaignError::io(out))?;
    let text = std::fs::read(file).map_err(CampaignError::io(file))?;
    let copy = out.join("campaign.toml");
    unsatdem::atomic::write_atomic(&copy, &text).map_err(CampaignError::io(&copy))?;
    c::PlanFile::new(plan, Some(est.clone())).write(out)?;
    let secs: Vec<f64> = est.jobs.iter().map(|j| j.2).collect();
    let rank = c::critical_paths(plan, &secs);
    let opts = Options {
        slots,
        cores,
        abort: None,
    };
    let outcomes = c::run_plan(plan, out, &actions, &rank, &opts, &Quiet);
    c::collect(out)?;
    Ok(outcomes
        .iter()
        .zip(&plan.jobs)
        .filter_map(|(o, j)| match o {
            Outcome::Failed(e) => Some(format!("{}: {e}", j.name)),
            Outcome::Skipped(e) => Some(format!("{}: skipped ({e})", j.name)),
            _ => None,
        })
        .collect())
}

/// Run (or with `estimate`, only estimate) campaign `file` in folder `out`: returns the estimate as JSON
/// text, or the list of jobs that did not finish.
#[pyfunction]
#[pyo3(signature = (file, out, jobs, estimate, force, threads))]
pub fn campaign(
    py: Python<'_>,
    file: PathBuf,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    estimate: bool,
    force: bool,
    threads: Option<usize>,
) -> PyResult<(Option<String>, Vec<String>)> {
    let cores = threads.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    let (_, plan) = py.detach(|| c::load_plan(&file)).map_err(|e| lift(py, e))?;
    let slots = jobs.unwrap_or(cores);
    if slots == 0 {
        return Err(crate::refused(py, "jobs", 0, "must be at least 1"));
    }
    if estimate {
        let per_job = (cores / slots).max(1);
        let est = py
            .detach(|| c::calibrate(&plan.jobs[0].scenario, per_job))
            .map(|cal| c::estimate(&plan, Some(cal), slots))
            .map_err(|e| lift(py, e))?;
        return Ok((Some(estimate_json(&plan, &est)), Vec::new()));
    }
    let Some(out) = out else {
        return Err(crate::refused(
            py,
            "out",
            "None",
            "a folder is needed to run a campaign",
        ));
    };
    let failed = py
        .detach(|| run_jobs(&file, &plan, &out, force, cores, slots))
        .map_err(|e| lift(py, e))?;
    Ok((None, failed))
}
