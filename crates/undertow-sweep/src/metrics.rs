//! The metrics of one case, gathered from the output rows as the run makes them (nothing is
//! stored per row).

use undertow_graph::{Graph, Recorder};
use undertow_ode::Flow;

use crate::path::close_matches;
use crate::spec::{Metric, Stat};

/// Rows within this much of a window's bounds are inside it \[s\] (output instants are sums of
/// `dt` and carry rounding).
const EDGE: f64 = 1e-9;

#[derive(Debug, Clone)]
struct Gauge {
    column: usize,
    stat: Stat,
    from: f64,
    until: f64,
    n: usize,
    sum: f64,
    sum_sq: f64,
    max: f64,
    min: f64,
    last: f64,
}

/// A metric whose column or summary entry the scene does not have.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricError {
    /// No output column of that name.
    #[error("metric `{label}`: the scene has no output column `{column}`; close matches: {close}")]
    NoColumn {
        /// The metric as the sweep file names it.
        label: String,
        /// The column it reads.
        column: String,
        /// The scene's columns close to it (all of them when none is).
        close: String,
    },
    /// No summary entry of that name.
    #[error("metric `{label}`: the run has no summary entry `{column}`; close matches: {close}")]
    NoSummary {
        /// The metric as the sweep file names it.
        label: String,
        /// The summary entry it reads (`component.key`).
        column: String,
        /// The run's entries close to it (all of them when none is).
        close: String,
    },
}

/// A [`Recorder`] that keeps the sweep's statistics of its columns.
#[derive(Debug, Clone)]
pub struct Gauges {
    gauges: Vec<Option<Gauge>>,
}

impl Gauges {
    /// Maps each metric to its column of `graph`; the error names the metric's column and the
    /// close matches among the scene's columns.
    pub fn new(metrics: &[Metric], graph: &Graph) -> Result<Self, MetricError> {
        let columns = graph.columns();
        let gauges = metrics
            .iter()
            .map(|m| {
                if m.stat == Stat::Summary {
                    return Ok(None);
                }
                let column = columns.iter().position(|c| *c == m.column).ok_or_else(|| {
                    MetricError::NoColumn {
                        label: m.label(),
                        column: m.column.clone(),
                        close: close_matches(&m.column, columns.iter().map(String::as_str)),
                    }
                })?;
                Ok(Some(Gauge {
                    column,
                    stat: m.stat,
                    from: m.from.unwrap_or(f64::NEG_INFINITY),
                    until: m.until.unwrap_or(f64::INFINITY),
                    n: 0,
                    sum: 0.0,
                    sum_sq: 0.0,
                    max: f64::NEG_INFINITY,
                    min: f64::INFINITY,
                    last: f64::NAN,
                }))
            })
            .collect::<Result<_, MetricError>>()?;
        Ok(Self { gauges })
    }

    /// The metrics' values in order (NaN for a window with no rows); summary metrics are read
    /// from `graph`'s summaries (the error names a missing one and the close matches).
    pub fn values(&self, metrics: &[Metric], graph: &Graph) -> Result<Vec<f64>, MetricError> {
        let summaries: Vec<(String, f64)> = graph
            .summaries()
            .into_iter()
            .flat_map(|(c, kv)| kv.into_iter().map(move |(k, v)| (format!("{c}.{k}"), v)))
            .collect();
        metrics
            .iter()
            .zip(&self.gauges)
            .map(|(m, g)| match g {
                None => summaries
                    .iter()
                    .find(|(k, _)| *k == m.column)
                    .map(|(_, v)| *v)
                    .ok_or_else(|| MetricError::NoSummary {
                        label: m.label(),
                        column: m.column.clone(),
                        close: close_matches(&m.column, summaries.iter().map(|(k, _)| k.as_str())),
                    }),
                Some(g) if g.n == 0 => Ok(f64::NAN),
                Some(g) => Ok(match g.stat {
                    Stat::Max => g.max,
                    Stat::Min => g.min,
                    Stat::MaxAbs => g.max.abs().max(g.min.abs()),
                    Stat::Mean => g.sum / g.n as f64,
                    Stat::Rms => (g.sum_sq / g.n as f64).sqrt(),
                    Stat::Final | Stat::Summary => g.last,
                }),
            })
            .collect()
    }
}

impl Recorder for Gauges {
    fn row(&mut self, _graph: &mut Graph, t: f64, _y: &[f64], row: &[f64]) -> Flow {
        for g in self.gauges.iter_mut().flatten() {
            if t < g.from - EDGE || t > g.until + EDGE {
                continue;
            }
            let v = row[g.column];
            g.n += 1;
            g.sum += v;
            g.sum_sq += v * v;
            g.max = g.max.max(v);
            g.min = g.min.min(v);
            g.last = v;
        }
        Flow::Continue
    }
}
