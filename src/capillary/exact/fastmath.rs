//! A two-argument arctangent for the arc sums: within a few ulp of the correctly rounded value, about
//! three times cheaper than the C library's, which spends most of its time on exact rounding. Every
//! free arc needs two (its angle and its pole-form term), so this is the hottest function of the
//! exact mode.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// atan(j/8), j = 0..=8, correctly rounded (computed with 50-digit arithmetic).
const ATAN_EIGHTHS: [f64; 9] = [
    0.0,
    0.124_354_994_546_761_44,
    0.244_978_663_126_864_14,
    0.358_770_670_270_572_25,
    0.463_647_609_000_806_1,
    0.558_599_315_343_562_4,
    0.643_501_108_793_284_4,
    0.718_829_999_621_624_5,
    FRAC_PI_4,
];

/// atan(u) for |u| ≤ 1/16: the Taylor series to u¹³ (first omitted term below 6e-20), evaluated by
/// Estrin's scheme to keep the dependency chain short.
#[inline]
fn atan_small(u: f64) -> f64 {
    let w = u * u;
    let w2 = w * w;
    let p01 = 1.0 - w * (1.0 / 3.0);
    let p23 = 1.0 / 5.0 - w * (1.0 / 7.0);
    let p45 = 1.0 / 9.0 - w * (1.0 / 11.0);
    let p6 = 1.0 / 13.0;
    let p = p01 + w2 * (p23 + w2 * (p45 + w2 * p6));
    u * p
}

/// atan(num/den) for 0 ≤ num ≤ den, den > 0, by atan(t) = atan(c) + atan((t − c)/(1 + t·c)) with
/// c the multiple of 1/8 nearest to t, written with num and den to avoid rounding t first. The
/// index comes from comparisons, not a second division (a rounding at a boundary only widens |u|
/// past 1/16 by an ulp).
#[inline(always)]
fn atan_unit(num: f64, den: f64) -> f64 {
    let s = 16.0 * num;
    let mut j = 0usize;
    for k in [1.0, 3.0, 5.0, 7.0, 9.0, 11.0, 13.0, 15.0] {
        j += usize::from(s > k * den);
    }
    let c = j as f64 * 0.125;
    ATAN_EIGHTHS[j.min(8)] + atan_small((num - c * den) / (den + c * num))
}

/// atan2(y, x) in [−π, π]; atan2(0, 0) = 0 like the C library's, but atan2(−0, x < 0) = +π
/// (no caller tells the two zeros apart). Finite inputs only.
#[inline(always)]
pub(super) fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (num, den) = if ay > ax { (ax, ay) } else { (ay, ax) };
    if den == 0.0 {
        return 0.0;
    }
    let mut r = atan_unit(num, den);
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 { -r } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_library_atan2() {
        // A deterministic sweep of directions and magnitudes, including the reduction boundaries.
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..n {
            let a = -PI + 2.0 * PI * (i as f64 + 0.37) / n as f64;
            let m = 10f64.powi(i % 7 - 3);
            let (y, x) = (m * a.sin(), m * a.cos());
            worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
        }
        for t in [
            0.0625,
            0.0625 + 1e-17,
            0.9375,
            0.5,
            1.0,
            0.0,
            1e-300,
            1e-8,
            1.0 - 1e-16,
        ] {
            for (y, x) in [(t, 1.0), (1.0, t), (-t - 1e-300, -1.0), (-1.0, t)] {
                worst = worst.max((atan2(y, x) - f64::atan2(y, x)).abs());
            }
        }
        assert!(worst <= 2.0 * f64::EPSILON, "worst {worst:e}");
        assert_eq!(atan2(0.0, 0.0), 0.0);
        assert_eq!(atan2(0.0, -1.0), PI);
        assert_eq!(atan2(-1.0, 0.0), -FRAC_PI_2);
    }
}
