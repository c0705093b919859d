//! The wetting (imbibition) branch of the pore-morphology method (model.md §4, docs/pore.md "Wetting"):
//! the morphological imbibition of Hilpert & Miller (2001) as PoreSpy's `simulations.imbibition` runs it.
//! From a dry pore space the suction decreases step by step; at each step the air occupies the opening of
//! the pore at r = 2γ·cos θ/s (no access limitation for the air), and the liquid fills the rest of the
//! pore that is 6-connected to its reservoir faces (`Access::Faces`; anywhere with `Access::None`);
//! liquid, once in, stays. With `Trapping::Air` the air clusters cut off from the air's reservoir (the
//! faces opposite the liquid's, [`air_outlets`]) stay as residual air. A loop dries the saturated pore over
//! the suctions and wets it back from the drained state at the largest one. Both run the state machine of
//! [`PmHistory`], so a loop's wetting branch is a scanning path like any other.

use super::area::Samples;
use super::drainage::{
    Levels, Setup, StepRows, Stepper, Voxels, invalid, levels_of, validate, voxelised,
    wetting_gamma,
};
use super::scanning::{PmHistory, Start, Trapping, reservoirs};
use super::stats::{SurfaceIndex, step_counts};
use super::voxel::SOLID;
use super::vti::{PHASE_GAS, PHASE_LIQUID, PHASE_SOLID};
use super::{Opening, PmCurve, PmError, PmOptions};
use crate::geometry::{Aabb, Packing};
use serde::Serialize;
use std::time::Instant;

/// Which branches `pm` computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PmPath {
    /// The main drying (drainage) curve from saturation: [`super::drainage_curve`].
    #[default]
    Drying,
    /// The main wetting (imbibition) curve from the dry state: [`wetting_curve`].
    Wetting,
    /// Drying over the suctions, then wetting back from the largest: [`loop_curves`].
    Loop,
}

/// A drying–wetting loop: both branches at the same suctions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PmLoop {
    /// Drying from saturation, suctions ascending.
    pub drying: PmCurve,
    /// Wetting back from the drained state at the largest suction, suctions descending.
    pub wetting: PmCurve,
}

/// The main wetting curve of `packing` in `bounds` at `suctions` (Pa, any order; the steps are taken
/// from the largest down), surface tension `gamma` (N/m). `opts.access` names the liquid's reservoir
/// faces; `opts.opening` how the air's opening is built (`Balls`: the textbook opening; `Thickness`: the
/// maximal balls, as PoreSpy's `imbibition`); phase images are written as on drying.
pub fn wetting_curve(
    packing: &Packing,
    bounds: &Aabb,
    suctions: &[f64],
    gamma: f64,
    opts: &PmOptions,
    trapping: Trapping,
) -> Result<PmCurve, PmError> {
    let (_, wetting) = branches(packing, bounds, suctions, gamma, (opts, trapping, false))?;
    Ok(wetting)
}

/// A drying–wetting loop over `suctions`: the saturated pore dried step by step up to the largest
/// suction, then wetted back down step by step (docs/pore.md "Scanning"). `opts.access` names the reservoir
/// of the invading phase on each branch (air on drying, liquid on wetting). Phase images are refused
/// (both branches have a state at every suction).
pub fn loop_curves(
    packing: &Packing,
    bounds: &Aabb,
    suctions: &[f64],
    gamma: f64,
    opts: &PmOptions,
    trapping: Trapping,
) -> Result<PmLoop, PmError> {
    if let Some(img) = opts.images.first() {
        return Err(invalid(
            "images",
            img.suction,
            "a loop has two states at each suction; write phase images from --path drying or wetting",
        ));
    }
    let (drying, wetting) = branches(packing, bounds, suctions, gamma, (opts, trapping, true))?;
    Ok(PmLoop {
        drying: drying.expect("a loop has a drying branch"),
        wetting,
    })
}

/// Checks the inputs of a wetting path before any work.
fn validate_wetting(
    packing: &Packing,
    bounds: &Aabb,
    suctions: &[f64],
    gamma: f64,
    (opts, trapping): (&PmOptions, Trapping),
) -> Result<(), PmError> {
    // The air's opening has no access limitation on wetting, so the local-thickness opening combines
    // with the liquid's inlet faces; `validate` knows only drying.
    let mut base = opts.clone();
    base.opening = Opening::Balls;
    validate(packing, bounds, suctions, gamma, &base)?;
    reservoirs(opts.access, trapping).map(|_| ())
}

/// The curve's voxels without the parts the history takes over.
struct Counting {
    surface: SurfaceIndex,
    samples: Samples,
    /// The same, indexed by bit position.
    surface_b: SurfaceIndex,
    samples_b: Samples,
}

/// The drying branch (in a loop) and the wetting branch.
fn branches(
    packing: &Packing,
    bounds: &Aabb,
    suctions: &[f64],
    gamma: f64,
    (opts, trapping, is_loop): (&PmOptions, Trapping, bool),
) -> Result<(Option<PmCurve>, PmCurve), PmError> {
    let t0 = Instant::now();
    validate_wetting(packing, bounds, suctions, gamma, (opts, trapping))?;
    let gamma_eff = wetting_gamma(gamma, opts);
    let h = opts.voxel;
    let Voxels {
        memory,
        grid,
        map,
        d2,
        samples,
        surface,
    } = voxelised(packing, bounds, suctions.len(), opts)?;
    let Levels {
        max_pore_radius,
        levels,
        r2,
    } = levels_of(&d2, suctions, gamma_eff, h);
    let start = if is_loop {
        Start::Saturated
    } else {
        Start::Dry
    };
    let mut hist = PmHistory::from_parts(grid, &map, d2, gamma, (opts, trapping, start))?;
    let counting = {
        let (g, bits) = (hist.grid(), hist.liquid_bits());
        let pos = |v: u32| bits.position(g, v);
        Counting {
            surface_b: surface.remapped(pos),
            samples_b: samples.remapped(pos),
            surface,
            samples,
        }
    };
    let setup_seconds = t0.elapsed().as_secs_f64();
    let drying_rows = if is_loop {
        Some(pass(&mut hist, &levels, &counting, None)?)
    } else {
        None
    };
    let images = (!is_loop).then_some((opts, map.as_slice()));
    let wetting_rows = pass(&mut hist, &levels, &counting, images)?;
    let stepper = Stepper {
        grid: hist.grid(),
        d2: hist.d2(),
        surface: &counting.surface,
        samples: &counting.samples,
        levels: &levels,
        r2: &r2,
        opts,
    };
    let setup = || Setup {
        t0,
        setup_seconds,
        memory,
        max_pore_radius,
    };
    let curve = |(counts, secs): &StepRows| {
        stepper.assemble(suctions, (counts, secs), &packing.radii, gamma_eff, setup())
    };
    Ok((drying_rows.as_ref().map(curve), curve(&wetting_rows)))
}

/// One branch over `levels`: ascending from a saturated state (drying), descending otherwise (wetting);
/// the counts and seconds of each level in level order, phase images written on the way if `images`
/// (the options and the phase map) are given.
fn pass(
    hist: &mut PmHistory,
    levels: &[f64],
    c: &Counting,
    images: Option<(&PmOptions, &[u8])>,
) -> Result<StepRows, PmError> {
    let drying = hist.suction() == 0.0 && hist.direction().is_none();
    let n = levels.len();
    let mut counts = vec![Default::default(); n];
    let mut secs = vec![0.0; n];
    for j in 0..n {
        let k = if drying { j } else { n - 1 - j };
        let t = Instant::now();
        hist.move_to(levels[k])?;
        let bits = hist.liquid_bits();
        counts[k] = step_counts(
            bits.count(),
            |p| bits.test(p as u32),
            &c.surface_b,
            &c.samples_b,
        );
        secs[k] = t.elapsed().as_secs_f64();
        if let Some((opts, map)) = images {
            let stepper = Stepper {
                grid: hist.grid(),
                d2: hist.d2(),
                surface: &c.surface,
                samples: &c.samples,
                levels,
                r2: &[],
                opts,
            };
            let h = &*hist;
            stepper.write_images(levels[k], &|v| {
                if map[v] == SOLID {
                    PHASE_SOLID
                } else if h.is_liquid(v) {
                    PHASE_LIQUID
                } else {
                    PHASE_GAS
                }
            })?;
        }
    }
    Ok((counts, secs))
}
