//! The free arcs of one rim: the complement, on the rim circle, of the union of the arcs that lie
//! inside the other (crossing) caps. Positions on a rim are 2-D unit vectors in the rim's own frame,
//! ordered by a pseudo-angle: monotone in the true angle, with no trigonometry.

/// Pseudo-angle units per turn.
pub(super) const TURN: f64 = 4.0;

/// The part of rim `circle` inside another cap, entered at `start` and left at `end` going
/// counter-clockwise about the rim's axis.
#[derive(Debug, Clone, Copy)]
pub(super) struct Interval {
    pub circle: u32,
    /// Pseudo-angle of the start, and of the end unwrapped to lie after the start (an interval is
    /// always shorter than the full circle: its half-width is below π by at least ~sqrt(TOL)).
    pub ps: f64,
    pub pe: f64,
    pub start: [f64; 2],
    pub end: [f64; 2],
}

impl Interval {
    pub fn new(circle: usize, start: [f64; 2], end: [f64; 2]) -> Self {
        let (ps, pe) = (pseudo_angle(start), pseudo_angle(end));
        Self {
            circle: circle as u32,
            ps,
            pe: if pe > ps { pe } else { pe + TURN },
            start,
            end,
        }
    }
}

/// A free arc of a rim from `a` to `b` (counter-clockwise), spanning `span` pseudo-angle units.
#[derive(Debug, Clone, Copy)]
pub(super) struct Arc {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub span: f64,
}

/// "Diamond" angle of a unit 2-D vector: 1 + y/(|x| + |y|) for x ≥ 0, 3 − y/(|x| + |y|) otherwise.
/// Continuous and increasing in the angle on [−π/2, 3π/2), with values in [0, 4) and slope between
/// 1/2 and 1 per radian, so spans measure angles within a factor 2. One division, no branch that
/// depends on the (random) direction except a select.
pub(super) fn pseudo_angle(v: [f64; 2]) -> f64 {
    let [x, y] = v;
    let r = y / (x.abs() + y.abs());
    1.0 + if x >= 0.0 { r } else { 2.0 - r }
}

/// Calls `emit` for every free arc of a rim whose covered parts are `ivs` (non-empty, sorted by
/// `ps`). A sweep over one lap from the first start, with the wrapped-around tails of all intervals
/// folded into the initial reach.
pub(super) fn free_arcs(ivs: &[Interval], mut emit: impl FnMut(Arc)) {
    let first = &ivs[0];
    let mut reach = first.pe;
    let mut reach_pt = first.end;
    for iv in ivs {
        let tail = iv.pe - TURN;
        if tail > reach {
            reach = tail;
            reach_pt = iv.end;
        }
    }
    for iv in &ivs[1..] {
        if iv.ps > reach {
            emit(Arc {
                a: reach_pt,
                b: iv.start,
                span: iv.ps - reach,
            });
        }
        if iv.pe > reach {
            reach = iv.pe;
            reach_pt = iv.end;
        }
    }
    let lap = first.ps + TURN;
    if reach < lap {
        emit(Arc {
            a: reach_pt,
            b: first.start,
            span: lap - reach,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudo_angle_is_continuous_and_increasing() {
        let n = 100_000;
        let mut prev = pseudo_angle([0.0, -1.0]);
        assert_eq!(prev, 0.0);
        for i in 1..n {
            let phi =
                -0.5 * std::f64::consts::PI + 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            let p = pseudo_angle([phi.cos(), phi.sin()]);
            let step = 2.0 * std::f64::consts::PI / n as f64;
            assert!(p > prev, "not increasing at φ = {phi}");
            assert!(
                p - prev <= 1.0001 * step && p - prev >= 0.4999 * step,
                "slope at φ = {phi}"
            );
            prev = p;
        }
        assert!(prev < TURN && TURN - prev < 1e-3);
    }
}
