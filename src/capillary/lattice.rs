//! The Fibonacci lattice on the unit sphere (SPEC 3.4), and the same points binned by latitude band and
//! sorted by longitude inside each band, so that a cap visits only the points it can reach.

use glam::DVec3;
use std::f64::consts::{PI, TAU};

/// The P = 2N + 1 Fibonacci lattice points, i = −N … N in row order (SPEC 3.4):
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

/// Bands per √P: with √P bands each band is about one lattice spacing high and holds about √P points, so
/// a cap's reach is covered tightly and a band's longitude range is found by two binary searches.
const BANDS_PER_SQRT_P: f64 = 1.0;

/// The lattice binned for cap queries: points sorted by band (equal-z, hence equal-area, slices) and by
/// longitude inside each band, in structure-of-arrays form for the classification loop.
#[derive(Debug, Clone)]
pub struct Lattice {
    pub(crate) x: Vec<f64>,
    pub(crate) y: Vec<f64>,
    pub(crate) z: Vec<f64>,
    /// Longitude in [0, 2π) of each sorted point (the search key inside a band).
    lon: Vec<f64>,
    /// Row index (0 … P−1, i.e. i + N) in `fibonacci_lattice` order of each sorted point.
    pub(crate) index: Vec<u32>,
    /// Band k holds sorted points band_start[k] .. band_start[k+1]; band k spans z in [−1 + k·dz, −1 + (k+1)·dz].
    band_start: Vec<u32>,
    dz: f64,
}

/// A contiguous run of sorted lattice positions.
pub(crate) type Span = std::ops::Range<usize>;

impl Lattice {
    /// Build the binned lattice of `p` points (odd).
    pub fn new(p: usize) -> Self {
        let pts = fibonacci_lattice(p);
        let nb = ((p as f64).sqrt() * BANDS_PER_SQRT_P).round().max(1.0) as usize;
        let dz = 2.0 / nb as f64;
        let band_of = |z: f64| (((z + 1.0) / dz).floor().max(0.0) as usize).min(nb - 1);
        let lon_of = |u: DVec3| {
            let l = u.y.atan2(u.x);
            if l < 0.0 { l + TAU } else { l }
        };
        let mut order: Vec<usize> = (0..p).collect();
        order.sort_by(|&a, &b| {
            (band_of(pts[a].z), lon_of(pts[a]))
                .partial_cmp(&(band_of(pts[b].z), lon_of(pts[b])))
                .expect("lattice points are finite")
                .then(a.cmp(&b))
        });
        let mut band_start = vec![0u32; nb + 1];
        for &i in &order {
            band_start[band_of(pts[i].z) + 1] += 1;
        }
        for k in 0..nb {
            band_start[k + 1] += band_start[k];
        }
        Self {
            x: order.iter().map(|&i| pts[i].x).collect(),
            y: order.iter().map(|&i| pts[i].y).collect(),
            z: order.iter().map(|&i| pts[i].z).collect(),
            lon: order.iter().map(|&i| lon_of(pts[i])).collect(),
            index: order.iter().map(|&i| i as u32).collect(),
            band_start,
            dz,
        }
    }

    /// Number of points P.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Sorted point `k` as a vector.
    pub fn point(&self, k: usize) -> DVec3 {
        DVec3::new(self.x[k], self.y[k], self.z[k])
    }

    /// Row index (0-based, i + N) in `fibonacci_lattice` order of sorted point `k`.
    pub fn row_index(&self, k: usize) -> usize {
        self.index[k] as usize
    }

    fn bands(&self) -> usize {
        self.band_start.len() - 1
    }

    /// Calls `f(span)` with runs of sorted positions that together hold every point within angle `rho` of
    /// the unit vector `n` (and a few more). Each position is passed at most once.
    pub(crate) fn for_each_span_within(&self, n: DVec3, rho: f64, mut f: impl FnMut(Span)) {
        // Slack so that points on the boundary are never lost to rounding; the caller's exact test decides.
        const PAD: f64 = 1e-9;
        let nb = self.bands();
        if rho + PAD >= PI {
            f(0..self.len());
            return;
        }
        let nz = n.z.clamp(-1.0, 1.0);
        let sn = n.x.hypot(n.y); // sin of the colatitude of n
        let colat = sn.atan2(nz);
        let z_hi = if colat - rho - PAD <= 0.0 {
            1.0
        } else {
            (colat - rho - PAD).cos()
        };
        let z_lo = if colat + rho + PAD >= PI {
            -1.0
        } else {
            (colat + rho + PAD).cos()
        };
        let k_lo = (((z_lo + 1.0) / self.dz).floor().max(0.0) as usize).min(nb - 1);
        let k_hi = (((z_hi + 1.0) / self.dz).floor().max(0.0) as usize).min(nb - 1);
        let polar = colat - rho - PAD <= 0.0 || colat + rho + PAD >= PI;
        let lon_n = {
            let l = n.y.atan2(n.x);
            if l < 0.0 { l + TAU } else { l }
        };
        let (cos_rho, sin_rho) = (rho.cos(), rho.sin());
        // Latitude of the cap's widest point (where its rim is tangent to a meridian): z* = n_z / cos ρ.
        let z_star = if polar { 0.0 } else { nz / cos_rho };
        let w_max = if polar {
            PI
        } else {
            (sin_rho / sn).min(1.0).asin()
        };
        for k in k_lo..=k_hi {
            let (s0, s1) = (self.band_start[k] as usize, self.band_start[k + 1] as usize);
            if s0 == s1 {
                continue;
            }
            // Longitude half-width of the cap over this band's z-range (its widest z in the range).
            let w = if polar {
                PI
            } else {
                let za = (-1.0 + k as f64 * self.dz).max(z_lo);
                let zb = (-1.0 + (k + 1) as f64 * self.dz).min(z_hi);
                if z_star >= za && z_star <= zb {
                    w_max
                } else {
                    let ze = if z_star < za { za } else { zb };
                    let se = (1.0 - ze * ze).max(0.0).sqrt();
                    let c = (cos_rho - ze * nz) / (se * sn);
                    if c >= 1.0 { 0.0 } else { c.max(-1.0).acos() }
                }
            } + PAD;
            if w >= PI {
                f(s0..s1);
                continue;
            }
            let lon = &self.lon[s0..s1];
            let (a, b) = (lon_n - w, lon_n + w);
            let find = |x: f64| s0 + lon.partition_point(|&l| l < x);
            if a < 0.0 {
                f(s0..find(b));
                f(find(a + TAU)..s1);
            } else if b >= TAU {
                f(s0..find(b - TAU));
                f(find(a)..s1);
            } else {
                f(find(a)..find(b));
            }
        }
    }
}
