//! Coordination numbers (model.md §6) on hand-built networks and on the reference packing, and the
//! fabric tensor.

use glam::DVec3;
use unsatdem::analysis::{coordination, fabric};
use unsatdem::geometry::{Aabb, pairs_within, read_packing};
use unsatdem::snapshot::{ContactRecord, Snapshot, WallContactRecord};

fn contact(i: u32, j: u32, branch: DVec3) -> ContactRecord {
    ContactRecord {
        i,
        j,
        branch,
        overlap: 1e-8,
        force: branch.normalize() * 1e-6,
        f_n: 1e-6,
        f_t: DVec3::ZERO,
    }
}

fn wall(p: u32, w: u8) -> WallContactRecord {
    WallContactRecord {
        particle: p,
        wall: w,
        point: DVec3::ZERO,
        force: DVec3::X * 1e-6,
        overlap: 1e-8,
    }
}

#[test]
fn rattlers_are_peeled_repeatedly() {
    // A triangle 0-1-2 (each with 2 contacts) plus a chain 2-3-4 and an isolated particle 5.
    // Peeling: 4 (1 contact) goes, then 3 (left with 1), then nothing: the triangle stays.
    let mut s = Snapshot {
        positions: vec![DVec3::ZERO; 6],
        radii: vec![1e-5; 6],
        ..Default::default()
    };
    s.contacts = vec![
        contact(0, 1, DVec3::X),
        contact(0, 2, DVec3::Y),
        contact(1, 2, DVec3::Z),
        contact(2, 3, DVec3::X),
        contact(3, 4, DVec3::X),
    ];
    let c = coordination(&s);
    assert_eq!((c.n_contacts, c.n_wall_contacts), (5, 0));
    assert!((c.z - 10.0 / 6.0).abs() < 1e-12);
    assert!((c.z_m - 2.0).abs() < 1e-12, "Z_m = 2·3/3, got {}", c.z_m);
    assert_eq!(c.z_m, c.z_m_inter);
    assert!((c.rattler_fraction - 0.5).abs() < 1e-12);

    // A wall contact keeps particle 4 (1 contact + 1 wall = 2) and so 3 as well.
    s.wall_contacts = vec![wall(4, 0)];
    let c = coordination(&s);
    assert!((c.z_w - 11.0 / 6.0).abs() < 1e-12);
    // Left: 0..4 with 5 contacts and 1 wall contact.
    assert!((c.z_m - 11.0 / 5.0).abs() < 1e-12, "got {}", c.z_m);
    assert!((c.z_m_inter - 10.0 / 5.0).abs() < 1e-12);
    assert!((c.rattler_fraction - 1.0 / 6.0).abs() < 1e-12);
}

#[test]
fn fabric_of_axis_aligned_normals() {
    let mut s = Snapshot {
        positions: vec![DVec3::ZERO; 4],
        radii: vec![1e-5; 4],
        ..Default::default()
    };
    s.contacts = vec![
        contact(0, 1, DVec3::Y),
        contact(1, 2, -DVec3::Y * 2.0),
        contact(2, 3, DVec3::X),
    ];
    let f = fabric(&s, 1);
    assert_eq!(f.n, 3);
    assert!((f.tensor.get(1, 1) - 2.0 / 3.0).abs() < 1e-15);
    assert!((f.tensor.get(0, 0) - 1.0 / 3.0).abs() < 1e-15);
    assert!((f.tensor.trace() - 1.0).abs() < 1e-15);
    assert!((f.deviator.trace()).abs() < 1e-15);
    assert!((f.axial_minus_lateral - (2.0 / 3.0 - 1.0 / 6.0)).abs() < 1e-15);
}

/// The reference packing's geometric contacts (δ > 0) and wall overlaps.
fn reference_snapshot() -> Snapshot {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/analysis/packing10k.csv");
    let p = read_packing(&path).expect("reference packing");
    let l = 5.018903882e-4;
    let bounds = Aabb::new(DVec3::ZERO, DVec3::splat(l));
    let (x, r) = (&p.centres, &p.radii);
    let pairs = pairs_within(x, r, 0.0);
    let mut contacts = Vec::new();
    for (i, j) in pairs.iter() {
        let b = x[j] - x[i];
        let overlap = r[i] + r[j] - b.length();
        if overlap > 0.0 {
            contacts.push(ContactRecord {
                i: i as u32,
                j: j as u32,
                branch: b,
                overlap,
                force: b.normalize() * overlap,
                f_n: overlap,
                f_t: DVec3::ZERO,
            });
        }
    }
    let mut walls = Vec::new();
    for (k, (c, &rad)) in x.iter().zip(r).enumerate() {
        for a in 0..3 {
            for (upper, gap) in [(false, c[a]), (true, l - c[a])] {
                if rad - gap > 0.0 {
                    let mut w = wall(k as u32, (2 * a + usize::from(upper)) as u8);
                    w.overlap = rad - gap;
                    walls.push(w);
                }
            }
        }
    }
    Snapshot {
        bounds,
        positions: x.clone(),
        radii: r.clone(),
        contacts,
        wall_contacts: walls,
        ..Default::default()
    }
}

#[test]
fn reference_packing_coordination_numbers() {
    let s = reference_snapshot();
    let c = coordination(&s);
    assert_eq!(c.n_particles, 10_000);
    eprintln!(
        "reference packing: Z = {:.4}, Z_w = {:.4}, Z_m = {:.4} (inter-particle only {:.4}), rattlers = {:.4}",
        c.z, c.z_w, c.z_m, c.z_m_inter, c.rattler_fraction
    );
    // model.md §6 quotes 4.11, 4.30 and ≈ 5.2 to the digits given.
    assert!((c.z - 4.11).abs() < 0.005, "Z = {}", c.z);
    assert!((c.z_w - 4.30).abs() < 0.005, "Z_w = {}", c.z_w);
    assert!((c.z_m - 5.2).abs() < 0.05, "Z_m = {}", c.z_m);
}
