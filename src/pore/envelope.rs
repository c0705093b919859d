//! One-dimensional min-plus transform g(u) = min_v f(v) + (u − v)² by the lower envelope of parabolas
//! (Felzenszwalb & Huttenlocher 2012), in exact integer arithmetic: the envelope breakpoints are kept as
//! fractions and compared by cross-multiplication, so there is no rounding and no division.
//!
//! `f` holds [`INF`] where there is no source. Optional virtual sources with f = 0 at positions −1 and n
//! model solid walls just outside the line. Outputs at or above `cap` are written as [`INF`] (a caller
//! that only needs values below a bound lets later passes skip empty lines).

/// "No source / beyond the cap".
pub const INF: i32 = i32::MAX;

/// One parabola of the envelope: f(u) = fv + (u − v)², lowest from breakpoint zn/zd on.
#[derive(Clone, Copy, Default)]
struct Parabola {
    v: i64,
    fv: i64,
    /// fv + v², the part of the breakpoint numerator that belongs to this parabola.
    h: i64,
    zn: i64,
    zd: i64,
}

/// Reusable buffers for one line (no allocation in the loops once sized).
#[derive(Default)]
pub struct Envelope {
    st: Vec<Parabola>,
}

impl Envelope {
    /// g = transform of `f` into `out` (same length). Returns false, leaving `out` untouched, when the line
    /// has no source at all (then g ≡ INF).
    pub fn run(&mut self, f: &[i32], out: &mut [i32], walls: [bool; 2], cap: i32) -> bool {
        debug_assert_eq!(f.len(), out.len());
        let n = f.len();
        if self.st.len() < n + 2 {
            self.st.resize(n + 2, Parabola::default());
        }
        let st = &mut self.st[..];
        let mut len = 0usize;
        let mut push = |q: i64, fq: i64| {
            let h = fq + q * q;
            while len > 0 {
                let top = st[len - 1];
                // Breakpoint s = num/den where parabola q overtakes the top one (den > 0).
                let num = h - top.h;
                let den = 2 * (q - top.v);
                // Pop the top when s ≤ its own left breakpoint (the first one's is −∞).
                if len > 1 && num * top.zd <= top.zn * den {
                    len -= 1;
                    continue;
                }
                st[len] = Parabola {
                    v: q,
                    fv: fq,
                    h,
                    zn: num,
                    zd: den,
                };
                len += 1;
                return;
            }
            st[0] = Parabola {
                v: q,
                fv: fq,
                h,
                zn: 0,
                zd: 1,
            };
            len = 1;
        };
        if walls[0] {
            push(-1, 0);
        }
        // With f ≥ 0, a zero between two zeros is never the lowest parabola away from its own position
        // (a neighbour is nearer with the same f), and there the result is 0: skip it, fill it after.
        let nonneg = cap > 0 && f.iter().all(|&x| x >= 0);
        for (q, &fq) in f.iter().enumerate() {
            if fq == INF {
                continue;
            }
            if nonneg && fq == 0 && q > 0 && q + 1 < n && f[q - 1] == 0 && f[q + 1] == 0 {
                continue;
            }
            push(q as i64, fq as i64);
        }
        if walls[1] {
            push(n as i64, 0);
        }
        if len == 0 {
            return false;
        }
        let st = &self.st[..len];
        let mut k = 0;
        let cap = cap as i64;
        for (u, o) in out.iter_mut().enumerate() {
            let u = u as i64;
            while k + 1 < len && st[k + 1].zn < u * st[k + 1].zd {
                k += 1;
            }
            let d = u - st[k].v;
            let g = st[k].fv + d * d;
            *o = if g >= cap { INF } else { g as i32 };
        }
        if nonneg {
            for (o, &fq) in out.iter_mut().zip(f) {
                if fq == 0 {
                    *o = 0;
                }
            }
        }
        true
    }
}

/// True when the line holds no source.
#[inline]
pub fn all_inf(line: &[i32]) -> bool {
    line.iter().fold(true, |acc, &x| acc & (x == INF))
}

/// Squared distance along a line to the nearest zero of `line` (and to walls at −1 and n), in place,
/// capped like [`Envelope::run`]. Entries are 0 (source) or anything else (not a source).
pub fn binary_line(line: &mut [i32], walls: [bool; 2], cap: i32) {
    // Distances in voxels, u32 with a large sentinel; forward then backward sweep. A wall is a source
    // at the virtual position just outside the line.
    const FAR: u32 = u32::MAX / 4;
    let mut d = if walls[0] { 0 } else { FAR };
    let cap = cap as i64;
    for x in line.iter_mut() {
        d = if *x == 0 { 0 } else { (d + 1).min(FAR) };
        // Store the forward distance provisionally (as a non-negative i32; FAR fits).
        *x = d.min(FAR) as i32;
    }
    let mut d = if walls[1] { 0 } else { FAR };
    for x in line.iter_mut().rev() {
        let fwd = *x as u32;
        d = if fwd == 0 { 0 } else { (d + 1).min(FAR) };
        let m = fwd.min(d) as i64;
        *x = if m >= FAR as i64 || m * m >= cap {
            INF
        } else {
            (m * m) as i32
        };
    }
}
