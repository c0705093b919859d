//! The published reproductions (results/README.md, issue 15): every folder `results/<name>/` is the summary
//! of a finished run of `campaigns/<name>.toml`, and its files parse and hold every job of that campaign
//! file: campaign.csv one finished row per triaxial test, campaign.json every job finished with the
//! envelopes, campaign-stats.csv one row per cell where the campaign has replicates, and the desaturation
//! test's table, and each job's summary.json.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use unsatdem::campaign::stats::REPLICATE_AXIS;
use unsatdem::campaign::{JobKind, Plan};
use unsatdem::scenario::Stage;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn published() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root().join("results"))
        .expect("results/ exists")
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// campaign.csv: one finished row with a peak per triaxial test of the plan.
fn check_csv(name: &str, dir: &Path, plan: &Plan) {
    let mut csv = csv::Reader::from_path(dir.join("campaign.csv")).unwrap();
    let header = csv.headers().unwrap().clone();
    let col = |c: &str| header.iter().position(|h| h == c).unwrap();
    let (job, status, peak) = (col("job"), col("status"), col("peak_q"));
    let mut rows = BTreeSet::new();
    for r in csv.records() {
        let r = r.unwrap();
        assert_eq!(&r[status], "finished", "{name}: {}", &r[job]);
        let q: f64 = r[peak].parse().unwrap();
        assert!(q.is_finite() && q > 0.0, "{name}: {} peak q {q}", &r[job]);
        assert!(rows.insert(r[job].to_string()), "{name}: {} twice", &r[job]);
    }
    let tests: BTreeSet<String> = plan
        .jobs
        .iter()
        .filter(|j| j.kind == JobKind::Triaxial)
        .map(|j| j.name.clone())
        .collect();
    assert_eq!(
        rows, tests,
        "{name}: campaign.csv against the campaign file"
    );
}

/// campaign.json: every job of the plan, finished, and the envelopes.
fn check_json(name: &str, dir: &Path, plan: &Plan) {
    let json = read_json(&dir.join("campaign.json"));
    let jobs = json["jobs"].as_array().unwrap();
    let listed: BTreeSet<&str> = jobs.iter().map(|j| j["name"].as_str().unwrap()).collect();
    let all: BTreeSet<&str> = plan.jobs.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        listed, all,
        "{name}: campaign.json against the campaign file"
    );
    for j in jobs {
        assert_eq!(j["status"], "finished", "{name}: {}", j["name"]);
    }
    assert!(!json["envelopes"].as_array().unwrap().is_empty());
}

/// campaign-stats.csv: present exactly when the campaign has replicates, one row per matrix cell.
fn check_stats(name: &str, dir: &Path, plan: &Plan) {
    let replicates = plan.jobs.iter().any(|j| j.replicate.is_some());
    let stats = dir.join("campaign-stats.csv");
    assert_eq!(stats.exists(), replicates, "{name}: campaign-stats.csv");
    if replicates {
        let n = csv::Reader::from_path(&stats).unwrap().records().count();
        let cells: BTreeSet<_> = plan
            .jobs
            .iter()
            .filter(|j| j.kind == JobKind::Triaxial)
            .map(|j| {
                let bits = (j.pressure.map(f64::to_bits), j.suction.map(f64::to_bits));
                (j.density.clone(), bits, j.cell.clone())
            })
            .collect();
        assert_eq!(
            n,
            cells.len(),
            "{name}: rows of the {REPLICATE_AXIS} statistics"
        );
    }
}

/// Per job its summary.json, and the desaturation tests' tables with a row per suction.
fn check_jobs(name: &str, dir: &Path, plan: &Plan) {
    for j in &plan.jobs {
        let sub = dir.join("jobs").join(&j.name);
        let summary = read_json(&sub.join("summary.json"));
        assert_eq!(
            summary["stages"][0]["kind"],
            j.kind.as_str(),
            "{name}: {}",
            j.name
        );
        if let Stage::Desaturation(d) = &j.scenario.stages[0] {
            let rows = csv::Reader::from_path(sub.join("desaturation.csv"))
                .unwrap()
                .records()
                .count();
            assert_eq!(rows, d.suctions.len(), "{name}: {} rows", j.name);
        }
    }
}

fn check(name: &str) {
    let dir = root().join("results").join(name);
    let spec = root().join("campaigns").join(format!("{name}.toml"));
    let (_, plan) = unsatdem::campaign::load_plan(&spec).unwrap();
    check_csv(name, &dir, &plan);
    check_json(name, &dir, &plan);
    check_stats(name, &dir, &plan);
    check_jobs(name, &dir, &plan);
    assert!(dir.join("report.html").exists(), "{name}: report.html");
}

#[test]
fn the_quick_reproduction_is_published() {
    assert!(published().contains(&"quick".to_string()));
}

#[test]
fn every_published_summary_holds_its_campaign() {
    for name in published() {
        check(&name);
    }
}

#[test]
fn the_published_folders_are_small() {
    // results/README.md: summaries only (no checkpoints, no VTK), under 10 MB in all.
    fn walk(p: &Path, total: &mut u64) {
        for e in std::fs::read_dir(p).unwrap().flatten() {
            let path = e.path();
            if path.is_dir() {
                walk(&path, total);
            } else {
                let ext = path.extension().and_then(|x| x.to_str()).unwrap_or("");
                assert!(
                    !matches!(ext, "bin" | "vtp" | "vtu" | "pvd" | "vti")
                        && !path.ends_with("packing.csv"),
                    "{}",
                    path.display()
                );
                *total += e.metadata().unwrap().len();
            }
        }
    }
    let mut total = 0;
    walk(&root().join("results"), &mut total);
    assert!(total < 10 << 20, "results/ holds {total} bytes");
}
