//! Lattice integration of one particle's caps (model.md §3.5–3.6): classify the Fibonacci points as inside, on
//! the contact line or dry, and sum the pressure force, the surface-tension force and the lattice torque.
//!
//! The work is one pass per cap over the lattice points it can reach (`Lattice::spans_within`), one pass
//! over the lattice for the weighted point sums that also lists the contact-line points, the choice of cap
//! for line points that several caps reach, and one pass over the line points for the tangent sums. The
//! loops are `kernels`, built for the baseline CPU and with AVX2 or AVX-512F (chosen at run time); all give
//! bitwise the same result.

use super::kernels::{
    Build, CAP_BITS, CAP_MASK, CapAxes, CapTest, INDEX_ROOM, InstructionSet, KernelWork, LANES,
    LATTICE_RUN, LatticeKernels, LineList, MANY, PointSums, TangentSums, sin_of, sum_tail,
};
use super::lattice::{ACOS_PAD, Lattice, Span, acos_approx};
use super::triangle::Wetting;
use super::{Cap, LineCap, ParticleInterface};
use glam::DVec3;
use std::f64::consts::PI;

/// Most caps one particle may carry in lattice integration.
pub const MAX_CAPS: usize = CAP_MASK as usize + 1;

/// Working memory for `lattice_interface_in`, reused across particles so the loop allocates nothing.
#[derive(Debug, Clone)]
pub struct LatticeScratch {
    state: Vec<u64>,
    caps: Vec<CapTest>,
    /// sin and cos of each cap's reach θ + δ.
    reach: Vec<(f64, f64)>,
    spans: Vec<Span>,
    axes: CapAxes,
    lines: LineList,
    /// Positions in `lines` of the line points that several caps reach.
    multi: Vec<u32>,
}

impl LatticeScratch {
    /// Working memory for integrating on `lattice`.
    pub fn new(lattice: &Lattice) -> Self {
        Self {
            state: vec![0; lattice.len()],
            caps: Vec::new(),
            reach: Vec::new(),
            spans: Vec::new(),
            axes: CapAxes::default(),
            lines: LineList::new(lattice.len()),
            multi: vec![0; lattice.len() + INDEX_ROOM],
        }
    }
}

/// Half the lattice spacing in angle, l/(2R) = √(π/P) (model.md §3.4: A = 4πR²/P, l = √A).
pub fn half_spacing_angle(p: usize) -> f64 {
    (PI / p as f64).sqrt()
}

/// The lattice integration of one particle's caps (model.md §3.5–3.6); see `lattice_interface_in`.
pub fn lattice_interface(
    lattice: &Lattice,
    caps: &[Cap],
    radius: f64,
    suction: f64,
    gamma: f64,
    line_cap: LineCap,
) -> ParticleInterface {
    let mut scratch = LatticeScratch::new(lattice);
    lattice_interface_in(
        &mut scratch,
        lattice,
        caps,
        radius,
        suction,
        gamma,
        line_cap,
    )
}

/// One particle's problem: its caps and the physical constants.
#[derive(Clone, Copy)]
pub(crate) struct ParticleProblem<'a> {
    /// The particle's caps (unit axes, half-angles).
    pub caps: &'a [Cap],
    /// The particle's radius (m).
    pub radius: f64,
    /// The suction (Pa).
    pub suction: f64,
    /// The surface tension (N/m).
    pub gamma: f64,
    /// The rule for contact-line points that several caps reach.
    pub line_cap: LineCap,
    /// The contact angle θ, which turns the tension out of the sphere's tangent plane.
    pub wetting: Wetting,
}

/// The wetted interface of a particle of radius `radius` with caps `caps` (cap axes are unit vectors),
/// at suction `suction` (Pa) and surface tension `gamma` (N/m), integrated on `lattice` (model.md §3.5–3.6).
/// `scratch` must come from `LatticeScratch::new` on the same lattice.
pub fn lattice_interface_in(
    scratch: &mut LatticeScratch,
    lattice: &Lattice,
    caps: &[Cap],
    radius: f64,
    suction: f64,
    gamma: f64,
    line_cap: LineCap,
) -> ParticleInterface {
    let problem = ParticleProblem {
        caps,
        radius,
        suction,
        gamma,
        line_cap,
        wetting: Wetting::new(0.0),
    };
    lattice_interface_on(Build::best(), scratch, lattice, problem)
}

/// `lattice_interface_with` with contact angle `contact_angle` θ (rad): the tension of each contact-line point
/// pulls along the meniscus, cos θ·τ + sin θ·u (model.md §3.6). θ = 0 is `lattice_interface_with`.
///
/// # Panics
/// If this CPU cannot run `set`.
#[allow(clippy::too_many_arguments)]
pub fn lattice_interface_angle(
    set: InstructionSet,
    scratch: &mut LatticeScratch,
    lattice: &Lattice,
    caps: &[Cap],
    (radius, suction, gamma): (f64, f64, f64),
    line_cap: LineCap,
    contact_angle: f64,
) -> ParticleInterface {
    let build = Build::of(set).unwrap_or_else(|| panic!("{set:?} cannot run here"));
    let problem = ParticleProblem {
        caps,
        radius,
        suction,
        gamma,
        line_cap,
        wetting: Wetting::new(contact_angle),
    };
    build.run(LatticePass {
        scratch,
        lattice,
        problem,
    })
}

/// One particle's lattice integration with the kernels of `build`, which a whole update chooses once
/// (`CapillaryModel::integrate`); the entry compiles the pass for the build's instruction set.
pub(crate) fn lattice_interface_on(
    build: Build,
    scratch: &mut LatticeScratch,
    lattice: &Lattice,
    problem: ParticleProblem<'_>,
) -> ParticleInterface {
    build.run(LatticePass {
        scratch,
        lattice,
        problem,
    })
}

/// `lattice_interface_in` with the kernels of instruction set `set`, which must be one of
/// `InstructionSet::available()` (to check that the builds agree).
///
/// # Panics
/// If this CPU cannot run `set`.
#[allow(clippy::too_many_arguments)]
pub fn lattice_interface_with(
    set: InstructionSet,
    scratch: &mut LatticeScratch,
    lattice: &Lattice,
    caps: &[Cap],
    radius: f64,
    suction: f64,
    gamma: f64,
    line_cap: LineCap,
) -> ParticleInterface {
    let physics = (radius, suction, gamma);
    lattice_interface_angle(set, scratch, lattice, caps, physics, line_cap, 0.0)
}

/// One particle's lattice integration, as the work of one build of the kernels (chosen once per particle).
struct LatticePass<'a> {
    scratch: &'a mut LatticeScratch,
    lattice: &'a Lattice,
    problem: ParticleProblem<'a>,
}

impl KernelWork for LatticePass<'_> {
    type Output = ParticleInterface;

    #[inline(always)]
    fn run<K: LatticeKernels>(self, kernels: K) -> ParticleInterface {
        integrate(kernels, self.scratch, self.lattice, self.problem)
    }
}

/// α = atan2(|u × n|, u·n), accurate at every angle (model.md §3.5).
fn angle(u: DVec3, n: DVec3) -> f64 {
    u.cross(n).length().atan2(u.dot(n))
}

/// The lattice integration of `problem` with `kernels` (model.md §3.5–3.6).
#[inline(always)]
fn integrate<K: LatticeKernels>(
    kernels: K,
    scratch: &mut LatticeScratch,
    lattice: &Lattice,
    problem: ParticleProblem,
) -> ParticleInterface {
    let caps = problem.caps;
    if caps.is_empty() {
        return ParticleInterface::default();
    }
    assert!(caps.len() <= MAX_CAPS, "too many caps on one particle");
    let p = lattice.len();
    assert_eq!(scratch.state.len(), p, "scratch built for another lattice");
    let delta = half_spacing_angle(p);
    cap_tests(scratch, caps, delta);
    apply_caps(kernels, scratch, lattice, delta);
    let points = point_sums(kernels, scratch, lattice);
    let (sum_tau, sum_ut) = tangent_sums(kernels, scratch, points.nl, problem.line_cap);
    let sum_u = if problem.wetting.perfect() {
        DVec3::ZERO
    } else {
        line_normal_sum(&scratch.lines, points.nl)
    };
    interface(&problem, p, &points, (sum_tau, sum_ut, sum_u))
}

/// The classification thresholds of every cap (`scratch.caps`) and the sine and cosine of its reach θ + δ
/// (`scratch.reach`), δ the half spacing.
#[inline(always)]
fn cap_tests(scratch: &mut LatticeScratch, caps: &[Cap], delta: f64) {
    let (sd, cd) = delta.sin_cos();
    scratch.caps.clear();
    scratch.reach.clear();
    for c in caps {
        // cos(θ ∓ δ) and sin(θ + δ) from sin θ, cos θ: one libm call per cap.
        let (st, ct) = c.theta.sin_cos();
        scratch.caps.push(CapTest {
            axis: c.axis,
            theta: c.theta,
            sin_theta: st,
            cos_theta: ct,
            cos_in: if c.theta > delta {
                ct * cd + st * sd
            } else {
                2.0
            },
            cos_out: if c.theta + delta < PI {
                ct * cd - st * sd
            } else {
                -2.0
            },
        });
        scratch.reach.push((st * cd + ct * sd, ct * cd - st * sd));
    }
}

/// Every cap applied to the lattice points within its reach (the states in `scratch.state`).
#[inline(always)]
fn apply_caps<K: LatticeKernels>(
    kernels: K,
    scratch: &mut LatticeScratch,
    lattice: &Lattice,
    delta: f64,
) {
    let (xs, ys, zs) = (&lattice.x[..], &lattice.y[..], &lattice.z[..]);
    for (k, c) in scratch.caps.iter().enumerate() {
        scratch.spans.clear();
        let (sin_rho, cos_rho) = scratch.reach[k];
        lattice.spans_within_trig(
            c.axis,
            c.theta + delta,
            sin_rho,
            cos_rho,
            &mut scratch.spans,
        );
        let pts = (&mut scratch.state[..], xs, ys, zs);
        kernels.apply_cap(pts, &scratch.spans, c, k as u64);
    }
}

/// The point sums' totals: Σ w·u, the points inside and on the line, and how many line points are listed.
struct PointTotals {
    sum_w: DVec3,
    n_in: u64,
    n_line: u64,
    nl: usize,
}

/// The sum of 8 lanes in a fixed order.
#[inline(always)]
fn lane_sum(a: &[f64; LANES]) -> f64 {
    ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]))
}

/// Weighted sum Σ w·u, w = 1 inside and ½ on the line (model.md §3.6), and the counts, in LANES interleaved
/// partial sums (a fixed order). The states are cleared on the way; the line points are listed, ascending,
/// for the tangent pass.
#[inline(always)]
fn point_sums<K: LatticeKernels>(
    kernels: K,
    scratch: &mut LatticeScratch,
    lattice: &Lattice,
) -> PointTotals {
    let (xs, ys, zs) = (&lattice.x[..], &lattice.y[..], &lattice.z[..]);
    let state = &mut scratch.state[..];
    let mut sums = PointSums::default();
    let full = lattice.len() / LATTICE_RUN * LATTICE_RUN;
    let nl = kernels.sum_points(
        &mut sums,
        &mut state[..full],
        (&xs[..full], &ys[..full], &zs[..full]),
        lattice.run_sums(),
        &mut scratch.lines,
    );
    let nl = sum_tail(
        &mut sums,
        &mut state[full..],
        (&xs[full..], &ys[full..], &zs[full..]),
        &mut scratch.lines,
        nl,
    );
    let n_in: u64 = sums.inside.iter().sum();
    PointTotals {
        sum_w: DVec3::new(lane_sum(&sums.x), lane_sum(&sums.y), lane_sum(&sums.z)),
        n_in,
        // Inside implies reached, so the line count is reached − inside.
        n_line: sums.reached.iter().sum::<u64>() - n_in,
        nl,
    }
}

/// Σ τ and Σ u × τ over the first `nl` listed line points, each with the cap that `rule` gives it.
#[inline(always)]
fn tangent_sums<K: LatticeKernels>(
    kernels: K,
    scratch: &mut LatticeScratch,
    nl: usize,
    rule: LineCap,
) -> (DVec3, DVec3) {
    // Tangents of the line points (model.md §3.6: τ = normalize(n_k − (u·n_k)·u), into the cap; not eq. B.3)
    // and u × τ, summed in LANES interleaved partial sums.
    scratch.axes.fill(&scratch.caps);
    let tests = &scratch.caps[..];
    let choose = |u: DVec3, s: u64| {
        let last = (s & CAP_MASK) as usize;
        if s & MANY == 0 {
            choose_of_two(tests, u, rule, ((s >> CAP_BITS) & CAP_MASK) as usize, last)
        } else {
            choose_line_cap(tests, u, rule, last)
        }
    };
    let (lines, axes) = (&mut scratch.lines, &scratch.axes);
    kernels.resolve_multi(lines, nl, &mut scratch.multi, axes, rule, choose);
    let mut t = TangentSums::default();
    kernels.tangent_sums(&mut t, lines, nl, axes);
    let lanes3 =
        |a: &[[f64; LANES]; 3]| DVec3::new(lane_sum(&a[0]), lane_sum(&a[1]), lane_sum(&a[2]));
    (lanes3(&t.tau), lanes3(&t.u_tau))
}

/// Σ u over the first `nl` listed contact-line points, in LANES interleaved partial sums (the list is the same
/// in every build, so the sum is too).
fn line_normal_sum(lines: &LineList, nl: usize) -> DVec3 {
    let mut acc = [[0.0f64; LANES]; 3];
    for i in 0..nl {
        acc[0][i % LANES] += lines.x[i];
        acc[1][i % LANES] += lines.y[i];
        acc[2][i % LANES] += lines.z[i];
    }
    DVec3::new(lane_sum(&acc[0]), lane_sum(&acc[1]), lane_sum(&acc[2]))
}

/// The forces, torque and diagnostics of `problem` from the sums over a lattice of `p` points: the line
/// sums Σ τ, Σ u × τ and (for θ > 0) Σ u.
#[inline(always)]
fn interface(
    problem: &ParticleProblem,
    p: usize,
    points: &PointTotals,
    (sum_tau, sum_ut, sum_u): (DVec3, DVec3, DVec3),
) -> ParticleInterface {
    let (n_in, n_line) = (points.n_in, points.n_line);
    // model.md §3.4: each point carries A = 4πR²/P and a line element l = √A.
    let area_pt = 4.0 * PI * problem.radius * problem.radius / p as f64;
    let l = area_pt.sqrt();
    // model.md §3.6: F_s = s·A·(Σ_inside u + ½·Σ_line u) (the printed eq. 8 has the opposite sign).
    let pressure = problem.suction * area_pt * points.sum_w;
    let w = problem.wetting;
    let (tension, torque) = if w.perfect() {
        // model.md §3.6: F_γ = γ·l·Σ_line τ; T = Σ_line (R·u) × (γ·l·τ), a diagnostic (the exact torque is zero).
        (
            problem.gamma * l * sum_tau,
            problem.gamma * l * problem.radius * sum_ut,
        )
    } else {
        // model.md §3.6 with θ: F_γ = γ·l·Σ_line (cos θ·τ + sin θ·u); u × u = 0, so T scales by cos θ.
        (
            problem.gamma * l * (w.cos * sum_tau + w.sin * sum_u),
            problem.gamma * l * problem.radius * (w.cos * sum_ut),
        )
    };
    ParticleInterface {
        force: pressure + tension,
        pressure,
        tension,
        torque,
        // model.md §3.6 diagnostics: wetted area A·(N_in + ½·N_line), contact-line length l·N_line.
        area: area_pt * (n_in as f64 + 0.5 * n_line as f64),
        line_length: l * n_line as f64,
        n_caps: problem.caps.len() as u32,
        n_inside: n_in as u32,
        n_line: n_line as u32,
        fully_wetted: n_line == 0 && n_in as usize == p,
    }
}

/// The key that `line_cap` maximises over the caps reaching a contact-line point at angle α from a cap of
/// angle θ (model.md §3.5); `first` is decided by cap order before any key is needed.
#[inline(always)]
fn line_key(rule: LineCap, theta: f64, alpha: f64) -> f64 {
    match rule {
        // Largest θ_k − α_k: the cap the point lies deepest in.
        LineCap::Deepest => theta - alpha,
        // Smallest |θ_k − α_k|: the nearest rim.
        LineCap::Nearest | LineCap::First => -(theta - alpha).abs(),
    }
}

/// Below this |gap| of the sines the exact angles decide (the sines' rounding is far below it).
pub(crate) const SIN_GAP: f64 = 1e-10;

/// Below this sin α the exact angles decide: sin α = √(1 − c²) loses accuracy as 1/sin α near an axis, and
/// at 1e-3 its error is still below 1e-12, far under SIN_GAP.
pub(crate) const MIN_SIN: f64 = 1e-3;

/// `choose_line_cap` (model.md §3.5) for a point reached by exactly two caps, `a` < `b`. On the contact line
/// e_k = α_k − θ_k lies within ±δ (half a lattice spacing), where sin is monotonic, so
/// sin e_k = sin α_k·cos θ_k − cos α_k·sin θ_k orders the keys as e_k does: no arccos is needed unless the
/// two are within SIN_GAP, or a point is so near an axis that sin α is inaccurate.
#[inline(always)]
fn choose_of_two(caps: &[CapTest], u: DVec3, rule: LineCap, a: usize, b: usize) -> usize {
    if rule == LineCap::First {
        return a;
    }
    let (ca, cb) = (u.dot(caps[a].axis), u.dot(caps[b].axis));
    let (sa, sb) = (sin_of(ca), sin_of(cb));
    let e = |c: &CapTest, cos_a: f64, sin_a: f64| sin_a * c.cos_theta - cos_a * c.sin_theta;
    let (ea, eb) = (e(&caps[a], ca, sa), e(&caps[b], cb, sb));
    // b wins when its key is larger: a smaller e (deepest) or a smaller |e| (nearest rim).
    let gap = match rule {
        LineCap::Deepest => ea - eb,
        LineCap::Nearest | LineCap::First => ea.abs() - eb.abs(),
    };
    // The AVX-512 `resolve_multi` does these same operations for eight points at a time.
    if gap.abs() > SIN_GAP && sa > MIN_SIN && sb > MIN_SIN {
        // An index, not a branch: which cap wins is as good as random, and a branch would mispredict.
        return [a, b][usize::from(gap > 0.0)];
    }
    let key = |c: &CapTest| line_key(rule, c.theta, angle(u, c.axis));
    if key(&caps[b]) > key(&caps[a]) { b } else { a }
}

/// The cap whose τ a contact-line point in several rim bands takes (model.md §3.5). Every cap reaching the
/// point has it in its rim band, since the point is inside none. Keys are first compared with a fast
/// arccos; the exact atan2 angle decides when the two best are closer than its error bound.
fn choose_line_cap(caps: &[CapTest], u: DVec3, rule: LineCap, last: usize) -> usize {
    let key = |c: &CapTest, alpha: f64| line_key(rule, c.theta, alpha);
    let (mut best, mut second) = ((last, f64::NEG_INFINITY), f64::NEG_INFINITY);
    for (k, c) in caps.iter().enumerate() {
        let dot = u.dot(c.axis);
        if dot < c.cos_out {
            continue;
        }
        if rule == LineCap::First {
            return k;
        }
        let v = key(c, acos_approx(dot.clamp(-1.0, 1.0)));
        if v > best.1 {
            second = best.1;
            best = (k, v);
        } else if v > second {
            second = v;
        }
    }
    if best.1 - second > 2.0 * ACOS_PAD {
        return best.0;
    }
    let mut exact = (last, f64::NEG_INFINITY);
    for (k, c) in caps.iter().enumerate() {
        if u.dot(c.axis) < c.cos_out {
            continue;
        }
        let v = key(c, angle(u, c.axis));
        if v > exact.1 {
            exact = (k, v);
        }
    }
    exact.0
}
