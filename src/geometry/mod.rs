//! Plain sphere geometry shared by the DEM, the capillary model and the pore-morphology method:
//! sphere sets, axis-aligned boxes, the packing CSV format and a cell grid for pair search.

mod aabb;
mod cell_grid;
mod packing;
mod packing_csv;
mod volume;

pub use aabb::Aabb;
pub use cell_grid::{CellGrid, PairList, pairs_within};
pub use packing::Packing;
pub use packing_csv::{
    PackingError, packing_csv_string, read_packing, read_packing_str, write_packing,
};
pub use volume::{disk_rect_area, sphere_box_volume};
