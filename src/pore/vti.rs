//! VTK XML image (.vti, ParaView) of the phases at one suction step: cell data `phase` (UInt8):
//! 0 solid, 1 liquid, 2 gas; raw appended binary, little endian, UInt64 block header.

use super::grid::Grid;
use crate::atomic::AtomicFile;
use std::io::{self, Write};
use std::path::Path;

/// Cell values of the image: a solid voxel.
pub const PHASE_SOLID: u8 = 0;
/// Pore voxel holding liquid.
pub const PHASE_LIQUID: u8 = 1;
/// Pore voxel holding gas.
pub const PHASE_GAS: u8 = 2;

/// Write the phases `phase(v)` (one of the `PHASE_*` values) of every voxel to `path`, atomically.
pub fn write_phase_vti(
    path: &Path,
    grid: &Grid,
    phase: impl Fn(usize) -> u8,
    suction: f64,
) -> io::Result<()> {
    let [nx, ny, nz] = grid.dims;
    let o = grid.origin;
    let h = grid.h;
    let mut f = AtomicFile::create(path)?;
    write!(
        f,
        "<?xml version=\"1.0\"?>\n\
         <!-- unsatdem pore-morphology phases at suction {suction} Pa: 0 solid, 1 liquid, 2 gas -->\n\
         <VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n\
         <ImageData WholeExtent=\"0 {nx} 0 {ny} 0 {nz}\" Origin=\"{} {} {}\" Spacing=\"{h} {h} {h}\">\n\
         <Piece Extent=\"0 {nx} 0 {ny} 0 {nz}\">\n\
         <CellData Scalars=\"phase\">\n\
         <DataArray type=\"UInt8\" Name=\"phase\" format=\"appended\" offset=\"0\"/>\n\
         </CellData>\n\
         </Piece>\n\
         </ImageData>\n\
         <AppendedData encoding=\"raw\">\n_",
        o.x, o.y, o.z
    )?;
    f.write_all(&((nx * ny * nz) as u64).to_le_bytes())?;
    // VTK orders cells x fastest; the map is z fastest.
    let mut row = vec![0u8; nx];
    for kz in 0..nz {
        for j in 0..ny {
            for (i, r) in row.iter_mut().enumerate() {
                *r = phase(grid.index(i, j, kz));
            }
            f.write_all(&row)?;
        }
    }
    write!(f, "\n</AppendedData>\n</VTKFile>\n")?;
    f.commit()
}
