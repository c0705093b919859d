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

use glam::DVec3;

use super::arcs::Arc;
use super::pairs::CapGeom;

/// Running sums of one rim's free arcs, with the pole data that rim needs.
pub(super) struct RimSums {
    /// Σ Δ over the free arcs.
    pub delta: f64,
    /// Σ ∫ w dφ in the rim frame (coefficients of e1, e2).
    pub w: [f64; 2],
    /// Σ [E(ψ_b) − E(ψ_a)].
    pub e: f64,
    sigma: f64,
    kappa: f64,
    /// p in the rim frame, (p·e1, p·e2); its length is sin β.
    p2: [f64; 2],
}

impl RimSums {
    pub fn new(cap: &CapGeom, pole: DVec3) -> Self {
        // Half-angles of β = angle(p, n) from chords, then the ratio of cosines (SPEC 3.6b area).
        let sb = 0.5 * (pole - cap.n).length();
        let cb = 0.5 * (pole + cap.n).length();
        let t = (cap.ch * cb - cap.sh * sb) / (cap.ch * cb + cap.sh * sb);
        Self {
            delta: 0.0,
            w: [0.0, 0.0],
            e: 0.0,
            sigma: if t > 0.0 { 1.0 } else { -1.0 },
            kappa: t.abs(),
            p2: [pole.dot(cap.e1), pole.dot(cap.e2)],
        }
    }

    /// Z(ψ)·sin β for the rim point `a`: its argument is E(ψ) ∈ (−π/2, π/2).
    fn z(&self, a: [f64; 2]) -> [f64; 2] {
        let [px, py] = self.p2;
        let q = px.hypot(py);
        let cos_q = a[0] * px + a[1] * py;
        let sin_q = px * a[1] - py * a[0];
        [
            (1.0 + self.kappa) * q + (1.0 - self.kappa) * cos_q,
            (self.kappa - 1.0) * sin_q,
        ]
    }

    pub fn add_arc(&mut self, arc: &Arc) {
        self.delta += arc.delta;
        // ∫ w dφ from φa to φb = n × (w_a − w_b): (sin φb − sin φa)·e1 + (cos φa − cos φb)·e2.
        self.w[0] += arc.b[1] - arc.a[1];
        self.w[1] += arc.a[0] - arc.b[0];
        let (za, zb) = (self.z(arc.a), self.z(arc.b));
        // E_b − E_a as one argument: both lie in (−π/2, π/2), so the difference needs no unwrapping.
        self.e += (zb[1] * za[0] - zb[0] * za[1]).atan2(zb[0] * za[0] + zb[1] * za[1]);
    }

    pub fn add_full_circle(&mut self) {
        self.delta += std::f64::consts::TAU;
    }

    /// Adds this rim's share to the moment M = Σ ∫ (s²·n − c·s·w) dφ, the rim-length sum Σ s·Δ and
    /// the pole-form area sum Σ ∫ω (unit sphere).
    pub fn finish(&self, cap: &CapGeom, moment: &mut DVec3, length: &mut f64, area: &mut f64) {
        let w = self.w[0] * cap.e1 + self.w[1] * cap.e2;
        *moment += (cap.s * cap.s * self.delta) * cap.n - (cap.c * cap.s) * w;
        *length += cap.s * self.delta;
        // σ − c as 2 sin²(θ/2) or −2 cos²(θ/2): no cancellation for small or nearly full caps.
        let sigma_minus_c = if self.sigma > 0.0 {
            2.0 * cap.sh * cap.sh
        } else {
            -2.0 * cap.ch * cap.ch
        };
        *area += sigma_minus_c * self.delta + 2.0 * self.sigma * self.e;
    }
}

/// Fixed candidate directions for −p (the pole form's singular point), spread over the sphere.
pub(super) fn pole_candidates() -> Vec<DVec3> {
    // SPEC 3.4 golden-angle spiral with 2N + 1 = 33 points, in a scrambled but fixed order so that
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

/// A margin of the candidate −p to the rims good enough to stop searching: the closed forms stay
/// exact for any margin; a large one only keeps κ away from 0 (round-off ~1e-16/κ).
const GOOD_MARGIN: f64 = 0.05;

/// Picks −p among the candidates as far from every rim as possible (|q·n − c| as the distance),
/// stopping at the first one with a comfortable margin. Returns q = −p.
pub(super) fn choose_antipole(candidates: &[DVec3], caps: &[CapGeom], active: &[bool]) -> DVec3 {
    let mut best = (f64::NEG_INFINITY, candidates[0]);
    for &q in candidates {
        let margin = caps
            .iter()
            .zip(active)
            .filter(|(_, a)| **a)
            .map(|(cap, _)| (q.dot(cap.n) - cap.c).abs())
            .fold(f64::INFINITY, f64::min);
        if margin > best.0 {
            best = (margin, q);
        }
        if margin >= GOOD_MARGIN {
            break;
        }
    }
    best.1
}
