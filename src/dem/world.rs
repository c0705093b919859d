//! The DEM world and its time step (model.md §2.4, 2.6): a pair pass computes every contact once; a gather pass
//! lets each particle sum its contact forces in a fixed order (by partner index), adds wall and held
//! external forces, applies local damping and integrates (leapfrog). Both run in parallel over blocks of
//! particles (see `blocks`). Global sums use fixed-size chunks combined in index order, so the result never
//! depends on the number of threads.

use super::blocks::{BlockSchedule, StepData, run_step};
use super::contacts::Contacts;
use super::gather::{ChunkSums, ReadOnlyParticles, StepParams};
use super::laws::{ContactLaw, Law, PairLaw, WallLaw, WithLaw};
use super::particles::Particles;
use super::walls::Walls;
use serde::{Deserialize, Serialize};

/// Particles per gather task: fixed, so that every global sum has the same association order.
pub const PARTICLE_CHUNK: usize = 256;

/// Refusal bound of the time-step factor c (model.md §2.4).
pub const MAX_TIMESTEP_FACTOR: f64 = 0.5;

/// What stops a DEM run.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
pub enum DemError {
    /// A particle's state became non-finite or moved too far in one step (model.md §2.4).
    #[error("step {step}: particle {particle} {what}")]
    Runaway {
        /// The step at which it was detected.
        step: u64,
        /// The particle's index.
        particle: usize,
        /// What went wrong (e.g. "has a non-finite position").
        what: String,
    },
}

/// Monitors of the last step (model.md §2.4).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StepStats {
    /// Σ_p |F_p| of the net force before damping.
    pub sum_net_force: f64,
    /// Σ_c |f_c| over inter-particle contacts with δ > 0.
    pub sum_contact_force: f64,
    /// The number of inter-particle contacts with δ > 0.
    pub contacts: u64,
    /// The number of particle–wall contacts.
    pub wall_contacts: u64,
    /// Translational and rotational kinetic energy at the half step (J).
    pub kinetic_energy: f64,
    /// Largest squared displacement since the last neighbour build (m²).
    pub max_disp2: f64,
}

impl StepStats {
    /// Unbalanced force ratio UFR = mean_p |F_p| / mean_c |f_c| (model.md §2.4); infinite without contacts.
    pub fn ufr(&self, n_particles: usize) -> f64 {
        if self.contacts == 0 || self.sum_contact_force == 0.0 {
            return f64::INFINITY;
        }
        (self.sum_net_force / n_particles as f64) / (self.sum_contact_force / self.contacts as f64)
    }
}

/// The DEM state: particles, contacts, walls, the laws and the clock (model.md §2), advanced by `step`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct World {
    /// The particles' state and properties.
    pub particles: Particles,
    /// The Verlet pairs with their tangential histories.
    pub contacts: Contacts,
    /// The six walls and their controls.
    pub walls: Walls,
    /// The contact law between particles.
    pub law: ContactLaw,
    /// The spring between a particle and a wall (the law's counterpart, see `Law::wall`).
    pub wall_law: WallLaw,
    /// Time step (s).
    pub dt: f64,
    /// Local damping α (model.md §2.4).
    pub damping: f64,
    /// Steps taken since the world was made.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Smallest radius (for the runaway test).
    pub r_min: f64,
    /// Rebuild the Verlet list before the next step (a particle moved more than half the skin).
    pub needs_rebuild: bool,
    /// Verlet rebuilds so far.
    pub rebuilds: u64,
    /// Monitors of the last monitored step (see `monitor`).
    pub stats: StepStats,
    /// Compute the monitors (UFR, kinetic energy, contact counts) in the next step; wall loads and the
    /// neighbour-rebuild test are computed every step.
    pub monitor: bool,
    #[serde(skip)]
    sums: Vec<ChunkSums>,
    #[serde(skip)]
    schedule: BlockSchedule,
}

/// Critical-step scale sqrt(m(R_min)/K_n,max) (model.md §2.4); dt = c times this.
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
            schedule: BlockSchedule::default(),
        }
    }

    /// The number of particles.
    pub fn len(&self) -> usize {
        self.particles.len()
    }

    /// True without particles.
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
                e += self.law.normal_energy(p.radius[i], p.radius[j], overlap);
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
        self.pass(false);
    }

    /// One time step.
    pub fn step(&mut self) -> Result<(), DemError> {
        self.pass(true);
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

    /// The pair pass, and the gather if `gather`, of one step (the neighbour list is built first if due).
    fn pass(&mut self, gather: bool) {
        self.ensure_list();
        let law = self.law;
        law.with(Pass {
            world: self,
            gather,
        });
    }

    fn pass_with<L: PairLaw>(&mut self, law: &L, gather: bool) {
        let n = self.particles.len();
        self.sums
            .resize(n.div_ceil(PARTICLE_CHUNK), ChunkSums::default());
        let params = StepParams {
            dt: self.dt,
            alpha: self.damping,
            monitor: self.monitor,
            wall_law: self.wall_law,
            lo: self.walls.lo,
            hi: self.walls.hi,
            vmax2: (0.1 * self.r_min / self.dt).powi(2),
        };
        let c = self.contacts.step_arrays();
        let p = &mut self.particles;
        let d = StepData {
            pos: &mut p.pos[..],
            vel: &mut p.vel[..],
            omega: &mut p.omega[..],
            fixed: ReadOnlyParticles {
                radius: &p.radius[..n],
                inv_mass: &p.inv_mass[..n],
                inv_inertia: &p.inv_inertia[..n],
                mass: &p.mass[..n],
                ext_force: &p.ext_force[..n],
                ext_torque: &p.ext_torque[..n],
                ref_pos: &c.ref_pos[..n],
            },
            contacts: c,
            sums: &mut self.sums[..],
            params,
        };
        run_step(&mut self.schedule, law, d, gather);
    }
}

/// The pass of a step with the law's own type, so that the kernel is monomorphised for it.
struct Pass<'w> {
    world: &'w mut World,
    gather: bool,
}

impl WithLaw for Pass<'_> {
    type Output = ();
    fn call<L: Law>(self, law: &L) {
        self.world.pass_with(law, self.gather);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::lanes::{NARROW_ONLY, wide_lanes};
    use crate::dem::laws::RadiusScaled;
    use crate::dem::walls::WallControl;
    use glam::DVec3;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::sync::atomic::Ordering;

    /// 512 spheres on a jittered lattice, pressed by a moving wall, with friction, normal damping and
    /// random spins: contacts open, close, stick and slide.
    fn world() -> World {
        world_of(8)
    }

    /// `side`³ spheres.
    fn world_of(side: usize) -> World {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let s = 2e-5;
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

    #[test]
    fn every_thread_count_gives_the_same_bits() {
        // 1,728 spheres: 7 chunks, so up to 7 blocks, cut at different places for each thread count.
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut w = world_of(12);
                w.run(300).unwrap();
                w
            })
        };
        let one = run(1);
        assert!(one.rebuilds > 1, "rebuilds: {}", one.rebuilds);
        for threads in [2, 3, 7, 9] {
            let w = run(threads);
            assert_eq!(bits(&one), bits(&w), "{threads} threads");
            assert_eq!(one.stats, w.stats, "{threads} threads");
            assert_eq!(one.walls.lo, w.walls.lo);
            assert_eq!(one.walls.hi, w.walls.hi);
        }
    }
}
