//! Verlet pair list with the tangential history of each contact (SPEC 2.2, 2.5). Pairs are stored by row
//! (i ascending, then j ascending). The history is keyed by the pair (i, j): it survives rebuilds and
//! checkpoints and is dropped when the contact opens.

use crate::geometry::pairs_within;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Persistent state of one Verlet pair i < j.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairState {
    pub i: u32,
    pub j: u32,
    /// Tangential spring force on j (on i it is the opposite), perpendicular to `normal`; zero when open.
    pub shear: DVec3,
    /// Contact normal (i → j) at the step that last updated `shear`.
    pub normal: DVec3,
}

/// What the pair pass leaves for particle j in the gather pass of the same step (not part of the state).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairOut {
    /// Total contact force on j (N); meaningful only when `half_overlap > 0`.
    pub force: DVec3,
    /// Contact torque on j (N·m); meaningful only in contact.
    pub torque_j: DVec3,
    /// δ/2, with δ the overlap; 0 when not in contact.
    pub half_overlap: f64,
}

/// What the pair pass sums for particle i over its own row (partners j > i, ascending).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RowSum {
    pub force: DVec3,
    pub torque: DVec3,
    /// Σ |f_c| over the row's contacts and their number (monitor steps only).
    pub contact_force: f64,
    pub contacts: u32,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Contacts {
    pub pairs: Vec<PairState>,
    /// Row starts into `pairs`, one per particle plus one.
    pub row_start: Vec<u32>,
    /// Positions at the last build: a rebuild is due when one has moved more than skin/2.
    pub ref_pos: Vec<DVec3>,
    /// Verlet skin (m).
    pub skin: f64,
    #[serde(skip)]
    pub out: Vec<PairOut>,
    #[serde(skip)]
    pub rows: Vec<RowSum>,
    /// For each particle, the indices of the pairs in which it is j, by ascending i (transpose of rows).
    #[serde(skip)]
    pub incoming_start: Vec<u32>,
    #[serde(skip)]
    pub incoming: Vec<u32>,
}

impl Contacts {
    pub fn new(skin: f64) -> Self {
        Self {
            skin,
            ..Default::default()
        }
    }

    /// Rebuild the pair list at the current positions, carrying every existing history over.
    pub fn rebuild(&mut self, pos: &[DVec3], radius: &[f64]) {
        let n = pos.len();
        // Only open-contact histories need carrying: keep those, free the old list before the new one exists.
        let kept: Vec<PairState> = if self.row_start.len() == n + 1 {
            self.pairs
                .iter()
                .filter(|p| p.shear != DVec3::ZERO)
                .copied()
                .collect()
        } else {
            Vec::new()
        };
        self.pairs = Vec::new();
        self.out = Vec::new();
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
        self.ref_pos.clear();
        self.ref_pos.extend_from_slice(pos);
        self.index(n);
    }

    /// Rebuild the derived arrays (after a rebuild or a restart from a checkpoint).
    pub fn index(&mut self, n: usize) {
        self.out.clear();
        self.out.resize(self.pairs.len(), PairOut::default());
        self.rows.clear();
        self.rows.resize(n, RowSum::default());
        let mut counts = vec![0u32; n + 1];
        for p in &self.pairs {
            counts[p.j as usize + 1] += 1;
        }
        for k in 0..n {
            counts[k + 1] += counts[k];
        }
        let mut fill = counts.clone();
        self.incoming.clear();
        self.incoming.resize(self.pairs.len(), 0);
        for (idx, p) in self.pairs.iter().enumerate() {
            let slot = &mut fill[p.j as usize];
            self.incoming[*slot as usize] = idx as u32;
            *slot += 1;
        }
        self.incoming_start = counts;
    }

    pub fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.row_start[i] as usize..self.row_start[i + 1] as usize
    }

    pub fn incoming(&self, j: usize) -> &[u32] {
        &self.incoming[self.incoming_start[j] as usize..self.incoming_start[j + 1] as usize]
    }

    pub fn is_indexed(&self, n: usize) -> bool {
        self.row_start.len() == n + 1 && self.out.len() == self.pairs.len() && self.rows.len() == n
    }
}
