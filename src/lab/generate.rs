//! Sample generation (model.md §5.1): diameters from a particle-size distribution given by mass, placed at random
//! without overlap in a cube at low density. Random numbers come from ChaCha8 (pinned `rand_chacha`),
//! turned into floats here so that a seed gives the same sample across releases of `rand`.

use crate::geometry::Aabb;
use glam::DVec3;
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Why the random cloud cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// A sphere found no free place.
    #[error(
        "could not place sphere {index} (radius {radius:e} m) without overlap after {tries} tries: raise sample.initial_porosity"
    )]
    Crowded {
        /// Index of the sphere.
        index: usize,
        /// Its radius (m).
        radius: f64,
        /// Places tried.
        tries: usize,
    },
}

/// Uniform in [0, 1) from the top 53 bits of the generator's next word.
pub fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Diameter at number-quantile `u` of a PSD table (diameter, percent passing by mass), linear in mass between
/// rows: the mass density is uniform on each segment, so the number density is ∝ D⁻³ there.
pub fn number_quantile(psd: &[(f64, f64)], u: f64) -> f64 {
    // Number weight of a segment: (ΔP/ΔD)·∫D⁻³dD = (ΔP/ΔD)·½(D_a⁻² − D_b⁻²).
    let weights: Vec<f64> = psd
        .windows(2)
        .map(|w| {
            let ((da, pa), (db, pb)) = (w[0], w[1]);
            (pb - pa) / (db - da) * 0.5 * (da.powi(-2) - db.powi(-2))
        })
        .collect();
    let total: f64 = weights.iter().sum();
    let mut target = u * total;
    for (k, w) in weights.iter().enumerate() {
        if target <= *w || k == weights.len() - 1 {
            let (da, db) = (psd[k].0, psd[k + 1].0);
            if *w <= 0.0 {
                return da;
            }
            let t = (target / w).clamp(0.0, 1.0);
            // Inverse of the within-segment CDF (D_a⁻² − D⁻²)/(D_a⁻² − D_b⁻²).
            let inv2 = da.powi(-2) - t * (da.powi(-2) - db.powi(-2));
            return inv2.powf(-0.5);
        }
        target -= w;
    }
    psd[psd.len() - 1].0
}

/// `n` diameters: one per stratum of the number CDF, jittered, so that even a small sample follows the PSD.
pub fn sample_diameters(psd: &[(f64, f64)], n: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    (0..n)
        .map(|k| number_quantile(psd, (k as f64 + uniform(rng)) / n as f64))
        .collect()
}

/// A loose random cloud: returns centres, radii and the cube that holds them.
pub fn random_cloud(
    psd: &[(f64, f64)],
    n: usize,
    seed: u64,
    porosity: f64,
) -> Result<(Vec<DVec3>, Vec<f64>, Aabb), GenerateError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut radii: Vec<f64> = sample_diameters(psd, n, &mut rng)
        .iter()
        .map(|d| 0.5 * d)
        .collect();
    // Largest first: small spheres fit in the gaps that remain.
    radii.sort_by(|a, b| b.total_cmp(a));
    let solid: f64 = radii.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum();
    let side = (solid / (1.0 - porosity)).cbrt();
    let r_max = radii[0];
    let cell = 2.0 * r_max;
    let dims = ((side / cell).floor() as usize).max(1);
    let cell = side / dims as f64;
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); dims * dims * dims];
    let bin_of = |p: DVec3| {
        let c = |v: f64| ((v / cell) as usize).min(dims - 1);
        (c(p.z) * dims + c(p.y)) * dims + c(p.x)
    };
    let mut centres: Vec<DVec3> = Vec::with_capacity(n);
    const TRIES: usize = 100_000;
    for (index, &r) in radii.iter().enumerate() {
        let mut placed = false;
        for _ in 0..TRIES {
            let p = DVec3::new(uniform(&mut rng), uniform(&mut rng), uniform(&mut rng))
                * (side - 2.0 * r)
                + DVec3::splat(r);
            let c = |v: f64| ((v / cell) as isize).clamp(0, dims as isize - 1);
            let (cx, cy, cz) = (c(p.x), c(p.y), c(p.z));
            let mut free = true;
            'search: for z in (cz - 1).max(0)..=(cz + 1).min(dims as isize - 1) {
                for y in (cy - 1).max(0)..=(cy + 1).min(dims as isize - 1) {
                    for x in (cx - 1).max(0)..=(cx + 1).min(dims as isize - 1) {
                        for &j in &bins[((z as usize * dims) + y as usize) * dims + x as usize] {
                            let j = j as usize;
                            let cut = r + radii[j];
                            if (centres[j] - p).length_squared() < cut * cut {
                                free = false;
                                break 'search;
                            }
                        }
                    }
                }
            }
            if free {
                bins[bin_of(p)].push(index as u32);
                centres.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(GenerateError::Crowded {
                index,
                radius: r,
                tries: TRIES,
            });
        }
    }
    Ok((centres, radii, Aabb::new(DVec3::ZERO, DVec3::splat(side))))
}

/// Order of the particles along a Morton (Z-order) curve of cells of size `cell`: neighbours in space become
/// neighbours in memory, which keeps the contact loops in cache.
pub fn spatial_order(centres: &[DVec3], cell: f64) -> Vec<usize> {
    let lo = centres
        .iter()
        .fold(DVec3::splat(f64::INFINITY), |a, &b| a.min(b));
    let key = |p: DVec3| {
        let q = ((p - lo) / cell).max(DVec3::ZERO);
        let spread = |v: u64| {
            let mut x = v & 0x1f_ffff;
            x = (x | (x << 32)) & 0x1f00000000ffff;
            x = (x | (x << 16)) & 0x1f0000ff0000ff;
            x = (x | (x << 8)) & 0x100f00f00f00f00f;
            x = (x | (x << 4)) & 0x10c30c30c30c30c3;
            (x | (x << 2)) & 0x1249249249249249
        };
        spread(q.x as u64) | (spread(q.y as u64) << 1) | (spread(q.z as u64) << 2)
    };
    let mut order: Vec<usize> = (0..centres.len()).collect();
    order.sort_by_key(|&i| (key(centres[i]), i));
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_follow_the_mass_distribution() {
        // Linear in mass from 10 to 30 µm: the mass passing at 20 µm must be 50 %.
        let psd = [(10e-6, 0.0), (30e-6, 100.0)];
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let d = sample_diameters(&psd, 20_000, &mut rng);
        assert!(d.iter().all(|&x| (10e-6..=30e-6).contains(&x)));
        let mass =
            |f: &dyn Fn(f64) -> bool| d.iter().filter(|&&x| f(x)).map(|x| x.powi(3)).sum::<f64>();
        let frac = mass(&|x| x <= 20e-6) / mass(&|_| true);
        assert!((frac - 0.5).abs() < 0.005, "mass passing at 20 µm: {frac}");
    }

    #[test]
    fn cloud_is_deterministic_and_free_of_overlaps() {
        let psd = [(11.7e-6, 0.0), (34.5e-6, 100.0)];
        let (c1, r1, b) = random_cloud(&psd, 300, 5, 0.9).unwrap();
        let (c2, r2, _) = random_cloud(&psd, 300, 5, 0.9).unwrap();
        assert_eq!(c1, c2);
        assert_eq!(r1, r2);
        for i in 0..c1.len() {
            assert!(
                b.contains(c1[i] - DVec3::splat(r1[i])) && b.contains(c1[i] + DVec3::splat(r1[i]))
            );
            for j in i + 1..c1.len() {
                assert!((c1[i] - c1[j]).length() >= r1[i] + r1[j]);
            }
        }
        let porosity =
            1.0 - r1.iter().map(|r| 4.0 / 3.0 * PI * r * r * r).sum::<f64>() / b.volume();
        assert!((porosity - 0.9).abs() < 1e-12);
    }
}
