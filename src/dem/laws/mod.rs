//! Contact laws (model.md §2.2), one file each, as LAMMPS has one file per pair style. A law is a type that
//! implements [`Law`]: its parameters as the scenario's `[material]` section writes them (with their
//! defaults), their checks, the pair force (through [`PairLaw`], which the kernel in `pair_force.rs` is
//! generic over), the elastic energy of a contact and its counterpart against a frictionless wall.
//!
//! The list of laws at the end of this file is the only place that names them all: it makes [`ContactLaw`]
//! (what the world steps with; the step dispatches once per step to the kernel monomorphised for the law),
//! [`LawKind`] (the scenario's `contact_law` value) and [`LawParamSet`] (every law's parameters side by side,
//! as `[material]` holds them). Adding a law is a new file here and one entry in that list.

use super::lanes::Real;
use serde::de::MapAccess;
use serde::ser::SerializeStruct;
use serde::{Deserialize, Serialize};

/// What the contact kernel asks of a force law for one pair (or one pair per lane: see `Real`).
pub trait PairLaw: Sync {
    /// Normal and tangential spring stiffness (N/m) for radii `ra`, `rb`.
    fn stiffness<T: Real>(&self, ra: T, rb: T) -> (T, T);
    /// Viscous normal and tangential damping coefficients (N·s/m) for effective mass `m_eff` and `kn`.
    fn damping<T: Real>(&self, m_eff: T, kn: T) -> (T, T);
    /// Coulomb friction coefficient μ.
    fn friction(&self) -> f64;
    /// Whether `damping` can be non-zero (lets the kernel skip the relative-velocity work).
    fn is_viscous(&self) -> bool;
}

/// Everything a contact law provides besides the kernel's interface.
pub trait Law: PairLaw + Copy {
    /// The law's keys in the scenario's `[material]` section, with their defaults.
    type Params: LawParams;
    /// The law a scenario describes with `params` and the material's friction μ.
    fn from_params(params: &Self::Params, friction: f64) -> Self;
    /// Refuse impossible parameters, naming the key. A file states every law's keys (the resolved scenario
    /// writes them all), so they are checked whether the law is `in_use` or not; a law may leave checks that
    /// only matter for the law in use (a positive stiffness) to `in_use`.
    fn check(params: &Self::Params, in_use: bool) -> Result<(), ParamError>;
    /// Set the Coulomb friction coefficient μ (the stages change it).
    fn set_friction(&mut self, mu: f64);
    /// Largest normal stiffness over pairs with radii up to `r_max` (for the critical time step, model.md §2.4).
    fn kn_max(&self, r_max: f64) -> f64;
    /// The law's counterpart against a rigid, frictionless wall (model.md §2.3).
    fn wall(&self) -> WallLaw;
    /// The elastic normal force (N) of a contact with overlap `overlap` > 0: the force without its viscous
    /// part, as the snapshots report it.
    #[inline]
    fn elastic_normal_force(&self, ra: f64, rb: f64, overlap: f64) -> f64 {
        self.stiffness(ra, rb).0 * overlap
    }
    /// The elastic energy (J) stored in the normal spring of a contact with overlap `overlap` > 0.
    #[inline]
    fn normal_energy(&self, ra: f64, rb: f64, overlap: f64) -> f64 {
        0.5 * self.stiffness(ra, rb).0 * overlap * overlap
    }
}

/// A law's parameters as keys of `[material]`: written by `law_params!`, which gives each key its default
/// and lets the scenario read and write the keys of every law in one flat section.
pub trait LawParams: Default + Copy + PartialEq + std::fmt::Debug {
    /// The keys, in the order a resolved scenario writes them.
    const KEYS: &'static [&'static str];
    /// Read the value of `key` from `map`; false if `key` is not one of this law's.
    fn read_key<'de, A: MapAccess<'de>>(
        &mut self,
        key: &str,
        map: &mut A,
    ) -> Result<bool, A::Error>;
    /// Write the value of `key` to `out`; false if `key` is not one of this law's.
    fn write_key<S: SerializeStruct>(
        &self,
        key: &'static str,
        out: &mut S,
    ) -> Result<bool, S::Error>;
}

/// An impossible law parameter: the key (without the `material.` prefix), its value and why it is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{field}` = {value}: {reason}")]
pub struct ParamError {
    /// The key in `[material]`.
    pub field: &'static str,
    /// The refused value (SI).
    pub value: f64,
    /// Why it is refused.
    pub reason: &'static str,
}

/// Refuse `value` of `field` unless it is positive and finite.
pub fn positive(field: &'static str, value: f64) -> Result<(), ParamError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(ParamError {
            field,
            value,
            reason: "must be positive and finite",
        })
    }
}

/// Refuse `value` of `field` unless it is non-negative and finite.
pub fn non_negative(field: &'static str, value: f64) -> Result<(), ParamError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(ParamError {
            field,
            value,
            reason: "must be non-negative and finite",
        })
    }
}

/// Sphere–wall spring K = `kn_over_r`·2R + `kn` (model.md §2.3): the linear wall counterpart of a law, as the
/// gather of the step applies it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallLaw {
    /// Part proportional to the diameter (Pa): k_r·2R is the limit R_B → ∞ of k_r·R*.
    pub kn_over_r: f64,
    /// Constant part (N/m).
    pub kn: f64,
}

impl WallLaw {
    /// The wall stiffness (N/m) of a sphere of radius `r`.
    #[inline(always)]
    pub fn stiffness(&self, r: f64) -> f64 {
        self.kn_over_r * 2.0 * r + self.kn
    }
}

/// A law's parameter struct, each field a key of `[material]` with its default:
/// `law_params! { /// doc  pub struct P { /// doc  key: Type = default, … } }`.
macro_rules! law_params {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $( $(#[$field_meta:meta])* $field:ident : $ty:ty = $default:expr ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            $( $(#[$field_meta])* pub $field: $ty, )+
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )+ }
            }
        }

        impl $crate::dem::laws::LawParams for $name {
            const KEYS: &'static [&'static str] = &[$( stringify!($field) ),+];

            fn read_key<'de, A: serde::de::MapAccess<'de>>(
                &mut self,
                key: &str,
                map: &mut A,
            ) -> Result<bool, A::Error> {
                match key {
                    $( stringify!($field) => self.$field = map.next_value()?, )+
                    _ => return Ok(false),
                }
                Ok(true)
            }

            fn write_key<S: serde::ser::SerializeStruct>(
                &self,
                key: &'static str,
                out: &mut S,
            ) -> Result<bool, S::Error> {
                match key {
                    $( stringify!($field) => out.serialize_field(key, &self.$field)?, )+
                    _ => return Ok(false),
                }
                Ok(true)
            }
        }
    };
}

/// Makes the types that dispatch over the list of laws (see the module's documentation). Each entry is
/// `module::Law`: the file `laws/module.rs` defines `Law`, and `module` is the law's `contact_law` value.
macro_rules! contact_laws {
    ($( $(#[$doc:meta])* $module:ident :: $law:ident ),+ $(,)?) => {
        $( mod $module; )+
        $( pub use $module::*; )+

        /// The laws the world knows; the step dispatches once per step to the kernel monomorphised for the
        /// law (see [`ContactLaw::with`]).
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum ContactLaw {
            $( $(#[$doc])* $law($law), )+
        }

        /// Which law of the list a scenario uses (`material.contact_law`; the first law by default).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum LawKind {
            $( $(#[$doc])* $law, )+
        }

        impl LawKind {
            /// Every law, in the list's order.
            pub const ALL: &'static [LawKind] = &[$( LawKind::$law ),+];

            /// The law's `contact_law` value (its file's name).
            pub fn name(self) -> &'static str {
                match self {
                    $( LawKind::$law => stringify!($module), )+
                }
            }
        }

        impl Default for LawKind {
            fn default() -> Self {
                LawKind::ALL[0]
            }
        }

        /// The parameters of every law side by side, as `[material]` holds them: one field per law, named as
        /// its `contact_law` value.
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct LawParamSet {
            $(
                #[doc = concat!("The `", stringify!($module), "` law's keys.")]
                pub $module: <$law as Law>::Params,
            )+
        }

        impl LawParamSet {
            /// Every law's keys, in the list's order.
            pub fn keys() -> impl Iterator<Item = &'static str> {
                [$( <<$law as Law>::Params as LawParams>::KEYS ),+].into_iter().flatten().copied()
            }

            /// Read the value of `key` from `map` into the law that owns the key; false if none does.
            pub fn read_key<'de, A: MapAccess<'de>>(
                &mut self,
                key: &str,
                map: &mut A,
            ) -> Result<bool, A::Error> {
                $( if self.$module.read_key(key, map)? { return Ok(true); } )+
                Ok(false)
            }

            /// Write the value of `key` to `out` from the law that owns the key; false if none does.
            pub fn write_key<S: SerializeStruct>(
                &self,
                key: &'static str,
                out: &mut S,
            ) -> Result<bool, S::Error> {
                $( if self.$module.write_key(key, out)? { return Ok(true); } )+
                Ok(false)
            }

            /// The law `kind` with its parameters and friction μ.
            pub fn law(&self, kind: LawKind, friction: f64) -> ContactLaw {
                match kind {
                    $( LawKind::$law => ContactLaw::$law($law::from_params(&self.$module, friction)), )+
                }
            }

            /// Check every law's parameters (see [`Law::check`]): the law `in_use` first, as such, then the
            /// others in the list's order.
            pub fn check(&self, in_use: LawKind) -> Result<(), ParamError> {
                for first in [true, false] {
                    $(
                        if (in_use == LawKind::$law) == first {
                            $law::check(&self.$module, first)?;
                        }
                    )+
                }
                Ok(())
            }
        }

        impl ContactLaw {
            /// Call `f` with the law itself, statically typed: the one `match` a step makes to run the
            /// kernel monomorphised for its law.
            #[inline]
            pub fn with<F: WithLaw>(&self, f: F) -> F::Output {
                match self {
                    $( ContactLaw::$law(law) => f.call(law), )+
                }
            }

            /// Which law this is.
            pub fn kind(&self) -> LawKind {
                match self {
                    $( ContactLaw::$law(_) => LawKind::$law, )+
                }
            }

            /// Coulomb friction coefficient μ.
            pub fn friction(&self) -> f64 {
                match self {
                    $( ContactLaw::$law(law) => law.friction(), )+
                }
            }

            /// Set the Coulomb friction coefficient μ.
            pub fn set_friction(&mut self, mu: f64) {
                match self {
                    $( ContactLaw::$law(law) => law.set_friction(mu), )+
                }
            }

            /// Largest normal stiffness over pairs with radii up to `r_max` (see [`Law::kn_max`]).
            pub fn kn_max(&self, r_max: f64) -> f64 {
                match self {
                    $( ContactLaw::$law(law) => law.kn_max(r_max), )+
                }
            }

            /// The law's counterpart against a wall (see [`Law::wall`]).
            pub fn wall(&self) -> WallLaw {
                match self {
                    $( ContactLaw::$law(law) => law.wall(), )+
                }
            }

            /// Elastic normal force of a contact (see [`Law::elastic_normal_force`]).
            pub fn elastic_normal_force(&self, ra: f64, rb: f64, overlap: f64) -> f64 {
                match self {
                    $( ContactLaw::$law(law) => law.elastic_normal_force(ra, rb, overlap), )+
                }
            }

            /// Elastic energy of a contact's normal spring (see [`Law::normal_energy`]).
            pub fn normal_energy(&self, ra: f64, rb: f64, overlap: f64) -> f64 {
                match self {
                    $( ContactLaw::$law(law) => law.normal_energy(ra, rb, overlap), )+
                }
            }
        }
    };
}

/// Work that needs the law's own type, for [`ContactLaw::with`] (a closure cannot be generic over it).
pub trait WithLaw {
    /// What the work returns.
    type Output;
    /// Do the work with `law`.
    fn call<L: Law>(self, law: &L) -> Self::Output;
}

// The list of laws: the first is the default of `material.contact_law`.
contact_laws! {
    /// K_n = k_r·R* (model.md §2.2).
    radius_scaled::RadiusScaled,
    /// One K_n and K_t for every pair, with mass-proportional viscous damping (as LAMMPS/LIGGGHTS).
    global::Global,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_law_is_named_as_its_file_and_its_keys_are_its_own() {
        for &kind in LawKind::ALL {
            let written = toml::Value::try_from(kind).unwrap();
            assert_eq!(written.as_str(), Some(kind.name()));
            assert_eq!(LawParamSet::default().law(kind, 0.5).kind(), kind);
        }
        let mut keys: Vec<_> = LawParamSet::keys().collect();
        let n = keys.len();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), n, "two laws share a key");
    }

    #[test]
    fn default_parameters_pass_their_checks() {
        for &kind in LawKind::ALL {
            LawParamSet::default().check(kind).unwrap();
        }
    }
}
