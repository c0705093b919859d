//! The hot loops of lattice integration (the cap pass, the point sums, the line points' cap choice and the
//! tangent sums), one file per instruction set: `scalar` for the baseline CPU, `avx2` and `avx512` with
//! intrinsics. Every build does the same IEEE operations in the same lanes and order (no fused
//! multiply–add), so they give bitwise the same results and the choice never shows in the output.
//!
//! A build is a value of a type implementing `LatticeKernels`. The vector builds' values are proofs: only
//! `proof::detect` makes them, after the CPU has reported the instruction set, so no code can run an AVX-512
//! kernel on a CPU without it. One particle's integration is chosen once (`Build::run`) and enters the build
//! through a `#[target_feature]` function, so that the whole integration is compiled for that build.

mod scalar;

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;

#[cfg(target_arch = "x86_64")]
pub(crate) use proof::{Avx2, Avx512};
pub(crate) use proof::{Baseline, Build};
pub(crate) use scalar::sum_tail;

use super::LineCap;
use super::lattice::Span;
use glam::DVec3;

// Per-point state while the caps of one particle are applied (64 bits, the lane width of the f64
// comparisons): bit 63 inside some cap; bits 60, 61, 62 reached by at least one, two, three caps (a count
// in unary, so that one shift counts a cap); bits 30–59 the previous cap that reached it, bits 0–29 the last
// one. Applying a cap is then two shifts and a few masks:
// new = (w << 30 & PREV) | (w << 1 & (MULTI | MANY)) | (w & INSIDE) | [inside]·INSIDE | REACHED | k.
/// State bit: inside some cap.
pub(crate) const INSIDE: u64 = 1 << 63;
/// State bit: reached by three caps or more.
pub(crate) const MANY: u64 = 1 << 62;
/// State bit: reached by two caps or more.
pub(crate) const MULTI: u64 = 1 << 61;
/// State bit: reached by at least one cap.
pub(crate) const REACHED: u64 = 1 << 60;
/// Bits of a cap index in the state.
pub(crate) const CAP_BITS: u32 = 30;
/// The last cap's bits of a state.
pub(crate) const CAP_MASK: u64 = (1 << CAP_BITS) - 1;
/// The previous cap's bits of a state.
const PREV: u64 = CAP_MASK << CAP_BITS;
/// Shift that moves the reached bit to the sign bit.
const REACHED_TO_SIGN: u32 = 3;

/// Lanes of the point sums and the tangent sums: point o of a run (line point i) goes to lane o mod 8
/// (i mod 8), one AVX-512 vector or two AVX2 vectors (whose two accumulators per coordinate keep the
/// additions from waiting on each other).
pub(crate) const LANES: usize = 8;
/// Entries of the caps' tables (`CapAxes`) that a vector lookup reaches: two AVX-512 registers.
pub(crate) const TABLE: usize = 16;
/// Room past the last entry that a compressed store of 32-bit indices needs (one AVX-512 vector of them).
pub(crate) const INDEX_ROOM: usize = 16;
/// Consecutive sorted lattice points that the point sums take as one run (a multiple of LANES): a run all
/// dry is skipped, a run all inside adds its precomputed sum (`Lattice::run_sums`).
pub(crate) const LATTICE_RUN: usize = 16;
const ONE: u64 = 0x3FF0_0000_0000_0000; // 1.0f64
const HALF: u64 = 0x3FE0_0000_0000_0000; // 0.5f64

/// Which instruction set the lattice kernels use (all give bitwise the same results), narrowest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum InstructionSet {
    /// The baseline instruction set (SSE2 on x86-64).
    Baseline,
    /// AVX2, four points per vector.
    Avx2,
    /// AVX-512F, eight points per vector.
    Avx512,
}

impl InstructionSet {
    /// The widest set this CPU runs (the detection result is cached by std).
    pub fn best() -> Self {
        proof::best().instruction_set()
    }

    /// Every set this CPU runs, narrowest first.
    pub fn available() -> Vec<Self> {
        [Self::Baseline, Self::Avx2, Self::Avx512]
            .into_iter()
            .filter(|&k| k <= Self::best())
            .collect()
    }
}

/// The proofs: the only place where a vector build is made, and only after the CPU reported it.
mod proof {
    use super::InstructionSet;

    /// The baseline build, which every CPU of the target runs.
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Baseline;

    /// The AVX2 build; a value is the proof that this CPU runs AVX2.
    #[cfg(target_arch = "x86_64")]
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Avx2 {
        _detected: (),
    }

    /// The AVX-512F build; a value is the proof that this CPU runs AVX-512F.
    #[cfg(target_arch = "x86_64")]
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Avx512 {
        _detected: (),
    }

    /// One of the builds this CPU runs.
    #[derive(Debug, Clone, Copy)]
    pub(crate) enum Build {
        /// The baseline build.
        Baseline(Baseline),
        /// The AVX2 build.
        #[cfg(target_arch = "x86_64")]
        Avx2(Avx2),
        /// The AVX-512F build.
        #[cfg(target_arch = "x86_64")]
        Avx512(Avx512),
    }

    /// The build of `set`, if this CPU runs it.
    pub(crate) fn detect(set: InstructionSet) -> Option<Build> {
        match set {
            InstructionSet::Baseline => Some(Build::Baseline(Baseline)),
            #[cfg(target_arch = "x86_64")]
            InstructionSet::Avx2 => std::arch::is_x86_feature_detected!("avx2")
                .then_some(Build::Avx2(Avx2 { _detected: () })),
            #[cfg(target_arch = "x86_64")]
            InstructionSet::Avx512 => std::arch::is_x86_feature_detected!("avx512f")
                .then_some(Build::Avx512(Avx512 { _detected: () })),
            #[cfg(not(target_arch = "x86_64"))]
            InstructionSet::Avx2 | InstructionSet::Avx512 => None,
        }
    }

    /// The widest build this CPU runs.
    #[inline]
    pub(crate) fn best() -> Build {
        detect(InstructionSet::Avx512)
            .or_else(|| detect(InstructionSet::Avx2))
            .unwrap_or(Build::Baseline(Baseline))
    }

    impl Build {
        /// The instruction set of this build.
        pub(crate) fn instruction_set(self) -> InstructionSet {
            match self {
                Build::Baseline(_) => InstructionSet::Baseline,
                #[cfg(target_arch = "x86_64")]
                Build::Avx2(_) => InstructionSet::Avx2,
                #[cfg(target_arch = "x86_64")]
                Build::Avx512(_) => InstructionSet::Avx512,
            }
        }
    }
}

impl Build {
    /// The widest build this CPU runs.
    #[inline]
    pub(crate) fn best() -> Self {
        proof::best()
    }

    /// The build of `set`, if this CPU runs it.
    pub(crate) fn of(set: InstructionSet) -> Option<Self> {
        proof::detect(set)
    }

    /// Runs `work` with this build's kernels, the whole of it compiled for the build's instruction set.
    #[inline]
    pub(crate) fn run<W: KernelWork>(self, work: W) -> W::Output {
        match self {
            Build::Baseline(k) => work.run(k),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: an `Avx2` value exists only where the CPU reported AVX2 (`proof::detect`).
            Build::Avx2(k) => unsafe { enter_avx2(k, work) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: an `Avx512` value exists only where the CPU reported AVX-512F (`proof::detect`).
            Build::Avx512(k) => unsafe { enter_avx512(k, work) },
        }
    }
}

/// The entry into the AVX2 build: `work` (inlined) is compiled with AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn enter_avx2<W: KernelWork>(k: Avx2, work: W) -> W::Output {
    work.run(k)
}

/// The entry into the AVX-512F build: `work` (inlined) is compiled with AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn enter_avx512<W: KernelWork>(k: Avx512, work: W) -> W::Output {
    work.run(k)
}

/// Work that runs with one build's kernels; `run` should be `#[inline(always)]`, so that it is compiled
/// into the build's entry with its instruction set.
pub(crate) trait KernelWork {
    /// What the work returns.
    type Output;
    /// Does the work with `kernels`.
    fn run<K: LatticeKernels>(self, kernels: K) -> Self::Output;
}

/// A lattice's point states and coordinates, all of one length.
pub(crate) type Points<'a> = (&'a mut [u64], &'a [f64], &'a [f64], &'a [f64]);

/// The hot loops as one build runs them; each gives bitwise the result of the baseline's.
pub(crate) trait LatticeKernels: Copy {
    /// Applies cap `k` to the points of the runs `spans` of `points`.
    fn apply_cap(self, points: Points<'_>, spans: &[Span], c: &CapTest, k: u64);

    /// The point sums over `state` (its length a multiple of LATTICE_RUN), clearing every state and listing
    /// the line points, ascending, in `lines`; returns how many. A run whose points are all inside adds its
    /// precomputed point sum `run_sums[ci]` to lane 0.
    fn sum_points(
        self,
        s: &mut PointSums,
        state: &mut [u64],
        coords: (&[f64], &[f64], &[f64]),
        run_sums: &[[f64; 3]],
        lines: &mut LineList,
    ) -> usize;

    /// Decides the cap of each of the first `nl` line points that several caps reach: its state becomes the
    /// index `choose(u, state)` returns (model.md §3.5), so that every state's last-cap bits name the cap.
    /// `found` (room for nl + INDEX_ROOM) is working memory; `axes` and `rule` let a build decide the
    /// points that two caps reach itself, as `choose` would.
    fn resolve_multi(
        self,
        lines: &mut LineList,
        nl: usize,
        found: &mut [u32],
        axes: &CapAxes,
        rule: LineCap,
        choose: impl Fn(DVec3, u64) -> usize,
    );

    /// The tangent sums over the first `nl` line points, each with the cap its last-cap bits name (after
    /// `resolve_multi`).
    fn tangent_sums(self, t: &mut TangentSums, lines: &LineList, nl: usize, axes: &CapAxes);
}

/// Classification thresholds of one cap in cosines (model.md §3.5): inside ⇔ u·n > `cos_in`, within reach
/// (inside or on the line) ⇔ u·n ≥ `cos_out`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CapTest {
    /// The cap's axis (a unit vector).
    pub axis: DVec3,
    /// The cap's half-angle θ.
    pub theta: f64,
    /// sin θ.
    pub sin_theta: f64,
    /// cos θ.
    pub cos_theta: f64,
    /// cos(θ − δ), or 2 where θ ≤ δ (no point is inside).
    pub cos_in: f64,
    /// cos(θ + δ), or −2 where θ + δ ≥ π (every point is reached).
    pub cos_out: f64,
}

/// Lane sums of the weighted point sum Σ w·u (w = 1 inside, ½ on the line, model.md §3.6) and the counts.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PointSums {
    /// Σ w·x by lane.
    pub x: [f64; LANES],
    /// Σ w·y by lane.
    pub y: [f64; LANES],
    /// Σ w·z by lane.
    pub z: [f64; LANES],
    /// Points inside, by lane.
    pub inside: [u64; LANES],
    /// Points reached, by lane.
    pub reached: [u64; LANES],
}

/// The contact-line points that the point sums find, in ascending lattice order: their coordinates and
/// states. Each list has room for every lattice point and one vector more (compressed stores write a whole
/// vector).
#[derive(Debug, Clone)]
pub(crate) struct LineList {
    /// x of each line point.
    pub x: Vec<f64>,
    /// y of each line point.
    pub y: Vec<f64>,
    /// z of each line point.
    pub z: Vec<f64>,
    /// The state of each line point.
    pub w: Vec<u64>,
}

impl LineList {
    /// Lists with room for a lattice of `points` points.
    pub fn new(points: usize) -> Self {
        let n = points + LANES;
        Self {
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: vec![0.0; n],
            w: vec![0; n],
        }
    }

    /// Writes point `nl` unconditionally (kept only if the caller then counts it: no branch to mispredict).
    #[inline(always)]
    fn put(&mut self, nl: usize, x: f64, y: f64, z: f64, w: u64) {
        self.x[nl] = x;
        self.y[nl] = y;
        self.z[nl] = z;
        self.w[nl] = w;
    }
}

/// Lane sums of the tangent pass (model.md §3.6): Σ τ and Σ u × τ over the contact-line points, line point i in
/// lane i mod LANES.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct TangentSums {
    /// Σ τ by coordinate and lane.
    pub tau: [[f64; LANES]; 3],
    /// Σ u × τ by coordinate and lane.
    pub u_tau: [[f64; LANES]; 3],
}

/// The caps' axes by coordinate, and cos θ and sin θ, padded with zeros to at least TABLE entries (for
/// vector table lookups).
#[derive(Debug, Clone, Default)]
pub(crate) struct CapAxes {
    /// x of each axis.
    pub x: Vec<f64>,
    /// y of each axis.
    pub y: Vec<f64>,
    /// z of each axis.
    pub z: Vec<f64>,
    /// cos θ of each cap.
    pub cos_theta: Vec<f64>,
    /// sin θ of each cap.
    pub sin_theta: Vec<f64>,
}

impl CapAxes {
    /// The tables of `caps`.
    pub fn fill(&mut self, caps: &[CapTest]) {
        let n = caps.len().max(TABLE);
        let fill = |v: &mut Vec<f64>, f: fn(&CapTest) -> f64| {
            v.clear();
            v.extend(caps.iter().map(f));
            v.resize(n, 0.0);
        };
        fill(&mut self.x, |c| c.axis.x);
        fill(&mut self.y, |c| c.axis.y);
        fill(&mut self.z, |c| c.axis.z);
        fill(&mut self.cos_theta, |c| c.cos_theta);
        fill(&mut self.sin_theta, |c| c.sin_theta);
    }
}

/// The state after cap `k` with u·n = `dot` has been applied to state `w` (the vector builds' lanes do the
/// same operations).
#[inline(always)]
fn apply_one(w: u64, dot: f64, c: &CapTest, k: u64) -> u64 {
    let new = ((w << CAP_BITS) & PREV)
        | ((w << 1) & (MULTI | MANY))
        | (w & INSIDE)
        | (((dot > c.cos_in) as u64) << 63)
        | REACHED
        | k;
    if dot >= c.cos_out { new } else { w }
}

/// sin α from c = cos α (α ∈ [0, π]).
#[inline(always)]
pub(crate) fn sin_of(c: f64) -> f64 {
    ((1.0 - c) * (1.0 + c)).sqrt()
}
