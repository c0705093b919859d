//! A minimal writer for VTK XML PolyData (.vtp) with inline binary (base64) arrays: strict XML, read by
//! VTK ≥ 5 and ParaView. Each array is one base64 stream of a UInt64 byte count followed by the
//! little-endian values (the uncompressed "binary" format with header_type="UInt64").

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use std::fmt::Write;

/// Values of one data array.
pub enum Values {
    /// 64-bit floats (Float64).
    F64(Vec<f64>),
    /// 64-bit integers (Int64).
    I64(Vec<i64>),
    /// 32-bit integers (Int32).
    I32(Vec<i32>),
    /// Bytes (UInt8).
    U8(Vec<u8>),
    /// Strings (VTK's String type: the bytes of each, each ended by a NUL).
    Str(Vec<String>),
}

impl Values {
    fn type_name(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::I64(_) => "Int64",
            Values::I32(_) => "Int32",
            Values::U8(_) => "UInt8",
            Values::Str(_) => "String",
        }
    }

    fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::I64(v) => v.len(),
            Values::I32(v) => v.len(),
            Values::U8(v) => v.len(),
            Values::Str(v) => v.len(),
        }
    }

    fn le_bytes(&self) -> Vec<u8> {
        match self {
            Values::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::U8(v) => v.clone(),
            Values::Str(v) => v
                .iter()
                .flat_map(|s| s.bytes().chain(std::iter::once(0)))
                .collect(),
        }
    }
}

/// A named array with `components` values per tuple.
pub struct Array {
    /// The array's name in the file.
    pub name: String,
    /// Values per tuple (1 for scalars, 3 for vectors).
    pub components: usize,
    /// The values, tuple by tuple.
    pub values: Values,
}

impl Array {
    /// A scalar array of floats.
    pub fn scalars_f64(name: &str, v: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            components: 1,
            values: Values::F64(v),
        }
    }

    /// A 3-component array of vectors.
    pub fn vectors(name: &str, v: &[glam::DVec3]) -> Self {
        Self {
            name: name.into(),
            components: 3,
            values: Values::F64(v.iter().flat_map(|x| x.to_array()).collect()),
        }
    }

    /// A scalar array of 32-bit integers.
    pub fn scalars_i32(name: &str, v: Vec<i32>) -> Self {
        Self {
            name: name.into(),
            components: 1,
            values: Values::I32(v),
        }
    }

    /// A scalar array of 64-bit integers.
    pub fn scalars_i64(name: &str, v: Vec<i64>) -> Self {
        Self {
            name: name.into(),
            components: 1,
            values: Values::I64(v),
        }
    }

    /// A scalar array of bytes.
    pub fn scalars_u8(name: &str, v: Vec<u8>) -> Self {
        Self {
            name: name.into(),
            components: 1,
            values: Values::U8(v),
        }
    }

    /// A scalar array of strings.
    pub fn strings(name: &str, v: Vec<String>) -> Self {
        Self {
            name: name.into(),
            components: 1,
            values: Values::Str(v),
        }
    }

    fn write(&self, out: &mut String) {
        self.write_tagged(out, false);
    }

    /// Field data arrays also state their tuple count: they belong to no points or cells that would give it.
    fn write_tagged(&self, out: &mut String, with_tuples: bool) {
        let bytes = self.values.le_bytes();
        let mut block = Vec::with_capacity(8 + bytes.len());
        block.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        block.extend_from_slice(&bytes);
        let _ = write!(
            out,
            "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" ",
            self.values.type_name(),
            escape(&self.name),
            self.components
        );
        if with_tuples {
            let _ = write!(out, "NumberOfTuples=\"{}\" ", self.tuples());
        }
        out.push_str("format=\"binary\">");
        STANDARD.encode_string(&block, out);
        out.push_str("</DataArray>\n");
    }

    fn tuples(&self) -> usize {
        self.values.len() / self.components.max(1)
    }
}

/// Cells of one kind (verts, lines or polys) as VTK's connectivity + offsets.
#[derive(Default)]
pub struct Cells {
    /// Point ids of all cells, concatenated.
    pub connectivity: Vec<i64>,
    /// End of each cell in `connectivity`.
    pub offsets: Vec<i64>,
}

impl Cells {
    /// Appends a cell through the points `ids`.
    pub fn push(&mut self, ids: &[i64]) {
        self.connectivity.extend_from_slice(ids);
        self.offsets.push(self.connectivity.len() as i64);
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.offsets.len()
    }

    /// Whether there is no cell.
    pub fn is_empty(&self) -> bool {
        self.offsets.is_empty()
    }
}

/// One PolyData piece. Cell data covers verts, then lines, then polys (VTK's order).
#[derive(Default)]
pub struct PolyData {
    /// Point coordinates (m).
    pub points: Vec<glam::DVec3>,
    /// Vertex cells.
    pub verts: Cells,
    /// Line cells.
    pub lines: Cells,
    /// Polygon cells.
    pub polys: Cells,
    /// Arrays with one tuple per point.
    pub point_data: Vec<Array>,
    /// Arrays with one tuple per cell (verts, then lines, then polys).
    pub cell_data: Vec<Array>,
    /// Arrays of the whole dataset (VTK FieldData: the step, time and stage of a run's frame).
    pub field_data: Vec<Array>,
}

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

impl PolyData {
    /// The whole .vtp document. Panics if an array's length does not match its points or cells
    /// (a programming error, not an input error).
    pub fn to_xml(&self) -> String {
        let n_cells = self.verts.len() + self.lines.len() + self.polys.len();
        for a in &self.point_data {
            assert_eq!(a.tuples(), self.points.len(), "point array {}", a.name);
        }
        for a in &self.cell_data {
            assert_eq!(a.tuples(), n_cells, "cell array {}", a.name);
        }
        let mut out = String::with_capacity(64 + 12 * self.points.len() * 8);
        out.push_str("<?xml version=\"1.0\"?>\n");
        out.push_str(
            "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n",
        );
        if !self.field_data.is_empty() {
            out.push_str("<FieldData>\n");
            for a in &self.field_data {
                a.write_tagged(&mut out, true);
            }
            out.push_str("</FieldData>\n");
        }
        let _ = writeln!(
            out,
            "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">",
            self.points.len(),
            self.verts.len(),
            self.lines.len(),
            self.polys.len()
        );
        write_data("PointData", &self.point_data, &mut out);
        write_data("CellData", &self.cell_data, &mut out);
        out.push_str("<Points>\n");
        Array::vectors("Points", &self.points).write(&mut out);
        out.push_str("</Points>\n");
        for (tag, cells) in [
            ("Verts", &self.verts),
            ("Lines", &self.lines),
            ("Polys", &self.polys),
        ] {
            if cells.is_empty() {
                continue;
            }
            let _ = writeln!(out, "<{tag}>");
            Array::scalars_i64("connectivity", cells.connectivity.clone()).write(&mut out);
            Array::scalars_i64("offsets", cells.offsets.clone()).write(&mut out);
            let _ = writeln!(out, "</{tag}>");
        }
        out.push_str("</Piece>\n</PolyData>\n</VTKFile>\n");
        out
    }
}

fn write_data(tag: &str, arrays: &[Array], out: &mut String) {
    let _ = writeln!(out, "<{tag}>");
    for a in arrays {
        a.write(out);
    }
    let _ = writeln!(out, "</{tag}>");
}
