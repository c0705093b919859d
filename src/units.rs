//! Quantities with units at the edges (model.md §1): a value is a bare number in SI or a string such as
//! `"100 kPa"`, `"50kPa"`, `"11.7 um"`, `"2710 kg/m3"`. Parsing is strict: an unknown unit is an error.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// What a number measures; each dimension has its own list of accepted unit spellings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// A pure number (a bare number or a percentage).
    Dimensionless,
    /// Metres.
    Length,
    /// Pascals (stresses and suctions).
    Pressure,
    /// Kilograms per cubic metre.
    Density,
    /// Newtons per metre.
    SurfaceTension,
    /// Metres per second.
    Velocity,
    /// Seconds.
    Time,
    /// Per second (strain rates).
    Rate,
    /// Newtons.
    Force,
    /// Newtons per metre (spring stiffnesses).
    Stiffness,
    /// Radians (contact angles); `deg` and `°` accepted.
    Angle,
}

impl Dimension {
    /// Accepted unit spellings and their factor to SI.
    fn units(self) -> &'static [(&'static str, f64)] {
        match self {
            Dimension::Dimensionless => &[("", 1.0), ("%", 0.01)],
            Dimension::Length => &[
                ("m", 1.0),
                ("cm", 1e-2),
                ("mm", 1e-3),
                ("um", 1e-6),
                ("µm", 1e-6),
                ("μm", 1e-6),
                ("nm", 1e-9),
            ],
            Dimension::Pressure => &[
                ("Pa", 1.0),
                ("kPa", 1e3),
                ("MPa", 1e6),
                ("GPa", 1e9),
                ("N/m2", 1.0),
            ],
            Dimension::Density => &[("kg/m3", 1.0), ("g/cm3", 1e3), ("kg/m^3", 1.0)],
            Dimension::SurfaceTension => &[("N/m", 1.0), ("mN/m", 1e-3)],
            Dimension::Velocity => &[("m/s", 1.0), ("mm/s", 1e-3), ("um/s", 1e-6), ("µm/s", 1e-6)],
            Dimension::Time => &[("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("µs", 1e-6)],
            Dimension::Rate => &[("1/s", 1.0), ("/s", 1.0), ("s^-1", 1.0), ("Hz", 1.0)],
            Dimension::Force => &[
                ("N", 1.0),
                ("mN", 1e-3),
                ("uN", 1e-6),
                ("µN", 1e-6),
                ("nN", 1e-9),
            ],
            Dimension::Stiffness => &[("N/m", 1.0), ("kN/m", 1e3)],
            Dimension::Angle => &[
                ("rad", 1.0),
                ("deg", std::f64::consts::PI / 180.0),
                ("°", std::f64::consts::PI / 180.0),
            ],
        }
    }

    /// The SI unit's spelling ("" for a pure number).
    pub fn si_unit(self) -> &'static str {
        match self {
            Dimension::Dimensionless => "",
            Dimension::Length => "m",
            Dimension::Pressure => "Pa",
            Dimension::Density => "kg/m3",
            Dimension::SurfaceTension => "N/m",
            Dimension::Velocity => "m/s",
            Dimension::Time => "s",
            Dimension::Rate => "1/s",
            Dimension::Force => "N",
            Dimension::Stiffness => "N/m",
            Dimension::Angle => "rad",
        }
    }
}

/// A quantity that does not parse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnitError {
    /// The text does not start with a number.
    #[error("`{text}` is not a number with a unit")]
    NotANumber {
        /// The text given.
        text: String,
    },
    /// The unit is not one the dimension accepts.
    #[error("unknown unit `{unit}` in `{text}` (expected one of: {expected})")]
    UnknownUnit {
        /// The text given.
        text: String,
        /// The unit found in it.
        unit: String,
        /// The units the dimension accepts, comma-separated.
        expected: String,
    },
}

/// Parse `text` as a value of `dim`, returning SI. A bare number is taken as SI.
pub fn parse_quantity(text: &str, dim: Dimension) -> Result<f64, UnitError> {
    let t = text.trim();
    let split = t
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '+'
                || c == '-'
                || ((c == 'e' || c == 'E')
                    && t[i + 1..]
                        .chars()
                        .next()
                        .is_some_and(|n| n.is_ascii_digit() || n == '-' || n == '+')))
        })
        .map(|(i, _)| i)
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let value: f64 = num.trim().parse().map_err(|_| UnitError::NotANumber {
        text: text.to_string(),
    })?;
    let unit = unit.trim();
    if unit.is_empty() {
        // A bare number is in SI units.
        return Ok(value);
    }
    for &(name, factor) in dim.units() {
        if name == unit {
            return Ok(value * factor);
        }
    }
    Err(UnitError::UnknownUnit {
        text: text.to_string(),
        unit: unit.to_string(),
        expected: dim
            .units()
            .iter()
            .map(|(n, _)| if n.is_empty() { "(none)" } else { n })
            .collect::<Vec<_>>()
            .join(", "),
    })
}

macro_rules! quantity {
    ($name:ident, $dim:expr, $doc:literal) => {
        #[doc = $doc]
        #[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
        pub struct $name(pub f64);

        impl $name {
            /// What the quantity measures.
            pub const DIMENSION: Dimension = $dim;
            /// The value in SI units.
            pub fn si(self) -> f64 {
                self.0
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                deserialize_quantity(d, $dim).map($name)
            }
        }

        impl Serialize for $name {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_f64(self.0)
            }
        }

        impl std::str::FromStr for $name {
            type Err = UnitError;
            fn from_str(s: &str) -> Result<Self, UnitError> {
                parse_quantity(s, $dim).map($name)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "{} {}", self.0, $dim.si_unit())
            }
        }
    };
}

quantity!(Length, Dimension::Length, "A length in metres.");
quantity!(
    Pressure,
    Dimension::Pressure,
    "A pressure or stress in pascals."
);
quantity!(Density, Dimension::Density, "A density in kg/m³.");
quantity!(
    SurfaceTension,
    Dimension::SurfaceTension,
    "A surface tension in N/m."
);
quantity!(Velocity, Dimension::Velocity, "A velocity in m/s.");
quantity!(Time, Dimension::Time, "A time in seconds.");
quantity!(Rate, Dimension::Rate, "A rate in 1/s.");
quantity!(Force, Dimension::Force, "A force in newtons.");
quantity!(Stiffness, Dimension::Stiffness, "A stiffness in N/m.");
quantity!(Angle, Dimension::Angle, "An angle in radians.");

fn deserialize_quantity<'de, D: Deserializer<'de>>(d: D, dim: Dimension) -> Result<f64, D::Error> {
    struct V(Dimension);
    impl serde::de::Visitor<'_> for V {
        type Value = f64;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(
                f,
                "a number in {} or a string with a unit",
                match self.0.si_unit() {
                    "" => "(dimensionless)",
                    u => u,
                }
            )
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<f64, E> {
            Ok(v)
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<f64, E> {
            Ok(v as f64)
        }
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<f64, E> {
            Ok(v as f64)
        }
        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<f64, E> {
            parse_quantity(v, self.0).map_err(E::custom)
        }
    }
    d.deserialize_any(V(dim))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_take_degrees_and_radians() {
        let deg = std::f64::consts::PI / 180.0;
        assert_eq!(parse_quantity("30deg", Dimension::Angle), Ok(30.0 * deg));
        assert_eq!(parse_quantity("30 °", Dimension::Angle), Ok(30.0 * deg));
        assert_eq!(parse_quantity("0.5 rad", Dimension::Angle), Ok(0.5));
        assert_eq!(parse_quantity("0.5", Dimension::Angle), Ok(0.5));
        assert!(parse_quantity("30 grad", Dimension::Angle).is_err());
    }

    #[test]
    fn parses_units_with_and_without_space() {
        assert_eq!(parse_quantity("100 kPa", Dimension::Pressure), Ok(1e5));
        assert_eq!(parse_quantity("50kPa", Dimension::Pressure), Ok(5e4));
        assert!((parse_quantity("11.7 um", Dimension::Length).unwrap() - 11.7e-6).abs() < 1e-20);
        assert!((parse_quantity("11.7µm", Dimension::Length).unwrap() - 11.7e-6).abs() < 1e-20);
        assert_eq!(parse_quantity("2710 kg/m3", Dimension::Density), Ok(2710.0));
        assert_eq!(parse_quantity("1.5e8", Dimension::Pressure), Ok(1.5e8));
        assert_eq!(parse_quantity("1.5e8 Pa", Dimension::Pressure), Ok(1.5e8));
        assert_eq!(parse_quantity("-5e-5 m/s", Dimension::Velocity), Ok(-5e-5));
    }

    #[test]
    fn refuses_unknown_units_and_garbage() {
        assert!(matches!(
            parse_quantity("100 kPaa", Dimension::Pressure),
            Err(UnitError::UnknownUnit { .. })
        ));
        assert!(matches!(
            parse_quantity("10 um", Dimension::Pressure),
            Err(UnitError::UnknownUnit { .. })
        ));
        assert!(matches!(
            parse_quantity("abc", Dimension::Pressure),
            Err(UnitError::NotANumber { .. })
        ));
    }
}
