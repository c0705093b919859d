//! Helpers shared by the capillary tests: the reference CSVs of `tests/data/capillary/`.
#![allow(dead_code)]

use glam::DVec3;
use std::collections::BTreeMap;
use std::path::PathBuf;

pub fn data_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/capillary")
        .join(name)
}

/// One CSV row addressed by column name.
pub struct Row(pub BTreeMap<String, String>);

impl Row {
    pub fn s(&self, k: &str) -> &str {
        self.0
            .get(k)
            .unwrap_or_else(|| panic!("no column {k}"))
            .as_str()
    }
    pub fn f(&self, k: &str) -> f64 {
        let v = self.s(k);
        match v {
            "inf" => f64::INFINITY,
            "-inf" => f64::NEG_INFINITY,
            "nan" => f64::NAN,
            _ => v
                .parse()
                .unwrap_or_else(|_| panic!("{k} = {v} is not a number")),
        }
    }
    pub fn u(&self, k: &str) -> usize {
        self.s(k).parse().unwrap()
    }
    pub fn b(&self, k: &str) -> bool {
        match self.s(k) {
            "True" | "true" => true,
            "False" | "false" => false,
            v => panic!("{k} = {v} is not a boolean"),
        }
    }
    pub fn v3(&self, x: &str, y: &str, z: &str) -> DVec3 {
        DVec3::new(self.f(x), self.f(y), self.f(z))
    }
}

pub fn read_csv(name: &str) -> Vec<Row> {
    let mut r = csv::Reader::from_path(data_path(name)).expect("reference file present");
    let headers: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            Row(headers
                .iter()
                .cloned()
                .zip(rec.iter().map(String::from))
                .collect())
        })
        .collect()
}

/// The configurations of `configs.csv`: name → (centres, radii), particles in order.
pub fn configs() -> BTreeMap<String, (Vec<DVec3>, Vec<f64>)> {
    let mut m: BTreeMap<String, (Vec<DVec3>, Vec<f64>)> = BTreeMap::new();
    for row in read_csv("configs.csv") {
        let e = m.entry(row.s("config").to_string()).or_default();
        assert_eq!(e.0.len(), row.u("particle"));
        e.0.push(row.v3("x", "y", "z"));
        e.1.push(row.f("R"));
    }
    m
}

/// Relative difference |a − b| / max(|b|, tiny).
pub fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }
}
