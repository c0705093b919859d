//! The liquid–solid interfaces of a packing at one suction (model.md §3.1–3.3): bridges for every pair with gap
//! below 2r, hemisphere caps, the isolation test, toroidal recomputation of pendular bridges, and the final
//! per-particle cap lists.

use super::error::CapillaryError;
use super::hemisphere::{BridgeGeometry, hemisphere_caps_wetting, meniscus_radius};
use super::toroidal::{toroidal_bridge_wetting, toroidal_volume};
use super::triangle::Wetting;
use super::young_laplace::YoungLaplaceTable;
use super::{Bridge, BridgeModel, Cap, NoToroidalRoot};
use crate::geometry::{PairList, pairs_within};
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Bridges and the caps they put on each particle, in compressed rows: `caps(p)` lists the caps of
/// particle p sorted by partner index (the cap order that `line_cap = "first"` refers to).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Interfaces {
    /// Every bridge with gap < 2r, sorted by (i, j), ruptured ones included (they wet nothing).
    pub bridges: Vec<Bridge>,
    cap_start: Vec<u32>,
    caps: Vec<Cap>,
    cap_bridge: Vec<u32>,
}

impl Interfaces {
    /// Number of particles.
    pub fn particles(&self) -> usize {
        self.cap_start.len().saturating_sub(1)
    }

    /// The wetted caps of particle `p`.
    pub fn caps(&self, p: usize) -> &[Cap] {
        &self.caps[self.cap_start[p] as usize..self.cap_start[p + 1] as usize]
    }

    /// For each cap of particle `p`, the index in `bridges` of the bridge that made it.
    pub fn cap_bridges(&self, p: usize) -> &[u32] {
        &self.cap_bridge[self.cap_start[p] as usize..self.cap_start[p + 1] as usize]
    }

    /// Total number of caps over all particles.
    pub fn total_caps(&self) -> usize {
        self.caps.len()
    }

    fn empty(n: usize) -> Self {
        Self {
            bridges: Vec::new(),
            cap_start: vec![0; n + 1],
            caps: Vec::new(),
            cap_bridge: Vec::new(),
        }
    }
}

/// Whether two caps on one sphere are disjoint: α > θ_a + θ_b, α the angle between their axes (model.md §3.2).
/// Cosines decide where they are far from the threshold; the atan2 angle decides near it.
pub fn caps_disjoint(a: &Cap, b: &Cap) -> bool {
    let (sa, ca) = a.theta.sin_cos();
    let (sb, cb) = b.theta.sin_cos();
    disjoint_with(a, (ca, sa), b, (cb, sb))
}

/// `caps_disjoint` with each cap's (cos θ, sin θ) given.
#[inline]
fn disjoint_with(a: &Cap, (ca, sa): (f64, f64), b: &Cap, (cb, sb): (f64, f64)) -> bool {
    let sum = a.theta + b.theta;
    if sum >= PI {
        return false;
    }
    // cos(θ_a + θ_b) to a few ulps; within the 1e-12 guard band the angles themselves decide.
    let (c, cs) = (a.axis.dot(b.axis), ca * cb - sa * sb);
    if (c - cs).abs() > 1e-12 {
        return c < cs;
    }
    a.axis.cross(b.axis).length().atan2(c) > sum
}

/// Check sphere data and suction (lengths, finite centres, positive finite radii, s finite ≥ 0).
pub(crate) fn validate(
    centres: &[DVec3],
    radii: &[f64],
    suction: f64,
) -> Result<(), CapillaryError> {
    if centres.len() != radii.len() {
        return Err(CapillaryError::LengthMismatch {
            centres: centres.len(),
            radii: radii.len(),
        });
    }
    if !(suction.is_finite() && suction >= 0.0) {
        return Err(CapillaryError::Suction(suction));
    }
    if let Some(index) = centres.iter().position(|c| !c.is_finite()) {
        return Err(CapillaryError::Centre { index });
    }
    if let Some(index) = radii.iter().position(|&r| !(r.is_finite() && r > 0.0)) {
        return Err(CapillaryError::Radius {
            index,
            radius: radii[index],
        });
    }
    Ok(())
}

/// Candidate pairs for bridges: every pair whose gap is below 2r (and a hair more, for rounding), found with
/// the cell grid of `geometry` (cells of 2·R_max + 2r, so a query visits 27 cells at any suction).
pub fn capillary_candidates(
    centres: &[DVec3],
    radii: &[f64],
    suction: f64,
    gamma: f64,
) -> PairList {
    let r = meniscus_radius(suction, gamma);
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
    pairs_within(centres, radii, 2.0 * r * (1.0 + 1e-12) + 1e-12 * rmax)
}

/// One bridge's hemisphere geometry before isolation is known.
#[derive(Debug, Clone, Copy)]
struct PairGeom {
    i: u32,
    j: u32,
    /// Unit vector from i to j (the axis of the cap on i).
    n: DVec3,
    d: f64,
    gap: f64,
    hemi: BridgeGeometry,
}

/// Rows per parallel task: fixed, so the work split never depends on the thread count.
const ROWS_PER_TASK: usize = 256;

/// How isolated bridges are recomputed (`capillary.pendular`, model.md §3.2, 3.3, 3.9).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) enum PendularSolver<'a> {
    /// The toroidal approximation (model.md §3.3).
    #[default]
    Toroidal,
    /// The exact Young–Laplace meniscus from the table of this suction and θ (model.md §3.9).
    YoungLaplace(&'a YoungLaplaceTable),
    /// Hemisphere caps kept.
    Hemisphere,
}

/// The interfaces of a packing at suction `suction` (Pa, ≥ 0) with surface tension `gamma` (model.md §3.1–3.3).
/// s = 0 (saturated) gives no bridges and no caps.
pub fn interfaces(
    centres: &[DVec3],
    radii: &[f64],
    suction: f64,
    gamma: f64,
    no_root: NoToroidalRoot,
) -> Result<Interfaces, CapillaryError> {
    validate(centres, radii, suction)?;
    let pendular = (no_root, PendularSolver::Toroidal);
    interfaces_valid(centres, radii, suction, gamma, pendular, Wetting::new(0.0))
}

/// `interfaces` with contact angle `contact_angle` θ (rad): the hemisphere caps and the toroidal bridges
/// meet the spheres at θ (model.md §3.1, 3.3); θ = 0 is `interfaces`.
pub fn interfaces_with_angle(
    centres: &[DVec3],
    radii: &[f64],
    suction: f64,
    gamma: f64,
    no_root: NoToroidalRoot,
    contact_angle: f64,
) -> Result<Interfaces, CapillaryError> {
    validate(centres, radii, suction)?;
    let pendular = (no_root, PendularSolver::Toroidal);
    interfaces_valid(
        centres,
        radii,
        suction,
        gamma,
        pendular,
        Wetting::new(contact_angle),
    )
}

/// `interfaces` of sphere data and a suction that `validate` has accepted.
pub(crate) fn interfaces_valid(
    centres: &[DVec3],
    radii: &[f64],
    suction: f64,
    gamma: f64,
    pendular: (NoToroidalRoot, PendularSolver<'_>),
    w: Wetting,
) -> Result<Interfaces, CapillaryError> {
    if suction == 0.0 {
        return Ok(Interfaces::empty(centres.len()));
    }
    let candidates = capillary_candidates(centres, radii, suction, gamma);
    from_candidates_valid(centres, radii, &candidates, (suction, gamma, w), pendular)
}

/// As `interfaces`, from a caller's candidate half pair list (any superset of the pairs with gap < 2r, rows
/// ascending, as `geometry::pairs_within` gives; e.g. a Verlet list with cut-off 2r + skin).
pub fn interfaces_from_candidates(
    centres: &[DVec3],
    radii: &[f64],
    candidates: &PairList,
    suction: f64,
    gamma: f64,
    no_root: NoToroidalRoot,
) -> Result<Interfaces, CapillaryError> {
    validate(centres, radii, suction)?;
    let pendular = (no_root, PendularSolver::Toroidal);
    let w = Wetting::new(0.0);
    from_candidates_valid(centres, radii, candidates, (suction, gamma, w), pendular)
}

/// `interfaces_from_candidates` of sphere data and a suction that `validate` has accepted, contact angle `w`.
fn from_candidates_valid(
    centres: &[DVec3],
    radii: &[f64],
    candidates: &PairList,
    (suction, gamma, w): (f64, f64, Wetting),
    (no_root, pendular): (NoToroidalRoot, PendularSolver<'_>),
) -> Result<Interfaces, CapillaryError> {
    let n = centres.len();
    if suction == 0.0 || n == 0 {
        return Ok(Interfaces::empty(n));
    }
    assert_eq!(
        candidates.rows(),
        n,
        "candidate list has one row per particle"
    );
    let r = meniscus_radius(suction, gamma);
    let pairs = hemisphere_pairs(centres, radii, candidates, r, w)?;
    let rows = HemisphereCaps::new(&pairs, n);
    let isolated = rows.isolated();
    let bridges = pendular_bridges(
        &pairs,
        &rows.bridge_caps,
        &isolated,
        radii,
        (suction, gamma, w),
        (no_root, pendular),
    );
    Ok(rows.into_interfaces(bridges))
}

/// Hemisphere bridges and caps (model.md §3.1), row by row; an error for nested spheres.
fn hemisphere_pairs(
    centres: &[DVec3],
    radii: &[f64],
    candidates: &PairList,
    r: f64,
    w: Wetting,
) -> Result<Vec<PairGeom>, CapillaryError> {
    let n = centres.len();
    let chunks: Vec<Result<Vec<PairGeom>, CapillaryError>> = (0..n.div_ceil(ROWS_PER_TASK))
        .into_par_iter()
        .map(|t| {
            let mut out = Vec::new();
            for i in t * ROWS_PER_TASK..((t + 1) * ROWS_PER_TASK).min(n) {
                let (xi, ri) = (centres[i], radii[i]);
                for &j in candidates.row(i) {
                    let ju = j as usize;
                    let rj = radii[ju];
                    let dv = centres[ju] - xi;
                    let d = dv.length();
                    if d <= (ri - rj).abs() {
                        return Err(CapillaryError::Nested {
                            i,
                            j: ju,
                            d,
                            ri,
                            rj,
                        });
                    }
                    if let Some(hemi) = hemisphere_caps_wetting(ri, rj, d, r, w) {
                        out.push(PairGeom {
                            i: i as u32,
                            j,
                            n: dv / d,
                            d,
                            gap: d - ri - rj,
                            hemi,
                        });
                    }
                }
            }
            Ok(out)
        })
        .collect();
    let mut pairs = Vec::new();
    for c in chunks {
        pairs.extend(c?);
    }
    Ok(pairs)
}

/// The hemisphere caps of every particle in compressed rows, before isolation is known.
struct HemisphereCaps {
    /// Row starts: the caps of particle p are `start[p]..start[p + 1]`.
    start: Vec<u32>,
    caps: Vec<Cap>,
    /// Index of the bridge (in the pair list) that made each cap.
    cap_bridge: Vec<u32>,
    /// Particle that carries each cap.
    owner: Vec<u32>,
    /// Index of the cap on i and of the cap on j, per bridge.
    bridge_caps: Vec<(usize, usize)>,
}

impl HemisphereCaps {
    /// Cap rows of `n` particles from the pairs; filling in (i, j) order sorts each row by partner.
    fn new(pairs: &[PairGeom], n: usize) -> Self {
        let mut start = vec![0u32; n + 1];
        for g in pairs {
            start[g.i as usize + 1] += 1;
            start[g.j as usize + 1] += 1;
        }
        for p in 0..n {
            start[p + 1] += start[p];
        }
        let total = start[n] as usize;
        let mut fill = start.clone();
        let mut caps = vec![
            Cap {
                axis: DVec3::ZERO,
                theta: 0.0
            };
            total
        ];
        let mut cap_bridge = vec![0u32; total];
        let mut owner = vec![0u32; total];
        let mut bridge_caps = Vec::with_capacity(pairs.len());
        for (b, g) in pairs.iter().enumerate() {
            let mut put = |p: u32, cap: Cap| {
                let k = fill[p as usize] as usize;
                fill[p as usize] += 1;
                caps[k] = cap;
                cap_bridge[k] = b as u32;
                owner[k] = p;
                k
            };
            let ki = put(
                g.i,
                Cap {
                    axis: g.n,
                    theta: g.hemi.theta_a,
                },
            );
            let kj = put(
                g.j,
                Cap {
                    axis: -g.n,
                    theta: g.hemi.theta_b,
                },
            );
            bridge_caps.push((ki, kj));
        }
        Self {
            start,
            caps,
            cap_bridge,
            owner,
            bridge_caps,
        }
    }

    /// Whether each cap is isolated among the other caps of its particle (model.md §3.2).
    fn isolated(&self) -> Vec<bool> {
        let (start, caps, owner) = (&self.start, &self.caps, &self.owner);
        let trig: Vec<(f64, f64)> = caps
            .par_iter()
            .with_min_len(1024)
            .map(|c| {
                let (s, c) = c.theta.sin_cos();
                (c, s)
            })
            .collect();
        (0..caps.len())
            .into_par_iter()
            .with_min_len(1024)
            .map(|k| {
                let p = owner[k] as usize;
                let row = start[p] as usize..start[p + 1] as usize;
                row.into_iter()
                    .all(|m| m == k || disjoint_with(&caps[k], trig[k], &caps[m], trig[m]))
            })
            .collect()
    }

    /// Final caps: toroidal angles where recomputed, ruptured bridges wet nothing.
    fn into_interfaces(self, bridges: Vec<Bridge>) -> Interfaces {
        let (n, total) = (self.start.len() - 1, self.caps.len());
        let mut out = Interfaces {
            bridges,
            cap_start: Vec::with_capacity(n + 1),
            caps: Vec::with_capacity(total),
            cap_bridge: Vec::with_capacity(total),
        };
        out.cap_start.push(0);
        for p in 0..n {
            for k in self.start[p] as usize..self.start[p + 1] as usize {
                let b = self.cap_bridge[k];
                let br = &out.bridges[b as usize];
                if br.model == BridgeModel::Ruptured {
                    continue;
                }
                let theta = if br.i as usize == p {
                    br.theta_i
                } else {
                    br.theta_j
                };
                out.caps.push(Cap {
                    axis: self.caps[k].axis,
                    theta,
                });
                out.cap_bridge.push(b);
            }
            out.cap_start.push(out.caps.len() as u32);
        }
        out
    }
}

/// Pendular bridges recomputed with the toroidal approximation (model.md §3.3) or the exact Young–Laplace
/// meniscus (§3.9), or kept as hemisphere caps (`pendular`); the others keep their hemisphere geometry.
fn pendular_bridges(
    pairs: &[PairGeom],
    bridge_caps: &[(usize, usize)],
    isolated: &[bool],
    radii: &[f64],
    (suction, gamma, w): (f64, f64, Wetting),
    (no_root, pendular): (NoToroidalRoot, PendularSolver<'_>),
) -> Vec<Bridge> {
    pairs
        .par_iter()
        .zip(bridge_caps.par_iter())
        .with_min_len(256)
        .map(|(g, &(ki, kj))| {
            let iso = isolated[ki] && isolated[kj];
            let (ri, rj) = (radii[g.i as usize], radii[g.j as usize]);
            let no_stable = || match no_root {
                NoToroidalRoot::Drop => (BridgeModel::Ruptured, g.hemi, None),
                NoToroidalRoot::Hemisphere => (BridgeModel::HemisphereFallback, g.hemi, None),
            };
            let (model, geo, volume) = if !iso {
                (BridgeModel::Hemisphere, g.hemi, None)
            } else {
                match pendular {
                    PendularSolver::Toroidal => {
                        match toroidal_bridge_wetting(ri, rj, g.d, suction, gamma, w) {
                            // model.md §3.3: the liquid volume of a toroidal bridge.
                            Some(t) => (
                                BridgeModel::Toroidal,
                                t,
                                Some(toroidal_volume(ri, rj, g.d, &t, w.theta)),
                            ),
                            None => no_stable(),
                        }
                    }
                    // model.md §3.9: caps of half-angle δ; r1, r2 the meridian and neck radii at the neck.
                    PendularSolver::YoungLaplace(table) => match table.bridge(ri, rj, g.gap) {
                        Some(b) => (
                            BridgeModel::YoungLaplace,
                            BridgeGeometry {
                                theta_a: b.delta_a,
                                theta_b: b.delta_b,
                                r1: b.meridian,
                                r2: b.neck,
                            },
                            Some(b.volume),
                        ),
                        None => no_stable(),
                    },
                    PendularSolver::Hemisphere => (BridgeModel::PendularHemisphere, g.hemi, None),
                }
            };
            Bridge {
                i: g.i,
                j: g.j,
                gap: g.gap,
                isolated: iso,
                model,
                theta_i: geo.theta_a,
                theta_j: geo.theta_b,
                r1: geo.r1,
                r2: geo.r2,
                volume,
            }
        })
        .collect()
}
