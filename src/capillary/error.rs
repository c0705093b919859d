/// A capillary computation refused its input (every variant is a bad input, found before any work).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CapillaryError {
    #[error("capillary option `{field}` = {value}: {reason}")]
    Option {
        field: &'static str,
        value: String,
        reason: &'static str,
    },
    #[error("suction {0} Pa: must be finite and >= 0")]
    Suction(f64),
    #[error("{centres} centres but {radii} radii")]
    LengthMismatch { centres: usize, radii: usize },
    #[error("particle {index}: radius {radius} m must be positive and finite")]
    Radius { index: usize, radius: f64 },
    #[error("particle {index}: centre is not finite")]
    Centre { index: usize },
    #[error(
        "particles {i} and {j}: one sphere lies inside the other (centre distance {d:e} m, radii {ri:e} m and {rj:e} m)"
    )]
    Nested {
        i: usize,
        j: usize,
        d: f64,
        ri: f64,
        rj: f64,
    },
    #[error("particle {index} carries {caps} caps; at most {max} are supported")]
    TooManyCaps {
        index: usize,
        caps: usize,
        max: usize,
    },
}
