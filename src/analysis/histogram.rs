//! Force-magnitude statistics with fixed-width bins (model.md §6: 1 µN bins).

use serde::{Deserialize, Serialize};

/// Bins beyond this many are folded into `overflow`, so a runaway force cannot allocate without bound.
pub const MAX_BINS: usize = 100_000;

/// Magnitudes in bins of equal width from 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    /// Bin width (N); bin k holds values in [k·w, (k+1)·w).
    pub bin_width: f64,
    /// Count per bin.
    pub counts: Vec<u64>,
    /// Values at or beyond MAX_BINS·w.
    pub overflow: u64,
    /// Number of values.
    pub n: usize,
    /// Mean magnitude (N); 0 when empty.
    pub mean: f64,
    /// Largest magnitude (N); 0 when empty.
    pub max: f64,
}

impl Histogram {
    /// Histogram of non-negative `values` with bin width `w` > 0.
    pub fn of(values: &[f64], w: f64) -> Self {
        let max = values.iter().fold(0.0_f64, |m, &v| m.max(v));
        let n_bins = if values.is_empty() {
            0
        } else {
            ((max / w).floor() as usize + 1).min(MAX_BINS)
        };
        let mut counts = vec![0u64; n_bins];
        let mut overflow = 0;
        for &v in values {
            let k = (v.max(0.0) / w).floor() as usize;
            match counts.get_mut(k) {
                Some(c) => *c += 1,
                None => overflow += 1,
            }
        }
        let mean = if values.is_empty() {
            0.0
        } else {
            values.iter().sum::<f64>() / values.len() as f64
        };
        Self {
            bin_width: w,
            counts,
            overflow,
            n: values.len(),
            mean,
            max,
        }
    }

    /// Lower edge of bin k (N).
    pub fn edge(&self, k: usize) -> f64 {
        k as f64 * self.bin_width
    }
}
