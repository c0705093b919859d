//! The scenario file: sections, fields and defaults. Every field has a default (see
//! `scenarios/reference.toml`); unknown fields are refused. Quantities accept unit strings.

use crate::capillary::{Integration, LineCap, NoToroidalRoot, Pendular, TorqueMode};
use crate::dem::{ContactLaw, LawParamSet};
use crate::units::{Angle, Density, Length, Pressure, Rate, SurfaceTension, Time};
use serde::{Deserialize, Serialize};

/// A scenario: the sample, the model's settings and the stages of the protocol.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// A short name for reports.
    pub name: String,
    /// The particles.
    pub sample: Sample,
    /// Solid and contact properties.
    pub material: Material,
    /// Integration and neighbour search.
    pub dem: Dem,
    /// Capillary forces.
    pub capillary: Capillary,
    /// The pore-morphology method.
    pub pm: Pm,
    /// What is written and how often.
    pub output: Output,
    /// The protocol: stages run in order.
    pub stages: Vec<Stage>,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            name: "unnamed".into(),
            sample: Sample::default(),
            material: Material::default(),
            dem: Dem::default(),
            capillary: Capillary::default(),
            pm: Pm::default(),
            output: Output::default(),
            stages: vec![Stage::Prepare(Prepare::default())],
        }
    }
}

/// The particles (model.md §5.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sample {
    /// Number of spheres.
    pub n: usize,
    /// Particle-size distribution: (diameter, percent passing by mass), diameters increasing.
    pub psd: Vec<(Length, f64)>,
    /// Seed of the random cloud.
    pub seed: u64,
    /// Porosity of the random cloud the spheres are placed in before compression.
    pub initial_porosity: f64,
    /// Restart from the final checkpoint of an earlier run folder (complete state).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub from: Option<String>,
    /// Take positions, radii and box from a packing CSV (geometry only, re-equilibrated).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub packing: Option<String>,
}

impl Default for Sample {
    fn default() -> Self {
        Self {
            n: 1000,
            // model.md §5.1 default: linear in mass from 0 % at D_min to 100 % at D_max (a silt).
            psd: vec![(Length(11.7e-6), 0.0), (Length(34.5e-6), 100.0)],
            seed: 1,
            initial_porosity: 0.9,
            from: None,
            packing: None,
        }
    }
}

pub use crate::dem::LawKind;

/// Solid and contact properties (model.md §2.1–2.4). The keys of every contact law (`crate::dem::laws`) sit in
/// this one section beside the material's own, whichever law `contact_law` picks (see `Serialize` below).
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Solid density ρ_s.
    pub solid_density: Density,
    /// Density scaling factor for quasi-static DEM (reported in every output).
    pub density_scaling: f64,
    /// The contact law in use.
    pub contact_law: LawKind,
    /// Inter-particle friction μ (stages may override it).
    pub friction: f64,
    /// Local damping α (stages may override it).
    pub damping: f64,
    /// Every law's parameters (their keys are `[material]`'s own: `kn_over_r`, `kn`, …).
    pub laws: LawParamSet,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            solid_density: Density(2710.0),
            density_scaling: 1e6,
            contact_law: LawKind::default(),
            friction: 0.5,
            damping: 0.7,
            laws: LawParamSet::default(),
        }
    }
}

impl Material {
    /// The contact law the material describes.
    pub fn law(&self) -> ContactLaw {
        self.laws.law(self.contact_law, self.friction)
    }
}

/// The order of `[material]`'s keys in a resolved scenario, the order it has always been written in; the keys
/// of a law added later follow, in the order of the list of laws.
const WRITTEN_ORDER: [&str; 12] = [
    "solid_density",
    "density_scaling",
    "contact_law",
    "kn_over_r",
    "ks_over_kn",
    "friction",
    "damping",
    "normal_damping_ratio",
    "kn",
    "kt",
    "gamma_n",
    "gamma_t",
];

/// `[material]`'s own keys (the others are the laws').
const OWN_KEYS: [&str; 5] = [
    "solid_density",
    "density_scaling",
    "contact_law",
    "friction",
    "damping",
];

/// Every key of `[material]`, in the written order: those of `WRITTEN_ORDER` that exist, then the law keys it
/// does not name.
fn material_keys() -> &'static [&'static str] {
    static KEYS: std::sync::LazyLock<Vec<&'static str>> = std::sync::LazyLock::new(|| {
        let exists = |k: &&str| OWN_KEYS.contains(k) || LawParamSet::keys().any(|l| l == *k);
        let mut keys: Vec<_> = WRITTEN_ORDER.into_iter().filter(exists).collect();
        keys.extend(LawParamSet::keys().filter(|k| !WRITTEN_ORDER.contains(k)));
        keys
    });
    &KEYS
}

impl Serialize for Material {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let keys = material_keys();
        let mut out = serializer.serialize_struct("Material", keys.len())?;
        for &key in keys {
            match key {
                "solid_density" => out.serialize_field(key, &self.solid_density)?,
                "density_scaling" => out.serialize_field(key, &self.density_scaling)?,
                "contact_law" => out.serialize_field(key, &self.contact_law)?,
                "friction" => out.serialize_field(key, &self.friction)?,
                "damping" => out.serialize_field(key, &self.damping)?,
                // Every other key of `material_keys()` is a law's.
                _ => {
                    self.laws.write_key(key, &mut out)?;
                }
            }
        }
        out.end()
    }
}

/// A key of `[material]`, refused while it is read if unknown (so that the error points at the key).
struct MaterialKey;

impl<'de> serde::de::DeserializeSeed<'de> for MaterialKey {
    type Value = &'static str;
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<&'static str, D::Error> {
        d.deserialize_identifier(self)
    }
}

impl serde::de::Visitor<'_> for MaterialKey {
    type Value = &'static str;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a key of [material]")
    }
    fn visit_str<E: serde::de::Error>(self, key: &str) -> Result<&'static str, E> {
        let keys = material_keys();
        keys.iter()
            .find(|&&k| k == key)
            .copied()
            .ok_or_else(|| E::unknown_field(key, keys))
    }
}

/// Reads `[material]` key by key: unknown keys refused, missing ones at their defaults.
struct MaterialVisitor;

impl<'de> serde::de::Visitor<'de> for MaterialVisitor {
    type Value = Material;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("struct Material")
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Material, A::Error> {
        let mut m = Material::default();
        while let Some(key) = map.next_key_seed(MaterialKey)? {
            match key {
                "solid_density" => m.solid_density = map.next_value()?,
                "density_scaling" => m.density_scaling = map.next_value()?,
                "contact_law" => m.contact_law = map.next_value()?,
                "friction" => m.friction = map.next_value()?,
                "damping" => m.damping = map.next_value()?,
                _ => {
                    if !m.laws.read_key(key, &mut map)? {
                        return Err(serde::de::Error::unknown_field(key, material_keys()));
                    }
                }
            }
        }
        Ok(m)
    }
}

impl<'de> Deserialize<'de> for Material {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_struct("Material", material_keys(), MaterialVisitor)
    }
}

/// Axis names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// x.
    X,
    /// y.
    #[default]
    Y,
    /// z.
    Z,
}

impl Axis {
    /// The axis as 0, 1, 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// Integration and neighbour search (model.md §2.3–2.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Dem {
    /// c in dt = c·sqrt(m(R_min)/(k_r·R_max)); refused above 0.5.
    pub timestep_factor: f64,
    /// Explicit time step instead of the factor (refused above 0.5 times the scale).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timestep: Option<Time>,
    /// Verlet skin as a fraction of R_min.
    pub skin: f64,
    /// Servo gain β.
    pub servo_gain: f64,
    /// Largest servo wall displacement per step, as a fraction of R_min.
    pub max_wall_step: f64,
    /// Steps between checks of the stop criteria.
    pub check_every: u64,
    /// Triaxial loading axis, from which angular distributions measure θ.
    pub loading_axis: Axis,
    /// Reorder particles along a space-filling curve at set-up (faster; changes particle numbering).
    pub sort_particles: bool,
}

impl Default for Dem {
    fn default() -> Self {
        Self {
            timestep_factor: 0.2,
            timestep: None,
            skin: 0.3,
            servo_gain: 0.5,
            max_wall_step: 1e-3,
            check_every: 100,
            loading_axis: Axis::Y,
            sort_particles: true,
        }
    }
}

/// When capillary forces are recomputed (model.md §3.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpdateMode {
    /// Every `update_interval` steps.
    #[default]
    Interval,
    /// When bridge gaps have changed (model.md §3.7), at least every `update_interval` steps.
    Adaptive,
}

/// The `[capillary]` section (model.md §3.7 table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Capillary {
    /// Suction held by stages that do not set their own (0 = saturated: no capillary force).
    pub suction: Pressure,
    /// Surface tension γ of water.
    pub surface_tension: SurfaceTension,
    /// Points of the cap lattice (odd, at least 101).
    pub lattice: usize,
    /// How wetted areas are integrated.
    pub integration: Integration,
    /// What a bridge without a toroidal solution becomes.
    pub no_toroidal_root: NoToroidalRoot,
    /// Which cap a contact line belongs to.
    pub line_cap: LineCap,
    /// Whether capillary torques act.
    pub torque: TorqueMode,
    /// When capillary forces are recomputed.
    pub update: UpdateMode,
    /// Most steps between two updates.
    pub update_interval: u64,
    /// f of the adaptive criterion (model.md §3.7).
    pub adaptive_fraction: f64,
    /// Contact angle θ (rad, or a string in `deg`/`rad`), 0–80°.
    pub contact_angle: Angle,
    /// How isolated bridges are recomputed.
    pub pendular: Pendular,
}

impl Default for Capillary {
    fn default() -> Self {
        Self {
            suction: Pressure(0.0),
            surface_tension: SurfaceTension(0.0728),
            lattice: 4001,
            integration: Integration::Lattice,
            no_toroidal_root: NoToroidalRoot::Drop,
            line_cap: LineCap::Deepest,
            torque: TorqueMode::None,
            update: UpdateMode::Interval,
            update_interval: 10_000,
            adaptive_fraction: 0.05,
            contact_angle: Angle(0.0),
            pendular: Pendular::Toroidal,
        }
    }
}

/// Box faces of the pore-morphology grid (model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PmWalls {
    /// The faces are solid walls.
    #[default]
    Solid,
    /// The faces are open.
    Open,
}

/// The `[pm]` section: the pore-morphology method used for Sr at suction steps (model.md §4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Pm {
    /// Compute Sr at every suction step.
    pub enabled: bool,
    /// Voxel size; default R_min/6.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub voxel: Option<Length>,
    /// What the box faces are to the grid.
    pub walls: PmWalls,
    /// `"none"` or `"faces=x-,x+,..."` (gas inlets for access limitation).
    pub access: String,
}

impl Default for Pm {
    fn default() -> Self {
        Self {
            enabled: true,
            voxel: None,
            walls: PmWalls::Solid,
            access: "none".into(),
        }
    }
}

/// What is written and how often.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// Steps between rows of `series.csv`.
    pub series_every: u64,
    /// Steps between checkpoints (0 = only at stage ends).
    pub checkpoint_every: u64,
    /// Write VTK files at snapshots.
    pub vtk: bool,
    /// Include the wetted caps as surfaces in the VTK output.
    pub vtk_caps: bool,
    /// Steps between VTK time frames (`DIR/frames/`, in the .pvd series); 0 = none, only snapshots.
    /// Left out of the resolved scenario when 0, which then reads as before the key existed.
    #[serde(skip_serializing_if = "is_zero")]
    pub vtk_every: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

impl Default for Output {
    fn default() -> Self {
        Self {
            series_every: 1000,
            checkpoint_every: 100_000,
            vtk: true,
            vtk_caps: false,
            vtk_every: 0,
        }
    }
}

/// One stage of the protocol (model.md §5.5). Read by hand (see `Stage::from_table`) so that an error inside a
/// stage names its field.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Stage {
    /// Isotropic compression of the random cloud (model.md §5.2).
    Prepare(Prepare),
    /// Isotropic (re)consolidation to a pressure.
    Consolidate(Consolidate),
    /// Drying (or wetting) at constant net stress (model.md §5.3).
    Desaturation(Desaturation),
    /// Suction-controlled drained triaxial compression (model.md §5.4).
    Triaxial(Triaxial),
}

/// The kinds of stage, named as a scenario's `type`, a campaign's job kinds and the `stage` column of
/// `series.csv` name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StageKind {
    /// `prepare`: see [`Prepare`].
    Prepare,
    /// `consolidate`: see [`Consolidate`].
    Consolidate,
    /// `desaturation`: see [`Desaturation`].
    Desaturation,
    /// `triaxial`: see [`Triaxial`].
    Triaxial,
}

impl StageKind {
    /// Every kind, in the order messages list them.
    pub const ALL: [StageKind; 4] = [
        StageKind::Prepare,
        StageKind::Consolidate,
        StageKind::Desaturation,
        StageKind::Triaxial,
    ];

    /// The name a scenario file gives the kind.
    pub const fn as_str(self) -> &'static str {
        match self {
            StageKind::Prepare => "prepare",
            StageKind::Consolidate => "consolidate",
            StageKind::Desaturation => "desaturation",
            StageKind::Triaxial => "triaxial",
        }
    }

    /// The kind named `name`, if any.
    pub fn from_name(name: &str) -> Option<StageKind> {
        Self::ALL.into_iter().find(|k| k.as_str() == name)
    }

    /// Every name, comma-separated, for messages.
    pub fn names() -> String {
        Self::ALL.map(StageKind::as_str).join(", ")
    }
}

impl std::fmt::Display for StageKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An error inside one stage's table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", field.as_ref().map(|f| format!("field `{f}`: ")).unwrap_or_default())]
pub struct StageError {
    /// Path of the field inside the stage (None: the stage itself, e.g. its `type` is missing).
    pub field: Option<String>,
    /// Why the field was refused.
    pub message: String,
}

impl StageError {
    fn at(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: Some(field.into()),
            message: message.into(),
        }
    }
}

impl Stage {
    /// Read one stage from its table, naming the field of an error inside it.
    pub fn from_table(mut table: toml::Table) -> Result<Stage, StageError> {
        let kinds = StageKind::names();
        let kind = table.remove("type").ok_or_else(|| StageError {
            field: None,
            message: format!("missing field `type` (one of {kinds})"),
        })?;
        let name = kind.as_str().ok_or_else(|| {
            StageError::at("type", format!("`type` must be a string (one of {kinds})"))
        })?;
        let kind = StageKind::from_name(name).ok_or_else(|| {
            StageError::at(
                "type",
                format!("unknown stage type `{name}` (one of {kinds})"),
            )
        })?;
        fn inner<T: serde::de::DeserializeOwned>(table: toml::Table) -> Result<T, StageError> {
            serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
                let field = e.path().to_string();
                StageError::at(field, e.into_inner().to_string())
            })
        }
        match kind {
            StageKind::Prepare => inner(table).map(Stage::Prepare),
            StageKind::Consolidate => inner(table).map(Stage::Consolidate),
            StageKind::Desaturation => inner(table).map(Stage::Desaturation),
            StageKind::Triaxial => {
                let explicit = table.contains_key("snapshots");
                inner::<Triaxial>(table).map(|mut t| {
                    // The default snapshot strains stop at the test's end: a shorter test is not refused for them.
                    if !explicit {
                        let end = t.target_axial_strain;
                        t.snapshots.retain(|&e| e <= end);
                    }
                    Stage::Triaxial(t)
                })
            }
        }
    }

    /// The stage's kind.
    pub fn kind(&self) -> StageKind {
        match self {
            Stage::Prepare(_) => StageKind::Prepare,
            Stage::Consolidate(_) => StageKind::Consolidate,
            Stage::Desaturation(_) => StageKind::Desaturation,
            Stage::Triaxial(_) => StageKind::Triaxial,
        }
    }

    /// The stage's stop criteria.
    pub fn stop(&self) -> Equilibrium {
        match self {
            Stage::Prepare(p) => p.stop(),
            Stage::Consolidate(c) => c.stop(),
            Stage::Desaturation(d) => d.stop(),
            Stage::Triaxial(t) => t.stop(),
        }
    }
}

/// Outside `Scenario::from_toml` (which names the field of an error inside a stage from `Stage::from_table`), a
/// stage's error is its message.
impl<'de> Deserialize<'de> for Stage {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let table = toml::Table::deserialize(d)?;
        Stage::from_table(table).map_err(serde::de::Error::custom)
    }
}

/// Stop criteria shared by equilibrium stages (model.md §5.2, 3.7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Equilibrium {
    /// Relative tolerance of every stress-controlled pair's mean stress.
    pub stress_tolerance: f64,
    /// Unbalanced force ratio below which the state is quasi-static.
    pub ufr_tolerance: f64,
    /// Give up (with an error) after this many steps.
    pub max_steps: u64,
    /// Under suction: a capillary update as soon as the sample is at rest between scheduled updates, at which
    /// the equilibrium is judged (model.md §3.7).
    pub update_at_rest: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

macro_rules! stop_criteria {
    ($($t:ty),*) => {$(
        impl $t {
            /// The stage's stop criteria.
            pub fn stop(&self) -> Equilibrium {
                Equilibrium {
                    stress_tolerance: self.stress_tolerance,
                    ufr_tolerance: self.ufr_tolerance,
                    max_steps: self.max_steps,
                    update_at_rest: self.update_at_rest,
                }
            }
        }
    )*};
}
stop_criteria!(Prepare, Consolidate, Desaturation, Triaxial);

/// Isotropic compression from the random cloud (model.md §5.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Prepare {
    /// Isotropic pressure of the compression.
    pub pressure: Pressure,
    /// μ of stage 1 (0.001 → dense, 1.0 → loose).
    pub friction_prep: f64,
    /// μ of stage 2 (default: the material's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Local damping α (default: the material's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// Find friction_prep by bisection so that the sample reaches this void ratio.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_void_ratio: Option<f64>,
    /// Relative tolerance of every stress-controlled pair's mean stress.
    pub stress_tolerance: f64,
    /// Unbalanced force ratio below which the state is quasi-static.
    pub ufr_tolerance: f64,
    /// Give up (with an error) after this many steps.
    pub max_steps: u64,
    /// Under suction: a capillary update as soon as the sample is at rest between scheduled updates, at which
    /// the equilibrium is judged (model.md §3.7). Left out of the resolved scenario when false.
    #[serde(skip_serializing_if = "is_false")]
    pub update_at_rest: bool,
}

impl Default for Prepare {
    fn default() -> Self {
        Self {
            pressure: Pressure(10e3),
            friction_prep: 0.001,
            friction: None,
            damping: None,
            target_void_ratio: None,
            stress_tolerance: 0.01,
            ufr_tolerance: 1e-3,
            max_steps: 5_000_000,
            update_at_rest: false,
        }
    }
}

/// Isotropic (re)consolidation to a pressure at the material's friction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Consolidate {
    /// Isotropic pressure.
    pub pressure: Pressure,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// μ (default: the material's).
    pub friction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// Local damping α (default: the material's).
    pub damping: Option<f64>,
    /// Relative tolerance of every stress-controlled pair's mean stress.
    pub stress_tolerance: f64,
    /// Unbalanced force ratio below which the state is quasi-static.
    pub ufr_tolerance: f64,
    /// Give up (with an error) after this many steps.
    pub max_steps: u64,
    /// Under suction: a capillary update as soon as the sample is at rest between scheduled updates, at which
    /// the equilibrium is judged (model.md §3.7). Left out of the resolved scenario when false.
    #[serde(skip_serializing_if = "is_false")]
    pub update_at_rest: bool,
}

impl Default for Consolidate {
    fn default() -> Self {
        Self {
            pressure: Pressure(100e3),
            friction: None,
            damping: None,
            stress_tolerance: 0.01,
            ufr_tolerance: 1e-3,
            max_steps: 5_000_000,
            update_at_rest: false,
        }
    }
}

/// The paper's drying steps (Table 4).
pub fn paper_suctions() -> Vec<Pressure> {
    [
        0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 200, 300, 400, 500, 600, 700, 800, 900,
    ]
    .iter()
    .map(|&k| Pressure(k as f64 * 1e3))
    .collect()
}

/// Desaturation (drying) test at constant net stress (model.md §5.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Desaturation {
    /// Net stress on every wall pair.
    pub net_stress: Pressure,
    /// Suction steps, in order (drying, wetting or cycles).
    pub suctions: Vec<Pressure>,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// μ (default: the material's).
    pub friction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// Local damping α (default: the material's).
    pub damping: Option<f64>,
    /// Write a snapshot (packing, forces, VTK) at every suction step.
    pub snapshots: bool,
    /// Relative tolerance of every stress-controlled pair's mean stress.
    pub stress_tolerance: f64,
    /// Unbalanced force ratio below which the state is quasi-static.
    pub ufr_tolerance: f64,
    /// Give up (with an error) after this many steps.
    pub max_steps: u64,
    /// Under suction: a capillary update as soon as the sample is at rest between scheduled updates, at which
    /// the equilibrium is judged (model.md §3.7). Left out of the resolved scenario when false.
    #[serde(skip_serializing_if = "is_false")]
    pub update_at_rest: bool,
}

impl Default for Desaturation {
    fn default() -> Self {
        Self {
            net_stress: Pressure(100e3),
            suctions: paper_suctions(),
            friction: None,
            damping: None,
            snapshots: true,
            stress_tolerance: 0.01,
            ufr_tolerance: 1e-3,
            max_steps: 5_000_000,
            update_at_rest: false,
        }
    }
}

/// How the suction reaches its test value before shearing (model.md §5.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SuctionPath {
    /// Along the desaturation steps up to s, equilibrating at each.
    #[default]
    Steps,
    /// Straight to s.
    Jump,
}

/// How the axial strain rate of a triaxial shear is chosen (model.md §5.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RateControl {
    /// The rate of `strain_per_step` (or `strain_rate`) throughout, as the published study.
    #[default]
    Fixed,
    /// The rate that holds the inertial number at `inertial_number`, below `max_strain_per_step`.
    Inertial,
}

/// Suction-controlled drained triaxial compression (model.md §5.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Triaxial {
    /// Net confining stress on the lateral pairs.
    pub sigma3: Pressure,
    /// Suction of the test.
    pub suction: Pressure,
    /// How the suction is reached before shearing.
    pub suction_path: SuctionPath,
    /// Loading axis (default: `dem.loading_axis`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    /// Axial strain per step (default 0.2 % per 10,000 steps).
    pub strain_per_step: f64,
    /// Axial strain rate instead of `strain_per_step`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strain_rate: Option<Rate>,
    /// `fixed` (default) or `inertial`: the rate that holds the inertial number at `inertial_number`.
    pub rate_control: RateControl,
    /// Target inertial number of `rate_control = "inertial"`.
    pub inertial_number: f64,
    /// Ceiling of the axial strain per step under `rate_control = "inertial"`.
    pub max_strain_per_step: f64,
    /// Axial strain at which the test ends.
    pub target_axial_strain: f64,
    /// Steps between rows of `series.csv` during shear (default: `output.series_every`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub record_every: Option<u64>,
    /// Axial strains at which snapshots are written (default 0, 2 % and 20 %, those up to `target_axial_strain`).
    pub snapshots: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// μ (default: the material's).
    pub friction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    /// Local damping α (default: the material's).
    pub damping: Option<f64>,
    /// Equilibrium criteria of the suction path before shearing: relative tolerance of every stress-controlled pair's mean stress.
    pub stress_tolerance: f64,
    /// Unbalanced force ratio below which the state is quasi-static.
    pub ufr_tolerance: f64,
    /// Give up (with an error) after this many steps.
    pub max_steps: u64,
    /// Under suction: a capillary update as soon as the sample is at rest between scheduled updates, at which
    /// the equilibrium is judged (model.md §3.7). Left out of the resolved scenario when false.
    #[serde(skip_serializing_if = "is_false")]
    pub update_at_rest: bool,
}

impl Default for Triaxial {
    fn default() -> Self {
        Self {
            sigma3: Pressure(100e3),
            suction: Pressure(0.0),
            suction_path: SuctionPath::Steps,
            axis: None,
            strain_per_step: 0.002 / 10_000.0,
            strain_rate: None,
            rate_control: RateControl::Fixed,
            inertial_number: 5e-4,
            max_strain_per_step: 5e-6,
            target_axial_strain: 0.2,
            record_every: None,
            snapshots: vec![0.0, 0.02, 0.2],
            friction: None,
            damping: None,
            stress_tolerance: 0.01,
            ufr_tolerance: 1e-3,
            max_steps: 5_000_000,
            update_at_rest: false,
        }
    }
}
