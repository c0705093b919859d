//! Isotropic compression (model.md §5.2, 8): the target stress on every pair, the wall stress against the
//! average contact stress, and the effect of the preparation friction on density.

use glam::DMat3;
use unsatdem::lab::setup::initial_world;
use unsatdem::lab::{NoFiles, Run, RunError, RunIo, StopAt};
use unsatdem::scenario::Scenario;
use unsatdem::snapshot::Snapshot;

fn prepare(friction_prep: f64) -> Run {
    let text = format!(
        "[sample]\nn = 500\nseed = 4\ninitial_porosity = 0.8\n[[stages]]\ntype = \"prepare\"\npressure = \"10 kPa\"\nfriction_prep = {friction_prep}\n"
    );
    let s = Scenario::from_toml(&text, "test").unwrap();
    let world = initial_world(&s, std::path::Path::new(".")).unwrap();
    let mut run = Run::new(s, world);
    run.run_to_end(&mut NoFiles).unwrap();
    run
}

/// Christoffersen average stress (1/V)·Σ f ⊗ ℓ, compression positive (model.md §6).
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
    // Without the wall contacts the average falls short by about 2·R_mean/L (model.md §6).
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

fn consolidated(pressure_kpa: f64) -> Run {
    let text = format!(
        "[sample]\nn = 300\nseed = 8\ninitial_porosity = 0.8\n[[stages]]\ntype = \"prepare\"\npressure = \"10 kPa\"\nufr_tolerance = 5e-3\n[[stages]]\ntype = \"consolidate\"\npressure = \"{pressure_kpa} kPa\"\nufr_tolerance = 5e-3\n"
    );
    let s = Scenario::from_toml(&text, "test").unwrap();
    let world = initial_world(&s, std::path::Path::new(".")).unwrap();
    let mut run = Run::new(s, world);
    run.run_to_end(&mut NoFiles).unwrap();
    run
}

#[test]
fn stable_at_the_refusal_bound_on_a_dense_packing_at_400_kpa() {
    let mut run = consolidated(400.0);
    let w = &mut run.world;
    // model.md §2.4: c = 0.5 is the largest accepted factor.
    let scale =
        unsatdem::dem::timestep_scale(&w.law, 2710.0e6, w.particles.r_min(), w.particles.r_max());
    w.dt = unsatdem::dem::MAX_TIMESTEP_FACTOR * scale;
    w.run(100_000).expect("no blow-up at c = 0.5");
    w.monitor = true;
    w.step().unwrap();
    for a in 0..3 {
        let s = w.walls.pair_stress(a);
        assert!((s / 4e5 - 1.0).abs() < 0.05, "pair {a} drifted to {s} Pa");
    }
    assert!(w.stats.kinetic_energy.is_finite());
}

#[test]
fn stress_controlled_pairs_hold_under_a_net_body_force() {
    let mut run = consolidated(50.0);
    let w = &mut run.world;
    // A net body force of 2 % of the x-wall load, spread over the particles, pushing towards +x.
    let load = 5e4 * w.walls.area(0);
    let f = 0.02 * load / w.len() as f64;
    w.particles.ext_force.iter_mut().for_each(|e| e.x = f);
    let centroid = |w: &unsatdem::dem::World| {
        w.particles.pos.iter().map(|p| p.x).sum::<f64>() / w.len() as f64 - w.walls.centre_x()
    };
    w.run(20_000).unwrap();
    let c0 = centroid(w);
    w.run(20_000).unwrap();
    let c1 = centroid(w);
    w.run(20_000).unwrap();
    let c2 = centroid(w);
    w.monitor = true;
    w.step().unwrap();
    let s = w.walls.pair_stress(0);
    assert!((s / 5e4 - 1.0).abs() <= 0.01, "x pair mean {s} Pa");
    // The walls carry the imbalance: (σ₊ − σ₋)·A equals the net body force.
    let net = (w.walls.stress(1) - w.walls.stress(0)) * w.walls.area(0);
    assert!(
        (net / (f * w.len() as f64) - 1.0).abs() < 0.05,
        "walls balance {net} N of {} N",
        f * w.len() as f64
    );
    // The sample settles against the +x wall, then stops: no drift once the walls carry the force.
    let (early, late) = (
        (c1 - c0).abs() / w.particles.r_min(),
        (c2 - c1).abs() / w.particles.r_min(),
    );
    assert!(
        late < 1e-3 && late <= early,
        "sample drifts by {early} then {late} R_min per 20,000 steps"
    );
}

#[test]
fn target_void_ratio_is_reached_by_bisection_on_the_preparation_friction() {
    let text = "[sample]\nn = 150\nseed = 9\ninitial_porosity = 0.8\n[[stages]]\ntype = \"prepare\"\npressure = \"10 kPa\"\ntarget_void_ratio = 0.835\nufr_tolerance = 2e-2\n";
    let s = Scenario::from_toml(text, "test").unwrap();
    let world = initial_world(&s, std::path::Path::new(".")).unwrap();
    let mut run = Run::new(s, world);
    run.run_to_end(&mut NoFiles).unwrap();
    let summary = run.summaries.last().unwrap();
    let trials = &summary.friction_prep_trials;
    eprintln!("trials {trials:?}");
    assert!(trials.len() >= 2);
    // The ends of the bracket: e grows with μ_prep.
    assert!(trials[0].1 < trials[1].1, "{trials:?}");
    let e = run.void_ratio();
    let closest = trials
        .iter()
        .map(|t| (t.1 - 0.835).abs())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(
        (e - 0.835).abs(),
        closest,
        "the kept state is the closest trial"
    );
    assert!(closest <= 0.005 || trials.len() == 10, "{trials:?}");
}

/// Keeps every checkpoint in memory.
#[derive(Default)]
struct Checkpoints(Vec<Run>);

impl RunIo for Checkpoints {
    fn checkpoint(&mut self, run: &Run) -> Result<(), RunError> {
        self.0.push(run.clone());
        Ok(())
    }
    fn stage_end(&mut self, _: &Run, _: usize) -> Result<(), RunError> {
        Ok(())
    }
}

#[test]
fn a_run_stopped_by_its_io_returns_and_resumes_bitwise() {
    let text = "[sample]\nn = 200\nseed = 9\ninitial_porosity = 0.8\n[output]\ncheckpoint_every = 1000\n[[stages]]\ntype = \"prepare\"\npressure = \"10 kPa\"\n";
    let s = Scenario::from_toml(text, "test").unwrap();
    let world = initial_world(&s, std::path::Path::new(".")).unwrap();
    let mut whole = Run::new(s.clone(), world.clone());
    whole.run_to_end(&mut NoFiles).unwrap();
    assert!(whole.world.step > 2000, "{} steps", whole.world.step);
    let mut io = StopAt {
        io: Checkpoints::default(),
        step: 1234,
    };
    let err = Run::new(s, world).run_to_end(&mut io).unwrap_err();
    assert!(matches!(err, RunError::Stopped { step: 1234 }), "{err}");
    let mut resumed = io.io.0.pop().expect("a checkpoint before the stop");
    assert_eq!(resumed.world.step, 1000);
    resumed.run_to_end(&mut NoFiles).unwrap();
    assert_eq!(resumed.world.step, whole.world.step);
    assert_eq!(resumed.world.particles.pos, whole.world.particles.pos);
    assert_eq!(resumed.series, whole.series);
}
