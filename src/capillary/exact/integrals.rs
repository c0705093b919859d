//! Closed-form integrals over one free arc of a rim (docs/capillary_exact.md derives them).
//!
//! On rim k (axis n, half-angle θ, c = cos θ, s = sin θ, frame e1, e2) a point is
//! u(φ) = c·n + s·w(φ), w = cos φ·e1 + sin φ·e2, traversed counter-clockwise about n so that the
//! wetted cap lies on the left. Then u × u′ = s²·n − c·s·w, which gives
//! - vector area ½∮ r × dr and tension ∮ τ dl (τ dl = u × dr) from M = ∫ (s²·n − c·s·w) dφ:
//!   ½R²·M and R·M;
//! - line length R·s·Δ;
//! - area from the pole form ω = (p × u)·du / (1 + p·u) (dω = area form, singular only at −p):
//!   ∫ω = (σ − c)·Δ + 2σ·[E(ψ)] with σ = sign(c + p·n), κ = |cos((θ+β)/2) / cos((θ−β)/2)|,
//!   β = angle(p, n), ψ the angle from p's azimuth, E(ψ) = arg((1+κ) + (1−κ)cos ψ + i(κ−1)sin ψ).

use std::f64::consts::TAU;

use glam::DVec3;

use super::arcs::{Arc, TURN};
use super::fastmath::atan2;
use super::pairs::CapGeom;

/// Powers of two that rescale a running complex product exactly.
const HUGE: f64 = f64::from_bits((1023 + 500) << 52);
const TINY: f64 = f64::from_bits((1023 - 500) << 52);

fn mul(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]]
}

/// b·conj(a).
fn mul_conj(b: [f64; 2], a: [f64; 2]) -> [f64; 2] {
    [b[0] * a[0] + b[1] * a[1], b[1] * a[0] - b[0] * a[1]]
}

/// Running sums of one rim's free arcs, with the pole data that rim needs. Arc angles and pole-form
/// terms are arguments of complex ratios; their sums are kept as running products, so a rim costs
/// two arctangents whatever its number of arcs.
pub(super) struct RimSums {
    /// Σ ∫ w dφ in the rim frame (coefficients of e1, e2).
    w: [f64; 2],
    /// Π b·conj(a): its argument is ΣΔ modulo 2π.
    turn: [f64; 2],
    /// Π Z_b·conj(Z_a): its argument is Σ [E(ψ_b) − E(ψ_a)] exactly, because that sum lies in
    /// (−π, π): E rises and falls once around the rim by less than π/2 each way.
    ez: [f64; 2],
    /// Σ of the arcs' pseudo-angle spans: picks the branch of ΣΔ.
    span: f64,
    sigma: f64,
    /// κ = num/den, kept as a ratio: Z is only needed up to a positive factor.
    kappa_num: f64,
    kappa_den: f64,
    /// p in the rim frame, (p·e1, p·e2), and its length sin β.
    p2: [f64; 2],
    sin_beta: f64,
}

impl RimSums {
    pub fn new(cap: &CapGeom, pole: DVec3) -> Self {
        // Half-angles of β = angle(p, n) from chords, then the ratio of cosines (model.md §3.8 area).
        let sb = 0.5 * (pole - cap.n).length();
        let cb = 0.5 * (pole + cap.n).length();
        // cos((θ+β)/2) over cos((θ−β)/2); the denominator is positive (|θ − β| < π).
        let num = cap.ch * cb - cap.sh * sb;
        Self {
            w: [0.0, 0.0],
            turn: [1.0, 0.0],
            ez: [1.0, 0.0],
            span: 0.0,
            sigma: if num > 0.0 { 1.0 } else { -1.0 },
            kappa_num: num.abs(),
            kappa_den: cap.ch * cb + cap.sh * sb,
            p2: [pole.dot(cap.e1), pole.dot(cap.e2)],
            sin_beta: 2.0 * sb * cb,
        }
    }

    /// Z(ψ)·sin β·den for the rim point `a`: its argument is E(ψ) ∈ (−π/2, π/2).
    fn z(&self, a: [f64; 2]) -> [f64; 2] {
        let [px, py] = self.p2;
        let q = self.sin_beta;
        let cos_q = a[0] * px + a[1] * py;
        let sin_q = px * a[1] - py * a[0];
        let (n, d) = (self.kappa_num, self.kappa_den);
        [(d + n) * q + (d - n) * cos_q, (n - d) * sin_q]
    }

    pub fn add_arc(&mut self, arc: &Arc) {
        // ∫ w dφ from φa to φb = n × (w_a − w_b): (sin φb − sin φa)·e1 + (cos φa − cos φb)·e2.
        self.w[0] += arc.b[1] - arc.a[1];
        self.w[1] += arc.a[0] - arc.b[0];
        self.turn = mul(self.turn, mul_conj(arc.b, arc.a));
        self.ez = mul(self.ez, mul_conj(self.z(arc.b), self.z(arc.a)));
        let m = self.ez[0].abs() + self.ez[1].abs();
        if m < TINY {
            self.ez = [self.ez[0] * HUGE, self.ez[1] * HUGE];
        } else if m > HUGE {
            self.ez = [self.ez[0] * TINY, self.ez[1] * TINY];
        }
        self.span += arc.span;
    }

    /// ΣΔ ∈ [0, 2π] from the argument d of the running product. Only for |d| < 1 is the branch in
    /// doubt (ΣΔ < 1 or ΣΔ > 2π − 1); the pseudo-angle spans then decide, since their sum measures
    /// the free set with slope between 1/2 and 1: below 1 in the first case, above TURN − 1 in the
    /// second.
    fn delta(&self) -> f64 {
        let d = atan2(self.turn[1], self.turn[0]);
        let t = if d.abs() >= 1.0 {
            if d < 0.0 { d + TAU } else { d }
        } else if self.span > 0.5 * TURN {
            d + TAU
        } else {
            d
        };
        t.clamp(0.0, TAU)
    }

    /// Adds this rim's share to the moment M = Σ ∫ (s²·n − c·s·w) dφ, the normal sum
    /// N = Σ ∫ s·u dφ = Σ (c·s·Δ·n + s²·∫w dφ) (∮u dl = R·N, model.md §3.8), the rim-length sum Σ s·Δ and
    /// the pole-form area sum Σ ∫ω (unit sphere).
    pub fn finish(&self, cap: &CapGeom, sums: RimTotals<'_>) {
        let RimTotals {
            moment,
            normal,
            length,
            area,
        } = sums;
        let delta = self.delta();
        let e = atan2(self.ez[1], self.ez[0]);
        let w = self.w[0] * cap.e1 + self.w[1] * cap.e2;
        *moment += (cap.s * cap.s * delta) * cap.n - (cap.c * cap.s) * w;
        *normal += (cap.c * cap.s * delta) * cap.n + (cap.s * cap.s) * w;
        *length += cap.s * delta;
        // σ − c as 2 sin²(θ/2) or −2 cos²(θ/2): no cancellation for small or nearly full caps.
        let sigma_minus_c = if self.sigma > 0.0 {
            2.0 * cap.sh * cap.sh
        } else {
            -2.0 * cap.ch * cap.ch
        };
        *area += sigma_minus_c * delta + 2.0 * self.sigma * e;
    }
}

/// The running totals over the rims of one sphere: the moment M, the normal sum N, the rim-length sum and
/// the pole-form area sum.
pub(super) struct RimTotals<'a> {
    /// M = Σ ∫ (s²·n − c·s·w) dφ.
    pub moment: &'a mut DVec3,
    /// N = Σ ∫ s·u dφ.
    pub normal: &'a mut DVec3,
    /// Σ s·Δ.
    pub length: &'a mut f64,
    /// Σ ∫ω.
    pub area: &'a mut f64,
}

/// A rim that no other cap crosses, whole: Δ = 2π, ∫w dφ = 0, and E returns to its start, so
/// ∫ω = 2π(σ − c) with σ = +1 unless −p (= q) lies in the cap.
pub(super) fn full_rim(cap: &CapGeom, q: DVec3, sums: RimTotals<'_>) {
    let RimTotals {
        moment,
        normal,
        length,
        area,
    } = sums;
    *moment += (TAU * cap.s * cap.s) * cap.n;
    *normal += (TAU * cap.c * cap.s) * cap.n;
    *length += TAU * cap.s;
    *area += if q.dot(cap.n) < cap.c {
        2.0 * TAU * cap.sh * cap.sh
    } else {
        -2.0 * TAU * cap.ch * cap.ch
    };
}

/// Fixed candidate directions for −p (the pole form's singular point), spread over the sphere.
pub(super) fn pole_candidates() -> Vec<DVec3> {
    // model.md §3.4 golden-angle spiral with 2N + 1 = 33 points, in a scrambled but fixed order so that
    // consecutive candidates are far apart.
    const N: i32 = 16;
    let p = f64::from(2 * N + 1);
    let golden = (1.0 + 5f64.sqrt()) / 2.0;
    (0..2 * N + 1)
        .map(|j| {
            let i = (j * 13) % (2 * N + 1) - N;
            let lat = (2.0 * f64::from(i) / p).asin();
            let lon = std::f64::consts::TAU * f64::from(i) / golden;
            DVec3::new(lon.cos() * lat.cos(), lon.sin() * lat.cos(), lat.sin())
        })
        .collect()
}

/// A margin of the candidate −p to the rims good enough to stop searching: the closed forms are
/// exact for any margin; a larger one only keeps κ away from 0 (round-off ≈ 1e-16/κ, so 1e-14 here).
const GOOD_MARGIN: f64 = 0.01;

/// Picks −p among the candidates as far from every rim as possible (|q·n − c| as the distance),
/// stopping at the first one with a comfortable margin. Returns q = −p.
pub(super) fn choose_antipole(candidates: &[DVec3], caps: &[CapGeom], active: &[bool]) -> DVec3 {
    let mut best = (f64::NEG_INFINITY, candidates[0]);
    for &q in candidates {
        let mut margin = f64::INFINITY;
        for (cap, _) in caps.iter().zip(active).filter(|(_, a)| **a) {
            margin = margin.min((q.dot(cap.n) - cap.c).abs());
            if margin <= best.0 {
                break;
            }
        }
        if margin > best.0 {
            best = (margin, q);
            if margin >= GOOD_MARGIN {
                break;
            }
        }
    }
    best.1
}
