//! The time series of a run (`series.csv`): one row every `output.series_every` steps, with the columns of
//! every protocol (empty where a column does not apply to the stage).

use crate::scenario::StageKind;
use crate::table::{Exp, TableError, table_string};
use serde::{Deserialize, Serialize};

/// One row; `None` is written as an empty field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeriesRow {
    /// The stage the row belongs to.
    pub stage: StageKind,
    /// DEM step.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Pair-mean wall stresses (Pa).
    pub sigma: [f64; 3],
    /// Volumetric strain since the start of the stage, compression positive.
    pub volumetric_strain: f64,
    /// Void ratio of the box.
    pub void_ratio: f64,
    /// Porosity of the box.
    pub porosity: f64,
    /// Coordination number Z = 2·N_c/N_p (model.md §6).
    pub z: f64,
    /// Z_w = (2·N_c + N_w)/N_p.
    pub z_w: f64,
    /// Mechanical coordination number (rattlers left out), where the row has an analysis.
    pub z_m: Option<f64>,
    /// Unbalanced force ratio.
    pub ufr: f64,
    /// Kinetic energy (J).
    pub kinetic_energy: f64,
    /// Suction (Pa), in stages that set one.
    pub suction: Option<f64>,
    /// Triaxial shear: axial strain.
    pub axial_strain: Option<f64>,
    /// Triaxial shear: axial stress σ1 (Pa).
    pub sigma_1: Option<f64>,
    /// Triaxial shear: mean lateral stress σ3 (Pa).
    pub sigma_3: Option<f64>,
    /// Triaxial shear: deviator stress q = σ1 − σ3 (Pa).
    pub q: Option<f64>,
    /// Mean net wall stress (Pa).
    pub p_net: Option<f64>,
    /// Mean contact stress p^c (Pa, model.md §6).
    pub mean_contact_stress: Option<f64>,
    /// χ from the contact stress.
    pub chi: Option<f64>,
    /// χ from the capillary stress.
    pub chi_cap: Option<f64>,
    /// Mean capillary force magnitude (N).
    pub capillary_force_mean: Option<f64>,
    /// Triaxial shear: inertial number I (model.md §2.4).
    pub inertial_number: Option<f64>,
    /// Triaxial shear: the axial strain per step in force (model.md §5.4).
    pub strain_per_step: Option<f64>,
}

impl SeriesRow {
    /// A row of a stage of kind `stage` with every number zero and every optional column empty.
    pub fn empty(stage: StageKind) -> Self {
        Self {
            stage,
            step: 0,
            time: 0.0,
            sigma: [0.0; 3],
            volumetric_strain: 0.0,
            void_ratio: 0.0,
            porosity: 0.0,
            z: 0.0,
            z_w: 0.0,
            z_m: None,
            ufr: 0.0,
            kinetic_energy: 0.0,
            suction: None,
            axial_strain: None,
            sigma_1: None,
            sigma_3: None,
            q: None,
            p_net: None,
            mean_contact_stress: None,
            chi: None,
            chi_cap: None,
            capillary_force_mean: None,
            inertial_number: None,
            strain_per_step: None,
        }
    }
}

/// A line of `series.csv`: its fields are the columns, in order.
#[derive(Serialize, Default)]
struct Line<'a> {
    stage: &'a str,
    step: u64,
    time: Exp,
    sigma_x: Exp,
    sigma_y: Exp,
    sigma_z: Exp,
    volumetric_strain: Exp,
    void_ratio: Exp,
    porosity: Exp,
    z: Exp,
    z_w: Exp,
    z_m: Option<Exp>,
    ufr: Option<Exp>,
    kinetic_energy: Exp,
    suction: Option<Exp>,
    axial_strain: Option<Exp>,
    sigma_1: Option<Exp>,
    sigma_3: Option<Exp>,
    q: Option<Exp>,
    p_net: Option<Exp>,
    mean_contact_stress: Option<Exp>,
    chi: Option<Exp>,
    chi_cap: Option<Exp>,
    capillary_force_mean: Option<Exp>,
    inertial_number: Option<Exp>,
    strain_per_step: Option<Exp>,
}

impl<'a> From<&'a SeriesRow> for Line<'a> {
    fn from(r: &'a SeriesRow) -> Self {
        Line {
            stage: r.stage.as_str(),
            step: r.step,
            time: Exp(r.time),
            sigma_x: Exp(r.sigma[0]),
            sigma_y: Exp(r.sigma[1]),
            sigma_z: Exp(r.sigma[2]),
            volumetric_strain: Exp(r.volumetric_strain),
            void_ratio: Exp(r.void_ratio),
            porosity: Exp(r.porosity),
            z: Exp(r.z),
            z_w: Exp(r.z_w),
            z_m: r.z_m.map(Exp),
            // Undefined (∞) while no contact carries a force: an empty cell, not `inf`.
            ufr: r.ufr.is_finite().then_some(Exp(r.ufr)),
            kinetic_energy: Exp(r.kinetic_energy),
            suction: r.suction.map(Exp),
            axial_strain: r.axial_strain.map(Exp),
            sigma_1: r.sigma_1.map(Exp),
            sigma_3: r.sigma_3.map(Exp),
            q: r.q.map(Exp),
            p_net: r.p_net.map(Exp),
            mean_contact_stress: r.mean_contact_stress.map(Exp),
            chi: r.chi.map(Exp),
            chi_cap: r.chi_cap.map(Exp),
            capillary_force_mean: r.capillary_force_mean.map(Exp),
            inertial_number: r.inertial_number.map(Exp),
            strain_per_step: r.strain_per_step.map(Exp),
        }
    }
}

/// The whole table as CSV text (full precision); refused at a non-finite number.
pub fn series_csv(rows: &[SeriesRow]) -> Result<String, TableError> {
    table_string(rows.iter().map(Line::from))
}
