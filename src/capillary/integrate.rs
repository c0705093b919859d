//! Lattice integration of one particle's caps (SPEC 3.5–3.6): classify the Fibonacci points as inside, on
//! the contact line or dry, and sum the pressure force, the surface-tension force and the lattice torque.

use super::lattice::Lattice;
use super::{Cap, LineCap, ParticleInterface};
use glam::DVec3;
use std::f64::consts::PI;

// Per-point state while the caps of one particle are applied: bit 31 inside some cap, bit 30 reached by two
// or more caps, bit 29 reached by at least one, bits 0–28 the last cap that reached it.
const INSIDE: u32 = 1 << 31;
const MULTI: u32 = 1 << 30;
const REACHED: u32 = 1 << 29;
const CAP_MASK: u32 = REACHED - 1;

/// Most caps one particle may carry in lattice integration (cap indices live in 29 bits).
pub const MAX_CAPS: usize = CAP_MASK as usize;

/// Working memory for `lattice_interface_in`, reused across particles so the loop allocates nothing.
#[derive(Debug, Clone)]
pub struct LatticeScratch {
    state: Vec<u32>,
    caps: Vec<CapTest>,
}

/// A cap with its classification thresholds in cosines (exact where the angle tests are exact, SPEC 3.5).
#[derive(Debug, Clone, Copy)]
struct CapTest {
    axis: DVec3,
    theta: f64,
    /// Inside ⇔ u·n > cos(θ − δ) (never when θ ≤ δ).
    cos_in: f64,
    /// Within reach (inside or on the line) ⇔ u·n ≥ cos(θ + δ) (always when θ + δ ≥ π).
    cos_out: f64,
}

impl LatticeScratch {
    pub fn new(lattice: &Lattice) -> Self {
        Self {
            state: vec![0; lattice.len()],
            caps: Vec::new(),
        }
    }
}

/// Half the lattice spacing in angle, l/(2R) = √(π/P) (SPEC 3.4: A = 4πR²/P, l = √A).
pub fn half_spacing_angle(p: usize) -> f64 {
    (PI / p as f64).sqrt()
}

/// The lattice integration of one particle's caps (SPEC 3.5–3.6); see `lattice_interface_in`.
pub fn lattice_interface(
    lattice: &Lattice,
    caps: &[Cap],
    radius: f64,
    suction: f64,
    gamma: f64,
    line_cap: LineCap,
) -> ParticleInterface {
    let mut scratch = LatticeScratch::new(lattice);
    lattice_interface_in(
        &mut scratch,
        lattice,
        caps,
        radius,
        suction,
        gamma,
        line_cap,
    )
}

/// α = atan2(|u × n|, u·n), accurate at every angle (SPEC 3.5).
fn angle(u: DVec3, n: DVec3) -> f64 {
    u.cross(n).length().atan2(u.dot(n))
}

/// The wetted interface of a particle of radius `radius` with caps `caps` (cap axes are unit vectors),
/// at suction `suction` (Pa) and surface tension `gamma` (N/m), integrated on `lattice` (SPEC 3.5–3.6).
/// `scratch` must come from `LatticeScratch::new` on the same lattice. Panics beyond `MAX_CAPS` caps.
pub fn lattice_interface_in(
    scratch: &mut LatticeScratch,
    lattice: &Lattice,
    caps: &[Cap],
    radius: f64,
    suction: f64,
    gamma: f64,
    line_cap: LineCap,
) -> ParticleInterface {
    if caps.is_empty() {
        return ParticleInterface::default();
    }
    assert!(caps.len() <= MAX_CAPS, "too many caps on one particle");
    let p = lattice.len();
    assert_eq!(scratch.state.len(), p, "scratch built for another lattice");
    let delta = half_spacing_angle(p);
    scratch.caps.clear();
    scratch.caps.extend(caps.iter().map(|c| CapTest {
        axis: c.axis,
        theta: c.theta,
        cos_in: if c.theta > delta {
            (c.theta - delta).cos()
        } else {
            2.0
        },
        cos_out: if c.theta + delta < PI {
            (c.theta + delta).cos()
        } else {
            -2.0
        },
    }));
    let (xs, ys, zs) = (&lattice.x[..], &lattice.y[..], &lattice.z[..]);
    let state = &mut scratch.state[..];
    for (k, c) in scratch.caps.iter().enumerate() {
        let (n, k) = (c.axis, k as u32);
        lattice.for_each_span_within(n, c.theta + delta, |span| {
            for j in span {
                let dot = xs[j] * n.x + ys[j] * n.y + zs[j] * n.z;
                let w = state[j];
                // Branch-free update: the loop runs over every point a cap can reach.
                let keep = ((dot >= c.cos_out) as u32).wrapping_sub(1);
                let new = (w & (INSIDE | MULTI))
                    | (((dot > c.cos_in) as u32) << 31)
                    | ((w & REACHED) << 1)
                    | REACHED
                    | k;
                state[j] = (w & keep) | (new & !keep);
            }
        });
    }

    let (mut n_in, mut n_line) = (0u32, 0u32);
    let (mut sum_in, mut sum_line, mut sum_tau, mut sum_ut) =
        (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    const CHUNK: usize = 16;
    for (ci, chunk) in state.chunks_mut(CHUNK).enumerate() {
        if chunk.iter().all(|&w| w == 0) {
            continue;
        }
        for (o, w) in chunk.iter_mut().enumerate() {
            let s = std::mem::take(w);
            if s == 0 {
                continue;
            }
            let j = ci * CHUNK + o;
            let u = DVec3::new(xs[j], ys[j], zs[j]);
            if s & INSIDE != 0 {
                n_in += 1;
                sum_in += u;
                continue;
            }
            // Contact line: reached by some cap and inside none, so in the rim band of every cap reaching it.
            let k = if s & MULTI == 0 {
                (s & CAP_MASK) as usize
            } else {
                choose_line_cap(&scratch.caps, u, line_cap, (s & CAP_MASK) as usize)
            };
            let nk = scratch.caps[k].axis;
            // SPEC 3.6: τ = normalize(n_k − (u·n_k)·u), tangent to the sphere, into the cap (not eq. B.3).
            let tau = (nk - u.dot(nk) * u).normalize();
            n_line += 1;
            sum_line += u;
            sum_tau += tau;
            sum_ut += u.cross(tau);
        }
    }

    let area_pt = 4.0 * PI * radius * radius / p as f64;
    let l = area_pt.sqrt();
    // SPEC 3.6: F_s = s·A·(Σ_inside u + ½·Σ_line u) (the printed eq. 8 has the opposite sign).
    let pressure = suction * area_pt * (sum_in + 0.5 * sum_line);
    // SPEC 3.6: F_γ = γ·l·Σ_line τ.
    let tension = gamma * l * sum_tau;
    // SPEC 3.6: T = Σ_line (R·u) × (γ·l·τ), a diagnostic (the exact torque is zero).
    let torque = gamma * l * radius * sum_ut;
    ParticleInterface {
        force: pressure + tension,
        pressure,
        tension,
        torque,
        area: area_pt * (n_in as f64 + 0.5 * n_line as f64),
        line_length: l * n_line as f64,
        n_caps: caps.len() as u32,
        n_inside: n_in,
        n_line,
        fully_wetted: n_line == 0 && n_in as usize == p,
    }
}

/// The cap whose τ a contact-line point in several rim bands takes (SPEC 3.5). Every cap reaching the
/// point has it in its rim band, since the point is inside none.
fn choose_line_cap(caps: &[CapTest], u: DVec3, rule: LineCap, last: usize) -> usize {
    let mut best = last;
    let mut best_key = f64::NEG_INFINITY;
    for (k, c) in caps.iter().enumerate() {
        if u.dot(c.axis) < c.cos_out {
            continue;
        }
        let key = match rule {
            LineCap::First => return k,
            // Largest θ_k − α_k: the cap the point lies deepest in.
            LineCap::Deepest => c.theta - angle(u, c.axis),
            // Smallest |θ_k − α_k|: the nearest rim.
            LineCap::Nearest => -(c.theta - angle(u, c.axis)).abs(),
        };
        if key > best_key {
            best_key = key;
            best = k;
        }
    }
    best
}
