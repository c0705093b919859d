//! The parallel layout of a step (model.md §2.6). The particles are cut into one block of whole gather chunks
//! per thread, of about equal work. Each thread runs the pair pass of its block's rows, then the gather of
//! its block. A row's pairs reach only particles at or above it, so a block's gather waits only for the
//! pair passes of the blocks before it, and only for its chunks that have pairs with them (integrated
//! last); nothing else waits within the step: one fork–join per step, and
//! each thread works on the same pairs and particles (already in its cache) step after step. Every pair and
//! every chunk is computed the same way wherever the cuts fall, so the result does not depend on the number
//! of threads.

use super::contacts::{PairOut, PairState, RowSum, StepArrays};
use super::gather::{ChunkSums, Incoming, ReadOnlyParticles, StepParams, gather_chunk};
use super::lanes::{LaneWork, Lanes, run_widest};
use super::laws::PairLaw;
use super::pair_pass::{PassInputs, TaskOut, pair_rows};
use super::shared_slice::SharedSlice;
use super::world::PARTICLE_CHUNK;
use glam::DVec3;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

/// Work of one particle in the gather against one Verlet pair in the pair pass (about 22 ns against 16 ns
/// per step on the reference workload), as a ratio of small integers.
const PARTICLE_WORK: u64 = 4;
const PAIR_WORK: u64 = 3;

/// Spins before a waiting thread starts yielding its core (a block's wait is normally a few µs).
const SPINS: u32 = 1 << 12;

/// Progress of a block in pass e: 2e once its pair pass is done, 2e + 1 once the whole block is; on its own
/// cache line.
#[derive(Debug, Default)]
#[repr(align(128))]
struct Flag(AtomicU64);

/// The cuts of the last step and the flags the blocks signal with.
#[derive(Debug, Default)]
pub(crate) struct BlockSchedule {
    /// Block b is particles `bounds[b] .. bounds[b + 1]`.
    bounds: Vec<usize>,
    flags: Vec<Flag>,
    /// Number of the current step's pass (flags from earlier passes hold smaller numbers).
    epoch: u64,
}

impl Clone for BlockSchedule {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl BlockSchedule {
    /// Cut `n` particles whose rows start at `row_start` into at most `threads` blocks of whole chunks, of
    /// about equal work, and open a new pass.
    fn cut(&mut self, row_start: &[u32], n: usize, threads: usize) {
        let chunks = n.div_ceil(PARTICLE_CHUNK);
        let t = threads.clamp(1, chunks.max(1));
        let work = |end: usize| PAIR_WORK * row_start[end] as u64 + PARTICLE_WORK * end as u64;
        let total = work(n);
        self.bounds.clear();
        self.bounds.push(0);
        for c in 0..chunks {
            let end = ((c + 1) * PARTICLE_CHUNK).min(n);
            let k = self.bounds.len() as u64;
            // The first chunk end at or past the k-th t-th of the work.
            if k < t as u64 && work(end) * t as u64 >= k * total {
                self.bounds.push(end);
            }
        }
        while self.bounds.len() <= t {
            self.bounds.push(n);
        }
        *self.bounds.last_mut().expect("bounds hold 0") = n;
        if self.flags.len() < t {
            self.flags.resize_with(t, Flag::default);
        }
        self.epoch += 1;
    }

    fn blocks(&self) -> usize {
        self.bounds.len() - 1
    }

    /// Run `f(b)` for every block b, in parallel on the current rayon pool. The first half of a split waits
    /// for the second by spinning, not in the join: a thread asleep in a join is woken only some tens of µs
    /// after the other half ends, which at 0.5 ms a step costs a tenth of the step.
    fn run(&self, f: &(impl Fn(usize) + Sync)) {
        self.split(0..self.blocks(), f);
    }

    fn split(&self, r: Range<usize>, f: &(impl Fn(usize) + Sync)) {
        if r.len() == 1 {
            f(r.start);
            self.flags[r.start]
                .0
                .store(2 * self.epoch + 1, Ordering::Release);
            return;
        }
        let mid = r.start + r.len() / 2;
        rayon::join(
            || {
                self.split(r.start..mid, f);
                for g in &self.flags[mid..r.end] {
                    // The second half may still wait in this thread's own queue: run pending work then.
                    spin_until(g, 2 * self.epoch + 1, || {
                        if rayon::yield_now() != Some(rayon::Yield::Executed) {
                            std::thread::yield_now();
                        }
                    });
                }
            },
            || self.split(mid..r.end, f),
        );
    }

    /// Block b's pair pass is done.
    fn signal(&self, b: usize) {
        self.flags[b].0.store(2 * self.epoch, Ordering::Release);
    }

    /// Wait until the pair passes of every block before `b` are done. Those blocks are running or queued on
    /// other threads (a thread queues only blocks after the one it runs), so yielding the core is enough.
    fn wait_before(&self, b: usize) {
        for g in &self.flags[..b] {
            spin_until(g, 2 * self.epoch, std::thread::yield_now);
        }
    }
}

/// Spin until `flag` ≥ `value`, calling `idle` after the first SPINS tries.
#[inline]
fn spin_until(flag: &Flag, value: u64, mut idle: impl FnMut()) {
    let mut spins = 0u32;
    while flag.0.load(Ordering::Acquire) < value {
        if spins < SPINS {
            spins += 1;
            std::hint::spin_loop();
        } else {
            idle();
        }
    }
}

/// Everything a step reads and writes, lent to the blocks.
pub(crate) struct StepData<'a> {
    pub pos: &'a mut [DVec3],
    pub vel: &'a mut [DVec3],
    pub omega: &'a mut [DVec3],
    pub fixed: ReadOnlyParticles<'a>,
    pub contacts: StepArrays<'a>,
    pub sums: &'a mut [ChunkSums],
    pub params: StepParams,
}

/// The same, shared between the blocks: each takes its parts when the schedule makes them its own.
struct SharedStepData<'a> {
    pos: SharedSlice<'a, DVec3>,
    vel: SharedSlice<'a, DVec3>,
    omega: SharedSlice<'a, DVec3>,
    fixed: ReadOnlyParticles<'a>,
    row_start: &'a [u32],
    pairs: SharedSlice<'a, PairState>,
    ends: SharedSlice<'a, [u32; 2]>,
    slot: &'a [u32],
    out: SharedSlice<'a, PairOut>,
    rows: SharedSlice<'a, RowSum>,
    owner: &'a [u32],
    incoming_start: &'a [u32],
    first_row: &'a [u32],
    sums: SharedSlice<'a, ChunkSums>,
    params: StepParams,
}

/// One step's pair pass, and its gather if `gather`, on the current rayon pool; the chunks' sums are left
/// in `d.sums` (one per chunk).
pub(crate) fn run_step<L: PairLaw>(
    schedule: &mut BlockSchedule,
    law: &L,
    d: StepData,
    gather: bool,
) {
    let n = d.pos.len();
    let c = d.contacts;
    assert!(
        d.vel.len() == n
            && d.omega.len() == n
            && d.fixed.radius.len() == n
            && d.fixed.mass.len() == n
            && c.rows.len() == n
            && c.row_start.len() == n + 1
            && c.incoming_start.len() == n + 1
            && d.sums.len() == n.div_ceil(PARTICLE_CHUNK)
            && c.first_row.len() == n.div_ceil(PARTICLE_CHUNK)
    );
    let m = c.pairs.len();
    assert!(c.ends.len() == m && c.slot.len() == m && c.out.len() == m && c.owner.len() == m);
    assert!(c.row_start[n] as usize == m && c.incoming_start[n] as usize == m);
    schedule.cut(c.row_start, n, rayon::current_num_threads());
    let s = SharedStepData {
        pos: SharedSlice::new(d.pos),
        vel: SharedSlice::new(d.vel),
        omega: SharedSlice::new(d.omega),
        fixed: d.fixed,
        row_start: c.row_start,
        pairs: SharedSlice::new(c.pairs),
        ends: SharedSlice::new(c.ends),
        slot: c.slot,
        out: SharedSlice::new(c.out),
        rows: SharedSlice::new(c.rows),
        owner: c.owner,
        incoming_start: c.incoming_start,
        first_row: c.first_row,
        sums: SharedSlice::new(d.sums),
        params: d.params,
    };
    let schedule = &*schedule;
    let one = |b: usize| {
        // SAFETY: the schedule of `block` (see there).
        unsafe { block(schedule, law, &s, gather, b) }
    };
    if schedule.blocks() == 1 {
        one(0);
    } else {
        schedule.run(&one);
    }
}

/// Block b's share of the step.
///
/// Who touches what while the blocks run (blocks are ascending particle ranges; a row's pairs reach only
/// particles at or above the row):
/// - block b's pair pass reads particles from its first row on and writes its rows' pairs, ends and row
///   sums and its pairs' `out` slots (a permutation: no two pairs share one);
/// - block b's gather writes its own particles and chunk sums and reads its row sums and the `out` slots
///   of its incoming pairs, all written by the pair passes of blocks ≤ b: those of a chunk whose incoming
///   pairs all start in block b's rows right away, the others after waiting for the blocks before.
///
/// So a particle of block b is read by the pair passes of blocks ≤ b only, all finished before b's gather
/// writes it; no later block reads it.
///
/// # Safety
/// Each block b is run exactly once per pass, on any thread, and `schedule` was cut for `s`.
unsafe fn block<L: PairLaw>(
    schedule: &BlockSchedule,
    law: &L,
    s: &SharedStepData,
    gather: bool,
    b: usize,
) {
    let n = s.pos.len();
    let (lo, hi) = (schedule.bounds[b], schedule.bounds[b + 1]);
    let pairs = s.row_start[lo] as usize..s.row_start[hi] as usize;
    // SAFETY: see the schedule above; the slices are dropped before the block signals.
    unsafe {
        let inp = PassInputs {
            pos: s.pos.get(lo..n),
            vel: s.vel.get(lo..n),
            omega: s.omega.get(lo..n),
            radius: &s.fixed.radius[lo..n],
            mass: &s.fixed.mass[lo..n],
            dt: s.params.dt,
        };
        let t = TaskOut {
            pairs: s.pairs.get_mut(pairs.clone()),
            ends: s.ends.get_mut(pairs.clone()),
            slot: &s.slot[pairs],
            out: &s.out,
            sums: s.rows.get_mut(lo..hi),
            monitor: s.params.monitor,
        };
        pair_rows(law, &inp, lo..hi, t);
    }
    if !gather {
        return;
    }
    schedule.signal(b);
    run_widest(GatherBlock { schedule, s, b });
}

/// The gather of block b, as work for the widest lanes: nothing in it is in lanes, but compiled with the
/// build's instruction set (three-operand AVX forms) it needs fewer register copies; the IEEE operations
/// are the same.
struct GatherBlock<'a, 's> {
    schedule: &'a BlockSchedule,
    s: &'a SharedStepData<'s>,
    b: usize,
}

impl LaneWork for GatherBlock<'_, '_> {
    type Output = ();

    #[inline(always)]
    fn run<Q: Lanes<4>, const WIDE: bool>(self) {
        // SAFETY: called by `block` after its pair pass, as the schedule there says.
        unsafe { gather_block(self.schedule, self.s, self.b) }
    }
}

/// Block b's gather (see `block`).
///
/// # Safety
/// As `block`, after block b's pair pass has signalled.
#[inline(always)]
unsafe fn gather_block(schedule: &BlockSchedule, s: &SharedStepData, b: usize) {
    let n = s.pos.len();
    let (lo, hi) = (schedule.bounds[b], schedule.bounds[b + 1]);
    let chunks = lo / PARTICLE_CHUNK..hi.div_ceil(PARTICLE_CHUNK);
    // SAFETY: see the schedule of `block`: block b's particles, row sums and chunk sums are its own now.
    let (xs, vs, ws, rows, sums) = unsafe {
        (
            s.pos.get_mut(lo..hi),
            s.vel.get_mut(lo..hi),
            s.omega.get_mut(lo..hi),
            s.rows.get(lo..hi),
            s.sums.get_mut(chunks.clone()),
        )
    };
    // Cleared once per block; each chunk leaves it clear.
    let mut acc: Incoming = [PairOut::default(); PARTICLE_CHUNK];
    // The chunks whose incoming pairs all come from this block's rows first; then, once the blocks before
    // have done their pair passes (usually by then), the chunks that have pairs with them.
    let own = |c: usize| s.first_row[c] as usize >= lo;
    for after_wait in [false, true] {
        if after_wait {
            schedule.wait_before(b);
        }
        for (c, sum) in chunks.clone().zip(sums.iter_mut()) {
            if own(c) == after_wait {
                continue;
            }
            let (a, e) = (c * PARTICLE_CHUNK, ((c + 1) * PARTICLE_CHUNK).min(n));
            let slots = s.incoming_start[a] as usize..s.incoming_start[e] as usize;
            // SAFETY: the `out` slots of the chunk's incoming pairs are written: by this block's pair pass
            // (own chunks) or by those of the blocks before (after the wait).
            let out = unsafe { s.out.get(slots.clone()) };
            let k = a - lo..e - lo;
            *sum = gather_chunk(
                &s.params,
                a,
                &mut xs[k.clone()],
                &mut vs[k.clone()],
                &mut ws[k.clone()],
                &s.fixed.chunk(a..e),
                &rows[k],
                out,
                &s.owner[slots],
                &mut acc,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuts_are_whole_chunks_of_about_equal_work() {
        let n = 40 * PARTICLE_CHUNK + 17;
        // Rows of 0 to 9 pairs.
        let mut row_start = vec![0u32];
        for i in 0..n {
            row_start.push(row_start[i] + (i * 7 % 10) as u32);
        }
        let mut schedule = BlockSchedule::default();
        for t in 1..=8 {
            schedule.cut(&row_start, n, t);
            assert_eq!(schedule.blocks(), t);
            assert_eq!(schedule.bounds[0], 0);
            assert_eq!(schedule.bounds[t], n);
            assert!(schedule.bounds.windows(2).all(|w| w[0] < w[1]));
            assert!(
                schedule.bounds[1..t]
                    .iter()
                    .all(|&b| b % PARTICLE_CHUNK == 0)
            );
            // A block's work is within one chunk's work of the mean.
            let work = |e: usize| PAIR_WORK * row_start[e] as u64 + PARTICLE_WORK * e as u64;
            let chunk_max = (PAIR_WORK * 9 + PARTICLE_WORK) * PARTICLE_CHUNK as u64;
            for w in schedule.bounds.windows(2) {
                let got = work(w[1]) - work(w[0]);
                assert!(got.abs_diff(work(n) / t as u64) <= chunk_max, "{t}: {got}");
            }
        }
        // More threads than chunks: one block per chunk.
        schedule.cut(&row_start[..=100], 100, 4);
        assert_eq!(schedule.bounds, vec![0, 100]);
    }
}
