/// A capillary computation refused its input (every variant is a bad input, found before any work).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CapillaryError {
    /// An option out of its range.
    #[error("capillary option `{field}` = {value}: {reason}")]
    Option {
        /// The option's name.
        field: &'static str,
        /// Its value as given.
        value: String,
        /// What it must be.
        reason: &'static str,
    },
    /// A suction (Pa) that is negative or not finite.
    #[error("suction {0} Pa: must be finite and >= 0")]
    Suction(f64),
    /// Centres and radii of different lengths.
    #[error("{centres} centres but {radii} radii")]
    LengthMismatch {
        /// Number of centres.
        centres: usize,
        /// Number of radii.
        radii: usize,
    },
    /// A radius that is not positive and finite.
    #[error("particle {index}: radius {radius} m must be positive and finite")]
    Radius {
        /// Index of the particle.
        index: usize,
        /// Its radius (m).
        radius: f64,
    },
    /// A centre that is not finite.
    #[error("particle {index}: centre is not finite")]
    Centre {
        /// Index of the particle.
        index: usize,
    },
    /// Two spheres one inside the other (d ≤ |R_i − R_j|), which no bridge geometry covers.
    #[error(
        "particles {i} and {j}: one sphere lies inside the other (centre distance {d:e} m, radii {ri:e} m and {rj:e} m)"
    )]
    Nested {
        /// Index of the first particle.
        i: usize,
        /// Index of the second particle.
        j: usize,
        /// Centre distance (m).
        d: f64,
        /// Radius of i (m).
        ri: f64,
        /// Radius of j (m).
        rj: f64,
    },
    /// A particle with more caps than the cap tables hold.
    #[error("particle {index} carries {caps} caps; at most {max} are supported")]
    TooManyCaps {
        /// Index of the particle.
        index: usize,
        /// Its number of caps.
        caps: usize,
        /// The most caps supported.
        max: usize,
    },
}
