//! Verlet pair list with the tangential history of each contact (model.md §2.2, 2.5). Pairs are stored by row
//! (i ascending, then j ascending). The history is keyed by the pair (i, j): it survives rebuilds and
//! checkpoints and is dropped when the contact opens.

use super::world::PARTICLE_CHUNK;
use crate::geometry::pairs_within;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Persistent state of one Verlet pair i < j.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[repr(C)]
pub struct PairState {
    /// The first particle of the pair (the lower index).
    pub i: u32,
    /// The second particle of the pair (the higher index).
    pub j: u32,
    /// Tangential spring force on j (on i it is the opposite), perpendicular to `normal`; zero when open.
    pub shear: DVec3,
    /// Contact normal (i → j) at the step that last updated `shear`; zero while the pair is open.
    pub normal: DVec3,
}

/// What the pair pass leaves for particle j in the gather pass of the same step (not part of the state);
/// zero for an open pair, so that the gather adds it without a test.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub struct PairOut {
    /// Total contact force on j (N).
    pub force: DVec3,
    /// Contact torque on j (N·m).
    pub torque_j: DVec3,
}

/// What the pair pass sums for particle i over its own row (partners j > i, ascending).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub struct RowSum {
    /// Σ of the row's contact forces on i (N).
    pub force: DVec3,
    /// Σ of the row's contact torques on i (N·m).
    pub torque: DVec3,
    /// Σ |f_c| over the row's contacts and their number (monitor steps only).
    pub contact_force: f64,
    /// The number of the row's contacts with δ > 0 (monitor steps only).
    pub contacts: u32,
}

// The pair pass writes `shear` and `normal`, `force` and `torque_j`, and `force` and `torque` as six
// consecutive f64 each (`Lanes::scatter6`, `Lanes::sub_add6`).
const _: () = {
    use std::mem::offset_of;
    assert!(offset_of!(DVec3, x) == 0 && offset_of!(DVec3, y) == 8 && offset_of!(DVec3, z) == 16);
    assert!(std::mem::size_of::<DVec3>() == 24);
    assert!(offset_of!(PairState, normal) == offset_of!(PairState, shear) + 24);
    assert!(offset_of!(PairOut, torque_j) == offset_of!(PairOut, force) + 24);
    assert!(offset_of!(RowSum, torque) == offset_of!(RowSum, force) + 24);
};

/// Bit of the second index in `Contacts::ends` set while a pair may hold a history or a non-zero output.
pub(crate) const TOUCHED: u32 = 1 << 31;

/// The Verlet list of pairs within the skin, with their tangential histories (model.md §2.2, §2.5), in
/// rows by first particle, and the pair pass's outputs transposed for the gather.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Contacts {
    /// Every Verlet pair i < j with its history, row by row (ascending i, then j).
    pub pairs: Vec<PairState>,
    /// Row starts into `pairs`, one per particle plus one.
    pub row_start: Vec<u32>,
    /// Positions at the last build: a rebuild is due when one has moved more than skin/2.
    pub ref_pos: Vec<DVec3>,
    /// Verlet skin (m).
    pub skin: f64,
    /// Pair-pass outputs in gather order: the pairs in which particle j is the second particle, by
    /// ascending i, at `incoming_start[j]..incoming_start[j + 1]` (the transpose of the rows).
    #[serde(skip)]
    pub out: Vec<PairOut>,
    /// Per particle, the sums of its own row (filled by the pair pass).
    #[serde(skip)]
    pub rows: Vec<RowSum>,
    /// Starts into `out` of each particle's incoming pairs, one per particle plus one.
    #[serde(skip)]
    pub incoming_start: Vec<u32>,
    /// Each pair's place in `out`: a permutation of 0..pairs.len().
    #[serde(skip)]
    slot: Vec<u32>,
    /// The particle each entry of `out` belongs to (its pair's j), ascending.
    #[serde(skip)]
    pub owner: Vec<u32>,
    /// Per chunk of `PARTICLE_CHUNK` particles, the lowest row (first particle) among the pairs of its particles as
    /// second particle (`u32::MAX` if none): the chunk's gather needs the pair passes of rows from there on.
    #[serde(skip)]
    pub(crate) first_row: Vec<u32>,
    /// Each pair's [i, j], with `TOUCHED` set in j while the pair may hold a history or a non-zero output:
    /// the pair pass tests contact from this compact array and reads a pair's history only when needed.
    #[serde(skip)]
    ends: Vec<[u32; 2]>,
}

impl Contacts {
    /// An empty list with Verlet skin `skin` (m), to be built by the first step.
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            ..Default::default()
        }
    }

    /// Rebuild the pair list at the current positions, carrying every existing history over.
    pub fn rebuild(&mut self, pos: &[DVec3], radius: &[f64]) {
        let n = pos.len();
        // Only histories need carrying: keep those pairs, in place, and free everything derived from the old
        // list before the new one exists (this is the peak of the memory a run needs).
        let mut kept = std::mem::take(&mut self.pairs);
        if self.row_start.len() == n + 1 {
            kept.retain(|p| p.shear != DVec3::ZERO);
            kept.shrink_to_fit();
        } else {
            kept = Vec::new();
        }
        self.out = Vec::new();
        self.slot = Vec::new();
        self.owner = Vec::new();
        self.ends = Vec::new();
        let list = pairs_within(pos, radius, self.skin);
        let mut pairs = Vec::with_capacity(list.len());
        let mut k = 0;
        for i in 0..n {
            for &j in list.row(i) {
                let key = (i as u32, j);
                while k < kept.len() && (kept[k].i, kept[k].j) < key {
                    k += 1;
                }
                let old = kept.get(k).filter(|o| (o.i, o.j) == key);
                pairs.push(PairState {
                    i: i as u32,
                    j,
                    shear: old.map_or(DVec3::ZERO, |o| o.shear),
                    normal: old.map_or(DVec3::ZERO, |o| o.normal),
                });
            }
        }
        drop(kept);
        self.pairs = pairs;
        self.row_start = list.starts;
        drop(list.partners);
        self.ref_pos.clear();
        self.ref_pos.extend_from_slice(pos);
        self.index(n);
    }

    /// Rebuild the derived arrays (after a rebuild, a restart from a checkpoint, or an edit of `pairs`).
    pub fn index(&mut self, n: usize) {
        assert!(
            n < TOUCHED as usize,
            "too many particles for 31-bit indices"
        );
        self.out.clear();
        self.out.resize(self.pairs.len(), PairOut::default());
        self.rows.clear();
        self.rows.resize(n, RowSum::default());
        let mut counts = vec![0u32; n + 1];
        for p in &self.pairs {
            assert!(
                p.i < p.j && (p.j as usize) < n,
                "pair ({}, {}) of {n} particles",
                p.i,
                p.j
            );
            counts[p.j as usize + 1] += 1;
        }
        for k in 0..n {
            counts[k + 1] += counts[k];
        }
        let mut fill = counts.clone();
        self.slot.clear();
        self.slot.extend(self.pairs.iter().map(|p| {
            let s = &mut fill[p.j as usize];
            *s += 1;
            *s - 1
        }));
        self.ends.clear();
        self.ends.extend(self.pairs.iter().map(|p| {
            let held = p.shear != DVec3::ZERO || p.normal != DVec3::ZERO;
            [p.i, p.j | if held { TOUCHED } else { 0 }]
        }));
        self.first_row.clear();
        self.first_row.resize(n.div_ceil(PARTICLE_CHUNK), u32::MAX);
        for p in &self.pairs {
            let r = &mut self.first_row[p.j as usize / PARTICLE_CHUNK];
            *r = (*r).min(p.i);
        }
        self.owner.clear();
        self.owner.resize(self.pairs.len(), 0);
        for j in 0..n {
            self.owner[counts[j] as usize..counts[j + 1] as usize].fill(j as u32);
        }
        self.incoming_start = counts;
    }

    /// True when the rows and the gather index are built for `n` particles and the current pairs.
    pub fn is_indexed(&self, n: usize) -> bool {
        let m = self.pairs.len();
        self.row_start.len() == n + 1
            && self.incoming_start.len() == n + 1
            && self.rows.len() == n
            && self.out.len() == m
            && self.slot.len() == m
            && self.owner.len() == m
            && self.ends.len() == m
            && self.first_row.len() == n.div_ceil(PARTICLE_CHUNK)
    }

    /// The arrays a step works on.
    pub(crate) fn step_arrays(&mut self) -> StepArrays<'_> {
        let m = self.pairs.len();
        StepArrays {
            row_start: &self.row_start,
            pairs: &mut self.pairs,
            ends: &mut self.ends[..m],
            slot: &self.slot[..m],
            out: &mut self.out[..m],
            rows: &mut self.rows,
            owner: &self.owner[..m],
            incoming_start: &self.incoming_start,
            first_row: &self.first_row,
            ref_pos: &self.ref_pos,
        }
    }
}

/// Borrowed pieces of `Contacts` for a step: the pair pass's (row starts, pairs, ends, slots, outputs, row
/// sums) and the gather's (owners, incoming starts, first rows, reference positions).
pub(crate) struct StepArrays<'a> {
    pub row_start: &'a [u32],
    pub pairs: &'a mut [PairState],
    pub ends: &'a mut [[u32; 2]],
    pub slot: &'a [u32],
    pub out: &'a mut [PairOut],
    pub rows: &'a mut [RowSum],
    pub owner: &'a [u32],
    pub incoming_start: &'a [u32],
    pub first_row: &'a [u32],
    pub ref_pos: &'a [DVec3],
}
