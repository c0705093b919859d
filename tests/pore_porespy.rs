//! The PoreSpy 3.2 reference (tests/data/pore/, copied from the project's reference folder): the same
//! packing files, boxes, voxel sizes, inlets and open boundaries, printed side by side.
//!
//! - `ref_hm_in6`, `ref_hm_in1` (textbook Hilpert–Miller, as our access-limited steps): |ΔSr| ≤ 1e-3;
//! - PoreSpy's own `drainage` (`ps_drainage_noaccess` against our local-thickness curve,
//!   `ps_drainage_in6` against our six-face curve; it dilates by floor(distance), not r):
//!   |ΔSr| ≤ 0.05 at 1 µm and ≤ 0.03 at 0.5 µm where r ≥ 1.5 voxels;
//! - the sampled solid surface area at Sr = 1 within 2 % of the analytic value of `meta.json`.
//!
//! Run with `--nocapture` to see the tables.

use glam::DVec3;
use std::collections::BTreeMap;
use std::path::PathBuf;
use unsatdem::geometry::{Aabb, read_packing};
use unsatdem::pore::{Access, FaceBoundary, Opening, PmCurve, PmOptions, drainage_curve};

const GAMMA: f64 = 0.0728;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/pore")
        .join(name)
}

struct Row {
    suction: f64,
    sr: f64,
    /// Liquid–solid voxel faces × h² (5 significant digits).
    faces: f64,
    r_vox: f64,
    n_void: u64,
}

/// Reference rows of (packing, voxel, mode), by suction.
fn rows(packing: &str, voxel: &str, mode: &str) -> Vec<Row> {
    let mut rdr = csv::Reader::from_path(data("porespy_rows.csv")).unwrap();
    let mut out = Vec::new();
    for rec in rdr.records() {
        let r = rec.unwrap();
        if &r[0] == packing && &r[1] == voxel && &r[2] == mode {
            out.push(Row {
                suction: r[3].parse().unwrap(),
                sr: r[4].parse().unwrap(),
                faces: r[5].parse().unwrap(),
                r_vox: r[6].parse().unwrap(),
                n_void: r[8].parse().unwrap(),
            });
        }
    }
    assert_eq!(out.len(), 18, "{packing} {voxel} {mode}");
    out
}

fn meta() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(data("meta.json")).unwrap()).unwrap()
}

fn bounds(meta: &serde_json::Value, packing: &str) -> Aabb {
    let v = |k: &str| -> DVec3 {
        let a = meta[packing][k].as_array().unwrap();
        DVec3::new(
            a[0].as_f64().unwrap(),
            a[1].as_f64().unwrap(),
            a[2].as_f64().unwrap(),
        )
    };
    let lo = v("box_origin_m");
    Aabb::new(lo, lo + v("box_m"))
}

fn curve(packing: &str, h: f64, access: Access, opening: Opening, suctions: &[f64]) -> PmCurve {
    let m = meta();
    let file = m[packing]["file"].as_str().unwrap();
    let p = read_packing(&data(file)).unwrap();
    let mut opts = PmOptions::new(h);
    opts.walls = FaceBoundary::Open;
    opts.access = access;
    opts.opening = opening;
    let t = std::time::Instant::now();
    let c = drainage_curve(&p, &bounds(&m, packing), suctions, GAMMA, &opts).unwrap();
    println!(
        "{packing} h = {h} m {access:?} {opening:?}: {:.2} s",
        t.elapsed().as_secs_f64()
    );
    c
}

/// Compare a curve with a reference mode; returns the largest |ΔSr| over rows with r ≥ `min_r_vox`.
fn compare(label: &str, c: &PmCurve, refs: &[Row], min_r_vox: f64) -> f64 {
    println!("{label}\n  suction_Pa  r_vox    Sr_ours     Sr_ref      dSr");
    let mut worst: f64 = 0.0;
    for (s, r) in c.steps.iter().zip(refs) {
        assert_eq!(s.suction, r.suction);
        let d = s.sr_voxel - r.sr;
        println!(
            "  {:>9} {:>6.3} {:>10.6} {:>10.6} {:>+9.2e}{}",
            r.suction,
            r.r_vox,
            s.sr_voxel,
            r.sr,
            d,
            if r.r_vox < min_r_vox {
                "  (not compared)"
            } else {
                ""
            }
        );
        if r.r_vox >= min_r_vox {
            worst = worst.max(d.abs());
        }
    }
    println!("  max |dSr| = {worst:.2e}");
    worst
}

/// The voxel-face count must be PoreSpy's (same voxels, same phases): equal to its 5 printed digits.
fn compare_faces(label: &str, c: &PmCurve, refs: &[Row]) {
    for (s, r) in c.steps.iter().zip(refs) {
        let d = (s.interface_area_faces - r.faces).abs();
        assert!(
            d <= 5e-5 * r.faces.max(1e-30),
            "{label} {} Pa: faces {} vs {}",
            r.suction,
            s.interface_area_faces,
            r.faces
        );
    }
}

/// The solid area sampled at the lowest suction (Sr = 1) against the packing's analytic area in the box.
fn check_solid_area(packing: &str, tag: &str, none: &PmCurve) {
    let analytic = meta()[packing]["solid_surface_area_in_box_m2"]
        .as_f64()
        .unwrap();
    let area_err = none.solid_area / analytic - 1.0;
    println!(
        "{tag}: solid area at Sr = 1: sampled {:.5e} m², analytic {analytic:.5e} m² ({:+.2} %), \
         voxel faces {:.5e} m² (× {:.3})",
        none.solid_area,
        100.0 * area_err,
        none.solid_area_faces,
        none.solid_area_faces / analytic
    );
    // The sampled interface area at the lowest suction (Sr = 1 there) is the solid area.
    assert_eq!(none.steps[0].sr_voxel, 1.0);
    assert!((none.steps[0].interface_area - none.solid_area).abs() <= 1e-12 * none.solid_area);
    assert!(
        area_err.abs() <= 0.02,
        "{tag}: solid area off by {area_err}"
    );
}

/// All checks of one (packing, voxel).
fn check(packing: &str, voxel: &str, drainage_tol: f64) {
    let h: f64 = voxel.parse().unwrap();
    let six = rows(packing, voxel, "ref_hm_in6");
    let suctions: Vec<f64> = six.iter().map(|r| r.suction).collect();
    let mut x_minus = [false; 6];
    x_minus[0] = true;
    let in6 = curve(
        packing,
        h,
        Access::Faces([true; 6]),
        Opening::Balls,
        &suctions,
    );
    let in1 = curve(
        packing,
        h,
        Access::Faces(x_minus),
        Opening::Balls,
        &suctions,
    );
    let none = curve(packing, h, Access::None, Opening::Balls, &suctions);
    let thick = curve(packing, h, Access::None, Opening::Thickness, &suctions);

    // Same voxelisation as the reference.
    assert_eq!(in6.pore_voxels, six[0].n_void, "void voxels");
    let tag = format!("{packing} {voxel} m");
    let e6 = compare(&format!("{tag} six faces vs ref_hm_in6"), &in6, &six, 0.0);
    let one = rows(packing, voxel, "ref_hm_in1");
    let e1 = compare(&format!("{tag} face x- vs ref_hm_in1"), &in1, &one, 0.0);
    compare_faces(&tag, &in6, &six);
    compare_faces(&tag, &in1, &one);
    let ps6 = rows(packing, voxel, "ps_drainage_in6");
    let d6 = compare(
        &format!("{tag} six faces vs ps_drainage_in6"),
        &in6,
        &ps6,
        1.5,
    );
    let psn = rows(packing, voxel, "ps_drainage_noaccess");
    let dn = compare(
        &format!("{tag} local thickness vs ps_drainage_noaccess"),
        &none,
        &psn,
        1.5,
    );
    let dt = compare(
        &format!("{tag} thickness map vs ps_drainage_noaccess (reported only)"),
        &thick,
        &psn,
        1.5,
    );
    // Every ball of the opening lies in a maximal inscribed ball: the thickness map holds no more liquid.
    for (a, b) in thick.steps.iter().zip(&none.steps) {
        assert!(a.liquid_voxels <= b.liquid_voxels, "{} Pa", a.suction);
    }
    check_solid_area(packing, &tag, &none);
    assert!(e6 <= 1e-3, "{tag}: max |dSr| vs ref_hm_in6 = {e6}");
    assert!(e1 <= 1e-3, "{tag}: max |dSr| vs ref_hm_in1 = {e1}");
    assert!(
        d6 <= drainage_tol,
        "{tag}: max |dSr| vs ps_drainage_in6 = {d6}"
    );
    assert!(
        dn <= drainage_tol,
        "{tag}: max |dSr| vs ps_drainage_noaccess = {dn}"
    );
    let mut by_mode = BTreeMap::new();
    by_mode.insert("ref_hm_in6", e6);
    by_mode.insert("ref_hm_in1", e1);
    by_mode.insert("ps_drainage_in6", d6);
    by_mode.insert("ps_drainage_noaccess", dn);
    by_mode.insert("ps_drainage_noaccess (thickness map)", dt);
    println!("{tag}: summary max |dSr| {by_mode:?}");
}

#[test]
fn cluster_1um() {
    check("cluster22", "1e-06", 0.05);
}

#[test]
fn cluster_half_um() {
    check("cluster22", "5e-07", 0.03);
}

#[test]
fn dense_1um() {
    check("dense", "1e-06", 0.05);
}

#[test]
fn dense_half_um() {
    check("dense", "5e-07", 0.03);
}
