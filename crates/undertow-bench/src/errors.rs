//! Errors of a run against the reference run, at the output instants both share.

use crate::case::Trace;

/// The accuracy of one case. Tension and position errors compare the case with the reference at
/// the same output instants; all are NaN when the case did not finish.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseErrors {
    /// Largest |L_a - L_r| / L_r of the case itself over every accepted step, dimensionless.
    pub max_abs_length_error: f64,
    /// RMS of (T_from - T_from,ref) over the output instants \[N\].
    pub rms_tension_from: f64,
    /// Largest |T_from - T_from,ref| \[N\].
    pub max_tension_from: f64,
    /// RMS of (T_to - T_to,ref) \[N\].
    pub rms_tension_to: f64,
    /// Largest |T_to - T_to,ref| \[N\].
    pub max_tension_to: f64,
    /// RMS distance between the case's and the reference's probe point (the reference's last
    /// element, next to the fast end) \[m\].
    pub rms_node: f64,
    /// The headline error used for the Pareto front and the verdict, dimensionless: the larger of
    /// the two ends' RMS tension errors, each divided by the RMS of the reference tension at that
    /// end (a free end, whose tension is 0, is left out).
    pub error: f64,
}

impl CaseErrors {
    /// Every error NaN except the case's own length error (for a case that did not finish).
    pub fn unfinished(max_abs_length_error: f64) -> Self {
        CaseErrors {
            max_abs_length_error,
            rms_tension_from: f64::NAN,
            max_tension_from: f64::NAN,
            rms_tension_to: f64::NAN,
            max_tension_to: f64::NAN,
            rms_node: f64::NAN,
            error: f64::NAN,
        }
    }
}

/// Two runs whose output instants differ (not of the same scene span and output step).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "the case has {} output instants ({} .. {} s), the reference {} ({} .. {} s): \
     expected the same instants",
    case.0, case.1, case.2, reference.0, reference.1, reference.2
)]
pub struct InstantsDiffer {
    /// The case's instant count, first and last instants \[s\] (NaN when it has none).
    pub case: (usize, f64, f64),
    /// The reference's, likewise.
    pub reference: (usize, f64, f64),
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        (s / n as f64).sqrt()
    }
}

/// Compares `case` with `reference` at their output instants. Errors when the instants differ
/// (the two runs are not of the same scene span and output step).
pub fn compare(
    case: &Trace,
    reference: &Trace,
    max_abs_length_error: f64,
) -> Result<CaseErrors, InstantsDiffer> {
    if case.t.len() != reference.t.len()
        || case
            .t
            .iter()
            .zip(&reference.t)
            .any(|(a, b)| (a - b).abs() > 1e-9 * b.abs().max(1.0))
    {
        let span = |t: &[f64]| {
            let at = |v: Option<&f64>| v.copied().unwrap_or(f64::NAN);
            (t.len(), at(t.first()), at(t.last()))
        };
        return Err(InstantsDiffer {
            case: span(&case.t),
            reference: span(&reference.t),
        });
    }
    let diff = |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x - y).collect() };
    let d_from = diff(&case.tension_from, &reference.tension_from);
    let d_to = diff(&case.tension_to, &reference.tension_to);
    let max_abs = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let rms_from = rms(d_from.iter().copied());
    let rms_to = rms(d_to.iter().copied());
    let ref_from = rms(reference.tension_from.iter().copied());
    let ref_to = rms(reference.tension_to.iter().copied());
    let rel = |e: f64, r: f64| if r > 0.0 { e / r } else { f64::NAN };
    let error = [rel(rms_from, ref_from), rel(rms_to, ref_to)]
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(f64::NAN, f64::max);
    let rms_node = rms(case.probe_w.iter().zip(&reference.probe_w).map(|(a, b)| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    }));
    Ok(CaseErrors {
        max_abs_length_error,
        rms_tension_from: rms_from,
        max_tension_from: max_abs(&d_from),
        rms_tension_to: rms_to,
        max_tension_to: max_abs(&d_to),
        rms_node,
        error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(tf: &[f64], tt: &[f64]) -> Trace {
        Trace {
            t: (0..tf.len()).map(|i| i as f64 * 0.1).collect(),
            tension_from: tf.to_vec(),
            tension_to: tt.to_vec(),
            length_error: vec![0.0; tf.len()],
            probe_w: vec![[0.0; 3]; tf.len()],
            end_links: vec![[1.0; 2]; tf.len()],
        }
    }

    #[test]
    fn tension_errors_are_rms_and_max_of_the_difference() {
        let r = trace(&[10.0, 10.0, 10.0, 10.0], &[100.0; 4]);
        let c = trace(&[11.0, 9.0, 11.0, 9.0], &[100.0, 100.0, 100.0, 104.0]);
        let e = compare(&c, &r, 0.0).unwrap();
        assert!((e.rms_tension_from - 1.0).abs() < 1e-12);
        assert!((e.max_tension_from - 1.0).abs() < 1e-12);
        assert!((e.rms_tension_to - 2.0).abs() < 1e-12);
        assert!((e.max_tension_to - 4.0).abs() < 1e-12);
        // from: 1 / 10 = 0.1, to: 2 / 100 = 0.02: the larger is the headline
        assert!((e.error - 0.1).abs() < 1e-12);
    }

    #[test]
    fn different_instants_are_refused() {
        let r = trace(&[1.0; 4], &[1.0; 4]);
        let c = trace(&[1.0; 3], &[1.0; 3]);
        let e = compare(&c, &r, 0.0).unwrap_err();
        assert_eq!((e.case.0, e.reference.0), (3, 4));
        assert!(e.to_string().contains("3 output instants"), "{e}");
    }
}
