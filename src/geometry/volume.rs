//! Volume of a sphere inside an axis-aligned box (for the void ratio of an interior box, model.md §5.2):
//! the area of a disk inside a rectangle in closed form, integrated over z by Gauss–Legendre quadrature
//! on pieces between the heights where the area is not smooth.

use super::Aabb;
use glam::DVec3;
use std::f64::consts::PI;

/// ∫ sqrt(ρ² − u²) du (primitive), |u| ≤ ρ.
fn chord_primitive(u: f64, rho: f64) -> f64 {
    let u = u.clamp(-rho, rho);
    0.5 * (u * (rho * rho - u * u).max(0.0).sqrt() + rho * rho * (u / rho).asin())
}

/// Area of the disk (centre `c`, radius `rho`) inside the rectangle [x0, x1] × [y0, y1].
pub fn disk_rect_area(c: (f64, f64), rho: f64, x: (f64, f64), y: (f64, f64)) -> f64 {
    if rho <= 0.0 {
        return 0.0;
    }
    // Work relative to the centre: u = x − cx, v = y − cy.
    let (u0, u1) = ((x.0 - c.0).max(-rho), (x.1 - c.0).min(rho));
    if u1 <= u0 {
        return 0.0;
    }
    let (v0, v1) = (y.0 - c.1, y.1 - c.1);
    // Chord half-height s(u) = sqrt(ρ² − u²); the clipped height min(v1, s) − max(v0, −s) changes form
    // where s = |v0| or s = |v1|.
    let mut cuts = vec![u0, u1];
    for t in [v0.abs(), v1.abs()] {
        if t < rho {
            let w = (rho * rho - t * t).sqrt();
            for u in [-w, w] {
                if u > u0 && u < u1 {
                    cuts.push(u);
                }
            }
        }
    }
    cuts.sort_by(f64::total_cmp);
    let mut area = 0.0;
    for win in cuts.windows(2) {
        let (a, b) = (win[0], win[1]);
        if b <= a {
            continue;
        }
        let m = 0.5 * (a + b);
        let s = (rho * rho - m * m).max(0.0).sqrt();
        let top_is_chord = s < v1;
        let bottom_is_chord = -s > v0;
        let top = if top_is_chord { s } else { v1 };
        let bottom = if bottom_is_chord { -s } else { v0 };
        if top <= bottom {
            continue;
        }
        let chord = chord_primitive(b, rho) - chord_primitive(a, rho);
        let width = b - a;
        area += match (top_is_chord, bottom_is_chord) {
            (true, true) => 2.0 * chord,
            (true, false) => chord - v0 * width,
            (false, true) => v1 * width + chord,
            (false, false) => (v1 - v0) * width,
        };
    }
    area
}

/// Gauss–Legendre nodes and weights on [−1, 1], 16 points.
const GL16: [(f64, f64); 8] = [
    (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
    (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
    (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
    (0.617_876_244_402_643_7, 0.149_595_988_816_576_7),
    (0.755_404_408_355_003, 0.124_628_971_255_533_9),
    (0.865_631_202_387_831_7, 0.095_158_511_682_492_78),
    (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
    (0.989_400_934_991_649_9, 0.027_152_459_411_754_09),
];

/// Volume of the sphere (centre `c`, radius `r`) inside `b`.
pub fn sphere_box_volume(c: DVec3, r: f64, b: &Aabb) -> f64 {
    let (z0, z1) = ((b.lo.z - c.z).max(-r), (b.hi.z - c.z).min(r));
    if z1 <= z0 {
        return 0.0;
    }
    if (c - DVec3::splat(r)).cmpge(b.lo).all() && (c + DVec3::splat(r)).cmple(b.hi).all() {
        return 4.0 / 3.0 * PI * r * r * r;
    }
    // The disk area is not smooth where its radius reaches an edge line or a corner of the rectangle.
    let (dx0, dx1, dy0, dy1) = (b.lo.x - c.x, b.hi.x - c.x, b.lo.y - c.y, b.hi.y - c.y);
    let mut dists = vec![dx0.abs(), dx1.abs(), dy0.abs(), dy1.abs()];
    for &ex in &[dx0, dx1] {
        for &ey in &[dy0, dy1] {
            dists.push((ex * ex + ey * ey).sqrt());
        }
    }
    let mut cuts = vec![z0, z1];
    for d in dists {
        if d < r {
            let h = (r * r - d * d).sqrt();
            for z in [-h, h] {
                if z > z0 && z < z1 {
                    cuts.push(z);
                }
            }
        }
    }
    cuts.sort_by(f64::total_cmp);
    let mut vol = 0.0;
    for win in cuts.windows(2) {
        let (a, bz) = (win[0], win[1]);
        let (mid, half) = (0.5 * (a + bz), 0.5 * (bz - a));
        for &(xi, w) in &GL16 {
            for z in [mid - half * xi, mid + half * xi] {
                let rho = (r * r - z * z).max(0.0).sqrt();
                vol +=
                    w * half * disk_rect_area((c.x, c.y), rho, (b.lo.x, b.hi.x), (b.lo.y, b.hi.y));
            }
        }
    }
    vol
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn cap(r: f64, h: f64) -> f64 {
        PI * h * h * (3.0 * r - h) / 3.0
    }

    #[test]
    fn disk_area_limits() {
        let full = disk_rect_area((0.0, 0.0), 1.0, (-2.0, 2.0), (-2.0, 2.0));
        assert!((full - PI).abs() < 1e-14);
        let half = disk_rect_area((0.0, 0.0), 1.0, (0.0, 2.0), (-2.0, 2.0));
        assert!((half - PI / 2.0).abs() < 1e-14);
        let quarter = disk_rect_area((0.0, 0.0), 1.0, (0.0, 2.0), (0.0, 2.0));
        assert!((quarter - PI / 4.0).abs() < 1e-14);
        let square = disk_rect_area((0.0, 0.0), 1.0, (-0.5, 0.5), (-0.5, 0.5));
        assert!((square - 1.0).abs() < 1e-14);
    }

    #[test]
    fn sphere_cut_by_one_and_two_planes() {
        let r = 1.0;
        let big = 10.0;
        let b = Aabb::new(DVec3::new(-big, -big, 0.3), DVec3::splat(big));
        assert!((sphere_box_volume(DVec3::ZERO, r, &b) / cap(r, 0.7) - 1.0).abs() < 1e-6);
        let b = Aabb::new(DVec3::new(0.0, -big, 0.0), DVec3::splat(big));
        let quarter = PI / 3.0;
        assert!((sphere_box_volume(DVec3::ZERO, r, &b) / quarter - 1.0).abs() < 1e-6);
    }

    proptest! {
        #[test]
        fn matches_a_point_count(cx in -1.0f64..1.0, cy in -1.0f64..1.0, cz in -1.0f64..1.0) {
            let b = Aabb::new(DVec3::new(-0.7, -0.4, -0.9), DVec3::new(0.8, 0.6, 0.5));
            let c = DVec3::new(cx, cy, cz);
            let v = sphere_box_volume(c, 0.6, &b);
            // Midpoint count on a grid aligned with the faces of box ∩ bounding box of the ball.
            let lo = b.lo.max(c - DVec3::splat(0.6));
            let hi = b.hi.min(c + DVec3::splat(0.6));
            let n = 80;
            let h = (hi - lo) / n as f64;
            let mut count = 0usize;
            for i in 0..n { for j in 0..n { for k in 0..n {
                let p = lo + DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * h;
                if (p - c).length() <= 0.6 { count += 1; }
            }}}
            let grid = if hi.cmpgt(lo).all() { count as f64 * h.x * h.y * h.z } else { 0.0 };
            // The count's error comes from the curved surface only: well below 0.5 % of the ball.
            prop_assert!((v - grid).abs() < 0.005 * 4.0 / 3.0 * PI * 0.216, "{v} vs {grid}");
        }
    }
}
