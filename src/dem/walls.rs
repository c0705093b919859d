//! Six rigid, frictionless, axis-aligned walls and their control (model.md §2.3). Wall `2·a` is the lower wall
//! of axis a, wall `2·a + 1` the upper one. Stresses are positive in compression.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// How a wall pair moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallControl {
    /// Both walls held in place.
    Fixed,
    /// Servo to a target pair-mean stress.
    Stress {
        /// The target (Pa).
        target: f64,
    },
    /// Constant engineering strain rate of the pair's separation; both walls move, symmetrically.
    Strain {
        /// The rate (1/s, positive in compression).
        rate: f64,
        /// The separation the strain is measured from (m).
        length0: f64,
    },
    /// Each wall at its own constant inward velocity.
    Velocity {
        /// Inward velocity of the lower wall (m/s).
        lo: f64,
        /// Inward velocity of the upper wall (m/s).
        hi: f64,
    },
}

/// Forces measured on the walls during one step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct WallLoad {
    /// Normal force on each wall (N), compression positive.
    pub force: [f64; 6],
    /// Number of particle contacts on each wall.
    pub contacts: [u32; 6],
    /// Sum of the contact stiffnesses on each wall (N/m).
    pub stiffness: [f64; 6],
}

impl WallLoad {
    /// Add the loads of `other` (another part of the same step).
    pub fn add(&mut self, other: &WallLoad) {
        for w in 0..6 {
            self.force[w] += other.force[w];
            self.contacts[w] += other.contacts[w];
            self.stiffness[w] += other.stiffness[w];
        }
    }
}

/// The six walls: where they are, how each pair moves and what they carried in the last step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Walls {
    /// Lower wall positions.
    pub lo: DVec3,
    /// Upper wall positions.
    pub hi: DVec3,
    /// How the pair of each axis moves.
    pub control: [WallControl; 3],
    /// Servo β (model.md §2.3).
    pub servo_gain: f64,
    /// Largest wall displacement per step (m).
    pub max_step: f64,
    /// Stiffness assumed for a pair without contacts (N/m).
    pub default_stiffness: f64,
    /// Inward velocity of the lower and upper wall of each pair in the last step (m/s).
    pub velocity: [[f64; 2]; 3],
    /// Loads of the last step.
    pub load: WallLoad,
}

impl Walls {
    /// Fixed walls at `lo` and `hi`, with the servo's stiffness without contacts and largest step (m).
    pub fn new(lo: DVec3, hi: DVec3, default_stiffness: f64, max_step: f64) -> Self {
        Self {
            lo,
            hi,
            control: [WallControl::Fixed; 3],
            servo_gain: 0.5,
            max_step,
            default_stiffness,
            velocity: [[0.0; 2]; 3],
            load: WallLoad::default(),
        }
    }

    /// Edge lengths of the box.
    pub fn size(&self) -> DVec3 {
        self.hi - self.lo
    }

    /// Volume of the box.
    pub fn volume(&self) -> f64 {
        let s = self.size();
        s.x * s.y * s.z
    }

    /// Centre of the box along x (the pairs move symmetrically, so it stays where it started).
    pub fn centre_x(&self) -> f64 {
        0.5 * (self.lo.x + self.hi.x)
    }

    /// Current area of the walls normal to `axis`.
    pub fn area(&self, axis: usize) -> f64 {
        let s = self.size();
        match axis {
            0 => s.y * s.z,
            1 => s.x * s.z,
            _ => s.x * s.y,
        }
    }

    /// Normal stress of wall `w` in the last step.
    pub fn stress(&self, w: usize) -> f64 {
        self.load.force[w] / self.area(w / 2)
    }

    /// Normal stress of every wall in the last step.
    pub fn stresses(&self) -> [f64; 6] {
        std::array::from_fn(|w| self.stress(w))
    }

    /// Pair-mean stress of `axis`.
    pub fn pair_stress(&self, axis: usize) -> f64 {
        0.5 * (self.stress(2 * axis) + self.stress(2 * axis + 1))
    }

    /// (σ₊ − σ₋)/σ̄ of a pair (model.md §2.3): how unevenly the two walls carry the load.
    pub fn pair_imbalance(&self, axis: usize) -> f64 {
        let mean = self.pair_stress(axis);
        if mean == 0.0 {
            0.0
        } else {
            (self.stress(2 * axis + 1) - self.stress(2 * axis)) / mean
        }
    }

    /// Move every wall for one step from the loads just measured (model.md §2.3).
    pub fn advance(&mut self, dt: f64) {
        for axis in 0..3 {
            let v = match self.control[axis] {
                WallControl::Fixed => [0.0; 2],
                WallControl::Strain { rate, length0 } => [0.5 * rate * length0; 2],
                WallControl::Velocity { lo, hi } => [lo, hi],
                WallControl::Stress { target } => {
                    let (a, b) = (2 * axis, 2 * axis + 1);
                    let n_w = self.load.contacts[a] + self.load.contacts[b];
                    let k_w = if n_w > 0 {
                        (self.load.stiffness[a] + self.load.stiffness[b]) / n_w as f64
                    } else {
                        self.default_stiffness
                    };
                    // model.md §2.3: v = g·(σ_target − σ̄_pair), g = β·A/(k_w·N_w·dt), N_w ≥ 1.
                    let g = self.servo_gain * self.area(axis) / (k_w * n_w.max(1) as f64 * dt);
                    let v = g * (target - self.pair_stress(axis));
                    let vmax = self.max_step / dt;
                    [v.clamp(-vmax, vmax); 2]
                }
            };
            self.velocity[axis] = v;
            self.lo[axis] += v[0] * dt;
            self.hi[axis] -= v[1] * dt;
        }
    }
}
