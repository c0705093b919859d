//! The DEM world and its time step (SPEC 2.4, 2.6): a pair pass computes every contact once, in parallel;
//! a gather pass lets each particle sum its contact forces in a fixed order (by partner index), adds wall and
//! held external forces, applies local damping and integrates (leapfrog). Global sums use fixed-size chunks
//! combined in index order, so the result never depends on the number of threads.

use super::contacts::{Contacts, PairOut, RowSum};
use super::law::{ContactLaw, PairLaw};
use super::pair_pass::{PassInputs, pair_pass};
use super::particles::Particles;
use super::walls::{WallLoad, Walls};
use glam::DVec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Particles per gather task: fixed, so that every global sum has the same association order.
pub const CHUNK: usize = 256;

/// Refusal bound of the time-step factor c (SPEC 2.4).
pub const MAX_TIMESTEP_FACTOR: f64 = 0.5;

#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
pub enum DemError {
    #[error("step {step}: particle {particle} {what}")]
    Runaway {
        step: u64,
        particle: usize,
        what: String,
    },
}

/// Sphere–wall spring K = `kn_over_r`·2R + `kn` (SPEC 2.3: k_r·2R, the limit R_B → ∞ of R*).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallLaw {
    pub kn_over_r: f64,
    pub kn: f64,
}

impl WallLaw {
    #[inline(always)]
    pub fn stiffness(&self, r: f64) -> f64 {
        self.kn_over_r * 2.0 * r + self.kn
    }
}

/// Monitors of the last step (SPEC 2.4).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StepStats {
    /// Σ_p |F_p| of the net force before damping.
    pub sum_net_force: f64,
    /// Σ_c |f_c| over inter-particle contacts with δ > 0.
    pub sum_contact_force: f64,
    pub contacts: u64,
    pub wall_contacts: u64,
    /// Translational and rotational kinetic energy at the half step (J).
    pub kinetic_energy: f64,
    /// Largest squared displacement since the last neighbour build (m²).
    pub max_disp2: f64,
}

impl StepStats {
    /// Unbalanced force ratio UFR = mean_p |F_p| / mean_c |f_c| (SPEC 2.4); infinite without contacts.
    pub fn ufr(&self, n_particles: usize) -> f64 {
        if self.contacts == 0 || self.sum_contact_force == 0.0 {
            return f64::INFINITY;
        }
        (self.sum_net_force / n_particles as f64) / (self.sum_contact_force / self.contacts as f64)
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct ChunkSums {
    wall: WallLoad,
    net: f64,
    contact: f64,
    contacts: u64,
    ke: f64,
    max_disp2: f64,
    runaway: Option<(usize, &'static str)>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct World {
    pub particles: Particles,
    pub contacts: Contacts,
    pub walls: Walls,
    pub law: ContactLaw,
    pub wall_law: WallLaw,
    /// Time step (s).
    pub dt: f64,
    /// Local damping α (SPEC 2.4).
    pub damping: f64,
    pub step: u64,
    pub time: f64,
    /// Smallest radius (for the runaway test).
    pub r_min: f64,
    pub needs_rebuild: bool,
    pub rebuilds: u64,
    /// Monitors of the last monitored step (see `monitor`).
    pub stats: StepStats,
    /// Compute the monitors (UFR, kinetic energy, contact counts) in the next step; wall loads and the
    /// neighbour-rebuild test are computed every step.
    pub monitor: bool,
    #[serde(skip)]
    sums: Vec<ChunkSums>,
}

/// Critical-step scale sqrt(m(R_min)/K_n,max) (SPEC 2.4); dt = c times this.
pub fn timestep_scale(law: &ContactLaw, density: f64, r_min: f64, r_max: f64) -> f64 {
    let m_min = density * 4.0 / 3.0 * std::f64::consts::PI * r_min.powi(3);
    (m_min / law.kn_max(r_max)).sqrt()
}

impl World {
    /// A world with the given time step; the Verlet list is built at the first step.
    pub fn new(
        particles: Particles,
        walls: Walls,
        law: ContactLaw,
        wall_law: WallLaw,
        dt: f64,
        damping: f64,
        skin: f64,
    ) -> Self {
        let r_min = particles.r_min();
        Self {
            particles,
            contacts: Contacts::new(skin),
            walls,
            law,
            wall_law,
            dt,
            damping,
            step: 0,
            time: 0.0,
            r_min,
            needs_rebuild: true,
            rebuilds: 0,
            stats: StepStats::default(),
            monitor: true,
            sums: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.particles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }

    /// Elastic energy stored in the normal springs of contacts and walls at the current positions (J);
    /// tangential springs are not included.
    pub fn normal_spring_energy(&self) -> f64 {
        let p = &self.particles;
        let mut e = 0.0;
        for (i, j) in self
            .contacts
            .pairs
            .iter()
            .map(|s| (s.i as usize, s.j as usize))
        {
            let overlap = p.radius[i] + p.radius[j] - (p.pos[j] - p.pos[i]).length();
            if overlap > 0.0 {
                let kn = match self.law {
                    ContactLaw::RadiusScaled(l) => l.stiffness(p.radius[i], p.radius[j]).0,
                    ContactLaw::Global(l) => l.stiffness(p.radius[i], p.radius[j]).0,
                };
                e += 0.5 * kn * overlap * overlap;
            }
        }
        for (x, &r) in p.pos.iter().zip(&p.radius) {
            let kw = self.wall_law.stiffness(r);
            for a in 0..3 {
                for d in [r - (x[a] - self.walls.lo[a]), r - (self.walls.hi[a] - x[a])] {
                    if d > 0.0 {
                        e += 0.5 * kw * d * d;
                    }
                }
            }
        }
        e
    }

    /// Advance `n` steps.
    pub fn run(&mut self, n: u64) -> Result<(), DemError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Build the neighbour list if due, or its derived arrays after a restart.
    fn ensure_list(&mut self) {
        let n = self.particles.len();
        if self.needs_rebuild || self.contacts.row_start.len() != n + 1 {
            self.contacts
                .rebuild(&self.particles.pos, &self.particles.radius);
            self.needs_rebuild = false;
            self.rebuilds += 1;
        } else if !self.contacts.is_indexed(n) {
            // Restarted from a checkpoint: same pairs, derived arrays only.
            self.contacts.index(n);
        }
    }

    /// The pair pass of a step alone: contact forces and tangential histories at the current positions
    /// (the neighbour list is built first if due); nothing moves. For benchmarks and diagnostics: `step`
    /// runs it itself.
    pub fn contact_pass(&mut self) {
        self.ensure_list();
        match self.law {
            ContactLaw::RadiusScaled(l) => self.pair_pass(&l),
            ContactLaw::Global(l) => self.pair_pass(&l),
        }
    }

    /// One time step.
    pub fn step(&mut self) -> Result<(), DemError> {
        self.contact_pass();
        self.gather_and_integrate();
        let mut total = ChunkSums::default();
        for s in &self.sums {
            total.wall.add(&s.wall);
            total.net += s.net;
            total.contact += s.contact;
            total.contacts += s.contacts;
            total.ke += s.ke;
            total.max_disp2 = total.max_disp2.max(s.max_disp2);
            if total.runaway.is_none() {
                total.runaway = s.runaway;
            }
        }
        if let Some((particle, what)) = total.runaway {
            return Err(DemError::Runaway {
                step: self.step,
                particle,
                what: format!(
                    "{what} (position {:?}, velocity {:?}, dt {:e} s)",
                    self.particles.pos[particle], self.particles.vel[particle], self.dt
                ),
            });
        }
        if self.monitor {
            self.stats = StepStats {
                sum_net_force: total.net,
                sum_contact_force: total.contact,
                contacts: total.contacts,
                wall_contacts: total.wall.contacts.iter().map(|&c| c as u64).sum(),
                kinetic_energy: total.ke,
                max_disp2: total.max_disp2,
            };
        }
        self.walls.load = total.wall;
        self.walls.advance(self.dt);
        let half_skin = 0.5 * self.contacts.skin;
        self.needs_rebuild = total.max_disp2 > half_skin * half_skin;
        self.step += 1;
        self.time += self.dt;
        Ok(())
    }

    fn pair_pass<L: PairLaw>(&mut self, law: &L) {
        let p = &self.particles;
        let n = p.len();
        let inp = PassInputs {
            pos: &p.pos[..n],
            vel: &p.vel[..n],
            omega: &p.omega[..n],
            radius: &p.radius[..n],
            mass: &p.mass[..n],
            dt: self.dt,
        };
        pair_pass(law, &inp, self.contacts.pass_arrays(), self.monitor);
    }

    fn gather_and_integrate(&mut self) {
        let n = self.particles.len();
        self.sums.resize(n.div_ceil(CHUNK), ChunkSums::default());
        let dt = self.dt;
        let alpha = self.damping;
        let monitor = self.monitor;
        let wall_law = self.wall_law;
        let (lo, hi) = (self.walls.lo, self.walls.hi);
        let vmax2 = (0.1 * self.r_min / dt).powi(2);
        let contacts = &self.contacts;
        let (out, owner, incoming_start) = (
            &contacts.out[..],
            &contacts.owner[..contacts.out.len()],
            &contacts.incoming_start[..n + 1],
        );
        let p = &mut self.particles;
        let fixed = Fixed {
            radius: &p.radius[..n],
            inv_mass: &p.inv_mass[..n],
            inv_inertia: &p.inv_inertia[..n],
            mass: &p.mass[..n],
            ext_force: &p.ext_force[..n],
            ext_torque: &p.ext_torque[..n],
            ref_pos: &contacts.ref_pos[..n],
            rows: &contacts.rows[..n],
        };
        p.pos
            .par_chunks_mut(CHUNK)
            .zip(p.vel.par_chunks_mut(CHUNK))
            .zip(p.omega.par_chunks_mut(CHUNK))
            .zip(self.sums.par_iter_mut())
            .enumerate()
            .for_each(|(c, (((xs, vs), ws), sums))| {
                *sums = ChunkSums::default();
                let base = c * CHUNK;
                let m = xs.len();
                let (vs, ws) = (&mut vs[..m], &mut ws[..m]);
                let f = fixed.chunk(base..base + m);
                // Each particle sums its partners below it by ascending index (an open pair adds zero),
                // then the row sum of its partners above it: a fixed order for every particle, whatever the
                // thread count. The first sums run as one flat loop over the chunk's outputs (they are
                // stored by owner), which has no per-particle trip count to mispredict.
                let mut acc = [PairOut::default(); CHUNK];
                let slots = incoming_start[base] as usize..incoming_start[base + m] as usize;
                for (o, &j) in out[slots.clone()].iter().zip(&owner[slots]) {
                    let a = &mut acc[j as usize - base];
                    a.force += o.force;
                    a.torque_j += o.torque_j;
                }
                for k in 0..m {
                    let g = base + k;
                    let r = f.radius[k];
                    let row = &f.rows[k];
                    let mut force = acc[k].force + row.force;
                    let mut torque = acc[k].torque_j + row.torque;
                    let x = xs[k];
                    let kw = wall_law.stiffness(r);
                    for a in 0..3 {
                        // SPEC 2.3: frictionless sphere–wall spring, normal force only.
                        let d_lo = r - (x[a] - lo[a]);
                        if d_lo > 0.0 {
                            let fw = kw * d_lo;
                            force[a] += fw;
                            sums.wall.force[2 * a] += fw;
                            sums.wall.contacts[2 * a] += 1;
                            sums.wall.stiffness[2 * a] += kw;
                        }
                        let d_hi = r - (hi[a] - x[a]);
                        if d_hi > 0.0 {
                            let fw = kw * d_hi;
                            force[a] -= fw;
                            sums.wall.force[2 * a + 1] += fw;
                            sums.wall.contacts[2 * a + 1] += 1;
                            sums.wall.stiffness[2 * a + 1] += kw;
                        }
                    }
                    force += f.ext_force[k];
                    torque += f.ext_torque[k];
                    let (v, w) = (vs[k], ws[k]);
                    // SPEC 2.4: local damping −α·|F_i|·sign(v_i) per component, v the half-step velocity.
                    let fd = force - damping(alpha, force, v);
                    let td = torque - damping(alpha, torque, w);
                    let v = v + dt * f.inv_mass[k] * fd;
                    let w = w + dt * f.inv_inertia[k] * td;
                    let x = x + dt * v;
                    vs[k] = v;
                    ws[k] = w;
                    xs[k] = x;
                    if monitor {
                        sums.net += force.length();
                        sums.contact += row.contact_force;
                        sums.contacts += row.contacts as u64;
                        sums.ke += 0.5 * f.mass[k] * v.length_squared()
                            + 0.5 * w.length_squared() / f.inv_inertia[k];
                    }
                    if sums.runaway.is_none() {
                        // A NaN or infinity anywhere in x or ω makes the sum non-finite.
                        if !(x.x + x.y + x.z + w.x + w.y + w.z).is_finite() {
                            sums.runaway = Some((g, "has a non-finite state"));
                        } else if v.length_squared() > vmax2 {
                            sums.runaway = Some((g, "moves more than 0.1·R_min in one step"));
                        }
                    }
                    sums.max_disp2 = sums.max_disp2.max((x - f.ref_pos[k]).length_squared());
                }
            });
    }
}

/// The particle fields the gather reads, all of one length.
struct Fixed<'a> {
    radius: &'a [f64],
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
    mass: &'a [f64],
    ext_force: &'a [DVec3],
    ext_torque: &'a [DVec3],
    ref_pos: &'a [DVec3],
    rows: &'a [RowSum],
}

impl<'a> Fixed<'a> {
    /// The same fields for particles `r`, all of length `r.len()`.
    #[inline(always)]
    fn chunk(&self, r: std::ops::Range<usize>) -> Fixed<'a> {
        let m = r.len();
        Fixed {
            radius: &self.radius[r.clone()][..m],
            inv_mass: &self.inv_mass[r.clone()][..m],
            inv_inertia: &self.inv_inertia[r.clone()][..m],
            mass: &self.mass[r.clone()][..m],
            ext_force: &self.ext_force[r.clone()][..m],
            ext_torque: &self.ext_torque[r.clone()][..m],
            ref_pos: &self.ref_pos[r.clone()][..m],
            rows: &self.rows[r][..m],
        }
    }
}

/// α·|F_i|·sign(v_i) per component, sign(0) = 0: |F_i|·α with the sign of v_i, or +0 where v_i = 0.
#[inline(always)]
fn damping(alpha: f64, f: DVec3, v: DVec3) -> DVec3 {
    let m = (alpha * f.abs()).copysign(v);
    DVec3::select(v.cmpeq(DVec3::ZERO), DVec3::ZERO, m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::lanes::{NARROW_ONLY, wide_lanes};
    use crate::dem::law::RadiusScaled;
    use crate::dem::walls::WallControl;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::sync::atomic::Ordering;

    /// 512 spheres on a jittered lattice, pressed by a moving wall, with friction, normal damping and
    /// random spins: contacts open, close, stick and slide.
    fn world() -> World {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (side, s) = (8, 2e-5);
        let mut pos = Vec::new();
        let mut radius = Vec::new();
        for k in 0..side * side * side {
            let c = DVec3::new(
                (k % side) as f64,
                ((k / side) % side) as f64,
                (k / side / side) as f64,
            );
            let jitter = DVec3::new(rng.random(), rng.random(), rng.random()) * 0.06 - 0.03;
            pos.push((c + 0.5 + jitter) * s);
            radius.push(rng.random_range(0.47..0.55) * s);
        }
        let mut p = Particles::new(pos, radius, 2.71e9);
        for w in &mut p.omega {
            // Some twist angles beyond the series of the small-angle rotation.
            *w = DVec3::new(rng.random(), rng.random(), rng.random()) * 300.0 - 150.0;
        }
        let mut walls = Walls::new(DVec3::ZERO, DVec3::splat(side as f64 * s), 3e3, 1e-8);
        walls.control[2] = WallControl::Velocity { lo: 0.0, hi: 1e-3 };
        let law = ContactLaw::RadiusScaled(RadiusScaled {
            kn_over_r: 1.5e8,
            ks_over_kn: 2.0 / 3.0,
            friction: 0.5,
            normal_damping_ratio: 0.05,
        });
        let wall_law = WallLaw {
            kn_over_r: 1.5e8,
            kn: 0.0,
        };
        let dt = 0.2 * timestep_scale(&law, 2.71e9, 0.47 * s, 0.55 * s);
        World::new(p, walls, law, wall_law, dt, 0.3, 1e-6)
    }

    fn bits(w: &World) -> Vec<u64> {
        let p = &w.particles;
        let c = &w.contacts.pairs;
        p.pos
            .iter()
            .chain(&p.vel)
            .chain(&p.omega)
            .chain(c.iter().map(|s| &s.shear))
            .flat_map(|v| v.to_array().map(f64::to_bits))
            .collect()
    }

    #[test]
    fn four_and_two_lane_kernels_give_the_same_bits() {
        if !wide_lanes() {
            return;
        }
        let run = |narrow: bool| {
            NARROW_ONLY.store(narrow, Ordering::Relaxed);
            let mut w = world();
            w.run(400).unwrap();
            NARROW_ONLY.store(false, Ordering::Relaxed);
            w
        };
        let (wide, narrow) = (run(false), run(true));
        assert!(
            wide.stats.contacts > 300,
            "a dense sample: {:?}",
            wide.stats
        );
        assert!(wide.rebuilds > 1, "rebuilds: {}", wide.rebuilds);
        assert_eq!(bits(&wide), bits(&narrow));
    }
}
