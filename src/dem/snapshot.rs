//! The read-only picture of the world for analysis and output. Contact and wall forces are evaluated at the
//! current positions (the elastic state: normal springs and the stored tangential springs, no viscous
//! part), so that forces and branch vectors belong to the same configuration.

use super::world::World;
use crate::snapshot::{ContactRecord, Snapshot, WallContactRecord};
use glam::DVec3;

impl World {
    /// Inter-particle contacts (δ > 0) at the current positions, by pair order.
    pub fn contact_records(&self) -> Vec<ContactRecord> {
        let p = &self.particles;
        let mut out = Vec::new();
        for st in &self.contacts.pairs {
            let (i, j) = (st.i as usize, st.j as usize);
            let branch = p.pos[j] - p.pos[i];
            let d = branch.length();
            let overlap = p.radius[i] + p.radius[j] - d;
            if overlap <= 0.0 {
                continue;
            }
            let n = branch / d;
            let f_n = self
                .law
                .elastic_normal_force(p.radius[i], p.radius[j], overlap);
            // The stored spring, carried into the current tangent plane.
            let f_t = if st.shear == DVec3::ZERO {
                DVec3::ZERO
            } else {
                let t = st.shear - st.shear.dot(n) * n;
                if t.length_squared() > 0.0 {
                    t * (st.shear.length() / t.length())
                } else {
                    DVec3::ZERO
                }
            };
            out.push(ContactRecord {
                i: st.i,
                j: st.j,
                branch,
                overlap,
                force: f_n * n + f_t,
                f_n,
                f_t,
            });
        }
        out
    }

    /// Particle–wall contacts at the current positions.
    pub fn wall_contact_records(&self) -> Vec<WallContactRecord> {
        let p = &self.particles;
        let (lo, hi) = (self.walls.lo, self.walls.hi);
        let mut out = Vec::new();
        for (k, (x, &r)) in p.pos.iter().zip(&p.radius).enumerate() {
            let kw = self.wall_law.stiffness(r);
            for a in 0..3 {
                for (upper, plane) in [(false, lo[a]), (true, hi[a])] {
                    let gap = if upper { plane - x[a] } else { x[a] - plane };
                    let overlap = r - gap;
                    if overlap > 0.0 {
                        let mut point = *x;
                        point[a] = plane;
                        let mut force = DVec3::ZERO;
                        force[a] = if upper { kw * overlap } else { -kw * overlap };
                        out.push(WallContactRecord {
                            particle: k as u32,
                            wall: (2 * a + upper as usize) as u8,
                            point,
                            force,
                            overlap,
                        });
                    }
                }
            }
        }
        out
    }

    /// The state now. `displacement_ref` gives the reference positions of the displacements (or zeros).
    pub fn snapshot(
        &self,
        displacement_ref: Option<&[DVec3]>,
        loading_axis: usize,
        suction: f64,
    ) -> Snapshot {
        let p = &self.particles;
        let wall_contacts = self.wall_contact_records();
        let mut wall_force = [0.0; 6];
        for c in &wall_contacts {
            wall_force[c.wall as usize] += c.force.abs().max_element();
        }
        let size = self.walls.size();
        let area = [size.y * size.z, size.x * size.z, size.x * size.y];
        Snapshot {
            step: self.step,
            time: self.time,
            bounds: crate::geometry::Aabb::new(self.walls.lo, self.walls.hi),
            loading_axis,
            positions: p.pos.clone(),
            radii: p.radius.clone(),
            velocities: p.vel.clone(),
            angular_velocities: p.omega.clone(),
            displacements: match displacement_ref {
                Some(r) => p.pos.iter().zip(r).map(|(a, b)| *a - *b).collect(),
                None => vec![DVec3::ZERO; p.len()],
            },
            capillary_forces: p.ext_force.clone(),
            contacts: self.contact_records(),
            wall_contacts,
            wall_stress: std::array::from_fn(|w| wall_force[w] / area[w / 2]),
            suction,
            capillary: None,
            pendular: Default::default(),
        }
    }
}
