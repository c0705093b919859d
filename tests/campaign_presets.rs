//! The presets built on the paper's matrix (issue 15, model.md §5.4 "Rate control", §5.6 "Replicates"):
//! `paper-fast.toml` is `paper.toml` job for job with only the shear's rate control and the suction
//! levels' `update_at_rest` changed, and `paper-replicates.toml` is `paper-fast.toml` once per seed 1, 2
//! and 3.

use std::path::Path;
use unsatdem::campaign::{JobKind, Plan};
use unsatdem::scenario::{RateControl, Stage};

fn preset(name: &str) -> Plan {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("campaigns")
        .join(name);
    unsatdem::campaign::load_plan(&path).unwrap().1
}

/// A job's scenario with the fields a preset may change set back to the paper's, as TOML.
fn as_paper(job: &unsatdem::campaign::Job) -> String {
    let mut s = job.scenario.clone();
    s.name = String::new();
    s.sample.seed = 0;
    s.sample.from = None;
    for st in &mut s.stages {
        match st {
            Stage::Triaxial(t) => {
                t.rate_control = RateControl::Fixed;
                t.update_at_rest = false;
            }
            Stage::Desaturation(d) => d.update_at_rest = false,
            _ => {}
        }
    }
    s.to_toml()
}

#[test]
fn paper_fast_is_the_paper_with_rate_control() {
    let paper = preset("paper.toml");
    let fast = preset("paper-fast.toml");
    assert_eq!(paper.jobs.len(), fast.jobs.len());
    for (p, f) in paper.jobs.iter().zip(&fast.jobs) {
        assert_eq!((&p.name, p.kind), (&f.name, f.kind));
        assert_eq!(f.scenario.sample.seed, p.scenario.sample.seed);
        if let Stage::Triaxial(t) = &f.scenario.stages[0] {
            assert_eq!(t.rate_control, RateControl::Inertial, "{}", f.name);
            assert_eq!((t.inertial_number, t.max_strain_per_step), (5e-4, 5e-6));
            assert!(t.update_at_rest, "{}", f.name);
        }
        if let Stage::Desaturation(d) = &f.scenario.stages[0] {
            assert!(d.update_at_rest);
        }
        assert_eq!(as_paper(p), as_paper(f), "{}", f.name);
    }
}

#[test]
fn paper_replicates_is_paper_fast_per_seed() {
    let fast = preset("paper-fast.toml");
    let rep = preset("paper-replicates.toml");
    assert_eq!(rep.jobs.len(), 3 * fast.jobs.len());
    for f in &fast.jobs {
        let copies: Vec<_> = rep
            .jobs
            .iter()
            .filter(|r| {
                (r.kind, &r.density, &r.cell) == (f.kind, &f.density, &f.cell)
                    && as_paper(r) == as_paper(f)
            })
            .collect();
        let mut seeds: Vec<u64> = copies.iter().map(|r| r.scenario.sample.seed).collect();
        seeds.sort_unstable();
        assert_eq!(seeds, [1, 2, 3], "{}", f.name);
        for r in copies {
            assert_eq!(
                r.replicate.as_deref(),
                Some(r.scenario.sample.seed.to_string().as_str())
            );
            if r.kind == JobKind::Triaxial {
                let parent = &rep.jobs[r.parent.unwrap()];
                assert_eq!(parent.scenario.sample.seed, r.scenario.sample.seed);
            }
        }
    }
}
