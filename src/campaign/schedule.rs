//! Running a plan on one machine: a scheduler over the job tree that starts each job when its parent has
//! finished, at most `slots` at a time, each in its own rayon pool so that Σ threads ≤ cores. Jobs run
//! in-process: the results do not depend on the thread count (model.md §2.6), so the pool size is free to
//! follow the load, and a failing job is an error value, not a lost process. A finished job is skipped
//! on a rerun, an interrupted one resumes from its last checkpoint, a failed one is retried (from its
//! checkpoint); a failure skips the jobs below it and nothing else.

use super::CampaignError;
use super::identity::{JobRecord, JobStatus, RECORD, read_record, write_record};
use super::plan::{Job, JobKind, Plan};
use crate::lab::run::{Run, RunError, StopAt, WithProgress};
use crate::lab::setup::initial_world;
use crate::output::lock::DirLock;
use crate::output::run_dir::{CHECKPOINT, RunDir};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Instant;

/// What a job needs before the scheduler starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Finished with the same identity: nothing to do.
    Skip,
    /// Started before (interrupted or failed): continue from its checkpoint.
    Resume,
    /// Run from the start (its folder, if any, is emptied first).
    Fresh,
}

/// How a job ended in this sitting.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Finished in an earlier sitting with the same identity.
    AlreadyDone,
    /// Ran to its end in this sitting.
    Finished {
        /// Wall seconds of this sitting.
        seconds: f64,
        /// Steps of the job since its start.
        steps: u64,
    },
    /// Stopped by an error, in words.
    Failed(String),
    /// Stopped after this step as `Options::abort` asked; its record still says running, as if killed.
    Stopped {
        /// The last step the job ran.
        step: u64,
    },
    /// Not run: a job it branches from failed.
    Skipped(String),
}

impl Outcome {
    /// Whether the jobs below this one may run.
    pub fn ok(&self) -> bool {
        matches!(self, Outcome::AlreadyDone | Outcome::Finished { .. })
    }
}

/// Hooks for a live display; called from the worker threads.
pub trait Observer: Sync {
    /// Job `k` started on `threads` threads, from its checkpoint when `resumed`.
    fn started(&self, _k: usize, _job: &Job, _threads: usize, _resumed: bool) {}
    /// After every check of the stop criteria of a running job.
    fn progress(&self, _k: usize, _job: &Job, _run: &Run, _job_steps: u64) {}
    /// Job `k` ended (or was skipped) with `outcome`.
    fn ended(&self, _k: usize, _job: &Job, _outcome: &Outcome) {}
}

/// Scheduler settings.
#[derive(Debug, Clone)]
pub struct Options {
    /// Jobs at a time.
    pub slots: usize,
    /// Threads in all.
    pub cores: usize,
    /// Testing aid: stop this job, as if killed, when it has run this many of its own steps.
    pub abort: Option<(String, u64)>,
}

/// The folder of job `name` under a campaign folder.
pub fn job_dir(campaign: &Path, name: &str) -> PathBuf {
    campaign.join("jobs").join(name)
}

/// Decide what each job needs, from the records in its folder. A job whose identity changed is refused
/// unless `force` (then it runs again from the start); all such jobs are named at once.
pub fn actions(plan: &Plan, out: &Path, force: bool) -> Result<Vec<Action>, CampaignError> {
    let mut out_actions = Vec::with_capacity(plan.jobs.len());
    let mut conflicts = Vec::new();
    for job in &plan.jobs {
        let dir = job_dir(out, &job.name);
        let empty = std::fs::read_dir(&dir).map_or(true, |mut d| d.next().is_none());
        let action = if empty {
            Action::Fresh
        } else {
            match read_record(&dir) {
                Ok(Some(r)) if r.identity == job.identity => match r.status {
                    JobStatus::Finished => Action::Skip,
                    _ => Action::Resume,
                },
                Ok(Some(r)) => {
                    if !force {
                        conflicts.push(format!(
                            "{} ({} with another scenario or program version: identity {} here, {} now)",
                            job.name,
                            if r.status == JobStatus::Finished {
                                "finished"
                            } else {
                                "started"
                            },
                            r.identity,
                            job.identity
                        ));
                    }
                    Action::Fresh
                }
                Ok(None) | Err(_) => {
                    if !force {
                        conflicts.push(format!(
                            "{} ({} exists without a readable {RECORD})",
                            job.name,
                            dir.display()
                        ));
                    }
                    Action::Fresh
                }
            }
        };
        out_actions.push(action);
    }
    if !conflicts.is_empty() {
        return Err(CampaignError::Conflict(format!(
            "{}: {} job(s) changed since they ran; rerun with --force to run them again: {}",
            out.display(),
            conflicts.len(),
            conflicts.join("; ")
        )));
    }
    Ok(out_actions)
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| format!("{}: {e}", path.display())
}

/// The run of a job from its start: a new sample, or a branch of the parent's final state.
fn fresh_run(plan: &Plan, out: &Path, job: &Job, dir: &Path) -> Result<Run, String> {
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(io_err(dir))?;
    }
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let scenario = job.scenario.clone();
    match job.parent {
        None => {
            let world = initial_world(&scenario, dir).map_err(|e| e.to_string())?;
            Ok(Run::new(scenario, world))
        }
        Some(p) => {
            let pdir = job_dir(out, &plan.jobs[p].name);
            let previous = RunDir::open(&pdir).load().map_err(|e| {
                format!(
                    "sample.from = {:?}: {e}",
                    format!("../{}", plan.jobs[p].name)
                )
            })?;
            if !previous.finished {
                return Err(format!("{}: that run has not finished", pdir.display()));
            }
            Ok(Run::branch(scenario, previous))
        }
    }
}

fn run_job(
    plan: &Plan,
    out: &Path,
    k: usize,
    action: Action,
    threads: usize,
    abort: Option<u64>,
    observer: &dyn Observer,
) -> Result<Outcome, String> {
    let job = &plan.jobs[k];
    let dir = job_dir(out, &job.name);
    let previous = match action {
        Action::Resume => read_record(&dir).ok().flatten(),
        _ => None,
    };
    // A record exists only when resuming (above).
    let resumed = match &previous {
        Some(_) if dir.join(CHECKPOINT).is_file() => match RunDir::open(&dir).load_resumed() {
            Ok(run) if run.scenario.to_toml() == job.toml => Some(run),
            _ => None,
        },
        _ => None,
    };
    let was_resumed = resumed.is_some();
    // Every job folder is locked by the process that writes it (output::lock), as a run folder is.
    let (mut run, mut record, run_dir) = match resumed {
        Some(run) => {
            let run_dir = RunDir::resume(&dir).map_err(|e| e.to_string())?;
            (run, previous.expect("resumed from a record"), run_dir)
        }
        None => {
            let run = fresh_run(plan, out, job, &dir)?;
            let lock = DirLock::acquire(&dir).map_err(|e| e.to_string())?;
            let record = JobRecord::new(plan, job, JobStatus::Running, run.world.step);
            // The record first: a folder without one is not recognised as this job's on a rerun.
            write_record(&dir, &record).map_err(|e| e.to_string())?;
            drop(lock);
            let run_dir = RunDir::create(&dir, &run).map_err(|e| e.to_string())?;
            (run, record, run_dir)
        }
    };
    record.status = JobStatus::Running;
    record.error = None;
    record.threads = Some(threads);
    record.sittings += 1;
    write_record(&dir, &record).map_err(|e| e.to_string())?;
    observer.started(k, job, threads, was_resumed);
    let started = Instant::now();
    let start_step = record.start_step;
    let mut io = StopAt {
        io: WithProgress {
            io: run_dir,
            on_progress: |r: &Run| observer.progress(k, job, r, r.world.step - start_step),
        },
        step: abort.map_or(u64::MAX, |a| start_step + a),
    };
    let result = if run.finished {
        Ok(())
    } else {
        run.run_to_end(&mut io)
    };
    let seconds = started.elapsed().as_secs_f64();
    record.wall_seconds += seconds;
    match result {
        Ok(()) => {
            let steps = run.world.step - record.start_step;
            record.status = JobStatus::Finished;
            record.steps = Some(steps);
            write_record(&dir, &record).map_err(|e| e.to_string())?;
            Ok(Outcome::Finished { seconds, steps })
        }
        Err(RunError::Stopped { step }) => Ok(Outcome::Stopped { step }),
        Err(e) => {
            let msg = format!("{e}");
            record.status = JobStatus::Failed;
            record.error = Some(msg.clone());
            let _ = write_record(&dir, &record);
            Err(msg)
        }
    }
}

fn panic_text(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into())
}

/// One job on its own pool of `threads` threads.
fn execute(
    plan: &Plan,
    out: &Path,
    k: usize,
    action: Action,
    threads: usize,
    abort: Option<u64>,
    observer: &dyn Observer,
) -> Outcome {
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(e) => return Outcome::Failed(format!("thread pool: {e}")),
    };
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        pool.install(|| run_job(plan, out, k, action, threads, abort, observer))
    }));
    match r {
        Ok(Ok(o)) => o,
        Ok(Err(e)) => Outcome::Failed(e),
        Err(p) => {
            let msg = format!("panicked: {}", panic_text(p));
            let dir = job_dir(out, &plan.jobs[k].name);
            if let Ok(Some(mut rec)) = read_record(&dir) {
                rec.status = JobStatus::Failed;
                rec.error = Some(msg.clone());
                let _ = write_record(&dir, &rec);
            }
            Outcome::Failed(msg)
        }
    }
}

/// Where a job stands in the scheduler.
#[derive(Clone, PartialEq)]
enum Progress {
    Waiting,
    /// Running on this many threads.
    Running(usize),
    Done(Outcome),
}

/// The waiting jobs whose parent finished well, longest remaining chain first (by `rank`).
fn ready_jobs(plan: &Plan, progress: &[Progress], rank: &[f64]) -> Vec<usize> {
    let mut ready: Vec<usize> = (0..progress.len())
        .filter(|&k| {
            progress[k] == Progress::Waiting
                && plan.jobs[k]
                    .parent
                    .is_none_or(|p| matches!(&progress[p], Progress::Done(o) if o.ok()))
        })
        .collect();
    ready.sort_by(|&a, &b| rank[b].total_cmp(&rank[a]).then(a.cmp(&b)));
    ready
}

/// The ready jobs that start now, with their threads: at most `open` jobs, sharing the `free` cores
/// among the jobs that can start (results do not depend on it).
fn assign_threads(ready: &[usize], mut free: usize, mut open: usize) -> Vec<(usize, usize)> {
    let mut starts = Vec::new();
    let mut left = ready.len();
    for &k in ready {
        if open == 0 || free == 0 {
            break;
        }
        let threads = (free / open.min(left)).max(1);
        free -= threads;
        open -= 1;
        left -= 1;
        starts.push((k, threads));
    }
    starts
}

/// Mark the waiting jobs below failed job `k` as skipped.
fn skip_descendants(plan: &Plan, k: usize, progress: &mut [Progress], observer: &dyn Observer) {
    for d in plan.descendants(k) {
        if progress[d] == Progress::Waiting {
            let o = Outcome::Skipped(format!("{} failed", plan.jobs[k].name));
            observer.ended(d, &plan.jobs[d], &o);
            progress[d] = Progress::Done(o);
        }
    }
}

/// Lock campaign folder `out` (created if needed) for this process while it runs jobs there: a second
/// campaign on the same folder is refused with the PID of the first (output::lock).
pub fn lock(out: &Path) -> Result<DirLock, CampaignError> {
    std::fs::create_dir_all(out).map_err(CampaignError::io(out))?;
    DirLock::acquire(out).map_err(|e| match e {
        crate::output::lock::LockError::Held { .. } => CampaignError::Conflict(e.to_string()),
        crate::output::lock::LockError::Io { dir, error } => CampaignError::Io {
            path: dir,
            source: error,
        },
    })
}

/// Run the jobs that need it, in dependency order, longest remaining chain first (by `rank`).
pub fn run_plan(
    plan: &Plan,
    out: &Path,
    actions: &[Action],
    rank: &[f64],
    opts: &Options,
    observer: &dyn Observer,
) -> Vec<Outcome> {
    let n = plan.jobs.len();
    let slots = opts.slots.max(1);
    let cores = opts.cores.max(1);
    let mut progress: Vec<Progress> = vec![Progress::Waiting; n];
    for k in 0..n {
        if actions[k] == Action::Skip {
            progress[k] = Progress::Done(Outcome::AlreadyDone);
            observer.ended(k, &plan.jobs[k], &Outcome::AlreadyDone);
        }
    }
    let (tx, rx) = mpsc::channel::<(usize, Outcome)>();
    std::thread::scope(|scope| {
        loop {
            let running: Vec<usize> = (0..n)
                .filter(|&k| matches!(progress[k], Progress::Running(_)))
                .collect();
            let busy: usize = running
                .iter()
                .map(|&k| match progress[k] {
                    Progress::Running(t) => t,
                    _ => 0,
                })
                .sum();
            let ready = ready_jobs(plan, &progress, rank);
            let free = cores.saturating_sub(busy);
            let open = slots.saturating_sub(running.len());
            for (k, threads) in assign_threads(&ready, free, open) {
                progress[k] = Progress::Running(threads);
                let tx = tx.clone();
                let abort = opts
                    .abort
                    .as_ref()
                    .filter(|(name, _)| *name == plan.jobs[k].name)
                    .map(|(_, s)| *s);
                let action = actions[k];
                scope.spawn(move || {
                    let o = execute(plan, out, k, action, threads, abort, observer);
                    let _ = tx.send((k, o));
                });
            }
            if !progress.iter().any(|s| matches!(s, Progress::Running(_))) {
                break;
            }
            let Ok((k, outcome)) = rx.recv() else {
                break;
            };
            observer.ended(k, &plan.jobs[k], &outcome);
            if !outcome.ok() {
                skip_descendants(plan, k, &mut progress, observer);
            }
            progress[k] = Progress::Done(outcome);
        }
    });
    progress
        .into_iter()
        .map(|s| match s {
            Progress::Done(o) => o,
            _ => Outcome::Skipped("not started".into()),
        })
        .collect()
}

/// Counts of a plan's jobs by kind, for messages.
pub fn describe(plan: &Plan) -> String {
    let count = |k: JobKind| plan.jobs.iter().filter(|j| j.kind == k).count();
    let mut parts = vec![
        format!("{} preparation(s)", count(JobKind::Prepare)),
        format!("{} consolidation(s)", count(JobKind::Consolidate)),
        format!("{} triaxial test(s)", count(JobKind::Triaxial)),
    ];
    let d = count(JobKind::Desaturation);
    if d > 0 {
        parts.push(format!("{d} desaturation test(s)"));
    }
    format!("{} jobs: {}", plan.jobs.len(), parts.join(", "))
}
