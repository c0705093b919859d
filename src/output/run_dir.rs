//! The folder of a run: `scenario.toml` (resolved), `series.csv`, `summary.json`, `packing.csv` and
//! `checkpoint.bin`, written as the run goes by the one process that holds the folder's lock
//! (output::lock): each atomically, except the live tables (`series.csv`, `desaturation.csv`), which are
//! appended row by row; every checkpoint records the byte length of each, to which a resume truncates it.

use super::checkpoint::{
    CheckpointError, Covered, read_checkpoint, read_checkpoint_covering, write_checkpoint_covering,
};
use super::lock::{DirLock, LOCK, LockError};
use super::snapshot_files::{VtkFrame, write_frame, write_snapshot_frame};
use super::vtk::{FrameInfo, Liquid};
use crate::analysis::Analysis;
use crate::atomic::write_atomic;
use crate::geometry::{Aabb, Packing, write_packing};
use crate::lab::record::desaturation_csv;
use crate::lab::run::{Run, RunError, RunIo};
use crate::lab::series::series_csv;
use crate::lab::setup::initial_world;
use crate::scenario::Scenario;
use crate::snapshot::Snapshot;
use crate::table::TableError;
use serde_json::{Value, json};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The checkpoint's file name in a run folder.
pub const CHECKPOINT: &str = "checkpoint.bin";
/// The time series, appended row by row.
pub const SERIES: &str = "series.csv";
/// The desaturation test's rows, appended one per equilibrated suction step.
pub const DESATURATION: &str = "desaturation.csv";

/// Files a run writes at the top of its folder (the report's included), which `--force` replaces.
const RUN_FILES: [&str; 7] = [
    CHECKPOINT,
    "scenario.toml",
    "series.csv",
    "summary.json",
    "packing.csv",
    "desaturation.csv",
    "report.html",
];

/// Files a campaign writes into a job's folder before its run (`campaign::JOB_SCENARIO`,
/// `campaign::RECORD`): a folder that holds only these is a job's, empty of any run.
pub const JOB_FILES: [&str; 2] = ["job.toml", "job.json"];

/// Folders a run writes: snapshots, the report's figures, VTK frames (`output.vtk_every`).
const RUN_FOLDERS: [&str; 4] = ["snapshots", "plots", "vtk", "frames"];

/// Extensions of the VTK collections and frames a run writes at the top of its folder.
const RUN_EXTENSIONS: [&str; 4] = ["pvd", "vtp", "vtu", "vti"];

/// Whether the entry `name` at the top of a run folder is one a run writes (and `--force` removes).
pub fn written_by_run(name: &str, is_dir: bool) -> bool {
    if is_dir {
        return RUN_FOLDERS.contains(&name);
    }
    RUN_FILES.contains(&name)
        || crate::atomic::is_temporary(name)
        || name == LOCK
        || Path::new(name)
            .extension()
            .is_some_and(|e| RUN_EXTENSIONS.iter().any(|x| e == *x))
}

/// Writes a run's files into its folder.
pub struct RunDir {
    /// The run folder.
    pub path: PathBuf,
    /// The folder's lock while this process writes it (`None` for a folder opened to read).
    lock: Option<DirLock>,
    /// What starting here did that the user should hear of (a stale lock taken over, files removed by
    /// `--force`, orphaned temporaries removed), one sentence each.
    pub notes: Vec<String>,
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> StartError + '_ {
    move |error| StartError::Io {
        path: path.to_path_buf(),
        error,
    }
}

fn lock_error(e: LockError) -> StartError {
    match e {
        LockError::Held { .. } => StartError::Refused(e.to_string()),
        LockError::Io { dir, error } => StartError::Io { path: dir, error },
    }
}

/// Lock `dir` for writing, with a note when the lock of a process that ended was taken over.
fn lock(dir: &Path, notes: &mut Vec<String>) -> Result<DirLock, StartError> {
    let lock = DirLock::acquire(dir).map_err(lock_error)?;
    if let Some(pid) = lock.taken_over {
        notes.push(format!(
            "{}: took over the lock of process {pid}, which is no longer running",
            dir.display()
        ));
    }
    Ok(lock)
}

impl RunDir {
    /// Create the folder (and parents), lock it for this process and write the resolved scenario.
    pub fn create(path: &Path, run: &Run) -> Result<Self, StartError> {
        std::fs::create_dir_all(path).map_err(io_error(path))?;
        let mut notes = Vec::new();
        let lock = lock(path, &mut notes)?;
        Self::locked(path, lock, notes, run)
    }

    fn locked(
        path: &Path,
        lock: DirLock,
        notes: Vec<String>,
        run: &Run,
    ) -> Result<Self, StartError> {
        let dir = Self {
            path: path.to_path_buf(),
            lock: Some(lock),
            notes,
        };
        write_atomic(
            &dir.path.join("scenario.toml"),
            run.scenario.to_toml().as_bytes(),
        )
        .map_err(io_error(path))?;
        Ok(dir)
    }

    /// An existing run folder, to read (not locked: see `resume` to write it).
    pub fn open(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
            lock: None,
            notes: Vec::new(),
        }
    }

    /// An existing run folder to continue writing: locked for this process (refused while another one
    /// writes it), with the temporary files of killed writers removed.
    pub fn resume(path: &Path) -> Result<Self, StartError> {
        if !path.is_dir() {
            return Err(StartError::Refused(format!(
                "{}: no such run folder",
                path.display()
            )));
        }
        let mut notes = Vec::new();
        let lock = lock(path, &mut notes)?;
        let removed = crate::atomic::remove_temporaries(path).map_err(io_error(path))?;
        if removed > 0 {
            notes.push(format!(
                "{}: removed {removed} temporary file(s) left by an interrupted writer",
                path.display()
            ));
        }
        Ok(Self {
            path: path.to_path_buf(),
            lock: Some(lock),
            notes,
        })
    }

    /// Whether this process holds the folder's lock.
    pub fn is_locked(&self) -> bool {
        self.lock.is_some()
    }

    /// The run as its last checkpoint left it.
    pub fn load(&self) -> Result<Run, CheckpointError> {
        read_checkpoint(&self.path.join(CHECKPOINT))
    }

    /// The run as its last checkpoint left it, to go on with it in this folder: each live table is cut back
    /// to the length the checkpoint covers (rows written after it would be written again), or rewritten from
    /// the checkpoint's rows where it is shorter or missing, so the resumed files are bitwise those of an
    /// uninterrupted run.
    pub fn load_resumed(&self) -> Result<Run, CheckpointError> {
        let path = self.path.join(CHECKPOINT);
        let (run, covered) = read_checkpoint_covering::<Run>(&path)?;
        let io = |source| CheckpointError::Io {
            path: path.display().to_string(),
            source,
        };
        for c in &covered {
            match c.name.as_str() {
                SERIES => self.cut_back(SERIES, c.len, || series_csv(&run.series)),
                DESATURATION => {
                    self.cut_back(DESATURATION, c.len, || desaturation_csv(&run.desat_rows))
                }
                _ => Ok(()),
            }
            .map_err(io)?;
        }
        Ok(run)
    }

    /// Truncate table `name` to `len` bytes, or write it whole from `table` if it holds fewer.
    fn cut_back(
        &self,
        name: &str,
        len: u64,
        table: impl FnOnce() -> Result<String, TableError>,
    ) -> std::io::Result<()> {
        let file = self.path.join(name);
        if len == 0 {
            // The checkpoint came before the table's first row: that row creates it again.
            return match std::fs::remove_file(&file) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
                _ => Ok(()),
            };
        }
        let on_disk = std::fs::metadata(&file).map_or(0, |m| m.len());
        if on_disk > len {
            return std::fs::OpenOptions::new()
                .write(true)
                .open(&file)?
                .set_len(len);
        }
        if on_disk == len {
            return Ok(());
        }
        let text = table()?;
        tracing::warn!(
            "{}: {on_disk} bytes where the checkpoint covers {len}; rewritten from the checkpoint's rows ({} bytes)",
            file.display(),
            text.len()
        );
        write_atomic(&file, text.as_bytes())
    }

    /// Write series.csv, every row recorded so far.
    pub fn write_series(&self, run: &Run) -> std::io::Result<()> {
        write_atomic(&self.path.join(SERIES), series_csv(&run.series)?.as_bytes())
    }

    /// Append the newest of `rows`' lines (`table` formats rows with their header) to table `name`: the
    /// first row (re)creates the file with its header, so an earlier run's table is never continued; a
    /// missing file is written whole.
    fn append_row<R>(
        &self,
        name: &str,
        rows: &[R],
        table: fn(&[R]) -> Result<String, TableError>,
    ) -> std::io::Result<()> {
        let file = self.path.join(name);
        let Some(last) = rows.last() else {
            return Ok(());
        };
        if rows.len() == 1 || !file.exists() {
            return write_atomic(&file, table(rows)?.as_bytes());
        }
        let text = table(std::slice::from_ref(last))?;
        // The header is one line (no column name holds a line break).
        let line = text.split_once('\n').map_or("", |(_, rest)| rest);
        let mut f = std::fs::OpenOptions::new().append(true).open(&file)?;
        // One write per row: a process killed mid-row leaves at most a partial last line, past the length
        // the checkpoint covers.
        f.write_all(line.as_bytes())?;
        f.flush()
    }

    /// Make table `name` hold exactly `table` (its rows so far) if its length says otherwise, and return its
    /// length; a table without rows that `always` is false for is left absent (length 0).
    fn settle(&self, name: &str, table: String, always: bool) -> std::io::Result<u64> {
        let file = self.path.join(name);
        let on_disk = std::fs::metadata(&file).ok().map(|m| m.len());
        if on_disk == Some(table.len() as u64) {
            return Ok(table.len() as u64);
        }
        if on_disk.is_none() && !always {
            return Ok(0);
        }
        write_atomic(&file, table.as_bytes())?;
        Ok(table.len() as u64)
    }

    /// The live tables as complete as the run's rows, and the lengths a checkpoint of now covers.
    fn settle_tables(&self, run: &Run) -> std::io::Result<[Covered; 2]> {
        let series = self.settle(SERIES, series_csv(&run.series)?, true)?;
        let desat = self.settle(
            DESATURATION,
            desaturation_csv(&run.desat_rows)?,
            !run.desat_rows.is_empty(),
        )?;
        Ok([
            Covered {
                name: SERIES.into(),
                len: series,
            },
            Covered {
                name: DESATURATION.into(),
                len: desat,
            },
        ])
    }

    /// Write packing.csv: the current centres, radii and wall box, in metres.
    pub fn write_packing(&self, run: &Run) -> std::io::Result<()> {
        let w = &run.world;
        let p = Packing {
            centres: w.particles.pos.clone(),
            radii: w.particles.radius.clone(),
            bounds: Some(Aabb::new(w.walls.lo, w.walls.hi)),
        };
        write_packing(
            &self.path.join("packing.csv"),
            &p,
            &format!(
                "unsatdem {} packing at step {} (metres)",
                crate::VERSION,
                w.step
            ),
        )
    }

    /// Write summary.json: the run's state, stage summaries and timings.
    pub fn write_summary(&self, run: &Run) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(&summary_json(run)).expect("summary serialises");
        write_atomic(&self.path.join("summary.json"), text.as_bytes())
    }
}

/// Why a run cannot start in a folder.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    /// A bad input (the folder holds a run, `sample.from` or the sample cannot be used), in words.
    #[error("{0}")]
    Refused(String),
    /// The folder could not be created or written.
    #[error("creating {}: {error}", path.display())]
    Io {
        /// The run folder.
        path: PathBuf,
        /// What the system said (in the message, not a `source`, so that a chain prints it once).
        error: std::io::Error,
    },
}

/// The run of scenario `s` ready to go in folder `out` (created, locked for this process, with its resolved
/// scenario): its initial world from `sample.from` (a finished run's last checkpoint, a path relative to
/// `base`), a packing file or a generated cloud. `unsatdem run`, campaigns' callers and the Python package
/// start every run through here.
///
/// The folder must be new, empty, or hold an earlier run; an earlier run is refused unless `force`, which
/// then removes every file that run wrote (`written_by_run`) before anything is written, and keeps the
/// others. A folder of other files is refused even with `force`: it never deletes what it did not write.
/// A folder another process is writing (its lock, output::lock) is refused with that process's PID.
/// Nothing is removed or written before the sample has been built.
pub fn start_run(
    s: Scenario,
    base: &Path,
    out: &Path,
    force: bool,
) -> Result<(Run, RunDir), StartError> {
    check_inputs(&s, base, out)?;
    if out.exists() && !out.is_dir() {
        return Err(StartError::Refused(format!(
            "--out {}: is a file, not a folder",
            out.display()
        )));
    }
    let existed = out.exists();
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    let started = start_locked(s, base, out, force);
    if started.is_err() && !existed {
        // Only the folder this call created, and only if it is still empty.
        let _ = std::fs::remove_dir(out);
    }
    started
}

fn start_locked(
    s: Scenario,
    base: &Path,
    out: &Path,
    force: bool,
) -> Result<(Run, RunDir), StartError> {
    let mut notes = Vec::new();
    let lock = lock(out, &mut notes)?;
    let earlier = earlier_files(out, force)?;
    let run = match s.sample.from.clone() {
        Some(from) => {
            let dir = base.join(&from);
            let previous = RunDir::open(&dir)
                .load()
                .map_err(|e| StartError::Refused(format!("sample.from = {from:?}: {e}")))?;
            if !previous.finished {
                return Err(StartError::Refused(format!(
                    "sample.from = {from:?}: that run has not finished"
                )));
            }
            Run::branch(s, previous)
        }
        None => {
            let world = initial_world(&s, base).map_err(|e| StartError::Refused(e.to_string()))?;
            Run::new(s, world)
        }
    };
    if let Some(earlier) = earlier {
        notes.push(earlier.remove(out).map_err(io_error(out))?);
    }
    let dir = RunDir::locked(out, lock, notes, &run)?;
    Ok((run, dir))
}

/// What a folder that `--force` reuses holds: the earlier run's entries and the user's own.
struct Earlier {
    ours: Vec<std::fs::DirEntry>,
    kept: Vec<String>,
}

impl Earlier {
    /// Remove the earlier run's entries; the note says what went and what stayed.
    fn remove(self, out: &Path) -> std::io::Result<String> {
        let mut files = 0usize;
        for e in &self.ours {
            if e.file_type()?.is_dir() {
                files += crate::atomic::count_files(&e.path());
                std::fs::remove_dir_all(e.path())?;
            } else {
                files += 1;
                std::fs::remove_file(e.path())?;
            }
        }
        let mut note = format!(
            "--force: removed the earlier run's {files} file(s) from {}",
            out.display()
        );
        if !self.kept.is_empty() {
            note.push_str(&format!(
                "; kept {} file(s) it did not write: {}",
                self.kept.len(),
                self.kept.join(", ")
            ));
        }
        Ok(note)
    }
}

/// Whether `dir` holds a run of this program: a checkpoint with its magic, or the resolved scenario it
/// writes (which reads back to itself, as no hand-written file does).
pub fn is_run_folder(dir: &Path) -> bool {
    let checkpoint = std::fs::File::open(dir.join(CHECKPOINT)).is_ok_and(|mut f| {
        let mut magic = [0u8; 8];
        std::io::Read::read_exact(&mut f, &mut magic).is_ok() && magic == *super::checkpoint::MAGIC
    });
    checkpoint
        || std::fs::read_to_string(dir.join("scenario.toml")).is_ok_and(|text| {
            Scenario::from_toml(&text, "scenario.toml").is_ok_and(|s| s.to_toml() == text)
        })
}

/// The earlier run in `out` that `force` lets this one replace (`None`: the folder is empty), or why the
/// folder cannot be used.
fn earlier_files(out: &Path, force: bool) -> Result<Option<Earlier>, StartError> {
    let mut ours = Vec::new();
    let mut kept = Vec::new();
    for e in std::fs::read_dir(out).map_err(io_error(out))? {
        let e = e.map_err(io_error(out))?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name == LOCK {
            continue;
        }
        let is_dir = e.file_type().map_err(io_error(out))?.is_dir();
        if written_by_run(&name, is_dir) {
            ours.push(e);
        } else {
            kept.push(name);
        }
    }
    kept.sort();
    if ours.is_empty() && kept.iter().all(|k| JOB_FILES.contains(&k.as_str())) {
        return Ok(None);
    }
    if !is_run_folder(out) {
        let mut names: Vec<String> = ours
            .iter()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .chain(kept)
            .collect();
        names.sort();
        let more = names.len().saturating_sub(5);
        names.truncate(5);
        let list = names.join(", ")
            + &if more > 0 {
                format!(", … ({more} more)")
            } else {
                String::new()
            };
        return Err(StartError::Refused(format!(
            "--out {}: is not empty and holds no run of unsatdem ({list}); {}",
            out.display(),
            if force {
                "--force replaces only an earlier run's files, never files it did not write: choose a new \
                 or empty folder"
            } else {
                "choose a new or empty folder"
            }
        )));
    }
    if !force {
        return Err(StartError::Refused(format!(
            "--out {}: holds an earlier run (use `unsatdem resume {}` or --force)",
            out.display(),
            out.display()
        )));
    }
    Ok(Some(Earlier { ours, kept }))
}

/// Refuse a run whose output folder would destroy one of its inputs: the folder `sample.from` branches
/// from, or a packing file among the files a run writes there (paths compared after canonicalisation).
fn check_inputs(s: &Scenario, base: &Path, out: &Path) -> Result<(), StartError> {
    let out_c = crate::atomic::canonical(out);
    if let Some(from) = &s.sample.from
        && crate::atomic::canonical(&base.join(from)) == out_c
    {
        return Err(StartError::Refused(format!(
            "--out {}: is the folder sample.from = {from:?} branches from; a run cannot replace the run \
             it starts from (choose another output folder)",
            out.display()
        )));
    }
    if let Some(packing) = &s.sample.packing {
        let p = crate::atomic::canonical(&base.join(packing));
        if let Ok(rest) = p.strip_prefix(&out_c)
            && let Some(first) = rest.components().next()
        {
            let name = first.as_os_str().to_string_lossy();
            if written_by_run(&name, rest.components().count() > 1) {
                return Err(StartError::Refused(format!(
                    "sample.packing = {packing:?}: is a file this run writes in --out {}; copy it elsewhere \
                     first",
                    out.display()
                )));
            }
        }
    }
    Ok(())
}

impl RunIo for RunDir {
    fn checkpoint(&mut self, run: &Run) -> Result<(), RunError> {
        let covered = self.settle_tables(run)?;
        write_checkpoint_covering(&self.path.join(CHECKPOINT), run, &covered)
            .map_err(|e| RunError::Other(e.to_string()))
    }

    fn stage_end(&mut self, run: &Run, _stage: usize) -> Result<(), RunError> {
        self.write_packing(run)?;
        self.settle_tables(run)?;
        self.write_summary(run)?;
        Ok(())
    }

    fn series_row(&mut self, run: &Run) -> Result<(), RunError> {
        self.append_row(SERIES, &run.series, series_csv)?;
        Ok(())
    }

    fn desaturation(&mut self, run: &Run) -> Result<(), RunError> {
        self.append_row(DESATURATION, &run.desat_rows, desaturation_csv)?;
        Ok(())
    }

    fn snapshot(
        &mut self,
        run: &Run,
        label: &str,
        snap: &Snapshot,
        analysis: &Analysis,
    ) -> Result<(), RunError> {
        if run.scenario.output.vtk {
            // The protocol pushed the row of this step just before: a shear's axial strain is in it.
            let strain = run
                .series
                .last()
                .filter(|r| r.step == snap.step)
                .and_then(|r| r.axial_strain);
            write_snapshot_frame(
                &self.path,
                label,
                snap,
                analysis,
                &vtk_frame(run, snap, strain),
            )?;
        } else {
            let dir = self.path.join("snapshots").join(label);
            std::fs::create_dir_all(&dir)?;
            let text = serde_json::to_string_pretty(analysis).expect("analysis serialises");
            write_atomic(&dir.join("analysis.json"), text.as_bytes())?;
        }
        Ok(())
    }

    fn frame(
        &mut self,
        run: &Run,
        snap: &Snapshot,
        axial_strain: Option<f64>,
    ) -> Result<(), RunError> {
        write_frame(&self.path, snap, &vtk_frame(run, snap, axial_strain))?;
        Ok(())
    }
}

/// The VTK frame of `snap` in `run`: its moment in the current stage, the run's liquid and caps option.
fn vtk_frame(run: &Run, snap: &Snapshot, axial_strain: Option<f64>) -> VtkFrame {
    let o = &run.coupling.options;
    VtkFrame {
        info: FrameInfo {
            stage: run
                .scenario
                .stages
                .get(run.stage)
                .map(|st| (run.stage, st.kind())),
            axial_strain,
            ..FrameInfo::of_snapshot(snap)
        },
        liquid: Liquid {
            surface_tension: o.surface_tension,
            contact_angle: o.contact_angle,
        },
        caps: run.scenario.output.vtk_caps,
    }
}

/// The desaturation test's van Genuchten fit (model.md §4, `lab::record::swcc_fit`, the curve its
/// extrapolated rows come from), or null with the reason when there is none (no test, fewer than
/// `SWCC_FIT_MIN_POINTS` resolved points).
fn swcc_fit(run: &Run) -> Value {
    if run.desat_rows.is_empty() {
        return Value::Null;
    }
    match crate::lab::record::swcc_fit(&run.desat_rows) {
        Ok(f) => json!({
            "alpha": f.alpha,
            "n": f.n,
            "m": f.m,
            "r2": f.r2,
            "air_entry": f.air_entry,
            "residual_suction": f.residual_suction,
            "points": f.points,
        }),
        Err(_) => Value::Null,
    }
}

/// Why the desaturation test has no van Genuchten fit; null where it has one or there is no test.
fn swcc_fit_error(run: &Run) -> Value {
    if run.desat_rows.is_empty() {
        return Value::Null;
    }
    crate::lab::record::swcc_fit(&run.desat_rows)
        .err()
        .map_or(Value::Null, |e| Value::String(e.to_string()))
}

/// The run summary (model.md §7): program, resolved scenario, box, stages, final state and timings.
pub fn summary_json(run: &Run) -> Value {
    let w = &run.world;
    let last = run.summaries.last();
    let particle_steps = w.step as f64 * w.len() as f64;
    json!({
        "program": "unsatdem",
        "version": crate::VERSION,
        "commit": crate::COMMIT,
        "profile": crate::PROFILE,
        "name": run.scenario.name,
        "scenario": serde_json::to_value(&run.scenario).expect("scenario serialises"),
        "particles": w.len(),
        "sample_source": match (&run.scenario.sample.from, &run.scenario.sample.packing) {
            (Some(dir), _) => format!("from {dir}: complete state of that run's final checkpoint"),
            (None, Some(file)) => format!("packing {file}: geometry only, re-equilibrated by the stages"),
            _ => format!("generated: {} spheres, seed {}", run.scenario.sample.n, run.scenario.sample.seed),
        },
        "timestep_s": w.dt,
        "density_scaling": run.scenario.material.density_scaling,
        "scaled_density_kg_m3": run.scenario.material.solid_density.0 * run.scenario.material.density_scaling,
        "radius_range_m": [w.particles.r_min(), w.particles.r_max()],
        "box": {"lo": w.walls.lo.to_array(), "hi": w.walls.hi.to_array()},
        "finished": run.finished,
        "swcc_fit": swcc_fit(run),
        "swcc_fit_error": swcc_fit_error(run),
        "stages": run.summaries,
        "final": last.map(|s| json!({
            "step": s.end_step,
            "time_s": s.time,
            "sigma_x": s.sigma[0],
            "sigma_y": s.sigma[1],
            "sigma_z": s.sigma[2],
            "void_ratio": s.void_ratio,
            "porosity": s.porosity,
            "void_ratio_interior": s.void_ratio_interior,
            "porosity_interior": s.porosity_interior,
            "z": s.z,
            "z_w": s.z_w,
            "ufr": s.ufr,
        })).unwrap_or(Value::Null),
        "timings": {
            "threads": rayon::current_num_threads(),
            "steps": w.step,
            "compute_seconds": run.compute_seconds,
            "particle_steps_per_second": if run.compute_seconds > 0.0 { particle_steps / run.compute_seconds } else { 0.0 },
            "neighbour_rebuilds": w.rebuilds,
            "capillary_updates": run.coupling.updates,
            "capillary_update_seconds": run.coupling.seconds,
        },
    })
}
