//! The pair pass of a step (SPEC 2.2, 2.6): every Verlet pair once, rows split into fixed tasks run in
//! parallel. Within a task a cheap test sorts the pairs into open ones (history dropped) and contacts; the
//! contacts go through the kernel two at a time, one per SIMD lane, and each row sums its own contact forces
//! in pair order. A contact's result does not depend on its lane or batch, so none of this depends on the
//! number of threads.

use super::contacts::{PairOut, PairState, PassArrays, RowSum, TOUCHED};
use super::lanes::{F2, load2, split2};
use super::law::PairLaw;
use super::pair_force::{ContactIn, ContactOut, contact};
use glam::DVec3;
use std::marker::PhantomData;
use std::ops::Range;

/// Particle fields the pass reads, all of one length.
pub struct PassInputs<'a> {
    pub pos: &'a [DVec3],
    pub vel: &'a [DVec3],
    pub omega: &'a [DVec3],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub dt: f64,
}

impl PassInputs<'_> {
    /// The same fields, visibly of one length, so that one index check covers them all.
    #[inline(always)]
    fn same_length(&self) -> Self {
        let n = self.pos.len();
        PassInputs {
            pos: self.pos,
            vel: &self.vel[..n],
            omega: &self.omega[..n],
            radius: &self.radius[..n],
            mass: &self.mass[..n],
            dt: self.dt,
        }
    }
}

/// Rows handled by one task: fixed, so that the work split never depends on the thread count.
const ROWS_PER_TASK: usize = 256;

/// Contacts gathered before they go through the kernel.
const BATCH: usize = 64;

/// A contact waiting for the kernel: its pair (index in the task's slice), its particles i and j, its row
/// (in the task) and d = x_j − x_i.
#[derive(Clone, Copy, Default)]
struct Pending {
    k: u32,
    r: u32,
    i: u32,
    j: u32,
    d: DVec3,
}

/// `out` shared by the tasks of the pass. Each pair writes only `out[slot]` of its own slot, and the slots
/// are a permutation of the pairs, so no two pairs — hence no two tasks — write the same element.
struct SharedOut<'a> {
    ptr: *mut PairOut,
    len: usize,
    _out: PhantomData<&'a mut [PairOut]>,
}

// SAFETY: the tasks write disjoint elements (see `SharedOut`), and nothing reads `out` during the pass.
unsafe impl Send for SharedOut<'_> {}
// SAFETY: as above.
unsafe impl Sync for SharedOut<'_> {}

impl<'a> SharedOut<'a> {
    fn new(out: &'a mut [PairOut]) -> Self {
        Self {
            ptr: out.as_mut_ptr(),
            len: out.len(),
            _out: PhantomData,
        }
    }

    /// Set `out[s]`.
    ///
    /// # Safety
    /// No other thread may access `out[s]` during the pass: `s` must be the slot of a pair of the caller's
    /// task.
    #[inline(always)]
    unsafe fn set(&self, s: usize, v: PairOut) {
        assert!(s < self.len);
        // SAFETY: in bounds (checked), and exclusive by the caller's contract.
        unsafe { self.ptr.add(s).write(v) }
    }
}

/// What one task works on: its pairs (their histories, ends and slots), the shared outputs and its
/// rows' sums.
struct TaskOut<'a, 'o> {
    pairs: &'a mut [PairState],
    ends: &'a mut [[u32; 2]],
    slot: &'a [u32],
    out: &'a SharedOut<'o>,
    sums: &'a mut [RowSum],
    monitor: bool,
}

/// The pair pass over all rows.
pub fn pair_pass<L: PairLaw>(law: &L, inp: &PassInputs, a: PassArrays, monitor: bool) {
    let n = a.rows.len();
    let out = SharedOut::new(a.out);
    let m = a.pairs.len();
    let t = TaskOut {
        pairs: a.pairs,
        ends: &mut a.ends[..m],
        slot: &a.slot[..m],
        out: &out,
        sums: a.rows,
        monitor,
    };
    rows_pass(law, inp, 0..n, a.row_start, t);
}

/// The pair pass over rows `rows` (recursively split at row boundaries, in parallel).
fn rows_pass<L: PairLaw>(
    law: &L,
    inp: &PassInputs,
    rows: Range<usize>,
    row_start: &[u32],
    t: TaskOut,
) {
    if rows.len() <= ROWS_PER_TASK {
        task(law, inp, rows, t);
        return;
    }
    let mid = rows.start + rows.len() / 2;
    let split = (row_start[mid] - row_start[rows.start]) as usize;
    let (pa, pb) = t.pairs.split_at_mut(split);
    let (ja, jb) = t.ends.split_at_mut(split);
    let (la, lb) = t.slot.split_at(split);
    let (sa, sb) = t.sums.split_at_mut(mid - rows.start);
    let (out, monitor) = (t.out, t.monitor);
    let ta = TaskOut {
        pairs: pa,
        ends: ja,
        slot: la,
        out,
        sums: sa,
        monitor,
    };
    let tb = TaskOut {
        pairs: pb,
        ends: jb,
        slot: lb,
        out,
        sums: sb,
        monitor,
    };
    rayon::join(
        || rows_pass(law, inp, rows.start..mid, row_start, ta),
        || rows_pass(law, inp, mid..rows.end, row_start, tb),
    );
}

fn task<L: PairLaw>(law: &L, inp: &PassInputs, rows: Range<usize>, mut t: TaskOut) {
    let inp = &inp.same_length();
    let (pos, radius) = (inp.pos, inp.radius);
    // One spare entry: every pair is written at `pending[np]`, and only a contact advances `np`, so the
    // test has no branch to mispredict; nor has the loop, which runs over the task's pairs, not its rows.
    let mut pending = [Pending::default(); BATCH + 1];
    let mut np = 0;
    for s in t.sums.iter_mut() {
        *s = RowSum::default();
    }
    let first = rows.start;
    for k in 0..t.pairs.len() {
        let [i, pj] = t.ends[k];
        let (i, j) = (i as usize, (pj & !TOUCHED) as usize);
        let d = pos[j] - pos[i];
        let reach = radius[i] + radius[j];
        let touching = d.length_squared() < reach * reach;
        pending[np] = Pending {
            k: k as u32,
            r: i.wrapping_sub(first) as u32,
            i: i as u32,
            j: j as u32,
            d,
        };
        np += touching as usize;
        if touching != (pj & TOUCHED != 0) {
            if touching {
                t.ends[k][1] = pj | TOUCHED;
            } else {
                // A liquid bridge is not a contact; the history of an open contact is dropped (SPEC 2.2).
                // Only what changed is written: most open pairs stay open for many steps.
                t.ends[k][1] = pj & !TOUCHED;
                let st = &mut t.pairs[k];
                st.shear = DVec3::ZERO;
                st.normal = DVec3::ZERO;
                // SAFETY: `slot[k]` belongs to pair k of this task (see `SharedOut`).
                unsafe { t.out.set(t.slot[k] as usize, PairOut::default()) };
            }
        }
        if np == BATCH {
            flush(law, inp, &pending[..BATCH], &mut t);
            np = 0;
        }
    }
    flush(law, inp, &pending[..np], &mut t);
}

/// Run the kernel on the pending contacts, two at a time, and add their forces to their rows in order.
#[inline(always)]
fn flush<L: PairLaw>(law: &L, inp: &PassInputs, pending: &[Pending], t: &mut TaskOut) {
    let mut twos = pending.chunks_exact(2);
    for pq in &mut twos {
        let (p, q) = (pq[0], pq[1]);
        let (i0, i1) = (p.i as usize, q.i as usize);
        let (j0, j1) = (p.j as usize, q.j as usize);
        let (s0, s1) = (t.pairs[p.k as usize], t.pairs[q.k as usize]);
        let two = |a: &[f64]| F2::new(a[i0], a[i1]);
        let two_j = |a: &[f64]| F2::new(a[j0], a[j1]);
        let c = ContactIn {
            d: load2(&p.d, &q.d),
            ra: two(inp.radius),
            rb: two_j(inp.radius),
            dv: load2(&inp.vel[j0], &inp.vel[j1]) - load2(&inp.vel[i0], &inp.vel[i1]),
            wa: load2(&inp.omega[i0], &inp.omega[i1]),
            wb: load2(&inp.omega[j0], &inp.omega[j1]),
            ma: two(inp.mass),
            mb: two_j(inp.mass),
            shear: load2(&s0.shear, &s1.shear),
            normal: load2(&s0.normal, &s1.normal),
        };
        let res = contact(law, inp.dt, &c);
        let (shear, normal, force, ti, tj) = (
            split2(res.shear),
            split2(res.normal),
            split2(res.force),
            split2(res.torque_i),
            split2(res.torque_j),
        );
        store(t, p, shear.0, normal.0, force.0, ti.0, tj.0);
        store(t, q, shear.1, normal.1, force.1, ti.1, tj.1);
    }
    for &p in twos.remainder() {
        let (i, j) = (p.i as usize, p.j as usize);
        let s = t.pairs[p.k as usize];
        let c: ContactIn<f64> = ContactIn {
            d: p.d.into(),
            ra: inp.radius[i],
            rb: inp.radius[j],
            dv: (inp.vel[j] - inp.vel[i]).into(),
            wa: inp.omega[i].into(),
            wb: inp.omega[j].into(),
            ma: inp.mass[i],
            mb: inp.mass[j],
            shear: s.shear.into(),
            normal: s.normal.into(),
        };
        let res: ContactOut<f64> = contact(law, inp.dt, &c);
        store(
            t,
            p,
            res.shear.into(),
            res.normal.into(),
            res.force.into(),
            res.torque_i.into(),
            res.torque_j.into(),
        );
    }
}

#[inline(always)]
fn store(
    t: &mut TaskOut,
    p: Pending,
    shear: DVec3,
    normal: DVec3,
    force: DVec3,
    torque_i: DVec3,
    torque_j: DVec3,
) {
    let st = &mut t.pairs[p.k as usize];
    st.shear = shear;
    st.normal = normal;
    // SAFETY: the slot of pair k of this task (see `SharedOut`).
    unsafe {
        t.out
            .set(t.slot[p.k as usize] as usize, PairOut { force, torque_j })
    };
    let s = &mut t.sums[p.r as usize];
    s.force -= force;
    s.torque += torque_i;
    if t.monitor {
        s.contact_force += force.length();
        s.contacts += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::lanes::V3;
    use crate::dem::law::Global;

    /// Two contacts in the lanes give the bits of each contact alone.
    #[test]
    fn lanes_match_the_scalar_kernel() {
        let law = Global {
            kn: 1725.0,
            kt: 1150.0,
            friction: 0.5,
            gamma_n: 2800.0,
            gamma_t: 2800.0,
        };
        let mk = |s: f64| ContactIn::<f64> {
            d: DVec3::new(1.9e-5, 2e-7 * s, -3e-7).into(),
            ra: 1e-5,
            rb: 1e-5 * (1.0 + 0.1 * s.abs()),
            dv: DVec3::new(1e-4, -2e-4 * s, 3e-5).into(),
            wa: DVec3::new(3.0, 1.0, -2.0 * s).into(),
            wb: DVec3::new(-1.0, 2.0 * s, 0.5).into(),
            ma: 1e-5,
            mb: 2e-5,
            // The second contact slides.
            shear: DVec3::new(0.0, 1e-6 * s, if s < 0.0 { 1.0 } else { 2e-6 }).into(),
            normal: DVec3::new(1.0, 0.0, 0.0).into(),
        };
        let (a, b) = (mk(1.0), mk(-3.0));
        let f2 = |x: f64, y: f64| F2::new(x, y);
        let l2 = |x: V3<f64>, y: V3<f64>| load2(&x.into(), &y.into());
        let c = ContactIn {
            d: l2(a.d, b.d),
            ra: f2(a.ra, b.ra),
            rb: f2(a.rb, b.rb),
            dv: l2(a.dv, b.dv),
            wa: l2(a.wa, b.wa),
            wb: l2(a.wb, b.wb),
            ma: f2(a.ma, b.ma),
            mb: f2(a.mb, b.mb),
            shear: l2(a.shear, b.shear),
            normal: l2(a.normal, b.normal),
        };
        let two = contact(&law, 5.9e-6, &c);
        for (lane, one) in [
            (0, contact(&law, 5.9e-6, &a)),
            (1, contact(&law, 5.9e-6, &b)),
        ] {
            let pick = |v: V3<F2>| {
                let (p, q) = split2(v);
                if lane == 0 { p } else { q }
            };
            let same = |x: V3<F2>, y: V3<f64>| {
                let (x, y): (DVec3, DVec3) = (pick(x), y.into());
                assert_eq!(
                    x.to_array().map(f64::to_bits),
                    y.to_array().map(f64::to_bits)
                );
            };
            same(two.shear, one.shear);
            same(two.normal, one.normal);
            same(two.force, one.force);
            same(two.torque_i, one.torque_i);
            same(two.torque_j, one.torque_j);
        }
    }
}
