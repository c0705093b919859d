//! The gather of a step (model.md §2.3, 2.4, 2.6), one chunk of `PARTICLE_CHUNK` particles at a time: each particle sums
//! its contact forces in a fixed order (by partner index), adds wall and held external forces, applies
//! local damping and is integrated (leapfrog); the chunk's monitors are summed locally.

use super::contacts::{PairOut, RowSum};
use super::laws::WallLaw;
use super::walls::WallLoad;
use super::world::PARTICLE_CHUNK;
use glam::DVec3;

/// One chunk's share of the step's global sums, combined in chunk order by the step.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ChunkSums {
    pub wall: WallLoad,
    pub net: f64,
    pub contact: f64,
    pub contacts: u64,
    pub ke: f64,
    pub max_disp2: f64,
    pub runaway: Option<(usize, &'static str)>,
}

/// The constants of a step: the pair pass reads `dt` and `monitor`, the gather all of them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepParams {
    pub dt: f64,
    /// Local damping α.
    pub alpha: f64,
    pub monitor: bool,
    pub wall_law: WallLaw,
    pub lo: DVec3,
    pub hi: DVec3,
    /// Squared speed above which a particle is a runaway (0.1·R_min per step).
    pub vmax2: f64,
}

/// The particle fields the gather reads but does not write, all of one length.
pub(crate) struct ReadOnlyParticles<'a> {
    pub radius: &'a [f64],
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub mass: &'a [f64],
    pub ext_force: &'a [DVec3],
    pub ext_torque: &'a [DVec3],
    pub ref_pos: &'a [DVec3],
}

impl<'a> ReadOnlyParticles<'a> {
    /// The same fields for particles `r`, all of length `r.len()`.
    #[inline(always)]
    pub fn chunk(&self, r: std::ops::Range<usize>) -> ReadOnlyParticles<'a> {
        let m = r.len();
        ReadOnlyParticles {
            radius: &self.radius[r.clone()][..m],
            inv_mass: &self.inv_mass[r.clone()][..m],
            inv_inertia: &self.inv_inertia[r.clone()][..m],
            mass: &self.mass[r.clone()][..m],
            ext_force: &self.ext_force[r.clone()][..m],
            ext_torque: &self.ext_torque[r.clone()][..m],
            ref_pos: &self.ref_pos[r][..m],
        }
    }
}

/// The sums of a chunk's incoming pair outputs, one per particle of the chunk: all zero between chunks
/// (`gather_chunk` clears each entry it reads), so that one block clears it once per step, not per chunk.
pub(crate) type Incoming = [PairOut; PARTICLE_CHUNK];

/// Gather and integrate the chunk of particles `base .. base + xs.len()` (at most PARTICLE_CHUNK): `xs`, `vs`, `ws`
/// its positions and velocities, `f` its fixed fields (`ReadOnlyParticles::chunk`), `rows` its row sums, `out` and
/// `owner` the pair outputs of its incoming pairs and their particles; `acc` all zero, left all zero.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn gather_chunk(
    g: &StepParams,
    base: usize,
    xs: &mut [DVec3],
    vs: &mut [DVec3],
    ws: &mut [DVec3],
    f: &ReadOnlyParticles,
    rows: &[RowSum],
    out: &[PairOut],
    owner: &[u32],
    acc: &mut Incoming,
) -> ChunkSums {
    let mut sums = ChunkSums::default();
    let m = xs.len();
    assert!(m <= PARTICLE_CHUNK);
    let (vs, ws, rows) = (&mut vs[..m], &mut ws[..m], &rows[..m]);
    // Each particle sums its partners below it by ascending index (an open pair adds zero), then the row
    // sum of its partners above it: a fixed order for every particle, whatever the thread count. The
    // first sums run as one flat loop over the chunk's outputs (they are stored by owner), which has no
    // per-particle trip count to mispredict.
    for (o, &j) in out.iter().zip(&owner[..out.len()]) {
        let a = &mut acc[j as usize - base];
        a.force += o.force;
        a.torque_j += o.torque_j;
    }
    let (lo, hi) = (g.lo, g.hi);
    // Without local damping the damped force is the force itself (see `damping`).
    let damped = g.alpha != 0.0;
    for k in 0..m {
        let r = f.radius[k];
        let row = &rows[k];
        let inc = std::mem::take(&mut acc[k]);
        let mut force = inc.force + row.force;
        let mut torque = inc.torque_j + row.torque;
        let x = xs[k];
        let kw = g.wall_law.stiffness(r);
        for a in 0..3 {
            // model.md §2.3: frictionless sphere–wall spring, normal force only.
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
        // model.md §2.4: local damping −α·|F_i|·sign(v_i) per component, v the half-step velocity.
        let (fd, td) = if damped {
            (
                force - damping(g.alpha, force, v),
                torque - damping(g.alpha, torque, w),
            )
        } else {
            (force, torque)
        };
        // model.md §2.4: leapfrog, v^{n+1/2} = v^{n−1/2} + Δt·F/m, x^{n+1} = x^n + Δt·v^{n+1/2} (ω alike with I).
        let v = v + g.dt * f.inv_mass[k] * fd;
        let w = w + g.dt * f.inv_inertia[k] * td;
        let x = x + g.dt * v;
        vs[k] = v;
        ws[k] = w;
        xs[k] = x;
        if g.monitor {
            sums.net += force.length();
            sums.contact += row.contact_force;
            sums.contacts += row.contacts as u64;
            sums.ke +=
                0.5 * f.mass[k] * v.length_squared() + 0.5 * w.length_squared() / f.inv_inertia[k];
        }
        if sums.runaway.is_none() {
            // A NaN or infinity anywhere in x or ω makes the sum non-finite.
            if !(x.x + x.y + x.z + w.x + w.y + w.z).is_finite() {
                sums.runaway = Some((base + k, "has a non-finite state"));
            } else if v.length_squared() > g.vmax2 {
                sums.runaway = Some((base + k, "moves more than 0.1·R_min in one step"));
            }
        }
        sums.max_disp2 = sums.max_disp2.max((x - f.ref_pos[k]).length_squared());
    }
    sums
}

/// α·|F_i|·sign(v_i) per component, sign(0) = 0: |F_i|·α with the sign of v_i, or +0 where v_i = 0.
///
/// At α = 0 this is ±0 for a finite force, and F − (±0) differs from F at most in the sign of a zero
/// component whose velocity component is non-zero, where v + Δt·F/m is v either way: the gather skips it.
/// (An infinite force would give NaN instead of ±∞ here; the particle is a runaway either way.)
#[inline(always)]
fn damping(alpha: f64, f: DVec3, v: DVec3) -> DVec3 {
    let m = (alpha * f.abs()).copysign(v);
    DVec3::select(v.cmpeq(DVec3::ZERO), DVec3::ZERO, m)
}
