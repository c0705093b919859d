use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A spherical cap on a particle: `axis` is the unit vector from the particle centre to the cap pole
/// (for a bridge A–B, the cap on A points towards B), `theta` its half-angle in radians (0 < θ < π).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cap {
    /// Unit vector from the particle centre to the cap pole.
    pub axis: DVec3,
    /// Half-angle θ (rad).
    pub theta: f64,
}
