//! A read-only picture of the simulation state at one step: what analysis and output consume. The DEM
//! fills it; nothing here refers back to the engine.

use crate::capillary::{CapillaryResult, Pendular};
use crate::geometry::Aabb;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Index of a wall: 2·axis + (0 for the lower wall, 1 for the upper wall): x−, x+, y−, y+, z−, z+.
pub type WallId = u8;

/// An inter-particle contact (overlap δ > 0), seen from particle `i` (i < j).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactRecord {
    /// Index of the first particle (the smaller index).
    pub i: u32,
    /// Index of the second particle.
    pub j: u32,
    /// Branch vector x_j − x_i (m).
    pub branch: DVec3,
    /// Overlap R_i + R_j − d (m), > 0.
    pub overlap: f64,
    /// Total force that i exerts on j (N): along the branch for compression.
    pub force: DVec3,
    /// Normal force magnitude (N), ≥ 0 (repulsive).
    pub f_n: f64,
    /// Tangential force on j (N), perpendicular to the branch.
    pub f_t: DVec3,
}

impl ContactRecord {
    /// Unit contact normal from i to j.
    pub fn normal(&self) -> DVec3 {
        self.branch.normalize()
    }
}

/// A particle–wall contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallContactRecord {
    /// Index of the particle.
    pub particle: u32,
    /// The wall touched.
    pub wall: WallId,
    /// Contact point on the wall plane (m).
    pub point: DVec3,
    /// Force that the particle exerts on the wall (N): towards the wall.
    pub force: DVec3,
    /// Overlap of the particle with the wall plane (m), > 0.
    pub overlap: f64,
}

/// The state at one step. Stresses are positive in compression.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// Time step number.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Current inner faces of the six walls.
    pub bounds: Aabb,
    /// Loading axis (0 = x, 1 = y, 2 = z) from which angular distributions measure θ.
    pub loading_axis: usize,
    /// Particle centres (m).
    pub positions: Vec<DVec3>,
    /// Particle radii (m).
    pub radii: Vec<f64>,
    /// Particle velocities (m/s).
    pub velocities: Vec<DVec3>,
    /// Particle angular velocities (rad/s).
    pub angular_velocities: Vec<DVec3>,
    /// Displacement since the reference state of the current test (m).
    pub displacements: Vec<DVec3>,
    /// Capillary force held by the DEM on each particle (N); zeros when dry.
    pub capillary_forces: Vec<DVec3>,
    /// Inter-particle contacts.
    pub contacts: Vec<ContactRecord>,
    /// Particle–wall contacts.
    pub wall_contacts: Vec<WallContactRecord>,
    /// Normal stress on each wall (force / current area, Pa), indexed by [`WallId`].
    pub wall_stress: [f64; 6],
    /// Matric suction (Pa); 0 when saturated or dry.
    pub suction: f64,
    /// Interfaces and bridges of the last capillary update, when capillary forces act.
    pub capillary: Option<CapillaryResult>,
    /// The `capillary.pendular` option the bridges were computed with (bridges.csv's `pendular` column).
    #[serde(default)]
    pub pendular: Pendular,
}

impl Default for Aabb {
    fn default() -> Self {
        Aabb::new(DVec3::ZERO, DVec3::ZERO)
    }
}
