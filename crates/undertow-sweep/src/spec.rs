//! The sweep file (`SWEEP.ron`, docs/sweeps.md): which scene values vary, how, and the metrics
//! kept per case; and the list of cases it stands for.

use std::path::Path;

use anyhow::{anyhow, bail, Result};
use ron::Value;
use serde::Deserialize;

/// Most cases one sweep may have: refused with the number before the list is made.
pub const MAX_CASES: usize = 1_000_000;

/// The root `Sweep(...)`.
#[derive(Debug, Clone, Deserialize)]
#[serde(rename = "Sweep", deny_unknown_fields)]
pub struct SweepFile {
    /// The cases: a full grid, a list, or seeded random samples.
    pub cases: Cases,
    /// What to keep of each case's run.
    pub metrics: Vec<Metric>,
}

/// How the cases are made. Every case starts from the scene file and sets one value per path.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Cases {
    /// Every combination of the axes' values, the first axis varying slowest.
    Grid(Vec<Axis>),
    /// The cases as given: `paths` and, per case, one value for each path.
    List {
        /// The scene paths set by every case.
        paths: Vec<String>,
        /// One row of values per case, in the order of `paths`.
        cases: Vec<Vec<Value>>,
    },
    /// Monte Carlo: `samples` cases, each parameter drawn independently. Case `i` draws from a
    /// stream seeded by (`seed`, `i`), so a case's values do not depend on the shard or the
    /// threads that run it.
    Random {
        /// The seed of the draws.
        seed: u64,
        /// Number of cases.
        samples: usize,
        /// The parameters and their distributions.
        parameters: Vec<Sample>,
    },
}

/// One axis of a grid: a scene path and the values it takes.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// The scene path (docs/sweeps.md), e.g. `tethers["umbilical"].length`.
    pub path: String,
    /// The values, written as in a scene file (a number, a vector `(x, y, z)`, a string).
    pub values: Vec<Value>,
}

/// A random parameter of a Monte Carlo sweep.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Sample {
    /// Uniform in \[low, high).
    Uniform {
        /// The scene path.
        path: String,
        /// Lower bound, in the field's unit.
        low: f64,
        /// Upper bound, in the field's unit.
        high: f64,
    },
    /// Log-uniform in \[low, high), both > 0 (a gain over decades).
    LogUniform {
        /// The scene path.
        path: String,
        /// Lower bound, > 0, in the field's unit.
        low: f64,
        /// Upper bound, > low, in the field's unit.
        high: f64,
    },
    /// A whole number in \[low, high\] (a count, a seed).
    Integer {
        /// The scene path.
        path: String,
        /// Smallest value.
        low: i64,
        /// Largest value.
        high: i64,
    },
    /// One of the values, each as likely.
    Choice {
        /// The scene path.
        path: String,
        /// The values to choose from.
        values: Vec<Value>,
    },
}

impl Sample {
    fn path(&self) -> &str {
        match self {
            Sample::Uniform { path, .. }
            | Sample::LogUniform { path, .. }
            | Sample::Integer { path, .. }
            | Sample::Choice { path, .. } => path,
        }
    }
}

/// One number kept per case, from an output column over a time window, or from the run's
/// summary.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Metric {
    /// Column name in sweep.csv; default `<stat>:<column>`.
    #[serde(default)]
    pub name: Option<String>,
    /// A timeseries.csv column (docs/outputs.md), e.g. `umbilical.tension_to`; for
    /// [`Stat::Summary`] a summary entry `<component>.<key>`, e.g.
    /// `umbilical.max_abs_length_error`.
    pub column: String,
    /// What to keep.
    pub stat: Stat,
    /// Start of the window, s; default: the start of the run.
    #[serde(default)]
    pub from: Option<f64>,
    /// End of the window, s; default: the end of the run.
    #[serde(default)]
    pub until: Option<f64>,
}

impl Metric {
    /// The metric's column name in sweep.csv.
    pub fn label(&self) -> String {
        self.name.clone().unwrap_or_else(|| {
            let s = format!("{:?}", self.stat).to_lowercase();
            format!("{s}:{}", self.column)
        })
    }
}

/// A statistic of a column over the window's output rows (output instants, `output.dt` apart).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum Stat {
    /// Largest value.
    Max,
    /// Smallest value.
    Min,
    /// Largest absolute value.
    MaxAbs,
    /// Mean of the rows.
    Mean,
    /// Root mean square of the rows.
    Rms,
    /// The value at the last row of the window.
    Final,
    /// A summary.json entry of a component (over every accepted step); no window.
    Summary,
}

/// One case: its number in the sweep and one value per parameter path.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Position in the sweep, from 0.
    pub id: usize,
    /// The values, in the order of [`SweepFile::paths`].
    pub values: Vec<Value>,
}

/// SplitMix64 (Steele, Lea and Flood 2014): tiny, and a given seed gives the same numbers on
/// every platform and version, which a recorded sweep needs.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in \[0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

impl SweepFile {
    /// Reads a sweep file; errors name the file, line and column.
    pub fn load(path: &Path) -> Result<SweepFile> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow!("{}: cannot read the sweep file: {e}", path.display()))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses a sweep file's text; `file` is only used in errors.
    pub fn parse(text: &str, file: &str) -> Result<SweepFile> {
        // Optional fields are written as plain values (`until: 69.9`, not `Some(69.9)`).
        let s: SweepFile = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str(text)
            .map_err(|e| anyhow!("{file}:{e}"))?;
        s.check().map_err(|e| anyhow!("{file}: {e}"))?;
        Ok(s)
    }

    fn check(&self) -> Result<()> {
        let n = self.count();
        if n > MAX_CASES as u128 {
            bail!("the sweep has {n} cases: expected at most {MAX_CASES}");
        }
        if let Cases::List { paths, cases } = &self.cases {
            for (i, c) in cases.iter().enumerate() {
                if c.len() != paths.len() {
                    bail!(
                        "cases[{i}] has {} values: expected {}, one per path",
                        c.len(),
                        paths.len()
                    );
                }
            }
        }
        if let Cases::Random { parameters, .. } = &self.cases {
            for p in parameters {
                let ok = match p {
                    Sample::Uniform { low, high, .. } => {
                        low.is_finite() && high.is_finite() && low < high
                    }
                    Sample::LogUniform { low, high, .. } => {
                        *low > 0.0 && high.is_finite() && low < high
                    }
                    Sample::Integer { low, high, .. } => low <= high,
                    Sample::Choice { values, .. } => !values.is_empty(),
                };
                if !ok {
                    bail!(
                        "the parameter `{}` has an empty or invalid range: expected \
                         low < high (low > 0 for LogUniform), or some values to choose from",
                        p.path()
                    );
                }
            }
        }
        let mut labels: Vec<String> = self.metrics.iter().map(Metric::label).collect();
        labels.sort();
        if let Some(w) = labels.windows(2).find(|w| w[0] == w[1]) {
            bail!("two metrics are named `{}`: expected distinct names", w[0]);
        }
        Ok(())
    }

    /// Number of cases (u128: a grid's product may overflow before it is refused).
    fn count(&self) -> u128 {
        match &self.cases {
            Cases::Grid(axes) => axes.iter().map(|a| a.values.len() as u128).product(),
            Cases::List { cases, .. } => cases.len() as u128,
            Cases::Random { samples, .. } => *samples as u128,
        }
    }

    /// The scene paths every case sets, in column order.
    pub fn paths(&self) -> Vec<String> {
        match &self.cases {
            Cases::Grid(axes) => axes.iter().map(|a| a.path.clone()).collect(),
            Cases::List { paths, .. } => paths.clone(),
            Cases::Random { parameters, .. } => {
                parameters.iter().map(|p| p.path().to_string()).collect()
            }
        }
    }

    /// Every case of the sweep, in order.
    pub fn cases(&self) -> Vec<Case> {
        let n = self.count() as usize;
        (0..n)
            .map(|id| Case {
                id,
                values: self.values_of(id),
            })
            .collect()
    }

    fn values_of(&self, id: usize) -> Vec<Value> {
        match &self.cases {
            Cases::Grid(axes) => {
                let mut rest = id;
                let mut v: Vec<Value> = axes
                    .iter()
                    .rev()
                    .map(|a| {
                        let k = rest % a.values.len();
                        rest /= a.values.len();
                        a.values[k].clone()
                    })
                    .collect();
                v.reverse();
                v
            }
            Cases::List { cases, .. } => cases[id].clone(),
            Cases::Random {
                seed, parameters, ..
            } => {
                let mut stream = SplitMix(*seed);
                let mut rng =
                    SplitMix(stream.next() ^ (id as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
                parameters
                    .iter()
                    .map(|p| match p {
                        Sample::Uniform { low, high, .. } => {
                            Value::from(low + (high - low) * rng.unit())
                        }
                        Sample::LogUniform { low, high, .. } => {
                            Value::from((low.ln() + (high.ln() - low.ln()) * rng.unit()).exp())
                        }
                        Sample::Integer { low, high, .. } => {
                            let span = (*high as i128 - *low as i128 + 1) as u128;
                            let k = (rng.next() as u128 % span) as i128;
                            Value::from((*low as i128 + k) as i64)
                        }
                        Sample::Choice { values, .. } => {
                            values[(rng.next() % values.len() as u64) as usize].clone()
                        }
                    })
                    .collect()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_varies_its_first_axis_slowest() {
        let s = SweepFile::parse(
            r#"Sweep(cases: Grid([(path: "a", values: [1, 2]), (path: "b", values: [10, 20, 30])]),
                    metrics: [])"#,
            "t.ron",
        )
        .unwrap();
        let c = s.cases();
        assert_eq!(c.len(), 6);
        let show = |v: &[Value]| v.iter().map(crate::run::show).collect::<Vec<_>>();
        assert_eq!(show(&c[1].values), ["1", "20"]);
        assert_eq!(show(&c[3].values), ["2", "10"]);
    }

    #[test]
    fn random_cases_are_the_same_whatever_the_order_and_stay_in_range() {
        let s = SweepFile::parse(
            r#"Sweep(cases: Random(seed: 7, samples: 2000, parameters: [
                    Uniform(path: "a", low: -1.0, high: 3.0),
                    LogUniform(path: "b", low: 1e2, high: 1e6),
                    Integer(path: "c", low: 3, high: 5),
                ]), metrics: [])"#,
            "t.ron",
        )
        .unwrap();
        let c = s.cases();
        assert_eq!(s.values_of(1234), c[1234].values);
        let num = |v: &Value| match v {
            Value::Number(n) => n.into_f64(),
            _ => f64::NAN,
        };
        let a: Vec<f64> = c.iter().map(|c| num(&c.values[0])).collect();
        assert!(a.iter().all(|x| (-1.0..3.0).contains(x)));
        let mean = a.iter().sum::<f64>() / a.len() as f64;
        // Uniform on [-1, 3): mean 1, standard error 4 / sqrt(12 * 2000) = 0.026.
        assert!((mean - 1.0).abs() < 0.1, "{mean}");
        let b: Vec<f64> = c.iter().map(|c| num(&c.values[1]).log10()).collect();
        assert!(b.iter().all(|x| (2.0..6.0).contains(x)));
        let ints: Vec<f64> = c.iter().map(|c| num(&c.values[2])).collect();
        for k in [3.0, 4.0, 5.0] {
            let share = ints.iter().filter(|&&x| x == k).count() as f64 / 2000.0;
            assert!((share - 1.0 / 3.0).abs() < 0.05, "{k}: {share}");
        }
    }

    #[test]
    fn a_grid_too_large_is_refused_with_its_size() {
        let axis = format!("(path: \"a\", values: [{}])", vec!["1"; 1000].join(","));
        let text = format!("Sweep(cases: Grid([{axis}, {axis}, {axis}]), metrics: [])");
        let e = SweepFile::parse(&text, "t.ron").unwrap_err().to_string();
        assert!(e.contains("1000000000 cases"), "{e}");
    }
}
