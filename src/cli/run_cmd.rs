//! `unsatdem run FILE --out DIR`, `unsatdem resume DIR`, `unsatdem check FILE`, `unsatdem demo`.

use super::progress::{Progress, ProgressArgs, kpa};
use super::refuse;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use unsatdem::lab::{Run, RunError, StopAt, WithProgress, memory};
use unsatdem::output::run_dir::{RunDir, StartError, start_run, written_by_run};
use unsatdem::scenario::{Scenario, ScenarioError};

/// The embedded default of `unsatdem demo`: a preparation, then a desaturation test and a triaxial test
/// that both branch from it (model.md §5.5), run in that order into sub-folders of the output folder.
pub const DEMO: [(&str, &str); 3] = [
    ("prepare", include_str!("../../scenarios/demo/prepare.toml")),
    (
        "desaturation",
        include_str!("../../scenarios/demo/desaturation.toml"),
    ),
    (
        "triaxial",
        include_str!("../../scenarios/demo/triaxial.toml"),
    ),
];

#[derive(clap::Args)]
pub struct RunArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Output folder (created).
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing output folder's results.
    #[arg(long)]
    pub force: bool,
    /// Refuse a run whose estimated peak memory exceeds this, e.g. `8GB`, `512MiB` (default: the
    /// memory available now).
    #[arg(long)]
    pub max_memory: Option<String>,
    /// Do not write DIR/report.html at the end (`unsatdem report DIR` writes it later).
    #[arg(long)]
    pub no_report: bool,
    #[command(flatten)]
    pub progress: ProgressArgs,
    /// Testing aid: exit abruptly at this step, as if killed.
    #[arg(long, hide = true)]
    pub abort_at_step: Option<u64>,
}

#[derive(clap::Args)]
pub struct ResumeArgs {
    /// Folder of an interrupted run.
    pub dir: PathBuf,
    /// Take the edits of DIR/scenario.toml to the fields that do not change the results (output.vtk,
    /// output.vtk_caps, output.vtk_every, output.checkpoint_every); any other edit is refused.
    #[arg(long)]
    pub accept_edit: bool,
    /// Do not write DIR/report.html at the end (`unsatdem report DIR` writes it later).
    #[arg(long)]
    pub no_report: bool,
    #[command(flatten)]
    pub progress: ProgressArgs,
    #[arg(long, hide = true)]
    pub abort_at_step: Option<u64>,
}

#[derive(clap::Args)]
pub struct CheckArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Refuse a scenario whose estimated peak memory exceeds this, e.g. `8GB`, `512MiB` (default: the
    /// memory available now).
    #[arg(long)]
    pub max_memory: Option<String>,
}

#[derive(clap::Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "demo-out")]
    pub out: PathBuf,
    #[command(flatten)]
    pub progress: ProgressArgs,
}

pub fn check(a: CheckArgs) -> Result<()> {
    let s = validated(&a.scenario)?;
    let base = a.scenario.parent().unwrap_or(Path::new("."));
    let est = memory_gate(&s, base, a.max_memory.as_deref())?;
    print!("{}", s.to_toml());
    if let Some(e) = est {
        let mb = |b: u64| b as f64 / 1e6;
        eprintln!(
            "estimated peak memory: {:.1} MB (process {:.1} MB, DEM {:.1} MB for {} particles, capillary \
             model {:.1} MB, pore morphology {:.1} MB for {} voxels)",
            mb(e.total),
            mb(e.process),
            mb(e.dem),
            e.particles,
            mb(e.capillary),
            mb(e.pm),
            e.pm_voxels
        );
    }
    Ok(())
}

/// The run's peak memory estimated from its scenario before anything is allocated (lab::memory), refused
/// above `--max-memory` (default: the available memory). `None` when the sample's size cannot be read
/// (a missing `sample.from` or packing, which the run refuses itself with its own message).
fn memory_gate(
    s: &Scenario,
    base: &Path,
    max: Option<&str>,
) -> Result<Option<memory::MemoryEstimate>> {
    let limit = match max {
        Some(t) => {
            Some(memory::parse_bytes(t).map_err(|e| refuse(format!("--max-memory {t}: {e}")))?)
        }
        None => memory::available_memory(),
    };
    let Ok(sample) = memory::SampleSize::of(s, base) else {
        return Ok(None);
    };
    let est = memory::estimate(s, &sample);
    if let Some(limit) = limit {
        memory::check(&est, limit).map_err(refuse)?;
    }
    Ok(Some(est))
}

pub fn run(a: RunArgs) -> Result<()> {
    refuse_own_input(&a.scenario, &a.out)?;
    if a.out.exists() && !a.out.is_dir() {
        return Err(refuse(format!(
            "--out {}: is a file, not a folder",
            a.out.display()
        )));
    }
    let s = validated(&a.scenario)?;
    let base = a.scenario.parent().unwrap_or(Path::new("."));
    memory_gate(&s, base, a.max_memory.as_deref())?;
    let how = Drive {
        progress: a.progress,
        report: !a.no_report,
        abort: a.abort_at_step,
    };
    start(s, base, &a.out, a.force, how)
}

/// The scenario of `file`, refused with every error it has: its values, its packing and the run it branches
/// from (read relative to the file's folder), one line each.
fn validated(file: &Path) -> Result<Scenario> {
    let (s, mut errors) = Scenario::load_with_errors(file).map_err(refuse)?;
    let origin = file.display().to_string();
    let base = file.parent().unwrap_or(Path::new("."));
    let mut found = unsatdem::lab::setup::sample_errors(&s, base);
    if let Some(from) = &s.sample.from {
        let reason = match RunDir::open(&base.join(from)).load() {
            Ok(previous) if previous.finished => None,
            Ok(_) => Some("that run has not finished".to_string()),
            Err(e) => Some(format!("no finished run there: {e}")),
        };
        found.extend(reason.map(|reason| ScenarioError::Invalid {
            origin: String::new(),
            field: "sample.from".into(),
            value: format!("{from:?}"),
            reason,
        }));
    }
    errors.extend(found.into_iter().map(|e| e.with_origin(&origin)));
    ScenarioError::from_list(errors).map_err(refuse)?;
    Ok(s)
}

/// Refuse to resume a run whose `scenario.toml` no longer describes its checkpoint, naming the fields
/// that differ; with `--accept-edit`, take the edits of the fields that do not change the results.
fn accept_edits(a: &ResumeArgs, run: &mut Run) -> Result<()> {
    let file = a.dir.join("scenario.toml");
    let origin = file.display().to_string();
    let text = std::fs::read_to_string(&file)
        .with_context(|| format!("reading {origin}"))
        .map_err(|e| refuse(format!("{e:#}")))?;
    let edited = Scenario::from_resolved(&text, &origin).map_err(refuse)?;
    let diffs = run.scenario.differences(&edited);
    if diffs.is_empty() {
        return Ok(());
    }
    let list = |d: &[&unsatdem::scenario::Difference]| {
        d.iter().map(|d| format!("\n  {d}")).collect::<String>()
    };
    let unsafe_edits: Vec<_> = diffs.iter().filter(|d| !d.is_safe()).collect();
    if !a.accept_edit || !unsafe_edits.is_empty() {
        let (shown, hint) = if a.accept_edit {
            (
                unsafe_edits,
                "only output.vtk, output.vtk_caps, output.vtk_every and output.checkpoint_every may change on resume",
            )
        } else {
            (
                diffs.iter().collect(),
                "restore the file, or use --accept-edit for the output settings (output.vtk, output.vtk_caps, output.vtk_every, output.checkpoint_every)",
            )
        };
        return Err(refuse(format!(
            "{origin} no longer matches the run's checkpoint (checkpoint → file):{}\n{hint}",
            list(&shown)
        )));
    }
    eprintln!(
        "{origin}: taking the edited output settings:{}",
        list(&diffs.iter().collect::<Vec<_>>())
    );
    run.scenario = edited;
    Ok(())
}

pub fn demo(a: DemoArgs) -> Result<()> {
    let scenarios: Vec<(&str, Scenario)> = DEMO
        .iter()
        .map(|(name, text)| {
            Ok((
                *name,
                Scenario::from_toml(text, &format!("embedded demo scenario {name}"))?,
            ))
        })
        .collect::<Result<_, unsatdem::scenario::ScenarioError>>()
        .map_err(refuse)?;
    eprintln!("unsatdem demo: writing results to {}", a.out.display());
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let started = std::time::Instant::now();
    let mut reports = Vec::new();
    for (name, s) in scenarios {
        eprintln!("-- {name}: {}", s.name);
        let dir = a.out.join(name);
        // The demo writes its reports itself and lists them at the end.
        let how = Drive {
            progress: a.progress,
            report: false,
            abort: None,
        };
        start(s, &a.out, &dir, true, how)?;
        let report = unsatdem::output::report::write_report(&dir)
            .with_context(|| format!("writing the report of {}", dir.display()))?;
        reports.push(report);
    }
    eprintln!(
        "demo finished in {:.0} s; reports:",
        started.elapsed().as_secs_f64()
    );
    for r in reports {
        eprintln!("  {}", r.display());
    }
    Ok(())
}

/// Refuse `run FILE --out DIR` where FILE is one of the files the run writes in DIR (a folder's own
/// scenario.toml run again into it): the run would overwrite its input.
fn refuse_own_input(scenario: &Path, out: &Path) -> Result<()> {
    let file = unsatdem::atomic::canonical(scenario);
    if let Ok(rest) = file.strip_prefix(unsatdem::atomic::canonical(out))
        && let Some(first) = rest.components().next()
        && written_by_run(
            &first.as_os_str().to_string_lossy(),
            rest.components().count() > 1,
        )
    {
        return Err(refuse(format!(
            "--out {}: the run would overwrite its own scenario file {}; copy it elsewhere first",
            out.display(),
            scenario.display()
        )));
    }
    Ok(())
}

fn start_error(e: StartError) -> anyhow::Error {
    match e {
        StartError::Refused(m) => refuse(m),
        e => anyhow::Error::new(e),
    }
}

/// How a run is driven from the command line.
#[derive(Clone, Copy)]
struct Drive {
    progress: ProgressArgs,
    /// Write report.html at the end.
    report: bool,
    /// `--abort-at-step`.
    abort: Option<u64>,
}

fn start(s: Scenario, base: &Path, out: &Path, force: bool, how: Drive) -> Result<()> {
    let (mut run, dir) = start_run(s, base, out, force).map_err(start_error)?;
    for note in &dir.notes {
        eprintln!("note: {note}");
    }
    drive(&mut run, dir, how)
}

pub fn resume(a: ResumeArgs) -> Result<()> {
    let dir = RunDir::resume(&a.dir).map_err(start_error)?;
    for note in &dir.notes {
        eprintln!("note: {note}");
    }
    let mut run = dir.load_resumed().map_err(refuse)?;
    accept_edits(&a, &mut run)?;
    let n = run.scenario.stages.len();
    if run.finished {
        eprintln!(
            "{}: the run has already finished ({n} of {n} stages, step {})",
            a.dir.display(),
            run.world.step
        );
        return Ok(());
    }
    let kind = run.scenario.stages[run.stage].kind().as_str();
    let phase = run.active.as_ref().map_or("beginning".to_string(), |st| {
        let p = st.progress(&run);
        match p.part {
            Some(part) => format!("{}, {} {}/{}", p.phase, part.word, part.index, part.count),
            None => p.phase.to_string(),
        }
    });
    eprintln!(
        "resuming {} from step {}: stage {}/{n} {kind} ({phase})",
        a.dir.display(),
        run.world.step,
        run.stage + 1,
    );
    let how = Drive {
        progress: a.progress,
        report: !a.no_report,
        abort: a.abort_at_step,
    };
    drive(&mut run, dir, how)
}

fn drive(run: &mut Run, dir: RunDir, how: Drive) -> Result<()> {
    let path = dir.path.clone();
    let mut bar = Progress::new(run, how.progress);
    let mut io = StopAt {
        io: WithProgress {
            io: dir,
            on_progress: |r: &Run| bar.show(r),
        },
        step: how.abort.unwrap_or(u64::MAX),
    };
    let result = run.run_to_end(&mut io);
    drop(io);
    if let Err(RunError::Stopped { .. }) = result {
        // --abort-at-step: end as if killed there; the live tables hold rows past what the last checkpoint
        // covers, which a resume cuts back.
        std::process::exit(137);
    }
    bar.finish(run);
    result.with_context(|| format!("run in {}", path.display()))?;
    if let Some(s) = run.summaries.last() {
        eprintln!(
            "done: {} steps, e = {:.4}, σ = {} / {} / {} kPa, Z = {:.3}; results in {}",
            run.world.step,
            s.void_ratio,
            kpa(s.sigma[0]),
            kpa(s.sigma[1]),
            kpa(s.sigma[2]),
            s.z,
            path.display()
        );
    }
    if how.report {
        match unsatdem::output::report::write_report(&path) {
            Ok(report) => eprintln!("report: {}", report.display()),
            // The results are complete; only the figures are missing.
            Err(e) => eprintln!(
                "warning: report.html not written ({e}); the results are complete: `unsatdem report {}` retries",
                path.display()
            ),
        }
    }
    Ok(())
}
