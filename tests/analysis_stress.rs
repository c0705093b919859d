//! model.md §6 stress tensors: a hand computation, and the balance wall = contact (+ capillary) on states
//! in exact equilibrium by construction (model.md §8: within 2 %; here exact up to round-off).

mod analysis_support;

use analysis_support::*;
use glam::DVec3;
use proptest::prelude::*;
use unsatdem::analysis::stress::{capillary_stress, contact_stress, wall_contact_stress};
use unsatdem::analysis::{AnalysisOptions, Tensor3, analyse};
use unsatdem::geometry::Aabb;
use unsatdem::snapshot::{ContactRecord, Snapshot, WallContactRecord};

fn close(a: &Tensor3, b: &Tensor3, tol: f64) -> bool {
    a.sub(b).max_abs() <= tol * a.max_abs().max(b.max_abs())
}

#[test]
fn hand_built_contacts_match_the_hand_computation() {
    // Box 100 µm cube: V = 1e-12 m³.
    let mut s = Snapshot {
        bounds: Aabb::new(DVec3::ZERO, DVec3::splat(1e-4)),
        positions: vec![
            DVec3::new(3e-5, 5e-5, 5e-5),
            DVec3::new(5e-5, 5e-5, 5e-5),
            DVec3::new(5e-5, 5e-5, 8e-5),
            DVec3::new(5e-5, 5e-5, 9e-5),
        ],
        radii: vec![1.1e-5; 4],
        capillary_forces: vec![DVec3::ZERO; 4],
        ..Default::default()
    };
    let rec = |i, j, branch: DVec3, force: DVec3| ContactRecord {
        i,
        j,
        branch,
        overlap: 1e-7,
        force,
        f_n: force.dot(branch.normalize()),
        f_t: force - force.dot(branch.normalize()) * branch.normalize(),
    };
    s.contacts = vec![
        // branch (20, 0, 0) µm, force (1, 0.2, 0) mN.
        rec(
            0,
            1,
            DVec3::new(2e-5, 0.0, 0.0),
            DVec3::new(1e-3, 2e-4, 0.0),
        ),
        // branch (0, 0, 30) µm, force (0, 0, 0.5) mN.
        rec(1, 2, DVec3::new(0.0, 0.0, 3e-5), DVec3::new(0.0, 0.0, 5e-4)),
    ];
    // Particle 3 presses on the z+ wall at 100 µm with 2 mN: ℓ = (0, 0, 10) µm.
    s.wall_contacts = vec![WallContactRecord {
        particle: 3,
        wall: 5,
        point: DVec3::new(5e-5, 5e-5, 1e-4),
        force: DVec3::new(0.0, 0.0, 2e-3),
        overlap: 1e-6,
    }];
    let (all, inter) = contact_stress(&s);
    // By hand: σ_xx = 1e-3·2e-5/1e-12 = 2e4; σ_yx = 2e-4·2e-5/1e-12 = 4e3;
    // σ_zz = (5e-4·3e-5 + 2e-3·1e-5)/1e-12 = 1.5e4 + 2e4.
    let want_inter = Tensor3([[2e4, 0.0, 0.0], [4e3, 0.0, 0.0], [0.0, 0.0, 1.5e4]]);
    let want_all = Tensor3([[2e4, 0.0, 0.0], [4e3, 0.0, 0.0], [0.0, 0.0, 3.5e4]]);
    assert!(close(&inter, &want_inter, 1e-12), "{inter:?}");
    assert!(close(&all, &want_all, 1e-12), "{all:?}");
    let a = analyse(&s, &AnalysisOptions::default());
    assert!((a.stress.contact.mean - 5.5e4 / 3.0).abs() < 1e-8);
    assert!(
        a.stress.chi.is_none() && a.stress.chi_cap.is_none(),
        "χ is empty at s = 0"
    );
}

#[test]
fn dry_lattice_wall_stress_equals_contact_stress() {
    let r = 20e-6;
    let s = cubic_lattice([5, 6, 7], r, [39.9e-6, 39.8e-6, 39.95e-6], [0.0; 3], 0.0);
    for (k, f) in contact_resultants(&s).iter().enumerate() {
        assert!(f.length() < 1e-15, "particle {k} not in equilibrium: {f}");
    }
    let a = analyse(&s, &AnalysisOptions::default());
    let st = &a.stress;
    let wall = st.wall.tensor;
    for k in 0..3 {
        let (w, c) = (wall.get(k, k), st.contact.tensor.get(k, k));
        // model.md §8: within 2 %; the construction is exact, so round-off only.
        assert!(
            (w - c).abs() <= 1e-12 * w,
            "axis {k}: wall {w} vs contact {c}"
        );
    }
    assert!(st.balance_relative.unwrap() < 1e-12);
    assert!(close(
        &st.contact.tensor,
        &st.contact.tensor.transpose(),
        1e-14
    ));
    // The inter-particle sum alone falls short along every axis (model.md §6): (n−1)·d/L of the wall stress.
    for (a_, (n, d)) in [(5usize, 39.9e-6), (6, 39.8e-6), (7, 39.95e-6)]
        .into_iter()
        .enumerate()
    {
        let l = s.bounds.size()[a_];
        let want = wall.get(a_, a_) * (n as f64 - 1.0) * d / l;
        let got = st.inter_particle.tensor.get(a_, a_);
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "axis {a_}: {got} vs {want}"
        );
    }
}

#[test]
fn unsaturated_lattice_wall_equals_contact_plus_capillary() {
    let r = 20e-6;
    let suction = 50e3;
    // Bridge pulls of the order of 2π·γ·R (≈ 9 µN at R = 20 µm).
    let pull = [9e-6, 7e-6, 8e-6];
    let s = cubic_lattice([6, 5, 4], r, [39.9e-6, 39.85e-6, 39.8e-6], pull, suction);
    let res = contact_resultants(&s);
    for (k, (f, c)) in res.iter().zip(&s.capillary_forces).enumerate() {
        assert!(
            (*f + *c).length() < 1e-15,
            "particle {k} not in equilibrium"
        );
    }
    let a = analyse(&s, &AnalysisOptions::default());
    let st = &a.stress;
    let sum = st.contact.tensor.add(&st.capillary.symmetric.tensor);
    for k in 0..3 {
        let (w, c) = (st.wall.tensor.get(k, k), sum.get(k, k));
        assert!(
            (w - c).abs() <= 1e-12 * w,
            "axis {k}: wall {w} vs contact+capillary {c}"
        );
        // The capillary forces matter: the contact stress alone exceeds the wall stress.
        assert!(st.contact.tensor.get(k, k) > 1.01 * w);
    }
    assert!(st.balance_relative.unwrap() < 1e-12);
    let (chi, chi_cap) = (st.chi.unwrap(), st.chi_cap.unwrap());
    assert!(chi > 0.0);
    assert!(
        (chi - chi_cap).abs() < 1e-12 * chi,
        "χ {chi} vs χ_cap {chi_cap}"
    );
    // The lattice's capillary forces cancel in sum and moment (symmetric about the centre).
    assert!(st.capillary.net_force.length() < 1e-18);
    assert!(st.capillary.net_moment.length() < 1e-22);
    assert!(st.capillary.tensor.antisymmetric().max_abs() < 1e-9);
}

#[test]
fn sheared_cube_is_symmetric_and_balanced() {
    let r = 20e-6;
    let s = sheared_cube(r, 39.9e-6, 2e-5, 6e-6, 1.2e-5, 30e3);
    for (k, m) in contact_moments(&s).iter().enumerate() {
        assert!(m.length() < 1e-25, "particle {k}: moment {m}");
    }
    let a = analyse(&s, &AnalysisOptions::default());
    let st = &a.stress;
    let c = st.contact.tensor;
    assert!(
        c.get(0, 1).abs() > 0.1 * c.get(0, 0),
        "tangential forces give shear stress"
    );
    assert!(
        close(&c, &c.transpose(), 1e-12),
        "σ^c symmetric at equilibrium: {c:?}"
    );
    let sum = c.add(&st.capillary.symmetric.tensor);
    assert!(
        close(&st.wall.tensor, &sum, 1e-12),
        "{:?} vs {sum:?}",
        st.wall.tensor
    );
    assert!((st.chi.unwrap() - st.chi_cap.unwrap()).abs() < 1e-9);
}

/// A random state: particles anywhere in the box, random contact and wall forces (wall forces
/// normal, pushing outwards), capillary forces that balance each particle. Force balance gives
/// (1/V)·Σ_w f ⊗ (c − x0) = σ^c + σ^cap exactly (model.md §6), with no symmetry assumed.
fn random_state(seed: u64, n: usize) -> Snapshot {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let size = DVec3::new(1e-4, 1.2e-4, 0.9e-4);
    let positions: Vec<DVec3> = (0..n)
        .map(|_| DVec3::new(rng.random(), rng.random(), rng.random()) * size)
        .collect();
    let mut s = Snapshot {
        bounds: Aabb::new(DVec3::ZERO, size),
        radii: vec![1e-5; n],
        positions: positions.clone(),
        suction: 20e3,
        ..Default::default()
    };
    for i in 0..n {
        for _ in 0..3 {
            let j = rng.random_range(0..n);
            if j <= i {
                continue;
            }
            let f = DVec3::new(rng.random(), rng.random(), rng.random()) * 1e-5 - 3e-6;
            s.contacts.push(ContactRecord {
                i: i as u32,
                j: j as u32,
                branch: positions[j] - positions[i],
                overlap: 1e-7,
                force: f,
                f_n: 0.0,
                f_t: DVec3::ZERO,
            });
        }
        if rng.random_bool(0.3) {
            let wall: u8 = rng.random_range(0..6);
            let a = (wall / 2) as usize;
            let upper = wall % 2 == 1;
            let mut point = positions[i];
            point[a] = if upper { size[a] } else { 0.0 };
            let sign = if upper { 1.0 } else { -1.0 };
            s.wall_contacts.push(WallContactRecord {
                particle: i as u32,
                wall,
                point,
                force: sign * rng.random_range(1e-6..1e-5) * e(a),
                overlap: 1e-7,
            });
        }
    }
    s.capillary_forces = contact_resultants(&s).iter().map(|f| -*f).collect();
    s.wall_stress = wall_stresses(&s);
    s
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn balance_identity_holds_for_any_force_equilibrium(seed in 0u64..1_000_000, n in 2usize..60) {
        let s = random_state(seed, n);
        let (all, _) = contact_stress(&s);
        let cap = capillary_stress(&s);
        let walls = wall_contact_stress(&s);
        let scale = all.max_abs().max(cap.tensor.max_abs()).max(walls.max_abs());
        let diff = walls.sub(&all.add(&cap.tensor)).max_abs();
        prop_assert!(diff <= 1e-12 * scale, "diff {} scale {}", diff, scale);
        // The diagonal of the wall-contact sum is the pair-mean wall stress.
        let a = analyse(&s, &AnalysisOptions::default());
        for k in 0..3 {
            let (x, y) = (walls.get(k, k), a.stress.wall.tensor.get(k, k));
            prop_assert!((x - y).abs() <= 1e-12 * scale, "axis {}: {} vs {}", k, x, y);
        }
        // Net capillary force = minus the net wall force on the sample.
        let net_wall: DVec3 = s.wall_contacts.iter().map(|w| w.force).sum();
        prop_assert!((cap.net_force - net_wall).length() <= 1e-12 * net_wall.length().max(1e-5));
    }
}
