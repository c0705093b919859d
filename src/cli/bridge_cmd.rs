//! `unsatdem bridge`: force–gap curves of one pair of spheres from the capillary model itself (model.md §3):
//! at every gap the two spheres go through `CapillaryModel::compute` as a packing of two, for each pendular
//! model and contact angle asked for, and the forces, filling angles and liquid volume are tabulated.

use super::capillary_cmd::{
    IntegrationArg, NoRootArg, check_output, contact_angle, create_output_folder, quantity,
};
use super::refuse;
use anyhow::Context;
use glam::DVec3;
use serde::Serialize;
use std::path::PathBuf;
use unsatdem::capillary::{
    BridgeModel, CapillaryModel, CapillaryOptions, CapillaryResult, Pendular,
};
use unsatdem::output::plots::figures::{Curve, ForceGapCurve, force_gap};
use unsatdem::output::plots::{HEIGHT, Style, WIDTH, write_png};
use unsatdem::table::{Exp, table_string};
use unsatdem::units::Dimension;

/// The models of `--pendular all`, in table order.
const ALL: [Pendular; 3] = [
    Pendular::Hemisphere,
    Pendular::Toroidal,
    Pendular::YoungLaplace,
];

/// Most gaps of one `--gaps` range.
const MAX_GAPS: usize = 100_000;

#[derive(clap::Args)]
pub struct Args {
    /// Radii R_A,R_B of the two spheres, with units (`10um,30um`) or bare numbers in m.
    #[arg(long, allow_hyphen_values = true)]
    radii: String,
    /// Matric suction s > 0, with a unit (`50kPa`) or a bare number in Pa.
    #[arg(long, allow_hyphen_values = true)]
    suction: String,
    /// Surface tension γ (N/m, or with a unit such as `72.8 mN/m`).
    #[arg(long, default_value = "0.0728", allow_hyphen_values = true)]
    gamma: String,
    /// Contact angles θ, comma-separated, each 0 to 80° (`0,40deg`); a bare number is in rad.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    contact_angle: String,
    /// Gaps `FROM:TO:N` (N evenly spaced gaps, both ends included; a negative gap is an overlap).
    #[arg(long, allow_hyphen_values = true)]
    gaps: String,
    /// Pendular models, comma-separated (`hemisphere`, `toroidal`, `young_laplace`) or `all`.
    #[arg(long, default_value = "all")]
    pendular: String,
    /// Integration of the interface: exact arcs (no lattice noise) or the Fibonacci lattice.
    #[arg(long, value_enum, default_value = "exact")]
    integration: IntegrationArg,
    /// Fibonacci lattice points per particle (odd, ≥ 101) for `--integration lattice`.
    #[arg(long, default_value_t = 4001)]
    lattice: usize,
    /// Isolated bridge without a toroidal root: drop it, or keep its hemisphere caps.
    #[arg(long, value_enum, default_value = "drop")]
    no_toroidal_root: NoRootArg,
    /// Output CSV: one row per contact angle × pendular model × gap.
    #[arg(long)]
    out: PathBuf,
    /// PNG of the force on A against the gap, one curve per model and contact angle.
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// What the command line asks for, checked.
struct Request {
    radii: [f64; 2],
    suction: f64,
    angles: Vec<f64>,
    gaps: Vec<f64>,
    models: Vec<Pendular>,
    base: CapillaryOptions,
}

/// A row of the output table. Forces are along the axis A→B, attraction positive, so that they equal for an
/// exact bridge; angles in rad, volume in m³; empty where no bridge wets the pair.
#[derive(Default, Serialize)]
struct Row {
    gap: Exp,
    contact_angle: Exp,
    pendular: &'static str,
    model: &'static str,
    force_a: Exp,
    force_b: Exp,
    theta_a: Option<Exp>,
    theta_b: Option<Exp>,
    volume: Option<Exp>,
}

/// The `FROM:TO:N` range of `--gaps` (m).
fn gaps(text: &str) -> anyhow::Result<Vec<f64>> {
    let bad = |why: &str| refuse(format!("--gaps {text}: {why}"));
    let parts: Vec<&str> = text.split(':').collect();
    let [from, to, n] = parts[..] else {
        return Err(bad("expected FROM:TO:N, e.g. -1um:3um:81"));
    };
    let from = quantity("--gaps", from, Dimension::Length)?;
    let to = quantity("--gaps", to, Dimension::Length)?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| bad("N must be a whole number"))?;
    if !(from.is_finite() && to.is_finite()) {
        return Err(bad("FROM and TO must be finite"));
    }
    match n {
        0 => Err(bad("N must be at least 1")),
        1 if from == to => Ok(vec![from]),
        1 => Err(bad("one gap needs FROM = TO")),
        n if n > MAX_GAPS => Err(bad("N must be at most 100000")),
        _ if from >= to => Err(bad("FROM must be below TO")),
        n => {
            let step = (to - from) / (n - 1) as f64;
            let mut g: Vec<f64> = (0..n).map(|k| from + step * k as f64).collect();
            g[n - 1] = to;
            Ok(g)
        }
    }
}

/// The models of `--pendular`.
fn models(text: &str) -> anyhow::Result<Vec<Pendular>> {
    if text.trim() == "all" {
        return Ok(ALL.to_vec());
    }
    let mut out = Vec::new();
    for name in text.split(',').map(str::trim) {
        let Some(m) = ALL.iter().find(|m| m.name() == name) else {
            return Err(refuse(format!(
                "--pendular {text}: unknown model {name:?} (hemisphere, toroidal, young_laplace or all)"
            )));
        };
        if !out.contains(m) {
            out.push(*m);
        }
    }
    Ok(out)
}

fn request(a: &Args) -> anyhow::Result<Request> {
    let radii: Vec<f64> = a
        .radii
        .split(',')
        .map(|r| quantity("--radii", r, Dimension::Length))
        .collect::<anyhow::Result<_>>()?;
    let [ra, rb] = radii[..] else {
        return Err(refuse(format!(
            "--radii {}: expected two radii R_A,R_B",
            a.radii
        )));
    };
    if !(ra.is_finite() && ra > 0.0 && rb.is_finite() && rb > 0.0) {
        return Err(refuse(format!(
            "--radii {}: must be positive and finite",
            a.radii
        )));
    }
    let suction = quantity("--suction", &a.suction, Dimension::Pressure)?;
    if !(suction.is_finite() && suction > 0.0) {
        return Err(refuse(format!(
            "--suction {}: must be finite and > 0 (at s = 0 the pair is under water, no bridge)",
            a.suction
        )));
    }
    let angles: Vec<f64> = a
        .contact_angle
        .split(',')
        .map(|t| contact_angle("--contact-angle", t))
        .collect::<anyhow::Result<_>>()?;
    let gaps = gaps(&a.gaps)?;
    // model.md §3.1: the caps need d > |R_A − R_B|, i.e. neither sphere inside the other.
    if gaps[0] <= -2.0 * ra.min(rb) {
        return Err(refuse(format!(
            "--gaps {}: a gap of {:e} m puts one sphere inside the other (gaps must exceed -2·min(R_A, R_B))",
            a.gaps, gaps[0]
        )));
    }
    let gamma = quantity("--gamma", &a.gamma, Dimension::SurfaceTension)?;
    let base = CapillaryOptions {
        surface_tension: gamma,
        lattice: a.lattice,
        integration: a.integration.into(),
        no_toroidal_root: a.no_toroidal_root.into(),
        ..CapillaryOptions::default()
    };
    Ok(Request {
        radii: [ra, rb],
        suction,
        angles,
        gaps,
        models: models(&a.pendular)?,
        base,
    })
}

/// The row of one gap: A at the origin, B on +x.
fn row(res: &CapillaryResult, gap: f64, theta: f64, pendular: Pendular) -> Row {
    let bridge = res.bridges.first();
    let wets = bridge.filter(|b| b.model != BridgeModel::Ruptured);
    Row {
        gap: Exp(gap),
        contact_angle: Exp(theta),
        pendular: pendular.name(),
        model: bridge.map_or("none", |b| b.model.name()),
        force_a: Exp(res.particles[0].force.x),
        // 0 − x rather than −x: a dry pair reads 0, not −0.
        force_b: Exp(0.0 - res.particles[1].force.x),
        theta_a: wets.map(|b| Exp(b.theta_i)),
        theta_b: wets.map(|b| Exp(b.theta_j)),
        volume: bridge.and_then(|b| b.volume).map(Exp),
    }
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let q = request(&a)?;
    check_output("--out", &a.out)?;
    if let Some(p) = &a.plot {
        check_output("--plot", p)?;
        if *p == a.out {
            return Err(refuse("--plot and --out name the same file"));
        }
    }
    // Outputs that are folders, or the same file by another path, are refused before any work.
    unsatdem::atomic::check_outputs(
        &[],
        &[
            Some(("--out", a.out.as_path())),
            a.plot.as_deref().map(|p| ("--plot", p)),
        ]
        .into_iter()
        .flatten()
        .collect::<Vec<_>>(),
    )
    .map_err(refuse)?;
    let [ra, rb] = q.radii;
    let radii = [ra, rb];
    let mut rows = Vec::with_capacity(q.angles.len() * q.models.len() * q.gaps.len());
    let mut curves = Vec::new();
    for (k, &theta) in q.angles.iter().enumerate() {
        for &pendular in &q.models {
            let opts = CapillaryOptions {
                contact_angle: theta,
                pendular,
                ..q.base
            };
            let model = CapillaryModel::new(opts).map_err(refuse)?;
            let mut points = Vec::with_capacity(q.gaps.len());
            for &gap in &q.gaps {
                let centres = [DVec3::ZERO, DVec3::new(ra + rb + gap, 0.0, 0.0)];
                let res = model
                    .compute(&centres, &radii, q.suction)
                    .map_err(|e| refuse(format!("gap {gap:e} m: {e}")))?;
                let r = row(&res, gap, theta, pendular);
                points.push((gap, r.force_a.0));
                rows.push(r);
            }
            curves.push(ForceGapCurve {
                // The legend draws every line solid, so the label says which are dashed.
                curve: Curve::new(
                    format!(
                        "{} θ = {}°{}",
                        pendular.name(),
                        round(theta.to_degrees()),
                        if k > 0 { " (dashed)" } else { "" }
                    ),
                    points,
                ),
                colour: ALL.iter().position(|m| *m == pendular).unwrap_or(0),
                style: [Style::Line, Style::Dashed][k.min(1)],
            });
        }
    }
    let n_rows = rows.len();
    create_output_folder("--out", &a.out)?;
    if let Some(p) = &a.plot {
        create_output_folder("--plot", p)?;
    }
    unsatdem::atomic::write_atomic(&a.out, table_string(rows)?.as_bytes())
        .with_context(|| format!("writing {}", a.out.display()))?;
    if let Some(p) = &a.plot {
        let title = format!(
            "Force on sphere A: radii {} µm and {} µm, s = {} kPa",
            round(ra * 1e6),
            round(rb * 1e6),
            round(q.suction * 1e-3)
        );
        write_png(&force_gap(&title, &curves), p, WIDTH, HEIGHT)
            .with_context(|| format!("writing {}", p.display()))?;
    }
    println!(
        "{n_rows} rows: {} contact angle(s) × {} model(s) × {} gaps",
        q.angles.len(),
        q.models.len(),
        q.gaps.len()
    );
    Ok(())
}

/// A label's number: at most three decimals, no trailing zeros.
fn round(x: f64) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_ranges_include_both_ends() {
        let g = gaps("-1um:3um:5").unwrap();
        assert_eq!(g.len(), 5);
        for (x, want) in g.iter().zip([-1e-6, 0.0, 1e-6, 2e-6, 3e-6]) {
            assert!((x - want).abs() <= 1e-21, "{x} against {want}");
        }
        assert_eq!((g[0], g[4]), (-1e-6, 3e-6));
        assert_eq!(gaps("2e-7:2e-7:1").unwrap(), vec![2e-7]);
        for bad in [
            "1um:0um:3",
            "0:1um",
            "0:1um:0",
            "0:1um:x",
            "0:NaN:3",
            "0:1um:1",
            "0:1 grad:3",
        ] {
            assert!(gaps(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn model_lists_are_names_or_all() {
        assert_eq!(models("all").unwrap(), ALL.to_vec());
        assert_eq!(
            models("young_laplace, toroidal,toroidal").unwrap(),
            vec![Pendular::YoungLaplace, Pendular::Toroidal]
        );
        assert!(models("fisher").is_err());
        assert_eq!(round(40.0), "40");
        assert_eq!(round(12.5), "12.5");
    }
}
