//! The free arcs of one rim: the complement, on the rim circle, of the union of the arcs that lie
//! inside the other (crossing) caps. Positions on a rim are 2-D unit vectors in the rim's own frame;
//! they are ordered by a pseudo-angle (monotone in the true angle, no trigonometry).

use std::f64::consts::{PI, TAU};

use super::fastmath::atan2;

/// The part of rim `circle` inside another cap, entered at `start` and left at `end` going
/// counter-clockwise about the rim's axis.
#[derive(Debug, Clone, Copy)]
pub(super) struct Interval {
    pub circle: u32,
    /// Pseudo-angles of start and end, in [0, 4).
    pub ps: f64,
    pub pe: f64,
    pub start: [f64; 2],
    pub end: [f64; 2],
}

impl Interval {
    pub fn new(circle: usize, start: [f64; 2], end: [f64; 2]) -> Self {
        Self {
            circle: circle as u32,
            ps: pseudo_angle(start),
            pe: pseudo_angle(end),
            start,
            end,
        }
    }

    /// End pseudo-angle unwrapped to lie after the start (an interval is always shorter than the
    /// full circle: its half-width is below π by at least ~sqrt(TOL)).
    fn pe_unwrapped(&self) -> f64 {
        if self.pe > self.ps {
            self.pe
        } else {
            self.pe + 4.0
        }
    }
}

/// A free arc of a rim from `a` to `b` (counter-clockwise), spanning `span` pseudo-angle units
/// (4 per turn).
#[derive(Debug, Clone, Copy)]
pub(super) struct Arc {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub span: f64,
}

impl Arc {
    /// The arc's angle in [0, 2π].
    pub fn angle(&self) -> f64 {
        arc_angle(self.a, self.b, self.span)
    }
}

/// "Diamond" angle of a unit 2-D vector: a monotone map of the angle onto [0, 4), one unit per
/// quarter turn, measured from the direction (0, −1); one division and no unpredictable branch.
pub(super) fn pseudo_angle(v: [f64; 2]) -> f64 {
    let [x, y] = v;
    let r = y / (x.abs() + y.abs());
    1.0 + if x >= 0.0 { r } else { 2.0 - r }
}

/// Angle of the counter-clockwise arc from `a` to `b`; `span` (in pseudo-angle units, 4 per turn)
/// picks the branch, so a tiny arc never becomes a full turn through round-off and vice versa.
fn arc_angle(a: [f64; 2], b: [f64; 2], span: f64) -> f64 {
    let d = atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]);
    // Spans of the diamond angle are within 0.14 rad of angle·2/π: ample to choose d or d + 2π.
    let estimate = span * (PI / 2.0);
    let delta = if estimate - d > PI { d + TAU } else { d };
    delta.clamp(0.0, TAU)
}

/// Calls `emit` for every free arc of a rim whose covered parts are `ivs` (non-empty, sorted by
/// `ps`). A sweep over one lap from the first start, with the wrapped-around tails of all intervals
/// folded into the initial reach.
pub(super) fn free_arcs(ivs: &[Interval], mut emit: impl FnMut(Arc)) {
    let first = &ivs[0];
    let mut reach = first.pe_unwrapped();
    let mut reach_pt = first.end;
    for iv in ivs {
        let tail = iv.pe_unwrapped() - 4.0;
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
        let pe = iv.pe_unwrapped();
        if pe > reach {
            reach = pe;
            reach_pt = iv.end;
        }
    }
    let lap = first.ps + 4.0;
    if reach < lap {
        emit(Arc {
            a: reach_pt,
            b: first.start,
            span: lap - reach,
        });
    }
}
