//! The model with `integration = "exact"` (model.md §3.8): same interfaces as the lattice mode, each
//! particle integrated by `exact::interface`; equal spheres get opposite forces (model.md §8), and the
//! result does not depend on the thread count (model.md §2.6).

mod capillary_exact_support;

use capillary_exact_support::cluster22_spheres as cluster22;

use glam::DVec3;
use unsatdem::capillary::{
    CapillaryModel, CapillaryOptions, Integration, NoToroidalRoot, exact, interfaces,
};

const GAMMA: f64 = 0.0728;

fn exact_model() -> CapillaryModel {
    CapillaryModel::new(CapillaryOptions {
        integration: Integration::Exact,
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn model_exact_mode_integrates_the_model_caps() {
    let (c, r) = cluster22();
    let m = exact_model();
    for s in [20e3, 50e3, 100e3] {
        let res = m.compute(&c, &r, s).unwrap();
        let ifs = interfaces(&c, &r, s, GAMMA, NoToroidalRoot::Drop).unwrap();
        assert_eq!(res.bridges, ifs.bridges);
        for (p, got) in res.particles.iter().enumerate() {
            assert_eq!(*got, exact::interface(ifs.caps(p), r[p], s, GAMMA));
            assert_eq!(got.torque, DVec3::ZERO);
            assert_eq!((got.n_inside, got.n_line), (0, 0));
        }
    }
}

#[test]
fn equal_spheres_get_opposite_forces() {
    let m = exact_model();
    let dir = DVec3::new(1.0, 2.0, 2.0) / 3.0;
    let a = DVec3::new(1e-6, -2e-6, 3e-6);
    for (gap, s) in [(0.0, 10e3), (0.4e-6, 50e3), (-0.05e-6, 100e3), (1e-6, 10e3)] {
        let c = [a, a + dir * (2e-5 + gap)];
        let res = m.compute(&c, &[1e-5, 1e-5], s).unwrap();
        let (fa, fb) = (res.particles[0].force, res.particles[1].force);
        assert!(fa.length() > 0.0);
        assert!(
            (fa + fb).length() <= 1e-12 * fa.length(),
            "gap {gap}, s {s}"
        );
        assert!(
            fa.normalize().dot(dir) > 1.0 - 1e-12,
            "attractive along the axis"
        );
    }
}

#[test]
fn result_is_independent_of_the_thread_count() {
    // The capillary tests' 1956-sphere part of the reference packing: many parallel chunks.
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/capillary/packing2k.csv");
    let p = unsatdem::geometry::read_packing(&path).unwrap();
    let m = exact_model();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| m.compute(&p.centres, &p.radii, 50e3).unwrap())
    };
    assert_eq!(run(1), run(2));
}
