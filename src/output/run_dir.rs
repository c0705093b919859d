//! The folder of a run: `scenario.toml` (resolved), `series.csv`, `summary.json`, `packing.csv` and
//! `checkpoint.bin`, each written atomically as the run goes.

use super::checkpoint::{CheckpointError, read_checkpoint, write_checkpoint};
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
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The checkpoint's file name in a run folder.
pub const CHECKPOINT: &str = "checkpoint.bin";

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

    /// Write series.csv, every row recorded so far.
    pub fn write_series(&self, run: &Run) -> std::io::Result<()> {
        write_atomic(
            &self.path.join("series.csv"),
            series_csv(&run.series).as_bytes(),
        )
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
        self.write_series(run)?;
        write_checkpoint(&self.path.join(CHECKPOINT), run)
            .map_err(|e| RunError::Other(e.to_string()))
    }

    fn stage_end(&mut self, run: &Run, _stage: usize) -> Result<(), RunError> {
        self.write_packing(run)?;
        self.write_series(run)?;
        self.write_summary(run)?;
        Ok(())
    }

    fn desaturation(&mut self, run: &Run) -> Result<(), RunError> {
        write_atomic(
            &self.path.join("desaturation.csv"),
            desaturation_csv(&run.desat_rows).as_bytes(),
        )?;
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
