//! Replicates (model.md §5.6): the jobs of a campaign that differ only in `sample.seed` are replicates of
//! one matrix cell. `campaign-stats.csv` gives per cell and quantity n, the mean, the sample standard
//! deviation and the 95 % confidence interval of the mean (Student t with n − 1 degrees of freedom).

use super::summary::TestRow;
pub use crate::analysis::{Interval, t_975};

use crate::analysis::{EnvelopeFit, fit_envelope};
use crate::table::Plain;
use serde::ser::{Serialize, SerializeStruct, Serializer};
use serde_json::{Value, json};

/// The campaign axis whose values are replicates rather than a variable of the test.
pub const REPLICATE_AXIS: &str = "sample.seed";

/// The quantities of `campaign-stats.csv`, in column order (the `TestRow` fields they come from).
pub const QUANTITIES: [&str; 7] = [
    "peak_q",
    "peak_axial_strain",
    "final_q",
    "final_volumetric_strain",
    "e0",
    "z_peak",
    "chi_peak",
];

/// The four columns of each quantity.
const COLUMNS: [[&str; 4]; 7] = [
    [
        "peak_q_mean",
        "peak_q_std",
        "peak_q_ci95_lo",
        "peak_q_ci95_hi",
    ],
    [
        "peak_axial_strain_mean",
        "peak_axial_strain_std",
        "peak_axial_strain_ci95_lo",
        "peak_axial_strain_ci95_hi",
    ],
    [
        "final_q_mean",
        "final_q_std",
        "final_q_ci95_lo",
        "final_q_ci95_hi",
    ],
    [
        "final_volumetric_strain_mean",
        "final_volumetric_strain_std",
        "final_volumetric_strain_ci95_lo",
        "final_volumetric_strain_ci95_hi",
    ],
    ["e0_mean", "e0_std", "e0_ci95_lo", "e0_ci95_hi"],
    [
        "z_peak_mean",
        "z_peak_std",
        "z_peak_ci95_lo",
        "z_peak_ci95_hi",
    ],
    [
        "chi_peak_mean",
        "chi_peak_std",
        "chi_peak_ci95_lo",
        "chi_peak_ci95_hi",
    ],
];

/// One row of `campaign-stats.csv`: a matrix cell (density, σ3, s and the other axes' tags) over its
/// replicates.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StatsRow {
    /// Density preset.
    pub density: String,
    /// σ3 (Pa).
    pub sigma3: f64,
    /// Suction (Pa).
    pub suction: f64,
    /// Tags of the matrix axes other than the replicate axis.
    pub variant: String,
    /// Replicates of the cell that finished.
    pub n: usize,
    /// The seeds of those replicates, space-separated.
    pub seeds: String,
    /// The statistics of each of `QUANTITIES`.
    pub stats: [Interval; 7],
}

impl Serialize for StatsRow {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let cell = |v: Option<f64>| v.filter(|x| x.is_finite()).map(Plain);
        let mut st = s.serialize_struct("StatsRow", 6 + 4 * QUANTITIES.len())?;
        st.serialize_field("density", &self.density)?;
        st.serialize_field("sigma3", &cell(Some(self.sigma3)))?;
        st.serialize_field("suction", &cell(Some(self.suction)))?;
        st.serialize_field("variant", &self.variant)?;
        st.serialize_field("n", &self.n)?;
        st.serialize_field("seeds", &self.seeds)?;
        for (names, i) in COLUMNS.iter().zip(&self.stats) {
            st.serialize_field(names[0], &cell(i.mean))?;
            st.serialize_field(names[1], &cell(i.std))?;
            st.serialize_field(names[2], &cell(i.lo()))?;
            st.serialize_field(names[3], &cell(i.hi()))?;
        }
        st.end()
    }
}

/// The values of quantity `k` of `QUANTITIES` in a test row.
fn quantity(r: &TestRow, k: usize) -> Option<f64> {
    [
        r.peak_q,
        r.peak_axial_strain,
        r.final_q,
        r.final_volumetric_strain,
        r.e0,
        r.z_peak,
        r.chi_peak,
    ][k]
}

/// The matrix cells of the replicate rows, in row order: (first row, finished rows), rows grouped by
/// density, σ3, s and `tags[k]`, the tags of the row's other extra axes.
fn cells(rows: &[TestRow], tags: &[String]) -> Vec<(usize, Vec<usize>)> {
    let key = |k: usize| {
        let r = &rows[k];
        (
            &r.density,
            r.sigma3.to_bits(),
            r.suction.to_bits(),
            &tags[k],
        )
    };
    let mut out: Vec<(usize, Vec<usize>)> = Vec::new();
    for k in (0..rows.len()).filter(|&k| !rows[k].replicate.is_empty()) {
        let slot = match out.iter().position(|(first, _)| key(*first) == key(k)) {
            Some(slot) => slot,
            None => {
                out.push((k, Vec::new()));
                out.len() - 1
            }
        };
        if rows[k].status == "finished" {
            out[slot].1.push(k);
        }
    }
    out
}

/// The rows of `campaign-stats.csv`: one per matrix cell over its finished replicates (model.md §5.6).
pub fn cell_stats(rows: &[TestRow], tags: &[String]) -> Vec<StatsRow> {
    cells(rows, tags)
        .into_iter()
        .map(|(first, members)| {
            let r0 = &rows[first];
            StatsRow {
                density: r0.density.clone(),
                sigma3: r0.sigma3,
                suction: r0.suction,
                variant: tags[first].clone(),
                n: members.len(),
                seeds: members
                    .iter()
                    .map(|&k| rows[k].replicate.as_str())
                    .collect::<Vec<_>>()
                    .join(" "),
                stats: std::array::from_fn(|q| {
                    Interval::of(members.iter().filter_map(|&k| quantity(&rows[k], q)))
                }),
            }
        })
        .collect()
}

/// JSON of an interval: n, mean, std and the 95 % interval.
fn interval_json(i: &Interval) -> Value {
    json!({"n": i.n, "mean": i.mean, "std": i.std, "ci95": i.lo().zip(i.hi()).map(|(a, b)| [a, b])})
}

/// The strength envelopes over replicates (model.md §5.6): per density, cell and state (peak, residual),
/// one fit of model.md §6 per seed, then the t-interval of M (through the origin), of M and c (with
/// intercept) and of R².
pub fn envelope_intervals(rows: &[TestRow], cell_tags: &[String]) -> Vec<Value> {
    let mut groups: Vec<(&str, &str)> = Vec::new();
    for (r, c) in rows.iter().zip(cell_tags) {
        if !r.replicate.is_empty() && !groups.contains(&(r.density.as_str(), c.as_str())) {
            groups.push((&r.density, c));
        }
    }
    let mut out = Vec::new();
    for (density, cell) in groups {
        let mut seeds: Vec<&str> = Vec::new();
        for (r, c) in rows.iter().zip(cell_tags) {
            if r.density == density && c == cell && !seeds.contains(&r.replicate.as_str()) {
                seeds.push(&r.replicate);
            }
        }
        for (state, p_q) in [
            (
                "peak",
                (|r: &TestRow| r.p_peak.zip(r.peak_q)) as fn(&TestRow) -> _,
            ),
            ("residual", |r: &TestRow| r.p_residual.zip(r.residual_q)),
        ] {
            let fits: Vec<EnvelopeFit> = seeds
                .iter()
                .map(|seed| {
                    let points: Vec<(f64, f64)> = rows
                        .iter()
                        .zip(cell_tags)
                        .filter(|(r, c)| r.density == density && *c == cell)
                        .filter(|(r, _)| r.replicate == *seed && r.status == "finished")
                        .filter_map(|(r, _)| p_q(r))
                        .collect();
                    fit_envelope(&points)
                })
                .filter(|f| f.n > 0)
                .collect();
            let of = |f: &dyn Fn(&EnvelopeFit) -> Option<f64>| {
                interval_json(&Interval::of(fits.iter().filter_map(f)))
            };
            out.push(json!({
                "density": density, "variant": cell, "state": state, "seeds": fits.len(),
                "m_origin": of(&|f| f.through_origin.as_ref().map(|l| l.m)),
                "m": of(&|f| f.with_intercept.as_ref().map(|l| l.m)),
                "c": of(&|f| f.with_intercept.as_ref().map(|l| l.c)),
                "r2": of(&|f| f.with_intercept.as_ref().and_then(|l| l.r2)),
            }));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_tables() {
        // Beyond the tabulated range, against published two-sided 95 % values (ν = 40, 60, 120).
        for (dof, t) in [
            (1, 12.7062),
            (10, 2.2281),
            (40, 2.0211),
            (60, 2.0003),
            (120, 1.9799),
        ] {
            assert!((t_975(dof) - t).abs() < 1e-4, "ν = {dof}: {}", t_975(dof));
        }
    }

    #[test]
    fn interval_of_three_values_by_hand() {
        // 1, 2, 6: mean 3, s² = (4 + 1 + 9)/2 = 7, half-width t(2)·√7/√3 = 4.3027·1.527525 = 6.5725.
        let i = Interval::of([1.0, 2.0, 6.0]);
        assert_eq!(i.n, 3);
        assert!((i.mean.unwrap() - 3.0).abs() < 1e-15);
        assert!((i.std.unwrap() - 7f64.sqrt()).abs() < 1e-14);
        assert!((i.half_width.unwrap() - 6.5725).abs() < 1e-3);
        let one = Interval::of([5.0, f64::NAN]);
        assert_eq!((one.n, one.mean, one.std), (1, Some(5.0), None));
    }
}
