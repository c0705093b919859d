//! `run` and `resume`: a scenario run into its folder, as `unsatdem run` / `unsatdem resume` do, with the GIL
//! released. The run goes on in a worker thread; the calling thread waits, looking at Python's signals, so
//! that a Ctrl-C stops the run after its next step (the folder keeps its last checkpoint) and raises
//! `KeyboardInterrupt`.

use crate::scenario::parse;
use crate::{input_error, refused};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use unsatdem::analysis::Analysis;
use unsatdem::lab::{Control, Run, RunError, RunIo};
use unsatdem::output::run_dir::{RunDir, StartError, start_run};
use unsatdem::snapshot::Snapshot;

/// How often the waiting thread looks at Python's signals.
const SIGNAL_CHECK: Duration = Duration::from_millis(20);
/// How often the progress line is rewritten.
const PROGRESS_EVERY: Duration = Duration::from_secs(1);

/// The run folder's writer, stopping after the step at which `stop` is seen set, and keeping the latest
/// progress line for the waiting thread to show.
struct Stoppable<'a> {
    io: RunDir,
    stop: &'a AtomicBool,
    message: &'a Mutex<String>,
}

impl RunIo for Stoppable<'_> {
    fn checkpoint(&mut self, run: &Run) -> Result<(), RunError> {
        self.io.checkpoint(run)
    }
    fn stage_end(&mut self, run: &Run, stage: usize) -> Result<(), RunError> {
        self.io.stage_end(run, stage)
    }
    fn series_row(&mut self, run: &Run) -> Result<(), RunError> {
        self.io.series_row(run)
    }
    fn desaturation(&mut self, run: &Run) -> Result<(), RunError> {
        self.io.desaturation(run)
    }
    fn snapshot(
        &mut self,
        run: &Run,
        label: &str,
        snap: &Snapshot,
        analysis: &Analysis,
    ) -> Result<(), RunError> {
        self.io.snapshot(run, label, snap, analysis)
    }
    fn frame(
        &mut self,
        run: &Run,
        snap: &Snapshot,
        axial_strain: Option<f64>,
    ) -> Result<(), RunError> {
        self.io.frame(run, snap, axial_strain)
    }
    fn progress(&mut self, run: &Run) {
        self.io.progress(run);
        if let Ok(mut m) = self.message.try_lock() {
            *m = progress_line(run);
        }
    }
    fn after_step(&mut self, step: u64) -> Control {
        if self.stop.load(Ordering::Relaxed) {
            return Control::Stop;
        }
        self.io.after_step(step)
    }
}

/// One line of the run's state: stage, step, stresses, void ratio.
fn progress_line(run: &Run) -> String {
    let w = &run.world;
    let kind = run
        .scenario
        .stages
        .get(run.stage)
        .map_or("done", |s| s.kind().as_str());
    format!(
        "stage {}/{} {kind}: step {}, σ = {:.3e}/{:.3e}/{:.3e} Pa, e = {:.4}, UFR {:.2e}",
        (run.stage + 1).min(run.scenario.stages.len()),
        run.scenario.stages.len(),
        w.step,
        w.walls.pair_stress(0),
        w.walls.pair_stress(1),
        w.walls.pair_stress(2),
        run.void_ratio(),
        w.stats.ufr(w.len())
    )
}

/// Write `text` to Python's `sys.stderr` (a notebook shows it under the cell).
fn show(py: Python<'_>, text: &str) {
    if let Ok(err) = py.import("sys").and_then(|s| s.getattr("stderr")) {
        let _ = err.call_method1("write", (text,));
        let _ = err.call_method0("flush");
    }
}

/// Drive `run` to its end in a worker thread while this thread waits with the GIL released, looking at
/// Python's signals every `SIGNAL_CHECK`.
fn drive(
    py: Python<'_>,
    run: &mut Run,
    dir: RunDir,
    threads: Option<usize>,
    progress: bool,
) -> PyResult<()> {
    let pool = match threads {
        Some(0) => return Err(refused(py, "threads", 0, "must be at least 1")),
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?,
        ),
        None => None,
    };
    let stop = AtomicBool::new(false);
    let message = Mutex::new(String::new());
    let mut io = Stoppable {
        io: dir,
        stop: &stop,
        message: &message,
    };
    let mut interrupt: Option<PyErr> = None;
    let result = std::thread::scope(|scope| {
        let worker = std::thread::Builder::new()
            .name("unsatdem-run".into())
            .stack_size(16 << 20)
            .spawn_scoped(scope, || match &pool {
                Some(p) => p.install(|| run.run_to_end(&mut io)),
                None => run.run_to_end(&mut io),
            })
            .expect("a thread for the run");
        let mut shown = Instant::now();
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(SIGNAL_CHECK));
            if interrupt.is_none()
                && let Err(e) = py.check_signals()
            {
                stop.store(true, Ordering::Relaxed);
                interrupt = Some(e);
            }
            if progress && shown.elapsed() >= PROGRESS_EVERY {
                shown = Instant::now();
                if let Ok(m) = message.lock() {
                    show(py, &format!("\r{m}"));
                }
            }
        }
        worker.join()
    });
    if progress {
        show(py, "\n");
    }
    let result =
        result.map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("the run panicked"))?;
    match result {
        Ok(()) => Ok(()),
        Err(RunError::Stopped { .. }) => Err(interrupt
            .unwrap_or_else(|| pyo3::exceptions::PyKeyboardInterrupt::new_err("run stopped"))),
        Err(e) => Err(pyo3::exceptions::PyRuntimeError::new_err(format!(
            "run in {}: {e}",
            io.io.path.display()
        ))),
    }
}

/// Run scenario text (`origin` names it; `base` is the folder that `sample.from` and `sample.packing` are
/// relative to) into folder `out`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (text, origin, base, out, force, threads, progress))]
pub fn run(
    py: Python<'_>,
    text: &str,
    origin: &str,
    base: PathBuf,
    out: PathBuf,
    force: bool,
    threads: Option<usize>,
    progress: bool,
) -> PyResult<()> {
    let s = parse(py, text, origin)?;
    let (mut run, dir) = py
        .detach(|| start_run(s, &base, &out, force))
        .map_err(|e| match e {
            StartError::Refused(m) => input_error(py, Some("out"), m),
            e => pyo3::exceptions::PyOSError::new_err(e.to_string()),
        })?;
    drive(py, &mut run, dir, threads, progress)
}

/// Continue the run in folder `out` from its last checkpoint (nothing to do when it has finished); returns
/// whether it had finished before.
#[pyfunction]
#[pyo3(signature = (out, threads, progress))]
pub fn resume(
    py: Python<'_>,
    out: PathBuf,
    threads: Option<usize>,
    progress: bool,
) -> PyResult<bool> {
    let dir = RunDir::resume(&out).map_err(|e| match e {
        StartError::Refused(m) => input_error(py, Some("out"), m),
        e => pyo3::exceptions::PyOSError::new_err(e.to_string()),
    })?;
    let mut run = py
        .detach(|| dir.load_resumed())
        .map_err(|e| input_error(py, Some("out"), e.to_string()))?;
    if run.finished {
        return Ok(true);
    }
    drive(py, &mut run, dir, threads, progress)?;
    Ok(false)
}

/// Write `dir/report.html` from the files of a run or campaign folder; returns its path.
#[pyfunction]
pub fn write_report(py: Python<'_>, dir: PathBuf) -> PyResult<PathBuf> {
    py.detach(|| unsatdem::output::report::write_report(&dir))
        .map_err(|e| {
            if e.is_input_error() {
                input_error(py, None, e.to_string())
            } else {
                pyo3::exceptions::PyOSError::new_err(e.to_string())
            }
        })
}
