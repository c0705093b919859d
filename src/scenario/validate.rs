//! Range checks of a parsed scenario. Every check names the field as it is written in the file.

use super::{
    Consolidate, Desaturation, Material, Prepare, Sample, Scenario, ScenarioError, Stage, Triaxial,
};
use crate::dem::{ContactLaw, MAX_TIMESTEP_FACTOR, timestep_scale};

type Check = Result<(), ScenarioError>;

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
fn check_material(m: &Material) -> Check {
    positive("material.solid_density", m.solid_density.0)?;
    positive("material.density_scaling", m.density_scaling)?;
    non_negative("material.friction", m.friction)?;
    damping("material.damping", Some(m.damping))?;
    m.laws
        .check(m.contact_law)
        .map_err(|e| ScenarioError::invalid(format!("material.{}", e.field), e.value, e.reason))
}

fn friction(field: &str, v: Option<f64>) -> Check {
    v.map_or(Ok(()), |mu| non_negative(field, mu))
}

fn damping(field: &str, v: Option<f64>) -> Check {
    v.map_or(Ok(()), |a| {
        in_range(field, a, 0.0, 0.99, "must lie in [0, 0.99]")
    })
}

fn equilibrium(prefix: &str, tol: f64, ufr: f64, max_steps: u64) -> Check {
    positive(&format!("{prefix}.stress_tolerance"), tol)?;
    positive(&format!("{prefix}.ufr_tolerance"), ufr)?;
    if max_steps == 0 {
        return Err(ScenarioError::invalid(
            format!("{prefix}.max_steps"),
            0,
            "must be at least 1",
        ));
    }
    Ok(())
}

impl Scenario {
    /// Refuse impossible values (model.md §7), naming the field.
    pub fn validate(&self) -> Check {
        validate_sample(&self.sample)?;
        check_material(&self.material)?;
        self.validate_dem()?;
        self.validate_capillary()?;
        self.validate_pm()?;
        if self.stages.is_empty() {
            return Err(ScenarioError::invalid(
                "stages",
                "[]",
                "at least one stage is needed",
            ));
        }
        for (k, stage) in self.stages.iter().enumerate() {
            stage.validate(&format!("stages[{k}]"))?;
        }
        if self.output.series_every == 0 {
            return Err(ScenarioError::invalid(
                "output.series_every",
                0,
                "must be at least 1",
            ));
        }
        Ok(())
    }

    fn validate_dem(&self) -> Check {
        let d = &self.dem;
        positive("dem.timestep_factor", d.timestep_factor)?;
        if d.timestep_factor > MAX_TIMESTEP_FACTOR {
            return Err(ScenarioError::invalid(
                "dem.timestep_factor",
                d.timestep_factor,
                format!("above the stability bound {MAX_TIMESTEP_FACTOR} (model.md §2.4)"),
            ));
        }
        if let Some(dt) = d.timestep {
            positive("dem.timestep", dt.0)?;
            let bound = MAX_TIMESTEP_FACTOR * timestep_bound_scale(self);
            if dt.0 > bound {
                return Err(ScenarioError::invalid(
                    "dem.timestep",
                    format!("{:e} s", dt.0),
                    format!("above the critical bound {bound:e} s (0.5·sqrt(m(R_min)/K_n,max))"),
                ));
            }
        }
        positive("dem.skin", d.skin)?;
        positive("dem.servo_gain", d.servo_gain)?;
        positive("dem.max_wall_step", d.max_wall_step)?;
        if d.check_every == 0 {
            return Err(ScenarioError::invalid(
                "dem.check_every",
                0,
                "must be at least 1",
            ));
        }
        Ok(())
    }

    fn validate_capillary(&self) -> Check {
        let c = &self.capillary;
        non_negative("capillary.suction", c.suction.0)?;
        positive("capillary.surface_tension", c.surface_tension.0)?;
        if c.lattice < 101 || c.lattice.is_multiple_of(2) {
            return Err(ScenarioError::invalid(
                "capillary.lattice",
                c.lattice,
                "must be odd and at least 101",
            ));
        }
        if c.update_interval == 0 {
            return Err(ScenarioError::invalid(
                "capillary.update_interval",
                0,
                "must be at least 1",
            ));
        }
        let t = c.contact_angle.0;
        if !(t.is_finite() && (0.0..=crate::capillary::MAX_CONTACT_ANGLE).contains(&t)) {
            return Err(ScenarioError::invalid(
                "capillary.contact_angle",
                format!("{t} rad ({:.4} deg)", t.to_degrees()),
                "must be finite, between 0 and 80 deg (e.g. \"30deg\")",
            ));
        }
        positive("capillary.adaptive_fraction", c.adaptive_fraction)
    }

    fn validate_pm(&self) -> Check {
        if let Some(v) = self.pm.voxel {
            positive("pm.voxel", v.0)?;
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

fn validate_sample(s: &Sample) -> Check {
    if s.n == 0 && s.from.is_none() && s.packing.is_none() {
        return Err(ScenarioError::invalid("sample.n", 0, "must be at least 1"));
    }
    if s.from.is_some() && s.packing.is_some() {
        return Err(ScenarioError::invalid(
            "sample.packing",
            format!("{:?}", s.packing.as_deref().unwrap_or_default()),
            "cannot be combined with sample.from",
        ));
    }
    validate_psd(&s.psd)?;
    in_range(
        "sample.initial_porosity",
        s.initial_porosity,
        0.5,
        0.99,
        "must lie in [0.5, 0.99] (a loose cloud)",
    )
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
    /// Refuse impossible values of the stage at `prefix` (e.g. `stages[0]`).
    fn validate(&self, prefix: &str) -> Check {
        match self {
            Stage::Prepare(st) => validate_prepare(prefix, st),
            Stage::Consolidate(st) => validate_consolidate(prefix, st),
            Stage::Desaturation(st) => validate_desaturation(prefix, st),
            Stage::Triaxial(st) => validate_triaxial(prefix, st),
        }
    }
}

fn validate_prepare(p: &str, st: &Prepare) -> Check {
    positive(&format!("{p}.pressure"), st.pressure.0)?;
    non_negative(&format!("{p}.friction_prep"), st.friction_prep)?;
    friction(&format!("{p}.friction"), st.friction)?;
    damping(&format!("{p}.damping"), st.damping)?;
    if let Some(e) = st.target_void_ratio {
        positive(&format!("{p}.target_void_ratio"), e)?;
    }
    equilibrium(p, st.stress_tolerance, st.ufr_tolerance, st.max_steps)
}

fn validate_consolidate(p: &str, st: &Consolidate) -> Check {
    positive(&format!("{p}.pressure"), st.pressure.0)?;
    friction(&format!("{p}.friction"), st.friction)?;
    damping(&format!("{p}.damping"), st.damping)?;
    equilibrium(p, st.stress_tolerance, st.ufr_tolerance, st.max_steps)
}

fn validate_desaturation(p: &str, st: &Desaturation) -> Check {
    positive(&format!("{p}.net_stress"), st.net_stress.0)?;
    if st.suctions.is_empty() {
        return Err(ScenarioError::invalid(
            format!("{p}.suctions"),
            "[]",
            "needs at least one suction",
        ));
    }
    for (i, suction) in st.suctions.iter().enumerate() {
        non_negative(&format!("{p}.suctions[{i}]"), suction.0)?;
    }
    friction(&format!("{p}.friction"), st.friction)?;
    damping(&format!("{p}.damping"), st.damping)?;
    equilibrium(p, st.stress_tolerance, st.ufr_tolerance, st.max_steps)
}

fn validate_triaxial(p: &str, st: &Triaxial) -> Check {
    positive(&format!("{p}.sigma3"), st.sigma3.0)?;
    non_negative(&format!("{p}.suction"), st.suction.0)?;
    positive(&format!("{p}.strain_per_step"), st.strain_per_step)?;
    if let Some(r) = st.strain_rate {
        positive(&format!("{p}.strain_rate"), r.0)?;
    }
    in_range(
        &format!("{p}.inertial_number"),
        st.inertial_number,
        1e-7,
        1e-2,
        "a quasi-static shear needs 0 < I ≤ 1e-2 (model.md §5.4)",
    )?;
    in_range(
        &format!("{p}.max_strain_per_step"),
        st.max_strain_per_step,
        1e-12,
        1e-3,
        "a strain per step above 1e-3 moves a wall through a grain's overlap in a few steps",
    )?;
    in_range(
        &format!("{p}.target_axial_strain"),
        st.target_axial_strain,
        f64::MIN_POSITIVE,
        0.6,
        "must lie in (0, 0.6]",
    )?;
    if st.record_every == Some(0) {
        return Err(ScenarioError::invalid(
            format!("{p}.record_every"),
            0,
            "must be at least 1",
        ));
    }
    for (i, e) in st.snapshots.iter().enumerate() {
        in_range(
            &format!("{p}.snapshots[{i}]"),
            *e,
            0.0,
            st.target_axial_strain,
            "must lie in [0, target_axial_strain]",
        )?;
    }
    friction(&format!("{p}.friction"), st.friction)?;
    damping(&format!("{p}.damping"), st.damping)?;
    equilibrium(p, st.stress_tolerance, st.ufr_tolerance, st.max_steps)
}
