//! model.md §8 / issue 4: the lattice mode approaches the exact mode as P grows. The 22-sphere reference
//! cluster at 20, 50 and 100 kPa: the model's interfaces (hemisphere, isolation, toroidal, ruptured
//! bridges dropped), integrated by the model's lattice at P = 1001, 4001, 16001, 64001 and exactly on
//! the same caps; the rms over particles of the force difference must fall with P.

mod capillary_exact_support;

use capillary_exact_support::cluster22_spheres as cluster22;

use std::f64::consts::PI;

use glam::DVec3;
use unsatdem::capillary::{CapillaryModel, CapillaryOptions, NoToroidalRoot, exact, interfaces};

const GAMMA: f64 = 0.0728;

#[test]
fn lattice_converges_to_exact_on_cluster22() {
    let (centres, radii) = cluster22();
    for suction in [20e3, 50e3, 100e3] {
        let ifs = interfaces(&centres, &radii, suction, GAMMA, NoToroidalRoot::Drop).unwrap();
        let exact: Vec<_> = (0..radii.len())
            .map(|p| exact::interface(ifs.caps(p), radii[p], suction, GAMMA))
            .collect();
        let mut rms = Vec::new();
        for lattice in [1001, 4001, 16001, 64001] {
            let model = CapillaryModel::new(CapillaryOptions {
                lattice,
                ..Default::default()
            })
            .unwrap();
            let lat = model.integrate(&ifs, &radii, suction).unwrap();
            let (mut sum, mut n) = (0.0, 0);
            for p in 0..radii.len() {
                if ifs.caps(p).is_empty() {
                    assert_eq!(lat[p].force, DVec3::ZERO);
                    assert_eq!(exact[p].force, DVec3::ZERO);
                    continue;
                }
                // model.md §8 force scale.
                let scale = suction * PI * radii[p] * radii[p] + 2.0 * PI * GAMMA * radii[p];
                sum += ((lat[p].force - exact[p].force).length() / scale).powi(2);
                n += 1;
            }
            rms.push((sum / n as f64).sqrt());
        }
        println!(
            "cluster22 at {suction} Pa: rms |F_lattice − F_exact| / scale for P = 1001, 4001, 16001, 64001: {rms:?}"
        );
        for w in rms.windows(2) {
            assert!(
                w[1] < w[0],
                "s = {suction}: rms does not fall with P: {rms:?}"
            );
        }
    }
}
