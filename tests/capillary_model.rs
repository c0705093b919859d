//! The capillary model's public behaviour: option and input validation, the saturated state, the
//! neighbour search at low suction, the bridge policies and bitwise independence of the thread count.

use glam::DVec3;
use std::path::Path;
use unsatdem::capillary::{
    BridgeModel, CapillaryError, CapillaryModel, CapillaryOptions, LineCap, NoToroidalRoot,
    ParticleInterface, TorqueMode, capillary_candidates, hemisphere_caps, interfaces,
    lattice_interface, meniscus_radius,
};
use unsatdem::geometry::read_packing;

const GAMMA: f64 = 0.0728;

fn packing(name: &str) -> (Vec<DVec3>, Vec<f64>) {
    let p = read_packing(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/capillary")
            .join(name),
    )
    .unwrap();
    (p.centres, p.radii)
}

#[test]
fn options_are_validated() {
    let bad = |o: CapillaryOptions| CapillaryModel::new(o).unwrap_err();
    let d = CapillaryOptions::default();
    for lattice in [0, 99, 100, 4000] {
        let e = bad(CapillaryOptions { lattice, ..d });
        assert!(
            matches!(
                e,
                CapillaryError::Option {
                    field: "lattice",
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains(&lattice.to_string()));
    }
    for g in [0.0, -0.07, f64::NAN, f64::INFINITY] {
        let e = bad(CapillaryOptions {
            surface_tension: g,
            ..d
        });
        assert!(
            matches!(
                e,
                CapillaryError::Option {
                    field: "surface_tension",
                    ..
                }
            ),
            "{e}"
        );
    }
    assert!(CapillaryModel::new(CapillaryOptions { lattice: 101, ..d }).is_ok());
}

#[test]
fn inputs_are_validated() {
    let m = CapillaryModel::new(CapillaryOptions {
        lattice: 1001,
        ..Default::default()
    })
    .unwrap();
    let c = [DVec3::ZERO, DVec3::new(2e-5, 0.0, 0.0)];
    let r = [1e-5, 1e-5];
    for s in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            m.compute(&c, &r, s),
            Err(CapillaryError::Suction(_))
        ));
    }
    assert!(matches!(
        m.compute(&c, &r[..1], 5e4),
        Err(CapillaryError::LengthMismatch { .. })
    ));
    assert!(matches!(
        m.compute(&c, &[1e-5, 0.0], 5e4),
        Err(CapillaryError::Radius { index: 1, .. })
    ));
    assert!(matches!(
        m.compute(&[DVec3::ZERO, DVec3::NAN], &r, 5e4),
        Err(CapillaryError::Centre { index: 1 })
    ));
    let nested = m.compute(
        &[DVec3::ZERO, DVec3::new(1e-6, 0.0, 0.0)],
        &[1e-5, 2e-6],
        5e4,
    );
    assert!(
        matches!(nested, Err(CapillaryError::Nested { i: 0, j: 1, .. })),
        "{nested:?}"
    );
}

#[test]
fn saturated_state_has_no_caps_and_no_force() {
    let (c, r) = packing("packing400.csv");
    let m = CapillaryModel::new(Default::default()).unwrap();
    let res = m.compute(&c, &r, 0.0).unwrap();
    assert!(res.bridges.is_empty());
    assert_eq!(res.particles.len(), r.len());
    assert!(
        res.particles
            .iter()
            .all(|p| *p == ParticleInterface::default() && !p.fully_wetted)
    );
}

/// At 10 kPa the bridge cut-off 2r ≈ 29 µm exceeds the particle size; every pair with gap < 2r is found.
#[test]
fn neighbour_search_finds_every_bridge_at_low_suction() {
    let (c, r) = packing("packing400.csv");
    for s in [1e4, 5e4, 2e5] {
        let rm = meniscus_radius(s, GAMMA);
        let mut brute = Vec::new();
        for i in 0..c.len() {
            for j in i + 1..c.len() {
                let d = (c[j] - c[i]).length();
                if hemisphere_caps(r[i], r[j], d, rm).is_some() {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        let cand = capillary_candidates(&c, &r, s, GAMMA);
        let ifs = interfaces(&c, &r, s, GAMMA, NoToroidalRoot::Hemisphere).unwrap();
        let got: Vec<(u32, u32)> = ifs.bridges.iter().map(|b| (b.i, b.j)).collect();
        assert_eq!(got, brute, "s = {s}");
        assert!(cand.len() >= brute.len());
        // Caps per particle: one per bridge under the hemisphere policy, sorted by partner.
        for p in 0..c.len() {
            let partners: Vec<u32> = ifs
                .cap_bridges(p)
                .iter()
                .map(|&b| {
                    let b = &ifs.bridges[b as usize];
                    if b.i as usize == p { b.j } else { b.i }
                })
                .collect();
            assert!(partners.windows(2).all(|w| w[0] < w[1]));
            assert_eq!(
                partners.len(),
                got.iter()
                    .filter(|&&(i, j)| i as usize == p || j as usize == p)
                    .count()
            );
            assert!(
                ifs.caps(p)
                    .iter()
                    .all(|k| (k.axis.length() - 1.0).abs() < 1e-15 && k.theta > 0.0)
            );
        }
    }
}

#[test]
fn ruptured_bridges_wet_nothing_and_fallback_keeps_hemisphere_caps() {
    let (c, r) = packing("packing400.csv");
    let s = 1e5;
    let drop = interfaces(&c, &r, s, GAMMA, NoToroidalRoot::Drop).unwrap();
    let keep = interfaces(&c, &r, s, GAMMA, NoToroidalRoot::Hemisphere).unwrap();
    assert_eq!(drop.bridges.len(), keep.bridges.len());
    let ruptured = drop
        .bridges
        .iter()
        .filter(|b| b.model == BridgeModel::Ruptured)
        .count();
    assert!(
        ruptured > 0,
        "100 kPa on a dense packing has isolated bridges past their rupture gap"
    );
    for (a, b) in drop.bridges.iter().zip(&keep.bridges) {
        match a.model {
            BridgeModel::Ruptured => {
                assert_eq!(b.model, BridgeModel::HemisphereFallback);
                assert!(a.isolated && a.r1 == meniscus_radius(s, GAMMA));
            }
            m => assert_eq!(m, b.model),
        }
        if a.model == BridgeModel::Toroidal {
            assert!(a.isolated && a.r1 < meniscus_radius(s, GAMMA) / 2.0 && a.r2 > a.r1);
        }
        if a.model == BridgeModel::Hemisphere {
            assert!(!a.isolated);
        }
    }
    assert_eq!(drop.total_caps() + 2 * ruptured, keep.total_caps());
    // The model reports the caps the interfaces give.
    let m = CapillaryModel::new(Default::default()).unwrap();
    let res = m.compute(&c, &r, s).unwrap();
    assert_eq!(res.bridges, drop.bridges);
    for (p, (got, &rp)) in res.particles.iter().zip(&r).enumerate() {
        assert_eq!(got.n_caps as usize, drop.caps(p).len());
        let direct = lattice_interface(m.lattice(), drop.caps(p), rp, s, GAMMA, LineCap::Deepest);
        assert_eq!(*got, direct);
    }
}

#[test]
fn torque_mode_only_changes_what_the_dem_applies() {
    let (c, r) = packing("packing400.csv");
    let a = CapillaryModel::new(Default::default())
        .unwrap()
        .compute(&c, &r, 5e4)
        .unwrap();
    let o = CapillaryOptions {
        torque: TorqueMode::Lattice,
        ..Default::default()
    };
    let b = CapillaryModel::new(o)
        .unwrap()
        .compute(&c, &r, 5e4)
        .unwrap();
    assert_eq!(a, b);
    assert!(
        a.particles.iter().any(|p| p.torque != DVec3::ZERO),
        "the lattice torque is reported"
    );
}

/// Bitwise the same result on one and on three threads (model.md §2.6), at low and moderate suction.
#[test]
fn result_is_independent_of_the_thread_count() {
    let (c, r) = packing("packing2k.csv");
    let m = CapillaryModel::new(Default::default()).unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    for s in [2e4, 1e5] {
        let a = one.install(|| m.compute(&c, &r, s)).unwrap();
        let b = three.install(|| m.compute(&c, &r, s)).unwrap();
        assert_eq!(a, b, "s = {s}");
        assert!(a.bridges.len() > c.len());
    }
}
