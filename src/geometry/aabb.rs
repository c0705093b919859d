use glam::DVec3;
use serde::{Deserialize, Serialize};

/// An axis-aligned box `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Lower corner (m).
    pub lo: DVec3,
    /// Upper corner (m).
    pub hi: DVec3,
}

impl Aabb {
    /// The box with corners `lo` and `hi`.
    pub fn new(lo: DVec3, hi: DVec3) -> Self {
        Self { lo, hi }
    }

    /// Edge lengths hi − lo (m).
    pub fn size(&self) -> DVec3 {
        self.hi - self.lo
    }

    /// Volume (m³).
    pub fn volume(&self) -> f64 {
        let s = self.size();
        s.x * s.y * s.z
    }

    /// Centre point (m).
    pub fn centre(&self) -> DVec3 {
        0.5 * (self.lo + self.hi)
    }

    /// The box shrunk by `margin` on every face (may be empty: check `is_valid`).
    pub fn shrunk(&self, margin: f64) -> Self {
        Self {
            lo: self.lo + DVec3::splat(margin),
            hi: self.hi - DVec3::splat(margin),
        }
    }

    /// Whether hi > lo on every axis (a box of positive volume).
    pub fn is_valid(&self) -> bool {
        self.hi.x > self.lo.x && self.hi.y > self.lo.y && self.hi.z > self.lo.z
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.lo).all() && p.cmple(self.hi).all()
    }

    /// Smallest box holding every sphere.
    pub fn of_spheres(centres: &[DVec3], radii: &[f64]) -> Self {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for (c, &r) in centres.iter().zip(radii) {
            lo = lo.min(*c - DVec3::splat(r));
            hi = hi.max(*c + DVec3::splat(r));
        }
        Self { lo, hi }
    }
}
