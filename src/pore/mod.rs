//! The pore-morphology method (SPEC 4): voxelised pore space, exact Euclidean distance transform,
//! morphological drainage per suction, degree of saturation, interface area and the van Genuchten fit.
//!
//! Pure: it takes spheres, a box, a voxel size and suctions, and never imports the DEM.
