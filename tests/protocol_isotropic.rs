//! Isotropic compression (SPEC 5.2, 8): the target stress on every pair, the wall stress against the
//! average contact stress, and the effect of the preparation friction on density.

use glam::DMat3;
use unsatdem::lab::setup::initial_world;
use unsatdem::lab::{Run, RunError, RunIo};
use unsatdem::scenario::Scenario;
use unsatdem::snapshot::Snapshot;

struct NoFiles;
impl RunIo for NoFiles {
    fn checkpoint(&mut self, _: &Run) -> Result<(), RunError> {
        Ok(())
    }
    fn stage_end(&mut self, _: &Run, _: usize) -> Result<(), RunError> {
        Ok(())
    }
}

fn prepare(friction_prep: f64) -> Run {
    let text = format!(
        "[sample]\nn = 500\nseed = 4\ninitial_porosity = 0.8\n[[stages]]\ntype = \"prepare\"\npressure = \"10 kPa\"\nfriction_prep = {friction_prep}\n"
    );
    let s = Scenario::from_toml(&text, "test").unwrap();
    let world = initial_world(&s, std::path::Path::new(".")).unwrap();
    let mut run = Run::new(s, world);
    run.run_to_end(&mut NoFiles, None).unwrap();
    run
}

/// Christoffersen average stress (1/V)·Σ f ⊗ ℓ, compression positive (SPEC 6).
fn contact_stress(s: &Snapshot, with_walls: bool) -> DMat3 {
    let mut m = DMat3::ZERO;
    for c in &s.contacts {
        m += DMat3::from_cols(
            c.force * c.branch.x,
            c.force * c.branch.y,
            c.force * c.branch.z,
        );
    }
    if with_walls {
        for c in &s.wall_contacts {
            let l = c.point - s.positions[c.particle as usize];
            m += DMat3::from_cols(c.force * l.x, c.force * l.y, c.force * l.z);
        }
    }
    m * (1.0 / s.bounds.volume())
}

#[test]
fn isotropic_compression_reaches_target_and_matches_contact_stress() {
    let dense = prepare(0.001);
    let w = &dense.world;
    for a in 0..3 {
        let s = w.walls.pair_stress(a);
        assert!((s / 1e4 - 1.0).abs() <= 0.01, "pair {a}: {s} Pa");
    }
    assert!(w.stats.ufr(w.len()) < 1e-3);
    let snap = w.snapshot(None, 1, 0.0);
    let wall_mean = snap.wall_stress.iter().sum::<f64>() / 6.0;
    let full = contact_stress(&snap, true);
    let inter = contact_stress(&snap, false);
    let p_full = (full.x_axis.x + full.y_axis.y + full.z_axis.z) / 3.0;
    let p_inter = (inter.x_axis.x + inter.y_axis.y + inter.z_axis.z) / 3.0;
    assert!(
        (p_full / wall_mean - 1.0).abs() < 0.02,
        "contact {p_full} vs wall {wall_mean}"
    );
    // Without the wall contacts the average falls short by about 2·R_mean/L (SPEC 6).
    assert!(
        p_inter / wall_mean < 0.95,
        "inter-particle only: {p_inter} vs {wall_mean}"
    );

    let loose = prepare(1.0);
    let (e_dense, e_loose) = (dense.void_ratio(), loose.void_ratio());
    assert!(
        e_dense < e_loose,
        "μ_prep 0.001 → e = {e_dense}, μ_prep 1.0 → e = {e_loose}"
    );
}
