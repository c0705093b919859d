//! Exact integration of the wetted interface (model.md §3.8): the capillary integrals of a union of caps
//! on one sphere from closed forms over the boundary of the union, without a lattice.
//!
//! The boundary of the union is made of the arcs of each rim that lie outside every other cap. Each
//! rim is cut by the caps it crosses into covered intervals; the free arcs are their complement
//! (an O(K log K) sweep per rim, O(K² log K) per particle for K caps). Every integral is a sum of
//! closed-form terms over the free arcs (`integrals`), so no loop tracing or Euler characteristic is
//! needed: degenerate vertices (tangent rims, many rims through one point) can only add or drop arcs
//! of round-off length, which changes the sums by round-off. The method and every formula are in
//! `docs/capillary_exact.md`.

mod arcs;
mod fastmath;
mod integrals;
mod pairs;

use std::cell::RefCell;
use std::f64::consts::PI;

use glam::DVec3;

use super::{Cap, ParticleInterface};
use arcs::{Interval, free_arcs};
use integrals::{RimSums, RimTotals, choose_antipole, full_rim, pole_candidates};
use pairs::{CapGeom, PairSines, THETA_MIN};

/// The continuum integrals over the wetted region (the union of caps) of one sphere, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UnionIntegrals {
    /// ∫_union n dA = ½∮ r × dr (m²); the pressure force is s times this (model.md §3.6).
    pub vector_area: DVec3,
    /// ∮ τ dl along the contact line, τ tangent to the sphere, normal to the line, pointing into the
    /// wetted region (m); the tension force is γ times this.
    pub tension: DVec3,
    /// ∮ u dl along the contact line, u the sphere's outward normal (m): the part of the tension that a
    /// contact angle θ adds, γ·sin θ times this (model.md §3.8).
    pub line_normal: DVec3,
    /// Contact-line length ∮ dl (m).
    pub line_length: f64,
    /// Wetted area (m²).
    pub area: f64,
    /// The caps cover the whole sphere (no contact line).
    pub covered: bool,
}

impl UnionIntegrals {
    fn covered(radius: f64) -> Self {
        Self {
            area: 4.0 * PI * radius * radius,
            covered: true,
            ..Self::default()
        }
    }
}

/// A total contact-line length below this fraction of R means the holes left hold less than ~1e-19
/// of R²: the sphere is covered (round-off slivers at coincident vertices are that small).
const COVERED_LINE: f64 = 1e-9;

/// Reusable scratch space: one per thread; `integrate` allocates nothing once it has grown.
#[derive(Debug, Default)]
pub struct Workspace {
    caps: Vec<CapGeom>,
    active: Vec<bool>,
    order: Vec<u32>,
    /// Row-major K×K: `inside[a·K + b]` when cap a lies inside cap b.
    inside: Vec<bool>,
    crossing: Vec<(u32, u32, PairSines)>,
    /// Some pair is in a containment relation (else every cap is active).
    any_inside: bool,
    /// Intervals as produced (pair order), then grouped by rim: rim c owns
    /// `intervals[starts[c]..starts[c + 1]]`, sorted by start.
    raw: Vec<Interval>,
    intervals: Vec<Interval>,
    starts: Vec<u32>,
    candidates: Vec<DVec3>,
}

impl Workspace {
    /// An empty workspace; it grows to the largest particle it has served.
    pub fn new() -> Self {
        Self::default()
    }

    /// The integrals over the union of `caps` on a sphere of radius `radius` (see [`integrate`]).
    pub fn integrate(&mut self, caps: &[Cap], radius: f64) -> UnionIntegrals {
        if self.candidates.is_empty() {
            self.candidates = pole_candidates();
        }
        self.caps.clear();
        for cap in caps {
            debug_assert!(
                cap.axis.is_finite() && cap.axis.length_squared() > 0.0 && cap.theta.is_finite(),
                "invalid cap {cap:?}"
            );
            if cap.theta >= PI - THETA_MIN {
                return UnionIntegrals::covered(radius);
            }
            if cap.theta > THETA_MIN {
                self.caps.push(CapGeom::new(cap));
            }
        }
        let k = self.caps.len();
        if k == 0 {
            return UnionIntegrals::default();
        }
        if !self.relate_pairs() {
            return UnionIntegrals::covered(radius);
        }
        self.select_active();
        self.collect_intervals();

        let q = choose_antipole(&self.candidates, &self.caps, &self.active);
        let pole = -q;
        let (mut moment, mut normal, mut length, mut area) = (DVec3::ZERO, DVec3::ZERO, 0.0, 0.0);
        for c in 0..k {
            if !self.active[c] {
                continue;
            }
            let cap = &self.caps[c];
            let ivs = &self.intervals[self.starts[c] as usize..self.starts[c + 1] as usize];
            let totals = RimTotals {
                moment: &mut moment,
                normal: &mut normal,
                length: &mut length,
                area: &mut area,
            };
            if ivs.is_empty() {
                full_rim(cap, q, totals);
                continue;
            }
            let mut sums = RimSums::new(cap, pole);
            free_arcs(ivs, |arc| sums.add_arc(&arc));
            sums.finish(cap, totals);
        }
        if length <= COVERED_LINE {
            return UnionIntegrals::covered(radius);
        }
        let q_wetted = self
            .caps
            .iter()
            .zip(&self.active)
            .any(|(cap, &a)| a && q.dot(cap.n) > cap.c);
        // model.md §3.8 area: the pole form winds by 4π around −p = q when q lies in the union.
        if q_wetted {
            area += 4.0 * PI;
        }
        let r2 = radius * radius;
        // model.md §3.8: ∫n dA = ½∮ r × dr = ½R²·M and ∮ τ dl = ∮ u × dr = R·M.
        UnionIntegrals {
            vector_area: 0.5 * r2 * moment,
            tension: radius * moment,
            line_normal: radius * normal,
            line_length: radius * length,
            area: (r2 * area).clamp(0.0, 4.0 * PI * r2),
            covered: false,
        }
    }

    /// Classifies every pair; returns false when two caps together cover the sphere.
    fn relate_pairs(&mut self) -> bool {
        let k = self.caps.len();
        self.inside.clear();
        self.inside.resize(k * k, false);
        self.crossing.clear();
        self.any_inside = false;
        for a in 0..k {
            for b in a + 1..k {
                let Some(p) = PairSines::of(&self.caps[a], &self.caps[b]) else {
                    continue;
                };
                if p.covers_sphere() {
                    return false;
                }
                let (ab, ba) = (p.a_inside_b(), p.b_inside_a());
                self.inside[a * k + b] = ab;
                self.inside[b * k + a] = ba;
                self.any_inside |= ab || ba;
                if !ab && !ba && !p.disjoint() {
                    self.crossing.push((a as u32, b as u32, p));
                }
            }
        }
        true
    }

    /// Drops every cap contained in another: caps in order of decreasing θ, each kept unless it is
    /// inside a kept one (or, within TOL, contains one). Deterministic, and no two kept caps are in
    /// a containment relation, so kept pairs are disjoint or crossing.
    fn select_active(&mut self) {
        let k = self.caps.len();
        self.active.clear();
        if !self.any_inside {
            self.active.resize(k, true);
            return;
        }
        self.order.clear();
        self.order.extend(0..k as u32);
        let caps = &self.caps;
        self.order.sort_unstable_by(|&a, &b| {
            caps[b as usize]
                .theta
                .total_cmp(&caps[a as usize].theta)
                .then(a.cmp(&b))
        });
        self.active.resize(k, false);
        for i in 0..k {
            let x = self.order[i] as usize;
            let dropped = self.order[..i].iter().any(|&j| {
                let j = j as usize;
                self.active[j] && (self.inside[x * k + j] || self.inside[j * k + x])
            });
            self.active[x] = !dropped;
        }
    }

    /// The covered intervals of every active rim, grouped by rim (counting sort) and sorted by start
    /// within each rim (insertion sort: a rim holds a few intervals).
    fn collect_intervals(&mut self) {
        let k = self.caps.len();
        self.raw.clear();
        self.starts.clear();
        self.starts.resize(k + 1, 0);
        for &(a, b, p) in &self.crossing {
            let (a, b) = (a as usize, b as usize);
            if !(self.active[a] && self.active[b]) {
                continue;
            }
            let (ca, cb) = (&self.caps[a], &self.caps[b]);
            let (wa, wb, inv_sin) = p.half_widths();
            self.raw
                .push(rim_interval(a, ca.planar_dir(cb.n, inv_sin), wa));
            self.raw
                .push(rim_interval(b, cb.planar_dir(ca.n, inv_sin), wb));
            self.starts[a + 1] += 1;
            self.starts[b + 1] += 1;
        }
        for c in 0..k {
            self.starts[c + 1] += self.starts[c];
        }
        self.intervals.clear();
        self.intervals.extend_from_slice(&self.raw);
        // `order` is free again: reuse it as the fill cursor of each rim.
        self.order.clear();
        self.order.extend_from_slice(&self.starts[..k]);
        for iv in &self.raw {
            let slot = &mut self.order[iv.circle as usize];
            self.intervals[*slot as usize] = *iv;
            *slot += 1;
        }
        for c in 0..k {
            let rim = &mut self.intervals[self.starts[c] as usize..self.starts[c + 1] as usize];
            for i in 1..rim.len() {
                let x = rim[i];
                let mut j = i;
                while j > 0 && rim[j - 1].ps > x.ps {
                    rim[j] = rim[j - 1];
                    j -= 1;
                }
                rim[j] = x;
            }
        }
    }
}

/// The arc of a rim inside another cap: centred on the direction `d` of the other axis in the rim's
/// frame, half-width ψ given as [cos ψ, sin ψ]; entered at angle −ψ and left at +ψ.
fn rim_interval(circle: usize, d: [f64; 2], half: [f64; 2]) -> Interval {
    let [c, s] = half;
    let start = [d[0] * c + d[1] * s, d[1] * c - d[0] * s];
    let end = [d[0] * c - d[1] * s, d[1] * c + d[0] * s];
    Interval::new(circle, start, end)
}

thread_local! {
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::new());
}

/// The integrals over the union of `caps` on a sphere of radius `radius`: vector area, tension
/// integral, contact-line length, area, and whether the sphere is covered (model.md §3.8). No caps gives
/// all zeros. Uses a per-thread [`Workspace`].
pub fn integrate(caps: &[Cap], radius: f64) -> UnionIntegrals {
    WORKSPACE.with(|w| w.borrow_mut().integrate(caps, radius))
}

/// The capillary interface of one particle in exact mode: F = s·∫n dA + γ·∮τ dl (model.md §3.6: suction
/// pulls towards the liquid), torque exactly zero, no lattice counts.
pub fn interface(caps: &[Cap], radius: f64, suction: f64, gamma: f64) -> ParticleInterface {
    interface_with_angle(caps, radius, suction, gamma, 0.0)
}

/// `interface` with contact angle `contact_angle` θ (rad): F_γ = γ·(cos θ·∮τ dl + sin θ·∮u dl), the meniscus
/// pulling along its own tangent (model.md §3.8); the torque stays zero (u × u = 0 and ∮ u × τ dl = 0).
/// θ = 0 is `interface` exactly.
pub fn interface_with_angle(
    caps: &[Cap],
    radius: f64,
    suction: f64,
    gamma: f64,
    contact_angle: f64,
) -> ParticleInterface {
    if caps.is_empty() {
        return ParticleInterface::default();
    }
    let u = integrate(caps, radius);
    // model.md §3.6: F_s = s·∫n dA (towards the liquid), F_γ = γ·∮ τ dl.
    let pressure = suction * u.vector_area;
    let tension = if contact_angle == 0.0 {
        gamma * u.tension
    } else {
        let (sin, cos) = contact_angle.sin_cos();
        gamma * (cos * u.tension + sin * u.line_normal)
    };
    ParticleInterface {
        force: pressure + tension,
        pressure,
        tension,
        torque: DVec3::ZERO,
        area: u.area,
        line_length: u.line_length,
        n_caps: caps.len() as u32,
        n_inside: 0,
        n_line: 0,
        fully_wetted: u.covered,
    }
}
