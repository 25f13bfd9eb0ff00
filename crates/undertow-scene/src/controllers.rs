//! The scene's `controllers: [...]`: the file's types, the checks of their values, and the check
//! of the sensor and input ids they name against the built scene's tables (docs/control.md).
//! The controllers themselves are built from these by `undertow-control`.

use serde::{Deserialize, Serialize};
use undertow_graph::Graph;

use crate::build::BuildFailure;
use crate::schema::{End, SceneFile, Vec3, WinchEnd};

/// How a controller sees one sensor (docs/control.md, "Sensors as a controller sees them").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorModel {
    /// The sensor id, `<component>.<sensor>` (e.g. `rov.pose`).
    pub id: String,
    /// Delay \[s\], >= 0: the controller reads the value of `delay` ago (rounded down to its
    /// samples). Default 0.
    #[serde(default)]
    pub delay: f64,
    /// Update rate \[Hz\], > 0: the value is refreshed at this rate and held in between (a USBL
    /// fix at 1 Hz). Default `None`: at every controller sample.
    #[serde(default)]
    pub rate: Option<f64>,
    /// Standard deviation of white Gaussian noise added to every value, in the sensor's
    /// units, >= 0 (one value for all channels or one per channel). Default none.
    #[serde(default)]
    pub noise: Vec<f64>,
    /// Seed of the noise (the same seed gives the same noise). Default 0.
    #[serde(default)]
    pub seed: u64,
}

/// One controller of the scene (docs/control.md). Every controller has a `name` (its output
/// columns are `<name>.<column>`), a sample `period` \[s\] and optional sensor models.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ControllerSpec {
    /// A PID from channel `channel` of sensor `sensor` to channel `input_channel` of input
    /// `input` (the other channels written 0).
    Pid {
        /// Name, unique among controllers.
        name: String,
        /// Sample period \[s\], > 0.
        period: f64,
        /// Sensor id, `<component>.<sensor>`.
        sensor: String,
        /// Channel of the sensor. Default 0.
        #[serde(default)]
        channel: usize,
        /// Input id, `<component>.<input>`.
        input: String,
        /// Channel of the input. Default 0.
        #[serde(default)]
        input_channel: usize,
        /// Set-point [sensor unit].
        setpoint: f64,
        /// Proportional gain [input unit / sensor unit].
        kp: f64,
        /// Integral gain [input unit / (sensor unit s)]. Default 0.
        #[serde(default)]
        ki: f64,
        /// Derivative gain [input unit s / sensor unit]. Default 0.
        #[serde(default)]
        kd: f64,
        /// Derivative filter time constant \[s\], >= 0. Default 0 (none).
        #[serde(default)]
        tf: f64,
        /// Output limits [input unit], `u_min < u_max`.
        u_min: f64,
        /// See `u_min`.
        u_max: f64,
        /// Sensor models. Default none (perfect sensors).
        #[serde(default)]
        sensors: Vec<SensorModel>,
    },
    /// Station keeping of a body: x, y, z and heading (Fossen's DP form), written to the body's
    /// `force` input.
    StationKeeping {
        /// Name, unique among controllers.
        name: String,
        /// The body (a scene body with thrusters).
        body: String,
        /// Sample period \[s\], > 0.
        period: f64,
        /// Set-point position \[m\], world.
        target: Vec3,
        /// Set-point heading \[rad\] (yaw, about world z). Default 0.
        #[serde(default)]
        heading: f64,
        /// Position gains [N/m], [N/(m s)], [N s/m].
        kp: f64,
        /// See `kp`. Default 0.
        #[serde(default)]
        ki: f64,
        /// See `kp`.
        kd: f64,
        /// Heading gains [N m/rad], [N m/(rad s)], [N m s/rad].
        kp_yaw: f64,
        /// See `kp_yaw`. Default 0.
        #[serde(default)]
        ki_yaw: f64,
        /// See `kp_yaw`.
        kd_yaw: f64,
        /// Largest force \[N\] (norm), > 0.
        f_max: f64,
        /// Largest yaw moment [N m], > 0.
        n_max: f64,
        /// Reference model natural frequency [rad/s], > 0. Default `None`: the raw set-point.
        #[serde(default)]
        omega_ref: Option<f64>,
        /// Sensor models (of `<body>.pose` and `<body>.velocity`). Default none.
        #[serde(default)]
        sensors: Vec<SensorModel>,
    },
    /// Heading autopilot of a body: a PID on the wrapped heading error with a reference
    /// model, written as the yaw moment of the body's `force` input.
    HeadingAutopilot {
        /// Name, unique among controllers.
        name: String,
        /// The body.
        body: String,
        /// Sample period \[s\], > 0.
        period: f64,
        /// Set-point heading \[rad\].
        heading: f64,
        /// Gains [N m/rad], [N m/(rad s)], [N m s/rad].
        kp: f64,
        /// See `kp`. Default 0.
        #[serde(default)]
        ki: f64,
        /// See `kp`.
        kd: f64,
        /// Largest yaw moment [N m], > 0.
        n_max: f64,
        /// Reference model natural frequency [rad/s], > 0. Default `None`: the raw set-point.
        #[serde(default)]
        omega_ref: Option<f64>,
        /// Sensor models. Default none.
        #[serde(default)]
        sensors: Vec<SensorModel>,
    },
    /// Depth autopilot of a body: a PID on the world z error with a reference model, written
    /// as the world-vertical force, resolved in body axes, of the body's `force` input.
    DepthAutopilot {
        /// Name, unique among controllers.
        name: String,
        /// The body.
        body: String,
        /// Sample period \[s\], > 0.
        period: f64,
        /// Set-point z \[m\], world (negative below the surface).
        z: f64,
        /// Gains [N/m], [N/(m s)], [N s/m].
        kp: f64,
        /// See `kp`. Default 0.
        #[serde(default)]
        ki: f64,
        /// See `kp`.
        kd: f64,
        /// Largest vertical force \[N\], > 0.
        f_max: f64,
        /// Reference model natural frequency [rad/s], > 0. Default `None`: the raw set-point.
        #[serde(default)]
        omega_ref: Option<f64>,
        /// Sensor models. Default none.
        #[serde(default)]
        sensors: Vec<SensorModel>,
    },
    /// Constant tension: the winch of `tether` pays out when the tension is above `tension`
    /// and hauls in when below, within `max_rate` and the drum's length limits.
    ConstantTension {
        /// Name, unique among controllers.
        name: String,
        /// The tether (with a winch).
        tether: String,
        /// Sample period \[s\], > 0.
        period: f64,
        /// Set tension \[N\], > 0.
        tension: f64,
        /// The tension sensor. Default `None`: `<tether>.tension_to` (the fast end).
        #[serde(default)]
        sensor: Option<String>,
        /// Gains [(m/s)/N], [(m/s)/(N s)].
        kp: f64,
        /// See `kp`. Default 0.
        #[serde(default)]
        ki: f64,
        /// Largest |rate| commanded [m/s], > 0.
        max_rate: f64,
        /// Sensor models. Default none.
        #[serde(default)]
        sensors: Vec<SensorModel>,
    },
    /// Heave compensation: the winch of `tether` (on a body) pays out at the vertical speed
    /// of its mount, times `gain`, so that the far end stays still.
    HeaveCompensation {
        /// Name, unique among controllers.
        name: String,
        /// The tether (with a winch at a body's mount).
        tether: String,
        /// Sample period \[s\], > 0.
        period: f64,
        /// Fraction of the mount's vertical speed paid out. Default 1.
        #[serde(default = "one")]
        gain: f64,
        /// Largest |rate| commanded [m/s], > 0. Default `None`: no limit.
        #[serde(default)]
        max_rate: Option<f64>,
        /// Sensor models (of `<body>.pose` and `<body>.velocity`). Default none.
        #[serde(default)]
        sensors: Vec<SensorModel>,
    },
}

/// An id and the field of the controller that names it.
pub type NamedId = (&'static str, String);

fn one() -> f64 {
    1.0
}

impl ControllerSpec {
    /// The controller's name.
    pub fn name(&self) -> &str {
        match self {
            Self::Pid { name, .. }
            | Self::StationKeeping { name, .. }
            | Self::HeadingAutopilot { name, .. }
            | Self::DepthAutopilot { name, .. }
            | Self::ConstantTension { name, .. }
            | Self::HeaveCompensation { name, .. } => name,
        }
    }

    /// Its sample period \[s\].
    pub fn period(&self) -> f64 {
        match self {
            Self::Pid { period, .. }
            | Self::StationKeeping { period, .. }
            | Self::HeadingAutopilot { period, .. }
            | Self::DepthAutopilot { period, .. }
            | Self::ConstantTension { period, .. }
            | Self::HeaveCompensation { period, .. } => *period,
        }
    }

    /// Its sensor models.
    pub fn sensors(&self) -> &[SensorModel] {
        match self {
            Self::Pid { sensors, .. }
            | Self::StationKeeping { sensors, .. }
            | Self::HeadingAutopilot { sensors, .. }
            | Self::DepthAutopilot { sensors, .. }
            | Self::ConstantTension { sensors, .. }
            | Self::HeaveCompensation { sensors, .. } => sensors,
        }
    }

    /// The sensor and input ids it reads and writes, each with the field that names it.
    pub fn ids(&self) -> (Vec<NamedId>, Vec<NamedId>) {
        let body_ids = |body: &str| {
            (
                vec![
                    ("body", format!("{body}.pose")),
                    ("body", format!("{body}.velocity")),
                ],
                vec![("body", format!("{body}.force"))],
            )
        };
        match self {
            Self::Pid { sensor, input, .. } => (
                vec![("sensor", sensor.clone())],
                vec![("input", input.clone())],
            ),
            Self::StationKeeping { body, .. }
            | Self::HeadingAutopilot { body, .. }
            | Self::DepthAutopilot { body, .. } => body_ids(body),
            Self::ConstantTension { tether, sensor, .. } => (
                vec![
                    (
                        if sensor.is_some() { "sensor" } else { "tether" },
                        sensor.clone().unwrap_or(format!("{tether}.tension_to")),
                    ),
                    ("tether", format!("{tether}.paid_out")),
                ],
                vec![("tether", format!("{tether}.winch_rate"))],
            ),
            Self::HeaveCompensation { tether, .. } => {
                (Vec::new(), vec![("tether", format!("{tether}.winch_rate"))])
            }
        }
    }
}

/// A controller as the scene gives it, with what the controller needs to know of the winch it
/// drives (for `ConstantTension` and `HeaveCompensation`).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerSetup {
    /// The controller.
    pub spec: ControllerSpec,
    /// The drum it drives, if any.
    pub drum: Option<Drum>,
}

/// The winch a controller drives.
#[derive(Debug, Clone, PartialEq)]
pub struct Drum {
    /// Shortest and longest released length \[m\] (the winch's `min_length`, default one
    /// link; the tether's `length`).
    pub min_length: f64,
    /// See `min_length`.
    pub max_length: f64,
    /// The drum's acceleration limit [m/s^2], if any.
    pub max_accel: Option<f64>,
    /// The drum's speed limit [m/s], if any.
    pub max_rate: Option<f64>,
    /// The body the drum is on and the mount's offset \[m\] (body FLU), if on a body.
    pub mount: Option<(String, Vec3)>,
}

/// The controllers of a valid scene with their drums.
pub fn setups(scene: &SceneFile) -> Vec<ControllerSetup> {
    scene
        .controllers
        .iter()
        .map(|c| {
            let tether = match c {
                ControllerSpec::ConstantTension { tether, .. }
                | ControllerSpec::HeaveCompensation { tether, .. } => Some(tether),
                _ => None,
            };
            let drum = tether
                .and_then(|name| scene.tethers.iter().find(|t| &t.name == name))
                .and_then(|t| {
                    let w = t.winch.as_ref()?;
                    Some(Drum {
                        min_length: w.min_length.unwrap_or(t.length / t.elements.max(1) as f64),
                        max_length: t.length,
                        max_accel: w.max_accel,
                        max_rate: w.max_rate,
                        mount: winch_mount(scene, &t.name).ok(),
                    })
                });
            ControllerSetup {
                spec: c.clone(),
                drum,
            }
        })
        .collect()
}

/// Why a tether's drum has no body to be mounted on; displays as what was expected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WinchMountError {
    /// No tether has this name.
    #[error("a tether of the scene (no tether `{0}`)")]
    NoTether(String),
    /// The tether has no winch.
    #[error("a tether with a winch (`{0}` has none)")]
    NoWinch(String),
    /// The winch's end is not mounted on a body (a point, or free).
    #[error("a tether whose winch is on a body (the winch of `{0}` is not)")]
    NotOnBody(String),
}

/// The body a heave-compensated tether's drum is mounted on, with the mount's offset \[m\]
/// (body FLU): the end the winch is at.
pub fn winch_mount(scene: &SceneFile, tether: &str) -> Result<(String, Vec3), WinchMountError> {
    let named = || tether.to_string();
    let t = scene
        .tethers
        .iter()
        .find(|t| t.name == tether)
        .ok_or_else(|| WinchMountError::NoTether(named()))?;
    let w = t
        .winch
        .as_ref()
        .ok_or_else(|| WinchMountError::NoWinch(named()))?;
    let end = match w.at {
        WinchEnd::From => &t.from,
        WinchEnd::To => &t.to,
    };
    match end {
        End::Mount { at, offset } if scene.bodies.iter().any(|b| &b.name == at) => {
            Ok((at.clone(), offset.unwrap_or([0.0; 3])))
        }
        _ => Err(WinchMountError::NotOnBody(named())),
    }
}

/// Checks the values of every controller; each problem is (field, value, expectation).
pub fn check_values(scene: &SceneFile) -> Vec<(String, String, String)> {
    let mut bad = Vec::new();
    let mut names = std::collections::HashSet::new();
    for (i, c) in scene.controllers.iter().enumerate() {
        let f = |field: &str| format!("controllers[{i}].{field}");
        let mut need = |ok: bool, field: &str, value: f64, expected: &str| {
            if !ok {
                bad.push((f(field), format!("{value:?}"), expected.to_string()));
            }
        };
        let pos = |x: f64| x > 0.0 && x.is_finite();
        let nonneg = |x: f64| x >= 0.0 && x.is_finite();
        need(
            pos(c.period()),
            "period",
            c.period(),
            "a sample period > 0, s",
        );
        match c {
            ControllerSpec::Pid {
                setpoint,
                kp,
                ki,
                kd,
                tf,
                u_min,
                u_max,
                ..
            } => {
                for (field, v) in [("setpoint", setpoint), ("kp", kp), ("ki", ki), ("kd", kd)] {
                    need(v.is_finite(), field, *v, "a finite number");
                }
                need(nonneg(*tf), "tf", *tf, "a time constant >= 0, s");
                need(u_min.is_finite(), "u_min", *u_min, "a finite lower limit");
                need(
                    u_max.is_finite() && u_max > u_min,
                    "u_max",
                    *u_max,
                    "a finite upper limit > u_min",
                );
            }
            ControllerSpec::StationKeeping {
                target,
                heading,
                kp,
                ki,
                kd,
                kp_yaw,
                ki_yaw,
                kd_yaw,
                f_max,
                n_max,
                omega_ref,
                ..
            } => {
                for (k, v) in target.iter().enumerate() {
                    need(
                        v.is_finite(),
                        &format!("target.{k}"),
                        *v,
                        "a finite position, m",
                    );
                }
                need(
                    heading.is_finite(),
                    "heading",
                    *heading,
                    "a finite heading, rad",
                );
                for (field, v) in [
                    ("kp", kp),
                    ("ki", ki),
                    ("kd", kd),
                    ("kp_yaw", kp_yaw),
                    ("ki_yaw", ki_yaw),
                    ("kd_yaw", kd_yaw),
                ] {
                    need(nonneg(*v), field, *v, "a gain >= 0");
                }
                need(pos(*f_max), "f_max", *f_max, "a force limit > 0, N");
                need(pos(*n_max), "n_max", *n_max, "a moment limit > 0, N m");
                if let Some(w) = omega_ref {
                    need(pos(*w), "omega_ref", *w, "a frequency > 0, rad/s");
                }
            }
            ControllerSpec::HeadingAutopilot {
                heading,
                kp,
                ki,
                kd,
                n_max,
                omega_ref,
                ..
            } => {
                need(
                    heading.is_finite(),
                    "heading",
                    *heading,
                    "a finite heading, rad",
                );
                for (field, v) in [("kp", kp), ("ki", ki), ("kd", kd)] {
                    need(nonneg(*v), field, *v, "a gain >= 0");
                }
                need(pos(*n_max), "n_max", *n_max, "a moment limit > 0, N m");
                if let Some(w) = omega_ref {
                    need(pos(*w), "omega_ref", *w, "a frequency > 0, rad/s");
                }
            }
            ControllerSpec::DepthAutopilot {
                z,
                kp,
                ki,
                kd,
                f_max,
                omega_ref,
                ..
            } => {
                need(
                    z.is_finite(),
                    "z",
                    *z,
                    "a finite depth set-point (world z), m",
                );
                for (field, v) in [("kp", kp), ("ki", ki), ("kd", kd)] {
                    need(nonneg(*v), field, *v, "a gain >= 0");
                }
                need(pos(*f_max), "f_max", *f_max, "a force limit > 0, N");
                if let Some(w) = omega_ref {
                    need(pos(*w), "omega_ref", *w, "a frequency > 0, rad/s");
                }
            }
            ControllerSpec::ConstantTension {
                tension,
                kp,
                ki,
                max_rate,
                ..
            } => {
                need(pos(*tension), "tension", *tension, "a set tension > 0, N");
                need(nonneg(*kp), "kp", *kp, "a gain >= 0, (m/s)/N");
                need(nonneg(*ki), "ki", *ki, "a gain >= 0, (m/s)/(N s)");
                need(
                    pos(*max_rate),
                    "max_rate",
                    *max_rate,
                    "a speed limit > 0, m/s",
                );
            }
            ControllerSpec::HeaveCompensation { gain, max_rate, .. } => {
                need(gain.is_finite(), "gain", *gain, "a finite gain");
                if let Some(r) = max_rate {
                    need(pos(*r), "max_rate", *r, "a speed limit > 0, m/s");
                }
            }
        }
        for (k, s) in c.sensors().iter().enumerate() {
            let sf = format!("sensors[{k}]");
            need(
                nonneg(s.delay),
                &format!("{sf}.delay"),
                s.delay,
                "a delay >= 0, s",
            );
            if let Some(r) = s.rate {
                need(pos(r), &format!("{sf}.rate"), r, "an update rate > 0, Hz");
            }
            for (j, &n) in s.noise.iter().enumerate() {
                need(
                    nonneg(n),
                    &format!("{sf}.noise[{j}]"),
                    n,
                    "a standard deviation >= 0 (the sensor's units)",
                );
            }
        }
        if c.name().trim().is_empty() || !names.insert(c.name().to_string()) {
            bad.push((
                f("name"),
                format!("{:?}", c.name()),
                "a non-empty name unique among controllers".into(),
            ));
        }
        if let ControllerSpec::HeaveCompensation { tether, .. }
        | ControllerSpec::ConstantTension { tether, .. } = c
        {
            let winch = scene
                .tethers
                .iter()
                .find(|t| &t.name == tether)
                .map(|t| t.winch.is_some());
            if winch != Some(true) {
                bad.push((
                    f("tether"),
                    format!("{tether:?}"),
                    "the name of a tether of the scene with a winch".into(),
                ));
            } else if matches!(c, ControllerSpec::HeaveCompensation { .. }) {
                if let Err(e) = winch_mount(scene, tether) {
                    bad.push((f("tether"), format!("{tether:?}"), e.to_string()));
                }
            }
        }
    }
    bad
}

/// Checks that every sensor and input a controller names is in the built scene's tables (the
/// same names as `undertow_sim::Simulator::sensor_id` and `input`); the error lists the
/// component's entries.
pub fn check_ids(scene: &SceneFile, graph: &Graph) -> Result<(), BuildFailure> {
    let mut sensors = Vec::new();
    let mut inputs = Vec::new();
    for c in graph.components() {
        sensors.extend(
            c.sensor_specs()
                .into_iter()
                .map(|s| format!("{}.{}", c.name(), s.name)),
        );
        inputs.extend(
            c.input_specs()
                .into_iter()
                .map(|s| format!("{}.{}", c.name(), s.name)),
        );
    }
    let listing = |names: &[String], id: &str| {
        let prefix = format!("{}.", id.split('.').next().unwrap_or(""));
        let near: Vec<&str> = names
            .iter()
            .filter(|n| n.starts_with(&prefix))
            .map(String::as_str)
            .collect();
        if near.is_empty() {
            "no component of that name has any".to_string()
        } else {
            format!("that component has: {}", near.join(", "))
        }
    };
    for (i, c) in scene.controllers.iter().enumerate() {
        let (reads, writes) = c.ids();
        let model_ids = c
            .sensors()
            .iter()
            .enumerate()
            .map(|(k, s)| (format!("sensors[{k}].id"), s.id.clone()));
        let reads = reads
            .into_iter()
            .map(|(f, id)| (f.to_string(), id))
            .chain(model_ids);
        for (field, id) in reads {
            if !sensors.contains(&id) {
                return Err(BuildFailure {
                    field: format!("controllers[{i}].{field}"),
                    value: Some(format!("{id:?}")),
                    expected: format!(
                        "a sensor id `<component>.<sensor>` of the scene (no sensor `{id}`; {})",
                        listing(&sensors, &id)
                    ),
                });
            }
        }
        for (field, id) in writes {
            if !inputs.contains(&id) {
                return Err(BuildFailure {
                    field: format!("controllers[{i}].{field}"),
                    value: Some(format!("{id:?}")),
                    expected: format!(
                        "an input id `<component>.<input>` of the scene (no input `{id}`; {})",
                        listing(&inputs, &id)
                    ),
                });
            }
        }
    }
    Ok(())
}
