//! The contact network as .vtp lines: one line per inter-particle contact between the two centres,
//! then one per wall contact from the centre to the contact point on the wall.

use super::xml::{Array, PolyData};
use crate::snapshot::Snapshot;

/// Cell-data array names of contacts.vtp, in file order.
pub const CONTACT_ARRAYS: [&str; 6] = [
    "normal_force",
    "tangential_force",
    "force",
    "branch_length",
    "overlap",
    "wall",
];

/// Points: the particle centres, then one point per wall contact. Cells: inter-particle lines, then
/// wall lines (`wall` = 1 + wall id for those, 0 otherwise).
pub fn contacts_polydata(snap: &Snapshot) -> PolyData {
    let n = snap.positions.len();
    let mut pd = PolyData {
        points: snap.positions.clone(),
        ..Default::default()
    };
    let n_cells = snap.contacts.len() + snap.wall_contacts.len();
    let mut f_n = Vec::with_capacity(n_cells);
    let mut f_t = Vec::with_capacity(n_cells);
    let mut force = Vec::with_capacity(n_cells);
    let mut length = Vec::with_capacity(n_cells);
    let mut overlap = Vec::with_capacity(n_cells);
    let mut wall = Vec::with_capacity(n_cells);
    for c in &snap.contacts {
        pd.lines.push(&[c.i as i64, c.j as i64]);
        f_n.push(c.f_n);
        f_t.push(c.f_t.length());
        force.push(c.force);
        length.push(c.branch.length());
        overlap.push(c.overlap);
        wall.push(0u8);
    }
    for (k, w) in snap.wall_contacts.iter().enumerate() {
        pd.points.push(w.point);
        pd.lines.push(&[w.particle as i64, (n + k) as i64]);
        // Walls are frictionless: the whole force is normal.
        f_n.push(w.force.length());
        f_t.push(0.0);
        force.push(w.force);
        length.push((w.point - snap.positions[w.particle as usize]).length());
        overlap.push(w.overlap);
        wall.push(1 + w.wall);
    }
    pd.cell_data = vec![
        Array::scalars_f64("normal_force", f_n),
        Array::scalars_f64("tangential_force", f_t),
        Array::vectors("force", &force),
        Array::scalars_f64("branch_length", length),
        Array::scalars_f64("overlap", overlap),
        Array::scalars_u8("wall", wall),
    ];
    pd
}
