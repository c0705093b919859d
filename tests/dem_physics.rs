//! Physics checks of the DEM engine (model.md §2, 8): collisions, energy, friction, objectivity, walls.

use glam::DVec3;
use unsatdem::dem::{ContactLaw, Particles, RadiusScaled, WallLaw, Walls, World, timestep_scale};

const RHO: f64 = 2710.0 * 1e6;
const KR: f64 = 1.5e8;

fn law(mu: f64) -> ContactLaw {
    ContactLaw::RadiusScaled(RadiusScaled {
        kn_over_r: KR,
        ks_over_kn: 2.0 / 3.0,
        friction: mu,
        normal_damping_ratio: 0.0,
    })
}

/// A world in a huge fixed box (walls out of reach) unless `walls` is given.
fn world(pos: Vec<DVec3>, radius: Vec<f64>, mu: f64, c: f64, walls: Option<Walls>) -> World {
    let (rmin, rmax) = (
        radius.iter().cloned().fold(f64::INFINITY, f64::min),
        radius.iter().cloned().fold(0.0, f64::max),
    );
    let l = law(mu);
    let dt = c * timestep_scale(&l, RHO, rmin, rmax);
    let walls =
        walls.unwrap_or_else(|| Walls::new(DVec3::splat(-1.0), DVec3::splat(1.0), KR * 2e-5, 1e-9));
    let wl = WallLaw {
        kn_over_r: KR,
        kn: 0.0,
    };
    World::new(
        Particles::new(pos, radius, RHO),
        walls,
        l,
        wl,
        dt,
        0.0,
        0.3 * rmin,
    )
}

#[test]
fn head_on_collision_duration_and_restitution() {
    let r = 1e-5;
    let v0 = 0.01;
    let mut w = world(
        vec![
            DVec3::new(-r - 2e-8, 0.0, 0.0),
            DVec3::new(r + 2e-8, 0.0, 0.0),
        ],
        vec![r, r],
        0.5,
        0.02,
        None,
    );
    w.particles.vel = vec![DVec3::new(v0, 0.0, 0.0), DVec3::new(-v0, 0.0, 0.0)];
    let gap = |w: &World| (w.particles.pos[1] - w.particles.pos[0]).length() - 2.0 * r;
    let (mut t_in, mut t_out) = (None, None);
    let mut g_prev = gap(&w);
    for _ in 0..2000 {
        let t_prev = w.time;
        w.step().unwrap();
        let g = gap(&w);
        // Linear interpolation of the gap between steps gives the crossing times.
        let cross = t_prev + (w.time - t_prev) * g_prev / (g_prev - g);
        if g_prev > 0.0 && g <= 0.0 {
            t_in = Some(cross);
        }
        if g_prev <= 0.0 && g > 0.0 {
            t_out = Some(cross);
            break;
        }
        g_prev = g;
    }
    let duration = t_out.unwrap() - t_in.unwrap();
    let m = w.particles.mass[0];
    let kn = KR * r; // R* = 2R·R/(2R) = R
    let expected = std::f64::consts::PI * (0.5 * m / kn).sqrt();
    assert!(
        (duration / expected - 1.0).abs() < 0.01,
        "duration {duration:e} vs {expected:e}"
    );
    let v_after = (w.particles.vel[1] - w.particles.vel[0]).x;
    assert!(
        (v_after / (2.0 * v0) - 1.0).abs() < 1e-3,
        "restitution {}",
        v_after / (2.0 * v0)
    );
}

/// E at integer step n: spring energy at x^n and kinetic energy of (v^{n−1/2} + v^{n+1/2})/2.
fn energy_drift(c: f64, steps: usize) -> f64 {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let side = 1.2e-4;
    let mut pos: Vec<DVec3> = Vec::new();
    let mut radius = Vec::new();
    while pos.len() < 60 {
        let r = rng.random_range(6e-6..1.2e-5);
        let x = DVec3::new(rng.random(), rng.random(), rng.random()) * (side - 2.0 * r)
            + DVec3::splat(r);
        if pos
            .iter()
            .zip(&radius)
            .all(|(p, &q): (&DVec3, &f64)| (*p - x).length() > r + q)
        {
            pos.push(x);
            radius.push(r);
        }
    }
    let n = pos.len();
    let walls = Walls::new(DVec3::ZERO, DVec3::splat(side), KR * 2e-5, 1e-9);
    let mut w = world(pos, radius, 0.0, c, Some(walls));
    for v in w.particles.vel.iter_mut() {
        *v = DVec3::new(rng.random(), rng.random(), rng.random()) * 0.1 - DVec3::splat(0.05);
    }
    let energy = |w: &mut World| {
        let pe = w.normal_spring_energy();
        let before = w.particles.vel.clone();
        w.step().unwrap();
        let ke: f64 = (0..n)
            .map(|i| {
                0.5 * w.particles.mass[i]
                    * (0.5 * (before[i] + w.particles.vel[i])).length_squared()
            })
            .sum();
        pe + ke
    };
    let e0 = energy(&mut w);
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        let e = energy(&mut w);
        worst = worst.max((e / e0 - 1.0).abs());
    }
    assert!(w.stats.contacts + w.stats.wall_contacts > 0 || w.rebuilds > 1);
    worst
}

#[test]
fn no_secular_energy_drift_without_damping_or_friction() {
    let coarse = energy_drift(0.02, 10_000);
    let fine = energy_drift(0.01, 20_000);
    assert!(coarse <= 1e-3, "|ΔE|/E = {coarse:e} at c = 0.02");
    assert!(fine < coarse, "halving c: {fine:e} vs {coarse:e}");
}

/// Two spheres pressed together by external forces, rotation locked, pulled tangentially: returns
/// |F_t|/(μ·F_n) from the contact itself, the residual of the tangential balance, and the creep of the
/// tangential offset over the last `window` steps.
fn tangential_pull(ratio: f64, settle: u64, window: u64) -> (f64, f64, f64) {
    let r = 1e-5;
    let mu = 0.5;
    let mut w = world(
        vec![DVec3::ZERO, DVec3::new(2.0 * r - 1e-7, 0.0, 0.0)],
        vec![r, r],
        mu,
        0.1,
        None,
    );
    w.damping = 0.7;
    let f_n = KR * r * 1e-7;
    let f_t = ratio * mu * f_n;
    w.particles.ext_force = vec![DVec3::new(f_n, -f_t, 0.0), DVec3::new(-f_n, f_t, 0.0)];
    w.particles.inv_inertia = vec![0.0, 0.0];
    w.run(settle).unwrap();
    let st = w.contacts.pairs[0];
    let normal_force = w.contacts.out[0].force.dot(st.normal);
    // The tangential part of the pull (relative to the current normal) is what a sticking spring carries.
    let pull = w.particles.ext_force[1];
    let pull_t = pull - pull.dot(st.normal) * st.normal;
    let y0 = w.particles.pos[1].y - w.particles.pos[0].y;
    w.run(window).unwrap();
    let creep = (w.particles.pos[1].y - w.particles.pos[0].y) - y0;
    (
        st.shear.length() / (mu * normal_force),
        (st.shear + pull_t).length() / pull_t.length(),
        creep,
    )
}

#[test]
fn coulomb_sticks_below_and_slides_at_the_limit() {
    let (ratio, balance, creep) = tangential_pull(0.8, 20_000, 2_000);
    assert!(ratio < 0.9, "sticking contact below the cone: {ratio}");
    assert!(
        balance < 1e-6,
        "sticking spring carries the pull: residual {balance:e}"
    );
    assert!(
        creep.abs() < 1e-12,
        "sticking contact creeps by {creep:e} m"
    );
    let (ratio, _, creep) = tangential_pull(1.5, 60, 20);
    assert!(
        (ratio - 1.0).abs() < 1e-9,
        "sliding: |F_t| / μ|F_n| = {ratio}"
    );
    assert!(
        creep > 1e-9,
        "sliding contact must slide, moved {creep:e} m"
    );
}

#[test]
fn tangential_spring_is_objective_under_rigid_rotation() {
    let r = 1e-5;
    let mut w = world(
        vec![DVec3::ZERO, DVec3::new(2.0 * r - 1e-7, 0.0, 0.0)],
        vec![r, r],
        0.5,
        0.1,
        None,
    );
    w.particles.inv_mass = vec![0.0, 0.0];
    w.particles.inv_inertia = vec![0.0, 0.0];
    // Load the spring: B slides along y relative to A for a few steps.
    w.particles.vel = vec![DVec3::ZERO, DVec3::new(0.0, 1e-4, 0.0)];
    w.run(5).unwrap();
    let ft0 = w.contacts.pairs[0].shear;
    let n0 = w.contacts.pairs[0].normal;
    assert!(ft0.length() > 0.0);
    // Rotate the pair rigidly by 90° about z over 1000 steps.
    let x0 = w.particles.pos.clone();
    let c = 0.5 * (x0[0] + x0[1]);
    let steps = 1000;
    let omega = DVec3::new(
        0.0,
        0.0,
        std::f64::consts::FRAC_PI_2 / (steps as f64 * w.dt),
    );
    for k in 0..steps {
        let q = glam::DQuat::from_axis_angle(DVec3::Z, omega.z * w.dt * k as f64);
        for (i, x) in x0.iter().enumerate() {
            let p = q * (*x - c) + c;
            w.particles.pos[i] = p;
            w.particles.vel[i] = omega.cross(p - c);
            w.particles.omega[i] = omega;
        }
        w.step().unwrap();
    }
    let ft = w.contacts.pairs[0].shear;
    let n = w.contacts.pairs[0].normal;
    assert!(
        (ft.length() / ft0.length() - 1.0).abs() < 1e-6,
        "|F_t| changed: {} → {}",
        ft0.length(),
        ft.length()
    );
    assert!(ft.dot(n).abs() < 1e-6 * ft.length(), "F_t not ⊥ n");
    let turned = glam::DQuat::from_rotation_arc(n0, n) * ft0;
    assert!(
        (ft - turned).length() < 1e-5 * ft0.length(),
        "F_t did not turn with the pair: {ft0:?} -> {ft:?}, expected {turned:?}"
    );
}

#[test]
fn sphere_pressed_on_a_wall() {
    let r = 8e-6;
    let delta = 3e-8;
    let walls = Walls::new(DVec3::splat(-1e-4), DVec3::splat(1e-4), KR * 2.0 * r, 1e-9);
    let mut w = world(
        vec![DVec3::new(-1e-4 + r - delta, 0.0, 0.0)],
        vec![r],
        0.5,
        0.1,
        Some(walls),
    );
    w.particles.inv_mass = vec![0.0];
    w.step().unwrap();
    let expected = KR * 2.0 * r * delta;
    assert!((w.walls.load.force[0] / expected - 1.0).abs() < 1e-9);
    assert_eq!(w.walls.load.contacts, [1, 0, 0, 0, 0, 0]);
}
