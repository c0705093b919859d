//! Exact Young–Laplace pendular bridges (model.md §3.9): the axisymmetric meniscus between two spheres at
//! given suction and contact angle, solved on the stable (larger-neck) branch, with its filling angles,
//! volume, force and rupture gap. `young_laplace_bridge` solves one bridge directly (traced profiles, about a
//! millisecond); `YoungLaplaceTable` tabulates one (suction, θ, radius range) once and solves each bridge on
//! the interpolant (about a microsecond), falling back to the direct solve outside its domain.

mod bridge;
mod profile;
mod table;

use std::f64::consts::PI;
use std::sync::{Arc, Mutex};

/// One solved pendular bridge, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YoungLaplaceBridge {
    /// Filling angle on A: half-angle of the wetted cap (rad).
    pub delta_a: f64,
    /// Filling angle on B (rad).
    pub delta_b: f64,
    /// Neck radius y₀ (m): the profile's smallest radius (it may lie inside a sphere's shadow, behind the
    /// contact, for overlapping or very unequal spheres with θ > 0).
    pub neck: f64,
    /// Meridian radius of curvature at the neck (m): 1/(s/γ + 1/y₀).
    pub meridian: f64,
    /// Liquid volume between the meniscus and the two spheres (m³).
    pub volume: f64,
    /// Capillary force on each sphere, attraction positive (N): 2πγ·y₀ + π·y₀²·s.
    pub force: f64,
}

fn to_si(b: &bridge::Solved, ell: f64, suction: f64, gamma: f64) -> YoungLaplaceBridge {
    let neck = b.neck * ell;
    YoungLaplaceBridge {
        delta_a: b.delta.0,
        delta_b: b.delta.1,
        neck,
        meridian: 1.0 / (suction / gamma + 1.0 / neck),
        volume: b.volume * ell * ell * ell,
        force: 2.0 * PI * gamma * neck + PI * neck * neck * suction,
    }
}

/// The stable Young–Laplace bridge between spheres of radii `ra`, `rb` (m) at surface gap `gap` (m, negative
/// for overlaps), suction `suction` (Pa, ≥ 0; 0 gives the catenoid), surface tension `gamma` and contact angle
/// `theta` (rad), solved directly; `None` when no stable bridge exists (gap above the rupture gap).
pub fn young_laplace_bridge(
    ra: f64,
    rb: f64,
    gap: f64,
    suction: f64,
    gamma: f64,
    theta: f64,
) -> Option<YoungLaplaceBridge> {
    let ell = ra.min(rb);
    let k = suction * ell / gamma;
    let (a, b) = (ra / ell, rb / ell);
    let mut nodes = Vec::new();
    let y0 = bridge::stable_neck(a, b, gap / ell, k, theta, &mut nodes)?;
    let solved = bridge::at_neck(y0, a, b, k, theta, &mut nodes)?;
    Some(to_si(&solved, ell, suction, gamma))
}

/// The bridge whose neck radius is `neck` (m), on either branch, and its gap (m); `None` when the profile
/// misses a sphere.
pub fn young_laplace_at_neck(
    ra: f64,
    rb: f64,
    neck: f64,
    suction: f64,
    gamma: f64,
    theta: f64,
) -> Option<(YoungLaplaceBridge, f64)> {
    let ell = ra.min(rb);
    let k = suction * ell / gamma;
    let (a, b) = (ra / ell, rb / ell);
    let mut nodes = Vec::new();
    let (ca, cb) = bridge::contacts(neck / ell, a, b, k, theta, &mut nodes)?;
    let gap = (ca.centre + cb.centre - a - b) * ell;
    let solved = bridge::at_neck(neck / ell, a, b, k, theta, &mut nodes)?;
    Some((to_si(&solved, ell, suction, gamma), gap))
}

/// The rupture gap (m) of spheres `ra`, `rb` at suction `suction` and contact angle `theta`: the largest gap
/// with a bridge, where the stable and unstable branches meet; and the neck radius there (m).
pub fn young_laplace_rupture(ra: f64, rb: f64, suction: f64, gamma: f64, theta: f64) -> (f64, f64) {
    let ell = ra.min(rb);
    let k = suction * ell / gamma;
    let mut nodes = Vec::new();
    let (y, d) = bridge::rupture(ra / ell, rb / ell, k, theta, &mut nodes);
    (d * ell, y * ell)
}

/// What a table was built for.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key {
    suction: f64,
    gamma: f64,
    theta: f64,
    r_min: f64,
    r_max: f64,
}

/// The Young–Laplace bridges of one (suction, θ, radius range), tabulated (model.md §3.9).
#[derive(Debug, Clone)]
pub struct YoungLaplaceTable {
    key: Key,
    ell: f64,
    table: table::Table,
}

impl YoungLaplaceTable {
    /// Tabulate suction `suction` (Pa, > 0), surface tension `gamma`, contact angle `theta` (rad), for radii in
    /// [`r_min`, `r_max`] (m). Deterministic: the same table for any thread count.
    pub fn new(suction: f64, gamma: f64, theta: f64, r_min: f64, r_max: f64) -> Self {
        let ell = r_min;
        Self {
            key: Key {
                suction,
                gamma,
                theta,
                r_min,
                r_max,
            },
            ell,
            table: table::Table::build(suction * ell / gamma, theta, r_max / r_min),
        }
    }

    /// Whether this table was built for these parameters.
    pub fn is_for(&self, suction: f64, gamma: f64, theta: f64, r_min: f64, r_max: f64) -> bool {
        self.key
            == Key {
                suction,
                gamma,
                theta,
                r_min,
                r_max,
            }
    }

    /// The stable bridge of spheres `ra`, `rb` (m) at gap `gap` (m) from the interpolant, or solved directly
    /// when it lies outside the table's domain; `None` when ruptured.
    pub fn bridge(&self, ra: f64, rb: f64, gap: f64) -> Option<YoungLaplaceBridge> {
        let Key { suction, gamma, .. } = self.key;
        match self
            .table
            .solve(ra / self.ell, rb / self.ell, gap / self.ell)
        {
            table::Lookup::Found(b) => Some(to_si(&b, self.ell, suction, gamma)),
            table::Lookup::Ruptured => None,
            table::Lookup::Outside => {
                young_laplace_bridge(ra, rb, gap, suction, gamma, self.key.theta)
            }
        }
    }

    /// Whether the bridge is solved on the interpolant (true) or needs the direct solve (false).
    pub fn holds(&self, ra: f64, rb: f64, gap: f64) -> bool {
        !matches!(
            self.table
                .solve(ra / self.ell, rb / self.ell, gap / self.ell),
            table::Lookup::Outside
        )
    }
}

/// A table cache for a capillary model: the table of the last (suction, θ, radius range), built on first use.
/// Cloning shares the cache.
#[derive(Debug, Clone, Default)]
pub struct YoungLaplaceCache(Arc<Mutex<Option<Arc<YoungLaplaceTable>>>>);

impl YoungLaplaceCache {
    /// The table for these parameters, built now if the cache holds another one.
    pub fn get(
        &self,
        suction: f64,
        gamma: f64,
        theta: f64,
        r_min: f64,
        r_max: f64,
    ) -> Arc<YoungLaplaceTable> {
        let mut slot = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(t) = slot
            .as_ref()
            .filter(|t| t.is_for(suction, gamma, theta, r_min, r_max))
        {
            return Arc::clone(t);
        }
        let t = Arc::new(YoungLaplaceTable::new(suction, gamma, theta, r_min, r_max));
        *slot = Some(Arc::clone(&t));
        t
    }
}
