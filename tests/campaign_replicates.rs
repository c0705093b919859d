//! Replicates (model.md §5.6): a campaign axis over `sample.seed` gives one campaign.csv row per job and
//! one campaign-stats.csv row per matrix cell, whose n, mean, standard deviation and 95 % t-interval are
//! those computed here by hand from the campaign.csv rows (t₀.₉₇₅ with 2 degrees of freedom = 4.3027, from
//! the published table).

mod campaign_support;

use campaign_support::*;
use serde_json::Value;

const REPLICATED: &str = r#"
name = "replicated"
[base.sample]
n = 200
initial_porosity = 0.8
[base.output]
series_every = 500
checkpoint_every = 2000
vtk = false
[prepare]
pressure = "10 kPa"
ufr_tolerance = 1e-2
stress_tolerance = 0.02
[consolidate]
ufr_tolerance = 1e-2
stress_tolerance = 0.02
[triaxial]
suction_path = "jump"
strain_per_step = 5e-6
target_axial_strain = 0.02
snapshots = []
ufr_tolerance = 1e-2
stress_tolerance = 0.02
[matrix]
density = ["dense"]
sigma3 = ["20 kPa"]
suction = ["0 kPa"]
"sample.seed" = [1, 2, 3]
"#;

fn num(s: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|_| panic!("`{s}` is not a number"))
}

#[test]
fn seed_axis_gives_cell_statistics_computed_by_hand() {
    let root = tmp("replicates");
    let file = root.join("replicated.toml");
    std::fs::write(&file, REPLICATED).unwrap();
    let out = root.join("out");
    ok(campaign(file.to_str().unwrap(), &out, &[]));

    let (header, rows) = read_csv(&out.join("campaign.csv"));
    assert_eq!(rows.len(), 3, "one campaign.csv row per job");
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let seeds: Vec<&str> = rows.iter().map(|r| r[col("replicate")].as_str()).collect();
    assert_eq!(seeds, ["1", "2", "3"]);

    let (sh, stats) = read_csv(&out.join("campaign-stats.csv"));
    assert_eq!(stats.len(), 1, "one matrix cell");
    let s = &stats[0];
    let scol = |name: &str| &s[sh.iter().position(|h| h == name).unwrap()];
    assert_eq!(scol("n"), "3");
    assert_eq!(scol("seeds"), "1 2 3");
    assert_eq!(num(scol("sigma3")), 20e3);
    for q in [
        "peak_q",
        "peak_axial_strain",
        "final_q",
        "final_volumetric_strain",
        "e0",
        "z_peak",
    ] {
        let v: Vec<f64> = rows.iter().map(|r| num(&r[col(q)])).collect();
        let mean = (v[0] + v[1] + v[2]) / 3.0;
        let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
        let half = 4.3027 * std / 3f64.sqrt();
        let close = |got: f64, want: f64, what: &str| {
            // The t quantile is tabulated to 4 decimals: 1e-5 relative on the interval, round-off elsewhere.
            let tol = 1e-12 * want.abs().max(1e-30) + 2e-5 * half;
            assert!((got - want).abs() <= tol, "{q} {what}: {got} vs {want}");
        };
        close(num(scol(&format!("{q}_mean"))), mean, "mean");
        close(num(scol(&format!("{q}_std"))), std, "std");
        close(num(scol(&format!("{q}_ci95_lo"))), mean - half, "ci95_lo");
        close(num(scol(&format!("{q}_ci95_hi"))), mean + half, "ci95_hi");
    }
    // Different samples, different tests: the spread is not zero.
    assert!(num(scol("e0_std")) > 0.0);

    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("campaign.json")).unwrap()).unwrap();
    let env = summary["envelope_replicates"]
        .as_array()
        .expect("envelope_replicates");
    let peak = env.iter().find(|e| e["state"] == "peak").unwrap();
    assert_eq!(peak["seeds"], 3);
    assert_eq!(peak["m_origin"]["n"], 3);
}
