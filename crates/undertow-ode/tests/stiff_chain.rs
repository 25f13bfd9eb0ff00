//! The implicit scheme on a stiff, undamped chain of point masses on springs, the shape of a
//! lumped-mass tether: interleaved (x, v) per mass, a banded Jacobian with large imaginary
//! eigenvalues (k/m = 1e6), some links tension-only. Regression tests for a tether that ran
//! 100 times slower implicitly than explicitly because its declared band missed entries.

mod common;

use common::{span, Quiet};
use undertow_core::RhsError;
use undertow_ode::{
    integrate, Dopri5Settings, ImplicitScheme, ImplicitSettings, Method, OdeSystem, Stats,
};

const N: usize = 10;
const K_OVER_M: f64 = 1e6;
const G: f64 = 9.81;
const REST: f64 = 1.0;
/// The anchor's travel [m] and angular frequency [rad/s]: a slow haul, far below the chain's
/// lowest natural frequency (about 160 rad/s).
const HAUL: f64 = 0.5;
const OMEGA: f64 = 2.0;

/// Ten unit masses hanging in a line (x down, m) from an anchor at x_a(t) = A (1 − cos Ωt)²
/// (smooth start: the stiff modes are not kicked), link i joining mass i − 1 (the anchor for
/// i = 0) and mass i. Odd links are tension-only, `k max(0, stretch)`.
struct Chain {
    /// The band the system declares (the true one is (3, 1)).
    declared: Option<(usize, usize)>,
    mask: [bool; 2 * N],
    calls: u64,
}

impl Chain {
    fn new(declared: Option<(usize, usize)>) -> Self {
        Self {
            declared,
            mask: std::array::from_fn(|i| i % 2 == 0),
            calls: 0,
        }
    }

    fn anchor(t: f64) -> f64 {
        let c = 1.0 - (OMEGA * t).cos();
        HAUL * c * c
    }

    /// Static equilibrium with the anchor at 0: link i carries the weight of N − i masses.
    fn rest_state() -> Vec<f64> {
        let mut y = vec![0.0; 2 * N];
        let mut x = 0.0;
        for i in 0..N {
            x += REST + (N - i) as f64 * G / K_OVER_M;
            y[2 * i] = x;
        }
        y
    }

    fn tension(i: usize, stretch: f64) -> f64 {
        let t = K_OVER_M * stretch;
        if i % 2 == 1 {
            t.max(0.0)
        } else {
            t
        }
    }
}

impl OdeSystem for Chain {
    fn dim(&self) -> usize {
        2 * N
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) -> Result<(), RhsError> {
        self.calls += 1;
        let mut above = Self::anchor(t);
        let mut pull_up = 0.0;
        for i in 0..N {
            let x = y[2 * i];
            let t_above = Self::tension(i, x - above - REST);
            if i > 0 {
                // Mass i − 1 is pulled down by the link below it.
                d[2 * i - 1] = G - pull_up + t_above;
            }
            d[2 * i] = y[2 * i + 1];
            pull_up = t_above;
            above = x;
        }
        d[2 * N - 1] = G - pull_up;
        Ok(())
    }
    fn kinematic_mask(&self) -> Option<&[bool]> {
        Some(&self.mask)
    }
    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        self.declared
    }
}

fn run(declared: Option<(usize, usize)>, method: &Method, t_end: f64) -> (Stats, Vec<f64>) {
    let mut sys = Chain::new(declared);
    let mut y = Chain::rest_state();
    let s = integrate(&mut sys, method, &span(0.0, t_end), &mut y, &mut Quiet).unwrap();
    assert_eq!(s.rhs_evals, sys.calls);
    (s, y)
}

/// Hairer's weighted RMS norm of `a − b` with the tolerances of the run.
fn weighted(a: &[f64], b: &[f64], rtol: f64, atol: f64) -> f64 {
    let s: f64 = a
        .iter()
        .zip(b)
        .map(|(x, r)| ((x - r) / (atol + rtol * r.abs())).powi(2))
        .sum();
    (s / a.len() as f64).sqrt()
}

#[test]
fn implicit_needs_far_fewer_steps_than_dopri5_on_a_stiff_undamped_chain() {
    // At 2.4 s the chain moves at 1.8 m/s: velocity errors are measured against a velocity.
    let t_end = 2.4;
    let (rtol, atol) = (1e-4, 1e-7);
    let (_, reference) = run(
        None,
        &Method::Dopri5(Dopri5Settings::new(1e-11, 1e-14)),
        t_end,
    );
    let (se, ye) = run(
        None,
        &Method::Dopri5(Dopri5Settings::new(rtol, atol)),
        t_end,
    );
    let err_e = weighted(&ye, &reference, rtol, atol);
    println!("dopri5: {se:?}, error {err_e:.2} tol");

    for scheme in [ImplicitScheme::Esdirk32, ImplicitScheme::Esdirk43] {
        let m = Method::Implicit(ImplicitSettings {
            scheme,
            ..ImplicitSettings::new(rtol, atol)
        });
        let (si, yi) = run(Some((3, 1)), &m, t_end);
        let err_i = weighted(&yi, &reference, rtol, atol);
        println!("{scheme:?}: {si:?}, error {err_i:.2} tol");

        // DOPRI5 is held at |h λ| <= 3.3 by the springs; the implicit steps follow the haul.
        assert!(
            si.accepted * 5 < se.accepted,
            "{scheme:?}: {} vs {} steps",
            si.accepted,
            se.accepted
        );
        assert!(si.rhs_evals * 5 < se.rhs_evals, "{si:?} vs {se:?}");
        // As accurate as the tolerance asks (a global error of a few tolerances), and more
        // accurate than DOPRI5, which at its stability limit leaves the stiff modes ringing
        // at about the tolerance in position, ω times that in velocity.
        assert!(err_i < 5.0, "{scheme:?}: error {err_i} tol");
        assert!(
            err_i < err_e,
            "{scheme:?}: error {err_i} vs dopri5 {err_e} tol"
        );
    }
}

#[test]
fn a_declared_band_missing_entries_is_widened_and_costs_nothing_in_steps() {
    // The chain's rows reach 3 columns down and 1 up. Declared (1, 3) (lower and upper
    // swapped, the tether's mistake) the grouped Jacobian would miss the springs' entries and
    // Newton would crawl; the first Jacobian finds them and widens the band to (3, 3).
    let t_end = 1.0;
    let m = Method::Implicit(ImplicitSettings::new(1e-5, 1e-8));
    let (right, y_right) = run(Some((3, 1)), &m, t_end);
    let (swapped, y_swapped) = run(Some((1, 3)), &m, t_end);
    let (dense, y_dense) = run(None, &m, t_end);
    println!("(3, 1): {right:?}\n(1, 3): {swapped:?}\ndense:  {dense:?}");
    assert_eq!(
        (swapped.accepted, swapped.rejected, swapped.factorizations),
        (right.accepted, right.rejected, right.factorizations)
    );
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    assert!(max_diff(&y_right, &y_swapped) < 1e-9);
    assert!(max_diff(&y_right, &y_dense) < 1e-6);
    // The cost of the mistake: one more check of the band, at the widened (3, 3) with columns
    // 3 w = 21 > 20 apart, i.e. one evaluation per column.
    assert_eq!(swapped.jacobian_evals, right.jacobian_evals + 1);
    assert_eq!(swapped.rhs_evals, right.rhs_evals + 20);
}
