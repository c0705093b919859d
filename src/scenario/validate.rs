//! Range checks of a parsed scenario. Every check names the field as it is written in the file.

use super::{Material, Scenario, ScenarioError, Stage};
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
        let s = &self.sample;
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
        if s.psd.len() < 2 {
            return Err(ScenarioError::invalid(
                "sample.psd",
                s.psd.len(),
                "needs at least two (diameter, percent) rows",
            ));
        }
        for (k, (d, pct)) in s.psd.iter().enumerate() {
            positive(&format!("sample.psd[{k}].diameter"), d.0)?;
            in_range(
                &format!("sample.psd[{k}].percent"),
                *pct,
                0.0,
                100.0,
                "percent passing must lie in [0, 100]",
            )?;
        }
        let (d_min, d_max) = (s.psd[0].0.0, s.psd[s.psd.len() - 1].0.0);
        if d_min > d_max {
            return Err(ScenarioError::invalid(
                "sample.psd",
                format!("D_min = {d_min:e} m, D_max = {d_max:e} m"),
                "D_min > D_max: diameters must increase",
            ));
        }
        for k in 1..s.psd.len() {
            if s.psd[k].0.0 <= s.psd[k - 1].0.0 {
                return Err(ScenarioError::invalid(
                    format!("sample.psd[{k}].diameter"),
                    s.psd[k].0.0,
                    "diameters must increase strictly",
                ));
            }
            if s.psd[k].1 < s.psd[k - 1].1 {
                return Err(ScenarioError::invalid(
                    format!("sample.psd[{k}].percent"),
                    s.psd[k].1,
                    "percent passing must not decrease (PSD not monotone)",
                ));
            }
        }
        if s.psd[0].1 != 0.0 || s.psd[s.psd.len() - 1].1 != 100.0 {
            return Err(ScenarioError::invalid(
                "sample.psd",
                format!("{} % .. {} %", s.psd[0].1, s.psd[s.psd.len() - 1].1),
                "must run from 0 % at D_min to 100 % at D_max",
            ));
        }
        in_range(
            "sample.initial_porosity",
            s.initial_porosity,
            0.5,
            0.99,
            "must lie in [0.5, 0.99] (a loose cloud)",
        )?;

        check_material(&self.material)?;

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
        positive("capillary.adaptive_fraction", c.adaptive_fraction)?;

        if let Some(v) = self.pm.voxel {
            positive("pm.voxel", v.0)?;
        }
        let access = self.pm.access.as_str();
        if access != "none" {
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
        }

        if self.stages.is_empty() {
            return Err(ScenarioError::invalid(
                "stages",
                "[]",
                "at least one stage is needed",
            ));
        }
        for (k, stage) in self.stages.iter().enumerate() {
            let p = format!("stages[{k}]");
            match stage {
                Stage::Prepare(st) => {
                    positive(&format!("{p}.pressure"), st.pressure.0)?;
                    non_negative(&format!("{p}.friction_prep"), st.friction_prep)?;
                    friction(&format!("{p}.friction"), st.friction)?;
                    damping(&format!("{p}.damping"), st.damping)?;
                    if let Some(e) = st.target_void_ratio {
                        positive(&format!("{p}.target_void_ratio"), e)?;
                    }
                    equilibrium(&p, st.stress_tolerance, st.ufr_tolerance, st.max_steps)?;
                }
                Stage::Consolidate(st) => {
                    positive(&format!("{p}.pressure"), st.pressure.0)?;
                    friction(&format!("{p}.friction"), st.friction)?;
                    damping(&format!("{p}.damping"), st.damping)?;
                    equilibrium(&p, st.stress_tolerance, st.ufr_tolerance, st.max_steps)?;
                }
                Stage::Desaturation(st) => {
                    positive(&format!("{p}.net_stress"), st.net_stress.0)?;
                    if st.suctions.is_empty() {
                        return Err(ScenarioError::invalid(
                            format!("{p}.suctions"),
                            "[]",
                            "needs at least one suction",
                        ));
                    }
                    for (i, s) in st.suctions.iter().enumerate() {
                        non_negative(&format!("{p}.suctions[{i}]"), s.0)?;
                    }
                    friction(&format!("{p}.friction"), st.friction)?;
                    damping(&format!("{p}.damping"), st.damping)?;
                    equilibrium(&p, st.stress_tolerance, st.ufr_tolerance, st.max_steps)?;
                }
                Stage::Triaxial(st) => {
                    positive(&format!("{p}.sigma3"), st.sigma3.0)?;
                    non_negative(&format!("{p}.suction"), st.suction.0)?;
                    positive(&format!("{p}.strain_per_step"), st.strain_per_step)?;
                    if let Some(r) = st.strain_rate {
                        positive(&format!("{p}.strain_rate"), r.0)?;
                    }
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
                    equilibrium(&p, st.stress_tolerance, st.ufr_tolerance, st.max_steps)?;
                }
            }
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
}
