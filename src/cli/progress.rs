//! Progress of a run: on a terminal one line, redrawn, that fits 100 columns; outside one (a batch job, a
//! redirected log) the same line printed every `--progress-every`. The line is built by `line`, a pure
//! function of a `View`, so its content and width are tested without a terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};
use unsatdem::lab::Run;
use unsatdem::lab::protocol::{Driven, StageProgress};

/// The widest a progress line may be (terminals of 100 columns and more never wrap it).
pub const WIDTH: usize = 100;

/// How often a terminal line is redrawn at most.
const REDRAW: Duration = Duration::from_millis(100);

/// The progress options of `run`, `resume` and `demo`.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct ProgressArgs {
    /// Outside a terminal, print a progress line this often (e.g. 30s, 2min; default 60 s).
    #[arg(long, value_name = "DURATION", default_value = "60s", value_parser = parse_every)]
    pub progress_every: Duration,
}

/// `--progress-every`: a positive number of seconds or minutes (`30s`, `30 s`, `2min`, `1.5 min`, `90`).
pub fn parse_every(text: &str) -> Result<Duration, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let scale = match unit.trim() {
        "" | "s" | "sec" => 1.0,
        "min" | "m" => 60.0,
        "h" => 3600.0,
        u => {
            return Err(format!(
                "unit {u:?}: give seconds or minutes, e.g. 30s or 2min"
            ));
        }
    };
    let value: f64 = number
        .parse()
        .map_err(|_| format!("{t:?} is not a duration: give e.g. 30s or 2min"))?;
    let seconds = value * scale;
    if !(seconds > 0.0 && seconds <= 1e7) {
        return Err(format!(
            "{t:?}: must be more than 0 s and at most 1e7 s (a progress line every that often outside a terminal)"
        ));
    }
    Ok(Duration::from_secs_f64(seconds))
}

/// What a progress line shows: the pure input of `line`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The current stage, from 1.
    pub stage: usize,
    /// Number of stages.
    pub stages: usize,
    /// The stage's kind.
    pub kind: &'static str,
    /// What the stage drives, once it has begun.
    pub progress: Option<StageProgress>,
    /// DEM step.
    pub step: u64,
    /// Measured DEM steps per second in this stage, once measurable.
    pub rate: Option<f64>,
    /// Pair-mean wall stresses (Pa).
    pub sigma: [f64; 3],
    /// Deviator stress of the last row of a shear (Pa).
    pub q: Option<f64>,
    /// Void ratio.
    pub void_ratio: f64,
}

impl View {
    /// The view of `run` now, with the measured `rate`.
    pub fn of(run: &Run, rate: Option<f64>) -> Self {
        let stages = run.scenario.stages.len();
        let w = &run.world;
        Self {
            stage: (run.stage + 1).min(stages),
            stages,
            kind: run
                .scenario
                .stages
                .get(run.stage)
                .map_or("done", |s| s.kind().as_str()),
            progress: run.active.as_ref().map(|a| a.progress(run)),
            step: w.step,
            rate,
            sigma: [
                w.walls.pair_stress(0),
                w.walls.pair_stress(1),
                w.walls.pair_stress(2),
            ],
            q: run
                .axial_strain()
                .and_then(|_| run.series.last().and_then(|r| r.q)),
            void_ratio: run.void_ratio(),
        }
    }
}

/// A stress in kPa with three or four significant digits and never an exponent (`8.12`, `100.3`, `1234`).
pub fn kpa(pa: f64) -> String {
    let v = pa / 1e3;
    let a = v.abs();
    if !v.is_finite() {
        format!("{v}")
    } else if a >= 999.5 {
        format!("{v:.0}")
    } else if a >= 9.995 {
        // The thresholds are where rounding carries a digit over (9.996 is 10.0, not 10.00).
        format!("{v:.1}")
    } else if a >= 0.9995 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

/// A target as written in a scenario: up to two decimals, without trailing zeros (`20`, `2.5`, `0.25`).
fn trimmed(v: f64) -> String {
    let s = format!("{v:.2}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A small ratio in short scientific form (`2.1e-3`, `1e-3`).
fn sci(v: f64) -> String {
    format!("{v:.1e}").replace(".0e", "e")
}

/// A duration in words, to the precision an estimate has (`45 s`, `3 min`, `2 h 05 min`, `3 d 4 h`).
pub fn duration(seconds: f64) -> String {
    if !seconds.is_finite() || seconds >= 99.0 * 86_400.0 {
        return "more than 99 days".into();
    }
    let s = seconds.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3570 => format!("{} min", (s + 30) / 60),
        3570..3600 => "1 h 00 min".into(),
        3600..172_800 => format!("{} h {:02} min", s / 3600, (s % 3600) / 60),
        _ => format!("{} d {} h", s / 86_400, (s % 86_400) / 3600),
    }
}

/// Steps per second, compact (`850`, `12.3k`, `1.2M`).
fn rate(r: f64) -> String {
    if r >= 1e6 {
        format!("{:.1}M", r / 1e6)
    } else if r >= 1e4 {
        format!("{:.1}k", r / 1e3)
    } else {
        format!("{r:.0}")
    }
}

/// What the stage drives and to where: `s 40 kPa (step 3/6): UFR 2.1e-3 → 1e-3`, `s 40 kPa: ε_a 3.20 % →
/// 20 %`, `compression (trial 2/10): σ 8.12 → 10.0 kPa`.
fn driven(p: &StageProgress) -> String {
    let mut context = Vec::with_capacity(2);
    if let Some(s) = p.suction {
        context.push(format!("s {} kPa", trimmed(s / 1e3)));
    }
    // A suction step says so by its suction, a shear by its strain.
    if !(p.phase.starts_with("suction") || p.what == Driven::AxialStrain) {
        context.push(p.phase.to_string());
    }
    let mut head = context.join(", ");
    if let Some(part) = p.part {
        head.push_str(&format!(" ({} {}/{})", part.word, part.index, part.count));
    }
    let body = match p.what {
        Driven::AxialStrain => format!(
            "ε_a {:.2} % → {} %",
            100.0 * p.now,
            trimmed(100.0 * p.target)
        ),
        Driven::Stress => format!("σ {} → {} kPa", kpa(p.now), kpa(p.target)),
        Driven::Ufr => format!("UFR {} → {}", sci(p.now), sci(p.target)),
    };
    format!("{head}: {body}")
}

/// The progress line of `v`, at most `width` characters: the stage (from 1), what it drives and to where,
/// the percentage and the time left where the end is known ("waiting for equilibrium" where it is not), the
/// rate, the stresses in kPa, the void ratio and the step. The least important parts are left out first
/// when the line would be wider.
pub fn line(v: &View, width: usize) -> String {
    let mut parts: Vec<(u8, String)> = Vec::with_capacity(9);
    // (priority: lower is kept longer, text)
    parts.push((0, format!("stage {}/{} {}", v.stage, v.stages, v.kind)));
    match &v.progress {
        Some(p) => {
            parts.push((1, driven(p)));
            if let Some(f) = p.fraction {
                parts.push((2, format!("{:.0} %", 100.0 * f)));
            }
            match (p.steps_left, v.rate) {
                (Some(left), Some(r)) if r > 0.0 => {
                    parts.push((3, format!("{} left", duration(left / r))));
                }
                (Some(_), _) => parts.push((3, "time left: measuring".into())),
                (None, _) => parts.push((3, "waiting for equilibrium".into())),
            }
        }
        None => parts.push((1, "starting".into())),
    }
    if let Some(r) = v.rate {
        parts.push((4, format!("{} steps/s", rate(r))));
    }
    if let Some(q) = v.q {
        parts.push((5, format!("q {} kPa", kpa(q))));
    }
    parts.push((
        6,
        format!(
            "σ {}/{}/{} kPa",
            kpa(v.sigma[0]),
            kpa(v.sigma[1]),
            kpa(v.sigma[2])
        ),
    ));
    parts.push((7, format!("e {:.4}", v.void_ratio)));
    parts.push((8, format!("step {}", v.step)));
    let joined = |parts: &[(u8, String)]| {
        parts
            .iter()
            .map(|p| p.1.as_str())
            .collect::<Vec<_>>()
            .join(" · ")
    };
    let mut text = joined(&parts);
    while text.chars().count() > width && parts.len() > 1 {
        let worst = (0..parts.len())
            .max_by_key(|&i| parts[i].0)
            .expect("parts is not empty");
        parts.remove(worst);
        text = joined(&parts);
    }
    if text.chars().count() > width {
        text = text.chars().take(width.saturating_sub(1)).collect();
        text.push('…');
    }
    text
}

/// How a run's progress is shown: a redrawn line on a terminal, else plain lines every `every`.
pub struct Progress {
    bar: Option<ProgressBar>,
    every: Duration,
    shown: Instant,
    /// Stage summaries already announced.
    reported: usize,
    /// The stage being measured, its first step in this sitting and when that step was seen.
    stage: usize,
    stage_step: u64,
    stage_started: Instant,
}

impl Progress {
    /// The display of `run`'s progress on stderr.
    pub fn new(run: &Run, options: ProgressArgs) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
            bar.set_style(ProgressStyle::with_template("{msg}").expect("valid template"));
            bar
        });
        let now = Instant::now();
        Self {
            bar,
            every: options.progress_every,
            shown: now,
            reported: run.summaries.len(),
            stage: run.stage,
            stage_step: run.world.step,
            stage_started: now,
        }
    }

    /// Print `text` as a line of its own (above the terminal line, which stays).
    pub fn println(&self, text: &str) {
        match &self.bar {
            Some(bar) => bar.println(text),
            None => eprintln!("{text}"),
        }
    }

    /// Announce the stages that ended since the last call, then remove the terminal line.
    pub fn finish(&mut self, run: &Run) {
        self.announce(run);
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }

    /// A line of its own for every stage that has ended since the last call.
    fn announce(&mut self, run: &Run) {
        for (i, s) in run.summaries.iter().enumerate().skip(self.reported) {
            self.println(&format!(
                "stage {}/{} {} done at step {}: σ {}/{}/{} kPa, e {:.4}",
                i + 1,
                run.scenario.stages.len(),
                s.kind.as_str(),
                s.end_step,
                kpa(s.sigma[0]),
                kpa(s.sigma[1]),
                kpa(s.sigma[2]),
                s.void_ratio
            ));
        }
        self.reported = run.summaries.len();
    }

    /// Show the run's state (called after every check of the stop criteria): redrawn at most every
    /// `REDRAW` on a terminal, printed every `every` otherwise; a line of its own when a stage ends.
    pub fn show(&mut self, run: &Run) {
        let now = Instant::now();
        self.announce(run);
        if run.stage != self.stage {
            self.stage = run.stage;
            self.stage_step = run.world.step;
            self.stage_started = now;
        }
        let due = match &self.bar {
            Some(_) => now.duration_since(self.shown) >= REDRAW,
            None => now.duration_since(self.shown) >= self.every,
        };
        if !due {
            return;
        }
        self.shown = now;
        let seconds = now.duration_since(self.stage_started).as_secs_f64();
        let steps = run.world.step.saturating_sub(self.stage_step);
        let measured = (steps > 0 && seconds > 0.0).then(|| steps as f64 / seconds);
        let text = line(&View::of(run, measured), WIDTH);
        match &self.bar {
            Some(bar) => bar.set_message(text),
            None => eprintln!("{text}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use unsatdem::lab::protocol::Part;

    fn shear() -> View {
        View {
            stage: 3,
            stages: 3,
            kind: "triaxial",
            progress: Some(StageProgress {
                phase: "shearing",
                suction: Some(40e3),
                part: None,
                what: Driven::AxialStrain,
                now: 0.032,
                target: 0.2,
                fraction: Some(0.16),
                steps_left: Some(84_000.0),
            }),
            step: 1_234_567,
            rate: Some(1400.0),
            sigma: [101_234.0, 50_012.0, 49_987.0],
            q: Some(51_222.0),
            void_ratio: 0.6523,
        }
    }

    #[test]
    fn a_shear_line_says_stage_strain_percentage_time_left_and_kpa() {
        let l = line(&shear(), WIDTH);
        assert!(
            l.starts_with("stage 3/3 triaxial · s 40 kPa: ε_a 3.20 % → 20 % · "),
            "{l}"
        );
        assert!(l.contains(" 16 % "), "{l}");
        // 84,000 steps at 1,400 steps/s.
        assert!(l.contains("1 min left"), "{l}");
        assert!(l.contains("1400 steps/s"), "{l}");
        assert!(l.contains("q 51.2 kPa"), "{l}");
        assert!(line(&shear(), 200).contains(" · σ 101.2/50.0/50.0 kPa · e 0.6523 · step 1234567"));
        assert!(
            l.chars().count() <= WIDTH,
            "{} columns: {l}",
            l.chars().count()
        );
        assert!(
            !l.contains("e+") && !l.contains("e-") && !l.contains(" Pa"),
            "{l}"
        );
    }

    #[test]
    fn an_equilibrium_waits_and_invents_no_time() {
        let v = View {
            stage: 2,
            stages: 3,
            kind: "desaturation",
            progress: Some(StageProgress {
                phase: "suction step",
                suction: Some(40e3),
                part: Some(Part {
                    word: "step",
                    index: 3,
                    count: 6,
                }),
                what: Driven::Ufr,
                now: 2.1e-3,
                target: 1e-3,
                fraction: None,
                steps_left: None,
            }),
            q: None,
            ..shear()
        };
        let l = line(&v, WIDTH);
        assert!(
            l.starts_with("stage 2/3 desaturation · s 40 kPa (step 3/6): UFR 2.1e-3 → 1e-3"),
            "{l}"
        );
        assert!(l.contains("waiting for equilibrium"), "{l}");
        assert!(!l.contains(" left") && !l.contains(" %"), "{l}");
        let v = View {
            progress: Some(StageProgress {
                phase: "compression",
                suction: None,
                part: None,
                what: Driven::Stress,
                now: 8123.0,
                target: 10e3,
                fraction: None,
                steps_left: None,
            }),
            ..v
        };
        assert!(line(&v, WIDTH).contains("compression: σ 8.12 → 10.0 kPa"));
    }

    #[test]
    fn long_values_still_fit_the_width() {
        let v = View {
            stage: 12,
            stages: 12,
            step: u64::MAX,
            rate: Some(123_456_789.0),
            sigma: [1.234e15, -9.87e14, f64::NAN],
            q: Some(-4.4e17),
            void_ratio: 1e9,
            progress: Some(StageProgress {
                suction: Some(1.5e12),
                part: Some(Part {
                    word: "trial",
                    index: 10,
                    count: 10,
                }),
                now: 123.456,
                target: 9e9,
                steps_left: Some(1e30),
                ..shear().progress.unwrap()
            }),
            ..shear()
        };
        for width in [WIDTH, 80, 40, 10] {
            let l = line(&v, width);
            assert!(l.chars().count() <= width, "{width}: {l}");
            assert!(
                l.starts_with(&"stage 12/12 triaxial"[..width.min(10) - 1]),
                "{l}"
            );
        }
        let l = line(&v, WIDTH);
        assert!(!l.contains("e+") && !l.contains("e1"), "{l}");
        // The least important parts go first.
        assert!(!l.contains("step 1844"), "{l}");
    }

    #[test]
    fn stresses_have_sensible_precision_and_no_exponent() {
        assert_eq!(kpa(8123.0), "8.12");
        assert_eq!(kpa(10e3), "10.0");
        assert_eq!(kpa(9999.7), "10.0");
        assert_eq!(kpa(999.8), "1.00");
        assert_eq!(kpa(100_300.0), "100.3");
        assert_eq!(kpa(1_234_400.0), "1234");
        assert_eq!(kpa(1.5e9), "1500000");
        assert_eq!(kpa(12.0), "0.012");
        assert_eq!(duration(45.2), "45 s");
        assert_eq!(duration(200.0), "3 min");
        assert_eq!(duration(3580.0), "1 h 00 min");
        assert_eq!(duration(7500.0), "2 h 05 min");
        assert_eq!(duration(1e12), "more than 99 days");
    }

    #[test]
    fn progress_every_takes_seconds_and_minutes_and_refuses_zero() {
        assert_eq!(parse_every("30s"), Ok(Duration::from_secs(30)));
        assert_eq!(parse_every("30 s"), Ok(Duration::from_secs(30)));
        assert_eq!(parse_every("2min"), Ok(Duration::from_secs(120)));
        assert_eq!(parse_every("1.5 min"), Ok(Duration::from_secs(90)));
        assert_eq!(parse_every("90"), Ok(Duration::from_secs(90)));
        for bad in ["0", "0s", "-5s", "s", "10 parsecs", "1e400s"] {
            assert!(parse_every(bad).is_err(), "{bad} accepted");
        }
    }
}
