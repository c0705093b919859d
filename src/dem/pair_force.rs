//! The contact kernel (model.md §2.2): linear normal spring, incremental tangential spring carried objectively
//! from step to step, Coulomb limit. Sign convention: `shear` and every force computed here act on particle
//! j of the pair (i < j); particle i receives the opposite force. The kernel is generic over the number
//! type, so one contact (`f64`) and two contacts side by side (`F2`) run the same arithmetic.

use super::lanes::{Real, V3};
use super::laws::PairLaw;

/// One contact (or one per lane) as the kernel reads it; `d = x_j − x_i` with |d| < R_i + R_j.
#[derive(Clone, Copy)]
pub struct ContactIn<T> {
    /// Branch vector x_j − x_i (m).
    pub d: V3<T>,
    /// Radius of i (m).
    pub ra: T,
    /// Radius of j (m).
    pub rb: T,
    /// v_j − v_i (half-step velocities).
    pub dv: V3<T>,
    /// Angular velocity of i (rad/s).
    pub wa: V3<T>,
    /// Angular velocity of j (rad/s).
    pub wb: V3<T>,
    /// Mass of i (kg).
    pub ma: T,
    /// Mass of j (kg).
    pub mb: T,
    /// Tangential spring force on j (zero for a new contact).
    pub shear: V3<T>,
    /// The unit normal `shear` was last carried to (zero for a new contact).
    pub normal: V3<T>,
}

/// What the kernel gives back: the new history and the forces and torques of the pair.
#[derive(Clone, Copy)]
pub struct ContactOut<T> {
    /// The new tangential spring force on j.
    pub shear: V3<T>,
    /// The current unit normal, which `shear` now belongs to.
    pub normal: V3<T>,
    /// Total contact force on j.
    pub force: V3<T>,
    /// Contact torque on i.
    pub torque_i: V3<T>,
    /// Contact torque on j.
    pub torque_j: V3<T>,
}

/// Rotate `v` by the rotation taking unit vector `a` onto unit vector `b` (Rodrigues, axis a × b); the
/// zero vector (a new contact's history) stays zero.
#[inline(always)]
pub fn rotate_between<T: Real>(v: V3<T>, a: V3<T>, b: V3<T>) -> V3<T> {
    let k = a.cross(b);
    let c = a.dot(b);
    let one = T::splat(1.0);
    let turned = v.scale(c) + k.cross(v) + k.scale(k.dot(v) / (one + c));
    // Opposite normals cannot follow from one step of a stable run; drop the direction.
    V3::select(c.le(T::splat(-1.0 + 1e-12)), -v, turned)
}

/// Rotate `v`, perpendicular to unit axis `n`, about `n` by angle `phi`: v·cos φ + (n × v)·sin φ (the
/// axial part n·(n·v)(1 − cos φ) of Rodrigues' formula vanishes for a tangential vector).
#[inline(always)]
pub fn rotate_about<T: Real>(v: V3<T>, n: V3<T>, phi: T) -> V3<T> {
    let (s, c) = phi.sin_cos_small();
    v.scale(c) + n.cross(v).scale(s)
}

/// Update one contact (or one per lane) under `law` over the time step `dt` (model.md §2.2).
#[inline(always)]
pub fn contact<T: Real, L: PairLaw>(law: &L, dt: f64, c: &ContactIn<T>) -> ContactOut<T> {
    let d2 = c.d.dot(c.d);
    let dist = d2.sqrt();
    let inv_d = T::splat(1.0) / dist;
    let n = c.d.scale(inv_d);
    let overlap = c.ra + c.rb - dist;
    let (kn, ks) = law.stiffness(c.ra, c.rb);
    let half = T::splat(0.5);
    // model.md §2.2: carry the history into the current tangent plane, then turn it with the pair's twist.
    let shear = rotate_between(c.shear, c.normal, n);
    let twist = half * (c.wa + c.wb).dot(n) * T::splat(dt);
    let mut shear = rotate_about(shear, n, twist);
    // model.md §2.2: velocity of j's contact point relative to i's,
    // v_j − v_i + ω_j × (−(R_j − δ/2)·n) − ω_i × ((R_i − δ/2)·n) = v_j − v_i + n × (arm_i·ω_i + arm_j·ω_j).
    let arm_a = c.ra - half * overlap;
    let arm_b = c.rb - half * overlap;
    let spin = n.cross(c.wa.scale(arm_a) + c.wb.scale(arm_b));
    // n × (…) has no normal part: v_n comes from the centre velocities alone.
    let v_n = c.dv.dot(n);
    let v_t = c.dv - n.scale(v_n) + spin;
    shear = shear - v_t.scale(ks * T::splat(dt));
    let mut f_n = kn * overlap;
    let mut f_t = shear;
    if law.is_viscous() {
        let (cn, ct) = law.damping(c.ma * c.mb / (c.ma + c.mb), kn);
        f_n = f_n - cn * v_n;
        f_t = f_t - v_t.scale(ct);
    }
    // Coulomb: |F_t| ≤ μ·|F_n|; a sliding contact is scaled back onto the cone.
    let limit = T::splat(law.friction()) * f_n.abs();
    let ft2 = f_t.dot(f_t);
    let sliding = ft2.gt(limit * limit);
    let f_t = f_t.scale(T::select(sliding, limit / ft2.sqrt(), T::splat(1.0)));
    let shear = V3::select(sliding, f_t, shear);
    // Torques about the centres from F_t at the contact point: −(R − δ/2)·(n × F_t) on both particles.
    let moment = n.cross(f_t);
    ContactOut {
        shear,
        normal: n,
        force: n.scale(f_n) + f_t,
        torque_i: moment.scale(-arm_a),
        torque_j: moment.scale(-arm_b),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn v(x: DVec3) -> V3<f64> {
        x.into()
    }

    #[test]
    fn rotations_are_exact_isometries() {
        let a = DVec3::new(1.0, 2.0, 2.0) / 3.0;
        let b = DVec3::new(0.0, 0.6, 0.8);
        let t = a.any_orthonormal_vector() * 3.0;
        let w: DVec3 = rotate_between(v(t), v(a), v(b)).into();
        assert!((w.length() - 3.0).abs() < 1e-14);
        assert!(w.dot(b).abs() < 1e-14);
        let u: DVec3 = rotate_about(v(w), v(b), 0.3).into();
        assert!((u.length() - 3.0).abs() < 1e-14);
        assert!((u.dot(w) / 9.0 - 0.3f64.cos()).abs() < 1e-14);
        assert!(u.dot(b).abs() < 1e-14);
        let small: DVec3 = rotate_about(v(w), v(b), 1e-4).into();
        assert!((small.dot(w) / 9.0 - 1e-4f64.cos()).abs() < 1e-15);
        let fresh: DVec3 = rotate_between(V3::splat(0.0), V3::splat(0.0), v(b)).into();
        assert_eq!(fresh, DVec3::ZERO);
    }
}
