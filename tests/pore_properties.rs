//! Properties every drainage curve must have (model.md §4, model.md §8): 0 ≤ Sr ≤ 1; Sr = 1 when r exceeds every
//! pore; Sr = 0 without access limitation when r is below half a voxel; Sr non-increasing in s; the
//! result independent of the thread count; refusal of a grid over the memory limit with a voxel size that
//! fits.

use glam::DVec3;
use std::path::PathBuf;
use unsatdem::geometry::{Aabb, Packing, read_packing};
use unsatdem::pore::{
    Access, FaceBoundary, Opening, PmCurve, PmError, PmOptions, drainage_curve, memory_estimate,
};

const GAMMA: f64 = 0.0728;

fn cluster() -> (Packing, Aabb) {
    let p = read_packing(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/pore/cluster22.csv"),
    )
    .unwrap();
    (p, Aabb::new(DVec3::ZERO, DVec3::new(104e-6, 88e-6, 92e-6)))
}

/// 40 suctions, log-spaced from 0.5 kPa to 1 MPa, plus s = 0.
fn suctions() -> Vec<f64> {
    let mut s: Vec<f64> = (0..40)
        .map(|i| 500.0 * (2000f64).powf(i as f64 / 39.0))
        .collect();
    s.insert(0, 0.0);
    s
}

fn run(p: &Packing, b: &Aabb, opts: &PmOptions, s: &[f64]) -> PmCurve {
    drainage_curve(p, b, s, GAMMA, opts).unwrap()
}

#[test]
fn saturation_bounds_and_monotonicity() {
    let (p, b) = cluster();
    let s = suctions();
    let h = 1e-6;
    let modes = [
        (FaceBoundary::Open, Access::None, Opening::Balls),
        (FaceBoundary::Open, Access::None, Opening::Thickness),
        (FaceBoundary::Solid, Access::None, Opening::Balls),
        (
            FaceBoundary::Solid,
            Access::Faces([true, false, false, false, false, false]),
            Opening::Balls,
        ),
        (FaceBoundary::Open, Access::Faces([true; 6]), Opening::Balls),
    ];
    for (walls, access, opening) in modes {
        let mut opts = PmOptions::new(h);
        opts.walls = walls;
        opts.access = access;
        opts.opening = opening;
        let c = run(&p, &b, &opts, &s);
        let tag = format!("{walls:?} {access:?} {opening:?}");
        for w in c.steps.windows(2) {
            assert!(
                w[1].liquid_voxels <= w[0].liquid_voxels,
                "{tag}: Sr rises from {} Pa to {} Pa",
                w[0].suction,
                w[1].suction
            );
        }
        for st in &c.steps {
            assert!(
                (0.0..=1.0).contains(&st.sr_voxel),
                "{tag}: Sr {}",
                st.sr_voxel
            );
            if st.radius > c.max_pore_radius {
                assert_eq!(
                    st.sr_voxel, 1.0,
                    "{tag}: r > every pore at {} Pa",
                    st.suction
                );
                assert_eq!(st.interface_area, c.solid_area);
            }
            if st.radius < 0.5 * h && access == Access::None {
                assert_eq!(st.sr_voxel, 0.0, "{tag}: r < h/2 at {} Pa", st.suction);
                assert_eq!(st.interface_area, 0.0);
            }
            assert_eq!(st.extrapolated, st.radius < 2.0 * h);
            if !st.extrapolated {
                assert_eq!(st.sr, st.sr_voxel);
            }
        }
        // The suction list reaches both ends.
        assert_eq!(c.steps[0].sr, 1.0);
        assert!(c.steps.last().unwrap().radius < 0.5 * h);
        let fit = c.fit.expect("a fit of the resolved points");
        assert!(fit.n > 1.0 && fit.alpha > 0.0 && fit.r2 > 0.0 && fit.r2 <= 1.0);
        println!(
            "{tag}: VG alpha {:.3e} n {:.3} R² {:.4}",
            fit.alpha, fit.n, fit.r2
        );
    }
}

#[test]
fn independent_of_thread_count() {
    let (p, b) = cluster();
    let s = [5e3, 10e3, 20e3, 40e3, 100e3, 300e3];
    for opening in [Opening::Balls, Opening::Thickness] {
        let mut opts = PmOptions::new(1e-6);
        opts.opening = opening;
        let go = |n: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
                .install(|| run(&p, &b, &opts, &s))
        };
        let (a, c) = (go(1), go(3));
        for (x, y) in a.steps.iter().zip(&c.steps) {
            assert_eq!(x.liquid_voxels, y.liquid_voxels);
            assert_eq!(x.sr.to_bits(), y.sr.to_bits());
            assert_eq!(x.interface_area.to_bits(), y.interface_area.to_bits());
            assert_eq!(
                x.interface_area_faces.to_bits(),
                y.interface_area_faces.to_bits()
            );
            assert_eq!(x.particle_area, y.particle_area);
        }
        assert_eq!(a.fit, c.fit);
    }
}

#[test]
fn per_particle_areas_add_up() {
    let (p, b) = cluster();
    let c = run(&p, &b, &PmOptions::new(1e-6), &[20e3]);
    let st = &c.steps[0];
    assert_eq!(st.particle_area.len(), p.len());
    let sum: f64 = st.particle_area.iter().sum();
    assert_eq!(sum.to_bits(), st.interface_area.to_bits());
    for (a, r) in st.particle_area.iter().zip(&p.radii) {
        assert!(*a >= 0.0 && *a <= 4.0 * std::f64::consts::PI * r * r * (1.0 + 1e-12));
    }
}

#[test]
fn too_large_a_grid_is_refused_with_a_voxel_that_fits() {
    let (p, b) = cluster();
    let mut opts = PmOptions::new(0.1e-6);
    let est = memory_estimate(&p, &b, 3, &opts);
    opts.memory_limit = Some(est.bytes / 20);
    match drainage_curve(&p, &b, &[1e4, 2e4, 3e4], GAMMA, &opts) {
        Err(PmError::TooLarge {
            bytes,
            limit,
            suggested_voxel,
            ..
        }) => {
            assert!(bytes > limit);
            assert!(suggested_voxel > 0.1e-6);
            let mut o2 = opts.clone();
            o2.voxel = suggested_voxel;
            assert!(memory_estimate(&p, &b, 3, &o2).bytes <= limit);
        }
        other => panic!("expected TooLarge, got {other:?}"),
    }
}

#[test]
fn bad_inputs_are_refused() {
    let (p, b) = cluster();
    let bad = |opts: &PmOptions, s: &[f64], gamma: f64| {
        matches!(
            drainage_curve(&p, &b, s, gamma, opts),
            Err(PmError::Invalid { .. })
        )
    };
    let ok = PmOptions::new(1e-6);
    assert!(bad(&PmOptions::new(0.0), &[1e4], GAMMA));
    assert!(bad(&PmOptions::new(-1e-6), &[1e4], GAMMA));
    assert!(bad(&ok, &[], GAMMA));
    assert!(bad(&ok, &[-1.0], GAMMA));
    assert!(bad(&ok, &[f64::NAN], GAMMA));
    assert!(bad(&ok, &[1e4], 0.0));
    let mut o = ok.clone();
    o.access = Access::Faces([false; 6]);
    assert!(bad(&o, &[1e4], GAMMA));
    let mut o = ok.clone();
    o.access = Access::Faces([true; 6]);
    o.opening = Opening::Thickness;
    assert!(bad(&o, &[1e4], GAMMA));
    let flat = Aabb::new(DVec3::ZERO, DVec3::new(1e-5, 0.0, 1e-5));
    assert!(matches!(
        drainage_curve(&p, &flat, &[1e4], GAMMA, &ok),
        Err(PmError::Invalid { field: "box", .. })
    ));
}
