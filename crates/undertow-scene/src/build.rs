//! From a validated scene file to a runnable simulation: the environment, the graph of points
//! and tethers, the integrator and the output instants.

use std::collections::HashMap;

use nalgebra::Vector3;
use undertow_core::{Env, PortId};
use undertow_graph::{BuildError, Builder, Graph};
use undertow_ode::{Dopri5Settings, ImplicitSettings, Method, Span};
use undertow_tether::spec::SpecError;
use undertow_tether::Tether;

use crate::limits::{excesses, Limits};
use crate::schema::{self, SceneFile};

/// A build-stage failure with the path of the field that caused it (placed in the source by
/// [`crate::load_simulation`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: expected {expected}")]
pub struct BuildFailure {
    /// Path of the field, e.g. `tethers[0].initial_shape`.
    pub field: String,
    /// The field's value, when it is known here (else the source's text is shown).
    pub value: Option<String>,
    /// What went wrong, phrased as what was expected.
    pub expected: String,
}

fn at(field: impl Into<String>, expected: impl std::fmt::Display) -> BuildFailure {
    BuildFailure {
        field: field.into(),
        value: None,
        expected: expected.to_string(),
    }
}

/// What a run needs: the frozen graph, the scheme, the time span and what to write.
pub struct Simulation {
    /// The scene's name.
    pub name: String,
    /// The assembled scene.
    pub graph: Graph,
    /// The integrator and its settings.
    pub method: Method,
    /// For `solver: Auto`: what it chose and why (written into `summary.json`); `None` for a
    /// scene that names its solver.
    pub solver_choice: Option<String>,
    /// Start and end time, breakpoints, output instants \[s\].
    pub span: Span,
    /// Write every tether node at every output instant (nodes.csv).
    pub nodes: bool,
    /// Which figures the run draws (`output.figures`).
    pub figures: schema::Figures,
    /// The seabed and obstacles every tether and body touches, `None` when the scene has
    /// neither (kept here for outputs that draw them).
    pub terrain: Option<std::sync::Arc<undertow_ocean::Terrain>>,
    /// The controllers (ids checked against the scene's tables; built by `undertow-control`).
    pub controllers: Vec<crate::controllers::ControllerSetup>,
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// Builds the simulation of a scene that [`crate::validate`] accepted, with the default
/// [`Limits`].
pub fn build(scene: &SceneFile) -> Result<Simulation, BuildFailure> {
    build_with(scene, &Limits::default(), false)
}

/// Builds the simulation of a scene that [`crate::validate`] accepted; first refuses any
/// resource over `limits` (`nodes`: `nodes.csv` is written even if the scene does not ask).
/// Errors name the field that caused them.
pub fn build_with(
    scene: &SceneFile,
    limits: &Limits,
    nodes: bool,
) -> Result<Simulation, BuildFailure> {
    let nodes = nodes || scene.output.nodes || scene.output.figures.any();
    if let Some(e) = excesses(scene, limits, nodes).into_iter().next() {
        return Err(BuildFailure {
            field: e.field.clone(),
            value: Some(e.value.clone()),
            expected: e.expected(),
        });
    }
    let (graph, terrain) = assemble(scene)?;
    crate::controllers::check_ids(scene, &graph)?;
    let mut solver_choice = None;
    let method = match scene.solver {
        schema::Solver::Auto { rtol, atol, h_max } => {
            // a second build for the stiffness probe: the run's graph sees no evaluation
            let (mut probe, _) = assemble(scene)?;
            let (implicit, why) = crate::auto::choose(scene, &graph, &mut probe);
            solver_choice = Some(why);
            let h_max = h_max.unwrap_or(f64::INFINITY);
            if implicit {
                Method::Implicit(ImplicitSettings {
                    h_max,
                    ..ImplicitSettings::new(rtol, atol)
                })
            } else {
                Method::Dopri5(Dopri5Settings {
                    h_max,
                    ..Dopri5Settings::new(rtol, atol)
                })
            }
        }
        schema::Solver::Dopri5 { rtol, atol, h_max } => Method::Dopri5(Dopri5Settings {
            h_max: h_max.unwrap_or(f64::INFINITY),
            ..Dopri5Settings::new(rtol, atol)
        }),
        schema::Solver::Implicit {
            rtol,
            atol,
            h_max,
            scheme,
            newton,
        } => Method::Implicit(ImplicitSettings {
            h_max: h_max.unwrap_or(f64::INFINITY),
            scheme,
            newton,
            ..ImplicitSettings::new(rtol, atol)
        }),
        schema::Solver::Rk4 { h } => Method::Rk4 { h },
        schema::Solver::SymplecticEuler { h } => Method::SymplecticEuler { h },
    };
    let mut graph = graph;
    graph.set_force_outputs(scene.output.forces);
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
        solver_choice,
        span,
        nodes: scene.output.nodes,
        figures: scene.output.figures,
        terrain,
        controllers: crate::controllers::setups(scene),
    })
}

/// The terrain a scene's tethers and bodies touch, if any.
type SharedTerrain = Option<std::sync::Arc<undertow_ocean::Terrain>>;

/// The scene's graph (points, bodies, tethers) and its terrain.
fn assemble(scene: &SceneFile) -> Result<(Graph, SharedTerrain), BuildFailure> {
    let water = scene.water.as_ref().map(schema::Water::medium);
    let env = Env {
        gravity: scene.gravity,
        water,
    };
    let sea = crate::sea::sea(scene).map_err(|e| at("water.waves", e))?;
    let mut b = Builder::new(env.clone());
    // points: name -> (port, start position)
    let mut ports: HashMap<&str, (PortId, Vector3<f64>)> = HashMap::new();
    let mut bodies = Vec::with_capacity(scene.bodies.len());
    for (i, spec) in scene.bodies.iter().enumerate() {
        let body = undertow_body::spec::build_in(spec, &env).map_err(|e| match e {
            undertow_body::BodyError::Spec { field, message, .. } => {
                at(format!("bodies[{i}].{field}"), message)
            }
            other => at(
                format!("bodies[{i}]"),
                format!("a body the model accepts: {other}"),
            ),
        })?;
        let mut body = body;
        if let Some(sea) = &sea {
            undertow_body::spec::set_sea(spec, &mut body, sea).map_err(|e| {
                at(
                    format!("bodies[{i}].waves"),
                    format!("a body the model accepts: {e}"),
                )
            })?;
        }
        bodies.push((spec, body));
    }
    let added = |field: String| move |e: BuildError| at(field, format!("a unique name: {e}"));
    for (i, p) in scene.points.iter().enumerate() {
        let port = b.new_port();
        ports.insert(&p.name, (port, p.motion.start()));
        b.add(Box::new(p.point(port)))
            .map_err(added(format!("points[{i}].name")))?;
    }
    // before the tethers: a tether started at `Equilibrium` rests on it
    let terrain = crate::terrain::terrain(scene).map_err(|e| {
        at(
            "seabed",
            format!("a seabed and obstacles the model accepts: {e}"),
        )
    })?;
    let law = scene.contact;
    let contact = terrain.as_deref().map(|t| (t, &law));
    let free_surface = scene.water.as_ref().is_none_or(|w| w.free_surface);
    // tether ends on bodies get a port of their own at their offset
    let mut tethers = Vec::with_capacity(scene.tethers.len());
    for (i, t) in scene.tethers.iter().enumerate() {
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
        tethers.push(
            build_tether(t, &end_ports, &env, contact, free_surface, scene.duration)
                .map_err(|e| at(format!("tethers[{i}]{}", e.field), e.expected))?,
        );
    }
    if let Some(sea) = &sea {
        for t in &mut tethers {
            t.set_waves(sea.clone());
        }
    }
    if scene.water.as_ref().is_some_and(|w| !w.free_surface) {
        for t in &mut tethers {
            t.without_free_surface();
        }
    }
    if let Some(terrain) = &terrain {
        for t in &mut tethers {
            t.set_contact(terrain.clone(), &law);
        }
        for (spec, body) in bodies
            .iter_mut()
            .filter(|(s, _)| !s.contact_points.is_empty())
        {
            body.set_contact(terrain.clone(), &law, &spec.contact_points);
        }
    }
    for (i, (_, body)) in bodies.into_iter().enumerate() {
        b.add(Box::new(body))
            .map_err(added(format!("bodies[{i}].name")))?;
    }
    for (i, t) in tethers.into_iter().enumerate() {
        b.add(Box::new(t))
            .map_err(added(format!("tethers[{i}].name")))?;
    }
    Ok((b.finish(), terrain))
}

/// Where a body's port is at t = 0 \[m\], world frame: the body publishes it from its initial
/// state, so that wave motion at t = 0 is included.
pub fn port_at_start(body: &mut undertow_body::Body, port: PortId) -> Vector3<f64> {
    use undertow_core::Component;
    let mut y = vec![0.0; body.state_len()];
    body.initial_state(&mut y);
    let mut ports = undertow_core::Ports::new(port.0 as usize + 1);
    // positions do not depend on the medium: vacuum will do
    let vacuum = undertow_core::Env {
        gravity: 0.0,
        water: None,
    };
    body.publish(0.0, &vacuum, &y, &mut ports);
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

/// 0, dt, 2 dt, ... and the end time itself (computed as k dt, not by summation). Allocates
/// [`crate::limits::output_rows`] instants: [`build_with`] checks them against the limit first.
pub fn output_instants(duration: f64, dt: f64) -> Vec<f64> {
    let n = crate::limits::last_output_multiple(duration, dt) as usize;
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

/// The tether of a scene entry, its mounts' names resolved to `ports`.
fn build_tether(
    t: &schema::TetherSpec,
    ports: &HashMap<&str, (PortId, Vector3<f64>)>,
    env: &Env,
    contact: Option<(&undertow_ocean::Terrain, &undertow_ocean::ContactLaw)>,
    free_surface: bool,
    duration: f64,
) -> Result<Tether, SpecError> {
    let mount = |end: &schema::End, field: &'static str| match end {
        schema::End::Free => Ok(None),
        schema::End::Mount { at, .. } => {
            ports
                .get(at.as_str())
                .copied()
                .map(Some)
                .ok_or_else(|| SpecError {
                    field,
                    expected: format!("the name of a point or body (`{at}` names none)"),
                })
        }
    };
    let from = mount(&t.from, ".from.at")?.ok_or_else(|| SpecError {
        field: ".from",
        expected: "a Mount (the root must be attached)".to_string(),
    })?;
    let to = mount(&t.to, ".to.at")?;
    let params = t.params(from, to, env, contact, free_surface, duration)?;
    Tether::new(params, env).map_err(|e| SpecError {
        field: "",
        expected: format!("a tether the model accepts: {e}"),
    })
}
