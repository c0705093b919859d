//! What a run records beyond the cheap monitors: the snapshot with its capillary interfaces, the model.md §6
//! analysis of it, the degree of saturation from the pore-morphology method, and the rows built from them.

use super::protocol::shared::Frame;
use super::run::{Run, RunError};
use super::series::SeriesRow;
use crate::analysis::{Analysis, AnalysisOptions, analyse};
use crate::geometry::{Aabb, Packing};
use crate::pore::{
    Access, FaceBoundary, FitError, PmOptions, VgFit, drainage_curve, fit_van_genuchten,
};
use crate::scenario::PmWalls;
use crate::snapshot::Snapshot;
use crate::table::{Exp, TableError, table_string};
use serde::{Deserialize, Serialize};

/// One equilibrated suction step of a desaturation test (`desaturation.csv`, model.md §5.3).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DesatRow {
    /// DEM step at which the suction step was equilibrated.
    pub step: u64,
    /// Suction (Pa).
    pub suction: f64,
    /// Volumetric strain since the start of the test, compression positive.
    pub volumetric_strain: f64,
    /// Void ratio of the box.
    pub void_ratio: f64,
    /// Degree of saturation by pore morphology (None without PM).
    pub sr: Option<f64>,
    /// Sr comes from the van Genuchten fit (r < 2h).
    pub sr_extrapolated: bool,
    /// Mean capillary force magnitude (N).
    pub capillary_force_mean: f64,
    /// Grains whose caps cover them; every grain at s = 0 (saturated).
    pub n_fully_wetted: usize,
    /// Grains without caps; none at s = 0 (saturated).
    pub n_dry: usize,
    /// Liquid bridges.
    pub n_bridges: usize,
    /// Bridges of the hemisphere model.
    pub n_hemisphere: usize,
    /// Bridges of the toroidal model.
    pub n_toroidal: usize,
    /// Ruptured bridges.
    pub n_ruptured: usize,
    /// Bridges where the toroidal model fell back to the hemisphere.
    pub n_hemisphere_fallback: usize,
    /// Mean contact stress p^c (Pa, model.md §6).
    pub mean_contact_stress: f64,
    /// Mean capillary stress p^cap (Pa).
    pub mean_capillary_stress: f64,
    /// χ from the contact stress.
    pub chi: Option<f64>,
    /// χ from the capillary stress.
    pub chi_cap: Option<f64>,
    /// Coordination number Z.
    pub z: f64,
    /// Coordination number with wall contacts, Z_w.
    pub z_w: f64,
    /// Mechanical coordination number Z_m.
    pub z_m: f64,
    /// Wetted area by the capillary model (m²).
    pub wetted_area: f64,
    /// Wetted area by the pore-morphology method (m²).
    pub wetted_area_pm: Option<f64>,
    /// Bridges of the exact Young–Laplace model.
    pub n_young_laplace: usize,
    /// Pendular bridges that kept hemisphere caps (`pendular = "hemisphere"`).
    pub n_pendular_hemisphere: usize,
    /// Σ liquid volume of the pendular bridges (m³).
    pub pendular_volume: f64,
}

/// The fewest resolved points (s > 0, Sr by pore morphology) the water-retention curve of a desaturation
/// test is fitted through (model.md §4): the two parameters of van Genuchten pass through any three points
/// (R² = 1 says nothing there), so below five the test has no fitted curve and no extrapolated Sr.
pub const SWCC_FIT_MIN_POINTS: usize = 5;

/// Why a desaturation test has no fitted water-retention curve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SwccFitError {
    /// Fewer resolved points with s > 0 than [`SWCC_FIT_MIN_POINTS`] (the number there are).
    #[error("{0} resolved points with s > 0, at least {SWCC_FIT_MIN_POINTS} needed for a fit")]
    TooFewPoints(usize),
    /// The least-squares fit itself failed.
    #[error(transparent)]
    Fit(#[from] FitError),
}

/// The van Genuchten fit (model.md §4) of the resolved rows with s > 0 of a desaturation test: the one curve
/// that both gives the Sr of its extrapolated rows (r < 2h, fitted through the rows recorded before them) and
/// is reported and drawn as the test's water-retention curve.
pub fn swcc_fit(rows: &[DesatRow]) -> Result<VgFit, SwccFitError> {
    let points: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.suction > 0.0 && !r.sr_extrapolated)
        .filter_map(|r| r.sr.map(|sr| (r.suction, sr)))
        .collect();
    if points.len() < SWCC_FIT_MIN_POINTS {
        return Err(SwccFitError::TooFewPoints(points.len()));
    }
    Ok(fit_van_genuchten(&points)?)
}

/// A line of `desaturation.csv`: its fields are the columns, in order.
#[derive(Serialize, Default)]
struct DesatLine {
    suction: Exp,
    volumetric_strain: Exp,
    void_ratio: Exp,
    sr: Option<Exp>,
    sr_extrapolated: bool,
    capillary_force_mean: Exp,
    n_fully_wetted: usize,
    n_dry: usize,
    n_bridges: usize,
    n_hemisphere: usize,
    n_toroidal: usize,
    n_ruptured: usize,
    n_hemisphere_fallback: usize,
    mean_contact_stress: Exp,
    mean_capillary_stress: Exp,
    chi: Option<Exp>,
    chi_cap: Option<Exp>,
    z: Exp,
    z_w: Exp,
    z_m: Exp,
    wetted_area: Exp,
    wetted_area_pm: Option<Exp>,
    step: u64,
    n_young_laplace: usize,
    n_pendular_hemisphere: usize,
    pendular_volume: Exp,
}

impl From<&DesatRow> for DesatLine {
    fn from(r: &DesatRow) -> Self {
        DesatLine {
            suction: Exp(r.suction),
            volumetric_strain: Exp(r.volumetric_strain),
            void_ratio: Exp(r.void_ratio),
            sr: r.sr.map(Exp),
            sr_extrapolated: r.sr_extrapolated,
            capillary_force_mean: Exp(r.capillary_force_mean),
            n_fully_wetted: r.n_fully_wetted,
            n_dry: r.n_dry,
            n_bridges: r.n_bridges,
            n_hemisphere: r.n_hemisphere,
            n_toroidal: r.n_toroidal,
            n_ruptured: r.n_ruptured,
            n_hemisphere_fallback: r.n_hemisphere_fallback,
            mean_contact_stress: Exp(r.mean_contact_stress),
            mean_capillary_stress: Exp(r.mean_capillary_stress),
            chi: r.chi.map(Exp),
            chi_cap: r.chi_cap.map(Exp),
            z: Exp(r.z),
            z_w: Exp(r.z_w),
            z_m: Exp(r.z_m),
            wetted_area: Exp(r.wetted_area),
            wetted_area_pm: r.wetted_area_pm.map(Exp),
            step: r.step,
            n_young_laplace: r.n_young_laplace,
            n_pendular_hemisphere: r.n_pendular_hemisphere,
            pendular_volume: Exp(r.pendular_volume),
        }
    }
}

/// `desaturation.csv` text; refused at a non-finite number.
pub fn desaturation_csv(rows: &[DesatRow]) -> Result<String, TableError> {
    table_string(rows.iter().map(DesatLine::from))
}

/// Degree of saturation from the pore-morphology method at one suction (model.md §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation {
    /// Degree of saturation.
    pub sr: f64,
    /// Sr comes from the van Genuchten fit (r < 2h).
    pub extrapolated: bool,
    /// Wetted area of the pore-morphology surface samples (m²; NaN at s = 0).
    pub wetted_area: f64,
}

impl Run {
    /// The state now, seen from `frame`, with the interfaces behind the held capillary forces.
    pub(crate) fn snapshot(&mut self, frame: Frame) -> Result<Snapshot, RunError> {
        let suction = self.coupling.suction;
        let reference = frame.reference.filter(|r| r.len() == self.world.len());
        let mut snap = self.world.snapshot(reference, frame.axis, suction);
        snap.capillary = self
            .coupling
            .result(&self.world)
            .map_err(|e| RunError::Other(e.to_string()))?
            .cloned();
        snap.pendular = self.coupling.options.pendular;
        Ok(snap)
    }

    /// Snapshot and its analysis.
    pub(crate) fn analysed(&mut self, frame: Frame) -> Result<(Snapshot, Analysis), RunError> {
        let snap = self.snapshot(frame)?;
        let a = analyse(&snap, &AnalysisOptions::default());
        Ok((snap, a))
    }

    /// Sr by the pore-morphology method on the current packing and walls (model.md §4), if enabled.
    pub fn saturation(&self) -> Result<Option<Saturation>, RunError> {
        let suction = self.coupling.suction;
        if !self.scenario.pm.enabled {
            return Ok(None);
        }
        if suction == 0.0 {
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
        // model.md §4: the capillary model's contact angle also sets the PM's interface curvature.
        opts.contact_angle = self.coupling.options.contact_angle;
        let curve = drainage_curve(
            &packing,
            &bounds,
            &[suction],
            self.coupling.options.surface_tension,
            &opts,
        )
        .map_err(|e| RunError::Other(format!("pore morphology at s = {suction} Pa: {e}")))?;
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

#[cfg(test)]
mod swcc_tests {
    use super::{DesatRow, SWCC_FIT_MIN_POINTS, SwccFitError, swcc_fit};
    use crate::pore::vg_saturation;

    fn row(suction: f64, sr: f64, extrapolated: bool) -> DesatRow {
        DesatRow {
            suction,
            sr: Some(sr),
            sr_extrapolated: extrapolated,
            ..DesatRow::default()
        }
    }

    #[test]
    fn the_fit_needs_five_resolved_points_and_ignores_extrapolated_rows() {
        let (alpha, n) = (1.0 / 30e3, 3.0);
        let on = |s: f64| row(s, vg_saturation(s, alpha, n), false);
        let mut rows = vec![row(0.0, 1.0, false), on(10e3), on(20e3), on(30e3), on(45e3)];
        // s = 0 and extrapolated rows do not count, whatever their Sr.
        rows.push(row(200e3, 0.9, true));
        assert_eq!(swcc_fit(&rows), Err(SwccFitError::TooFewPoints(4)));
        assert_eq!(SWCC_FIT_MIN_POINTS, 5);
        rows.push(on(60e3));
        let f = swcc_fit(&rows).unwrap();
        assert_eq!(f.points, 5);
        assert!(
            (f.alpha - alpha).abs() < 1e-6 * alpha && (f.n - n).abs() < 1e-6,
            "{f:?}"
        );
    }
}
