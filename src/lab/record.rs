//! What a run records beyond the cheap monitors: the snapshot with its capillary interfaces, the model.md §6
//! analysis of it, the degree of saturation from the pore-morphology method, and the rows built from them.

use super::run::{Run, RunError};
use super::series::SeriesRow;
use crate::analysis::{Analysis, AnalysisOptions, analyse};
use crate::geometry::{Aabb, Packing};
use crate::pore::{Access, FaceBoundary, PmOptions, drainage_curve};
use crate::scenario::PmWalls;
use crate::snapshot::Snapshot;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// One equilibrated suction step of a desaturation test (`desaturation.csv`, model.md §5.3).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DesatRow {
    pub step: u64,
    pub suction: f64,
    pub volumetric_strain: f64,
    pub void_ratio: f64,
    pub sr: Option<f64>,
    pub sr_extrapolated: bool,
    pub capillary_force_mean: f64,
    pub n_fully_wetted: usize,
    pub n_dry: usize,
    pub n_bridges: usize,
    pub n_hemisphere: usize,
    pub n_toroidal: usize,
    pub n_ruptured: usize,
    pub n_hemisphere_fallback: usize,
    pub mean_contact_stress: f64,
    pub mean_capillary_stress: f64,
    pub chi: Option<f64>,
    pub chi_cap: Option<f64>,
    pub z: f64,
    pub z_w: f64,
    pub z_m: f64,
    pub wetted_area: f64,
    /// Wetted area by the pore-morphology method (m²).
    pub wetted_area_pm: Option<f64>,
}

pub const DESAT_COLUMNS: &str = "suction,volumetric_strain,void_ratio,sr,sr_extrapolated,capillary_force_mean,n_fully_wetted,n_dry,n_bridges,n_hemisphere,n_toroidal,n_ruptured,n_hemisphere_fallback,mean_contact_stress,mean_capillary_stress,chi,chi_cap,z,z_w,z_m,wetted_area,wetted_area_pm,step";

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:e}")).unwrap_or_default()
}

/// `desaturation.csv` text.
pub fn desaturation_csv(rows: &[DesatRow]) -> String {
    let mut s = String::from(DESAT_COLUMNS);
    s.push('\n');
    for r in rows {
        let _ = writeln!(
            s,
            "{:e},{:e},{:e},{},{},{:e},{},{},{},{},{},{},{},{:e},{:e},{},{},{:e},{:e},{:e},{:e},{},{}",
            r.suction,
            r.volumetric_strain,
            r.void_ratio,
            opt(r.sr),
            r.sr_extrapolated,
            r.capillary_force_mean,
            r.n_fully_wetted,
            r.n_dry,
            r.n_bridges,
            r.n_hemisphere,
            r.n_toroidal,
            r.n_ruptured,
            r.n_hemisphere_fallback,
            r.mean_contact_stress,
            r.mean_capillary_stress,
            opt(r.chi),
            opt(r.chi_cap),
            r.z,
            r.z_w,
            r.z_m,
            r.wetted_area,
            opt(r.wetted_area_pm),
            r.step
        );
    }
    s
}

/// Degree of saturation from the pore-morphology method at one suction (model.md §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation {
    pub sr: f64,
    pub extrapolated: bool,
    pub wetted_area: f64,
}

impl Run {
    /// The state now, with the interfaces behind the held capillary forces.
    pub fn snapshot(&mut self) -> Result<Snapshot, RunError> {
        let axis = self.loading_axis();
        let suction = self.coupling.suction;
        let reference = if self.displacement_ref.len() == self.world.len() {
            Some(self.displacement_ref.as_slice())
        } else {
            None
        };
        let mut snap = self.world.snapshot(reference, axis, suction);
        snap.capillary = self
            .coupling
            .result(&self.world)
            .map_err(|e| RunError::Other(e.to_string()))?
            .cloned();
        Ok(snap)
    }

    pub fn loading_axis(&self) -> usize {
        self.scenario.dem.loading_axis.index()
    }

    /// Snapshot and its analysis.
    pub fn analysed(&mut self) -> Result<(Snapshot, Analysis), RunError> {
        let snap = self.snapshot()?;
        let a = analyse(&snap, &AnalysisOptions::default());
        Ok((snap, a))
    }

    /// Sr by the pore-morphology method on the current packing and walls (model.md §4), if enabled.
    pub fn saturation(&self) -> Result<Option<Saturation>, RunError> {
        let s = self.coupling.suction;
        if !self.scenario.pm.enabled {
            return Ok(None);
        }
        if s == 0.0 {
            return Ok(Some(Saturation {
                sr: 1.0,
                extrapolated: false,
                wetted_area: f64::NAN,
            }));
        }
        let w = &self.world;
        let packing = Packing {
            centres: w.particles.pos.clone(),
            radii: w.particles.radius.clone(),
            bounds: None,
        };
        let bounds = Aabb::new(w.walls.lo, w.walls.hi);
        let voxel = self
            .scenario
            .pm
            .voxel
            .map_or_else(|| PmOptions::default_voxel(&packing), |v| v.0);
        let mut opts = PmOptions::new(voxel);
        opts.walls = match self.scenario.pm.walls {
            PmWalls::Solid => FaceBoundary::Solid,
            PmWalls::Open => FaceBoundary::Open,
        };
        opts.access = parse_access(&self.scenario.pm.access);
        let curve = drainage_curve(
            &packing,
            &bounds,
            &[s],
            self.coupling.options.surface_tension,
            &opts,
        )
        .map_err(|e| RunError::Other(format!("pore morphology at s = {s} Pa: {e}")))?;
        let step = &curve.steps[0];
        Ok(Some(Saturation {
            sr: step.sr,
            extrapolated: step.extrapolated,
            wetted_area: step.interface_area,
        }))
    }

    /// A series row with the stress analysis (χ, contact stress, coordination numbers).
    pub fn analysed_row(&mut self, analysis: &Analysis) -> SeriesRow {
        let mut row = self.series_row();
        let s = &analysis.stress;
        row.z_m = Some(analysis.coordination.z_m);
        row.suction = Some(self.coupling.suction);
        row.p_net = Some(s.wall.mean);
        row.mean_contact_stress = Some(s.contact.mean);
        row.chi = s.chi;
        row.chi_cap = s.chi_cap;
        row.capillary_force_mean = Some(analysis.capillary_force_histogram.mean);
        row
    }
}

/// The `[pm] access` string, already validated: "none" or "faces=x-,x+,...".
fn parse_access(text: &str) -> Access {
    match text.strip_prefix("faces=") {
        None => Access::None,
        Some(list) => {
            let mut faces = [false; 6];
            for f in list.split(',') {
                if let Some(k) = crate::pore::FACES.iter().position(|n| *n == f.trim()) {
                    faces[k] = true;
                }
            }
            Access::Faces(faces)
        }
    }
}
