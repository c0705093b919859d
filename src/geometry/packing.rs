use super::Aabb;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A set of spheres (centres and radii, metres), optionally with the box that bounds the sample.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Packing {
    /// Sphere centres (m).
    pub centres: Vec<DVec3>,
    /// Sphere radii (m).
    pub radii: Vec<f64>,
    /// The walls of the sample when known (written as a `# box` comment in the CSV).
    pub bounds: Option<Aabb>,
}

impl Packing {
    /// Spheres without a box; panics when the lengths differ.
    pub fn new(centres: Vec<DVec3>, radii: Vec<f64>) -> Self {
        assert_eq!(centres.len(), radii.len());
        Self {
            centres,
            radii,
            bounds: None,
        }
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.radii.len()
    }

    /// Whether there is no sphere.
    pub fn is_empty(&self) -> bool {
        self.radii.is_empty()
    }

    /// Total solid volume Σ 4/3·π·R³ (spheres assumed not to overlap).
    pub fn solid_volume(&self) -> f64 {
        self.radii
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum()
    }

    /// `bounds` if set, else the bounding box of the spheres.
    pub fn bounds_or_extent(&self) -> Aabb {
        self.bounds
            .unwrap_or_else(|| Aabb::of_spheres(&self.centres, &self.radii))
    }
}
