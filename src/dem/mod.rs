//! The DEM engine (model.md §2): particles as structure of arrays, contacts with tangential history, walls
//! with servo control, neighbour lists and leapfrog integration.

mod blocks;
mod contacts;
mod gather;
mod lanes;
mod laws;
mod pair_force;
mod pair_pass;
mod particles;
mod shared_slice;
mod snapshot;
mod walls;
mod world;

pub use contacts::{Contacts, PairOut, PairState};
pub use lanes::{Real, wide_lanes};
pub use laws::{
    ContactLaw, Global, GlobalParams, Law, LawKind, LawParamSet, LawParams, PairLaw, ParamError,
    RadiusScaled, RadiusScaledParams, WallLaw, WithLaw,
};
pub use particles::Particles;
pub use walls::{WallControl, WallLoad, Walls};
pub use world::{DemError, MAX_TIMESTEP_FACTOR, PARTICLE_CHUNK, StepStats, World, timestep_scale};
