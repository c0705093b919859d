//! Coordination numbers of model.md §6: Z (inter-particle contacts), Z_w (walls counted) and the mechanical
//! Z_m after removing rattlers.

use crate::snapshot::Snapshot;
use serde::{Deserialize, Serialize};

/// Contact counts and coordination numbers of a snapshot (model.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Coordination {
    /// Number of particles.
    pub n_particles: usize,
    /// Inter-particle contacts with δ > 0.
    pub n_contacts: usize,
    /// Particle–wall contacts with δ > 0.
    pub n_wall_contacts: usize,
    /// Z = 2·N_c/N_p.
    pub z: f64,
    /// Z_w = (2·N_c + N_w)/N_p.
    pub z_w: f64,
    /// Mechanical coordination number (2·N_c′ + N_w′)/N_p′ over the particles left after repeatedly
    /// removing those with fewer than 2 contacts (walls count, in the removal and in the number).
    /// Counting the walls is what reproduces model.md §6's reference value (≈ 5.2 on the reference
    /// packing; the inter-particle-only form below gives 4.94 there).
    pub z_m: f64,
    /// 2·N_c′/N_p′ over the same particles (wall contacts left out of the number).
    pub z_m_inter: f64,
    /// Particles removed for Z_m over N_p.
    pub rattler_fraction: f64,
}

/// Contacts per particle: (inter-particle with δ > 0, wall).
pub fn contact_counts(snap: &Snapshot) -> (Vec<u32>, Vec<u32>) {
    let n = snap.positions.len();
    let mut inter = vec![0u32; n];
    let mut wall = vec![0u32; n];
    for c in snap.contacts.iter().filter(|c| c.overlap > 0.0) {
        inter[c.i as usize] += 1;
        inter[c.j as usize] += 1;
    }
    for w in snap.wall_contacts.iter().filter(|w| w.overlap > 0.0) {
        wall[w.particle as usize] += 1;
    }
    (inter, wall)
}

/// The coordination numbers of `snap`.
pub fn coordination(snap: &Snapshot) -> Coordination {
    let n = snap.positions.len();
    let active: Vec<(usize, usize)> = snap
        .contacts
        .iter()
        .filter(|c| c.overlap > 0.0)
        .map(|c| (c.i as usize, c.j as usize))
        .collect();
    let (inter, wall) = contact_counts(snap);
    let n_c = active.len();
    let n_w: usize = wall.iter().map(|&w| w as usize).sum();

    // Adjacency in CSR form for the peeling of rattlers.
    let mut start = vec![0usize; n + 1];
    for (k, &d) in inter.iter().enumerate() {
        start[k + 1] = start[k] + d as usize;
    }
    let mut fill = start.clone();
    let mut adj = vec![0usize; 2 * n_c];
    for &(i, j) in &active {
        adj[fill[i]] = j;
        fill[i] += 1;
        adj[fill[j]] = i;
        fill[j] += 1;
    }
    let mut degree: Vec<u32> = inter.iter().zip(&wall).map(|(a, b)| a + b).collect();
    let mut removed = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|&p| degree[p] < 2).collect();
    for &p in &stack {
        removed[p] = true;
    }
    while let Some(p) = stack.pop() {
        for &q in &adj[start[p]..start[p + 1]] {
            if removed[q] {
                continue;
            }
            degree[q] -= 1;
            if degree[q] < 2 {
                removed[q] = true;
                stack.push(q);
            }
        }
    }
    let inter_left = active
        .iter()
        .filter(|&&(i, j)| !removed[i] && !removed[j])
        .count();
    let walls_left: usize = (0..n)
        .filter(|&p| !removed[p])
        .map(|p| wall[p] as usize)
        .sum();
    let n_left = removed.iter().filter(|r| !**r).count();
    let ratio = |num: f64, den: usize| if den > 0 { num / den as f64 } else { 0.0 };
    Coordination {
        n_particles: n,
        n_contacts: n_c,
        n_wall_contacts: n_w,
        z: ratio(2.0 * n_c as f64, n),
        z_w: ratio((2 * n_c + n_w) as f64, n),
        z_m: ratio((2 * inter_left + walls_left) as f64, n_left),
        z_m_inter: ratio(2.0 * inter_left as f64, n_left),
        rattler_fraction: ratio((n - n_left) as f64, n),
    }
}
