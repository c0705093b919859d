//! The axisymmetric Young–Laplace meniscus (model.md §3.9): the profile from its neck, integrated in arc length
//! with the Dormand–Prince 5(4) pair, and the point where it meets a sphere of given radius at the contact
//! angle. Lengths are dimensionless (a caller's unit ℓ; the reduced suction is k = s·ℓ/γ).

use std::f64::consts::FRAC_PI_2;

/// Local error tolerance per step (absolute on x, y, ψ and the volume integral, all O(1) in the unit ℓ):
/// the global error stays near 1e-12, three orders below the 1e-9 asked of the solver.
const TOL: f64 = 1e-13;

/// A state of the profile: axial position x from the neck, radius y, tangent angle ψ, and w = ∫ y²·cos ψ dσ
/// (π·w is the volume of revolution under the profile from the neck to x).
pub(super) type State = [f64; 4];

/// The Young–Laplace equations in arc length σ (model.md §3.9): x' = cos ψ, y' = sin ψ,
/// ψ' = k + cos ψ / y (s = γ·(1/r₁ − 1/r₂) with r₁ the meridian radius, r₂ = y/cos ψ), w' = y²·cos ψ.
#[inline]
fn rhs(k: f64, s: &State) -> State {
    let (sp, cp) = s[2].sin_cos();
    [cp, sp, k + cp / s[1], s[1] * s[1] * cp]
}

#[inline]
fn axpy(s: &State, h: f64, terms: &[(f64, &State)]) -> State {
    let mut out = *s;
    for (c, d) in terms {
        for (o, v) in out.iter_mut().zip(d.iter()) {
            *o += h * c * v;
        }
    }
    out
}

/// One Dormand–Prince step of length h from `s` (whose slope is `k1`): the fifth-order state and the
/// estimate of its local error (max norm).
fn dopri_step(k: f64, s: &State, k1: &State, h: f64) -> (State, f64) {
    let k2 = rhs(k, &axpy(s, h, &[(0.2, k1)]));
    let k3 = rhs(k, &axpy(s, h, &[(3.0 / 40.0, k1), (9.0 / 40.0, &k2)]));
    let k4 = rhs(
        k,
        &axpy(
            s,
            h,
            &[(44.0 / 45.0, k1), (-56.0 / 15.0, &k2), (32.0 / 9.0, &k3)],
        ),
    );
    let k5 = rhs(
        k,
        &axpy(
            s,
            h,
            &[
                (19372.0 / 6561.0, k1),
                (-25360.0 / 2187.0, &k2),
                (64448.0 / 6561.0, &k3),
                (-212.0 / 729.0, &k4),
            ],
        ),
    );
    let k6 = rhs(
        k,
        &axpy(
            s,
            h,
            &[
                (9017.0 / 3168.0, k1),
                (-355.0 / 33.0, &k2),
                (46732.0 / 5247.0, &k3),
                (49.0 / 176.0, &k4),
                (-5103.0 / 18656.0, &k5),
            ],
        ),
    );
    let out = axpy(
        s,
        h,
        &[
            (35.0 / 384.0, k1),
            (500.0 / 1113.0, &k3),
            (125.0 / 192.0, &k4),
            (-2187.0 / 6784.0, &k5),
            (11.0 / 84.0, &k6),
        ],
    );
    let k7 = rhs(k, &out);
    // b − b̂: the fifth- minus the fourth-order weights.
    let e = [
        71.0 / 57600.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    let mut err = 0.0f64;
    for c in 0..4 {
        let d = h
            * (e[0] * k1[c]
                + e[1] * k3[c]
                + e[2] * k4[c]
                + e[3] * k5[c]
                + e[4] * k6[c]
                + e[5] * k7[c]);
        err = err.max(d.abs());
    }
    (out, err)
}

/// An accepted point of a traced profile: its arc length, state, and the length of the step after it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Node {
    /// Arc length from the neck.
    pub sigma: f64,
    /// The state there.
    pub state: State,
}

/// Trace the profile of neck radius `y0` at reduced suction `k` from the neck (ψ = 0) into `nodes` until
/// `stop(state)` holds or ψ reaches π (the meniscus has turned back over itself). Returns false if the
/// integration failed (non-finite state or too many steps).
pub(super) fn trace(y0: f64, k: f64, stop: impl Fn(&State) -> bool, nodes: &mut Vec<Node>) -> bool {
    nodes.clear();
    let mut s: State = [0.0, y0, 0.0, 0.0];
    let mut sigma = 0.0;
    nodes.push(Node { sigma, state: s });
    // The first step is a small fraction of the neck's radius of curvature 1/(k + 1/y₀).
    let mut h = 1e-3 / (k.abs() + 1.0 / y0);
    for _ in 0..200_000 {
        if stop(&s) || s[2] >= std::f64::consts::PI {
            return true;
        }
        let k1 = rhs(k, &s);
        let (next, err) = dopri_step(k, &s, &k1, h);
        if !next.iter().all(|v| v.is_finite()) || next[1] <= 0.0 {
            h *= 0.25;
            continue;
        }
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * (TOL / err).powf(0.2)).clamp(0.2, 5.0)
        };
        if err <= TOL {
            sigma += h;
            s = next;
            nodes.push(Node { sigma, state: s });
        }
        h *= factor;
        if h < 1e-14 * (1.0 + sigma) {
            return false;
        }
    }
    false
}

/// Where the profile meets a sphere: the sphere lies on the +x side (its centre at x = X on the axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Contact {
    /// Distance from the neck to the sphere's centre along the axis (negative: the centre lies behind the neck).
    pub centre: f64,
    /// Filling angle δ: half-angle of the wetted cap, seen from the centre (rad).
    pub delta: f64,
    /// π·`slab`: the signed volume of revolution under the profile from the neck to the contact plane.
    pub slab: f64,
    /// Radius of the contact circle.
    pub y: f64,
}

/// The contact residual of a sphere of radius `r` with contact angle `theta` at a state, on the side `sgn`
/// (+1: the contact lies ahead of the neck; −1: behind it, the state being the mirror image), and its slope
/// in σ. The contact condition is y = R·sin δ with δ = π/2 − θ − sgn·ψ (model.md §3.9).
#[inline]
fn residual(s: &State, k: f64, r: f64, theta: f64, sgn: f64) -> (f64, f64) {
    let a = theta + sgn * s[2];
    let (sa, ca) = a.sin_cos();
    let dpsi = k + s[2].cos() / s[1];
    (s[1] - r * ca, s[2].sin() + r * sa * sgn * dpsi)
}

fn contact_at(s: &State, r: f64, theta: f64, sgn: f64) -> Contact {
    let a = theta + sgn * s[2];
    Contact {
        centre: sgn * s[0] + r * a.sin(),
        delta: FRAC_PI_2 - a,
        slab: sgn * s[3],
        y: s[1],
    }
}

/// The side of the neck on which a sphere of radius `r` meets the profile of neck radius `y0`: +1 ahead
/// (y₀ < R·cos θ), −1 behind (the neck then lies inside the sphere's shadow), 0 at the neck itself.
pub(super) fn side(y0: f64, r: f64, theta: f64) -> f64 {
    let f0 = y0 - r * theta.cos();
    if f0 < 0.0 {
        1.0
    } else if f0 > 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Whether a trace has gone far enough to hold the contact of a sphere of radius `r`: ahead, once the
/// residual is ≥ 0 (it rises monotonically while θ + ψ < π/2); behind, once it is ≤ 0 or ψ ≥ θ (after
/// which the residual only rises, so no contact exists).
pub(super) fn passed(s: &State, k: f64, r: f64, theta: f64, sgn: f64) -> bool {
    let (f, _) = residual(s, k, r, theta, sgn);
    if sgn > 0.0 {
        f >= 0.0
    } else {
        f <= 0.0 || s[2] >= theta
    }
}

/// The contact of a sphere of radius `r` on a traced profile (`nodes` from `trace`, long enough: see
/// `passed`), refined to round-off by Newton steps, each a Dormand–Prince step from the node before the
/// crossing. `None` when the sphere does not meet the profile.
pub(super) fn contact(nodes: &[Node], k: f64, r: f64, theta: f64) -> Option<Contact> {
    let y0 = nodes[0].state[1];
    let sgn = side(y0, r, theta);
    if sgn == 0.0 {
        return Some(contact_at(&nodes[0].state, r, theta, 1.0));
    }
    let f = |n: &Node| residual(&n.state, k, r, theta, sgn).0;
    // The first node past the crossing: by bisection ahead (the residual is monotone there), by a scan behind.
    let hi = if sgn > 0.0 {
        let idx = nodes.partition_point(|n| f(n) < 0.0);
        (idx < nodes.len()).then_some(idx)?
    } else {
        let idx = nodes
            .iter()
            .position(|n| f(n) <= 0.0 && n.state[2] < theta)?;
        // A crossing after ψ ≥ θ cannot happen (see `passed`).
        idx
    };
    if hi == 0 {
        return Some(contact_at(&nodes[0].state, r, theta, sgn));
    }
    let base = nodes[hi - 1];
    let span = nodes[hi].sigma - base.sigma;
    let k1 = rhs(k, &base.state);
    let at = |t: f64| dopri_step(k, &base.state, &k1, t).0;
    // Safeguarded Newton on the step length t ∈ [0, span].
    let (mut lo, mut up) = (0.0, span);
    let (f_lo, f_up) = (f(&base), f(&nodes[hi]));
    if f_up == 0.0 {
        return Some(contact_at(&nodes[hi].state, r, theta, sgn));
    }
    let mut t = span * f_lo / (f_lo - f_up);
    let mut state = at(t);
    for _ in 0..60 {
        let (ft, dft) = residual(&state, k, r, theta, sgn);
        if ft == 0.0 {
            break;
        }
        // Keep the bracket: f has the sign of f_lo before the crossing.
        if (ft < 0.0) == (f_lo < 0.0) {
            lo = t;
        } else {
            up = t;
        }
        let mut next = t - ft / dft;
        if !(next > lo && next < up) {
            next = 0.5 * (lo + up);
        }
        let done = (next - t).abs() <= 4.0 * f64::EPSILON * (base.sigma + t).max(1e-300);
        t = next;
        state = at(t);
        if done || up - lo <= 4.0 * f64::EPSILON * (base.sigma + up) {
            break;
        }
    }
    Some(contact_at(&state, r, theta, sgn))
}
