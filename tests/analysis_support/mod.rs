//! Hand-built states in exact static equilibrium, for the stress checks of model.md §6 / 8.
#![allow(dead_code)]

use glam::DVec3;
use unsatdem::geometry::Aabb;
use unsatdem::snapshot::{ContactRecord, Snapshot, WallContactRecord};

pub const K: f64 = 1.5e8 * 10e-6; // k_r·R* for R = 20 µm spheres of equal size (N/m)

/// Axis unit vector.
pub fn e(a: usize) -> DVec3 {
    DVec3::from_array(std::array::from_fn(|k| f64::from(u8::from(k == a))))
}

/// Wall stresses (force / current face area) from the wall contacts, as the DEM reports them.
pub fn wall_stresses(snap: &Snapshot) -> [f64; 6] {
    let s = snap.bounds.size().to_array();
    let mut ws = [0.0; 6];
    for w in &snap.wall_contacts {
        let a = (w.wall / 2) as usize;
        let area = s[(a + 1) % 3] * s[(a + 2) % 3];
        ws[w.wall as usize] += w.force.length() / area;
    }
    ws
}

/// Total force on every particle from contacts and walls (not capillary).
pub fn contact_resultants(snap: &Snapshot) -> Vec<DVec3> {
    let mut f = vec![DVec3::ZERO; snap.positions.len()];
    for c in &snap.contacts {
        f[c.j as usize] += c.force;
        f[c.i as usize] -= c.force;
    }
    for w in &snap.wall_contacts {
        f[w.particle as usize] -= w.force;
    }
    f
}

/// Moment about each centre of the contact and wall forces, with contact points at R − δ/2.
pub fn contact_moments(snap: &Snapshot) -> Vec<DVec3> {
    let mut m = vec![DVec3::ZERO; snap.positions.len()];
    for c in &snap.contacts {
        let n = c.branch.normalize();
        let (ri, rj) = (snap.radii[c.i as usize], snap.radii[c.j as usize]);
        m[c.i as usize] += ((ri - 0.5 * c.overlap) * n).cross(-c.force);
        m[c.j as usize] += (-(rj - 0.5 * c.overlap) * n).cross(c.force);
    }
    for w in &snap.wall_contacts {
        let x = snap.positions[w.particle as usize];
        m[w.particle as usize] += (w.point - x).cross(-w.force);
    }
    m
}

/// A simple cubic lattice of n[a] spheres of radius r along each axis, centre spacing d[a] < 2r,
/// between six walls. Every contact along axis a carries the normal force K·(2r − d[a]); every
/// bridge between lattice neighbours along a pulls with `pull[a]` (capillary forces), so the end
/// particles of each chain get a net inward capillary force pull[a] and the walls carry
/// K·(2r − d[a]) − pull[a]. Exact force and moment equilibrium on every particle.
pub fn cubic_lattice(n: [usize; 3], r: f64, d: [f64; 3], pull: [f64; 3], suction: f64) -> Snapshot {
    let idx = |i: [usize; 3]| (i[0] * n[1] + i[1]) * n[2] + i[2];
    let total = n[0] * n[1] * n[2];
    let mut positions = vec![DVec3::ZERO; total];
    let f_contact: [f64; 3] = std::array::from_fn(|a| K * (2.0 * r - d[a]));
    let f_wall: [f64; 3] = std::array::from_fn(|a| f_contact[a] - pull[a]);
    // Wall springs are K_n = k_r·2R (model.md §2.3): twice the pair stiffness for equal spheres.
    let wall_overlap: [f64; 3] = std::array::from_fn(|a| f_wall[a] / (2.0 * K));
    let lo = DVec3::ZERO;
    let size: [f64; 3] =
        std::array::from_fn(|a| (n[a] - 1) as f64 * d[a] + 2.0 * (r - wall_overlap[a]));
    let bounds = Aabb::new(lo, DVec3::from_array(size));
    let mut cap = vec![DVec3::ZERO; total];
    let mut contacts = Vec::new();
    let mut walls = Vec::new();
    for i0 in 0..n[0] {
        for i1 in 0..n[1] {
            for i2 in 0..n[2] {
                let i = [i0, i1, i2];
                let p = idx(i);
                positions[p] = DVec3::from_array(std::array::from_fn(|a| {
                    r - wall_overlap[a] + i[a] as f64 * d[a]
                }));
                for a in 0..3 {
                    if i[a] + 1 < n[a] {
                        let mut j = i;
                        j[a] += 1;
                        let branch = d[a] * e(a);
                        contacts.push(ContactRecord {
                            i: p as u32,
                            j: idx(j) as u32,
                            branch,
                            overlap: 2.0 * r - d[a],
                            force: f_contact[a] * e(a),
                            f_n: f_contact[a],
                            f_t: DVec3::ZERO,
                        });
                    }
                    if n[a] > 1 && (i[a] == 0 || i[a] + 1 == n[a]) {
                        let upper = i[a] + 1 == n[a];
                        let sign = if upper { 1.0 } else { -1.0 };
                        cap[p] -= sign * pull[a] * e(a);
                        let mut point = DVec3::ZERO; // filled below, once positions are known
                        point[a] = if upper { size[a] } else { 0.0 };
                        walls.push((p, a, upper, point, sign * f_wall[a] * e(a), wall_overlap[a]));
                    }
                }
            }
        }
    }
    let wall_contacts = walls
        .into_iter()
        .map(|(p, a, upper, mut point, force, overlap)| {
            let x = positions[p];
            for b in (0..3).filter(|&b| b != a) {
                point[b] = x[b];
            }
            WallContactRecord {
                particle: p as u32,
                wall: (2 * a + usize::from(upper)) as u8,
                point,
                force,
                overlap,
            }
        })
        .collect();
    let mut snap = Snapshot {
        bounds,
        loading_axis: 1,
        radii: vec![r; total],
        velocities: vec![DVec3::ZERO; total],
        angular_velocities: vec![DVec3::ZERO; total],
        displacements: vec![DVec3::ZERO; total],
        capillary_forces: cap,
        positions,
        contacts,
        wall_contacts,
        suction,
        ..Default::default()
    };
    snap.wall_stress = wall_stresses(&snap);
    snap
}

/// A 2×2×2 cube of spheres between six walls whose x- and y-contacts also carry tangential forces
/// T (a "shear" pattern: force (F, T, 0) on x-contacts, (T, F, 0) on y-contacts), so the contact
/// stress has off-diagonal terms. Every particle's moment vanishes by construction; each particle's
/// remaining force imbalance is taken up by its capillary force, so the state is in exact force and
/// moment equilibrium.
pub fn sheared_cube(r: f64, d: f64, f_n: f64, t: f64, f_wall: f64, suction: f64) -> Snapshot {
    let mut s = cubic_lattice([2, 2, 2], r, [d; 3], [0.0; 3], suction);
    for c in &mut s.contacts {
        let a = c.branch.abs().max_position();
        let (normal, tangential) = match a {
            0 => (f_n * e(0), t * e(1)),
            1 => (f_n * e(1), t * e(0)),
            _ => (f_n * e(2), DVec3::ZERO),
        };
        c.force = normal + tangential;
        c.f_n = f_n;
        c.f_t = tangential;
    }
    for w in &mut s.wall_contacts {
        w.force = f_wall * w.force.normalize();
    }
    s.wall_stress = wall_stresses(&s);
    let res = contact_resultants(&s);
    s.capillary_forces = res.iter().map(|f| -*f).collect();
    s
}

/// The 3×3×3 unsaturated lattice with a capillary result: a bridge between every pair of lattice
/// neighbours (one ruptured, one toroidal, the rest hemisphere), interface data per particle, and
/// non-zero velocities and displacements so every VTK array carries data.
pub fn wetted_lattice() -> Snapshot {
    use unsatdem::capillary::{Bridge, BridgeModel, CapillaryResult, ParticleInterface};
    let r = 20e-6;
    let mut s = cubic_lattice([3, 3, 3], r, [39.9e-6; 3], [5e-6, 4e-6, 6e-6], 40e3);
    let n = s.positions.len();
    s.step = 1200;
    s.time = 7.1e-3;
    for k in 0..n {
        let t = k as f64;
        s.velocities[k] = DVec3::new(1e-4 * t, -2e-5, 3e-6);
        s.displacements[k] = DVec3::new(0.0, -1e-7 * t, 0.0);
        s.angular_velocities[k] = DVec3::new(0.0, 0.0, 0.1 * t);
    }
    let mut bridges = Vec::new();
    let mut caps = vec![0u32; n];
    for (k, c) in s.contacts.iter().enumerate() {
        let model = match k {
            0 => BridgeModel::Ruptured,
            1 => BridgeModel::Toroidal,
            _ => BridgeModel::Hemisphere,
        };
        if model != BridgeModel::Ruptured {
            caps[c.i as usize] += 1;
            caps[c.j as usize] += 1;
        }
        bridges.push(Bridge {
            i: c.i,
            j: c.j,
            gap: -c.overlap,
            isolated: model == BridgeModel::Toroidal,
            model,
            theta_i: 0.5 + 0.01 * k as f64,
            theta_j: 0.52,
            r1: 3.6e-6,
            r2: 4e-6,
            volume: None,
        });
    }
    let particles = (0..n)
        .map(|p| ParticleInterface {
            force: s.capillary_forces[p],
            area: 0.1 * caps[p] as f64 * 4.0 * std::f64::consts::PI * r * r,
            n_caps: caps[p],
            fully_wetted: p == 13,
            ..Default::default()
        })
        .collect();
    s.capillary = Some(CapillaryResult { particles, bridges });
    s
}
