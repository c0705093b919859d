//! The contact kernel (SPEC 2.2): linear normal spring, incremental tangential spring carried objectively
//! from step to step, Coulomb limit. Sign convention: `shear` and every force stored here act on particle j
//! of the pair (i < j); particle i receives the opposite force.

use super::contacts::{PairOut, PairState};
use super::law::PairLaw;
use glam::DVec3;

/// Particle fields the kernel reads.
pub struct PairInputs<'a> {
    pub pos: &'a [DVec3],
    pub vel: &'a [DVec3],
    pub omega: &'a [DVec3],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub dt: f64,
}

/// Rotate `v` by the rotation taking unit vector `a` onto unit vector `b` (Rodrigues, axis a × b).
#[inline(always)]
fn rotate_between(v: DVec3, a: DVec3, b: DVec3) -> DVec3 {
    let k = a.cross(b);
    let c = a.dot(b);
    if c <= -1.0 + 1e-12 {
        // Opposite normals cannot follow from one step of a stable run; drop the direction.
        return -v;
    }
    v * c + k.cross(v) + k * (k.dot(v) / (1.0 + c))
}

/// Rotate `v` about unit axis `n` by angle `phi` (small angles by series, exact to round-off).
#[inline(always)]
fn rotate_about(v: DVec3, n: DVec3, phi: f64) -> DVec3 {
    let (s, c) = if phi.abs() < 1e-3 {
        let p2 = phi * phi;
        (phi * (1.0 - p2 / 6.0), 1.0 - 0.5 * p2 * (1.0 - p2 / 12.0))
    } else {
        phi.sin_cos()
    };
    v * c + n.cross(v) * s + n * (n.dot(v) * (1.0 - c))
}

/// Update one pair: its history and what the gather pass needs for j. Returns the torque on i, or `None`
/// when the pair is not in contact.
#[inline(always)]
pub fn pair_force<L: PairLaw>(
    law: &L,
    inp: &PairInputs,
    st: &mut PairState,
    out: &mut PairOut,
) -> Option<DVec3> {
    let (a, b) = (st.i as usize, st.j as usize);
    let (ra, rb) = (inp.radius[a], inp.radius[b]);
    let dvec = inp.pos[b] - inp.pos[a];
    let d2 = dvec.length_squared();
    let rs = ra + rb;
    if d2 >= rs * rs {
        // A liquid bridge is not a contact; the history of an open contact is dropped (SPEC 2.2). Only what
        // changed is written: most Verlet pairs stay open for many steps.
        if st.shear != DVec3::ZERO {
            st.shear = DVec3::ZERO;
        }
        if out.half_overlap != 0.0 {
            out.half_overlap = 0.0;
        }
        return None;
    }
    let d = d2.sqrt();
    let n = dvec / d;
    let overlap = rs - d;
    let (kn, ks) = law.stiffness(ra, rb);
    let (wa, wb) = (inp.omega[a], inp.omega[b]);
    let mut shear = st.shear;
    if shear != DVec3::ZERO {
        // SPEC 2.2: carry the history into the current tangent plane, then turn it with the pair's twist.
        shear = rotate_between(shear, st.normal, n);
        shear = rotate_about(shear, n, 0.5 * (wa + wb).dot(n) * inp.dt);
    }
    // SPEC 2.2: velocity of j's contact point relative to i's.
    let arm_a = ra - 0.5 * overlap;
    let arm_b = rb - 0.5 * overlap;
    let v_rel = inp.vel[b] - inp.vel[a] + wb.cross(-arm_b * n) - wa.cross(arm_a * n);
    let v_n = v_rel.dot(n);
    let v_t = v_rel - v_n * n;
    shear -= ks * inp.dt * v_t;
    let mut f_n = kn * overlap;
    let mut f_t = shear;
    if law.is_viscous() {
        let (ma, mb) = (inp.mass[a], inp.mass[b]);
        let (cn, ct) = law.damping(ma * mb / (ma + mb), kn);
        f_n -= cn * v_n;
        f_t -= ct * v_t;
    }
    // Coulomb: |F_t| ≤ μ·|F_n|; a sliding contact is scaled back onto the cone.
    let limit = law.friction() * f_n.abs();
    let ft2 = f_t.length_squared();
    if ft2 > limit * limit {
        let scale = limit / ft2.sqrt();
        f_t *= scale;
        shear = f_t;
    }
    st.shear = shear;
    st.normal = n;
    out.force = f_n * n + f_t;
    // Torques about the centres from F_t at the contact point: −(R − δ/2)·(n × F_t) on both particles.
    let moment = n.cross(f_t);
    out.torque_j = -arm_b * moment;
    out.half_overlap = 0.5 * overlap;
    Some(-arm_a * moment)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_are_exact_isometries() {
        let a = DVec3::new(1.0, 2.0, 2.0) / 3.0;
        let b = DVec3::new(0.0, 0.6, 0.8);
        let v = a.any_orthonormal_vector() * 3.0;
        let w = rotate_between(v, a, b);
        assert!((w.length() - 3.0).abs() < 1e-14);
        assert!(w.dot(b).abs() < 1e-14);
        let u = rotate_about(w, b, 0.3);
        assert!((u.length() - 3.0).abs() < 1e-14);
        assert!((u.dot(w) / 9.0 - 0.3f64.cos()).abs() < 1e-14);
        let small = rotate_about(w, b, 1e-4);
        assert!((small.dot(w) / 9.0 - 1e-4f64.cos()).abs() < 1e-15);
    }
}
