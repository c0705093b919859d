//! The Fibonacci lattice on the unit sphere (model.md §3.4), and the same points binned for cap queries: latitude
//! bands of equal height (hence equal area), each sorted by longitude and cut into equal longitude sectors,
//! so that a cap visits only the points it can reach and finds them without searching.

use glam::DVec3;
use std::f64::consts::{PI, TAU};

/// The P = 2N + 1 Fibonacci lattice points, i = −N … N in row order (model.md §3.4):
/// lat_i = asin(2i/(2N+1)), lon_i = 2π·i/Φ, u_i = (cos lon·cos lat, sin lon·cos lat, sin lat).
/// `p` must be odd.
pub fn fibonacci_lattice(p: usize) -> Vec<DVec3> {
    assert!(p % 2 == 1, "lattice size must be odd");
    let n = (p / 2) as i64;
    let phi = 0.5 * (1.0 + 5f64.sqrt());
    (-n..=n)
        .map(|i| {
            let lat = (2.0 * i as f64 / p as f64).asin();
            let lon = TAU * i as f64 / phi;
            DVec3::new(lon.cos() * lat.cos(), lon.sin() * lat.cos(), lat.sin())
        })
        .collect()
}

/// Bands per √P (9 bands at P = 4001, each about seven lattice spacings high). Each band's longitude range
/// is cut to the cap's widest extent within the band, so tall bands waste few tests and keep the per-band
/// cost of a query low; 0.1–0.15 was the measured optimum on the reference packing.
const BANDS_PER_SQRT_P: f64 = 0.15;

/// arccos with |error| ≤ 7e-5 rad (Abramowitz & Stegun 4.4.45), used only for conservative query bounds.
pub(crate) fn acos_approx(x: f64) -> f64 {
    let a = x.abs();
    let r = (1.0 - a).max(0.0).sqrt()
        * (1.570_728_8 + a * (-0.212_114_4 + a * (0.074_261 - a * 0.018_729_3)));
    if x < 0.0 { PI - r } else { r }
}

/// Bound on |acos_approx − acos| plus rounding, padded (checked densely in a unit test).
pub(crate) const ACOS_PAD: f64 = 2e-4;

/// Longitude in [0, 2π) of a unit vector from atan with |error| ≤ 1e-5 rad (Abramowitz & Stegun 4.4.47),
/// used only for conservative query bounds (padded by LON_PAD).
fn lon_approx(u: DVec3) -> f64 {
    let (ax, ay) = (u.x.abs(), u.y.abs());
    let (num, den) = if ay > ax { (ax, ay) } else { (ay, ax) };
    if den == 0.0 {
        return 0.0;
    }
    let t = num / den;
    let t2 = t * t;
    let mut a = t
        * (0.999_866
            + t2 * (-0.330_299_5 + t2 * (0.180_141 + t2 * (-0.085_133 + t2 * 0.020_835_1))));
    if ay > ax {
        a = 0.5 * PI - a;
    }
    if u.x < 0.0 {
        a = PI - a;
    }
    if u.y < 0.0 { TAU - a } else { a }
}

/// Bound on |lon_approx − lon| plus rounding, padded (checked densely in a unit test).
const LON_PAD: f64 = 3e-5;

/// A band of the binned lattice.
#[derive(Debug, Clone, Copy)]
struct Band {
    /// Sorted positions `start .. end`.
    start: u32,
    end: u32,
    /// Lowest and highest z of its points, and 1/√(1 − z²) there (infinite at a pole).
    z_lo: f64,
    z_hi: f64,
    inv_rho_lo: f64,
    inv_rho_hi: f64,
    /// Its sectors are `sector_start[sector_off .. sector_off + sectors + 1]`.
    sector_off: u32,
    sectors: u32,
}

/// The lattice binned for cap queries, points in structure-of-arrays form for the classification loop.
#[derive(Debug, Clone)]
pub struct Lattice {
    pub(crate) x: Vec<f64>,
    pub(crate) y: Vec<f64>,
    pub(crate) z: Vec<f64>,
    /// Row index (0 … P−1, i.e. i + N) in `fibonacci_lattice` order of each sorted point.
    index: Vec<u32>,
    bands: Vec<Band>,
    /// Per band and sector, the first sorted position of the sector (absolute), then the band's end.
    sector_start: Vec<u32>,
    /// Σ u over each run of `kernels::LATTICE_RUN` consecutive sorted points (full runs only), in point order.
    run_sums: Vec<[f64; 3]>,
    dz: f64,
}

/// A contiguous run of sorted lattice positions.
pub type Span = std::ops::Range<usize>;

fn lon_of(u: DVec3) -> f64 {
    let l = u.y.atan2(u.x);
    if l < 0.0 { l + TAU } else { l }
}

/// Sector of longitude `lon` ≥ 0 among `sectors` equal ones (truncation is floor here; no libm call).
fn sector_of(lon: f64, sectors: u32) -> i64 {
    (lon * (sectors as f64 / TAU)) as i64
}

impl Lattice {
    /// Build the binned lattice of `p` points (odd).
    pub fn new(p: usize) -> Self {
        let pts = fibonacci_lattice(p);
        let nb = ((p as f64).sqrt() * BANDS_PER_SQRT_P).round().max(1.0) as usize;
        let dz = 2.0 / nb as f64;
        let band_of = |z: f64| (((z + 1.0) / dz) as usize).min(nb - 1);
        let mut counts = vec![0u32; nb];
        for u in &pts {
            counts[band_of(u.z)] += 1;
        }
        let mut order: Vec<usize> = (0..p).collect();
        order.sort_by(|&a, &b| {
            let (ka, kb) = (band_of(pts[a].z), band_of(pts[b].z));
            // Sort within a band by sector, then longitude: the same float formula is used by queries.
            let sa = sector_of(lon_of(pts[a]), counts[ka].max(1));
            let sb = sector_of(lon_of(pts[b]), counts[kb].max(1));
            (ka, sa, lon_of(pts[a]))
                .partial_cmp(&(kb, sb, lon_of(pts[b])))
                .expect("lattice points are finite")
                .then(a.cmp(&b))
        });
        let sorted: Vec<DVec3> = order.iter().map(|&i| pts[i]).collect();
        let mut bands = Vec::with_capacity(nb);
        let mut sector_start = Vec::new();
        let mut pos = 0usize;
        for (k, &count) in counts.iter().enumerate() {
            let (start, end) = (pos, pos + count as usize);
            pos = end;
            let members = &sorted[start..end];
            let z_lo = members.iter().map(|u| u.z).fold(f64::INFINITY, f64::min);
            let z_hi = members
                .iter()
                .map(|u| u.z)
                .fold(f64::NEG_INFINITY, f64::max);
            let inv_rho = |z: f64| 1.0 / (1.0 - z * z).max(0.0).sqrt();
            let sectors = count.max(1);
            let sector_off = sector_start.len() as u32;
            let mut next = start;
            for s in 0..sectors as i64 {
                while next < end && sector_of(lon_of(sorted[next]), sectors) < s {
                    next += 1;
                }
                sector_start.push(next as u32);
            }
            sector_start.push(end as u32);
            debug_assert!(k < nb);
            bands.push(Band {
                start: start as u32,
                end: end as u32,
                z_lo,
                z_hi,
                inv_rho_lo: inv_rho(z_lo),
                inv_rho_hi: inv_rho(z_hi),
                sector_off,
                sectors,
            });
        }
        let run_sums = sorted
            .chunks_exact(super::kernels::LATTICE_RUN)
            .map(|c| {
                let s = c.iter().fold(DVec3::ZERO, |a, u| a + *u);
                [s.x, s.y, s.z]
            })
            .collect();
        Self {
            run_sums,
            x: sorted.iter().map(|u| u.x).collect(),
            y: sorted.iter().map(|u| u.y).collect(),
            z: sorted.iter().map(|u| u.z).collect(),
            index: order.iter().map(|&i| i as u32).collect(),
            bands,
            sector_start,
            dz,
        }
    }

    /// Number of points P.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether the lattice has no points.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Sorted point `k` as a vector.
    pub fn point(&self, k: usize) -> DVec3 {
        DVec3::new(self.x[k], self.y[k], self.z[k])
    }

    /// Σ u over each full run of sorted points (see `kernels::LATTICE_RUN`).
    pub(crate) fn run_sums(&self) -> &[[f64; 3]] {
        &self.run_sums
    }

    /// Row index (0-based, i + N) in `fibonacci_lattice` order of sorted point `k`.
    pub fn row_index(&self, k: usize) -> usize {
        self.index[k] as usize
    }

    /// Appends to `out` runs of sorted positions that together hold every point within angle `rho` of the
    /// unit vector `n` (and some more); no position is listed twice.
    pub fn spans_within(&self, n: DVec3, rho: f64, out: &mut Vec<Span>) {
        let (sin_rho, cos_rho) = rho.sin_cos();
        self.spans_within_trig(n, rho, sin_rho, cos_rho, out);
    }

    /// `spans_within` with sin ρ and cos ρ given.
    pub fn spans_within_trig(
        &self,
        n: DVec3,
        rho: f64,
        sin_rho: f64,
        cos_rho: f64,
        out: &mut Vec<Span>,
    ) {
        self.for_each_span_within(n, rho, sin_rho, cos_rho, |s| out.push(s));
    }

    /// Calls `f(span)` with the runs of `spans_within`.
    fn for_each_span_within(
        &self,
        n: DVec3,
        rho: f64,
        sin_rho: f64,
        cos_rho: f64,
        mut f: impl FnMut(Span),
    ) {
        // Slack so that points on the boundary are never lost to rounding; the caller's exact test decides.
        const PAD: f64 = 1e-9;
        if rho + PAD >= PI {
            f(0..self.len());
            return;
        }
        let nb = self.bands.len();
        let nz = n.z.clamp(-1.0, 1.0);
        let sn = (n.x * n.x + n.y * n.y).sqrt(); // sin of the colatitude φ_n of n
        // sin and cos of ρ + PAD (PAD² is below rounding).
        let (sin_rho, cos_rho) = (sin_rho + PAD * cos_rho, cos_rho - PAD * sin_rho);
        // z range of the cap: cos(φ_n ∓ ρ), or a pole when φ_n ≤ ρ (north) or φ_n ≥ π − ρ (south).
        let z_top = if nz >= cos_rho {
            1.0
        } else {
            nz * cos_rho + sn * sin_rho
        };
        let z_bot = if nz <= -cos_rho {
            -1.0
        } else {
            nz * cos_rho - sn * sin_rho
        };
        let k_lo = (((z_bot + 1.0) / self.dz) as usize)
            .saturating_sub(1)
            .min(nb - 1);
        let k_hi = ((((z_top + 1.0) / self.dz) as usize) + 1).min(nb - 1);
        let lon_n = lon_approx(n);
        let inv_sn = 1.0 / sn;
        // The longitude half-width w of the cap at height z has cos w = X(z) = (cos ρ − z·n_z)/(√(1−z²)·sin φ_n);
        // X has one critical point, z* = n_z/cos ρ, so its minimum over a band is at an end or at z*.
        let z_star = nz / cos_rho;
        let x_at = |z: f64, inv_rho: f64| {
            let x = (cos_rho - z * nz) * inv_rho * inv_sn;
            if x.is_nan() { f64::NEG_INFINITY } else { x }
        };
        for band in &self.bands[k_lo..=k_hi] {
            if band.start == band.end || band.z_hi < z_bot || band.z_lo > z_top {
                continue;
            }
            let mut x_min = x_at(band.z_lo, band.inv_rho_lo).min(x_at(band.z_hi, band.inv_rho_hi));
            if z_star >= band.z_lo && z_star <= band.z_hi {
                x_min = x_min.min(x_at(z_star, 1.0 / (1.0 - z_star * z_star).sqrt()));
            }
            if x_min > 1.0 {
                continue;
            }
            let (s0, s1) = (band.start as usize, band.end as usize);
            let w = if x_min <= -1.0 || !sn.is_normal() {
                PI
            } else {
                acos_approx(x_min) + ACOS_PAD + LON_PAD
            };
            if w >= PI {
                f(s0..s1);
                continue;
            }
            let m = band.sectors;
            let st = &self.sector_start[band.sector_off as usize..=(band.sector_off + m) as usize];
            let (a, b) = (lon_n - w, lon_n + w);
            // Points of longitude λ ∈ [a, b] lie in sectors floor(a·M/2π) ..= floor(b·M/2π) (mod M).
            let clamp = |s: i64| s.clamp(0, m as i64 - 1) as usize;
            if a < 0.0 || b >= TAU {
                // The range wraps: [0, b mod 2π] and [a mod 2π, 2π), one run if they meet.
                let (sa, sb) = if a < 0.0 {
                    (clamp(sector_of(a + TAU, m)), clamp(sector_of(b, m)))
                } else {
                    (clamp(sector_of(a, m)), clamp(sector_of(b - TAU, m)))
                };
                if sa <= sb {
                    f(s0..s1);
                } else {
                    f(s0..st[sb + 1] as usize);
                    f(st[sa] as usize..s1);
                }
            } else {
                f(st[clamp(sector_of(a, m))] as usize..st[clamp(sector_of(b, m)) + 1] as usize);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acos_approx_error_is_within_its_pad() {
        let mut worst = 0.0f64;
        for k in 0..=2_000_000 {
            let x = -1.0 + 2.0 * k as f64 / 2_000_000.0;
            worst = worst.max((acos_approx(x) - x.acos()).abs());
        }
        assert!(worst < 0.5 * ACOS_PAD, "{worst:e}");
    }

    #[test]
    fn lon_approx_error_is_within_its_pad() {
        let mut worst = 0.0f64;
        for k in 0..2_000_000 {
            let a = TAU * k as f64 / 2_000_000.0;
            for z in [0.0, 0.7, -0.999] {
                let r = (1.0f64 - z * z).sqrt();
                let u = DVec3::new(r * a.cos(), r * a.sin(), z);
                let e = (lon_approx(u) - lon_of(u)).abs();
                worst = worst.max(e.min(TAU - e));
            }
        }
        assert!(worst < 0.5 * LON_PAD, "{worst:e}");
    }

    #[test]
    fn sectors_partition_each_band() {
        let lat = Lattice::new(4001);
        let mut seen = vec![0u8; lat.len()];
        for band in &lat.bands {
            let st = &lat.sector_start
                [band.sector_off as usize..=(band.sector_off + band.sectors) as usize];
            assert_eq!(st[0], band.start);
            assert_eq!(*st.last().unwrap(), band.end);
            assert!(st.windows(2).all(|w| w[0] <= w[1]));
            for k in band.start..band.end {
                seen[k as usize] += 1;
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
    }
}
