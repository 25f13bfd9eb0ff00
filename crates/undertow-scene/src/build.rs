//! From a validated scene file to a runnable simulation: the environment, the graph of points
//! and tethers, the integrator and the output instants.

use std::collections::HashMap;

use nalgebra::Vector3;
use undertow_core::{Env, PortId};
use undertow_graph::{BuildError, Builder, Graph, Motion as GMotion, Point, VelocitySegment};
use undertow_ocean::{Current as OCurrent, Water as OWater};
use undertow_ode::{Dopri5Settings, ImplicitSettings, Method, Span};
use undertow_tether::{
    lay_tether, AddedMass as TAddedMass, DragCoefficients, Ends as TEnds, FarEnd, InternalModel,
    Regulator as TRegulator, Slack as TSlack, Tether, TetherParams, Winch as TWinch,
    WinchEnd as TWinchEnd, WinchSegment as TWinchSegment,
};

use crate::schema::{self, SceneFile};

/// What a run needs: the frozen graph, the scheme, the time span and what to write.
pub struct Simulation {
    /// The scene's name.
    pub name: String,
    /// The assembled scene.
    pub graph: Graph,
    /// The integrator and its settings.
    pub method: Method,
    /// Start and end time, breakpoints, output instants \[s\].
    pub span: Span,
    /// Write every tether node at every output instant (nodes.csv).
    pub nodes: bool,
    /// Draw the figures.
    pub figures: bool,
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Builds the simulation of a scene that [`crate::validate`] accepted.
pub fn build(scene: &SceneFile) -> Result<Simulation, BuildError> {
    let water = scene.water.as_ref().map(|w| OWater {
        density: w.density,
        current: match &w.current {
            schema::Current::Uniform(v) => OCurrent::Uniform(v3(*v)),
            schema::Current::Profile(t) => {
                OCurrent::Profile(t.iter().map(|(z, v)| (*z, v3(*v))).collect())
            }
        },
    });
    let env = Env {
        gravity: scene.gravity,
        water,
    };
    let mut b = Builder::new(env.clone());
    // points: name -> (port, start position)
    let mut ports: HashMap<&str, (PortId, Vector3<f64>)> = HashMap::new();
    let mut bodies = Vec::with_capacity(scene.bodies.len());
    for spec in &scene.bodies {
        let body = undertow_body::spec::build_in(spec, &env)
            .map_err(|e| BuildError(format!("body `{}`: {e}", spec.name)))?;
        bodies.push((spec, body));
    }
    for p in &scene.points {
        let port = b.new_port();
        let motion = match &p.motion {
            schema::Motion::Fixed(x) => GMotion::Fixed(v3(*x)),
            schema::Motion::Piecewise { start, segments } => GMotion::Piecewise {
                start: v3(*start),
                segments: segments
                    .iter()
                    .map(|s| VelocitySegment {
                        until: s.until,
                        velocity: v3(s.velocity),
                    })
                    .collect(),
            },
        };
        ports.insert(&p.name, (port, v3(p.motion.start())));
        b.add(Box::new(Point::new(p.name.clone(), motion, port)))?;
    }
    // tether ends on bodies get a port of their own at their offset
    let mut tethers = Vec::with_capacity(scene.tethers.len());
    for t in &scene.tethers {
        let mut end_ports = ports.clone();
        for end in [&t.from, &t.to] {
            if let schema::End::Mount { at, offset } = end {
                if let Some((_, body)) = bodies.iter_mut().find(|(s, _)| &s.name == at) {
                    let o = offset.unwrap_or([0.0; 3]);
                    let port = b.new_port();
                    body.add_port(v3(o), port);
                    end_ports.insert(at.as_str(), (port, port_at_start(body, port)));
                }
            }
        }
        tethers.push(build_tether(t, &end_ports, &env)?);
    }
    for (_, body) in bodies {
        b.add(Box::new(body))?;
    }
    for t in tethers {
        b.add(Box::new(t))?;
    }
    let graph = b.finish();
    let method = match scene.solver {
        schema::Solver::Dopri5 { rtol, atol, h_max } => Method::Dopri5(Dopri5Settings {
            h_max: h_max.unwrap_or(f64::INFINITY),
            ..Dopri5Settings::new(rtol, atol)
        }),
        schema::Solver::Implicit {
            rtol,
            atol,
            h_max,
            scheme,
        } => Method::Implicit(ImplicitSettings {
            h_max: h_max.unwrap_or(f64::INFINITY),
            scheme: match scheme {
                schema::ImplicitScheme::Esdirk32 => undertow_ode::ImplicitScheme::Esdirk32,
                schema::ImplicitScheme::Esdirk43 => undertow_ode::ImplicitScheme::Esdirk43,
            },
            ..ImplicitSettings::new(rtol, atol)
        }),
        schema::Solver::Rk4 { h } => Method::Rk4 { h },
        schema::Solver::SymplecticEuler { h } => Method::SymplecticEuler { h },
    };
    let span = Span {
        t0: 0.0,
        t_end: scene.duration,
        breakpoints: graph.breakpoints(),
        outputs: output_instants(scene.duration, scene.output.dt),
    };
    Ok(Simulation {
        name: scene.name.clone(),
        graph,
        method,
        span,
        nodes: scene.output.nodes,
        figures: scene.output.figures,
    })
}

/// Where a body's port is at t = 0 \[m\], world frame: the body publishes it from its initial
/// state, so that wave motion at t = 0 is included.
fn port_at_start(body: &mut undertow_body::Body, port: PortId) -> Vector3<f64> {
    use undertow_core::Component;
    let mut y = vec![0.0; body.state_len()];
    body.initial_state(&mut y);
    let mut ports = undertow_core::Ports::new(port.0 as usize + 1);
    body.publish(0.0, &y, &mut ports);
    ports.kin(port).p_w
}

/// Start position \[m\], world frame, of the point at `offset` \[m\] (body axes, FLU) of a body
/// as its scene entry places it (zyx Euler angles roll, pitch, yaw of body FLU in the world).
pub fn body_point_start(spec: &schema::BodySpec, offset: [f64; 3]) -> [f64; 3] {
    let [roll, pitch, yaw] = spec.pose.orientation;
    let r = nalgebra::Rotation3::from_euler_angles(roll, pitch, yaw);
    let p = v3(spec.pose.position) + r * v3(offset);
    [p.x, p.y, p.z]
}

/// 0, dt, 2 dt, ... and the end time itself (computed as k dt, not by summation).
pub fn output_instants(duration: f64, dt: f64) -> Vec<f64> {
    let n = (duration / dt * (1.0 + 1e-12)).floor() as usize;
    let mut out: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
    if let Some(&last) = out.last() {
        if duration - last > 1e-9 * dt {
            out.push(duration);
        } else {
            *out.last_mut().expect("non-empty") = duration;
        }
    }
    out
}

fn build_tether(
    t: &schema::Tether,
    ports: &HashMap<&str, (PortId, Vector3<f64>)>,
    env: &Env,
) -> Result<Tether, BuildError> {
    let err = |m: String| BuildError(format!("tether `{}`: {m}", t.name));
    let mount =
        |end: &schema::End, which: &str| -> Result<Option<(PortId, Vector3<f64>)>, BuildError> {
            match end {
                schema::End::Free => Ok(None),
                schema::End::Mount { at, .. } => ports
                    .get(at.as_str())
                    .copied()
                    .map(Some)
                    .ok_or_else(|| err(format!("{which}: `{at}` names no point"))),
            }
        };
    let (from, from_p) = mount(&t.from, "from")?
        .ok_or_else(|| err("from: Free: expected a Mount (the root must be attached)".into()))?;
    let to = mount(&t.to, "to")?;
    let model = match &t.model {
        schema::TetherModelSpec::Aceam {
            regulator,
            t0,
            t1,
            ends,
            slack,
        } => InternalModel::Aceam {
            regulator: match regulator {
                schema::Regulator::Exact => TRegulator::Exact,
                schema::Regulator::Axial => TRegulator::Axial,
            },
            t0: *t0,
            t1: *t1,
            ends: match ends {
                schema::Ends::Spring { k } => TEnds::Spring { k: *k },
                schema::Ends::Constraint => TEnds::Constraint,
            },
            slack: match slack {
                schema::Slack::Rope => TSlack::Rope,
                schema::Slack::Rod => TSlack::Rod,
            },
        },
        schema::TetherModelSpec::LumpedMass { stiffness, damping } => InternalModel::LumpedMass {
            stiffness: *stiffness,
            damping: *damping,
        },
    };
    let winch = t.winch.as_ref().map(tether_winch);
    let mut params = TetherParams {
        name: t.name.clone(),
        length: t.length,
        elements: t.elements,
        diameter: t.diameter,
        linear_density: t.linear_density,
        drag: DragCoefficients {
            normal: t.drag.normal,
            tangential: t.drag.tangential,
        },
        added_mass: match t.added_mass {
            schema::AddedMass::Isotropic(c) => TAddedMass::Isotropic(c),
            schema::AddedMass::PerDirection(normal, axial) => {
                TAddedMass::PerDirection { normal, axial }
            }
        },
        model,
        from,
        to: to.map_or(FarEnd::Free, |(id, _)| FarEnd::Port(id)),
        initial_positions: Vec::new(),
        initial_velocities: Vec::new(),
        winch,
    };
    let l_link = params.link_length();
    let released = t
        .winch
        .as_ref()
        .and_then(|w| w.initial_length)
        .unwrap_or(t.length);
    let vertices: Vec<Vector3<f64>> = match &t.initial_shape {
        schema::InitialShape::Polyline(v) => v.iter().map(|p| v3(*p)).collect(),
        schema::InitialShape::Straight => match to {
            Some((_, p)) => vec![from_p, p],
            None => vec![from_p, from_p - Vector3::new(0.0, 0.0, released)],
        },
    };
    // A tether partly on a drum: its coiled elements start behind the drum (for a drum at
    // `to`, laid from that end).
    let drum = params.winch.as_ref().map(TWinch::at);
    let positions = lay_tether(
        &vertices,
        l_link,
        t.elements,
        released,
        t.length - released,
        drum,
    )
    .map_err(|m| err(format!("initial_shape: {m}")))?;
    params.initial_positions = positions;
    Tether::new(params, env).map_err(|e| BuildError(e.to_string()))
}

/// The tether crate's winch for a scene's: its end, segments and acceleration limit.
pub(crate) fn tether_winch(w: &schema::Winch) -> TWinch {
    let at = match w.at {
        schema::WinchEnd::From => TWinchEnd::From,
        schema::WinchEnd::To => TWinchEnd::To,
    };
    let segments = w
        .segments
        .iter()
        .map(|s| TWinchSegment {
            from: s.from,
            until: s.until,
            rate: s.rate,
        })
        .collect();
    let drum = TWinch::new(at, segments, w.max_accel);
    match w.initial_length {
        Some(l0) => drum.with_initial_length(l0),
        None => drum,
    }
}
