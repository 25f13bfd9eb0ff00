//! The implicit ESDIRK 3(2) scheme: order, tolerance, stiff stability and efficiency against
//! DOPRI5, banded Jacobians by column grouping, Jacobian reuse, breakpoints, dense output.

mod common;

use common::{span, ExpSin, Oscillator, Piecewise, Quiet, Recorder};
use undertow_core::RhsError;
use undertow_ode::{
    esdirk_fixed, integrate, Dopri5Settings, FailureReason, ImplicitScheme, ImplicitSettings,
    Method, OdeSystem, Span, Stats,
};

fn implicit(tol: f64) -> Method {
    Method::Implicit(ImplicitSettings::new(tol, tol))
}

#[test]
fn esdirk_fixed_step_observed_order_is_three() {
    let err = |h: f64| {
        let mut y = [1.0];
        esdirk_fixed(&mut ExpSin, h, &span(0.0, 2.0), &mut y, &mut Quiet).unwrap();
        (y[0] - ExpSin::exact(2.0)).abs()
    };
    let (e1, e2, e3) = (err(0.04), err(0.02), err(0.01));
    let (p1, p2) = ((e1 / e2).log2(), (e2 / e3).log2());
    println!("esdirk fixed: errors {e1:.3e} {e2:.3e} {e3:.3e}, orders {p1:.3} {p2:.3}");
    assert!((p1 - 3.0).abs() < 0.3, "order {p1}");
    assert!((p2 - 3.0).abs() < 0.3, "order {p2}");
}

#[test]
fn implicit_global_error_follows_the_tolerance_on_a_smooth_problem() {
    let t_end = 2.0 * std::f64::consts::PI;
    // The 4(3) pair's estimate is about the true local error on this oscillator (the 3(2)'s is
    // pessimistic), so its global error over the ~10-100 steps of a period is larger per
    // tolerance: proportional to it all the same.
    for (scheme, embedded, bound) in [
        (ImplicitScheme::Esdirk32, 2, 10.0),
        (ImplicitScheme::Esdirk43, 3, 50.0),
    ] {
        let mut steps = vec![];
        for tol in [1e-4, 1e-6, 1e-8] {
            let mut sys = Oscillator::new(1.0);
            let mut y = [1.0, 0.0];
            let m = Method::Implicit(ImplicitSettings {
                scheme,
                ..ImplicitSettings::new(tol, tol)
            });
            let s = integrate(&mut sys, &m, &span(0.0, t_end), &mut y, &mut Quiet).unwrap();
            let ex = sys.exact(t_end);
            let err = (y[0] - ex[0]).abs().max((y[1] - ex[1]).abs());
            println!(
                "{scheme:?} tol {tol:.0e}: error {err:.3e} ({:.2} tol), {s:?}",
                err / tol
            );
            assert!(err <= bound * tol, "{scheme:?} tol {tol}: error {err}");
            assert!(
                err >= 0.1 * tol,
                "{scheme:?} tol {tol}: error {err} suspiciously small"
            );
            // A linear problem: the Jacobian is exact once estimated.
            assert!(s.jacobian_evals <= 2, "{s:?}");
            assert_eq!(s.rhs_evals, sys.calls);
            steps.push(s.accepted as f64);
        }
        // The embedded order p̂ controls the step: work grows like tol^(-1/(p̂+1)).
        let p = (steps[2] / steps[0]).log10() / 4.0;
        let want = 1.0 / (embedded + 1) as f64;
        println!("{scheme:?}: steps {steps:?}: exponent {p:.3}");
        assert!((p - want).abs() < 0.07, "{scheme:?}: exponent {p}");
    }
}

/// y' = -λ (y - cos t), y(0) = 1.
struct StiffScalar {
    lambda: f64,
}

impl StiffScalar {
    fn exact(&self, t: f64) -> f64 {
        let l = self.lambda;
        (l * l * t.cos() + l * t.sin()) / (l * l + 1.0) + (-l * t).exp() / (l * l + 1.0)
    }
}

impl OdeSystem for StiffScalar {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), RhsError> {
        d[0] = -self.lambda * (y[0] - t.cos());
        Ok(())
    }
}

fn run(sys: &mut dyn OdeSystem, m: &Method, y: &mut [f64], t_end: f64) -> Stats {
    integrate(sys, m, &span(0.0, t_end), y, &mut Quiet).unwrap()
}

#[test]
fn implicit_is_accurate_and_far_cheaper_than_dopri5_on_a_stiff_scalar_problem() {
    let mut sys = StiffScalar { lambda: 1e6 };
    let tol = 1e-6;
    let mut yi = [1.0];
    let si = run(&mut sys, &implicit(tol), &mut yi, 1.0);
    let mut ye = [1.0];
    let se = run(
        &mut sys,
        &Method::Dopri5(Dopri5Settings::new(tol, tol)),
        &mut ye,
        1.0,
    );
    let exact = sys.exact(1.0);
    let (err_i, err_e) = ((yi[0] - exact).abs(), (ye[0] - exact).abs());
    println!("implicit {si:?} error {err_i:.2e}\ndopri5   {se:?} error {err_e:.2e}");
    assert!(err_i < 10.0 * tol, "implicit error {err_i}");
    assert!(err_e < 10.0 * tol, "dopri5 error {err_e}");
    assert!(
        se.accepted > 10 * si.accepted,
        "{} vs {}",
        se.accepted,
        si.accepted
    );
    assert!(se.rhs_evals > 10 * si.rhs_evals);
}

/// u' = (λ-2) u + (2λ-2) v, v' = (1-λ) u + (1-2λ) v: eigenvalues -1 and -λ,
/// u = 2 e^-t - e^-λt, v = -e^-t + e^-λt from (1, 0).
struct StiffPair {
    lambda: f64,
    calls: u64,
}

impl OdeSystem for StiffPair {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), RhsError> {
        self.calls += 1;
        let l = self.lambda;
        d[0] = (l - 2.0) * y[0] + (2.0 * l - 2.0) * y[1];
        d[1] = (1.0 - l) * y[0] + (1.0 - 2.0 * l) * y[1];
        Ok(())
    }
}

#[test]
fn implicit_is_accurate_and_far_cheaper_than_dopri5_on_a_stiff_pair() {
    let t_end: f64 = 2.0;
    let exact = [2.0 * (-t_end).exp(), -(-t_end).exp()];
    let tol = 1e-6;
    let mut sys = StiffPair {
        lambda: 1e5,
        calls: 0,
    };
    let mut yi = [1.0, 0.0];
    let si = run(
        &mut sys,
        &Method::Implicit(ImplicitSettings::new(tol, 1e-9)),
        &mut yi,
        t_end,
    );
    assert_eq!(si.rhs_evals, sys.calls);
    let mut ye = [1.0, 0.0];
    let se = run(
        &mut sys,
        &Method::Dopri5(Dopri5Settings::new(tol, 1e-9)),
        &mut ye,
        t_end,
    );
    let rel = |y: &[f64]| ((y[0] - exact[0]).abs().max((y[1] - exact[1]).abs())) / exact[0].abs();
    println!(
        "implicit {si:?} rel error {:.2e}\ndopri5   {se:?} rel error {:.2e}",
        rel(&yi),
        rel(&ye)
    );
    assert!(rel(&yi) < 10.0 * tol, "implicit {}", rel(&yi));
    assert!(rel(&ye) < 10.0 * tol, "dopri5 {}", rel(&ye));
    assert!(
        se.accepted > 10 * si.accepted,
        "{} vs {}",
        se.accepted,
        si.accepted
    );
    // Linear with constant Jacobian: estimated once, reused throughout.
    assert_eq!(si.jacobian_evals, 1, "{si:?}");
}

/// Semi-discrete heat equation u_t = u_xx on (0, 1), u = 0 at both ends, n interior nodes:
/// tridiagonal, stiff (eigenvalues down to about -4 / dx^2).
struct Heat {
    n: usize,
    banded: bool,
    calls: u64,
}

impl Heat {
    fn dx(&self) -> f64 {
        1.0 / (self.n + 1) as f64
    }
    /// The slowest mode sin(pi x) decays with the discrete eigenvalue exactly.
    fn exact(&self, t: f64) -> Vec<f64> {
        let dx = self.dx();
        let lam = 4.0 / (dx * dx) * (std::f64::consts::PI * dx / 2.0).sin().powi(2);
        (1..=self.n)
            .map(|i| (std::f64::consts::PI * i as f64 * dx).sin() * (-lam * t).exp())
            .collect()
    }
}

impl OdeSystem for Heat {
    fn dim(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), RhsError> {
        self.calls += 1;
        let inv = 1.0 / (self.dx() * self.dx());
        let n = self.n;
        for i in 0..n {
            let l = if i > 0 { y[i - 1] } else { 0.0 };
            let r = if i + 1 < n { y[i + 1] } else { 0.0 };
            d[i] = (l - 2.0 * y[i] + r) * inv;
        }
        Ok(())
    }
    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        self.banded.then_some((1, 1))
    }
}

#[test]
fn banded_jacobian_costs_three_evaluations_and_gives_the_dense_result() {
    let n = 100;
    let t_end = 0.1;
    let m = Method::Implicit(ImplicitSettings::new(1e-6, 1e-9));
    let mut results = vec![];
    for banded in [true, false] {
        let mut sys = Heat {
            n,
            banded,
            calls: 0,
        };
        let mut y = sys.exact(0.0);
        let s = run(&mut sys, &m, &mut y, t_end);
        assert_eq!(s.rhs_evals, sys.calls);
        let ex = sys.exact(t_end);
        let err = y
            .iter()
            .zip(&ex)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "banded {banded}: {s:?}, error {err:.2e} (amplitude {:.2e})",
            ex[n / 2]
        );
        assert!(err < 1e-5 * ex[n / 2] + 1e-8, "error {err}");
        results.push((s, y));
    }
    let ((sb, yb), (sd, yd)) = (&results[0], &results[1]);
    // Same Jacobian (exact for a linear RHS), so the same steps and nearly the same states...
    assert_eq!(sb.accepted, sd.accepted);
    let diff = yb
        .iter()
        .zip(yd)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-12, "banded vs dense {diff}");
    // ...but a Jacobian costs 3 evaluations (+ its base point) instead of n; the first, which
    // also checks the declared band, 3 w = 9.
    let other_b = sb.rhs_evals - 3 * sb.jacobian_evals - 6;
    let other_d = sd.rhs_evals - n as u64 * sd.jacobian_evals;
    assert_eq!(sb.jacobian_evals, sd.jacobian_evals);
    assert_eq!(other_b, other_d);
    assert!(sd.rhs_evals > sb.rhs_evals + 90 * sb.jacobian_evals);
    // DOPRI5 is stability-limited here (h ~ 3.3 dx^2 / 4).
    let mut sys = Heat {
        n,
        banded: true,
        calls: 0,
    };
    let mut y = sys.exact(0.0);
    let se = run(
        &mut sys,
        &Method::Dopri5(Dopri5Settings::new(1e-6, 1e-9)),
        &mut y,
        t_end,
    );
    println!("dopri5: {se:?}");
    assert!(se.accepted > 10 * sb.accepted);
}

/// Van der Pol in Hairer's scaled form, y1' = y2, y2' = mu ((1 - y1^2) y2 - y1) with
/// mu = 1 / eps = 1e6: relaxation oscillations of period about 1.6, very stiff.
struct VanDerPol {
    mu: f64,
}

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), RhsError> {
        d[0] = y[1];
        d[1] = self.mu * ((1.0 - y[0] * y[0]) * y[1] - y[0]);
        Ok(())
    }
}

#[test]
fn implicit_reuses_the_jacobian_on_a_nonlinear_stiff_problem() {
    // Reference values at t = 2 (Hairer & Wanner, Solving ODEs II, VDPOL with eps = 1e-6).
    let reference = [1.706167732170483, -0.8928097010248125];
    let mut sys = VanDerPol { mu: 1e6 };
    let mut y = [2.0, 0.0];
    let s = run(&mut sys, &implicit(1e-6), &mut y, 2.0);
    let err = (y[0] - reference[0]).abs().max((y[1] - reference[1]).abs());
    println!("{s:?}: y = {y:?}, error {err:.2e}");
    assert!(err < 1e-5, "error {err}");
    // Far fewer Jacobians than steps, and fewer factorizations than trial steps.
    assert!(s.jacobian_evals * 10 < s.accepted, "{s:?}");
    assert!(s.factorizations < s.accepted + s.rejected, "{s:?}");
}

#[test]
fn implicit_steps_end_exactly_on_breakpoints_and_the_solution_is_exact() {
    let sp = Span {
        breakpoints: vec![0.3, 0.7],
        outputs: vec![0.2, 0.3, 0.5],
        ..span(0.0, 1.0)
    };
    let mut sys = Piecewise { calls: 0 };
    let mut y = [0.0, 0.0];
    let mut rec = Recorder::default();
    let s = integrate(&mut sys, &implicit(1e-6), &sp, &mut y, &mut rec).unwrap();
    assert_eq!(s.rhs_evals, sys.calls);
    let ends: Vec<f64> = rec.steps.iter().map(|s| s.0).collect();
    assert!(ends.contains(&0.3) && ends.contains(&0.7), "{ends:?}");
    for (t, ys) in rec.steps.iter().chain(&rec.outputs) {
        for v in ys {
            assert!((v - Piecewise::exact(*t)).abs() < 1e-10, "t = {t}: {v}");
        }
    }
    assert_eq!(rec.outputs.len(), 3);
}

#[test]
fn implicit_dense_output_matches_the_exact_solution_to_the_tolerance() {
    let t_end = 2.0 * std::f64::consts::PI;
    let outputs: Vec<f64> = (0..=100).map(|i| t_end * i as f64 / 100.0).collect();
    for tol in [1e-4, 1e-6, 1e-8] {
        let sp = Span {
            outputs: outputs.clone(),
            ..span(0.0, t_end)
        };
        let mut sys = Oscillator::new(1.0);
        let mut y = [1.0, 0.0];
        let mut rec = Recorder::default();
        let s = integrate(&mut sys, &implicit(tol), &sp, &mut y, &mut rec).unwrap();
        let worst = rec
            .outputs
            .iter()
            .map(|(t, v)| {
                let ex = sys.exact(*t);
                (v[0] - ex[0]).abs().max((v[1] - ex[1]).abs())
            })
            .fold(0.0, f64::max);
        println!(
            "tol {tol:.0e}: worst dense error {worst:.2e} ({:.2} tol)",
            worst / tol
        );
        assert_eq!(rec.outputs.len(), outputs.len());
        assert!(worst < 10.0 * tol, "tol {tol}: {worst}");
        let mut y2 = [1.0, 0.0];
        let s2 = integrate(
            &mut sys,
            &implicit(tol),
            &span(0.0, t_end),
            &mut y2,
            &mut Quiet,
        )
        .unwrap();
        assert_eq!(s, s2, "outputs must not change the steps");
    }
}

/// Entry 1's derivative becomes NaN from t = 0.5 on.
struct NanLater;

impl OdeSystem for NanLater {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), RhsError> {
        d[0] = -y[0];
        d[1] = if t >= 0.5 { f64::NAN } else { -y[1] };
        Ok(())
    }
    fn describe(&self, index: usize) -> String {
        format!("stiff body, entry {index}")
    }
}

#[test]
fn implicit_non_finite_state_fails_naming_the_entry() {
    let mut y = [1.0, 1.0];
    let f = integrate(
        &mut NanLater,
        &implicit(1e-6),
        &span(0.0, 1.0),
        &mut y,
        &mut Quiet,
    )
    .unwrap_err();
    assert_eq!(
        f.reason,
        FailureReason::NonFinite {
            index: 1,
            what: "stiff body, entry 1".into()
        }
    );
    assert!(f.t < 0.5 && f.t > 0.49, "t = {}", f.t);
    assert!(y.iter().all(|v| v.is_finite()));
}

#[test]
fn implicit_invalid_settings_are_refused() {
    for set in [
        ImplicitSettings::new(0.0, 1e-6),
        ImplicitSettings::new(1e-6, f64::NAN),
        ImplicitSettings {
            h_init: Some(-1.0),
            ..ImplicitSettings::new(1e-6, 1e-6)
        },
    ] {
        let r = integrate(
            &mut StiffPair {
                lambda: 1e3,
                calls: 0,
            },
            &Method::Implicit(set),
            &span(0.0, 1.0),
            &mut [1.0, 0.0],
            &mut Quiet,
        );
        assert!(matches!(r, Err(f) if matches!(f.reason, FailureReason::InvalidSettings(_))));
    }
}
