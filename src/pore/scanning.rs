//! The liquid state of a packing with its history (model.md §4, docs/pore.md "Scanning"): which pore voxels
//! hold liquid after a path of suctions, so that Sr at a suction depends on the path (main drying, main
//! wetting, reversals between them).
//!
//! The rule (the state is recomputed from the current invasion front, never from a curve model):
//! - a **drying** move to s (s above the current suction): gas ∪= the drainage opening at s, air entering
//!   through the access faces as on the main drying curve; liquid = pore − gas;
//! - a **wetting** move to s (s below): with `Trapping::Air`, the air clusters cut off from the air's
//!   reservoir are trapped first; liquid ∪= the pore voxels outside the air's opening at s (no access
//!   limitation for the air) that are not trapped and are 6-connected to the liquid's reservoir faces.
//!
//! Liquid only grows on wetting and only shrinks on drying, so a reversal from drying at s_r wets from the
//! drained state at s_r; every state lies between the main branches wherever the openings of the suctions
//! are nested (in the continuum always; on voxels up to the rare voxels that are gas at one radius and
//! not at a larger one, docs/pore.md).

use super::bits::BitGrid;
use super::drainage::{Voxels, invalid, meniscus_radius, validate, voxelised};
use super::edt::power_cover;
use super::envelope::INF;
use super::grid::Grid;
use super::opening::{flood_from_inlets, opening_gas};
use super::voxel::SOLID;
use super::{Access, Opening, PmError, PmOptions};
use crate::geometry::{Aabb, Packing};
use serde::Serialize;

/// What happens to the air that wetting cuts off from its reservoir.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Trapping {
    /// Air leaves through the liquid wherever it is (no residual air).
    #[default]
    None,
    /// Air clusters that lose their 6-connection to the air's reservoir faces stay (residual air).
    Air,
}

/// Which way the suction last moved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Suction increasing: the pore drains.
    Drying,
    /// Suction decreasing: the pore imbibes.
    Wetting,
}

/// Where a history starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// All pore liquid at s = 0 (the start of the main drying curve).
    Saturated,
    /// All pore gas at s = ∞ (the start of the main wetting curve).
    Dry,
}

/// The air's reservoir during wetting: the faces opposite the liquid's inlet faces that are not inlets
/// themselves (a column wetted from x− lets its air out at x+), in the order of [`super::FACES`].
pub fn air_outlets(inlets: [bool; 6]) -> [bool; 6] {
    let mut out = [false; 6];
    for f in 0..6 {
        // FACES pairs opposite faces as (0, 1), (2, 3), (4, 5).
        let opposite = f ^ 1;
        out[opposite] |= inlets[f] && !inlets[opposite];
    }
    out
}

/// Box faces of a reservoir ([`super::FACES`] order), `None` for none.
type Faces = Option<[bool; 6]>;

/// The liquid's inlet and the air's outlet faces of a wetting path, refusing a trapping that has no air
/// reservoir.
pub(super) fn reservoirs(access: Access, trapping: Trapping) -> Result<(Faces, Faces), PmError> {
    let inlets = match access {
        Access::None => None,
        Access::Faces(f) => Some(f),
    };
    let outlets = match (trapping, inlets) {
        (Trapping::None, _) => None,
        (Trapping::Air, None) => {
            return Err(invalid(
                "trapping",
                "air",
                "needs the liquid's inlet faces (access faces=...): the air leaves through the opposite faces",
            ));
        }
        (Trapping::Air, Some(f)) => {
            let out = air_outlets(f);
            if !out.iter().any(|&x| x) {
                return Err(invalid(
                    "trapping",
                    "air",
                    "every face opposite an inlet face is an inlet too: the air has no face to leave by",
                ));
            }
            Some(out)
        }
    };
    Ok((inlets, outlets))
}

/// The pore space of one packing and the liquid in it after a path of suctions.
#[derive(Debug, Clone)]
pub struct PmHistory {
    grid: Grid,
    /// Squared distance to the solid per voxel (voxels²).
    d2: Vec<i32>,
    pore: BitGrid,
    liquid: BitGrid,
    trapped: BitGrid,
    pore_count: u64,
    /// γ·cos θ (N/m).
    gamma: f64,
    voxel: f64,
    opening: Opening,
    inlets: Option<[bool; 6]>,
    outlets: Option<[bool; 6]>,
    suction: f64,
    direction: Option<Direction>,
    reversals: Vec<f64>,
    /// Scratch of the separable dilation and the power cover (sized on first use).
    work: Vec<i32>,
}

impl PmHistory {
    /// The pore space of `packing` in `bounds` at voxel `opts.voxel` with surface tension `gamma` (N/m),
    /// starting saturated (s = 0) or dry (s = ∞). `opts.access` names the reservoir faces of the
    /// invading phase: the air's on drying, the liquid's on wetting (PoreSpy's `inlets`).
    pub fn new(
        packing: &Packing,
        bounds: &Aabb,
        gamma: f64,
        opts: &PmOptions,
        trapping: Trapping,
        start: Start,
    ) -> Result<Self, PmError> {
        let mut base = opts.clone();
        base.opening = Opening::Balls;
        base.images.clear();
        validate(packing, bounds, &[0.0], gamma, &base)?;
        let Voxels { grid, map, d2, .. } = voxelised(packing, bounds, 1, opts)?;
        Self::from_parts(grid, &map, d2, gamma, (opts, trapping, start))
    }

    /// As [`Self::new`] from a grid, its phase map and squared distances already made (checked inputs).
    pub(super) fn from_parts(
        grid: Grid,
        map: &[u8],
        d2: Vec<i32>,
        gamma: f64,
        (opts, trapping, start): (&PmOptions, Trapping, Start),
    ) -> Result<Self, PmError> {
        let (inlets, outlets) = reservoirs(opts.access, trapping)?;
        let pore = BitGrid::from_fn(&grid, map, |&m| m != SOLID);
        let (liquid, suction) = match start {
            Start::Saturated => (pore.clone(), 0.0),
            Start::Dry => (BitGrid::empty(&grid), f64::INFINITY),
        };
        let gamma = super::drainage::wetting_gamma(gamma, opts);
        Ok(Self {
            trapped: BitGrid::empty(&grid),
            pore_count: pore.count(),
            grid,
            d2,
            pore,
            liquid,
            gamma,
            voxel: opts.voxel,
            opening: opts.opening,
            inlets,
            outlets,
            suction,
            direction: None,
            reversals: Vec::new(),
            work: Vec::new(),
        })
    }

    /// The current suction (Pa): 0 saturated, ∞ dry.
    pub fn suction(&self) -> f64 {
        self.suction
    }

    /// Liquid voxels / pore voxels now (0 without pore).
    pub fn sr(&self) -> f64 {
        if self.pore_count == 0 {
            0.0
        } else {
            self.liquid_voxels() as f64 / self.pore_count as f64
        }
    }

    /// Pore voxels holding liquid now.
    pub fn liquid_voxels(&self) -> u64 {
        self.liquid.count()
    }

    /// Pore voxels of trapped air after the last wetting move (0 without trapping).
    pub fn trapped_voxels(&self) -> u64 {
        self.trapped.count()
    }

    /// Voxels outside every sphere.
    pub fn pore_voxels(&self) -> u64 {
        self.pore_count
    }

    /// Which way the suction last moved (`None` before the first move).
    pub fn direction(&self) -> Option<Direction> {
        self.direction
    }

    /// The suctions (Pa) at which the path reversed, in order.
    pub fn reversals(&self) -> &[f64] {
        &self.reversals
    }

    /// The voxel grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Squared distance to the solid per voxel (voxels²).
    pub(super) fn d2(&self) -> &[i32] {
        &self.d2
    }

    /// The liquid voxels as bit positions (see [`BitGrid::position`]).
    pub(super) fn liquid_bits(&self) -> &BitGrid {
        &self.liquid
    }

    /// Whether voxel `v` (grid index) holds liquid now.
    pub fn is_liquid(&self, v: usize) -> bool {
        self.liquid.test(self.pore.position(&self.grid, v as u32))
    }

    /// Whether voxel `v` (grid index) is trapped air now.
    pub fn is_trapped(&self, v: usize) -> bool {
        self.trapped.test(self.pore.position(&self.grid, v as u32))
    }

    /// Moves the state to suction `s` (Pa, ≥ 0): drying if s is above the current suction, wetting if
    /// below, nothing if equal; returns Sr. A change of direction is recorded as a reversal.
    pub fn move_to(&mut self, s: f64) -> Result<f64, PmError> {
        if s.is_nan() || s < 0.0 {
            return Err(invalid("suction", s, "must be ≥ 0 (Pa)"));
        }
        let dir = if s > self.suction {
            Direction::Drying
        } else if s < self.suction {
            Direction::Wetting
        } else {
            return Ok(self.sr());
        };
        if self.direction.is_some_and(|d| d != dir) {
            self.reversals.push(self.suction);
        }
        match dir {
            Direction::Drying => self.dry(s),
            Direction::Wetting => self.wet(s),
        }
        self.direction = Some(dir);
        self.suction = s;
        Ok(self.sr())
    }

    /// Sr if the state moved to `s` now, leaving it unchanged (a trial for a root search: it copies the
    /// state once).
    pub fn sr_at(&self, s: f64) -> Result<f64, PmError> {
        self.clone().move_to(s)
    }

    /// Squared meniscus radius at `s` in voxel units (∞ at s = 0).
    fn r2(&self, s: f64) -> f64 {
        (meniscus_radius(s, self.gamma) / self.voxel).powi(2)
    }

    fn dry(&mut self, s: f64) {
        let gas = self.air_opening(self.r2(s), self.inlets);
        self.liquid.and_not_assign(&gas);
    }

    fn wet(&mut self, s: f64) {
        let air = self.air_opening(self.r2(s), None);
        if self.outlets.is_some() {
            self.find_trapped();
        }
        let mut candidate = self.pore.clone();
        candidate.and_not_assign(&air);
        candidate.and_not_assign(&self.trapped);
        if let Some(f) = self.inlets {
            candidate = flood_from_inlets(&candidate, &self.grid, f);
        }
        self.liquid.or_assign(&candidate);
        if self.outlets.is_some() {
            self.find_trapped();
        }
    }

    /// trapped = the air not 6-connected to a pore voxel on the air's outlet faces.
    fn find_trapped(&mut self) {
        let Some(out) = self.outlets else { return };
        let mut air = self.pore.clone();
        air.and_not_assign(&self.liquid);
        let free = flood_from_inlets(&air, &self.grid, out);
        air.and_not_assign(&free);
        self.trapped = air;
    }

    /// The air of the opening at squared radius `r2`, entering through `inlets` if given.
    fn air_opening(&mut self, r2: f64, inlets: Option<[bool; 6]>) -> BitGrid {
        match self.opening {
            Opening::Balls => {
                opening_gas(&self.d2, &self.pore, &self.grid, r2, inlets, &mut self.work)
            }
            Opening::Thickness => {
                thickness_gas(&self.d2, &self.pore, &self.grid, r2, inlets, &mut self.work)
            }
        }
    }
}

/// The local-thickness opening at squared radius `r2` (voxels²): the union of the maximal balls
/// B(v, D(v)) = {|u − v|² < D(v)²} of the pore voxels with D(v)² ≥ r2 (those 6-connected to `inlets` if
/// given), as the local-thickness map of docs/pore.md paints them; `work` is scratch.
pub(super) fn thickness_gas(
    d2: &[i32],
    pore: &BitGrid,
    grid: &Grid,
    r2: f64,
    inlets: Option<[bool; 6]>,
    work: &mut Vec<i32>,
) -> BitGrid {
    if !r2.is_finite() {
        return BitGrid::empty(grid);
    }
    let mut seeds = BitGrid::from_fn(grid, d2, |&d| d != 0 && d as f64 >= r2);
    seeds.and_assign(pore);
    if let Some(f) = inlets {
        seeds = flood_from_inlets(&seeds, grid, f);
    }
    if seeds.is_empty() {
        return seeds;
    }
    work.resize(grid.len(), 0);
    let nz = grid.dims[2];
    for (l, line) in work.chunks_mut(nz).enumerate() {
        let w = &seeds.data[l * seeds.words..(l + 1) * seeds.words];
        let d = &d2[l * nz..(l + 1) * nz];
        for (k, x) in line.iter_mut().enumerate() {
            *x = if w[k / 64] >> (k % 64) & 1 == 1 {
                -d[k]
            } else {
                INF
            };
        }
    }
    power_cover(work, grid);
    let mut gas = BitGrid::from_fn(grid, work, |&x| x < 0);
    gas.and_assign(pore);
    gas
}
