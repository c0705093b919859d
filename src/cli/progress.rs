//! Progress display of a run: a bar on a terminal (stage, stress, steps/s, time left), nothing otherwise.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::Instant;
use unsatdem::lab::Run;

pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    first_step: u64,
}

impl Progress {
    pub fn new(run: &Run) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(run.scenario.stages.len() as u64),
            ProgressDrawTarget::stderr(),
        );
        bar.set_style(
            ProgressStyle::with_template("{spinner} stage {pos}/{len} {msg}")
                .expect("valid template"),
        );
        bar.set_position(run.stage as u64);
        Self {
            bar,
            started: Instant::now(),
            first_step: run.world.step,
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Progress {
    /// Show the run's state (called after every check of the stop criteria).
    pub fn show(&mut self, run: &Run) {
        if self.bar.is_hidden() {
            return;
        }
        let w = &run.world;
        let rate =
            (w.step - self.first_step) as f64 / self.started.elapsed().as_secs_f64().max(1e-9);
        let kind = run
            .scenario
            .stages
            .get(run.stage)
            .map_or("done", |s| s.kind().as_str());
        let detail = match run.axial_strain() {
            Some(strain) => format!(
                " ε_a = {strain:.4}, q = {:.3e} Pa",
                run.series.last().and_then(|r| r.q).unwrap_or(0.0)
            ),
            _ if run.coupling.suction > 0.0 => {
                format!(" s = {:.0} kPa", run.coupling.suction / 1e3)
            }
            _ => String::new(),
        };
        self.bar.set_position(run.stage as u64);
        self.bar.set_message(format!(
            "{kind}{detail}: step {} σ = {:.3e}/{:.3e}/{:.3e} Pa, e = {:.4}, UFR {:.2e}, {:.0} steps/s",
            w.step,
            w.walls.pair_stress(0),
            w.walls.pair_stress(1),
            w.walls.pair_stress(2),
            run.void_ratio(),
            w.stats.ufr(w.len()),
            rate
        ));
        self.bar.tick();
    }
}
