//! One capillary update of a packing (model.md §3): interfaces, then per-particle integration, in parallel over
//! particles with no shared accumulation (bitwise the same for any thread count).

use super::error::CapillaryError;
use super::integrate::{LatticeScratch, MAX_CAPS, ParticleProblem, lattice_interface_on};
use super::interfaces::{Interfaces, interfaces_valid, validate};
use super::kernels::Build;
use super::lattice::Lattice;
use super::triangle::Wetting;
use super::{CapillaryOptions, CapillaryResult, Integration, MAX_CONTACT_ANGLE, ParticleInterface};
use glam::DVec3;
use rayon::prelude::*;

/// Smallest lattice accepted (model.md §3.7 table).
pub const MIN_LATTICE: usize = 101;
/// Largest lattice accepted (point indices are 32-bit).
pub const MAX_LATTICE: usize = (u32::MAX / 2) as usize;

/// The capillary model with validated options and its binned lattice (computed once).
#[derive(Debug, Clone)]
pub struct CapillaryModel {
    opts: CapillaryOptions,
    lattice: Lattice,
}

/// Check the options of model.md §3.7: lattice odd and ≥ 101, γ positive and finite, 0 ≤ θ ≤ 80°.
pub fn validate_options(opts: &CapillaryOptions) -> Result<(), CapillaryError> {
    let g = opts.surface_tension;
    if !(g.is_finite() && g > 0.0) {
        return Err(CapillaryError::Option {
            field: "surface_tension",
            value: g.to_string(),
            reason: "must be positive and finite (N/m)",
        });
    }
    let t = opts.contact_angle;
    if !(t.is_finite() && (0.0..=MAX_CONTACT_ANGLE).contains(&t)) {
        return Err(CapillaryError::Option {
            field: "contact_angle",
            value: format!("{t} rad ({:.4} deg)", t.to_degrees()),
            reason: "must be finite, between 0 and 80 deg",
        });
    }
    let p = opts.lattice;
    if p.is_multiple_of(2) || p < MIN_LATTICE {
        return Err(CapillaryError::Option {
            field: "lattice",
            value: p.to_string(),
            reason: "must be odd and at least 101 (P = 2N + 1)",
        });
    }
    if p > MAX_LATTICE {
        return Err(CapillaryError::Option {
            field: "lattice",
            value: p.to_string(),
            reason: "too large (at most 2147483647)",
        });
    }
    Ok(())
}

impl CapillaryModel {
    /// Validate `opts` and build the lattice.
    pub fn new(opts: CapillaryOptions) -> Result<Self, CapillaryError> {
        validate_options(&opts)?;
        Ok(Self {
            lattice: Lattice::new(opts.lattice),
            opts,
        })
    }

    /// The options the model was built with.
    pub fn options(&self) -> &CapillaryOptions {
        &self.opts
    }

    /// The surface lattice of the model (model.md §3.4).
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }

    /// Interfaces and capillary forces of every particle at suction `suction` (Pa). s = 0 is the saturated
    /// state: no bridges, every particle dry. s < 0 or non-finite is an error.
    pub fn compute(
        &self,
        centres: &[DVec3],
        radii: &[f64],
        suction: f64,
    ) -> Result<CapillaryResult, CapillaryError> {
        validate(centres, radii, suction)?;
        let gamma = self.opts.surface_tension;
        let (no_root, theta) = (self.opts.no_toroidal_root, self.opts.contact_angle);
        let ifs = interfaces_valid(centres, radii, suction, gamma, no_root, theta)?;
        let particles = self.integrate(&ifs, radii, suction)?;
        Ok(CapillaryResult {
            particles,
            bridges: ifs.bridges,
        })
    }

    /// Per-particle integration of given interfaces (model.md §3.5–3.6 / 3.8), in input order.
    pub fn integrate(
        &self,
        ifs: &Interfaces,
        radii: &[f64],
        suction: f64,
    ) -> Result<Vec<ParticleInterface>, CapillaryError> {
        assert_eq!(
            ifs.particles(),
            radii.len(),
            "interfaces of another packing"
        );
        let (gamma, theta) = (self.opts.surface_tension, self.opts.contact_angle);
        match self.opts.integration {
            Integration::Lattice => {
                if let Some(index) = (0..radii.len()).find(|&p| ifs.caps(p).len() > MAX_CAPS) {
                    return Err(CapillaryError::TooManyCaps {
                        index,
                        caps: ifs.caps(index).len(),
                        max: MAX_CAPS,
                    });
                }
                let line_cap = self.opts.line_cap;
                let wetting = Wetting::new(self.opts.contact_angle);
                // The instruction set is chosen once for the whole update.
                let build = Build::best();
                Ok((0..radii.len())
                    .into_par_iter()
                    .with_min_len(64)
                    .map_init(
                        || LatticeScratch::new(&self.lattice),
                        |scratch, p| {
                            let problem = ParticleProblem {
                                caps: ifs.caps(p),
                                radius: radii[p],
                                suction,
                                gamma,
                                line_cap,
                                wetting,
                            };
                            lattice_interface_on(build, scratch, &self.lattice, problem)
                        },
                    )
                    .collect())
            }
            Integration::Exact => Ok((0..radii.len())
                .into_par_iter()
                .with_min_len(64)
                .map(|p| {
                    let (caps, r) = (ifs.caps(p), radii[p]);
                    super::exact::interface_with_angle(caps, r, suction, gamma, theta)
                })
                .collect()),
        }
    }
}
