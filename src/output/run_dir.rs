//! The folder of a run: `scenario.toml` (resolved), `series.csv`, `summary.json`, `packing.csv` and
//! `checkpoint.bin`, each written atomically as the run goes, except the live tables (`series.csv`,
//! `desaturation.csv`): those are appended row by row, and every checkpoint records the byte length of each,
//! to which a resume truncates it.

use super::checkpoint::{
    CheckpointError, Covered, read_checkpoint, read_checkpoint_covering, write_checkpoint_covering,
};
use super::snapshot_files::write_snapshot;
use crate::analysis::Analysis;
use crate::atomic::write_atomic;
use crate::geometry::{Aabb, Packing, write_packing};
use crate::lab::record::desaturation_csv;
use crate::lab::run::{Run, RunError, RunIo};
use crate::lab::series::series_csv;
use crate::lab::setup::initial_world;
use crate::scenario::Scenario;
use crate::snapshot::Snapshot;
use serde_json::{Value, json};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The checkpoint's file name in a run folder.
pub const CHECKPOINT: &str = "checkpoint.bin";
/// The time series, appended row by row.
pub const SERIES: &str = "series.csv";
/// The desaturation test's rows, appended one per equilibrated suction step.
pub const DESATURATION: &str = "desaturation.csv";

/// Writes a run's files into its folder.
pub struct RunDir {
    /// The run folder.
    pub path: PathBuf,
}

impl RunDir {
    /// Create the folder (and parents) and write the resolved scenario.
    pub fn create(path: &Path, run: &Run) -> std::io::Result<Self> {
        std::fs::create_dir_all(path)?;
        let dir = Self {
            path: path.to_path_buf(),
        };
        write_atomic(
            &dir.path.join("scenario.toml"),
            run.scenario.to_toml().as_bytes(),
        )?;
        Ok(dir)
    }

    /// An existing run folder, to resume or read.
    pub fn open(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
        }
    }

    /// The run as its last checkpoint left it.
    pub fn load(&self) -> Result<Run, CheckpointError> {
        read_checkpoint(&self.path.join(CHECKPOINT))
    }

    /// The run as its last checkpoint left it, to go on with it in this folder: each live table is cut back
    /// to the length the checkpoint covers (rows written after it would be written again), or rewritten from
    /// the checkpoint's rows where it is shorter or missing, so the resumed files are bitwise those of an
    /// uninterrupted run.
    pub fn resume(&self) -> Result<Run, CheckpointError> {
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
        table: impl FnOnce() -> String,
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
        let text = table();
        tracing::warn!(
            "{}: {on_disk} bytes where the checkpoint covers {len}; rewritten from the checkpoint's rows ({} bytes)",
            file.display(),
            text.len()
        );
        write_atomic(&file, text.as_bytes())
    }

    /// Write series.csv, every row recorded so far.
    pub fn write_series(&self, run: &Run) -> std::io::Result<()> {
        write_atomic(&self.path.join(SERIES), series_csv(&run.series).as_bytes())
    }

    /// Append the newest of `rows`' lines (`table` formats rows with their header) to table `name`: the
    /// first row (re)creates the file with its header, so an earlier run's table is never continued; a
    /// missing file is written whole.
    fn append_row<R>(
        &self,
        name: &str,
        rows: &[R],
        table: fn(&[R]) -> String,
    ) -> std::io::Result<()> {
        let file = self.path.join(name);
        let Some(last) = rows.last() else {
            return Ok(());
        };
        if rows.len() == 1 || !file.exists() {
            return write_atomic(&file, table(rows).as_bytes());
        }
        let text = table(std::slice::from_ref(last));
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
        let series = self.settle(SERIES, series_csv(&run.series), true)?;
        let desat = self.settle(
            DESATURATION,
            desaturation_csv(&run.desat_rows),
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

/// The run of scenario `s` ready to go in folder `out` (created, with its resolved scenario): its initial
/// world from `sample.from` (a finished run's last checkpoint, a path relative to `base`), a packing file or a
/// generated cloud. A folder that holds a checkpoint is refused unless `force`. `unsatdem run` and the Python
/// package start every run through here.
pub fn start_run(
    s: Scenario,
    base: &Path,
    out: &Path,
    force: bool,
) -> Result<(Run, RunDir), StartError> {
    if out.join(CHECKPOINT).exists() && !force {
        return Err(StartError::Refused(format!(
            "--out {}: holds an earlier run (use `unsatdem resume {}` or --force)",
            out.display(),
            out.display()
        )));
    }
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
    let dir = RunDir::create(out, &run).map_err(|error| StartError::Io {
        path: out.to_path_buf(),
        error,
    })?;
    Ok((run, dir))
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
            write_snapshot(
                &self.path,
                label,
                snap,
                analysis,
                run.scenario.output.vtk_caps,
            )?;
        } else {
            let dir = self.path.join("snapshots").join(label);
            std::fs::create_dir_all(&dir)?;
            let text = serde_json::to_string_pretty(analysis).expect("analysis serialises");
            write_atomic(&dir.join("analysis.json"), text.as_bytes())?;
        }
        Ok(())
    }
}

/// Van Genuchten fit of the desaturation's resolved Sr points with s > 0 (model.md §4), if there are enough.
fn swcc_fit(run: &Run) -> Value {
    let points: Vec<(f64, f64)> = run
        .desat_rows
        .iter()
        .filter(|r| r.suction > 0.0 && !r.sr_extrapolated)
        .filter_map(|r| r.sr.map(|sr| (r.suction, sr)))
        .collect();
    match crate::pore::fit_van_genuchten(&points) {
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
