//! The grid file (`--grid grid.ron`): which model variants, solvers and tolerances to run, which
//! run is the reference, and the settings of the stability map.
//!
//! The format is documented in `docs/performance.md`; `assets/bench/paper_5_1.ron` is the grid of
//! the paper scene. Models are written exactly as in a scene file (`Aceam(...)`,
//! `LumpedMass(...)`), so a variant can be copied into a scene and run alone.

use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use serde::{Deserialize, Serialize};
use undertow_ode::{Dopri5Settings, ImplicitSettings, Method, NewtonIteration};
use undertow_scene::TetherModelSpec;

/// The whole grid file: the root `BenchGrid(...)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "BenchGrid", deny_unknown_fields)]
pub struct BenchGrid {
    /// The converged run every case is compared with.
    pub reference: Reference,
    /// Name of the model the verdict is about (one of `models[..].name`): the cost of every
    /// other model is divided by this one's at equal accuracy.
    pub default_model: String,
    /// The model variants; each is applied to every tether of the scene.
    pub models: Vec<ModelVariant>,
    /// Solvers run for every model that does not list its own.
    pub solvers: Vec<SolverSweep>,
    /// Element counts N to run besides the scene's own; empty (the default): the scene's only.
    #[serde(default)]
    pub elements: Vec<usize>,
    /// Timed repetitions of each case (the median is reported), >= 1. Default 3.
    #[serde(default = "default_repeats")]
    pub repeats: usize,
    /// Accuracy levels (headline error, dimensionless) at which the verdict compares costs.
    /// Default: 5 %, 3 % and 2 %.
    #[serde(default = "default_levels")]
    pub verdict_levels: Vec<f64>,
    /// The stability map (`undertow bench --stability`); `None`: the built-in defaults.
    #[serde(default)]
    pub stability: Option<StabilityGrid>,
    /// The scaling run (`undertow bench --scaling`); `None`: the built-in defaults
    /// ([`crate::scaling::ScalingGrid::default`]).
    #[serde(default)]
    pub scaling: Option<crate::scaling::ScalingGrid>,
}

fn default_repeats() -> usize {
    3
}

fn default_levels() -> Vec<f64> {
    vec![0.05, 0.03, 0.02]
}

/// The reference run: the tightest tolerance, normally the exact regulator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// The tether model of the reference run (scene syntax).
    pub model: TetherModelSpec,
    /// DOPRI5 relative tolerance of the reference run, dimensionless.
    pub rtol: f64,
    /// DOPRI5 absolute tolerance of the reference run (m and m/s).
    pub atol: f64,
    /// A second run at this looser relative tolerance (atol scaled alike) measures how far the
    /// reference itself is from converged: its errors against the reference are reported as the
    /// floor below which errors mean nothing. Default `None`: 10 x `rtol`.
    #[serde(default)]
    pub check_rtol: Option<f64>,
}

/// One model variant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelVariant {
    /// Name in the outputs (CSV rows, legend), e.g. "exact" or "lms-40k".
    pub name: String,
    /// The tether model (scene syntax).
    pub model: TetherModelSpec,
    /// Solvers for this model only, replacing the grid's `solvers` (a stiff LMS needs smaller
    /// fixed steps than ACEAM). Default `None`: the grid's.
    #[serde(default)]
    pub solvers: Option<Vec<SolverSweep>>,
}

/// A family of solver settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SolverSweep {
    /// DOPRI5 at each relative tolerance, with atol = `atol_per_rtol` * rtol.
    Dopri5 {
        /// Relative tolerances, dimensionless, in (0, 1).
        rtol: Vec<f64>,
        /// atol / rtol [m or m/s]; the scene's default pair (1e-3, 1e-6) has 1e-3.
        atol_per_rtol: f64,
    },
    /// The implicit L-stable ESDIRK 3(2) (`Method::Implicit`) at each relative tolerance, with
    /// atol = `atol_per_rtol` * rtol.
    Implicit {
        /// Relative tolerances, dimensionless, in (0, 1).
        rtol: Vec<f64>,
        /// atol / rtol [m or m/s].
        atol_per_rtol: f64,
        /// The Newton iteration, written as in a scene (`newton: Refreshed`); default
        /// `Simplified`. The scheme's name in the outputs says it ([`SolverCase::scheme`]).
        #[serde(default)]
        newton: NewtonIteration,
    },
    /// Classic RK4 at each fixed step.
    Rk4 {
        /// Steps \[s\], > 0.
        h: Vec<f64>,
    },
    /// Semi-implicit Euler at each fixed step.
    SymplecticEuler {
        /// Steps \[s\], > 0.
        h: Vec<f64>,
    },
}

/// One solver setting of a case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolverCase {
    /// DOPRI5 with these tolerances.
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance (m, m/s).
        atol: f64,
    },
    /// The implicit ESDIRK 3(2) with these tolerances.
    Implicit {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance (m, m/s).
        atol: f64,
        /// The Newton iteration.
        newton: NewtonIteration,
    },
    /// RK4 with fixed step `h` \[s\].
    Rk4 {
        /// Step \[s\].
        h: f64,
    },
    /// Semi-implicit Euler with fixed step `h` \[s\].
    SymplecticEuler {
        /// Step \[s\].
        h: f64,
    },
}

impl SolverCase {
    /// The integrator this case runs.
    pub fn method(&self) -> Method {
        match *self {
            SolverCase::Dopri5 { rtol, atol } => Method::Dopri5(Dopri5Settings::new(rtol, atol)),
            SolverCase::Implicit { rtol, atol, newton } => Method::Implicit(ImplicitSettings {
                newton,
                ..ImplicitSettings::new(rtol, atol)
            }),
            SolverCase::Rk4 { h } => Method::Rk4 { h },
            SolverCase::SymplecticEuler { h } => Method::SymplecticEuler { h },
        }
    }

    /// The scheme's name in the outputs: "dopri5", "implicit" (`newton: Simplified`; with
    /// another Newton iteration "implicit_anderson", "implicit_refreshed", "implicit_predicted",
    /// "implicit_predicted_once"), "rk4", "symplectic_euler".
    pub fn scheme(&self) -> &'static str {
        match self {
            SolverCase::Dopri5 { .. } => "dopri5",
            SolverCase::Implicit { newton, .. } => match newton {
                NewtonIteration::Simplified => "implicit",
                NewtonIteration::Anderson => "implicit_anderson",
                NewtonIteration::Refreshed => "implicit_refreshed",
                NewtonIteration::Predicted => "implicit_predicted",
                NewtonIteration::PredictedOnce => "implicit_predicted_once",
            },
            SolverCase::Rk4 { .. } => "rk4",
            SolverCase::SymplecticEuler { .. } => "symplectic_euler",
        }
    }

    /// The setting's value: rtol for adaptive schemes, the step \[s\] for fixed-step ones.
    pub fn setting(&self) -> f64 {
        match *self {
            SolverCase::Dopri5 { rtol, .. } | SolverCase::Implicit { rtol, .. } => rtol,
            SolverCase::Rk4 { h } | SolverCase::SymplecticEuler { h } => h,
        }
    }

    /// Whether the step is fixed (not adaptive).
    pub fn is_fixed(&self) -> bool {
        matches!(
            self,
            SolverCase::Rk4 { .. } | SolverCase::SymplecticEuler { .. }
        )
    }

    /// Whether the scheme is implicit.
    pub fn is_implicit(&self) -> bool {
        matches!(self, SolverCase::Implicit { .. })
    }

    /// The absolute tolerance of an adaptive scheme.
    pub fn atol(&self) -> Option<f64> {
        match *self {
            SolverCase::Dopri5 { atol, .. } | SolverCase::Implicit { atol, .. } => Some(atol),
            _ => None,
        }
    }

    /// A short label, e.g. "dopri5 rtol=1e-4" or "rk4 h=1e-3 s".
    pub fn label(&self) -> String {
        match *self {
            SolverCase::Dopri5 { rtol, .. } => format!("dopri5 rtol={rtol:e}"),
            SolverCase::Implicit { rtol, .. } => format!("{} rtol={rtol:e}", self.scheme()),
            SolverCase::Rk4 { h } => format!("rk4 h={h:e} s"),
            SolverCase::SymplecticEuler { h } => format!("symplectic_euler h={h:e} s"),
        }
    }
}

impl SolverSweep {
    /// Every setting of the family.
    pub fn cases(&self) -> Vec<SolverCase> {
        match self {
            SolverSweep::Dopri5 {
                rtol,
                atol_per_rtol,
            } => rtol
                .iter()
                .map(|&r| SolverCase::Dopri5 {
                    rtol: r,
                    atol: r * atol_per_rtol,
                })
                .collect(),
            SolverSweep::Implicit {
                rtol,
                atol_per_rtol,
                newton,
            } => rtol
                .iter()
                .map(|&r| SolverCase::Implicit {
                    rtol: r,
                    atol: r * atol_per_rtol,
                    newton: *newton,
                })
                .collect(),
            SolverSweep::Rk4 { h } => h.iter().map(|&h| SolverCase::Rk4 { h }).collect(),
            SolverSweep::SymplecticEuler { h } => h
                .iter()
                .map(|&h| SolverCase::SymplecticEuler { h })
                .collect(),
        }
    }
}

/// Settings of the stability map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityGrid {
    /// Element counts N, e.g. `[10, 30, 100, 300, 1000, 3000, 10000]`.
    pub elements: Vec<usize>,
    /// Model families; each is run at each of its stiffnesses.
    pub models: Vec<StabilityModel>,
    /// Fixed-step schemes to map: any of "rk4", "symplectic_euler".
    pub fixed: Vec<String>,
    /// Adaptive schemes to follow as N grows: any of "dopri5", "implicit", "implicit_anderson",
    /// "implicit_refreshed", "implicit_predicted", "implicit_predicted_once" (the implicit
    /// scheme with `newton: Simplified`, `Anderson`, `Refreshed`, `Predicted`, `PredictedOnce`;
    /// for LMS and for ACEAM: see [`crate::stability::implicit_applies`]).
    pub adaptive: Vec<String>,
    /// Relative tolerances for the adaptive part (atol = 1e-3 rtol).
    pub adaptive_rtol: Vec<f64>,
    /// Simulated time of one probe \[s\] (from the scene's start), cut short by `max_steps`.
    pub duration: f64,
    /// Largest number of steps of one fixed-step probe: a probe simulates
    /// min(duration, max_steps h), so that small steps at large N stay affordable.
    pub max_steps: u64,
    /// Largest number of RHS evaluations of one adaptive probe (the run stops there and the
    /// counts are reported per simulated second).
    pub max_evals: u64,
    /// Largest CPU time of one adaptive probe \[s\] (the run stops there, status "cpu
    /// budget", and the counts are reported per simulated second). Default `None`: no limit
    /// beyond `max_evals`.
    #[serde(default)]
    pub adaptive_max_cpu_s: Option<f64>,
    /// Largest step tried \[s\]; a run stable at this step is reported as ">= h_max".
    pub h_max: f64,
    /// Smallest step tried \[s\]; a run unstable at this step is reported as "< h_min".
    pub h_min: f64,
    /// Bisection stops when the stable and unstable steps are within this ratio (> 1), e.g. 1.05.
    pub ratio: f64,
}

/// One model family of the stability map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityModel {
    /// Name in the outputs, e.g. "exact", "lms".
    pub name: String,
    /// The model (scene syntax).
    pub model: TetherModelSpec,
    /// Stiffnesses \[N\] to map: the end-link gain k of `Aceam(ends: Spring(k))`, or the
    /// `stiffness` of `LumpedMass`. Empty: the model's own value only.
    #[serde(default)]
    pub stiffness: Vec<f64>,
}

/// The stiffness \[N\] of a model that has one: the end-link gain of ACEAM with spring ends, the
/// link stiffness of LMS. `None` for ACEAM with constraint ends.
pub fn stiffness_of(m: &TetherModelSpec) -> Option<f64> {
    match m {
        TetherModelSpec::Aceam {
            ends: undertow_scene::Ends::Spring { k },
            ..
        } => Some(*k),
        TetherModelSpec::Aceam { .. } => None,
        TetherModelSpec::LumpedMass { stiffness, .. } => Some(*stiffness),
    }
}

/// The model with its stiffness replaced (see [`stiffness_of`]); unchanged if it has none.
pub fn with_stiffness(m: &TetherModelSpec, k_new: f64) -> TetherModelSpec {
    let mut m = *m;
    match &mut m {
        TetherModelSpec::Aceam {
            ends: undertow_scene::Ends::Spring { k },
            ..
        } => *k = k_new,
        TetherModelSpec::Aceam { .. } => {}
        TetherModelSpec::LumpedMass { stiffness, .. } => *stiffness = k_new,
    }
    m
}

/// A short description of a model, e.g. "Aceam(Exact, Spring k=1e4 N, Rod)" or
/// "LumpedMass(k=4e5 N, c=0 N s)".
pub fn describe_model(m: &TetherModelSpec) -> String {
    match m {
        TetherModelSpec::Aceam {
            regulator,
            t0,
            t1,
            ends,
            slack,
        } => {
            let ends = match ends {
                undertow_scene::Ends::Spring { k } => format!("Spring k={k:e} N"),
                undertow_scene::Ends::Constraint => "Constraint".to_string(),
            };
            format!("Aceam({regulator:?}, T0={t0} s, T1={t1} s, {ends}, {slack:?})")
        }
        TetherModelSpec::LumpedMass { stiffness, damping } => {
            format!("LumpedMass(k={stiffness:e} N, c={damping:e} N s)")
        }
    }
}

impl Default for StabilityGrid {
    fn default() -> Self {
        use undertow_scene::{Ends, Regulator, Slack};
        let aceam = |regulator, ends| TetherModelSpec::Aceam {
            regulator,
            t0: 0.1,
            t1: 0.025,
            ends,
            slack: Slack::Rod,
        };
        StabilityGrid {
            elements: vec![10, 30, 100, 300, 1000, 3000, 10000],
            models: vec![
                StabilityModel {
                    name: "exact".into(),
                    model: aceam(Regulator::Exact, Ends::Spring { k: 1e4 }),
                    stiffness: vec![1e4, 1e6],
                },
                StabilityModel {
                    name: "exact-constraint".into(),
                    model: aceam(Regulator::Exact, Ends::Constraint),
                    stiffness: vec![],
                },
                StabilityModel {
                    name: "paper".into(),
                    model: aceam(Regulator::Axial, Ends::Spring { k: 1e4 }),
                    stiffness: vec![1e4],
                },
                StabilityModel {
                    name: "lms".into(),
                    model: TetherModelSpec::LumpedMass {
                        stiffness: 4e5,
                        damping: 0.0,
                    },
                    stiffness: vec![1e4, 4e5, 1e7],
                },
            ],
            fixed: vec!["rk4".into(), "symplectic_euler".into()],
            adaptive: vec!["dopri5".into(), "implicit".into()],
            adaptive_rtol: vec![1e-3],
            duration: 12.0,
            max_steps: 3000,
            max_evals: 200_000,
            adaptive_max_cpu_s: None,
            h_max: 0.05,
            h_min: 1e-7,
            ratio: 1.05,
        }
    }
}

/// The grid used without `--grid`: the scene's own model as default, the paper's regulator and
/// LMS at 0.11, 4 and 40 times the scene's end-link gain (1e4 N if it has none), DOPRI5 at
/// rtol 1e-2 ... 1e-6; the reference is the exact regulator with the scene's ends at rtol 1e-10.
pub fn default_grid(scene_model: &TetherModelSpec) -> BenchGrid {
    use undertow_scene::{Ends, Regulator, Slack};
    let (t0, t1, ends) = match scene_model {
        TetherModelSpec::Aceam { t0, t1, ends, .. } => (*t0, *t1, *ends),
        TetherModelSpec::LumpedMass { .. } => (0.1, 0.025, Ends::Spring { k: 1e4 }),
    };
    let k_acm = match ends {
        Ends::Spring { k } => k,
        Ends::Constraint => 1e4,
    };
    let aceam = |regulator| TetherModelSpec::Aceam {
        regulator,
        t0,
        t1,
        ends,
        slack: Slack::Rod,
    };
    let lms = |f: f64, name: &str| ModelVariant {
        name: name.into(),
        model: TetherModelSpec::LumpedMass {
            stiffness: f * k_acm,
            damping: 0.0,
        },
        solvers: None,
    };
    BenchGrid {
        reference: Reference {
            model: aceam(Regulator::Exact),
            rtol: 1e-10,
            atol: 1e-13,
            check_rtol: None,
        },
        default_model: "exact".into(),
        models: vec![
            ModelVariant {
                name: "exact".into(),
                model: aceam(Regulator::Exact),
                solvers: None,
            },
            ModelVariant {
                name: "paper".into(),
                model: aceam(Regulator::Axial),
                solvers: None,
            },
            lms(0.11, "lms-0.11k"),
            lms(4.0, "lms-4k"),
            lms(40.0, "lms-40k"),
        ],
        solvers: vec![SolverSweep::Dopri5 {
            rtol: vec![1e-2, 1e-3, 1e-4, 1e-5, 1e-6],
            atol_per_rtol: 1e-3,
        }],
        elements: vec![],
        repeats: 3,
        verdict_levels: default_levels(),
        stability: None,
        scaling: None,
    }
}

/// Reads and checks a grid file; errors name the file (and line and column for syntax errors).
pub fn load_grid(path: &Path) -> Result<BenchGrid> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let grid: BenchGrid = ron::from_str(&text).map_err(|e| {
        anyhow!(
            "{}:{}:{}: {}",
            path.display(),
            e.span.start.line,
            e.span.start.col,
            e.code
        )
    })?;
    grid.check()
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    Ok(grid)
}

impl BenchGrid {
    /// Checks the values that the scene's own validation does not see.
    pub fn check(&self) -> Result<()> {
        if self.models.is_empty() {
            bail!("models: empty: expected at least one model variant");
        }
        let mut names = std::collections::HashSet::new();
        for m in &self.models {
            if m.name.is_empty() || m.name.contains(',') {
                bail!(
                    "models: name `{}`: expected a non-empty name without ','",
                    m.name
                );
            }
            if !names.insert(m.name.as_str()) {
                bail!("models: two variants are named `{}`", m.name);
            }
        }
        if !names.contains(self.default_model.as_str()) {
            bail!(
                "default_model: `{}` is not among the models ({})",
                self.default_model,
                self.models
                    .iter()
                    .map(|m| m.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        if self.repeats == 0 {
            bail!("repeats = 0: expected at least 1");
        }
        let tol_ok = |v: f64| v.is_finite() && v > 0.0 && v < 1.0;
        if !tol_ok(self.reference.rtol) || !tol_ok(self.reference.atol) {
            bail!(
                "reference: rtol = {}, atol = {}: expected both in (0, 1)",
                self.reference.rtol,
                self.reference.atol
            );
        }
        if let Some(c) = self.reference.check_rtol {
            if !(tol_ok(c) && c > self.reference.rtol) {
                bail!(
                    "reference.check_rtol = {c}: expected in (rtol = {}, 1)",
                    self.reference.rtol
                );
            }
        }
        let sweeps = self
            .models
            .iter()
            .flat_map(|m| m.solvers.iter().flatten())
            .chain(&self.solvers);
        for s in sweeps {
            for c in s.cases() {
                let v = c.setting();
                let ok = match c.atol() {
                    Some(atol) => tol_ok(v) && atol.is_finite() && atol > 0.0,
                    None => v.is_finite() && v > 0.0,
                };
                if !ok {
                    bail!(
                        "solvers: {}: expected a positive tolerance (< 1) or step",
                        c.label()
                    );
                }
            }
        }
        if self.elements.contains(&0) {
            bail!("elements: 0: expected element counts >= 1");
        }
        if let Some(s) = &self.stability {
            s.check()?;
        }
        if let Some(s) = &self.scaling {
            s.check()?;
        }
        Ok(())
    }
}

impl StabilityGrid {
    /// Checks the map's settings.
    pub fn check(&self) -> Result<()> {
        let pos = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(anyhow!(
                    "stability.{what} = {v}: expected a positive number"
                ))
            }
        };
        pos("duration", self.duration)?;
        pos("h_max", self.h_max)?;
        pos("h_min", self.h_min)?;
        if self.h_min >= self.h_max {
            bail!(
                "stability: h_min = {} >= h_max = {}: expected h_min < h_max",
                self.h_min,
                self.h_max
            );
        }
        if !(self.ratio.is_finite() && self.ratio > 1.0) {
            bail!("stability.ratio = {}: expected > 1 (e.g. 1.05)", self.ratio);
        }
        if let Some(c) = self.adaptive_max_cpu_s {
            pos("adaptive_max_cpu_s", c)?;
        }
        if self.max_steps == 0 || self.max_evals == 0 {
            bail!("stability: max_steps and max_evals must be >= 1");
        }
        if self.elements.is_empty() || self.elements.contains(&0) {
            bail!("stability.elements: expected a non-empty list of counts >= 1");
        }
        for f in &self.fixed {
            if f != "rk4" && f != "symplectic_euler" {
                bail!("stability.fixed: `{f}`: expected \"rk4\" or \"symplectic_euler\"");
            }
        }
        for a in &self.adaptive {
            if !crate::stability::ADAPTIVE_SCHEMES.contains(&a.as_str()) {
                bail!(
                    "stability.adaptive: `{a}`: expected one of {}",
                    crate::stability::ADAPTIVE_SCHEMES
                        .map(|n| format!("\"{n}\""))
                        .join(", ")
                );
            }
        }
        for &r in &self.adaptive_rtol {
            if !(r.is_finite() && r > 0.0 && r < 1.0) {
                bail!("stability.adaptive_rtol: {r}: expected in (0, 1)");
            }
        }
        for m in &self.models {
            for &k in &m.stiffness {
                pos("models.stiffness", k)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_implicit_sweep_runs_the_newton_iteration_it_names_under_its_own_scheme_name() {
        let sweeps: Vec<SolverSweep> = ron::from_str(
            "[Implicit(rtol: [1e-2, 1e-3], atol_per_rtol: 1e-3),
              Implicit(rtol: [1e-3], atol_per_rtol: 1e-3, newton: Refreshed),
              Implicit(rtol: [1e-4], atol_per_rtol: 1e-2, newton: Predicted)]",
        )
        .unwrap();
        let cases: Vec<SolverCase> = sweeps.iter().flat_map(|s| s.cases()).collect();
        let got: Vec<(&str, f64, f64, NewtonIteration)> = cases
            .iter()
            .map(|c| match c.method() {
                Method::Implicit(i) => (c.scheme(), i.rtol, i.atol, i.newton),
                other => panic!("{other:?}"),
            })
            .collect();
        use NewtonIteration::*;
        assert_eq!(
            got,
            vec![
                ("implicit", 1e-2, 1e-5, Simplified),
                ("implicit", 1e-3, 1e-6, Simplified),
                ("implicit_refreshed", 1e-3, 1e-6, Refreshed),
                ("implicit_predicted", 1e-4, 1e-4 * 1e-2, Predicted),
            ]
        );
        assert!(cases.iter().all(|c| c.is_implicit() && !c.is_fixed()));
        assert_eq!(cases[2].label(), "implicit_refreshed rtol=1e-3");
        // a Newton iteration that does not exist is refused with its name
        let e = ron::from_str::<Vec<SolverSweep>>(
            "[Implicit(rtol: [1e-3], atol_per_rtol: 1e-3, newton: Exact)]",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("Exact"), "{e}");
    }

    #[test]
    fn the_implicit_grid_file_loads_with_its_refreshed_rows() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/bench/paper_5_1_implicit.ron");
        let g = load_grid(&path).unwrap();
        let schemes: Vec<(&str, &str)> = g
            .models
            .iter()
            .flat_map(|m| {
                m.solvers
                    .iter()
                    .flatten()
                    .flat_map(|s| s.cases())
                    .map(move |c| (m.name.as_str(), c.scheme()))
            })
            .collect();
        for m in ["exact", "exact-constraint"] {
            assert!(schemes.contains(&(m, "implicit_refreshed")), "{schemes:?}");
        }
        let map = g.stability.unwrap();
        assert!(map.adaptive.iter().any(|a| a == "implicit_refreshed"));
    }
}
