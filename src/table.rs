//! CSV tables through `csv` + serde. A table's row type declares its columns once: its field names are the
//! header, in order, and each field's type says how its cell is written. Numbers keep the forms the tables
//! have always had, Rust's `Display`, `Debug` or `LowerExp` of an f64, which csv's own float writer (ryu)
//! does not reproduce: ryu writes `1e-5` and `1e20` where `Display` writes `0.00001` and
//! `100000000000000000000`, and `1.0` where `LowerExp` writes `1e0`.

use serde::ser::{self, Impossible, Serialize, SerializeStruct, Serializer};
use std::fmt::{self, Write as _};
use std::io;
use std::marker::PhantomData;

/// An f64 cell as `Display` writes it: never an exponent, no `.0` on integers (`0.00001`, `1`, `NaN`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Plain(pub f64);

/// An f64 cell as `Debug` writes it: the shortest round-trip digits, an exponent below 1e-4 and from
/// 1e16 on, `.0` on integers (`1e-5`, `-0.00025`, `1.0`, `1e16`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Shortest(pub f64);

/// An f64 cell as `LowerExp` writes it: always an exponent (`1e-5`, `1.2e1`, `0e0`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Exp(pub f64);

// A non-finite cell goes out as the f64 it is, so that `finite_cells` sees it for what it is (a table
// refuses it before it writes the row).
impl Serialize for Plain {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if !self.0.is_finite() {
            return s.serialize_f64(self.0);
        }
        formatted(s, format_args!("{}", self.0))
    }
}

impl Serialize for Shortest {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if !self.0.is_finite() {
            return s.serialize_f64(self.0);
        }
        formatted(s, format_args!("{:?}", self.0))
    }
}

impl Serialize for Exp {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if !self.0.is_finite() {
            return s.serialize_f64(self.0);
        }
        formatted(s, format_args!("{:e}", self.0))
    }
}

/// Why a table is not written.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// A number cell that is NaN or infinite: every number column of a table holds finite values (a
    /// missing value is an empty cell, as `plain_if_finite` and `Option` fields write it).
    #[error(
        "data row {row}, column `{column}`: {value} is not a finite number; the table is not written"
    )]
    NonFinite {
        /// The row, from 1 (the header is not counted).
        row: usize,
        /// The column's name.
        column: &'static str,
        /// The value refused.
        value: f64,
    },
    /// Writing failed.
    #[error(transparent)]
    Io(#[from] io::Error),
}

impl From<TableError> for io::Error {
    fn from(e: TableError) -> Self {
        match e {
            TableError::Io(e) => e,
            e => io::Error::new(io::ErrorKind::InvalidData, e.to_string()),
        }
    }
}

/// The first cell of `row` that is a non-finite number: its column and value.
pub fn first_non_finite<R: Serialize>(row: &R) -> Option<(&'static str, f64)> {
    let mut found = None;
    let _ = row.serialize(RowProbe(&mut found));
    found
}

/// For `#[serde(serialize_with)]` on an `f64` or `Option<f64>` field: `Display` of a finite value, an
/// empty cell for a missing or non-finite one.
pub fn plain_if_finite<S: Serializer, T: Copy + Into<Option<f64>>>(
    value: &T,
    s: S,
) -> Result<S::Ok, S::Error> {
    match (*value).into().filter(|v| v.is_finite()) {
        Some(v) => Plain(v).serialize(s),
        None => s.serialize_none(),
    }
}

/// Room for any `Debug` or `LowerExp` f64 and most `Display` ones, so that a table row allocates nothing.
const CELL_BYTES: usize = 48;

/// A cell's text on the stack; `write_str` fails when it would not fit.
struct CellText {
    bytes: [u8; CELL_BYTES],
    len: usize,
}

impl fmt::Write for CellText {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        let room = self.bytes.get_mut(self.len..end).ok_or(fmt::Error)?;
        room.copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

fn formatted<S: Serializer>(s: S, text: fmt::Arguments) -> Result<S::Ok, S::Error> {
    let mut cell = CellText {
        bytes: [0; CELL_BYTES],
        len: 0,
    };
    if cell.write_fmt(text).is_ok() {
        // Only whole `&str`s were copied in, so the bytes are UTF-8.
        let text = std::str::from_utf8(&cell.bytes[..cell.len]).expect("whole str pieces");
        s.serialize_str(text)
    } else {
        // A `Display` of a very large or very small number (up to about 330 digits).
        s.collect_str(&text)
    }
}

/// The columns of a row type: its field names, in order.
///
/// # Panics
/// When `R` does not serialize as a struct (every table row does).
pub fn columns<R: Serialize + Default>() -> Vec<&'static str> {
    let mut names = Vec::new();
    R::default()
        .serialize(FieldNames(&mut names))
        .expect("a table row serializes as a struct");
    names
}

/// A CSV table being written: the header of `R`'s columns on creation, then one line per row. Quoting
/// is csv's (only cells holding a comma, a quote or a line break are quoted); lines end in `\n`.
pub struct TableWriter<W: io::Write, R> {
    csv: csv::Writer<W>,
    rows: usize,
    row: PhantomData<fn(&R)>,
}

impl<W: io::Write, R: Serialize + Default> TableWriter<W, R> {
    /// Start a table on `out` by writing its header.
    pub fn new(out: W) -> io::Result<Self> {
        let mut csv = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(out);
        csv.write_record(columns::<R>())?;
        Ok(Self {
            csv,
            rows: 0,
            row: PhantomData,
        })
    }

    /// Write one row; a non-finite number in it is refused, naming the row and the column, and nothing of
    /// the row is written.
    pub fn row(&mut self, row: &R) -> Result<(), TableError> {
        self.rows += 1;
        if let Some((column, value)) = first_non_finite(row) {
            return Err(TableError::NonFinite {
                row: self.rows,
                column,
                value,
            });
        }
        Ok(self.csv.serialize(row).map_err(io::Error::from)?)
    }

    /// Flush the table and hand back its writer.
    pub fn finish(self) -> io::Result<W> {
        self.csv.into_inner().map_err(|e| e.into_error())
    }
}

/// Table rows as text: the header and every row; refused at the first non-finite number.
pub fn table_string<R: Serialize + Default>(
    rows: impl IntoIterator<Item = R>,
) -> Result<String, TableError> {
    let mut table = TableWriter::new(Vec::new())?;
    for row in rows {
        table.row(&row)?;
    }
    let bytes = table.finish()?;
    Ok(String::from_utf8(bytes).expect("cells are text"))
}

/// Why a probed cell stops the probe: a non-finite number, or a value that is no cell (left to the
/// table's own serializer to refuse).
#[derive(Debug)]
enum Probe {
    NonFinite(f64),
    NotACell,
}

impl fmt::Display for Probe {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self:?}")
    }
}

impl std::error::Error for Probe {}

impl ser::Error for Probe {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Probe::NotACell
    }
}

/// A serializer that visits a row's fields and records the first non-finite number among them.
struct RowProbe<'a>(&'a mut Option<(&'static str, f64)>);

/// A serializer of one cell that fails on a non-finite number and accepts any other cell.
struct CellProbe;

macro_rules! probe_accepts {
    ($($method:ident($($arg:ty),*)),* $(,)?) => {
        $(fn $method(self, $(_: $arg),*) -> Result<(), Probe> {
            Ok(())
        })*
    };
}

macro_rules! probe_no_compound {
    () => {
        fn serialize_newtype_variant<T: ?Sized + Serialize>(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: &T,
        ) -> Result<(), Probe> {
            Err(Probe::NotACell)
        }
        fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, Probe> {
            Err(Probe::NotACell)
        }
        fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Probe> {
            Err(Probe::NotACell)
        }
        fn serialize_tuple_struct(
            self,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeTupleStruct, Probe> {
            Err(Probe::NotACell)
        }
        fn serialize_tuple_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeTupleVariant, Probe> {
            Err(Probe::NotACell)
        }
        fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Probe> {
            Err(Probe::NotACell)
        }
        fn serialize_struct_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeStructVariant, Probe> {
            Err(Probe::NotACell)
        }
    };
}

impl Serializer for CellProbe {
    type Ok = ();
    type Error = Probe;
    type SerializeSeq = Impossible<(), Probe>;
    type SerializeTuple = Impossible<(), Probe>;
    type SerializeTupleStruct = Impossible<(), Probe>;
    type SerializeTupleVariant = Impossible<(), Probe>;
    type SerializeMap = Impossible<(), Probe>;
    type SerializeStruct = Impossible<(), Probe>;
    type SerializeStructVariant = Impossible<(), Probe>;

    probe_accepts!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
        serialize_none(),
        serialize_unit(),
        serialize_unit_struct(&'static str),
        serialize_unit_variant(&'static str, u32, &'static str),
    );
    probe_no_compound!();

    fn serialize_f32(self, v: f32) -> Result<(), Probe> {
        self.serialize_f64(f64::from(v))
    }

    fn serialize_f64(self, v: f64) -> Result<(), Probe> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(Probe::NonFinite(v))
        }
    }

    fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> Result<(), Probe> {
        v.serialize(self)
    }

    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Probe> {
        v.serialize(self)
    }

    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self::SerializeStruct, Probe> {
        Err(Probe::NotACell)
    }
}

impl Serializer for RowProbe<'_> {
    type Ok = ();
    type Error = Probe;
    type SerializeSeq = Impossible<(), Probe>;
    type SerializeTuple = Impossible<(), Probe>;
    type SerializeTupleStruct = Impossible<(), Probe>;
    type SerializeTupleVariant = Impossible<(), Probe>;
    type SerializeMap = Impossible<(), Probe>;
    type SerializeStruct = Self;
    type SerializeStructVariant = Impossible<(), Probe>;

    probe_accepts!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_f32(f32),
        serialize_f64(f64),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
        serialize_none(),
        serialize_unit(),
        serialize_unit_struct(&'static str),
        serialize_unit_variant(&'static str, u32, &'static str),
    );
    probe_no_compound!();

    fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> Result<(), Probe> {
        v.serialize(self)
    }

    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Probe> {
        v.serialize(self)
    }

    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Probe> {
        Ok(self)
    }
}

impl SerializeStruct for RowProbe<'_> {
    type Ok = ();
    type Error = Probe;

    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Probe> {
        match value.serialize(CellProbe) {
            Err(Probe::NonFinite(v)) => {
                *self.0 = Some((key, v));
                Err(Probe::NonFinite(v))
            }
            _ => Ok(()),
        }
    }

    fn end(self) -> Result<(), Probe> {
        Ok(())
    }
}

/// Why a type is no table row.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct NotARow(String);

impl ser::Error for NotARow {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        NotARow(msg.to_string())
    }
}

/// A serializer that records the field names of a struct and looks at none of its values.
struct FieldNames<'a>(&'a mut Vec<&'static str>);

macro_rules! not_a_struct {
    ($($method:ident($($arg:ty),*)),* $(,)?) => {
        $(fn $method(self, $(_: $arg),*) -> Result<(), NotARow> {
            Err(NotARow(concat!("a table row is a struct, not ", stringify!($method)).into()))
        })*
    };
}

impl Serializer for FieldNames<'_> {
    type Ok = ();
    type Error = NotARow;
    type SerializeSeq = Impossible<(), NotARow>;
    type SerializeTuple = Impossible<(), NotARow>;
    type SerializeTupleStruct = Impossible<(), NotARow>;
    type SerializeTupleVariant = Impossible<(), NotARow>;
    type SerializeMap = Impossible<(), NotARow>;
    type SerializeStruct = Self;
    type SerializeStructVariant = Impossible<(), NotARow>;

    not_a_struct!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_f32(f32),
        serialize_f64(f64),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
        serialize_none(),
        serialize_unit(),
        serialize_unit_struct(&'static str),
        serialize_unit_variant(&'static str, u32, &'static str),
    );

    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<(), NotARow> {
        Err(NotARow("a table row is a struct, not an option".into()))
    }

    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: &T,
    ) -> Result<(), NotARow> {
        Err(NotARow("a table row is a struct, not a newtype".into()))
    }

    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<(), NotARow> {
        Err(NotARow("a table row is a struct, not a variant".into()))
    }

    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, NotARow> {
        Err(NotARow("a table row is a struct, not a sequence".into()))
    }

    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, NotARow> {
        Err(NotARow("a table row is a struct, not a tuple".into()))
    }

    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, NotARow> {
        Err(NotARow(
            "a table row is a struct, not a tuple struct".into(),
        ))
    }

    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, NotARow> {
        Err(NotARow("a table row is a struct, not a variant".into()))
    }

    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, NotARow> {
        Err(NotARow("a table row is a struct, not a map".into()))
    }

    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, NotARow> {
        Ok(self)
    }

    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, NotARow> {
        Err(NotARow("a table row is a struct, not a variant".into()))
    }
}

impl SerializeStruct for FieldNames<'_> {
    type Ok = ();
    type Error = NotARow;

    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        _: &T,
    ) -> Result<(), NotARow> {
        self.0.push(key);
        Ok(())
    }

    fn end(self) -> Result<(), NotARow> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Default, Serialize)]
    struct Row {
        name: &'static str,
        plain: Plain,
        shortest: Shortest,
        exp: Exp,
        #[serde(serialize_with = "plain_if_finite")]
        maybe: Option<f64>,
        #[serde(serialize_with = "plain_if_finite")]
        finite: f64,
        count: u32,
        flag: bool,
    }

    #[test]
    fn cells_keep_the_rust_formats() {
        let row = |x: f64, maybe| Row {
            name: "a,b",
            plain: Plain(x),
            shortest: Shortest(x),
            exp: Exp(x),
            maybe,
            finite: x,
            count: 7,
            flag: true,
        };
        let text = table_string([
            row(1e-5, Some(2.0)),
            row(1e20, None),
            row(1.0, Some(f64::NAN)),
            row(5e-324, Some(-0.0)),
        ])
        .unwrap();
        let tiny = format!("0.{}5", "0".repeat(323));
        assert_eq!(
            text,
            format!(
                "name,plain,shortest,exp,maybe,finite,count,flag\n\
                 \"a,b\",0.00001,1e-5,1e-5,2,0.00001,7,true\n\
                 \"a,b\",100000000000000000000,1e20,1e20,,100000000000000000000,7,true\n\
                 \"a,b\",1,1.0,1e0,,1,7,true\n\
                 \"a,b\",{tiny},5e-324,5e-324,-0,{tiny},7,true\n"
            )
        );
    }

    #[test]
    fn an_empty_table_is_its_header() {
        assert_eq!(
            table_string(std::iter::empty::<Row>()).unwrap(),
            "name,plain,shortest,exp,maybe,finite,count,flag\n"
        );
        assert_eq!(columns::<Row>().len(), 8);
    }

    #[derive(Default, Serialize)]
    struct Raw {
        label: &'static str,
        x: f64,
        y: Option<f64>,
        z: Option<Exp>,
    }

    #[test]
    fn a_non_finite_number_is_refused_with_its_row_and_column() {
        let ok = |x: f64| Row {
            plain: Plain(x),
            shortest: Shortest(x),
            exp: Exp(x),
            maybe: Some(f64::NAN),
            finite: f64::INFINITY,
            ..Row::default()
        };
        for (k, bad) in [
            Row {
                plain: Plain(f64::NAN),
                ..ok(1.0)
            },
            Row {
                shortest: Shortest(f64::INFINITY),
                ..ok(1.0)
            },
            Row {
                exp: Exp(f64::NEG_INFINITY),
                ..ok(1.0)
            },
        ]
        .into_iter()
        .enumerate()
        {
            let column = ["plain", "shortest", "exp"][k];
            let e = table_string([ok(1.0), ok(2.0), bad]).unwrap_err();
            match &e {
                TableError::NonFinite { row, column: c, .. } => {
                    assert_eq!((*row, *c), (3, column), "{e}")
                }
                e => panic!("{e}"),
            }
            let text = e.to_string();
            assert!(
                text.contains("data row 3") && text.contains(column),
                "{text}"
            );
        }
        // Raw f64 cells and `Some` of a cell are numbers too; `None` is an empty cell.
        let raw = |x, y, z| Raw {
            label: "a",
            x,
            y,
            z,
        };
        assert!(table_string([raw(1.0, None, None)]).is_ok());
        let e = table_string([raw(f64::NAN, None, None)]).unwrap_err();
        assert!(
            matches!(
                e,
                TableError::NonFinite {
                    row: 1,
                    column: "x",
                    ..
                }
            ),
            "{e}"
        );
        let e = table_string([raw(1.0, Some(f64::INFINITY), None)]).unwrap_err();
        assert!(
            matches!(e, TableError::NonFinite { column: "y", .. }),
            "{e}"
        );
        let e = table_string([raw(1.0, None, Some(Exp(f64::NAN)))]).unwrap_err();
        assert!(
            matches!(e, TableError::NonFinite { column: "z", .. }),
            "{e}"
        );
    }

    #[test]
    fn a_writer_writes_nothing_of_a_refused_row() {
        let mut t = TableWriter::new(Vec::new()).unwrap();
        t.row(&Raw {
            label: "a",
            x: 1.0,
            ..Raw::default()
        })
        .unwrap();
        let e = t
            .row(&Raw {
                label: "b",
                x: f64::NAN,
                ..Raw::default()
            })
            .unwrap_err();
        assert!(
            matches!(
                e,
                TableError::NonFinite {
                    row: 2,
                    column: "x",
                    ..
                }
            ),
            "{e}"
        );
        let io: io::Error = e.into();
        assert_eq!(io.kind(), io::ErrorKind::InvalidData);
        let text = String::from_utf8(t.finish().unwrap()).unwrap();
        assert_eq!(text, "label,x,y,z\na,1.0,,\n");
    }
}
