//! Linearization of the coupled scene about the simulator's current time, state and inputs:
//!
//! ```text
//! ẋ = f(t, x, u) ≈ f₀ + A δx + B δu,    y = h(t, x, u) ≈ y₀ + C δx + D δu
//! ```
//!
//! with `x` the scene's state vector ([`undertow_graph::Graph::describe`] names it), `u` every
//! input's values in the input table's order and `y` every output column (docs/outputs.md),
//! by central differences, one column per state or input value: `∂f/∂x_j ≈ (f(x + h_j e_j) −
//! f(x − h_j e_j)) / (2 h_j)` with the step chosen per entry, `h_j = ε^(1/3) max(|x_j|, 1)`
//! (ε the machine epsilon), which balances the O(h²) truncation against the O(ε/h) rounding
//! for a quantity of unit scale, and rounded so that `x_j ± h_j` is exact. Each column costs two
//! evaluations of the scene (the outputs are read from the same evaluations).
//!
//! Inputs are differentiated about their held values; an input never set is differentiated
//! about zero (its value before the first `set_input`), so after [`Simulator::linearize`] every
//! input is held at its value (zero for those never set) and the scene's own command schedule
//! no longer drives a body. Set the operating inputs first to linearize about them.
//!
//! [`Linearization::modes`] lists the eigenvalues of `A` (real Schur form) as modes with their
//! natural frequency, damping ratio and the states that dominate their eigenvector (inverse
//! iteration).

use nalgebra::{Complex, DMatrix, DVector};
use undertow_ode::OdeSystem;

use crate::{SimError, Simulator};

/// The linear model of a scene at one operating point ([`Simulator::linearize`]).
#[derive(Debug, Clone)]
pub struct Linearization {
    /// Time of the operating point \[s\].
    pub t: f64,
    /// The state at the operating point (units as its names say).
    pub x0: Vec<f64>,
    /// The inputs at the operating point.
    pub u0: Vec<f64>,
    /// The outputs at the operating point.
    pub y0: Vec<f64>,
    /// ∂f/∂x, n × n \[1/s\] (per the states' units).
    pub a: DMatrix<f64>,
    /// ∂f/∂u, n × m.
    pub b: DMatrix<f64>,
    /// ∂h/∂x, p × n.
    pub c: DMatrix<f64>,
    /// ∂h/∂u, p × m.
    pub d: DMatrix<f64>,
    /// Names of the states ([`undertow_graph::Graph::describe`]).
    pub states: Vec<String>,
    /// Names of the input values: `<input>[k]`, e.g. `rov.force[0]`.
    pub inputs: Vec<String>,
    /// Names of the outputs: the output columns (without `t`).
    pub outputs: Vec<String>,
    /// The finite-difference step of each state \[its units\].
    pub state_steps: Vec<f64>,
}

/// One eigenvalue of `A` (or a complex-conjugate pair, listed once with `imag > 0`).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Real part \[1/s\].
    pub real: f64,
    /// Imaginary part \[rad/s\] (≥ 0).
    pub imag: f64,
    /// Natural frequency |λ| \[rad/s\].
    pub omega_n: f64,
    /// Damping ratio −Re λ / |λ| (1 for a real stable eigenvalue, NaN for λ = 0).
    pub damping: f64,
    /// The states with the largest entries of the eigenvector (name, relative magnitude in
    /// (0, 1]), largest first.
    pub dominant: Vec<(String, f64)>,
}

/// Why a linearization failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearizeError {
    /// The scene could not be evaluated at a perturbed point.
    #[error("linearizing at t = {t} s: evaluating with `{entry}` perturbed: {message}")]
    Eval {
        /// Time \[s\].
        t: f64,
        /// The state entry or input value perturbed ("none" at the operating point).
        entry: String,
        /// The right-hand side's error.
        message: String,
    },
    /// An input refused a perturbed value.
    #[error("linearizing: {0}")]
    Input(SimError),
    /// The eigenvalue iteration did not converge.
    #[error("the eigenvalues of A ({0} x {0}) did not converge")]
    Eigen(usize),
}

/// The central-difference step for an entry of value `v`, rounded so that `v ± h` is exact.
fn step_for(v: f64) -> f64 {
    let h = f64::EPSILON.cbrt() * v.abs().max(1.0);
    (v + h) - v
}

impl Simulator {
    /// The linear model `A, B, C, D` of the scene at [`Simulator::t`], its state and its
    /// inputs (see the module docs of `linearize.rs` for the method and the inputs' rule).
    /// The integrator's state is unchanged; its next step starts afresh from the first stage
    /// (a breakpoint).
    pub fn linearize(&mut self) -> Result<Linearization, LinearizeError> {
        let t = self.integrator.t();
        let x0 = self.integrator.y().to_vec();
        let n = x0.len();
        let u0 = self.input_values.clone();
        let m = u0.len();
        let sys = self.sys.get_mut();
        let graph = &mut sys.graph;
        // Every input held at its value (zero if never set): the operating point of B and D.
        for slot in &self.inputs {
            let v = &u0[slot.offset..slot.offset + slot.entry.size];
            graph
                .set_component_input(slot.component, slot.index, v)
                .map_err(|error| {
                    LinearizeError::Input(SimError::Input {
                        name: slot.entry.name.clone(),
                        error: Box::new(error),
                    })
                })?;
        }
        self.input_set.fill(true);
        let cols = graph.columns().len();
        let p = cols - 1;
        let states: Vec<String> = (0..n).map(|i| graph.describe(i)).collect();
        let outputs = graph.columns()[1..].to_vec();
        let mut inputs = Vec::with_capacity(m);
        for slot in &self.inputs {
            for k in 0..slot.entry.size {
                inputs.push(format!("{}[{k}]", slot.entry.name));
            }
        }
        let mut dydt = vec![0.0; n];
        let mut row = vec![0.0; cols];
        let mut eval = |graph: &mut undertow_graph::Graph,
                        x: &[f64],
                        entry: &dyn Fn() -> String,
                        f: &mut DVector<f64>,
                        h: &mut DVector<f64>|
         -> Result<(), LinearizeError> {
            graph
                .rhs(t, x, &mut dydt)
                .map_err(|e| LinearizeError::Eval {
                    t,
                    entry: entry(),
                    message: e.message,
                })?;
            graph.fill_row(t, x, &mut row);
            f.copy_from_slice(&dydt);
            h.copy_from_slice(&row[1..]);
            Ok(())
        };
        let (mut fp, mut fm) = (DVector::zeros(n), DVector::zeros(n));
        let (mut hp, mut hm) = (DVector::zeros(p), DVector::zeros(p));
        let mut y0 = DVector::zeros(p);
        let none = || "none".to_string();
        eval(graph, &x0, &none, &mut fp, &mut y0)?;
        let mut a = DMatrix::zeros(n, n);
        let mut c = DMatrix::zeros(p, n);
        let mut state_steps = Vec::with_capacity(n);
        let mut x = x0.clone();
        for j in 0..n {
            let h = step_for(x0[j]);
            state_steps.push(h);
            let name = || states[j].clone();
            x[j] = x0[j] + h;
            eval(graph, &x, &name, &mut fp, &mut hp)?;
            x[j] = x0[j] - h;
            eval(graph, &x, &name, &mut fm, &mut hm)?;
            x[j] = x0[j];
            a.set_column(j, &((&fp - &fm) / (2.0 * h)));
            c.set_column(j, &((&hp - &hm) / (2.0 * h)));
        }
        let mut b = DMatrix::zeros(n, m);
        let mut d = DMatrix::zeros(p, m);
        for slot in &self.inputs {
            let range = slot.offset..slot.offset + slot.entry.size;
            let mut u = u0[range.clone()].to_vec();
            for k in 0..slot.entry.size {
                let j = slot.offset + k;
                let h = step_for(u[k]);
                let name = || inputs[j].clone();
                let mut side = |v: f64, f: &mut DVector<f64>, hh: &mut DVector<f64>| {
                    u[k] = v;
                    graph
                        .set_component_input(slot.component, slot.index, &u)
                        .map_err(|error| {
                            LinearizeError::Input(SimError::Input {
                                name: slot.entry.name.clone(),
                                error: Box::new(error),
                            })
                        })?;
                    eval(graph, &x0, &name, f, hh)
                };
                side(u0[j] + h, &mut fp, &mut hp)?;
                side(u0[j] - h, &mut fm, &mut hm)?;
                side(u0[j], &mut DVector::zeros(n), &mut DVector::zeros(p))?;
                b.set_column(j, &((&fp - &fm) / (2.0 * h)));
                d.set_column(j, &((&hp - &hm) / (2.0 * h)));
            }
        }
        // The last evaluation was at the operating point; the integrator's stored stage may
        // predate an input that was never set, so it restarts from a fresh first stage.
        sys.last_t = f64::NAN;
        self.sensors_at = None;
        self.integrator.discontinuity();
        Ok(Linearization {
            t,
            x0,
            u0,
            y0: y0.as_slice().to_vec(),
            a,
            b,
            c,
            d,
            states,
            inputs,
            outputs,
            state_steps,
        })
    }
}

impl Linearization {
    /// The eigenvalues of `A` (real Schur form), in no particular order.
    pub fn eigenvalues(&self) -> Result<Vec<Complex<f64>>, LinearizeError> {
        let n = self.a.nrows();
        let schur = nalgebra::Schur::try_new(self.a.clone(), 1e-14, 100 * n.max(10))
            .ok_or(LinearizeError::Eigen(n))?;
        Ok(schur.complex_eigenvalues().iter().copied().collect())
    }

    /// Every eigenvalue as a [`Mode`] (conjugate pairs once), slowest (smallest |λ|) first,
    /// each with the `top` states that dominate its eigenvector.
    pub fn modes(&self, top: usize) -> Result<Vec<Mode>, LinearizeError> {
        let mut modes: Vec<Mode> = self
            .eigenvalues()?
            .into_iter()
            .filter(|l| l.im >= 0.0)
            .map(|l| {
                let omega_n = l.norm();
                Mode {
                    real: l.re,
                    imag: l.im,
                    omega_n,
                    damping: if omega_n > 0.0 {
                        -l.re / omega_n
                    } else {
                        f64::NAN
                    },
                    dominant: Vec::new(),
                }
            })
            .collect();
        modes.sort_by(|p, q| p.omega_n.total_cmp(&q.omega_n));
        if top > 0 {
            for mode in &mut modes {
                mode.dominant = self.dominant_states(Complex::new(mode.real, mode.imag), top);
            }
        }
        Ok(modes)
    }

    /// The `top` largest entries of the eigenvector of `lambda`: two steps of inverse
    /// iteration with a shift just off the eigenvalue.
    fn dominant_states(&self, lambda: Complex<f64>, top: usize) -> Vec<(String, f64)> {
        let n = self.a.nrows();
        let shift = lambda + Complex::new(1e-9 * lambda.norm().max(1e-6), 0.0);
        let m = DMatrix::from_fn(n, n, |i, j| {
            let v = Complex::new(self.a[(i, j)], 0.0);
            if i == j {
                v - shift
            } else {
                v
            }
        });
        let lu = m.lu();
        let mut v = DVector::from_element(n, Complex::new(1.0, 0.0));
        for _ in 0..3 {
            match lu.solve(&v) {
                Some(w) => {
                    let norm = w.iter().map(|z| z.norm()).fold(0.0, f64::max);
                    if !(norm > 0.0 && norm.is_finite()) {
                        return Vec::new();
                    }
                    v = w / Complex::new(norm, 0.0);
                }
                None => break,
            }
        }
        let mut mags: Vec<(usize, f64)> = v.iter().map(|z| z.norm()).enumerate().collect();
        mags.sort_by(|p, q| q.1.total_cmp(&p.1));
        let largest = mags.first().map_or(1.0, |m| m.1);
        mags.into_iter()
            .take(top)
            .map(|(i, mag)| (self.states[i].clone(), mag / largest))
            .collect()
    }
}
