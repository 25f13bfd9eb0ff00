//! Test problems with known solutions, and observers.
#![allow(dead_code)]

use undertow_core::RhsError;
use undertow_ode::{Flow, Observer, OdeSystem, Span};

/// x' = v, v' = -w^2 x; x(0) = 1, v(0) = 0: x = cos(w t), v = -w sin(w t). x is kinematic.
pub struct Oscillator {
    pub w: f64,
    pub calls: u64,
}

impl Oscillator {
    pub fn new(w: f64) -> Self {
        Self { w, calls: 0 }
    }
    pub fn exact(&self, t: f64) -> [f64; 2] {
        [(self.w * t).cos(), -self.w * (self.w * t).sin()]
    }
}

const OSC_MASK: [bool; 2] = [true, false];

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        self.calls += 1;
        dydt[0] = y[1];
        dydt[1] = -self.w * self.w * y[0];
        Ok(())
    }
    fn kinematic_mask(&self) -> Option<&[bool]> {
        Some(&OSC_MASK)
    }
    fn describe(&self, index: usize) -> String {
        ["oscillator x", "oscillator v"][index].to_string()
    }
}

/// y' = y cos t, y(0) = 1: y = exp(sin t). Non-autonomous, so stage times matter.
pub struct ExpSin;

impl ExpSin {
    pub fn exact(t: f64) -> f64 {
        t.sin().exp()
    }
}

impl OdeSystem for ExpSin {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        dydt[0] = y[0] * t.cos();
        Ok(())
    }
}

/// Piecewise-constant forcing switching at 0.3 and 0.7: entry 0 switches with `t < tb`
/// (right-continuous), entry 1 with `t <= tb` (left-continuous). Both solutions are the same
/// piecewise-linear function.
pub struct Piecewise {
    pub calls: u64,
}

pub const SLOPES: [f64; 3] = [1.0, -2.0, 0.5];

impl Piecewise {
    pub fn exact(t: f64) -> f64 {
        if t <= 0.3 {
            t
        } else if t <= 0.7 {
            0.3 - 2.0 * (t - 0.3)
        } else {
            0.3 - 0.8 + 0.5 * (t - 0.7)
        }
    }
}

impl OdeSystem for Piecewise {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, _y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        self.calls += 1;
        dydt[0] = if t < 0.3 {
            SLOPES[0]
        } else if t < 0.7 {
            SLOPES[1]
        } else {
            SLOPES[2]
        };
        dydt[1] = if t <= 0.3 {
            SLOPES[0]
        } else if t <= 0.7 {
            SLOPES[1]
        } else {
            SLOPES[2]
        };
        Ok(())
    }
}

pub fn span(t0: f64, t_end: f64) -> Span {
    Span {
        t0,
        t_end,
        breakpoints: vec![],
        outputs: vec![],
    }
}

/// Records every accepted step and output.
#[derive(Default)]
pub struct Recorder {
    pub steps: Vec<(f64, Vec<f64>)>,
    pub outputs: Vec<(f64, Vec<f64>)>,
}

impl Observer for Recorder {
    fn accepted_step(&mut self, t: f64, y: &[f64]) -> Flow {
        self.steps.push((t, y.to_vec()));
        Flow::Continue
    }
    fn output(&mut self, t: f64, y: &[f64]) -> Flow {
        self.outputs.push((t, y.to_vec()));
        Flow::Continue
    }
}

/// Ignores everything.
pub struct Quiet;

impl Observer for Quiet {
    fn output(&mut self, _t: f64, _y: &[f64]) -> Flow {
        Flow::Continue
    }
}
