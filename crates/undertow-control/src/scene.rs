//! The scene's `controllers: [...]` built on a simulator (docs/control.md): the scene crate
//! has checked their values and that every id they name is in the scene's tables.

use crate::autopilot::{Autopilot, Axis, AxisGains};
use crate::sensors::{SensorModel, Sensors};
use crate::winch::{ConstantTension, DrumLimits, HeaveCompensation};
use crate::{Controller, Pid, PidGains, StationKeeping, StationKeepingGains};
use undertow_core::InputError;
use undertow_scene::controllers::{ControllerSetup, ControllerSpec, Drum};
use undertow_sim::{SimError, Simulator};

fn sensors(sim: &Simulator, spec: &ControllerSpec) -> Result<Sensors, SimError> {
    let mut s = Sensors::new();
    for m in spec.sensors() {
        s.model(
            sim.sensor_id(&m.id)?,
            SensorModel {
                delay: m.delay,
                rate: m.rate,
                noise: m.noise.clone(),
                seed: m.seed,
            },
        );
    }
    Ok(s)
}

fn limits(drum: Option<&Drum>, max_rate: Option<f64>) -> DrumLimits {
    let d = drum.cloned().unwrap_or(Drum {
        min_length: 0.0,
        max_length: f64::INFINITY,
        max_accel: None,
        max_rate: None,
        mount: None,
    });
    let rate = [max_rate, d.max_rate]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min);
    DrumLimits {
        min_length: d.min_length,
        max_length: d.max_length,
        max_accel: d.max_accel,
        max_rate: rate,
    }
}

fn omega(w: Option<f64>) -> f64 {
    w.unwrap_or(f64::INFINITY)
}

/// The controllers of a scene on `sim`, in the scene's order.
pub fn from_scene(
    setups: &[ControllerSetup],
    sim: &Simulator,
) -> Result<Vec<Box<dyn Controller>>, SimError> {
    let mut out: Vec<Box<dyn Controller>> = Vec::with_capacity(setups.len());
    for setup in setups {
        let spec = &setup.spec;
        let seen = sensors(sim, spec)?;
        let c: Box<dyn Controller> = match spec {
            ControllerSpec::Pid {
                name,
                period,
                sensor,
                channel,
                input,
                input_channel,
                setpoint,
                kp,
                ki,
                kd,
                tf,
                u_min,
                u_max,
                ..
            } => {
                let gains = PidGains {
                    kp: *kp,
                    ki: *ki,
                    kd: *kd,
                    tf: *tf,
                    u_min: *u_min,
                    u_max: *u_max,
                };
                let s = (sim.sensor_id(sensor)?, *channel);
                let i = (sim.input(input)?, *input_channel);
                let mut c = Pid::new(sim, s, i, gains, *period, *setpoint)?.named(name);
                c.sensors = seen;
                Box::new(c)
            }
            ControllerSpec::StationKeeping {
                name,
                body,
                period,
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
                let gains = StationKeepingGains {
                    kp: *kp,
                    ki: *ki,
                    kd: *kd,
                    kp_yaw: *kp_yaw,
                    ki_yaw: *ki_yaw,
                    kd_yaw: *kd_yaw,
                    f_max: *f_max,
                    n_max: *n_max,
                    omega_ref: omega(*omega_ref),
                };
                let t = [target[0], target[1], target[2], *heading];
                let mut c = StationKeeping::new(sim, body, t, gains, *period)?.named(name);
                c.sensors = seen;
                Box::new(c)
            }
            ControllerSpec::HeadingAutopilot {
                name,
                body,
                period,
                heading: set,
                kp,
                ki,
                kd,
                n_max: limit,
                omega_ref,
                ..
            }
            | ControllerSpec::DepthAutopilot {
                name,
                body,
                period,
                z: set,
                kp,
                ki,
                kd,
                f_max: limit,
                omega_ref,
                ..
            } => {
                let axis = if matches!(spec, ControllerSpec::HeadingAutopilot { .. }) {
                    Axis::Heading
                } else {
                    Axis::Depth
                };
                let g = AxisGains {
                    kp: *kp,
                    ki: *ki,
                    kd: *kd,
                    limit: *limit,
                    omega_ref: omega(*omega_ref),
                };
                let mut c = Autopilot::new(sim, name, body, axis, *set, g, *period)?;
                c.sensors = seen;
                Box::new(c)
            }
            ControllerSpec::ConstantTension {
                name,
                tether,
                period,
                tension,
                sensor,
                kp,
                ki,
                max_rate,
                ..
            } => {
                let s = sensor.clone().unwrap_or(format!("{tether}.tension_to"));
                let lim = limits(setup.drum.as_ref(), Some(*max_rate));
                let mut c = ConstantTension::new(
                    sim,
                    name,
                    tether,
                    &s,
                    *tension,
                    (*kp, *ki),
                    lim,
                    *period,
                )?;
                c.sensors = seen;
                Box::new(c)
            }
            ControllerSpec::HeaveCompensation {
                name,
                tether,
                period,
                gain,
                max_rate,
                ..
            } => {
                let Some((body, offset)) = setup.drum.as_ref().and_then(|d| d.mount.clone()) else {
                    return Err(SimError::Input {
                        name: format!("{tether}.winch_rate"),
                        error: Box::new(InputError::Missing {
                            kind: "tether",
                            component: tether.clone(),
                            missing: "winch on a body (heave compensation needs one)",
                        }),
                    });
                };
                let lim = limits(setup.drum.as_ref(), *max_rate);
                let mut c = HeaveCompensation::new(
                    sim,
                    name,
                    (tether, &body, offset),
                    *gain,
                    lim,
                    *period,
                )?;
                c.sensors = seen;
                Box::new(c)
            }
        };
        out.push(c);
    }
    Ok(out)
}
