//! `unsatdem campaign FILE --out DIR [--jobs N] [--force] [--estimate]`, `unsatdem campaign FILE
//! --export slurm DIR`, `unsatdem campaign --collect DIR` (model.md §5.6; docs/campaign.md).

use super::refuse;
use anyhow::{Context, Result, bail};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use unsatdem::campaign::{
    self as campaign, Action, CampaignError, Collected, Estimate, Job, Observer, Options, Outcome,
    Plan,
};
use unsatdem::lab::Run;

#[derive(clap::Args)]
pub struct Args {
    /// Campaign file (TOML); not with --collect.
    pub campaign: Option<PathBuf>,
    /// Campaign folder (created): plan.json, jobs/<job>/, campaign.csv, campaign.json, report.html.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Jobs at a time (default: one per core); each gets cores/jobs threads or more while fewer run.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run again the jobs whose scenario or program version changed since they ran.
    #[arg(long)]
    pub force: bool,
    /// Print the jobs and the estimated cost, run nothing.
    #[arg(long)]
    pub estimate: bool,
    /// `--export slurm DIR`: one scenario per job and a Slurm job-array script, run nothing.
    #[arg(long, num_args = 2, value_names = ["KIND", "DIR"])]
    pub export: Option<Vec<String>>,
    /// Build the summary and report of a campaign folder from its finished job folders.
    #[arg(long, value_name = "DIR")]
    pub collect: Option<PathBuf>,
    /// Testing aid: exit abruptly when this job has run --abort-at-step of its own steps.
    #[arg(long, hide = true)]
    pub abort_job: Option<String>,
    #[arg(long, hide = true, requires = "abort_job")]
    pub abort_at_step: Option<u64>,
}

fn lift(e: CampaignError) -> anyhow::Error {
    if e.is_input_error() {
        refuse(e)
    } else {
        anyhow::Error::new(e)
    }
}

fn hours(s: f64) -> String {
    if s < 60.0 {
        format!("{s:.0} s")
    } else if s < 3600.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

pub fn run(a: Args, threads: Option<usize>) -> Result<()> {
    let cores = threads.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    if let Some(dir) = &a.collect {
        if a.campaign.is_some() || a.out.is_some() || a.export.is_some() {
            return Err(refuse(
                "--collect DIR: takes no campaign file, --out or --export",
            ));
        }
        return collect(dir);
    }
    let Some(file) = a.campaign.clone() else {
        return Err(refuse("a campaign file is needed (or --collect DIR)"));
    };
    let (_, plan) = campaign::load_plan(&file).map_err(lift)?;
    let slots = a.jobs.unwrap_or(cores);
    if slots == 0 {
        return Err(refuse("--jobs 0: must be at least 1"));
    }
    if let Some(job) = &a.abort_job
        && plan.index(job).is_none()
    {
        return Err(refuse(format!("--abort-job {job}: no such job")));
    }
    if let Some(ex) = &a.export {
        return export(&plan, ex, threads.unwrap_or(2), a.force);
    }
    let per_job = (cores / slots).max(1);
    if a.estimate {
        let est = estimate(&plan, per_job, slots)?;
        print_estimate(&plan, &est, cores, slots, per_job);
        print_breakdown(&plan, &est);
        return Ok(());
    }
    let Some(out) = a.out.clone() else {
        return Err(refuse("--out DIR is needed to run a campaign"));
    };
    run_jobs(&a, &file, &plan, &out, cores, slots)
}

/// `--export slurm DIR`: the job folders and the Slurm script, `per_task` threads per task.
fn export(plan: &Plan, ex: &[String], per_task: usize, force: bool) -> Result<()> {
    if ex[0] != "slurm" {
        return Err(refuse(format!(
            "--export {}: unknown kind (only `slurm`)",
            ex[0]
        )));
    }
    let est = estimate(plan, per_task, 1)?;
    let dir = PathBuf::from(&ex[1]);
    let script = campaign::export_slurm(plan, &est, &dir, per_task, force).map_err(lift)?;
    eprintln!(
        "{}: {}; wrote jobs/<job>/job.toml and {}\nsubmit with `bash {}`, then `unsatdem campaign --collect {}`",
        plan.name,
        campaign::describe(plan),
        script.display(),
        script.display(),
        dir.display()
    );
    Ok(())
}

/// Run the jobs of `plan` that need it in `out`, `slots` at a time on `cores` threads, then collect.
fn run_jobs(
    a: &Args,
    file: &Path,
    plan: &Plan,
    out: &Path,
    cores: usize,
    slots: usize,
) -> Result<()> {
    let per_job = (cores / slots).max(1);
    // The folder's copy of the campaign file must not be the campaign file itself.
    unsatdem::atomic::check_outputs(
        &[("campaign file", file)],
        &[("--out DIR/campaign.toml", &out.join("campaign.toml"))],
    )
    .map_err(refuse)?;
    let _lock = campaign::lock(out).map_err(lift)?;
    let actions = campaign::actions(plan, out, a.force).map_err(lift)?;
    let todo = actions.iter().filter(|x| **x != Action::Skip).count();
    if todo == 0 {
        eprintln!(
            "{}: all {} jobs finished in {}; nothing to run",
            plan.name,
            plan.jobs.len(),
            out.display()
        );
        if !out.join("campaign.csv").is_file() {
            return collect(out);
        }
        return Ok(());
    }
    let est = estimate(plan, per_job, slots)?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let text = std::fs::read(file).with_context(|| format!("reading {}", file.display()))?;
    unsatdem::atomic::write_atomic(&out.join("campaign.toml"), &text)?;
    campaign::PlanFile::new(plan, Some(est.clone()))
        .write(out)
        .map_err(lift)?;
    let resumes = actions.iter().filter(|x| **x == Action::Resume).count();
    print_estimate(plan, &est, cores, slots, per_job);
    eprintln!(
        "to run: {todo} job(s) ({resumes} resumed), {} already finished",
        plan.jobs.len() - todo
    );
    let secs: Vec<f64> = est.jobs.iter().map(|j| j.2).collect();
    let rank = campaign::critical_paths(plan, &secs);
    let opts = Options {
        slots,
        cores,
        abort: a.abort_job.clone().zip(a.abort_at_step),
    };
    let overview = Overview::new(plan, &est, &actions, slots);
    let outcomes = campaign::run_plan(plan, out, &actions, &rank, &opts, &overview);
    overview.finish();
    if outcomes
        .iter()
        .any(|o| matches!(o, Outcome::Stopped { .. }))
    {
        // --abort-at-step: end as if killed, before anything is collected.
        std::process::exit(137);
    }
    let summary = campaign::collect(out).map_err(lift)?;
    let failed: Vec<String> = outcomes
        .iter()
        .zip(&plan.jobs)
        .filter_map(|(o, j)| match o {
            Outcome::Failed(e) => Some(format!("{}: {e}", j.name)),
            Outcome::Skipped(e) => Some(format!("{}: skipped ({e})", j.name)),
            _ => None,
        })
        .collect();
    print_summary(&summary);
    if !failed.is_empty() {
        bail!(
            "{} of {} job(s) did not finish:\n  {}",
            failed.len(),
            plan.jobs.len(),
            failed.join("\n  ")
        );
    }
    Ok(())
}

/// Where the collected summary went.
fn print_summary(c: &Collected) {
    eprintln!(
        "summary: {} ({} test rows), {}, report {}",
        c.csv.display(),
        c.rows.len(),
        c.json.display(),
        c.report.display()
    );
}

fn collect(dir: &Path) -> Result<()> {
    let c = campaign::collect(dir).map_err(lift)?;
    let unfinished: Vec<String> = c
        .states
        .iter()
        .filter(|s| s.status != "finished")
        .map(|s| format!("{} ({})", s.name, s.status))
        .collect();
    print_summary(&c);
    if !unfinished.is_empty() {
        eprintln!(
            "not finished: {} of {} job(s): {}",
            unfinished.len(),
            c.states.len(),
            unfinished.join(", ")
        );
    }
    Ok(())
}

fn estimate(plan: &Plan, threads: usize, slots: usize) -> Result<Estimate> {
    let cal = campaign::calibrate(&plan.jobs[0].scenario, threads).map_err(lift)?;
    Ok(campaign::estimate(plan, Some(cal), slots))
}

fn print_estimate(plan: &Plan, est: &Estimate, cores: usize, slots: usize, per_job: usize) {
    let cal = est.calibration.expect("calibrated");
    eprintln!(
        "campaign {}: {}\nestimated cost: {:.2e} particle-steps; {} on {cores} core(s) ({slots} job(s) at a time, {per_job} thread(s) each), {} as one job at a time\ncalibration: {:.2e} particle-steps/s per job, capillary update {:.1} µs/particle, pore morphology {:.2} µs/voxel ({} particles, {:.1} s)",
        plan.name,
        campaign::describe(plan),
        est.particle_steps,
        hours(est.projected_seconds),
        hours(est.serial_seconds),
        1.0 / cal.seconds_per_particle_step,
        cal.seconds_per_particle_update * 1e6,
        cal.seconds_per_voxel * 1e6,
        cal.particles,
        cal.wall_seconds
    );
}

/// The estimate's parts, as if one job ran at a time: each kind of job, the triaxial tests' suction paths,
/// and their shears per σ3 (a test's seconds shared between path and shear in proportion to the steps).
fn print_breakdown(plan: &Plan, est: &Estimate) {
    // (part, jobs, particle-steps, seconds, steps of each), in order of first appearance.
    let mut parts: Vec<(String, usize, f64, f64, f64)> = Vec::new();
    let mut add =
        |part: String, ps: f64, secs: f64, steps: f64| match parts.iter_mut().find(|p| p.0 == part)
        {
            Some(p) => {
                p.1 += 1;
                p.2 += ps;
                p.3 += secs;
                p.4 += steps;
            }
            None => parts.push((part, 1, ps, secs, steps)),
        };
    for (job, (_, cost, secs)) in plan.jobs.iter().zip(&est.jobs) {
        let n = cost.particles as f64;
        if job.kind != campaign::JobKind::Triaxial {
            let kind = format!("{:?}", job.kind).to_lowercase();
            add(kind, cost.particle_steps(), *secs, cost.steps);
            continue;
        }
        let share = if cost.steps > 0.0 {
            cost.shear_steps / cost.steps
        } else {
            0.0
        };
        let path = cost.steps - cost.shear_steps;
        add("suction path".into(), n * path, secs * (1.0 - share), path);
        let s3 = job.pressure.map_or("?".into(), |p| format!("{}", p * 1e-3));
        let part = format!("shear, σ3 = {s3} kPa");
        add(part, n * cost.shear_steps, secs * share, cost.shear_steps);
    }
    if let Some(cal) = &est.calibration {
        let ladder: Vec<String> = cal
            .capillary_stress
            .iter()
            .filter(|(s, _)| *s > 0.0)
            .map(|(s, p)| format!("{:.0}: {:.1}", s * 1e-3, p * 1e-3))
            .collect();
        eprintln!(
            "calibration sample: {} particles compressed, timed as {}³ copies; dry {:.2e}, wet {:.2e} particle-steps/s; capillary stress p_cap (kPa) at s (kPa) {}",
            cal.prepared_particles,
            cal.tiles,
            1.0 / cal.seconds_per_particle_step_dry,
            1.0 / cal.seconds_per_particle_step,
            ladder.join(", ")
        );
    }
    eprintln!("breakdown (one job at a time):");
    for (part, jobs, ps, secs, steps) in parts {
        eprintln!(
            "  {part:<24} {jobs:>3} job(s) {ps:>10.2e} particle-steps {:>10} ({:.3e} steps a job)",
            hours(secs),
            steps / jobs as f64
        );
    }
}

/// The live overview: one line for the campaign (done / running / queued, ETA) and one per running job,
/// on a terminal; plain lines at each job's end otherwise.
struct Overview {
    multi: MultiProgress,
    main: ProgressBar,
    state: Mutex<Tally>,
    est_secs: Vec<f64>,
    est_steps: Vec<f64>,
    slots: usize,
}

struct Tally {
    bars: Vec<Option<ProgressBar>>,
    last: Vec<Instant>,
    fraction: Vec<f64>,
    done: Vec<bool>,
    failed: usize,
    finished_est: f64,
    finished_wall: f64,
}

impl Overview {
    fn new(plan: &Plan, est: &Estimate, actions: &[Action], slots: usize) -> Self {
        let n = plan.jobs.len();
        let multi = MultiProgress::with_draw_target(ProgressDrawTarget::stderr());
        let main = multi.add(ProgressBar::new(n as u64));
        main.set_style(
            ProgressStyle::with_template("[{elapsed_precise}] {bar:30} {pos}/{len} jobs {msg}")
                .expect("valid template"),
        );
        main.enable_steady_tick(Duration::from_millis(500));
        let done: Vec<bool> = actions.iter().map(|a| *a == Action::Skip).collect();
        main.set_position(done.iter().filter(|d| **d).count() as u64);
        Self {
            multi,
            main,
            state: Mutex::new(Tally {
                bars: vec![None; n],
                last: vec![Instant::now(); n],
                fraction: vec![0.0; n],
                done,
                failed: 0,
                finished_est: 0.0,
                finished_wall: 0.0,
            }),
            est_secs: est.jobs.iter().map(|j| j.2).collect(),
            est_steps: est.jobs.iter().map(|j| j.1.steps).collect(),
            slots,
        }
    }

    fn say(&self, line: String) {
        if self.multi.is_hidden() {
            eprintln!("{line}");
        } else {
            let _ = self.multi.println(line);
        }
    }

    fn refresh(&self, t: &Tally) {
        let running = t.bars.iter().filter(|b| b.is_some()).count();
        let left = t.done.iter().filter(|d| !**d).count();
        let queued = left - running;
        let ratio = if t.finished_est > 0.0 {
            t.finished_wall / t.finished_est
        } else {
            1.0
        };
        let remaining: f64 = (0..t.done.len())
            .filter(|&k| !t.done[k])
            .map(|k| self.est_secs[k] * (1.0 - t.fraction[k]))
            .sum();
        let eta = ratio * remaining / self.slots.min(left.max(1)) as f64;
        self.main.set_message(format!(
            "· running {running} · queued {queued} · failed {} · ETA {}",
            t.failed,
            hours(eta)
        ));
    }

    fn finish(&self) {
        let t = self.state.lock().expect("overview lock");
        for b in t.bars.iter().flatten() {
            b.finish_and_clear();
        }
        self.main.finish_and_clear();
    }
}

impl Observer for Overview {
    fn started(&self, k: usize, job: &Job, threads: usize, resumed: bool) {
        let mut t = self.state.lock().expect("overview lock");
        if !self.multi.is_hidden() {
            let bar = self.multi.add(ProgressBar::new_spinner());
            bar.set_style(
                ProgressStyle::with_template("  {spinner} {msg}").expect("valid template"),
            );
            bar.set_message(format!(
                "{} ({threads} thread(s)){}",
                job.name,
                if resumed { ", resumed" } else { "" }
            ));
            t.bars[k] = Some(bar);
        }
        self.refresh(&t);
    }

    fn progress(&self, k: usize, job: &Job, run: &Run, steps: u64) {
        let mut t = self.state.lock().expect("overview lock");
        if t.last[k].elapsed() < Duration::from_millis(250) {
            return;
        }
        t.last[k] = Instant::now();
        t.fraction[k] = (steps as f64 / self.est_steps[k].max(1.0)).min(0.99);
        let detail = match run.axial_strain() {
            Some(strain) => format!(
                "shear ε_a = {:.2} %, q = {:.1} kPa",
                100.0 * strain,
                run.series.last().and_then(|r| r.q).unwrap_or(0.0) / 1e3
            ),
            _ if run.coupling.suction > 0.0 => {
                format!("s = {:.0} kPa", run.coupling.suction / 1e3)
            }
            _ => format!("e = {:.4}", run.void_ratio()),
        };
        if let Some(b) = &t.bars[k] {
            b.set_message(format!(
                "{}: step {steps} (~{:.0} % of the estimate), {detail}, UFR {:.1e}",
                job.name,
                100.0 * steps as f64 / self.est_steps[k].max(1.0),
                run.world.stats.ufr(run.world.len())
            ));
            b.tick();
        }
        self.refresh(&t);
    }

    fn ended(&self, k: usize, job: &Job, outcome: &Outcome) {
        let mut t = self.state.lock().expect("overview lock");
        if let Some(b) = t.bars[k].take() {
            b.finish_and_clear();
            self.multi.remove(&b);
        }
        let line = match outcome {
            Outcome::AlreadyDone => None,
            Outcome::Finished { seconds, steps } => {
                t.finished_est += self.est_secs[k];
                t.finished_wall += seconds;
                Some(format!(
                    "finished {} ({steps} steps, {})",
                    job.name,
                    hours(*seconds)
                ))
            }
            Outcome::Failed(e) => {
                t.failed += 1;
                Some(format!("FAILED {}: {e}", job.name))
            }
            Outcome::Skipped(e) => {
                t.failed += 1;
                Some(format!("skipped {}: {e}", job.name))
            }
            Outcome::Stopped { step } => Some(format!("stopped {} after step {step}", job.name)),
        };
        if !t.done[k] {
            t.done[k] = true;
            self.main.inc(1);
        }
        self.refresh(&t);
        drop(t);
        if let Some(l) = line {
            self.say(l);
        }
    }
}
