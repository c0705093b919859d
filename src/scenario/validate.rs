//! Range checks of a parsed scenario. Every check names the field as it is written in the file.

use super::{
    Consolidate, Desaturation, Material, Prepare, Sample, Scenario, ScenarioError, Stage, Triaxial,
};
use crate::dem::{ContactLaw, MAX_TIMESTEP_FACTOR, timestep_scale};

type Check = Result<(), ScenarioError>;

/// Every error a validation finds, in the order of the file (a user fixes them all in one go).
#[derive(Default)]
pub(crate) struct Found(pub(crate) Vec<ScenarioError>);

impl Found {
    fn add(&mut self, c: Check) {
        if let Err(e) = c {
            self.0.push(e);
        }
    }
}

fn positive(field: &str, v: f64) -> Check {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            v,
            "must be positive and finite",
        ))
    }
}

fn non_negative(field: &str, v: f64) -> Check {
    if v >= 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ScenarioError::invalid(
            field,
            v,
            "must be non-negative and finite",
        ))
    }
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64, what: &str) -> Check {
    if v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ScenarioError::invalid(field, v, what))
    }
}

/// sqrt(m(R_min)/K_n,max) for the scenario's material and PSD (model.md §2.4).
pub fn timestep_bound_scale(scenario: &Scenario) -> f64 {
    let psd = &scenario.sample.psd;
    let r_min = psd.first().map_or(0.0, |p| p.0.0) / 2.0;
    let r_max = psd.last().map_or(0.0, |p| p.0.0) / 2.0;
    let m = &scenario.material;
    timestep_scale(
        &m.law(),
        m.solid_density.0 * m.density_scaling,
        r_min,
        r_max,
    )
}

/// The contact law the scenario describes.
pub fn contact_law(scenario: &Scenario) -> ContactLaw {
    scenario.material.law()
}

/// The `[material]` checks: the material's own keys, then every law's (`crate::dem::laws`).
fn check_material(f: &mut Found, m: &Material) {
    f.add(positive("material.solid_density", m.solid_density.0));
    f.add(positive("material.density_scaling", m.density_scaling));
    f.add(non_negative("material.friction", m.friction));
    f.add(damping("material.damping", Some(m.damping)));
    f.add(
        m.laws.check(m.contact_law).map_err(|e| {
            ScenarioError::invalid(format!("material.{}", e.field), e.value, e.reason)
        }),
    );
}

fn friction(field: &str, v: Option<f64>) -> Check {
    v.map_or(Ok(()), |mu| non_negative(field, mu))
}

fn damping(field: &str, v: Option<f64>) -> Check {
    v.map_or(Ok(()), |a| {
        in_range(field, a, 0.0, 0.99, "must lie in [0, 0.99]")
    })
}

fn at_least_one(field: impl Into<String>, v: u64) -> Check {
    if v == 0 {
        return Err(ScenarioError::invalid(field, 0, "must be at least 1"));
    }
    Ok(())
}

fn equilibrium(f: &mut Found, prefix: &str, tol: f64, ufr: f64, max_steps: u64) {
    f.add(positive(&format!("{prefix}.stress_tolerance"), tol));
    f.add(positive(&format!("{prefix}.ufr_tolerance"), ufr));
    f.add(at_least_one(format!("{prefix}.max_steps"), max_steps));
}

impl Scenario {
    /// Refuse impossible values (model.md §7), naming the field: every error found, one
    /// `ScenarioError::Several` when there are more than one.
    pub fn validate(&self) -> Check {
        let mut f = Found::default();
        self.collect_errors(&mut f);
        ScenarioError::from_list(f.0)
    }

    /// Push every impossible value of the scenario onto `f`.
    pub(crate) fn collect_errors(&self, f: &mut Found) {
        validate_sample(f, &self.sample);
        check_material(f, &self.material);
        self.validate_dem(f);
        self.validate_capillary(f);
        f.add(self.validate_pm());
        if self.stages.is_empty() {
            f.add(Err(ScenarioError::invalid(
                "stages",
                "[]",
                "at least one stage is needed",
            )));
        }
        for (k, stage) in self.stages.iter().enumerate() {
            stage.validate(f, &format!("stages[{k}]"));
        }
        f.add(at_least_one(
            "output.series_every",
            self.output.series_every,
        ));
        if self.output.vtk_every > 0 && !self.output.vtk {
            f.add(Err(ScenarioError::invalid(
                "output.vtk_every",
                self.output.vtk_every,
                "asks for VTK frames while output.vtk = false (set output.vtk = true or leave vtk_every out)",
            )));
        }
    }

    fn validate_dem(&self, f: &mut Found) {
        let d = &self.dem;
        f.add(positive("dem.timestep_factor", d.timestep_factor));
        if d.timestep_factor > MAX_TIMESTEP_FACTOR {
            f.add(Err(ScenarioError::invalid(
                "dem.timestep_factor",
                d.timestep_factor,
                format!("above the stability bound {MAX_TIMESTEP_FACTOR} (model.md §2.4)"),
            )));
        }
        if let Some(dt) = d.timestep {
            let bound = MAX_TIMESTEP_FACTOR * timestep_bound_scale(self);
            if let Err(e) = positive("dem.timestep", dt.0) {
                f.add(Err(e));
            } else if dt.0 > bound {
                f.add(Err(ScenarioError::invalid(
                    "dem.timestep",
                    format!("{:e} s", dt.0),
                    format!("above the critical bound {bound:e} s (0.5·sqrt(m(R_min)/K_n,max))"),
                )));
            }
        }
        f.add(positive("dem.skin", d.skin));
        f.add(positive("dem.servo_gain", d.servo_gain));
        f.add(positive("dem.max_wall_step", d.max_wall_step));
        f.add(at_least_one("dem.check_every", d.check_every));
    }

    fn validate_capillary(&self, f: &mut Found) {
        let c = &self.capillary;
        f.add(non_negative("capillary.suction", c.suction.0));
        f.add(positive("capillary.surface_tension", c.surface_tension.0));
        if c.lattice < 101 || c.lattice.is_multiple_of(2) {
            f.add(Err(ScenarioError::invalid(
                "capillary.lattice",
                c.lattice,
                "must be odd and at least 101",
            )));
        }
        f.add(at_least_one("capillary.update_interval", c.update_interval));
        let t = c.contact_angle.0;
        if !(t.is_finite() && (0.0..=crate::capillary::MAX_CONTACT_ANGLE).contains(&t)) {
            f.add(Err(ScenarioError::invalid(
                "capillary.contact_angle",
                format!("{t} rad ({:.4} deg)", t.to_degrees()),
                "must be finite, between 0 and 80 deg (e.g. \"30deg\")",
            )));
        }
        f.add(positive("capillary.adaptive_fraction", c.adaptive_fraction));
    }

    fn validate_pm(&self) -> Check {
        if let Some(v) = self.pm.voxel {
            positive("pm.voxel", v.0)?;
            // Only a generated cloud's smallest diameter is known here (a packing's is checked when it is read).
            let s = &self.sample;
            if s.from.is_none() && s.packing.is_none() {
                let d_min = s.psd.first().map_or(0.0, |p| p.0.0);
                check_voxel("pm.voxel", v.0, d_min, None)?;
            }
        }
        let access = self.pm.access.as_str();
        if access == "none" {
            return Ok(());
        }
        let faces = access.strip_prefix("faces=").ok_or_else(|| {
            ScenarioError::invalid(
                "pm.access",
                format!("{access:?}"),
                "must be \"none\" or \"faces=x-,x+,...\"",
            )
        })?;
        for f in faces.split(',') {
            if !["x-", "x+", "y-", "y+", "z-", "z+"].contains(&f.trim()) {
                return Err(ScenarioError::invalid(
                    "pm.access",
                    format!("{access:?}"),
                    format!("unknown face `{f}`"),
                ));
            }
        }
        Ok(())
    }
}

/// The fewest spheres of a generated cloud: the prepare stage's servo equilibrates the mean stress of the
/// box, which needs a force network between the walls; below this the unbalanced force ratio never settles
/// (model.md §5.1: 20 spheres reach equilibrium, a single one never does).
pub const MIN_PARTICLES: usize = 20;

/// The fewest voxels across the smallest particle diameter of a pore-morphology grid: coarser, a sphere is
/// a few voxels and the drained volume, hence Sr, is dominated by the discretisation (model.md §4; the
/// default voxel R_min/6 gives 12).
pub const MIN_VOXELS_PER_DIAMETER: f64 = 4.0;

/// Refuse a voxel coarser than `MIN_VOXELS_PER_DIAMETER` across `d_min`, or larger than the shortest side of
/// the box (`side`, when known). `field` names the voxel in messages (`pm.voxel`, `--voxel`).
pub fn check_voxel(field: &str, voxel: f64, d_min: f64, side: Option<f64>) -> Check {
    if let Some(side) = side
        && voxel > side
    {
        return Err(ScenarioError::invalid(
            field,
            format!("{voxel:e} m"),
            format!("larger than the box (its shortest side is {side:e} m)"),
        ));
    }
    if d_min > 0.0 && voxel * MIN_VOXELS_PER_DIAMETER > d_min {
        return Err(ScenarioError::invalid(
            field,
            format!("{voxel:e} m"),
            format!(
                "gives {:.2} voxels across the smallest diameter {d_min:e} m; at least \
                 {MIN_VOXELS_PER_DIAMETER} are needed (at most {:e} m, model.md §4)",
                d_min / voxel,
                d_min / MIN_VOXELS_PER_DIAMETER
            ),
        ));
    }
    Ok(())
}

/// Keys a scenario may not give together, since one of them would be ignored: (section or stage, key that
/// wins, key it overrides). Checked on the file as written, so that a default is no conflict.
pub(crate) const CONFLICTS: [(&str, &str, &str); 6] = [
    ("dem", "timestep", "timestep_factor"),
    ("sample", "packing", "n"),
    ("sample", "packing", "seed"),
    ("sample", "packing", "initial_porosity"),
    ("stages", "strain_rate", "strain_per_step"),
    ("stages", "target_void_ratio", "friction_prep"),
];

/// Every pair of keys of the file `doc` (as written, before defaults) of which one silently overrides the
/// other.
pub(crate) fn conflicts(doc: &toml::Table, f: &mut Found) {
    let mut tables: Vec<(String, &toml::Table)> = Vec::new();
    for section in ["dem", "sample"] {
        if let Some(t) = doc.get(section).and_then(toml::Value::as_table) {
            tables.push((section.to_string(), t));
        }
    }
    if let Some(stages) = doc.get("stages").and_then(toml::Value::as_array) {
        for (k, st) in stages.iter().enumerate() {
            if let Some(t) = st.as_table() {
                tables.push((format!("stages[{k}]"), t));
            }
        }
    }
    for (prefix, table) in tables {
        let section = prefix.split('[').next().unwrap_or_default();
        for (sec, wins, loses) in CONFLICTS {
            if sec != section {
                continue;
            }
            if let (Some(w), Some(l)) = (table.get(wins), table.get(loses)) {
                f.add(Err(ScenarioError::invalid(
                    format!("{prefix}.{loses}"),
                    l,
                    format!(
                        "conflicts with {prefix}.{wins} = {w}, which overrides it: give only one of them"
                    ),
                )));
            }
        }
    }
}

fn validate_sample(f: &mut Found, s: &Sample) {
    if s.from.is_none() && s.packing.is_none() && s.n < MIN_PARTICLES {
        f.add(Err(ScenarioError::invalid(
            "sample.n",
            s.n,
            format!(
                "must be at least {MIN_PARTICLES}: fewer spheres cannot reach the stress-controlled \
                 equilibrium of a stage (model.md §5.1)"
            ),
        )));
    }
    if s.from.is_some() && s.packing.is_some() {
        f.add(Err(ScenarioError::invalid(
            "sample.packing",
            format!("{:?}", s.packing.as_deref().unwrap_or_default()),
            "cannot be combined with sample.from",
        )));
    }
    f.add(validate_psd(&s.psd));
    f.add(in_range(
        "sample.initial_porosity",
        s.initial_porosity,
        0.5,
        0.99,
        "must lie in [0.5, 0.99] (a loose cloud)",
    ));
}

/// (diameter, percent passing) rows: positive diameters, strictly increasing, percents from 0 to 100 and
/// never decreasing.
fn validate_psd(psd: &[(crate::units::Length, f64)]) -> Check {
    if psd.len() < 2 {
        return Err(ScenarioError::invalid(
            "sample.psd",
            psd.len(),
            "needs at least two (diameter, percent) rows",
        ));
    }
    for (k, (d, pct)) in psd.iter().enumerate() {
        positive(&format!("sample.psd[{k}].diameter"), d.0)?;
        in_range(
            &format!("sample.psd[{k}].percent"),
            *pct,
            0.0,
            100.0,
            "percent passing must lie in [0, 100]",
        )?;
    }
    let (d_min, d_max) = (psd[0].0.0, psd[psd.len() - 1].0.0);
    if d_min > d_max {
        return Err(ScenarioError::invalid(
            "sample.psd",
            format!("D_min = {d_min:e} m, D_max = {d_max:e} m"),
            "D_min > D_max: diameters must increase",
        ));
    }
    for k in 1..psd.len() {
        if psd[k].0.0 <= psd[k - 1].0.0 {
            return Err(ScenarioError::invalid(
                format!("sample.psd[{k}].diameter"),
                psd[k].0.0,
                "diameters must increase strictly",
            ));
        }
        if psd[k].1 < psd[k - 1].1 {
            return Err(ScenarioError::invalid(
                format!("sample.psd[{k}].percent"),
                psd[k].1,
                "percent passing must not decrease (PSD not monotone)",
            ));
        }
    }
    if psd[0].1 != 0.0 || psd[psd.len() - 1].1 != 100.0 {
        return Err(ScenarioError::invalid(
            "sample.psd",
            format!("{} % .. {} %", psd[0].1, psd[psd.len() - 1].1),
            "must run from 0 % at D_min to 100 % at D_max",
        ));
    }
    Ok(())
}

impl Stage {
    /// Push the impossible values of the stage at `prefix` (e.g. `stages[0]`) onto `f`.
    fn validate(&self, f: &mut Found, prefix: &str) {
        match self {
            Stage::Prepare(st) => validate_prepare(f, prefix, st),
            Stage::Consolidate(st) => validate_consolidate(f, prefix, st),
            Stage::Desaturation(st) => validate_desaturation(f, prefix, st),
            Stage::Triaxial(st) => validate_triaxial(f, prefix, st),
        }
    }
}

fn validate_prepare(f: &mut Found, p: &str, st: &Prepare) {
    f.add(positive(&format!("{p}.pressure"), st.pressure.0));
    f.add(non_negative(
        &format!("{p}.friction_prep"),
        st.friction_prep,
    ));
    f.add(friction(&format!("{p}.friction"), st.friction));
    f.add(damping(&format!("{p}.damping"), st.damping));
    if let Some(e) = st.target_void_ratio {
        f.add(positive(&format!("{p}.target_void_ratio"), e));
    }
    equilibrium(f, p, st.stress_tolerance, st.ufr_tolerance, st.max_steps);
}

fn validate_consolidate(f: &mut Found, p: &str, st: &Consolidate) {
    f.add(positive(&format!("{p}.pressure"), st.pressure.0));
    f.add(friction(&format!("{p}.friction"), st.friction));
    f.add(damping(&format!("{p}.damping"), st.damping));
    equilibrium(f, p, st.stress_tolerance, st.ufr_tolerance, st.max_steps);
}

fn validate_desaturation(f: &mut Found, p: &str, st: &Desaturation) {
    f.add(positive(&format!("{p}.net_stress"), st.net_stress.0));
    if st.suctions.is_empty() {
        f.add(Err(ScenarioError::invalid(
            format!("{p}.suctions"),
            "[]",
            "needs at least one suction",
        )));
    }
    for (i, suction) in st.suctions.iter().enumerate() {
        f.add(non_negative(&format!("{p}.suctions[{i}]"), suction.0));
    }
    f.add(friction(&format!("{p}.friction"), st.friction));
    f.add(damping(&format!("{p}.damping"), st.damping));
    equilibrium(f, p, st.stress_tolerance, st.ufr_tolerance, st.max_steps);
}

fn validate_triaxial(f: &mut Found, p: &str, st: &Triaxial) {
    f.add(positive(&format!("{p}.sigma3"), st.sigma3.0));
    f.add(non_negative(&format!("{p}.suction"), st.suction.0));
    f.add(positive(
        &format!("{p}.strain_per_step"),
        st.strain_per_step,
    ));
    if let Some(r) = st.strain_rate {
        f.add(positive(&format!("{p}.strain_rate"), r.0));
    }
    f.add(in_range(
        &format!("{p}.inertial_number"),
        st.inertial_number,
        1e-7,
        1e-2,
        "a quasi-static shear needs 0 < I ≤ 1e-2 (model.md §5.4)",
    ));
    f.add(in_range(
        &format!("{p}.max_strain_per_step"),
        st.max_strain_per_step,
        1e-12,
        1e-3,
        "a strain per step above 1e-3 moves a wall through a grain's overlap in a few steps",
    ));
    f.add(in_range(
        &format!("{p}.target_axial_strain"),
        st.target_axial_strain,
        f64::MIN_POSITIVE,
        0.6,
        "must lie in (0, 0.6]",
    ));
    if st.record_every == Some(0) {
        f.add(at_least_one(format!("{p}.record_every"), 0));
    }
    for (i, e) in st.snapshots.iter().enumerate() {
        f.add(in_range(
            &format!("{p}.snapshots[{i}]"),
            *e,
            0.0,
            st.target_axial_strain,
            "must lie in [0, target_axial_strain]",
        ));
    }
    f.add(friction(&format!("{p}.friction"), st.friction));
    f.add(damping(&format!("{p}.damping"), st.damping));
    equilibrium(f, p, st.stress_tolerance, st.ufr_tolerance, st.max_steps);
}
