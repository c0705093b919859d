//! Reference integrators for the exact-mode tests, deliberately independent of the arc code: a
//! midpoint rule along every rim, a ring integral and a Fibonacci point count for the area, and the
//! cluster22 caps read from the copied reference CSVs.
#![allow(dead_code)]

use std::f64::consts::{PI, TAU};

use glam::DVec3;
use unsatdem::capillary::Cap;

/// Midpoint-rule line integrals along the contact line, with a bound on their own error.
#[derive(Debug, Clone, Copy)]
pub struct RimReference {
    pub vector_area: DVec3,
    pub tension: DVec3,
    pub line_length: f64,
    /// Bounds on |error| of each result: every covered interval of a rim has its two ends misplaced
    /// by at most half a step, and the integrands are bounded by ½R²·sin θ (vector area), R·sin θ
    /// (tension, length) per radian.
    pub err_vector_area: f64,
    pub err_tension: f64,
    pub err_length: f64,
}

fn frame(n: DVec3) -> (DVec3, DVec3) {
    // Gram–Schmidt against the coordinate axis least aligned with n.
    let a = if n.x.abs() < 0.6 {
        DVec3::X
    } else if n.y.abs() < 0.6 {
        DVec3::Y
    } else {
        DVec3::Z
    };
    let e1 = (a - a.dot(n) * n).normalize();
    (e1, n.cross(e1))
}

fn inside(u: DVec3, cap: &Cap) -> bool {
    // Angle comparison, accurate at every angle.
    u.cross(cap.axis).length().atan2(u.dot(cap.axis)) < cap.theta
}

/// ∫ over the boundary of the union of `caps`: each rim sampled at `n` midpoints, a point kept when
/// it lies outside every other cap.
pub fn rim_reference(caps: &[Cap], radius: f64, n: usize) -> RimReference {
    let dphi = TAU / n as f64;
    let (mut va, mut tn, mut len) = (DVec3::ZERO, DVec3::ZERO, 0.0);
    let mut err_unit = 0.0; // Σ over runs of sin θ · dφ
    for (k, cap) in caps.iter().enumerate() {
        let axis = cap.axis.normalize();
        let (e1, e2) = frame(axis);
        let (s, c) = cap.theta.sin_cos();
        for j in 0..n {
            let phi = (j as f64 + 0.5) * dphi;
            let (sp, cp) = phi.sin_cos();
            let u = c * axis + s * (cp * e1 + sp * e2);
            let kept = caps
                .iter()
                .enumerate()
                .all(|(m, other)| m == k || !inside(u, other));
            if kept {
                let du = s * (cp * e2 - sp * e1); // du/dφ
                va += 0.5 * radius * radius * u.cross(du) * dphi;
                let tau = (axis - u.dot(axis) * u).normalize();
                tn += tau * radius * s * dphi;
                len += radius * s * dphi;
            }
        }
        // Each cap whose rim crosses this one covers one interval of it; the midpoint rule misplaces
        // each of its two ends by at most half a step (an interval shorter than a step may be missed
        // whole, within the same bound).
        let crossing = caps
            .iter()
            .enumerate()
            .filter(|&(m, other)| {
                let a = axis.cross(other.axis).length().atan2(axis.dot(other.axis));
                m != k
                    && a > (cap.theta - other.theta).abs()
                    && a < cap.theta + other.theta
                    && a < 2.0 * PI - cap.theta - other.theta
            })
            .count();
        err_unit += s * dphi * crossing as f64;
    }
    RimReference {
        vector_area: va,
        tension: tn,
        line_length: len,
        err_vector_area: 0.5 * radius * radius * err_unit * 1.01,
        err_tension: radius * err_unit * 1.01,
        err_length: radius * err_unit * 1.01,
    }
}

/// Area of the union by rings of constant latitude about z: on each ring every cap covers one
/// longitude interval (spherical law of cosines), their union is measured exactly, and the rings are
/// summed by the midpoint rule in z (equal-area rings). The integrand is continuous with square-root
/// kinks where a ring touches a rim, so the error falls like M^-1.5.
pub fn ring_area(caps: &[Cap], radius: f64, rings: usize) -> f64 {
    let mut intervals: Vec<(f64, f64)> = Vec::new();
    let mut covered = 0.0;
    for i in 0..rings {
        let z = -1.0 + 2.0 * (i as f64 + 0.5) / rings as f64;
        let rho = (1.0 - z * z).sqrt();
        intervals.clear();
        let mut full = false;
        for cap in caps {
            let n = cap.axis.normalize();
            let rn = n.x.hypot(n.y);
            let lon = n.y.atan2(n.x);
            let cth = cap.theta.cos();
            // u·n = z·n_z + ρ·r_n·cos(λ − λ_n) > cos θ
            if rho * rn < 1e-300 {
                if z * n.z > cth {
                    full = true;
                }
                continue;
            }
            let x = (cth - z * n.z) / (rho * rn);
            if x <= -1.0 {
                full = true;
            } else if x < 1.0 {
                let h = x.acos();
                let a = (lon - h).rem_euclid(TAU);
                intervals.push((a, a + 2.0 * h));
            }
        }
        let frac = if full {
            1.0
        } else {
            union_length(&mut intervals) / TAU
        };
        covered += frac;
    }
    4.0 * PI * radius * radius * covered / rings as f64
}

fn union_length(iv: &mut [(f64, f64)]) -> f64 {
    if iv.is_empty() {
        return 0.0;
    }
    // Split wrapping intervals in two, then merge on [0, 2π).
    let mut parts: Vec<(f64, f64)> = Vec::with_capacity(2 * iv.len());
    for &(a, b) in iv.iter() {
        if b > TAU {
            parts.push((a, TAU));
            parts.push((0.0, b - TAU));
        } else {
            parts.push((a, b));
        }
    }
    parts.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut total, mut cur) = (0.0, parts[0]);
    for &(a, b) in &parts[1..] {
        if a > cur.1 {
            total += cur.1 - cur.0;
            cur = (a, b);
        } else {
            cur.1 = cur.1.max(b);
        }
    }
    total + (cur.1 - cur.0)
}

/// model.md §3.4 Fibonacci lattice with P = 2N + 1 points.
pub fn fibonacci(p: usize) -> Vec<DVec3> {
    assert!(p % 2 == 1);
    let n = (p as i64 - 1) / 2;
    let golden = (1.0 + 5f64.sqrt()) / 2.0;
    (-n..=n)
        .map(|i| {
            let lat = (2.0 * i as f64 / p as f64).asin();
            let lon = TAU * i as f64 / golden;
            DVec3::new(lon.cos() * lat.cos(), lon.sin() * lat.cos(), lat.sin())
        })
        .collect()
}

/// Area of the union by counting lattice points inside some cap.
pub fn point_count_area(caps: &[Cap], radius: f64, lattice: &[DVec3]) -> f64 {
    let count = lattice
        .iter()
        .filter(|&&u| caps.iter().any(|c| inside(u, c)))
        .count();
    4.0 * PI * radius * radius * count as f64 / lattice.len() as f64
}

/// One particle of the cluster22 reference configuration with its final caps at one suction.
#[derive(Debug, Clone)]
pub struct ClusterParticle {
    pub index: usize,
    pub radius: f64,
    pub caps: Vec<Cap>,
}

const CONFIGS: &str = include_str!("../data/exact/cluster22_configs.csv");
const BRIDGES: &str = include_str!("../data/exact/cluster22_bridges.csv");
/// The reference's own lattice results for cluster22 (P = 1001 and 4001, policy drop, line cap max):
/// suction, P, particle, Fx, Fy, Fz, area, line_length, n_caps.
pub const LATTICE: &str = include_str!("../data/exact/cluster22_lattice.csv");

/// Centres and radii of the 22 cluster spheres, in file order (column 0 is the row index).
pub fn cluster22_spheres() -> (Vec<DVec3>, Vec<f64>) {
    CONFIGS
        .lines()
        .skip(1)
        .enumerate()
        .map(|(k, line)| {
            let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(f[0] as usize, k, "cluster22 rows are in index order");
            (DVec3::new(f[1], f[2], f[3]), f[4])
        })
        .unzip()
}

/// Caps of every cluster22 particle at `suction` (policy `drop`): the cap on i of bridge (i, j)
/// points towards j with half-angle θ_i, the cap on j the other way with θ_j; ruptured bridges wet
/// nothing.
pub fn cluster22(suction: f64) -> Vec<ClusterParticle> {
    let (centres, radii) = cluster22_spheres();
    let mut out: Vec<ClusterParticle> = radii
        .iter()
        .enumerate()
        .map(|(index, &radius)| ClusterParticle {
            index,
            radius,
            caps: Vec::new(),
        })
        .collect();
    for line in BRIDGES.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let s: f64 = f[0].parse().unwrap();
        if s != suction || f[3] == "ruptured" {
            continue;
        }
        let (i, j): (usize, usize) = (f[1].parse().unwrap(), f[2].parse().unwrap());
        let (ti, tj): (f64, f64) = (f[4].parse().unwrap(), f[5].parse().unwrap());
        let axis = (centres[j] - centres[i]).normalize();
        out[i].caps.push(Cap { axis, theta: ti });
        out[j].caps.push(Cap {
            axis: -axis,
            theta: tj,
        });
    }
    out
}
