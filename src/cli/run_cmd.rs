//! `unsatdem run FILE --out DIR`, `unsatdem resume DIR`, `unsatdem check FILE`, `unsatdem demo`.

use super::progress::Progress;
use super::refuse;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use unsatdem::lab::Run;
use unsatdem::lab::setup::initial_world;
use unsatdem::output::run_dir::{CHECKPOINT, RunDir};
use unsatdem::scenario::Scenario;

/// The embedded default scenario of `unsatdem demo`.
pub const DEMO: &str = include_str!("../../scenarios/demo.toml");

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
    /// Testing aid: exit abruptly at this step, as if killed.
    #[arg(long, hide = true)]
    pub abort_at_step: Option<u64>,
}

#[derive(clap::Args)]
pub struct ResumeArgs {
    /// Folder of an interrupted run.
    pub dir: PathBuf,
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
}

pub fn check(a: CheckArgs) -> Result<()> {
    let s = Scenario::load(&a.scenario).map_err(refuse)?;
    print!("{}", s.to_toml());
    Ok(())
}

pub fn run(a: RunArgs) -> Result<()> {
    let s = Scenario::load(&a.scenario).map_err(refuse)?;
    let base = a.scenario.parent().unwrap_or(Path::new("."));
    start(s, base, &a.out, a.force, a.abort_at_step)
}

pub fn demo(a: DemoArgs) -> Result<()> {
    let s = Scenario::from_toml(DEMO, "embedded demo scenario").map_err(refuse)?;
    eprintln!("unsatdem demo: writing results to {}", a.out.display());
    start(s, Path::new("."), &a.out, true, None)
}

fn start(s: Scenario, base: &Path, out: &Path, force: bool, abort: Option<u64>) -> Result<()> {
    if out.join(CHECKPOINT).exists() && !force {
        return Err(refuse(format!(
            "--out {}: holds an earlier run (use `unsatdem resume {}` or --force)",
            out.display(),
            out.display()
        )));
    }
    let world = initial_world(&s, base).map_err(refuse)?;
    let mut run = Run::new(s, world);
    let dir = RunDir::create(out, &run).with_context(|| format!("creating {}", out.display()))?;
    drive(&mut run, dir, abort)
}

pub fn resume(a: ResumeArgs) -> Result<()> {
    let dir = RunDir::open(&a.dir);
    let mut run = dir.load().map_err(refuse)?;
    if run.finished {
        eprintln!("{}: the run has already finished", a.dir.display());
        return Ok(());
    }
    drive(&mut run, dir, a.abort_at_step)
}

fn drive(run: &mut Run, dir: RunDir, abort: Option<u64>) -> Result<()> {
    let path = dir.path.clone();
    let mut io = Progress::new(dir, run);
    let result = run.run_to_end(&mut io, abort);
    io.finish();
    result.with_context(|| format!("run in {}", path.display()))?;
    let s = run.summaries.last();
    if let Some(s) = s {
        eprintln!(
            "done: {} steps, e = {:.4}, σ = {:.4e} / {:.4e} / {:.4e} Pa, Z = {:.3}; results in {}",
            run.world.step,
            s.void_ratio,
            s.sigma[0],
            s.sigma[1],
            s.sigma[2],
            s.z,
            path.display()
        );
    }
    Ok(())
}
