//! Failures are values, not panics: non-finite states, step-size underflow, RHS errors and
//! invalid settings; and an observer can end a run early with Ok.

mod common;

use common::{span, Oscillator, Quiet};
use undertow_core::RhsError;
use undertow_ode::{
    dopri5_fixed, integrate, Dopri5Settings, Failure, FailureReason, Flow, ImplicitSettings,
    Method, Observer, OdeSystem, Span,
};

/// Entry 1 gets a NaN derivative from t = 0.5 on; entry 0 is a constant drift.
struct NanAfterHalf;

impl OdeSystem for NanAfterHalf {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, _y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        dydt[0] = 1.0;
        dydt[1] = if t >= 0.5 { f64::NAN } else { 1.0 };
        Ok(())
    }
    fn kinematic_mask(&self) -> Option<&[bool]> {
        Some(&[false, true])
    }
    fn describe(&self, index: usize) -> String {
        format!("test body, entry {index}")
    }
}

/// y' = y^2, y(0) = 1: y = 1 / (1 - t) blows up at t = 1.
struct BlowUp;

impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        dydt[0] = y[0] * y[0];
        Ok(())
    }
}

/// Fails with an error from t = 0.25 on.
struct Singular;

impl OdeSystem for Singular {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        if t >= 0.25 {
            return Err(RhsError {
                message: "singular mass matrix in body 3".into(),
            });
        }
        dydt[0] = 1.0;
        Ok(())
    }
}

fn expect_non_finite(r: Result<undertow_ode::Stats, Failure>, what: &str) -> Failure {
    match r {
        Err(f) => {
            match &f.reason {
                FailureReason::NonFinite { index, what: w } => {
                    assert_eq!(*index, 1, "{what}");
                    assert_eq!(w, "test body, entry 1", "{what}");
                }
                other => panic!("{what}: {other:?}"),
            }
            f
        }
        Ok(s) => panic!("{what}: succeeded with {s:?}"),
    }
}

#[test]
fn non_finite_state_fails_naming_the_entry_for_every_scheme() {
    let sp = span(0.0, 1.0);
    let mut y = [0.0, 0.0];
    let m = Method::Dopri5(Dopri5Settings::new(1e-6, 1e-6));
    let f = expect_non_finite(
        integrate(&mut NanAfterHalf, &m, &sp, &mut y, &mut Quiet),
        "dopri5",
    );
    // DOPRI5 shrinks the step towards t = 0.5 until it underflows; the state left in y is the
    // last accepted one, finite and just before 0.5.
    assert!(f.t < 0.5 && f.t > 0.5 - 1e-9, "t = {}", f.t);
    assert!(f.stats.rejected > 10);
    assert!(y.iter().all(|v| v.is_finite()));
    assert!((y[0] - f.t).abs() < 1e-12);
    assert!(f.to_string().contains("test body, entry 1"));

    for (m, name) in [
        (Method::Rk4 { h: 0.1 }, "rk4"),
        (Method::SymplecticEuler { h: 0.1 }, "symplectic euler"),
    ] {
        let mut y = [0.0, 0.0];
        let f = expect_non_finite(
            integrate(&mut NanAfterHalf, &m, &sp, &mut y, &mut Quiet),
            name,
        );
        // The step from 0.4 (RK4's last stage at 0.5) or from 0.5 (Euler samples at its start).
        let want = if name == "rk4" { 0.4 } else { 0.5 };
        assert!((f.t - want).abs() < 1e-12, "{name}: t = {}", f.t);
        assert!((y[0] - f.t).abs() < 1e-12, "{name}: y = {y:?}");
    }
    let mut y = [0.0, 0.0];
    expect_non_finite(
        dopri5_fixed(&mut NanAfterHalf, 0.1, &sp, &mut y, &mut Quiet),
        "fixed",
    );
}

#[test]
fn blow_up_fails_with_step_size_underflow_near_the_singularity() {
    let set = Dopri5Settings {
        h_min: 1e-10,
        ..Dopri5Settings::new(1e-8, 1e-8)
    };
    let mut y = [1.0];
    let r = integrate(
        &mut BlowUp,
        &Method::Dopri5(set),
        &span(0.0, 2.0),
        &mut y,
        &mut Quiet,
    );
    let f = r.unwrap_err();
    match &f.reason {
        FailureReason::StepSizeUnderflow { h, index, what } => {
            assert!(*h < 1e-10);
            // The only entry, with the default description.
            assert_eq!((*index, what.as_str()), (Some(0), "state[0]"));
        }
        other => panic!("{other:?}"),
    }
    assert!(f.t > 0.999 && f.t < 1.0, "t = {}", f.t);
    assert!(y[0] > 1e3 && y[0].is_finite(), "y = {}", y[0]);
}

/// Four entries: three decay quietly (one of them fast), entry 2 follows y' = y^2 and blows up
/// at t = 1.
struct ChainWithBlowUp;

impl OdeSystem for ChainWithBlowUp {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        dydt[0] = -y[0];
        dydt[1] = -50.0 * y[1];
        dydt[2] = y[2] * y[2];
        dydt[3] = -0.5 * y[3];
        Ok(())
    }
    fn describe(&self, index: usize) -> String {
        format!("tether umbilical, element {}, vz", index + 1)
    }
}

#[test]
fn step_size_underflow_names_the_entry_with_the_largest_error() {
    for m in [
        Method::Dopri5(Dopri5Settings {
            h_min: 1e-10,
            ..Dopri5Settings::new(1e-6, 1e-6)
        }),
        Method::Implicit(ImplicitSettings {
            h_min: 1e-10,
            ..ImplicitSettings::new(1e-6, 1e-6)
        }),
    ] {
        let mut y = [1.0; 4];
        let f = integrate(
            &mut ChainWithBlowUp,
            &m,
            &span(0.0, 2.0),
            &mut y,
            &mut Quiet,
        )
        .unwrap_err();
        assert_eq!(
            f.reason,
            FailureReason::StepSizeUnderflow {
                h: match f.reason {
                    FailureReason::StepSizeUnderflow { h, .. } => h,
                    _ => f64::NAN,
                },
                index: Some(2),
                what: "tether umbilical, element 3, vz".into(),
            },
            "{m:?}"
        );
        // Near the blow-up at t = 1 (the numerical one lags by about the tolerance).
        assert!((f.t - 1.0).abs() < 1e-3, "{m:?}: t = {}", f.t);
        let msg = f.to_string();
        assert!(
            msg.starts_with("step size underflow at t = ")
                && msg.ends_with(" s) in tether umbilical, element 3, vz"),
            "{msg}"
        );
    }
}

#[test]
fn underflow_message_without_an_entry_names_only_time_and_step() {
    // A fixed step below the resolution of t: no trial was rejected for its error.
    let sp = span(1e6, 1e6 + 1.0);
    let mut y = [0.0, 0.0];
    let f = integrate(
        &mut Oscillator::new(1.0),
        &Method::Rk4 { h: 1e-12 },
        &sp,
        &mut y,
        &mut Quiet,
    )
    .unwrap_err();
    assert_eq!(
        f.reason,
        FailureReason::StepSizeUnderflow {
            h: 1e-12,
            index: None,
            what: String::new()
        }
    );
    assert_eq!(
        f.to_string(),
        "step size underflow at t = 1000000.000000 s (h = 1.000e-12 s)"
    );
}

#[test]
fn rhs_error_is_reported_with_its_message() {
    let mut y = [0.0];
    for m in [
        Method::Dopri5(Dopri5Settings::new(1e-6, 1e-6)),
        Method::Rk4 { h: 0.1 },
    ] {
        let f = integrate(&mut Singular, &m, &span(0.0, 1.0), &mut y, &mut Quiet).unwrap_err();
        assert!(f.t < 0.25, "t = {}", f.t);
        assert_eq!(
            f.reason,
            FailureReason::Rhs(RhsError {
                message: "singular mass matrix in body 3".into()
            })
        );
    }
}

#[test]
fn invalid_settings_are_refused_before_any_evaluation() {
    let ok = span(0.0, 1.0);
    let d = |f: fn(&mut Dopri5Settings)| {
        let mut s = Dopri5Settings::new(1e-6, 1e-6);
        f(&mut s);
        Method::Dopri5(s)
    };
    let cases: Vec<(Method, Span, usize)> = vec![
        (d(|s| s.rtol = 0.0), ok.clone(), 2),
        (d(|s| s.atol = -1.0), ok.clone(), 2),
        (d(|s| s.rtol = f64::NAN), ok.clone(), 2),
        (d(|s| s.h_init = Some(0.0)), ok.clone(), 2),
        (d(|s| s.h_max = 0.0), ok.clone(), 2),
        (d(|s| s.h_min = -1.0), ok.clone(), 2),
        (Method::Rk4 { h: 0.0 }, ok.clone(), 2),
        (Method::Rk4 { h: f64::INFINITY }, ok.clone(), 2),
        (Method::SymplecticEuler { h: -0.1 }, ok.clone(), 2),
        (Method::Rk4 { h: 0.1 }, span(1.0, 1.0), 2),
        (Method::Rk4 { h: 0.1 }, ok.clone(), 3),
    ];
    for (m, sp, n) in cases {
        let mut sys = Oscillator::new(1.0);
        let mut y = vec![1.0; n];
        let r = integrate(&mut sys, &m, &sp, &mut y, &mut Quiet);
        assert!(
            matches!(
                r,
                Err(Failure {
                    reason: FailureReason::InvalidSettings(_),
                    ..
                })
            ),
            "{m:?} {sp:?}: {r:?}"
        );
        assert_eq!(sys.calls, 0);
    }
    // h_min > h_max.
    let set = Dopri5Settings {
        h_min: 1.0,
        h_max: 0.5,
        ..Dopri5Settings::new(1e-6, 1e-6)
    };
    let r = integrate(
        &mut Oscillator::new(1.0),
        &Method::Dopri5(set),
        &ok,
        &mut [1.0, 0.0],
        &mut Quiet,
    );
    assert!(matches!(
        r,
        Err(Failure {
            reason: FailureReason::InvalidSettings(_),
            ..
        })
    ));
}

#[test]
fn semi_implicit_euler_refuses_a_system_without_kinematic_mask() {
    let r = integrate(
        &mut BlowUp,
        &Method::SymplecticEuler { h: 0.1 },
        &span(0.0, 1.0),
        &mut [1.0],
        &mut Quiet,
    );
    match r {
        Err(Failure {
            reason: FailureReason::InvalidSettings(m),
            ..
        }) => {
            assert!(m.contains("kinematic mask"), "{m}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn non_finite_initial_state_is_a_failure_at_t0() {
    let mut y = [0.0, f64::INFINITY];
    let r = integrate(
        &mut NanAfterHalf,
        &Method::Rk4 { h: 0.1 },
        &span(0.0, 1.0),
        &mut y,
        &mut Quiet,
    );
    let f = expect_non_finite(r, "initial");
    assert_eq!(f.t, 0.0);
}

/// Stops at the first accepted step with t > 0.5, or at the first output with t > 0.5.
struct StopAfterHalf {
    on_output: bool,
    seen: u64,
    last: (f64, Vec<f64>),
}

impl Observer for StopAfterHalf {
    fn accepted_step(&mut self, t: f64, y: &[f64]) -> Flow {
        self.seen += 1;
        if !self.on_output && t > 0.5 {
            self.last = (t, y.to_vec());
            return Flow::Stop;
        }
        Flow::Continue
    }
    fn output(&mut self, t: f64, y: &[f64]) -> Flow {
        if self.on_output && t > 0.5 {
            self.last = (t, y.to_vec());
            return Flow::Stop;
        }
        Flow::Continue
    }
}

#[test]
fn observer_stop_ends_the_run_early_with_ok() {
    let sp = Span {
        outputs: (0..=20).map(|i| 0.05 * i as f64).collect(),
        ..span(0.0, 1.0)
    };
    for m in [
        Method::Dopri5(Dopri5Settings::new(1e-6, 1e-6)),
        Method::Rk4 { h: 0.03 },
        Method::SymplecticEuler { h: 0.03 },
    ] {
        for on_output in [false, true] {
            let mut sys = Oscillator::new(1.0);
            let mut y = [1.0, 0.0];
            let mut obs = StopAfterHalf {
                on_output,
                seen: 0,
                last: (0.0, vec![]),
            };
            let s = integrate(&mut sys, &m, &sp, &mut y, &mut obs).unwrap();
            assert_eq!(s.accepted, obs.seen, "{m:?}");
            assert!(
                obs.last.0 > 0.5 && obs.last.0 < 0.8,
                "{m:?}: stopped at {}",
                obs.last.0
            );
            if on_output {
                assert!((obs.last.0 - 0.55).abs() < 1e-12, "{m:?}: {}", obs.last.0);
            }
            // y is the state the stopping call saw.
            assert_eq!(y.to_vec(), obs.last.1, "{m:?}");
        }
    }
    // A stop at the t0 output takes no step at all.
    let sp = Span {
        outputs: vec![0.0],
        ..span(0.0, 1.0)
    };
    struct StopNow;
    impl Observer for StopNow {
        fn output(&mut self, _t: f64, _y: &[f64]) -> Flow {
            Flow::Stop
        }
    }
    let mut y = [1.0, 0.0];
    let s = integrate(
        &mut Oscillator::new(1.0),
        &Method::Rk4 { h: 0.1 },
        &sp,
        &mut y,
        &mut StopNow,
    )
    .unwrap();
    assert_eq!(s.accepted, 0);
    assert_eq!(y, [1.0, 0.0]);
}

/// `n` decoupled decays y_i' = -y_i, with or without a declared (diagonal) band; counts its
/// RHS calls.
struct ManyStates {
    n: usize,
    band: Option<(usize, usize)>,
    calls: u64,
}

impl OdeSystem for ManyStates {
    fn dim(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        self.calls += 1;
        for (d, y) in dydt.iter_mut().zip(y) {
            *d = -y;
        }
        Ok(())
    }
    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        self.band
    }
}

#[test]
fn implicit_scheme_refuses_a_dense_jacobian_above_its_memory_limit_before_allocating_it() {
    use undertow_ode::implicit::{newton_matrix_bytes, MAX_NEWTON_MATRIX_BYTES};
    // The limit is 1 GiB: the matrix and its factors of 8192 dense states, not one more.
    assert_eq!(MAX_NEWTON_MATRIX_BYTES, 1 << 30);
    assert_eq!(newton_matrix_bytes(8192, None), Some(1 << 30));
    assert!(newton_matrix_bytes(8193, None).unwrap() > MAX_NEWTON_MATRIX_BYTES);
    // A tether of 10 000 elements, band (11, 5): 17 values per state, 27 for the factors as
    // the solves read them, and the factorization's window of 8 x 17 columns of 28: 21.1 MB.
    assert_eq!(
        newton_matrix_bytes(60_000, Some((11, 5))),
        Some((44 * 60_000 + 8 * 17 * 28) * 8)
    );
    assert_eq!(newton_matrix_bytes(usize::MAX / 2, None), None);

    let m = Method::Implicit(ImplicitSettings::new(1e-3, 1e-6));
    let mut sys = ManyStates {
        n: 60_000,
        band: None,
        calls: 0,
    };
    let mut y = vec![1.0; sys.n];
    let f = integrate(&mut sys, &m, &span(0.0, 1.0), &mut y, &mut Quiet).unwrap_err();
    let FailureReason::InvalidSettings(msg) = &f.reason else {
        panic!("{:?}", f.reason)
    };
    // 2 x 60 000^2 values of 8 bytes.
    assert_eq!(
        msg,
        "the implicit scheme's dense Jacobian of 60000 states would need 57.60 GB (the matrix \
         and its LU factors), above the limit of 1.07 GB: declare the Jacobian's band \
         (OdeSystem::jacobian_bandwidth), or use an explicit scheme"
    );
    assert_eq!((f.t, f.stats.rhs_evals, sys.calls), (0.0, 0, 0));
    // The fixed-step ESDIRK refuses it the same way.
    let f =
        undertow_ode::esdirk_fixed(&mut sys, 0.1, &span(0.0, 1.0), &mut y, &mut Quiet).unwrap_err();
    assert!(matches!(f.reason, FailureReason::InvalidSettings(_)));
    // A band as wide as the matrix is refused too; a true band of the same size runs.
    sys.band = Some((59_999, 59_999));
    let f = integrate(&mut sys, &m, &span(0.0, 1.0), &mut y, &mut Quiet).unwrap_err();
    assert!(matches!(f.reason, FailureReason::InvalidSettings(_)));
    sys.band = Some((0, 0));
    let s = integrate(&mut sys, &m, &span(0.0, 1.0), &mut y, &mut Quiet).unwrap();
    assert!((y[0] - (-1f64).exp()).abs() < 1e-2, "y = {}", y[0]);
    assert!(s.accepted > 0);
}
