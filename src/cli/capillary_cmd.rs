//! `unsatdem capillary`: the capillary interfaces and forces of a packing at one suction (model.md §3), written as
//! a per-particle table and optionally a per-bridge table, full precision.

use super::refuse;
use anyhow::Context;
use glam::DVec3;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use unsatdem::analysis::{
    AnalysisOptions, AngularDistribution, CapillaryCounts, analyse, capillary_counts,
};
use unsatdem::capillary::{
    CapillaryModel, CapillaryOptions, CapillaryResult, Integration, LineCap, MAX_CONTACT_ANGLE,
    NoToroidalRoot, Pendular, TorqueMode,
};
use unsatdem::geometry::{Aabb, Packing, read_packing};
use unsatdem::snapshot::Snapshot;
use unsatdem::table::{Exp, TableError, table_string};
use unsatdem::units::{Dimension, parse_quantity};

#[derive(clap::Args)]
pub struct Args {
    /// Packing CSV: header `x,y,z,radius` (metres), `#` comment lines allowed.
    #[arg(long)]
    packing: PathBuf,
    /// Matric suction s ≥ 0, with a unit (`50kPa`, `100 kPa`) or a bare number in Pa.
    #[arg(long, allow_hyphen_values = true)]
    suction: String,
    /// Surface tension γ (N/m, or with a unit such as `72.8 mN/m`).
    #[arg(long, default_value = "0.0728", allow_hyphen_values = true)]
    gamma: String,
    /// Fibonacci lattice points per particle (odd, ≥ 101).
    #[arg(long, default_value_t = 4001)]
    lattice: usize,
    /// Isolated bridge without a toroidal root: drop it, or keep its hemisphere caps.
    #[arg(long, value_enum, default_value = "drop")]
    no_toroidal_root: NoRootArg,
    /// Cap whose tangent a contact-line point in several rim bands takes.
    #[arg(long, value_enum, default_value = "deepest")]
    line_cap: LineCapArg,
    /// Whether a DEM run would apply the lattice torque (the table reports it either way).
    #[arg(long, value_enum, default_value = "none")]
    torque: TorqueArg,
    /// Integration of the interface: Fibonacci lattice or exact arcs.
    #[arg(long, value_enum, default_value = "lattice")]
    integration: IntegrationArg,
    /// Contact angle θ, 0 to 80°, with a unit (`30deg`, `0.5rad`) or a bare number in rad.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    contact_angle: String,
    /// How isolated (pendular) bridges are recomputed.
    #[arg(long, value_enum, default_value = "toroidal")]
    pendular: PendularArg,
    /// Per-particle output CSV.
    #[arg(long)]
    out: PathBuf,
    /// Per-bridge output CSV.
    #[arg(long)]
    bridges: Option<PathBuf>,
    /// Summary JSON: counts, pendular liquid volume, mean capillary force and its anisotropy.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// `--pendular`: the names of `capillary.pendular`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub(crate) enum PendularArg {
    Toroidal,
    #[value(name = "young_laplace")]
    YoungLaplace,
    Hemisphere,
}

impl From<PendularArg> for Pendular {
    fn from(p: PendularArg) -> Self {
        match p {
            PendularArg::Toroidal => Pendular::Toroidal,
            PendularArg::YoungLaplace => Pendular::YoungLaplace,
            PendularArg::Hemisphere => Pendular::Hemisphere,
        }
    }
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub(crate) enum NoRootArg {
    Drop,
    Hemisphere,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum LineCapArg {
    Deepest,
    Nearest,
    First,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum TorqueArg {
    None,
    Lattice,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub(crate) enum IntegrationArg {
    Lattice,
    Exact,
}

/// A quantity on the command line: a bare number in SI, or a number with a unit of `dim`.
pub(crate) fn quantity(flag: &str, text: &str, dim: Dimension) -> anyhow::Result<f64> {
    if let Ok(v) = text.trim().parse::<f64>() {
        return Ok(v);
    }
    parse_quantity(text, dim).map_err(|e| refuse(format!("{flag}: {e}")))
}

/// A contact angle on the command line (rad): finite, 0 ≤ θ ≤ 80° (model.md §3.7), else refused naming `flag`.
pub(crate) fn contact_angle(flag: &str, text: &str) -> anyhow::Result<f64> {
    let t = quantity(flag, text, Dimension::Angle)?;
    if !(t.is_finite() && (0.0..=MAX_CONTACT_ANGLE).contains(&t)) {
        return Err(refuse(format!(
            "{flag} {text}: must be finite, between 0 and 80 deg (got {t} rad)"
        )));
    }
    Ok(t)
}

impl From<IntegrationArg> for Integration {
    fn from(i: IntegrationArg) -> Self {
        match i {
            IntegrationArg::Lattice => Integration::Lattice,
            IntegrationArg::Exact => Integration::Exact,
        }
    }
}

impl From<NoRootArg> for NoToroidalRoot {
    fn from(n: NoRootArg) -> Self {
        match n {
            NoRootArg::Drop => NoToroidalRoot::Drop,
            NoRootArg::Hemisphere => NoToroidalRoot::Hemisphere,
        }
    }
}

/// The options named on the command line.
fn options(a: &Args) -> anyhow::Result<CapillaryOptions> {
    let surface_tension = quantity("--gamma", &a.gamma, Dimension::SurfaceTension)?;
    let contact_angle = contact_angle("--contact-angle", &a.contact_angle)?;
    Ok(CapillaryOptions {
        surface_tension,
        lattice: a.lattice,
        integration: a.integration.into(),
        no_toroidal_root: a.no_toroidal_root.into(),
        line_cap: match a.line_cap {
            LineCapArg::Deepest => LineCap::Deepest,
            LineCapArg::Nearest => LineCap::Nearest,
            LineCapArg::First => LineCap::First,
        },
        torque: match a.torque {
            TorqueArg::None => TorqueMode::None,
            TorqueArg::Lattice => TorqueMode::Lattice,
        },
        contact_angle,
        pendular: a.pendular.into(),
    })
}

/// The folder an output file goes into ("." for a bare name).
fn output_folder(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Refuse an output file whose folder cannot be made: its nearest existing ancestor must be a folder
/// (the folder itself is created by [`create_output_folder`] just before writing, as `run --out` does).
pub(crate) fn check_output(flag: &str, path: &Path) -> anyhow::Result<()> {
    let dir = output_folder(path);
    let existing = dir
        .ancestors()
        .find(|d| d.exists() || d.as_os_str().is_empty());
    match existing {
        Some(d) if !d.as_os_str().is_empty() && !d.is_dir() => Err(refuse(format!(
            "{flag} {}: {} is not a directory",
            path.display(),
            d.display()
        ))),
        _ => Ok(()),
    }
}

/// Create the folder of an output file and its parents, if absent.
pub(crate) fn create_output_folder(flag: &str, path: &Path) -> anyhow::Result<()> {
    let dir = output_folder(path);
    std::fs::create_dir_all(dir).map_err(|e| {
        refuse(format!(
            "{flag} {}: cannot create its folder {}: {e}",
            path.display(),
            dir.display()
        ))
    })
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let suction = quantity("--suction", &a.suction, Dimension::Pressure)?;
    if !(suction.is_finite() && suction >= 0.0) {
        return Err(refuse(format!(
            "--suction {}: must be finite and >= 0",
            a.suction
        )));
    }
    let opts = options(&a)?;
    let model = CapillaryModel::new(opts).map_err(refuse)?;
    check_outputs(&a)?;
    // No output over the input packing or over another output (paths compared after canonicalisation).
    unsatdem::atomic::check_outputs(
        &[("--packing", a.packing.as_path())],
        &[
            Some(("--out", a.out.as_path())),
            a.bridges.as_deref().map(|b| ("--bridges", b)),
            a.json.as_deref().map(|j| ("--json", j)),
        ]
        .into_iter()
        .flatten()
        .collect::<Vec<_>>(),
    )
    .map_err(refuse)?;
    // Refuse an option combination this build cannot integrate before reading anything.
    model.compute(&[], &[], suction).map_err(refuse)?;
    let packing = read_packing(&a.packing)
        .map_err(|e| refuse(format!("--packing {}: {e}", a.packing.display())))?;
    let res = model
        .compute(&packing.centres, &packing.radii, suction)
        .map_err(refuse)?;

    create_output_folder("--out", &a.out)?;
    a.bridges
        .iter()
        .try_for_each(|b| create_output_folder("--bridges", b))?;
    a.json
        .iter()
        .try_for_each(|j| create_output_folder("--json", j))?;
    unsatdem::atomic::write_atomic(&a.out, forces_csv(&res)?.as_bytes())
        .with_context(|| format!("writing {}", a.out.display()))?;
    if let Some(b) = &a.bridges {
        unsatdem::atomic::write_atomic(b, bridges_csv(&res, opts.pendular)?.as_bytes())
            .with_context(|| format!("writing {}", b.display()))?;
    }
    if let Some(j) = &a.json {
        let json = serde_json::to_vec_pretty(&json_summary(&packing, &res, suction, &opts))?;
        unsatdem::atomic::write_atomic(j, &json)
            .with_context(|| format!("writing {}", j.display()))?;
    }
    print!("{}", summary(&res, suction, &opts));
    Ok(())
}

/// Every output's folder exists and no two outputs name the same file.
fn check_outputs(a: &Args) -> anyhow::Result<()> {
    let mut outs = vec![("--out", &a.out)];
    outs.extend(a.bridges.iter().map(|b| ("--bridges", b)));
    outs.extend(a.json.iter().map(|j| ("--json", j)));
    for (k, (flag, path)) in outs.iter().enumerate() {
        check_output(flag, path)?;
        if let Some((other, _)) = outs[..k].iter().find(|(_, p)| p == path) {
            return Err(refuse(format!("{other} and {flag} name the same file")));
        }
    }
    Ok(())
}

/// A row of the per-particle table: the force F_c, its pressure and tension parts, the lattice torque
/// and the wetted interface; the field names are the published column names.
#[derive(Default, Serialize)]
#[allow(non_snake_case)]
struct ParticleRow {
    particle: usize,
    Fx: Exp,
    Fy: Exp,
    Fz: Exp,
    Fpx: Exp,
    Fpy: Exp,
    Fpz: Exp,
    Ftx: Exp,
    Fty: Exp,
    Ftz: Exp,
    Tx: Exp,
    Ty: Exp,
    Tz: Exp,
    area: Exp,
    line_length: Exp,
    n_caps: u32,
    n_inside: u32,
    n_line: u32,
}

/// A row of the per-bridge table.
#[derive(Default, Serialize)]
struct BridgeRow {
    i: u32,
    j: u32,
    gap: Exp,
    isolated: bool,
    model: &'static str,
    theta_i: Exp,
    theta_j: Exp,
    r1: Exp,
    r2: Exp,
    volume: Option<Exp>,
    pendular: &'static str,
}

/// `particle,Fx,…,n_line`: one row per particle in packing order, f64 in round-trip form.
pub fn forces_csv(res: &CapillaryResult) -> Result<String, TableError> {
    table_string(res.particles.iter().enumerate().map(|(k, p)| ParticleRow {
        particle: k,
        Fx: Exp(p.force.x),
        Fy: Exp(p.force.y),
        Fz: Exp(p.force.z),
        Fpx: Exp(p.pressure.x),
        Fpy: Exp(p.pressure.y),
        Fpz: Exp(p.pressure.z),
        Ftx: Exp(p.tension.x),
        Fty: Exp(p.tension.y),
        Ftz: Exp(p.tension.z),
        Tx: Exp(p.torque.x),
        Ty: Exp(p.torque.y),
        Tz: Exp(p.torque.z),
        area: Exp(p.area),
        line_length: Exp(p.line_length),
        n_caps: p.n_caps,
        n_inside: p.n_inside,
        n_line: p.n_line,
    }))
}

/// `i,j,gap,isolated,model,theta_i,theta_j,r1,r2,volume,pendular`: one row per bridge, sorted by (i, j);
/// `volume` empty where the bridge has none (hemisphere and cluster caps), `pendular` the option in force.
pub fn bridges_csv(res: &CapillaryResult, pendular: Pendular) -> Result<String, TableError> {
    table_string(res.bridges.iter().map(|b| BridgeRow {
        i: b.i,
        j: b.j,
        gap: Exp(b.gap),
        isolated: b.isolated,
        model: b.model.name(),
        theta_i: Exp(b.theta_i),
        theta_j: Exp(b.theta_j),
        r1: Exp(b.r1),
        r2: Exp(b.r2),
        volume: b.volume.map(Exp),
        pendular: pendular.name(),
    }))
}

/// A few lines for the terminal: counts, the pendular liquid volume, mean caps, and the net capillary force
/// (which need not vanish, model.md §3.6).
fn summary(res: &CapillaryResult, suction: f64, opts: &CapillaryOptions) -> String {
    let n = res.particles.len();
    let c = capillary_counts(res);
    let net = net_force(res);
    let total: f64 = res.particles.iter().map(|p| p.force.length()).sum();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "suction {suction} Pa, gamma {} N/m, lattice {}, {n} particles",
        opts.surface_tension, opts.lattice
    );
    let _ = writeln!(
        s,
        "contact angle {} deg, pendular {}",
        opts.contact_angle.to_degrees(),
        opts.pendular.name()
    );
    let _ = writeln!(
        s,
        "bridges {}: hemisphere {}, toroidal {}, young_laplace {}, pendular_hemisphere {}, ruptured {}, \
         hemisphere_fallback {}",
        c.n_bridges,
        c.n_hemisphere,
        c.n_toroidal,
        c.n_young_laplace,
        c.n_pendular_hemisphere,
        c.n_ruptured,
        c.n_hemisphere_fallback
    );
    let _ = writeln!(
        s,
        "pendular liquid volume {:e} m^3 ({} bridges with a volume)",
        c.pendular_volume,
        res.bridges.iter().filter(|b| b.volume.is_some()).count()
    );
    let _ = writeln!(
        s,
        "caps per particle {:.2}; fully wetted {}, dry {}",
        c.mean_caps, c.n_fully_wetted, c.n_dry
    );
    let _ = writeln!(
        s,
        "net capillary force ({:e}, {:e}, {:e}) N, {:.2e} of the sum of |F|",
        net.x,
        net.y,
        net.z,
        if total > 0.0 {
            net.length() / total
        } else {
            0.0
        }
    );
    let _ = writeln!(
        s,
        "torque column: lattice torque (diagnostic); torque mode {}",
        match opts.torque {
            TorqueMode::None => "none (a DEM run applies no capillary torque)",
            TorqueMode::Lattice => "lattice (a DEM run applies it)",
        }
    );
    s
}

fn net_force(res: &CapillaryResult) -> DVec3 {
    res.particles.iter().fold(DVec3::ZERO, |a, p| a + p.force)
}

/// `--json`: what one capillary update of a packing amounts to, by the analysis of a run's snapshot
/// (model.md §6): counts, pendular liquid volume, mean |F_cap| of wetted particles, the anisotropy of the
/// capillary force directions (θ from z) and the mean capillary stress.
#[derive(Serialize)]
struct JsonSummary {
    suction: f64,
    surface_tension: f64,
    contact_angle: f64,
    pendular: &'static str,
    integration: &'static str,
    lattice: usize,
    particles: usize,
    counts: CapillaryCounts,
    capillary_force_mean: f64,
    capillary_force_anisotropy: AngularDistribution,
    mean_capillary_stress: f64,
    net_force: [f64; 3],
}

fn json_summary(
    packing: &Packing,
    res: &CapillaryResult,
    suction: f64,
    opts: &CapillaryOptions,
) -> JsonSummary {
    // The walls when the file names them, else the spheres' bounding box (the capillary stress's volume).
    let bounds = packing.bounds.unwrap_or_else(|| {
        let lo = packing.centres.iter().zip(&packing.radii);
        let (lo, hi) = lo.fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), (c, &r)| (lo.min(*c - r), hi.max(*c + r)),
        );
        Aabb::new(lo, hi)
    });
    let snap = Snapshot {
        bounds,
        loading_axis: 2,
        positions: packing.centres.clone(),
        radii: packing.radii.clone(),
        capillary_forces: res.particles.iter().map(|p| p.force).collect(),
        suction,
        capillary: Some(res.clone()),
        ..Snapshot::default()
    };
    let a = analyse(&snap, &AnalysisOptions::default());
    JsonSummary {
        suction,
        surface_tension: opts.surface_tension,
        contact_angle: opts.contact_angle,
        pendular: opts.pendular.name(),
        integration: match opts.integration {
            Integration::Lattice => "lattice",
            Integration::Exact => "exact",
        },
        lattice: opts.lattice,
        particles: res.particles.len(),
        counts: capillary_counts(res),
        capillary_force_mean: a.capillary_force_histogram.mean,
        capillary_force_anisotropy: a.anisotropy.capillary_forces,
        mean_capillary_stress: a.stress.capillary.symmetric.mean,
        net_force: net_force(res).to_array(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use unsatdem::capillary::{Bridge, BridgeModel, ParticleInterface};

    #[test]
    fn forces_and_bridges_csv_bytes() {
        let res = CapillaryResult {
            particles: vec![
                ParticleInterface {
                    force: DVec3::new(1e-5, -2.5e-4, 1.0 / 3.0),
                    pressure: DVec3::new(1e20, 0.0, -0.0),
                    tension: DVec3::new(1.0, 12.0, 0.1),
                    torque: DVec3::new(-7e-9, 5e-324, 1e300),
                    area: 3.5e-9,
                    line_length: 2e-4,
                    n_caps: 3,
                    n_inside: 4001,
                    n_line: 17,
                    fully_wetted: true,
                },
                ParticleInterface::default(),
            ],
            bridges: vec![
                Bridge {
                    i: 0,
                    j: 1,
                    gap: -1e-6,
                    isolated: true,
                    model: BridgeModel::Hemisphere,
                    theta_i: 0.5,
                    theta_j: 1.0,
                    r1: 1e-5,
                    r2: -3e-6,
                    volume: None,
                },
                Bridge {
                    i: 1,
                    j: 4,
                    gap: 0.0,
                    isolated: false,
                    model: BridgeModel::Ruptured,
                    theta_i: std::f64::consts::FRAC_PI_2,
                    theta_j: 1e-17,
                    r1: 12.0,
                    r2: 1e21,
                    volume: None,
                },
                Bridge {
                    i: 2,
                    j: 3,
                    gap: 2.5e-7,
                    isolated: true,
                    model: BridgeModel::YoungLaplace,
                    theta_i: 0.25,
                    theta_j: 0.125,
                    r1: 1e-6,
                    r2: 4e-6,
                    volume: Some(1.5e-19),
                },
            ],
        };
        assert_eq!(
            forces_csv(&res).unwrap(),
            "particle,Fx,Fy,Fz,Fpx,Fpy,Fpz,Ftx,Fty,Ftz,Tx,Ty,Tz,area,line_length,n_caps,n_inside,n_line\n\
             0,1e-5,-2.5e-4,3.333333333333333e-1,1e20,0e0,-0e0,1e0,1.2e1,1e-1,-7e-9,5e-324,1e300,\
             3.5e-9,2e-4,3,4001,17\n\
             1,0e0,0e0,0e0,0e0,0e0,0e0,0e0,0e0,0e0,0e0,0e0,0e0,0e0,0e0,0,0,0\n"
        );
        assert_eq!(
            bridges_csv(&res, Pendular::YoungLaplace).unwrap(),
            "i,j,gap,isolated,model,theta_i,theta_j,r1,r2,volume,pendular\n\
             0,1,-1e-6,true,hemisphere,5e-1,1e0,1e-5,-3e-6,,young_laplace\n\
             1,4,0e0,false,ruptured,1.5707963267948966e0,1e-17,1.2e1,1e21,,young_laplace\n\
             2,3,2.5e-7,true,young_laplace,2.5e-1,1.25e-1,1e-6,4e-6,1.5e-19,young_laplace\n"
        );
        let dry = CapillaryResult::default();
        assert_eq!(
            forces_csv(&dry).unwrap(),
            "particle,Fx,Fy,Fz,Fpx,Fpy,Fpz,Ftx,Fty,Ftz,Tx,Ty,Tz,area,line_length,n_caps,n_inside,n_line\n"
        );
        assert_eq!(
            bridges_csv(&dry, Pendular::Toroidal).unwrap(),
            "i,j,gap,isolated,model,theta_i,theta_j,r1,r2,volume,pendular\n"
        );
    }
}
