//! The time series of a run (`series.csv`): one row every `output.series_every` steps, with the columns of
//! every protocol (empty where a column does not apply to the stage).

use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Column names, in order.
pub const COLUMNS: [&str; 25] = [
    "stage",
    "step",
    "time",
    "sigma_x",
    "sigma_y",
    "sigma_z",
    "volumetric_strain",
    "void_ratio",
    "porosity",
    "z",
    "z_w",
    "z_m",
    "ufr",
    "kinetic_energy",
    "suction",
    "axial_strain",
    "sigma_1",
    "sigma_3",
    "q",
    "p_net",
    "mean_contact_stress",
    "chi",
    "chi_cap",
    "capillary_force_mean",
    "inertial_number",
];

/// One row; `None` is written as an empty field.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SeriesRow {
    pub stage: String,
    pub step: u64,
    pub time: f64,
    /// Pair-mean wall stresses (Pa).
    pub sigma: [f64; 3],
    pub volumetric_strain: f64,
    pub void_ratio: f64,
    pub porosity: f64,
    pub z: f64,
    pub z_w: f64,
    pub z_m: Option<f64>,
    pub ufr: f64,
    pub kinetic_energy: f64,
    pub suction: Option<f64>,
    pub axial_strain: Option<f64>,
    pub sigma_1: Option<f64>,
    pub sigma_3: Option<f64>,
    pub q: Option<f64>,
    pub p_net: Option<f64>,
    pub mean_contact_stress: Option<f64>,
    pub chi: Option<f64>,
    pub chi_cap: Option<f64>,
    pub capillary_force_mean: Option<f64>,
    pub inertial_number: Option<f64>,
}

fn num(s: &mut String, v: f64) {
    let _ = write!(s, ",{v:e}");
}

fn opt(s: &mut String, v: Option<f64>) {
    match v {
        Some(v) => num(s, v),
        None => s.push(','),
    }
}

/// The whole table as CSV text (full precision).
pub fn series_csv(rows: &[SeriesRow]) -> String {
    let mut s = String::with_capacity(64 + rows.len() * 400);
    s.push_str(&COLUMNS.join(","));
    s.push('\n');
    for r in rows {
        s.push_str(&r.stage);
        let _ = write!(s, ",{}", r.step);
        num(&mut s, r.time);
        for v in r.sigma {
            num(&mut s, v);
        }
        num(&mut s, r.volumetric_strain);
        num(&mut s, r.void_ratio);
        num(&mut s, r.porosity);
        num(&mut s, r.z);
        num(&mut s, r.z_w);
        opt(&mut s, r.z_m);
        num(&mut s, r.ufr);
        num(&mut s, r.kinetic_energy);
        for v in [
            r.suction,
            r.axial_strain,
            r.sigma_1,
            r.sigma_3,
            r.q,
            r.p_net,
            r.mean_contact_stress,
            r.chi,
            r.chi_cap,
            r.capillary_force_mean,
            r.inertial_number,
        ] {
            opt(&mut s, v);
        }
        s.push('\n');
    }
    s
}
