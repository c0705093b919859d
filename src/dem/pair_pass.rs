//! The pair pass of a step (model.md §2.2, 2.6) over the rows of one block (see `blocks`): each of the rows'
//! Verlet pairs once. A cheap test sorts the pairs into open ones (history dropped) and contacts; the
//! contacts go through the kernel four at a time (AVX) or two at a time (SSE2), one per SIMD lane, and each
//! row sums its own contact forces in pair order. A contact's result does not depend on its lane, width or
//! batch, so none of this depends on the number of threads or on the processor.

use super::contacts::{PairOut, PairState, RowSum, TOUCHED};
use super::lanes::{F2, LaneWork, Lanes, run_widest};
use super::laws::PairLaw;
use super::pair_force::{ContactIn, ContactOut, contact};
use super::shared_slice::SharedSlice;
use glam::DVec3;
use std::ops::Range;

/// Particle fields the pass reads, all of one length: the particles from the first row of the pass on
/// (index k is particle `rows.start + k`), the only ones its pairs reach.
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

/// Pairs tested before their contacts go through the kernel.
const BLOCK: usize = 128;

/// A contact waiting for the kernel: its pair (index in the pass's slice) and its particles i and j
/// (indices into the pass's inputs; i is also its row in the pass). Only `task` makes them, and only
/// with k below its pairs' length and i, j below its inputs' length (checked there): the kernel reads
/// through them unchecked.
#[derive(Clone, Copy, Default)]
struct Pending {
    k: u32,
    i: u32,
    j: u32,
}

/// What one pass works on: its rows' pairs (their histories, ends and slots), the shared outputs and its
/// rows' sums. Each pair writes only `out[slot]` of its own slot, and the slots are a permutation of the
/// pairs, so no two passes write the same element of `out`.
pub(crate) struct TaskOut<'a, 'o> {
    pub pairs: &'a mut [PairState],
    pub ends: &'a mut [[u32; 2]],
    pub slot: &'a [u32],
    pub out: &'a SharedSlice<'o, PairOut>,
    pub sums: &'a mut [RowSum],
    pub monitor: bool,
}

/// The pair pass over rows `rows`, whose pairs are `t.pairs` (model.md §2.2); `inp` starts at particle
/// `rows.start`.
///
/// # Safety
/// No other thread may access the `out` slots of `t.slot` during the pass.
pub(crate) unsafe fn pair_rows<L: PairLaw>(
    law: &L,
    inp: &PassInputs,
    rows: Range<usize>,
    t: TaskOut,
) {
    run_widest(PairRows { law, inp, rows, t });
}

/// The pass as work for the widest lanes (see `run_widest`).
struct PairRows<'a, 'o, L> {
    law: &'a L,
    inp: &'a PassInputs<'a>,
    rows: Range<usize>,
    t: TaskOut<'a, 'o>,
}

impl<L: PairLaw> LaneWork for PairRows<'_, '_, L> {
    type Output = ();

    #[inline(always)]
    fn run<Q: Lanes<4>, const WIDE: bool>(self) {
        task::<L, Q, WIDE>(self.law, self.inp, self.rows, self.t);
    }
}

#[inline(always)]
fn task<L: PairLaw, Q: Lanes<4>, const WIDE: bool>(
    law: &L,
    inp: &PassInputs,
    rows: Range<usize>,
    mut t: TaskOut,
) {
    let inp = &inp.same_length();
    let (pos, radius) = (inp.pos, inp.radius);
    // Pairs are tested a block at a time, then the block's contacts go through the kernel. Every pair is
    // written at `pending[np]` and only a contact advances `np`, so the test has no branch to mispredict;
    // nor has the loop, which runs over the task's pairs, not its rows.
    let mut pending = [Pending::default(); BLOCK];
    for s in t.sums.iter_mut() {
        *s = RowSum::default();
    }
    let first = rows.start;
    let m = t.pairs.len();
    // The kernel reads pairs and slots through `Pending::k` unchecked (see `Pending`).
    assert!(t.ends.len() == m && t.slot.len() == m);
    for start in (0..m).step_by(BLOCK) {
        let block = start..(start + BLOCK).min(m);
        let mut np = 0;
        for (k, e) in block.clone().zip(&mut t.ends[block]) {
            let [i, pj] = *e;
            let (i, j) = (i as usize - first, (pj & !TOUCHED) as usize - first);
            let d = pos[j] - pos[i];
            let reach = radius[i] + radius[j];
            let touching = d.length_squared() < reach * reach;
            // np ≤ k − start < BLOCK: the remainder only shows the compiler that no check is needed.
            pending[np % BLOCK] = Pending {
                k: k as u32,
                i: i as u32,
                j: j as u32,
            };
            np += touching as usize;
            if touching != (pj & TOUCHED != 0) {
                changed(t.pairs, t.slot, t.out, k, e, touching);
            }
        }
        flush::<L, Q, WIDE>(law, inp, &pending[..np], &mut t);
    }
}

/// Pair k (ends `e`) has just closed (`touching`) or opened. Out of the loop: few pairs change in a step,
/// and the test loop keeps its registers.
#[cold]
#[inline(never)]
fn changed(
    pairs: &mut [PairState],
    slot: &[u32],
    out: &SharedSlice<PairOut>,
    k: usize,
    e: &mut [u32; 2],
    touching: bool,
) {
    if touching {
        e[1] |= TOUCHED;
    } else {
        // A liquid bridge is not a contact; the history of an open contact is dropped (model.md §2.2).
        // Only what changed is written: most open pairs stay open for many steps.
        e[1] &= !TOUCHED;
        let st = &mut pairs[k];
        st.shear = DVec3::ZERO;
        st.normal = DVec3::ZERO;
        // SAFETY: `slot[k]` belongs to pair k of this pass (see `TaskOut`).
        unsafe { out.set(slot[k] as usize, PairOut::default()) };
    }
}

/// Run the kernel on the pending contacts, four (`Q`, if `WIDE`) or two at a time, the rest one by one, and
/// add their forces to their rows in order.
#[inline(always)]
fn flush<L: PairLaw, Q: Lanes<4>, const WIDE: bool>(
    law: &L,
    inp: &PassInputs,
    pending: &[Pending],
    t: &mut TaskOut,
) {
    let mut rest = pending;
    if WIDE {
        let whole = rest.len() / 4 * 4;
        eval::<4, Q, L>(law, inp, &rest[..whole], t);
        rest = &rest[whole..];
    }
    let whole = rest.len() / 2 * 2;
    eval::<2, F2, L>(law, inp, &rest[..whole], t);
    eval::<1, f64, L>(law, inp, &rest[whole..], t);
}

/// The kernel on `ps` (a multiple of `N` contacts), `N` contacts at a time, one per lane.
#[inline(always)]
fn eval<const N: usize, T: Lanes<N>, L: PairLaw>(
    law: &L,
    inp: &PassInputs,
    ps: &[Pending],
    t: &mut TaskOut,
) {
    let g = |a: &[f64], at: [usize; N]| {
        T::gather(at.map(|x| {
            // SAFETY: a `Pending` particle index, in bounds of the pass's inputs, all of one length
            // (`same_length`).
            unsafe { *a.get_unchecked(x) }
        }))
    };
    let g3 = |a: &[DVec3], at: [usize; N]| {
        T::gather3(at.map(|x| {
            // SAFETY: as in `g`.
            unsafe { a.get_unchecked(x) }
        }))
    };
    for b in ps.chunks_exact(N) {
        let b: [Pending; N] = std::array::from_fn(|l| b[l]);
        let (i, j) = (b.map(|p| p.i as usize), b.map(|p| p.j as usize));
        let st = b.map(|p| {
            // SAFETY: a `Pending` pair index, in bounds of the pass's pairs.
            unsafe { t.pairs.get_unchecked(p.k as usize) }
        });
        let c = ContactIn {
            d: g3(inp.pos, j) - g3(inp.pos, i),
            ra: g(inp.radius, i),
            rb: g(inp.radius, j),
            dv: g3(inp.vel, j) - g3(inp.vel, i),
            wa: g3(inp.omega, i),
            wb: g3(inp.omega, j),
            ma: g(inp.mass, i),
            mb: g(inp.mass, j),
            shear: T::gather3(st.map(|s| &s.shear)),
            normal: T::gather3(st.map(|s| &s.normal)),
        };
        let res: ContactOut<T> = contact(law, inp.dt, &c);
        store::<N, T>(t, &b, &res);
    }
}

/// Write the results of `b`'s contacts, lane by lane: the new histories, the outputs for j, and the row
/// sums of i (lanes of one row add in lane order, the order of the pairs).
#[inline(always)]
fn store<const N: usize, T: Lanes<N>>(t: &mut TaskOut, b: &[Pending; N], res: &ContactOut<T>) {
    let (pairs, rows) = (t.pairs.as_mut_ptr(), t.sums.as_mut_ptr());
    let rows_len = t.sums.len();
    // SAFETY: the pairs k of the lanes are distinct pairs of this pass (see `Pending`), their slots in `out`
    // distinct and this pass's own (see `TaskOut`), and each row i is checked to be one of the pass's; all
    // pointers come from the slices' own, and `shear`–`normal`, `force`–`torque_j` and `force`–`torque`
    // are six consecutive f64 (see `contacts`).
    unsafe {
        T::scatter6(
            res.shear,
            res.normal,
            b.map(|p| (&raw mut (*pairs.add(p.k as usize)).shear).cast::<f64>()),
        );
        T::scatter6(
            res.force,
            res.torque_j,
            b.map(|p| {
                let slot = *t.slot.get_unchecked(p.k as usize) as usize;
                (&raw mut (*t.out.ptr(slot)).force).cast::<f64>()
            }),
        );
        T::sub_add6(
            res.force,
            res.torque_i,
            b.map(|p| {
                assert!((p.i as usize) < rows_len);
                (&raw mut (*rows.add(p.i as usize)).force).cast::<f64>()
            }),
        );
    }
    if t.monitor {
        let force = T::scatter3(res.force);
        for (p, f) in b.iter().zip(force) {
            let s = &mut t.sums[p.i as usize];
            s.contact_force += f.length();
            s.contacts += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::lanes::V3;
    use crate::dem::laws::Global;

    fn sample(s: f64) -> ContactIn<f64> {
        ContactIn {
            d: DVec3::new(1.9e-5, 2e-7 * s, -3e-7).into(),
            ra: 1e-5,
            rb: 1e-5 * (1.0 + 0.1 * s.abs()),
            dv: DVec3::new(1e-4, -2e-4 * s, 3e-5).into(),
            wa: DVec3::new(3.0, 1.0, -2.0 * s).into(),
            wb: DVec3::new(-1.0, 2.0 * s, 0.5).into(),
            ma: 1e-5,
            mb: 2e-5,
            // Negative s: a sliding contact.
            shear: DVec3::new(0.0, 1e-6 * s, if s < 0.0 { 1.0 } else { 2e-6 }).into(),
            normal: DVec3::new(1.0, 0.0, 0.0).into(),
        }
    }

    /// `N` contacts in the lanes give the bits of each contact alone.
    fn lanes_match<const N: usize, T: Lanes<N>>() {
        let law = Global {
            kn: 1725.0,
            kt: 1150.0,
            friction: 0.5,
            gamma_n: 2800.0,
            gamma_t: 2800.0,
        };
        let one: [ContactIn<f64>; N] = std::array::from_fn(|l| sample([1.0, -3.0, 0.5, -0.2][l]));
        let g3 = |f: &dyn Fn(&ContactIn<f64>) -> V3<f64>| {
            let v: [DVec3; N] = std::array::from_fn(|l| f(&one[l]).into());
            T::gather3(v.each_ref())
        };
        let g = |f: &dyn Fn(&ContactIn<f64>) -> f64| T::gather(std::array::from_fn(|l| f(&one[l])));
        let c = ContactIn {
            d: g3(&|c| c.d),
            ra: g(&|c| c.ra),
            rb: g(&|c| c.rb),
            dv: g3(&|c| c.dv),
            wa: g3(&|c| c.wa),
            wb: g3(&|c| c.wb),
            ma: g(&|c| c.ma),
            mb: g(&|c| c.mb),
            shear: g3(&|c| c.shear),
            normal: g3(&|c| c.normal),
        };
        let many = contact(&law, 5.9e-6, &c);
        for (l, c) in one.iter().enumerate() {
            let single = contact(&law, 5.9e-6, c);
            let same = |x: V3<T>, y: V3<f64>| {
                let (x, y): (DVec3, DVec3) = (T::scatter3(x)[l], y.into());
                assert_eq!(
                    x.to_array().map(f64::to_bits),
                    y.to_array().map(f64::to_bits)
                );
            };
            same(many.shear, single.shear);
            same(many.normal, single.normal);
            same(many.force, single.force);
            same(many.torque_i, single.torque_i);
            same(many.torque_j, single.torque_j);
        }
    }

    /// `lanes_match` on the widest build's four lanes.
    struct WideMatch;

    impl LaneWork for WideMatch {
        type Output = ();
        fn run<Q: Lanes<4>, const WIDE: bool>(self) {
            if WIDE {
                lanes_match::<4, Q>();
            }
        }
    }

    #[test]
    fn lanes_match_the_scalar_kernel() {
        lanes_match::<2, F2>();
        run_widest(WideMatch);
    }
}
