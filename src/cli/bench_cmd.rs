//! `unsatdem bench`: the reference DEM workload of model.md §9 — a dense packing of 10,000 spheres in six walls,
//! linear frictional contacts, the top wall moving down — timed on 1 and 2 threads, with peak memory.

use super::alloc;
use super::refuse;
use anyhow::{Context, Result};
use glam::DVec3;
use std::path::{Path, PathBuf};
use std::time::Instant;
use unsatdem::dem::{ContactLaw, Global, WallControl, World};
use unsatdem::geometry::{Aabb, Packing, read_packing, write_packing};
use unsatdem::lab::setup::{initial_world, world_from};
use unsatdem::lab::{NoFiles, Run};
use unsatdem::scenario::Scenario;

/// The peers' side of model.md §9: what LIGGGHTS and LAMMPS were timed with.
pub mod peers {
    pub const KN: f64 = 1725.0;
    pub const KT: f64 = 1150.0;
    pub const GAMMA: f64 = 2800.0;
    pub const DT: f64 = 5.9e-6;
    pub const TOP_WALL_SPEED: f64 = 5e-5;
    pub const SKIN: f64 = 2e-6;
    pub const SETTLE: u64 = 500;
    pub const STEPS: u64 = 16_000;
    pub const BOX: f64 = 5.018903882e-4;
}

#[derive(clap::Args)]
pub struct Args {
    /// Packing CSV (x,y,z,radius); default: a dense 10,000-sphere silt packing, generated once and cached.
    #[arg(long)]
    pub packing: Option<PathBuf>,
    /// Walls x0,y0,z0,x1,y1,z1 when the packing file has no `# box` line: six lengths with units or bare
    /// metres, one comma list, as `pm --box`.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub r#box: Option<Vec<String>>,
    /// Timed steps.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Untimed settling steps before timing.
    #[arg(long)]
    pub settle: Option<u64>,
    /// What the peers ran: global K_n = 1725 N/m, K_t = 1150 N/m, viscous damping 2800 1/s, dt = 5.9e-6 s,
    /// skin 2 µm, walls at 0 and 5.018903882e-4 m, top wall at 5e-5 m/s, 500 + 16,000 steps.
    #[arg(long)]
    pub peers: bool,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Where the generated default packing is cached.
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Time one full capillary update (interfaces and lattice forces) instead of DEM steps.
    #[arg(long)]
    pub capillary: bool,
    /// Suctions of the capillary benchmark.
    #[arg(long, value_delimiter = ',', default_value = "20kPa,50kPa,100kPa")]
    pub suctions: Vec<unsatdem::units::Pressure>,
    /// Lattice points of the capillary benchmark.
    #[arg(long, default_value_t = 4001)]
    pub lattice: usize,
    /// How the capillary benchmark recomputes isolated bridges: toroidal, young_laplace or hemisphere.
    #[arg(long, default_value = "toroidal")]
    pub pendular: String,
}

/// One timing.
#[derive(serde::Serialize)]
struct Row {
    threads: usize,
    particles: usize,
    steps: u64,
    particle_steps_per_second: f64,
    peak_memory_bytes: usize,
    seconds: f64,
    /// CPU time of all the process's threads over the timed steps (Linux), spinning included.
    cpu_seconds: Option<f64>,
    /// Neighbour-list builds during the timed steps.
    rebuilds: u64,
    /// Contacts per SIMD batch of the kernel (4 with AVX, else 2).
    lanes: usize,
    workload: String,
}

/// CPU time of all threads of this process so far (s), from Linux's per-task scheduler statistics; `None`
/// elsewhere. On a shared machine it shows the work done, which wall-clock time hides.
pub(super) fn process_cpu_seconds() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

const DEFAULT_N: usize = 10_000;

fn default_cache() -> PathBuf {
    std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir)
        .join("unsatdem")
}

/// The dense default packing: generated from the silt PSD with a fixed seed, prepared at 10 kPa, cached.
fn default_packing_file(cache: &Path) -> PathBuf {
    cache.join(format!(
        "bench-dense-{DEFAULT_N}-v{}.csv",
        unsatdem::VERSION
    ))
}

fn default_packing(cache: &Path) -> Result<Packing> {
    let file = default_packing_file(cache);
    if file.exists() {
        return read_packing(&file).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()));
    }
    eprintln!(
        "generating the dense {DEFAULT_N}-sphere reference packing once (cached in {})",
        file.display()
    );
    let s = Scenario::from_toml(
        &format!(
            "[sample]\nn = {DEFAULT_N}\nseed = 2020\ninitial_porosity = 0.8\n[[stages]]\ntype = \"prepare\"\npressure = \"10 kPa\"\nufr_tolerance = 0.01\n"
        ),
        "bench packing",
    )?;
    let world = initial_world(&s, Path::new("."))?;
    let mut run = Run::new(s, world);
    run.run_to_end(&mut NoFiles)?;
    let w = &run.world;
    let p = Packing {
        centres: w.particles.pos.clone(),
        radii: w.particles.radius.clone(),
        bounds: Some(Aabb::new(w.walls.lo, w.walls.hi)),
    };
    std::fs::create_dir_all(cache)?;
    write_packing(&file, &p, "dense reference packing of unsatdem bench")?;
    Ok(p)
}

fn build_world(p: &Packing, bounds: Aabb, peers: bool) -> Result<World> {
    let mut s = Scenario::default();
    s.dem.sort_particles = true;
    if peers {
        s.material.contact_law = unsatdem::scenario::LawKind::Global;
        let global = &mut s.material.laws.global;
        global.kn = unsatdem::units::Stiffness(peers::KN);
        global.kt = unsatdem::units::Stiffness(peers::KT);
        global.gamma_n = unsatdem::units::Rate(peers::GAMMA);
        global.gamma_t = unsatdem::units::Rate(peers::GAMMA);
        s.dem.timestep = Some(unsatdem::units::Time(peers::DT));
    }
    let mut w = world_from(&s, p.centres.clone(), p.radii.clone(), bounds.lo, bounds.hi);
    if peers {
        w.contacts.skin = peers::SKIN;
        w.damping = 0.0;
    }
    // model.md §9: six walls, the top (z) wall moving down slowly, the others fixed.
    w.walls.control = [
        WallControl::Fixed,
        WallControl::Fixed,
        WallControl::Velocity {
            lo: 0.0,
            hi: peers::TOP_WALL_SPEED,
        },
    ];
    if let ContactLaw::Global(Global { friction, .. }) = &mut w.law {
        *friction = 0.5;
    }
    Ok(w)
}

/// `bench --capillary`: the capillary update timings (bench_capillary.rs).
fn capillary(a: &Args, threads: Option<usize>) -> Result<()> {
    let cache = a.cache.clone().unwrap_or_else(default_cache);
    let path = match &a.packing {
        Some(p) => p.clone(),
        None => {
            default_packing(&cache)?;
            default_packing_file(&cache)
        }
    };
    let suctions: Vec<f64> = a.suctions.iter().map(|p| p.0).collect();
    let threads = threads.map_or_else(|| vec![1, 2], |t| vec![t]);
    let pendular = super::bench_capillary::pendular_named(&a.pendular)?;
    super::bench_capillary::run(&path, &suctions, &threads, (a.lattice, pendular), a.json)
}

/// The sample walls: `--box`, the packing's `# box` line, or the peers preset's box.
fn walls_box(a: &Args, packing: &Packing) -> Result<Aabb> {
    let bounds = match (&a.r#box, packing.bounds) {
        (Some(b), _) => super::pm_cmd::box_arg("--box", b)?,
        (None, Some(b)) => b,
        (None, None) if a.peers => Aabb::new(DVec3::ZERO, DVec3::splat(peers::BOX)),
        (None, None) => {
            return Err(refuse(
                "--box: the packing has no `# box` line; give the walls",
            ));
        }
    };
    if !bounds.is_valid() {
        return Err(refuse("--box: needs x1 > x0, y1 > y0, z1 > z0"));
    }
    Ok(bounds)
}

pub fn run(a: Args, threads: Option<usize>) -> Result<()> {
    if a.capillary {
        return capillary(&a, threads);
    }
    let packing = match &a.packing {
        Some(f) => {
            read_packing(f).map_err(|e| refuse(format!("--packing {}: {e}", f.display())))?
        }
        None => default_packing(&a.cache.clone().unwrap_or_else(default_cache))?,
    };
    let bounds = walls_box(&a, &packing)?;
    let steps = a.steps.unwrap_or(peers::STEPS);
    let settle = a.settle.unwrap_or(peers::SETTLE);
    let thread_counts = match threads {
        Some(t) => vec![t],
        None => vec![1, 2],
    };
    let workload = if a.peers {
        "peers preset: global K_n/K_t, viscous 2800 1/s, dt 5.9e-6 s, frictionless walls"
            .to_string()
    } else {
        "K_n = k_r·R*, local damping 0.7, automatic dt".to_string()
    };
    let mut rows = Vec::new();
    for &t in &thread_counts {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build()?;
        let before = alloc::current();
        alloc::reset_peak();
        let (seconds, cpu_seconds, rebuilds, n, dt) = pool.install(|| -> Result<_> {
            let mut w = build_world(&packing, bounds, a.peers)?;
            w.run(settle).context("settling")?;
            w.monitor = false;
            let rebuilds = w.rebuilds;
            let cpu = process_cpu_seconds();
            let start = Instant::now();
            w.run(steps).context("timed steps")?;
            let seconds = start.elapsed().as_secs_f64();
            let cpu = cpu.zip(process_cpu_seconds()).map(|(a, b)| b - a);
            Ok((seconds, cpu, w.rebuilds - rebuilds, w.len(), w.dt))
        })?;
        let peak = alloc::peak() - before;
        let rate = n as f64 * steps as f64 / seconds;
        let lanes = if unsatdem::dem::wide_lanes() { 4 } else { 2 };
        if !a.json {
            let cpu = cpu_seconds.map_or(String::new(), |c| format!(", CPU {c:.2} s"));
            println!(
                "threads {t}: {n} particles, {steps} steps (dt {dt:.3e} s) in {seconds:.2} s{cpu}: {:.3e} particle-steps/s, peak heap {:.1} MB ({:.0} B/particle), {rebuilds} rebuilds, {lanes} lanes",
                rate,
                peak as f64 / 1e6,
                peak as f64 / n as f64
            );
        }
        rows.push(Row {
            threads: t,
            particles: n,
            steps,
            particle_steps_per_second: rate,
            peak_memory_bytes: peak,
            seconds,
            cpu_seconds,
            rebuilds,
            lanes,
            workload: workload.clone(),
        });
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    }
    Ok(())
}
