//! `unsatdem pm`: the pore-morphology water-retention curve of a packing (model.md §4): the drying
//! (drainage) curve, the wetting (imbibition) curve or a drying–wetting loop, written as a CSV table and a
//! JSON summary with the van Genuchten fit of each branch; optional VTK images of the phases.

use super::capillary_cmd::{check_output, create_output_folder};
use super::refuse;
use anyhow::{Context, Result};
use glam::DVec3;
use serde::Serialize;
use std::path::{Path, PathBuf};
use unsatdem::atomic::write_atomic;
use unsatdem::capillary::MAX_CONTACT_ANGLE;
use unsatdem::geometry::{Aabb, Packing, read_packing};
use unsatdem::pore::{
    Access, FACES, FaceBoundary, Opening, PhaseImage, PmCurve, PmError, PmOptions, PmPath, PmStep,
    Trapping, drainage_curve, loop_curves, memory_estimate, wetting_curve,
};
use unsatdem::table::{Plain, TableError, table_string};
use unsatdem::units::{Angle, Length, Pressure, SurfaceTension};

/// The options, boxed so that the command enum stays small.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    inner: Box<PmArgs>,
}

#[derive(clap::Args)]
pub struct PmArgs {
    /// Packing CSV (x,y,z,radius in m).
    #[arg(long)]
    packing: PathBuf,
    /// Sample box x0,y0,z0,x1,y1,z1: six lengths with units or bare metres, one comma list (as
    /// `bench --box`); default: the packing's `# box` line.
    #[arg(long = "box", value_delimiter = ',', allow_hyphen_values = true)]
    bounds: Option<Vec<String>>,
    /// Voxel size (default R_min/6), e.g. `1um`.
    #[arg(long, allow_hyphen_values = true)]
    voxel: Option<String>,
    /// Suctions, comma-separated, e.g. `5kPa,10kPa,20kPa`.
    #[arg(long, allow_hyphen_values = true)]
    suctions: String,
    /// `none` (default) or `faces=x-,x+,y-,y+,z-,z+` (gas inlets, any subset).
    #[arg(long, default_value = "none")]
    access: String,
    /// Box faces for the distance transform: `solid` (default) or `open`.
    #[arg(long, default_value = "solid")]
    walls: String,
    /// `balls` (default: the opening per suction) or `thickness` (one local-thickness map).
    #[arg(long, default_value = "balls")]
    opening: String,
    /// Print the van Genuchten fit of each branch (it is always in the JSON).
    #[arg(long)]
    fit: bool,
    /// `drying` (default: the drainage curve from saturation), `wetting` (the imbibition curve from the
    /// dry state, liquid entering through --access) or `loop` (drying over --suctions, then wetting back).
    #[arg(long, default_value = "drying")]
    path: String,
    /// Air cut off from its reservoir on wetting: `none` (default) or `air` (it stays: residual air; the
    /// air leaves through the faces opposite the --access faces).
    #[arg(long, default_value = "none")]
    trapping: String,
    /// Surface tension (default 0.0728 N/m).
    #[arg(long, default_value = "0.0728 N/m", allow_hyphen_values = true)]
    gamma: String,
    /// Contact angle of the liquid on the grains, e.g. `30deg` or `0.5rad` (a bare number is rad; default
    /// 0, at most 80deg): the interface radius is r = 2γ·cos θ/s.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    contact_angle: String,
    /// Output CSV.
    #[arg(long)]
    out: PathBuf,
    /// Output JSON (default: --out with extension .json).
    #[arg(long)]
    json: Option<PathBuf>,
    /// Suctions (from --suctions) at which to write a phase image `<out>_phase_<s>Pa.vti`.
    #[arg(long)]
    vti: Option<String>,
    /// Refuse grids estimated above this memory, e.g. `4GB` (default: the available memory).
    #[arg(long)]
    max_memory: Option<String>,
    /// Spacing of the surface samples, in voxels (default 1).
    #[arg(long, default_value_t = 1.0)]
    sample_spacing: f64,
}

fn bad(option: &str, value: &str, reason: impl std::fmt::Display) -> anyhow::Error {
    refuse(format!("{option} {value}: {reason}"))
}

/// A quantity in SI: a bare number (taken as SI, model.md §1) or a number with a unit of `T`.
fn quantity<T: std::str::FromStr>(option: &str, text: &str, si: impl Fn(T) -> f64) -> Result<f64>
where
    T::Err: std::fmt::Display,
{
    let t = text.trim();
    if let Ok(v) = t.parse::<f64>() {
        return Ok(v);
    }
    t.parse::<T>().map(si).map_err(|e| bad(option, text, e))
}

fn parse_list<T: std::str::FromStr>(
    option: &str,
    text: &str,
    si: impl Fn(T) -> f64 + Copy,
) -> Result<Vec<f64>>
where
    T::Err: std::fmt::Display,
{
    text.split(',')
        .map(|p| quantity::<T>(option, p, si).map_err(|e| bad(option, text, e)))
        .collect()
}

/// `--contact-angle`: an angle (a bare number in rad) from 0 to 80deg (model.md §4).
fn parse_contact_angle(text: &str) -> Result<f64> {
    let t = quantity::<Angle>("--contact-angle", text, Angle::si)?;
    if !(t.is_finite() && (0.0..=MAX_CONTACT_ANGLE).contains(&t)) {
        return Err(bad(
            "--contact-angle",
            text,
            "must be finite, between 0 and 80deg",
        ));
    }
    Ok(t)
}

fn parse_access(text: &str) -> Result<Access> {
    if text == "none" {
        return Ok(Access::None);
    }
    let Some(list) = text.strip_prefix("faces=") else {
        return Err(bad(
            "--access",
            text,
            "expected `none` or `faces=x-,x+,...`",
        ));
    };
    let mut faces = [false; 6];
    for f in list.split(',').map(str::trim) {
        let Some(i) = FACES.iter().position(|&n| n == f) else {
            return Err(bad(
                "--access",
                text,
                format!("unknown face `{f}` (faces: {})", FACES.join(", ")),
            ));
        };
        faces[i] = true;
    }
    Ok(Access::Faces(faces))
}

/// Bytes with an optional decimal or binary suffix.
fn parse_bytes(text: &str) -> Result<u64> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let factor = match unit.trim() {
        "" | "B" => 1.0,
        "kB" | "KB" => 1e3,
        "MB" => 1e6,
        "GB" => 1e9,
        "KiB" => 1024.0,
        "MiB" => 1024f64.powi(2),
        "GiB" => 1024f64.powi(3),
        u => {
            return Err(bad(
                "--max-memory",
                text,
                format!("unknown unit `{u}` (B, kB, MB, GB, KiB, MiB, GiB)"),
            ));
        }
    };
    let v: f64 = num
        .parse()
        .map_err(|_| bad("--max-memory", text, "not a number"))?;
    if v.is_nan() || v <= 0.0 {
        return Err(bad("--max-memory", text, "must be positive"));
    }
    Ok((v * factor) as u64)
}

/// MemAvailable of /proc/meminfo, if the system tells.
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn phase_image_path(out: &Path, suction: f64) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!("{stem}_phase_{suction}Pa.vti"))
}

/// A box argument `x0,y0,z0,x1,y1,z1` (`pm --box`, `bench --box`): six lengths, each with a unit or a bare
/// number in metres, as one comma list (clap splits it at the commas).
pub(crate) fn box_arg(flag: &str, values: &[String]) -> Result<Aabb> {
    let text = values.join(",");
    if values.len() != 6 {
        return Err(bad(flag, &text, "expected six lengths x0,y0,z0,x1,y1,z1"));
    }
    let v = values
        .iter()
        .map(|p| quantity::<Length>(flag, p, Length::si).map_err(|e| bad(flag, &text, e)))
        .collect::<Result<Vec<f64>>>()?;
    let b = Aabb::new(DVec3::new(v[0], v[1], v[2]), DVec3::new(v[3], v[4], v[5]));
    if !(b.lo.is_finite() && b.hi.is_finite() && b.is_valid()) {
        return Err(bad(flag, &text, "needs x0 < x1, y0 < y1, z0 < z1"));
    }
    Ok(b)
}

/// `--box`, or the packing's `# box` line.
fn sample_box(args: &PmArgs, packing: &Packing) -> Result<Aabb> {
    match &args.bounds {
        Some(values) => box_arg("--box", values),
        None => packing.bounds.ok_or_else(|| {
            bad(
                "--box",
                "(missing)",
                "the packing has no `# box` line; give --box",
            )
        }),
    }
}

/// `--voxel`, or the default for the packing; refused when coarser than the spheres or the box.
fn voxel_size(args: &PmArgs, packing: &Packing, bounds: &Aabb) -> Result<f64> {
    let voxel = match &args.voxel {
        Some(text) => {
            let h = quantity::<Length>("--voxel", text, Length::si)?;
            if !(h.is_finite() && h > 0.0) {
                return Err(bad("--voxel", text, "must be a positive length"));
            }
            h
        }
        None => PmOptions::default_voxel(packing),
    };
    // A voxel coarser than the spheres, or than the box, leaves no pore to drain: Sr would be NaN.
    let d_min = 2.0 * packing.radii.iter().copied().fold(f64::INFINITY, f64::min);
    let side = (bounds.hi - bounds.lo).min_element();
    unsatdem::scenario::check_voxel("--voxel", voxel, d_min, Some(side)).map_err(|e| match e {
        unsatdem::scenario::ScenarioError::Invalid { value, reason, .. } => {
            bad("--voxel", &value, reason)
        }
        e => refuse(e),
    })?;
    Ok(voxel)
}

/// The outputs' folders can be made, and no output is the input packing or another output (paths compared
/// after canonicalisation).
fn check_paths(args: &PmArgs, json_path: &PathBuf) -> Result<()> {
    check_folders(&[("--out", &args.out), ("--json", json_path)])?;
    unsatdem::atomic::check_outputs(
        &[("--packing", args.packing.as_path())],
        &[
            ("--out", args.out.as_path()),
            ("--json", json_path.as_path()),
        ],
    )
    .map_err(refuse)
}

/// Refuse an output whose folder cannot be made.
fn check_folders(paths: &[(&str, &PathBuf)]) -> Result<()> {
    paths.iter().try_for_each(|(flag, p)| check_output(flag, p))
}

/// `--vti`: the phase images to write, at suctions among `--suctions`.
fn phase_images(args: &PmArgs, suctions: &[f64]) -> Result<Vec<PhaseImage>> {
    let mut images = Vec::new();
    if let Some(text) = &args.vti {
        for suction in parse_list::<Pressure>("--vti", text, Pressure::si)? {
            if !suctions.contains(&suction) {
                return Err(bad(
                    "--vti",
                    text,
                    format!("{suction} Pa is not one of --suctions"),
                ));
            }
            images.push(PhaseImage {
                suction,
                path: phase_image_path(&args.out, suction),
            });
        }
    }
    Ok(images)
}

pub fn run(args: Args) -> Result<()> {
    let args = *args.inner;
    // Everything is parsed and checked before any work.
    let packing = read_packing(&args.packing)
        .map_err(|e| bad("--packing", &args.packing.display().to_string(), e))?;
    let bounds = sample_box(&args, &packing)?;
    let voxel = voxel_size(&args, &packing, &bounds)?;
    let suctions = parse_list::<Pressure>("--suctions", &args.suctions, Pressure::si)?;
    if let Some(s) = suctions.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
        return Err(bad(
            "--suctions",
            &args.suctions,
            format!("{s} Pa: suctions must be ≥ 0"),
        ));
    }
    let gamma = quantity::<SurfaceTension>("--gamma", &args.gamma, SurfaceTension::si)?;
    if !(gamma.is_finite() && gamma > 0.0) {
        return Err(bad("--gamma", &args.gamma, "must be positive"));
    }
    let contact_angle = parse_contact_angle(&args.contact_angle)?;
    let (walls, opening) = walls_and_opening(&args)?;
    let access = parse_access(&args.access)?;
    let (path, trapping) = parse_path(&args, &suctions)?;
    if !(args.sample_spacing.is_finite() && args.sample_spacing > 0.0) {
        return Err(bad(
            "--sample-spacing",
            &args.sample_spacing.to_string(),
            "must be positive",
        ));
    }
    let json_path = args
        .json
        .clone()
        .unwrap_or_else(|| args.out.with_extension("json"));
    check_paths(&args, &json_path)?;
    let images = phase_images(&args, &suctions)?;
    let limit = match &args.max_memory {
        Some(t) => Some(parse_bytes(t)?),
        None => available_memory(),
    };
    let opts = PmOptions {
        voxel,
        walls,
        access,
        opening,
        sample_spacing: args.sample_spacing,
        memory_limit: limit,
        images,
        contact_angle,
    };
    let est = memory_estimate(&packing, &bounds, suctions.len(), &opts);
    eprintln!(
        "pm: grid {}×{}×{} = {} voxels, about {:.2} GB, {} threads",
        est.dims[0],
        est.dims[1],
        est.dims[2],
        est.voxels,
        est.bytes as f64 / 1e9,
        rayon::current_num_threads()
    );
    create_output_folder("--out", &args.out)?;
    create_output_folder("--json", &json_path)?;
    let (table, json) = compute(
        &args,
        (&packing, &bounds),
        &suctions,
        gamma,
        &opts,
        (path, trapping),
    )?;
    write_atomic(&args.out, table.as_bytes())
        .with_context(|| format!("writing {}", args.out.display()))?;
    write_atomic(&json_path, serde_json::to_string_pretty(&json)?.as_bytes())
        .with_context(|| format!("writing {}", json_path.display()))?;
    Ok(())
}

/// The branch or branches of `path`: the table (--out) and the summary (--json); prints the summary.
fn compute(
    args: &PmArgs,
    (packing, bounds): (&Packing, &Aabb),
    suctions: &[f64],
    gamma: f64,
    opts: &PmOptions,
    (path, trapping): (PmPath, Trapping),
) -> Result<(String, serde_json::Value)> {
    let pm_err = |e: PmError| match e {
        PmError::Invalid { .. } | PmError::TooLarge { .. } => refuse(e),
        e => anyhow::Error::new(e),
    };
    Ok(match path {
        PmPath::Drying => {
            let curve = drainage_curve(packing, bounds, suctions, gamma, opts).map_err(pm_err)?;
            print_summary(&curve, args.fit);
            let json = summary_json(args, bounds, gamma, opts, &curve);
            (csv_table(&curve.steps)?, json)
        }
        PmPath::Wetting => {
            let curve =
                wetting_curve(packing, bounds, suctions, gamma, opts, trapping).map_err(pm_err)?;
            print_summary(&curve, args.fit);
            let mut json = summary_json(args, bounds, gamma, opts, &curve);
            mark_branch(&mut json, "wetting", trapping);
            (branch_table(&[("wetting", &curve.steps)])?, json)
        }
        PmPath::Loop => {
            let lp =
                loop_curves(packing, bounds, suctions, gamma, opts, trapping).map_err(pm_err)?;
            let (dry, wet) = loop_order(&lp.drying.steps, &lp.wetting.steps);
            println!("drying:");
            print_summary(&lp.drying, args.fit);
            println!("wetting:");
            print_summary(&lp.wetting, args.fit);
            let json = loop_json(args, bounds, gamma, opts, (&lp, trapping));
            (branch_table(&[("drying", &dry), ("wetting", &wet)])?, json)
        }
    })
}

/// `--walls` and `--opening`.
fn walls_and_opening(args: &PmArgs) -> Result<(FaceBoundary, Opening)> {
    let walls = match args.walls.as_str() {
        "solid" => FaceBoundary::Solid,
        "open" => FaceBoundary::Open,
        w => return Err(bad("--walls", w, "expected `solid` or `open`")),
    };
    let opening = match args.opening.as_str() {
        "balls" => Opening::Balls,
        "thickness" => Opening::Thickness,
        o => return Err(bad("--opening", o, "expected `balls` or `thickness`")),
    };
    Ok((walls, opening))
}

/// `--path` and `--trapping`, refusing a combination that has no meaning.
fn parse_path(args: &PmArgs, suctions: &[f64]) -> Result<(PmPath, Trapping)> {
    let path = match args.path.as_str() {
        "drying" => PmPath::Drying,
        "wetting" => PmPath::Wetting,
        "loop" => PmPath::Loop,
        p => return Err(bad("--path", p, "expected `drying`, `wetting` or `loop`")),
    };
    let trapping = match args.trapping.as_str() {
        "none" => Trapping::None,
        "air" => Trapping::Air,
        t => return Err(bad("--trapping", t, "expected `none` or `air`")),
    };
    if path == PmPath::Drying && trapping == Trapping::Air {
        return Err(bad(
            "--trapping",
            "air",
            "air is trapped on wetting: use --path wetting or loop",
        ));
    }
    if trapping == Trapping::Air && !args.access.starts_with("faces=") {
        return Err(bad(
            "--trapping",
            "air",
            "needs --access faces=...: the liquid enters there and the air leaves by the opposite faces",
        ));
    }
    if path == PmPath::Loop {
        let mut distinct = suctions.to_vec();
        distinct.sort_by(f64::total_cmp);
        distinct.dedup();
        if distinct.len() < 2 {
            return Err(bad(
                "--suctions",
                &args.suctions,
                "--path loop needs at least two different suctions (it dries up to the largest and wets back)",
            ));
        }
        if args.vti.is_some() {
            return Err(bad(
                "--vti",
                args.vti.as_deref().unwrap_or(""),
                "--path loop has two states at each suction; write phase images with --path drying or wetting",
            ));
        }
    }
    Ok((path, trapping))
}

/// The loop's rows in the order of the path: drying by ascending suction, wetting by descending.
fn loop_order(drying: &[PmStep], wetting: &[PmStep]) -> (Vec<PmStep>, Vec<PmStep>) {
    let sorted = |steps: &[PmStep], up: bool| {
        let mut v = steps.to_vec();
        v.sort_by(|a, b| {
            let o = a.suction.total_cmp(&b.suction);
            if up { o } else { o.reverse() }
        });
        v
    };
    (sorted(drying, true), sorted(wetting, false))
}

/// Adds the branch and the trapping to a one-branch summary, and the branch to each step.
fn mark_branch(json: &mut serde_json::Value, branch: &str, trapping: Trapping) {
    json["path"] = serde_json::json!(branch);
    json["trapping"] = serde_json::json!(trapping);
    if let Some(steps) = json["steps"].as_array_mut() {
        for s in steps {
            s["path"] = serde_json::json!(branch);
        }
    }
}

/// The summary of a loop: the grid and options once, then per branch its fit and its steps (in the order
/// of the path, each with its `path`).
fn loop_json(
    args: &PmArgs,
    bounds: &Aabb,
    gamma: f64,
    opts: &PmOptions,
    (lp, trapping): (&unsatdem::pore::PmLoop, Trapping),
) -> serde_json::Value {
    let mut json = summary_json(args, bounds, gamma, opts, &lp.drying);
    let wet = summary_json(args, bounds, gamma, opts, &lp.wetting);
    json["path"] = serde_json::json!("loop");
    json["trapping"] = serde_json::json!(trapping);
    for key in ["fit", "fit_error", "fit_points"] {
        json[key] = serde_json::json!({ "drying": json[key].clone(), "wetting": wet[key].clone() });
    }
    let ordered = |v: &serde_json::Value, branch: &str, up: bool| {
        let mut steps = v["steps"].as_array().cloned().unwrap_or_default();
        steps.sort_by(|a, b| {
            let (x, y) = (
                a["suction_Pa"].as_f64().unwrap_or(0.0),
                b["suction_Pa"].as_f64().unwrap_or(0.0),
            );
            if up { x.total_cmp(&y) } else { y.total_cmp(&x) }
        });
        for s in &mut steps {
            s["path"] = serde_json::json!(branch);
        }
        steps
    };
    let mut steps = ordered(&json, "drying", true);
    steps.extend(ordered(&wet, "wetting", false));
    json["steps"] = serde_json::Value::Array(steps);
    json["seconds"] = wet["seconds"].clone();
    json
}

/// A row of the drainage table (--out); the field names are the published column names.
#[derive(Default, Serialize)]
#[allow(non_snake_case)]
struct SwccRow {
    suction_Pa: Plain,
    Sr: Plain,
    interface_area_m2: Plain,
    interface_area_faces_m2: Plain,
    seconds: Plain,
    extrapolated: bool,
}

/// A row of a wetting or loop table: the drying table's columns and the branch.
#[derive(Default, Serialize)]
#[allow(non_snake_case)]
struct BranchRow {
    suction_Pa: Plain,
    Sr: Plain,
    interface_area_m2: Plain,
    interface_area_faces_m2: Plain,
    seconds: Plain,
    extrapolated: bool,
    path: &'static str,
}

/// The table of one or more branches (`path` = `drying` or `wetting`), rows in the order given.
fn branch_table(branches: &[(&'static str, &[PmStep])]) -> Result<String, TableError> {
    table_string(branches.iter().flat_map(|&(path, steps)| {
        steps.iter().map(move |st| BranchRow {
            suction_Pa: Plain(st.suction),
            Sr: Plain(st.sr),
            interface_area_m2: Plain(st.interface_area),
            interface_area_faces_m2: Plain(st.interface_area_faces),
            seconds: Plain(st.seconds),
            extrapolated: st.extrapolated,
            path,
        })
    }))
}

/// The drainage table: one row per suction step, numbers as `Display` writes them.
fn csv_table(steps: &[PmStep]) -> Result<String, TableError> {
    table_string(steps.iter().map(|st| SwccRow {
        suction_Pa: Plain(st.suction),
        Sr: Plain(st.sr),
        interface_area_m2: Plain(st.interface_area),
        interface_area_faces_m2: Plain(st.interface_area_faces),
        seconds: Plain(st.seconds),
        extrapolated: st.extrapolated,
    }))
}

fn summary_json(
    args: &PmArgs,
    bounds: &Aabb,
    gamma: f64,
    opts: &PmOptions,
    c: &PmCurve,
) -> serde_json::Value {
    let steps: Vec<_> = c
        .steps
        .iter()
        .map(|s| {
            serde_json::json!({
                "suction_Pa": s.suction,
                "radius_m": if s.radius.is_finite() { Some(s.radius) } else { None },
                "Sr": if s.sr.is_finite() { Some(s.sr) } else { None },
                "Sr_voxel": s.sr_voxel,
                "extrapolated": s.extrapolated,
                "liquid_voxels": s.liquid_voxels,
                "interface_area_m2": s.interface_area,
                "interface_area_faces_m2": s.interface_area_faces,
                "seconds": s.seconds,
            })
        })
        .collect();
    serde_json::json!({
        "program": "unsatdem",
        "version": unsatdem::VERSION,
        "command": "pm",
        "packing": args.packing.display().to_string(),
        "spheres": c.steps.first().map_or(0, |s| s.particle_area.len()),
        "box_m": [bounds.lo.to_array(), bounds.hi.to_array()],
        "voxel_m": c.voxel,
        "grid": c.dims,
        "grid_origin_m": c.origin,
        "walls": opts.walls,
        "access": opts.access,
        "opening": opts.opening,
        "gamma_N_per_m": gamma,
        "contact_angle_rad": opts.contact_angle,
        "sample_spacing_voxels": opts.sample_spacing,
        "threads": rayon::current_num_threads(),
        "pore_voxels": c.pore_voxels,
        "porosity_voxel": c.porosity,
        "max_pore_radius_m": c.max_pore_radius,
        "solid_area_m2": c.solid_area,
        "solid_area_faces_m2": c.solid_area_faces,
        "surface_samples": c.surface_samples,
        "memory_estimate_bytes": c.memory.bytes,
        "setup_seconds": c.setup_seconds,
        "seconds": c.seconds,
        "fit": c.fit,
        "fit_error": c.fit_error,
        "fit_points": c.fit_points,
        "steps": steps,
    })
}

fn print_summary(c: &PmCurve, fit: bool) {
    println!("suction_Pa        Sr   interface_m2  extrapolated");
    for s in &c.steps {
        println!(
            "{:>10} {:>9.5} {:>14.5e}  {}",
            s.suction,
            s.sr,
            s.interface_area,
            if s.extrapolated { "yes" } else { "" }
        );
    }
    println!(
        "porosity {:.4}, solid area {:.5e} m², {:.2} s",
        c.porosity, c.solid_area, c.seconds
    );
    if fit {
        match (&c.fit, &c.fit_error) {
            (Some(f), _) => println!(
                "van Genuchten: alpha = {:.5e} 1/Pa, n = {:.4}, m = {:.4}, R² = {:.5}, air entry {:.4e} Pa, residual suction {:.4e} Pa",
                f.alpha, f.n, f.m, f.r2, f.air_entry, f.residual_suction
            ),
            (None, Some(e)) => println!("van Genuchten: no fit ({e})"),
            (None, None) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swcc_csv_bytes() {
        let step = |suction, sr, area, extrapolated| PmStep {
            suction,
            radius: 1e-5,
            sr,
            sr_voxel: 0.5,
            extrapolated,
            liquid_voxels: 10,
            interface_area: area,
            interface_area_faces: 2.0 * area,
            particle_area: vec![1.0],
            seconds: 0.125,
        };
        let mut steps = [
            step(0.0, 1.0, 0.0, false),
            step(1e20, 0.0625, 1e-5, true),
            step(2500.5, 1.0 / 3.0, 3.25e-9, false),
        ];
        assert_eq!(
            csv_table(&steps).unwrap(),
            "suction_Pa,Sr,interface_area_m2,interface_area_faces_m2,seconds,extrapolated\n\
             0,1,0,0,0.125,false\n\
             100000000000000000000,0.0625,0.00001,0.00002,0.125,true\n\
             2500.5,0.3333333333333333,0.00000000325,0.0000000065,0.125,false\n"
        );
        // A non-finite Sr is refused with its row and column, never written (model.md §7).
        steps[1].sr = f64::NAN;
        let err = csv_table(&steps).unwrap_err().to_string();
        assert!(err.contains("row 2") && err.contains("Sr"), "{err}");
        assert_eq!(
            csv_table(&[]).unwrap(),
            "suction_Pa,Sr,interface_area_m2,interface_area_faces_m2,seconds,extrapolated\n"
        );
    }
}
