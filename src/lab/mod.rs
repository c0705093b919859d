//! Laboratory protocols (SPEC 5): sample generation, isotropic compression, desaturation, triaxial tests
//! and campaigns, as small state machines over the DEM world.
