//! The DEM engine (SPEC 2): particles as structure of arrays, contacts with tangential history, walls
//! with servo control, neighbour lists and leapfrog integration.
