//! One Young–Laplace pendular bridge solved directly (model.md §3.9): the gap D(y₀) of the profile of neck
//! radius y₀, its maximum (rupture) and the stable root D(y₀) = D on the larger-neck branch. Lengths are
//! dimensionless inside (unit ℓ = the smaller radius), SI at the public edge.

use super::profile::{Contact, Node, contact, passed, side, trace};
use std::f64::consts::PI;

/// Both contacts of the profile of neck radius `y0` (unit ℓ, reduced suction `k`) with spheres `a` and `b`.
pub(super) fn contacts(
    y0: f64,
    a: f64,
    b: f64,
    k: f64,
    theta: f64,
    nodes: &mut Vec<Node>,
) -> Option<(Contact, Contact)> {
    let (sa, sb) = (side(y0, a, theta), side(y0, b, theta));
    let ok = trace(
        y0,
        k,
        |s| passed(s, k, a, theta, sa) && passed(s, k, b, theta, sb),
        nodes,
    );
    if !ok {
        return None;
    }
    Some((contact(nodes, k, a, theta)?, contact(nodes, k, b, theta)?))
}

/// The volume of a spherical cap of radius `r` and half-angle `delta` (height r·(1 − cos δ)).
pub(super) fn cap_volume(r: f64, delta: f64) -> f64 {
    let h = 2.0 * r * (0.5 * delta).sin().powi(2);
    PI * h * h * (3.0 * r - h) / 3.0
}

/// The volume of the lens common to two overlapping spheres `a`, `b` at centre distance `d` (0 when apart).
pub(super) fn lens_volume(a: f64, b: f64, d: f64) -> f64 {
    if d >= a + b {
        return 0.0;
    }
    let p = a + b - d;
    PI * p * p * (d * d + 2.0 * d * (a + b) - 3.0 * (a - b) * (a - b)) / (12.0 * d)
}

/// One side's share of the liquid volume: the slab of revolution under the profile from the neck to the
/// contact plane, less the part of the sphere inside it (model.md §3.9).
pub(super) fn side_volume(c: &Contact, r: f64) -> f64 {
    PI * c.slab - cap_volume(r, c.delta)
}

/// The gap D(y₀) = X_A + X_B − a − b, or `None` where a sphere does not meet the profile.
fn gap_of(y0: f64, a: f64, b: f64, k: f64, theta: f64, nodes: &mut Vec<Node>) -> Option<f64> {
    contacts(y0, a, b, k, theta, nodes).map(|(ca, cb)| ca.centre + cb.centre - a - b)
}

/// The maximum of a unimodal `f` on [lo, hi] by golden-section search in ln y₀, to 1e-10 relative in y₀
/// (the value at a smooth maximum is then exact to round-off).
fn golden_max(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> (f64, f64) {
    const G: f64 = 0.618_033_988_749_894_8;
    let (mut a, mut b) = (lo.ln(), hi.ln());
    let mut c = b - G * (b - a);
    let mut d = a + G * (b - a);
    let (mut fc, mut fd) = (f(c.exp()), f(d.exp()));
    while b - a > 1e-10 {
        if fc > fd {
            b = d;
            (d, fd) = (c, fc);
            c = b - G * (b - a);
            fc = f(c.exp());
        } else {
            a = c;
            (c, fc) = (d, fd);
            d = a + G * (b - a);
            fd = f(d.exp());
        }
    }
    if fc > fd {
        (c.exp(), fc)
    } else {
        (d.exp(), fd)
    }
}

/// A root of `f` between `a` and `b` (f(a), f(b) of opposite signs) by the Illinois method, to the last ulps.
pub(super) fn illinois(
    f: impl Fn(f64) -> f64,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
) -> f64 {
    let mut last = 0;
    for _ in 0..200 {
        if fb == 0.0 || (b - a).abs() <= 4.0 * f64::EPSILON * b.abs().max(a.abs()) {
            return b;
        }
        let c = b - fb * (b - a) / (fb - fa);
        let c = if (c - a) * (c - b) < 0.0 {
            c
        } else {
            0.5 * (a + b)
        };
        let fc = f(c);
        if (fc < 0.0) == (fb < 0.0) {
            // The retained end keeps its point; halve its value if it was retained before (Illinois).
            if last == -1 {
                fa *= 0.5;
            }
            last = -1;
        } else {
            (a, fa) = (b, fb);
            last = 1;
        }
        (b, fb) = (c, fc);
    }
    b
}

/// The rupture of the pair in unit ℓ: (y₀*, D_max), the neck and the gap where D(y₀) peaks.
pub(super) fn rupture(a: f64, b: f64, k: f64, theta: f64, nodes: &mut Vec<Node>) -> (f64, f64) {
    let top = a.min(b) * theta.cos();
    let lo = 1e-4 * top.min(if k > 0.0 { 1.0 / k } else { top });
    let cell = std::cell::RefCell::new(nodes);
    golden_max(lo, top, |y| {
        gap_of(y, a, b, k, theta, &mut cell.borrow_mut()).unwrap_or(f64::NEG_INFINITY)
    })
}

/// The stable neck radius (unit ℓ) of the pair at gap `gap`, or `None` when ruptured (gap above the rupture gap)
/// or when no profile meets both spheres at that gap (overlaps deeper than the bridge allows).
pub(super) fn stable_neck(
    a: f64,
    b: f64,
    gap: f64,
    k: f64,
    theta: f64,
    nodes: &mut Vec<Node>,
) -> Option<f64> {
    let (y_star, d_max) = rupture(a, b, k, theta, nodes);
    if gap > d_max {
        return None;
    }
    let cell = std::cell::RefCell::new(nodes);
    let g = |y: f64| gap_of(y, a, b, k, theta, &mut cell.borrow_mut());
    let top = a.min(b) * theta.cos();
    let mut hi = top;
    let mut g_hi = g(hi)? - gap;
    if g_hi > 0.0 {
        // Deeper overlap: behind-the-neck contacts, up to the largest neck that still meets both spheres.
        let (mut ok, mut bad) = (top, a.min(b));
        for _ in 0..60 {
            let mid = 0.5 * (ok + bad);
            if g(mid).is_some() {
                ok = mid
            } else {
                bad = mid
            }
        }
        hi = ok;
        g_hi = g(hi)? - gap;
        if g_hi > 0.0 {
            return None;
        }
    }
    let f = |y: f64| g(y).map_or(-1.0, |v| v - gap);
    Some(illinois(f, y_star, hi, d_max - gap, g_hi))
}

/// A solved pendular bridge in unit ℓ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Solved {
    /// Neck radius.
    pub neck: f64,
    /// Filling angles on a and b (rad).
    pub delta: (f64, f64),
    /// Liquid volume.
    pub volume: f64,
}

/// The bridge at the neck `y0` between spheres `a` and `b` (unit ℓ).
pub(super) fn at_neck(
    y0: f64,
    a: f64,
    b: f64,
    k: f64,
    theta: f64,
    nodes: &mut Vec<Node>,
) -> Option<Solved> {
    let (ca, cb) = contacts(y0, a, b, k, theta, nodes)?;
    let d = ca.centre + cb.centre;
    Some(Solved {
        neck: y0,
        delta: (ca.delta, cb.delta),
        volume: side_volume(&ca, a) + side_volume(&cb, b) + lens_volume(a, b, d),
    })
}
