//! The DEM world and its time step (SPEC 2.4, 2.6): a pair pass computes every contact once, in parallel;
//! a gather pass lets each particle sum its contact forces in a fixed order (by partner index), adds wall and
//! held external forces, applies local damping and integrates (leapfrog). Global sums use fixed-size chunks
//! combined in index order, so the result never depends on the number of threads.

use super::contacts::{Contacts, PairOut, PairState, RowSum};
use super::law::{ContactLaw, PairLaw};
use super::pair_force::{PairInputs, pair_force};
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

    /// One time step.
    pub fn step(&mut self) -> Result<(), DemError> {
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
        match self.law {
            ContactLaw::RadiusScaled(l) => self.pair_pass(&l),
            ContactLaw::Global(l) => self.pair_pass(&l),
        }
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
        let inp = PairInputs {
            pos: &p.pos,
            vel: &p.vel,
            omega: &p.omega,
            radius: &p.radius,
            mass: &p.mass,
            dt: self.dt,
        };
        let c = &mut self.contacts;
        let n = p.len();
        rows_pass(
            law,
            &inp,
            0..n,
            &c.row_start,
            &mut c.pairs,
            &mut c.out,
            &mut c.rows,
            self.monitor,
        );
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
        let p = &mut self.particles;
        let (radius, inv_m, inv_i, mass) = (&p.radius, &p.inv_mass, &p.inv_inertia, &p.mass);
        let (ext_f, ext_t) = (&p.ext_force, &p.ext_torque);
        p.pos
            .par_chunks_mut(CHUNK)
            .zip(p.vel.par_chunks_mut(CHUNK))
            .zip(p.omega.par_chunks_mut(CHUNK))
            .zip(self.sums.par_iter_mut())
            .enumerate()
            .for_each(|(c, (((xs, vs), ws), sums))| {
                *sums = ChunkSums::default();
                let base = c * CHUNK;
                for k in 0..xs.len() {
                    let g = base + k;
                    let r = radius[g];
                    let mut f = DVec3::ZERO;
                    let mut t = DVec3::ZERO;
                    // Partners below g by ascending index, then the row sum of the partners above g: a fixed
                    // order for every particle, whatever the thread count.
                    for &pi in contacts.incoming(g) {
                        let o = &contacts.out[pi as usize];
                        if o.half_overlap > 0.0 {
                            f += o.force;
                            t += o.torque_j;
                        }
                    }
                    let row = &contacts.rows[g];
                    f += row.force;
                    t += row.torque;
                    let x = xs[k];
                    let kw = wall_law.stiffness(r);
                    for a in 0..3 {
                        // SPEC 2.3: frictionless sphere–wall spring, normal force only.
                        let d_lo = r - (x[a] - lo[a]);
                        if d_lo > 0.0 {
                            let fw = kw * d_lo;
                            f[a] += fw;
                            sums.wall.force[2 * a] += fw;
                            sums.wall.contacts[2 * a] += 1;
                            sums.wall.stiffness[2 * a] += kw;
                        }
                        let d_hi = r - (hi[a] - x[a]);
                        if d_hi > 0.0 {
                            let fw = kw * d_hi;
                            f[a] -= fw;
                            sums.wall.force[2 * a + 1] += fw;
                            sums.wall.contacts[2 * a + 1] += 1;
                            sums.wall.stiffness[2 * a + 1] += kw;
                        }
                    }
                    f += ext_f[g];
                    t += ext_t[g];
                    let (v, w) = (vs[k], ws[k]);
                    // SPEC 2.4: local damping −α·|F_i|·sign(v_i) per component, v the half-step velocity.
                    let fd = f - alpha * f.abs() * sign(v);
                    let td = t - alpha * t.abs() * sign(w);
                    let v = v + dt * inv_m[g] * fd;
                    let w = w + dt * inv_i[g] * td;
                    let x = x + dt * v;
                    vs[k] = v;
                    ws[k] = w;
                    xs[k] = x;
                    if monitor {
                        sums.net += f.length();
                        sums.contact += row.contact_force;
                        sums.contacts += row.contacts as u64;
                        sums.ke += 0.5 * mass[g] * v.length_squared()
                            + 0.5 * w.length_squared() / inv_i[g];
                    }
                    if sums.runaway.is_none() {
                        // A NaN or infinity anywhere in x or ω makes the sum non-finite.
                        if !(x.x + x.y + x.z + w.x + w.y + w.z).is_finite() {
                            sums.runaway = Some((g, "has a non-finite state"));
                        } else if v.length_squared() > vmax2 {
                            sums.runaway = Some((g, "moves more than 0.1·R_min in one step"));
                        }
                    }
                    sums.max_disp2 = sums
                        .max_disp2
                        .max((x - contacts.ref_pos[g]).length_squared());
                }
            });
    }
}

/// Rows handled by one task of the pair pass.
const ROWS_PER_TASK: usize = 256;

/// The pair pass over rows `rows`: splits the pair arrays at row boundaries (recursively, in parallel), and
/// within a task handles each row in order, summing particle i's own contact forces as it goes.
#[allow(clippy::too_many_arguments)]
fn rows_pass<L: PairLaw>(
    law: &L,
    inp: &PairInputs,
    rows: std::ops::Range<usize>,
    row_start: &[u32],
    pairs: &mut [PairState],
    out: &mut [PairOut],
    sums: &mut [RowSum],
    monitor: bool,
) {
    if rows.len() <= ROWS_PER_TASK {
        let base = row_start[rows.start] as usize;
        for (k, i) in rows.enumerate() {
            let mut s = RowSum::default();
            let range = row_start[i] as usize - base..row_start[i + 1] as usize - base;
            for (st, o) in pairs[range.clone()].iter_mut().zip(&mut out[range]) {
                if let Some(t_i) = pair_force(law, inp, st, o) {
                    s.force -= o.force;
                    s.torque += t_i;
                    if monitor {
                        s.contact_force += o.force.length();
                        s.contacts += 1;
                    }
                }
            }
            sums[k] = s;
        }
        return;
    }
    let mid = rows.start + rows.len() / 2;
    let split = (row_start[mid] - row_start[rows.start]) as usize;
    let (pa, pb) = pairs.split_at_mut(split);
    let (oa, ob) = out.split_at_mut(split);
    let (sa, sb) = sums.split_at_mut(mid - rows.start);
    rayon::join(
        || rows_pass(law, inp, rows.start..mid, row_start, pa, oa, sa, monitor),
        || rows_pass(law, inp, mid..rows.end, row_start, pb, ob, sb, monitor),
    );
}

/// Componentwise sign with sign(0) = 0.
#[inline(always)]
fn sign(v: DVec3) -> DVec3 {
    let s = |x: f64| ((x > 0.0) as i32 - (x < 0.0) as i32) as f64;
    DVec3::new(s(v.x), s(v.y), s(v.z))
}
