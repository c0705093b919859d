//! Waiting for equilibrium under suction (model.md §3.7 "Updates at rest"): `update_at_rest` left out or
//! false is today's run bitwise (and today's resolved scenario); set, a suction step ends in fewer steps and
//! its end state meets the same criteria (i)–(iii), judged here from the run's own monitors, walls and last
//! capillary update, and lies within the equilibrium tolerances of the state the scheduled updates reach.
//! A value that is not a boolean is refused before any work, naming the field.

use std::process::Command;
use unsatdem::lab::setup::initial_world;
use unsatdem::lab::{Run, RunError, RunIo};
use unsatdem::scenario::Scenario;

/// A dense 250-grain sample at 100 kPa, then a desaturation test 0 → 20 → 50 kPa at 100 kPa net stress with
/// the paper's capillary update interval (10,000 steps).
fn scenario(at_rest: &str) -> Scenario {
    let text = format!(
        r#"[sample]
n = 250
seed = 11
initial_porosity = 0.8
[capillary]
update_interval = 10000
[pm]
enabled = false
[output]
series_every = 500
vtk = false
[[stages]]
type = "prepare"
pressure = "100 kPa"
ufr_tolerance = 5e-3
[[stages]]
type = "desaturation"
net_stress = "100 kPa"
suctions = ["0 kPa", "20 kPa", "50 kPa"]
snapshots = false
ufr_tolerance = 5e-3
{at_rest}
"#
    );
    Scenario::from_toml(&text, "test").unwrap()
}

/// The state at the moment a suction step was accepted.
#[derive(Debug, Clone, Copy)]
struct Accepted {
    step: u64,
    suction: f64,
    ufr: f64,
    sigma: [f64; 3],
    force_change: f64,
    strain_change: f64,
    void_ratio: f64,
    volumetric_strain: f64,
}

/// Records every accepted suction step.
#[derive(Default)]
struct Watch(Vec<Accepted>);

impl RunIo for Watch {
    fn checkpoint(&mut self, _: &Run) -> Result<(), RunError> {
        Ok(())
    }
    fn stage_end(&mut self, _: &Run, _: usize) -> Result<(), RunError> {
        Ok(())
    }
    fn desaturation(&mut self, run: &Run) -> Result<(), RunError> {
        let row = run.desat_rows.last().unwrap();
        let w = &run.world;
        let change = run.coupling.last_change;
        self.0.push(Accepted {
            step: row.step,
            suction: row.suction,
            ufr: w.stats.ufr(w.len()),
            sigma: [0, 1, 2].map(|a| w.walls.pair_stress(a)),
            force_change: change.map_or(f64::NAN, |c| c.force_change),
            strain_change: change.map_or(f64::NAN, |c| c.strain_change),
            void_ratio: row.void_ratio,
            volumetric_strain: row.volumetric_strain,
        });
        Ok(())
    }
}

fn run(at_rest: &str) -> (Run, Vec<Accepted>) {
    let s = scenario(at_rest);
    let world = initial_world(&s, std::path::Path::new(".")).unwrap();
    let mut run = Run::new(s, world);
    let mut watch = Watch::default();
    run.run_to_end(&mut watch).unwrap();
    (run, watch.0)
}

/// Steps each suction step took, from the step the previous one was accepted (the first from the start of
/// the test).
fn level_steps(run: &Run, accepted: &[Accepted]) -> Vec<u64> {
    let start = run.summaries[0].end_step;
    let mut from = start;
    accepted
        .iter()
        .map(|a| {
            let n = a.step - from;
            from = a.step;
            n
        })
        .collect()
}

#[test]
fn left_out_or_false_is_todays_run_bitwise() {
    let (absent, rows_absent) = run("");
    let (off, rows_off) = run("update_at_rest = false");
    assert_eq!(
        absent.scenario.to_toml(),
        off.scenario.to_toml(),
        "the resolved scenarios differ"
    );
    assert!(
        !absent.scenario.to_toml().contains("update_at_rest"),
        "a key at its default is left out of the resolved scenario"
    );
    assert_eq!(absent.world.step, off.world.step);
    assert_eq!(absent.coupling.updates, off.coupling.updates);
    let bits = |r: &Run| {
        r.world
            .particles
            .pos
            .iter()
            .flat_map(|p| p.to_array().map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&absent), bits(&off), "final positions differ");
    assert_eq!(absent.series.len(), off.series.len());
    for (a, b) in absent.series.iter().zip(&off.series) {
        assert_eq!(a.step, b.step);
        assert_eq!(
            a.void_ratio.to_bits(),
            b.void_ratio.to_bits(),
            "step {}",
            a.step
        );
        assert_eq!(a.ufr.to_bits(), b.ufr.to_bits(), "step {}", a.step);
    }
    assert_eq!(rows_absent.len(), rows_off.len());
    for (a, b) in rows_absent.iter().zip(&rows_off) {
        assert_eq!(a.step, b.step);
        assert_eq!(a.void_ratio.to_bits(), b.void_ratio.to_bits());
    }
}

#[test]
fn at_rest_updates_end_suction_steps_sooner_in_the_same_equilibrium() {
    let (old, old_rows) = run("");
    let (new, new_rows) = run("update_at_rest = true");
    let stop = new.scenario.stages[1].stop();
    let old_steps = level_steps(&old, &old_rows);
    let new_steps = level_steps(&new, &new_rows);
    assert_eq!(old_rows.len(), 3);
    assert_eq!(new_rows.len(), 3);
    // Under suction (the steps to 20 and 50 kPa) the scheduled updates cost at least 10,000 steps a level.
    for k in 1..3 {
        assert!(old_steps[k] >= 10_000, "old level {k}: {old_steps:?}");
        assert!(
            new_steps[k] < old_steps[k],
            "level {k}: {} steps with updates at rest, {} without",
            new_steps[k],
            old_steps[k]
        );
    }
    let (old_total, new_total): (u64, u64) = (old_steps.iter().sum(), new_steps.iter().sum());
    assert!(
        2 * new_total <= old_total,
        "updates at rest: {new_steps:?}, scheduled only: {old_steps:?}"
    );
    for (k, a) in new_rows.iter().enumerate().skip(1) {
        // (i)–(iii) of model.md §3.7, recomputed from the state at acceptance.
        assert!(a.ufr < stop.ufr_tolerance, "level {k}: {a:?}");
        for s in a.sigma {
            assert!(
                (s / 100e3 - 1.0).abs() <= stop.stress_tolerance,
                "level {k}: {a:?}"
            );
        }
        assert!(a.force_change < 0.01, "level {k}: {a:?}");
        assert!(a.strain_change < 1e-5, "level {k}: {a:?}");
    }
    for (o, n) in old_rows.iter().zip(&new_rows) {
        assert_eq!(o.suction, n.suction);
        // Both are states the criteria accept; the scheduled path waits 10,000 steps more per level, over
        // which a sample at rest by the UFR still creeps (criterion (iii) allows 1e-5 of volume per update
        // gap, model.md §3.7). On this sample the suction steps strain it by ≈ 5e-4 each; the two accepted
        // states lie within a fifth of that (measured: 5e-5 at 20 kPa, 3e-5 at 50 kPa).
        assert!(
            (o.volumetric_strain - n.volumetric_strain).abs() < 1e-4,
            "at {} Pa: ε_v {:.3e} (scheduled) vs {:.3e} (at rest)",
            o.suction,
            o.volumetric_strain,
            n.volumetric_strain
        );
        assert!(
            (o.void_ratio - n.void_ratio).abs() < 2e-4,
            "at {} Pa: e {} vs {}",
            o.suction,
            o.void_ratio,
            n.void_ratio
        );
    }
}

fn refused(case: &str, stages: &str) -> (i32, String) {
    let dir = std::env::temp_dir().join(format!("unsatdem-waiting-{case}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bad.toml");
    std::fs::write(&file, format!("[sample]\nn = 50\n{stages}\n")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_unsatdem"))
        .arg("run")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let created = dir.join("out").exists();
    std::fs::remove_dir_all(&dir).ok();
    assert!(!created, "a refused run wrote its folder");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_value_that_is_not_a_boolean_is_refused_naming_the_field() {
    for (k, stage) in [
        "type = \"desaturation\"\nupdate_at_rest = 1",
        "type = \"triaxial\"\nupdate_at_rest = \"yes\"",
        "type = \"consolidate\"\nupdate_at_rest = 0.5",
    ]
    .iter()
    .enumerate()
    {
        let stages = format!("[[stages]]\ntype = \"prepare\"\n[[stages]]\n{stage}");
        let (code, err) = refused(&format!("rest{k}"), &stages);
        assert_eq!(code, 2, "{stage}: {err}");
        assert!(err.contains("stages[1].update_at_rest"), "{stage}: {err}");
    }
}
