//! The stepping integrator: a run advanced in intervals is the run advanced at once, a
//! discontinuity declared between intervals costs one RHS evaluation and keeps the step size,
//! and a clone replays bit for bit.
#![allow(clippy::needless_range_loop)] // two entries compared side by side

mod common;

use common::{Oscillator, Quiet};
use undertow_core::RhsError;
use undertow_ode::{
    integrate, Dopri5Settings, Flow, ImplicitSettings, Integrator, Landing, Method, OdeSystem,
};

fn methods() -> Vec<Method> {
    vec![
        Method::Dopri5(Dopri5Settings::new(1e-6, 1e-9)),
        Method::Implicit(ImplicitSettings::new(1e-6, 1e-9)),
    ]
}

#[test]
fn intervals_with_interpolated_landings_cost_what_one_run_costs_and_agree_to_round_off() {
    for m in methods() {
        let mut sys = Oscillator::new(2.0);
        let mut once = Integrator::new(&sys, &m, 0.0, &[1.0, 0.0]).unwrap();
        once.advance_to(&mut sys, 10.0, Landing::Interpolate, &mut Quiet)
            .unwrap();
        let mut steps = Integrator::new(&sys, &m, 0.0, &[1.0, 0.0]).unwrap();
        for k in 1..=100 {
            let t = k as f64 * 0.1;
            steps
                .advance_to(&mut sys, t, Landing::Interpolate, &mut Quiet)
                .unwrap();
            assert_eq!(steps.t(), t);
        }
        // The same steps: the same counters, and the state at 10 s by the same interpolant.
        assert_eq!(steps.stats(), once.stats(), "{m:?}");
        assert_eq!(steps.y(), once.y(), "{m:?}");
        let exact = sys.exact(10.0);
        for i in 0..2 {
            assert!((steps.y()[i] - exact[i]).abs() < 1e-4, "{m:?}");
        }
    }
}

#[test]
fn exact_landings_end_on_the_target_bitwise_and_agree_with_one_run_within_tolerance() {
    for m in methods() {
        let mut sys = Oscillator::new(2.0);
        let mut y = [1.0, 0.0];
        let one = integrate(&mut sys, &m, &common::span(0.0, 10.0), &mut y, &mut Quiet).unwrap();
        let mut it = Integrator::new(&sys, &m, 0.0, &[1.0, 0.0]).unwrap();
        for k in 1..=100 {
            let t = k as f64 * 0.1;
            it.advance_to(&mut sys, t, Landing::Exact, &mut Quiet)
                .unwrap();
            assert_eq!(it.t().to_bits(), t.to_bits());
        }
        for i in 0..2 {
            assert!(
                (it.y()[i] - y[i]).abs() < 2e-5,
                "{m:?}: {} vs {}",
                it.y()[i],
                y[i]
            );
        }
        // At most one more step per interval than the run at once.
        let (a, b) = (it.stats().accepted, one.accepted);
        assert!(a <= b + 100, "{m:?}: {a} steps vs {b}");
    }
}

/// y' = u with u set between intervals (a zero-order hold): the solution is piecewise linear.
struct Held {
    u: f64,
    calls: u64,
}

impl OdeSystem for Held {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, _y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        self.calls += 1;
        dydt[0] = self.u;
        Ok(())
    }
}

#[test]
fn a_discontinuity_costs_one_evaluation_and_keeps_the_step_size() {
    let m = Method::Dopri5(Dopri5Settings::new(1e-8, 1e-10));
    let mut sys = Held { u: 1.0, calls: 0 };
    let mut it = Integrator::new(&sys, &m, 0.0, &[0.0]).unwrap();
    it.advance_to(&mut sys, 1.0, Landing::Exact, &mut Quiet)
        .unwrap();
    let (h, calls) = (it.step_size(), sys.calls);
    sys.u = -3.0;
    it.discontinuity();
    it.discontinuity();
    it.advance_to(&mut sys, 1.0, Landing::Exact, &mut Quiet)
        .unwrap();
    assert_eq!(sys.calls, calls, "no work before the next step");
    assert_eq!(it.step_size(), h);
    it.advance_to(&mut sys, 2.0, Landing::Exact, &mut Quiet)
        .unwrap();
    // y = 1 - 3 (t - 1): exact for a linear solution, and the FSAL stage of the first interval
    // (u = 1) was not reused.
    assert!((it.y()[0] + 2.0).abs() < 1e-13, "{}", it.y()[0]);
}

#[test]
fn a_discontinuity_after_an_interpolated_landing_restarts_from_the_interpolated_state() {
    let m = Method::Dopri5(Dopri5Settings::new(1e-8, 1e-10));
    let mut sys = Held { u: 1.0, calls: 0 };
    let mut it = Integrator::new(&sys, &m, 0.0, &[0.0]).unwrap();
    it.advance_to(&mut sys, 0.37, Landing::Interpolate, &mut Quiet)
        .unwrap();
    assert_eq!(it.t(), 0.37);
    sys.u = -1.0;
    it.discontinuity();
    it.advance_to(&mut sys, 1.0, Landing::Interpolate, &mut Quiet)
        .unwrap();
    assert!((it.y()[0] - (0.37 - 0.63)).abs() < 1e-13, "{}", it.y()[0]);
}

#[test]
fn a_clone_replays_bit_for_bit() {
    for m in methods() {
        let mut sys = Oscillator::new(3.0);
        let mut it = Integrator::new(&sys, &m, 0.0, &[1.0, 0.0]).unwrap();
        it.advance_to(&mut sys, 1.234, Landing::Interpolate, &mut Quiet)
            .unwrap();
        let saved = it.clone();
        it.advance_to(&mut sys, 5.0, Landing::Interpolate, &mut Quiet)
            .unwrap();
        let mut again = saved;
        again
            .advance_to(&mut sys, 5.0, Landing::Interpolate, &mut Quiet)
            .unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(again.y()), bits(it.y()), "{m:?}");
        assert_eq!(again.stats(), it.stats(), "{m:?}");
    }
}

#[test]
fn a_target_before_the_current_time_is_refused() {
    let m = Method::Rk4 { h: 0.01 };
    let mut sys = Oscillator::new(1.0);
    let mut it = Integrator::new(&sys, &m, 0.0, &[1.0, 0.0]).unwrap();
    it.advance_to(&mut sys, 1.0, Landing::Exact, &mut Quiet)
        .unwrap();
    assert!(it
        .advance_to(&mut sys, 0.5, Landing::Exact, &mut Quiet)
        .is_err());
    assert_eq!(
        it.advance_to(&mut sys, 1.0, Landing::Exact, &mut Quiet),
        Ok(Flow::Continue)
    );
}

/// A first-order lag y' = (u - y) / tau driven by a square wave u = ±1 (a zero-order hold
/// switching every 0.1 s, five time constants).
struct Lag {
    u: f64,
    tau: f64,
}

impl OdeSystem for Lag {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        dydt[0] = (self.u - y[0]) / self.tau;
        Ok(())
    }
}

/// Between jumps the lag settles and the step grows; kept across the next jump, that step
/// would be rejected there again and again. The first step after a jump is sized from the first
/// trial after the last one (scaled by the ratio of the jumps): after the first two jumps, the
/// trials at a jump are accepted (with the step kept, 48 of the 50 jumps were rejected at their
/// first trial), and the solution stays within the tolerance of the closed form.
#[test]
fn equal_jumps_are_not_rejected_once_the_first_one_has_sized_the_step() {
    let m = Method::Dopri5(Dopri5Settings::new(1e-6, 1e-9));
    let tau = 0.02;
    let mut sys = Lag { u: 1.0, tau };
    let mut it = Integrator::new(&sys, &m, 0.0, &[0.0]).unwrap();
    let mut rejected_late = 0;
    let mut y_exact = 0.0f64;
    let mut worst = 0.0f64;
    for k in 1..=50u32 {
        let before = it.stats().rejected;
        it.advance_to(&mut sys, f64::from(k) * 0.1, Landing::Exact, &mut Quiet)
            .unwrap();
        if k > 2 {
            rejected_late += it.stats().rejected - before;
        }
        y_exact = sys.u + (y_exact - sys.u) * (-0.1 / tau).exp();
        worst = worst.max((it.y()[0] - y_exact).abs());
        sys.u = -sys.u;
        it.discontinuity();
    }
    let s = it.stats();
    println!(
        "50 jumps: {} steps, {} rejected ({rejected_late} after the second interval), {} \
         evaluations; largest error {worst:.2e}",
        s.accepted, s.rejected, s.rhs_evals
    );
    assert_eq!(rejected_late, 0);
    assert!(worst < 1e-5, "{worst}");
}
