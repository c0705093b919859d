//! Statistics over replicates (model.md §5.6): n, mean, sample standard deviation and the 95 % confidence
//! interval of the mean by Student's t, shared by the campaign's summary and the report's figures.

/// The two-sided 95 % quantile t₀.₉₇₅ of Student's t distribution with `dof` degrees of freedom (model.md
/// §5.6): tabulated to 4 decimals up to 30, the Cornish–Fisher expansion in 1/ν about the normal quantile
/// beyond (its error there is below 1e-4).
pub fn t_975(dof: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281, 2.2010,
        2.1788, 2.1604, 2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860, 2.0796, 2.0739,
        2.0687, 2.0639, 2.0595, 2.0555, 2.0518, 2.0484, 2.0452, 2.0423,
    ];
    assert!(dof >= 1, "Student t needs at least one degree of freedom");
    if dof <= TABLE.len() {
        return TABLE[dof - 1];
    }
    let z: f64 = 1.959_963_984_540_054;
    let v = dof as f64;
    let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
    z + (z3 + z) / (4.0 * v)
        + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * v * v)
        + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * v.powi(3))
}

/// n, mean, sample standard deviation and the 95 % t-interval of the mean of some values.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Interval {
    /// Number of values.
    pub n: usize,
    /// Their mean (None without values).
    pub mean: Option<f64>,
    /// Sample standard deviation, n − 1 in the denominator (None below two values).
    pub std: Option<f64>,
    /// Half-width of the 95 % interval of the mean, t₀.₉₇₅(n − 1)·std/√n (None below two values).
    pub half_width: Option<f64>,
}

impl Interval {
    /// The statistics of the finite values of `values`.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        let n = v.len();
        if n == 0 {
            return Self::default();
        }
        let mean = v.iter().sum::<f64>() / n as f64;
        if n < 2 {
            return Self {
                n,
                mean: Some(mean),
                ..Self::default()
            };
        }
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let std = var.sqrt();
        Self {
            n,
            mean: Some(mean),
            std: Some(std),
            half_width: Some(t_975(n - 1) * std / (n as f64).sqrt()),
        }
    }

    /// Lower end of the interval.
    pub fn lo(&self) -> Option<f64> {
        Some(self.mean? - self.half_width?)
    }

    /// Upper end of the interval.
    pub fn hi(&self) -> Option<f64> {
        Some(self.mean? + self.half_width?)
    }
}
