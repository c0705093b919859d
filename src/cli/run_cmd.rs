//! `unsatdem run FILE --out DIR`, `unsatdem resume DIR`, `unsatdem check FILE`, `unsatdem demo`.

use super::progress::{Progress, ProgressArgs, kpa};
use super::refuse;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use unsatdem::lab::{Run, RunError, StopAt, WithProgress};
use unsatdem::output::run_dir::{RunDir, StartError, start_run};
use unsatdem::scenario::Scenario;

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
    let s = Scenario::load(&a.scenario).map_err(refuse)?;
    print!("{}", s.to_toml());
    Ok(())
}

pub fn run(a: RunArgs) -> Result<()> {
    let s = Scenario::load(&a.scenario).map_err(refuse)?;
    let base = a.scenario.parent().unwrap_or(Path::new("."));
    let how = Drive {
        progress: a.progress,
        report: !a.no_report,
        abort: a.abort_at_step,
    };
    start(s, base, &a.out, a.force, how)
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
    let (mut run, dir) = start_run(s, base, out, force).map_err(|e| match e {
        StartError::Refused(m) => refuse(m),
        e => anyhow::Error::new(e),
    })?;
    drive(&mut run, dir, how)
}

pub fn resume(a: ResumeArgs) -> Result<()> {
    let dir = RunDir::open(&a.dir);
    let mut run = dir.resume().map_err(refuse)?;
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
