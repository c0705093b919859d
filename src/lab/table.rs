//! CSV text from serde rows (`series.csv`, `desaturation.csv`): a table's columns are its row struct's
//! fields, in order, and every real number is written as Rust's `{:e}` (shortest text that reads back to the
//! same bits), as these tables have always been written.

use serde::{Serialize, Serializer};

/// A real number written as `{:e}`; a `None` around it is an empty field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exp(pub f64);

impl Serialize for Exp {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        ser.collect_str(&format_args!("{:e}", self.0))
    }
}

/// Optional real numbers as `Exp`.
pub fn exp(v: Option<f64>) -> Option<Exp> {
    v.map(Exp)
}

/// The CSV text of `lines` (the header included); `blank` gives the header of an empty table.
pub fn csv_text<T: Serialize>(lines: impl IntoIterator<Item = T>, blank: T) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let mut empty = true;
    for line in lines {
        w.serialize(line).expect("a row of numbers serialises");
        empty = false;
    }
    if empty {
        w.serialize(blank).expect("a row of numbers serialises");
    }
    let bytes = w.into_inner().expect("writing to memory");
    let text = String::from_utf8(bytes).expect("CSV of numbers is UTF-8");
    if empty {
        // The writer writes the header with the first row: keep only the header.
        return text
            .split_inclusive('\n')
            .next()
            .unwrap_or_default()
            .to_string();
    }
    text
}
