//! The two-link complex of `assets/scenes/vessel_cage_rov.ron` built in Rust with the library's
//! types instead of a scene file: the supply vessel heaving in a regular head sea, a cage on a
//! 100 m lift umbilical, a BlueROV2 Heavy on a 30 m excursion tether from the cage, a 0.3 m/s
//! current. Bodies are given by the body crate's configuration structs (body axes FLU, as in
//! docs/bodies.md), tethers by `TetherParams`, the graph by its `Builder`.
//!
//! `cargo run --release --example two_link -- [--duration SECONDS]` runs it with spring ends
//! (as the scene file) and with constraint ends (as `vessel_cage_rov_constraint.ron`), prints the
//! tensions at the four mounts every 60 s and each run's wall time and real-time factor (the
//! benchmark of docs/performance.md, default 600 s); `tests/complex_invariants.rs` checks that
//! the spring-ended build gives the scene file's time series bit for bit.

use anyhow::{anyhow, Result};
use nalgebra::Vector3;
use undertow::body::spec::{
    build_in, BodySpec, CommandSpec, CustomModelSpec, ForceStepSpec, InertiaSpec, MatrixSpec,
    ModelSpec, PoseSpec, RestoringSpec, WavesSpec,
};
use undertow::core::{Current, Water};
use undertow::core::{Env, PortId};
use undertow::graph::{Builder, Graph, Recorder};
use undertow::ode::{Dopri5Settings, Flow, Method, Span};
use undertow::scene::{build::port_at_start, output_instants, Figures, Simulation};
use undertow::tether::{
    lay_along_polyline_behind, DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack,
    Tether, TetherParams,
};

/// A body entry with defaults for what the two-link scene leaves out.
fn body(name: &str, model: ModelSpec, position: [f64; 3]) -> BodySpec {
    BodySpec {
        name: name.into(),
        model,
        pose: PoseSpec {
            position,
            orientation: [0.0; 3],
        },
        velocity: Default::default(),
        command: CommandSpec::None,
        waves: None,
        contact_points: Vec::new(),
        dimensions: None,
    }
}

/// An ACEAM tether (exact regulator, T0 = 0.1 s, T1 = 0.025 s, end links `ends`) laid along
/// `vertices` [m], world frame.
#[allow(clippy::too_many_arguments)]
fn tether(
    name: &str,
    (from, to): (PortId, PortId),
    length: f64,
    elements: usize,
    (diameter, linear_density): (f64, f64),
    tangential_drag: f64,
    ends: Ends,
    vertices: &[Vector3<f64>],
    env: &Env,
) -> Result<Tether> {
    let mut params = TetherParams {
        name: name.into(),
        length,
        elements,
        diameter,
        linear_density,
        drag: DragCoefficients {
            normal: 1.2,
            tangential: tangential_drag,
        },
        added_mass: 1.0.into(),
        model: InternalModel::Aceam {
            regulator: Regulator::Exact,
            t0: 0.1,
            t1: 0.025,
            ends,
            slack: Slack::Rod,
        },
        from,
        to: FarEnd::Port(to),
        initial_positions: Vec::new(),
        initial_velocities: Vec::new(),
        winch: None,
    };
    params.initial_positions =
        lay_along_polyline_behind(vertices, params.link_length(), elements, 0.0)
            .map_err(|m| anyhow!("{name}: {m}"))?;
    Tether::new(params, env).map_err(|e| anyhow!("{e}"))
}

/// The two-link complex over `duration` [s], written every 0.1 s; end links held by the
/// proportional law (lift k = 1e6 N, excursion k = 1e4 N) or, with `constraint_ends`, regulated
/// like the others.
pub fn two_link(duration: f64, constraint_ends: bool) -> Result<Simulation> {
    let ends = |k: f64| {
        if constraint_ends {
            Ends::Constraint
        } else {
            Ends::Spring { k }
        }
    };
    let env = Env {
        gravity: 9.81,
        water: Some(Water {
            density: 1025.0,
            current: Current::Uniform(Vector3::new(-0.3, 0.0, 0.0)),
        }),
    };
    let mut vessel = body("vessel", ModelSpec::Preset("supply".into()), [0.0; 3]);
    // phase: heave zero at t = 0 (the RAO phase is 3.1024 rad), so that the lift starts at its
    // length
    vessel.waves = Some(WavesSpec::Regular {
        amplitude: 1.0,
        omega: 0.6,
        direction: std::f64::consts::PI,
        phase: -1.5316,
    });
    let cage_model = CustomModelSpec {
        mass: 800.0,
        center_of_gravity: [0.0, 0.0, -0.3],
        inertia: InertiaSpec::Diagonal([300.0, 300.0, 200.0]),
        added_mass: MatrixSpec::Diagonal([600.0, 600.0, 900.0, 100.0, 100.0, 50.0]),
        linear_damping: MatrixSpec::Diagonal([200.0, 200.0, 300.0, 100.0, 100.0, 100.0]),
        quadratic_damping: MatrixSpec::Diagonal([800.0, 800.0, 1200.0, 300.0, 300.0, 300.0]),
        restoring: RestoringSpec::Submerged {
            volume: 0.4,
            center_of_buoyancy: [0.0, 0.0, 0.2],
        },
        coriolis: Default::default(),
        dofs: [true; 6],
        thrusters: Vec::new(),
    };
    let mut cage = body(
        "cage",
        ModelSpec::Custom(Box::new(cage_model)),
        [0.0, 0.0, -100.5],
    );
    cage.dimensions = Some([1.2, 1.2, 1.0]);
    let mut rov = body(
        "rov",
        ModelSpec::Preset("bluerov2_heavy".into()),
        [-0.2, 0.0, -121.2],
    );
    rov.command = CommandSpec::Force(vec![ForceStepSpec {
        t: 0.0,
        force: [-30.0, 0.0, -5.0],
        moment: [0.0; 3],
    }]);
    let mut b = Builder::new(env.clone());
    let mut bodies = Vec::new();
    for spec in [&vessel, &cage, &rov] {
        bodies.push(build_in(spec, &env).map_err(|e| anyhow!("{}: {e}", spec.name))?);
    }
    // one port per tether end, at its offset in the body's axes (FLU)
    let port = |b: &mut Builder, body: &mut undertow::body::Body, offset: [f64; 3]| {
        let id = b.new_port();
        body.add_port(Vector3::from(offset), id);
        (id, port_at_start(body, id))
    };
    let (lift_top, lift_top_p) = port(&mut b, &mut bodies[0], [0.0; 3]);
    let (lift_bottom, lift_bottom_p) = port(&mut b, &mut bodies[1], [0.0, 0.0, 0.5]);
    let lift = tether(
        "lift",
        (lift_top, lift_bottom),
        100.0,
        49,
        (0.03, 1.5),
        0.02,
        ends(1.0e6),
        &[lift_top_p, lift_bottom_p],
        &env,
    )?;
    let (exc_top, _) = port(&mut b, &mut bodies[1], [0.0, 0.0, -0.5]);
    let (exc_rov, _) = port(&mut b, &mut bodies[2], [0.2, 0.0, 0.2]);
    let excursion = tether(
        "excursion",
        (exc_top, exc_rov),
        30.0,
        29,
        (0.008, 0.0515),
        0.01,
        ends(1.0e4),
        &[
            Vector3::new(0.0, 0.0, -101.0),
            Vector3::new(-11.18034, 0.0, -111.0),
            Vector3::new(0.0, 0.0, -121.0),
        ],
        &env,
    )?;
    for body in bodies {
        b.add(Box::new(body)).map_err(|e| anyhow!("{e}"))?;
    }
    b.add(Box::new(lift)).map_err(|e| anyhow!("{e}"))?;
    b.add(Box::new(excursion)).map_err(|e| anyhow!("{e}"))?;
    let graph = b.finish();
    let span = Span {
        t0: 0.0,
        t_end: duration,
        breakpoints: graph.breakpoints(),
        outputs: output_instants(duration, 0.1),
    };
    Ok(Simulation {
        name: if constraint_ends {
            "vessel-cage-rov-constraint"
        } else {
            "vessel-cage-rov"
        }
        .into(),
        graph,
        method: Method::Dopri5(Dopri5Settings::new(1e-4, 1e-6)),
        solver_choice: None,
        span,
        nodes: true,
        figures: Figures::Complex,
        terrain: None,
        controllers: Vec::new(),
    })
}

/// Prints the mount tensions every 60 s.
struct EveryMinute(Vec<usize>);

impl Recorder for EveryMinute {
    fn row(&mut self, graph: &mut Graph, t: f64, _y: &[f64], row: &[f64]) -> Flow {
        if self.0.is_empty() {
            let names = graph.columns();
            self.0 = (0..names.len())
                .filter(|&i| names[i].contains(".tension_"))
                .collect();
            let head: Vec<&str> = self.0.iter().map(|&i| names[i].as_str()).collect();
            println!("t [s]  {}  [N]", head.join("  "));
        }
        if (t / 60.0 - (t / 60.0).round()).abs() < 1e-9 {
            let v: Vec<String> = self.0.iter().map(|&i| format!("{:.1}", row[i])).collect();
            println!("{t:5.1}  {}", v.join("  "));
        }
        Flow::Continue
    }
}

/// CPU time of this process \[s\] (user + system, Linux `/proc/self/stat`, 100 ticks per second),
/// or `None` elsewhere: on a loaded machine it measures the run where wall time cannot.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // fields after the command name (which may hold spaces) in parentheses
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

#[allow(dead_code)] // the test includes this file for `two_link` alone
fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let mut duration = 600.0;
    while let Some(a) = args.next() {
        match (a.as_str(), args.next()) {
            ("--duration", Some(v)) => {
                duration = v
                    .parse()
                    .map_err(|_| anyhow!("--duration {v}: expected seconds"))?
            }
            _ => return Err(anyhow!("usage: two_link [--duration SECONDS]")),
        }
    }
    for constraint_ends in [false, true] {
        let mut sim = two_link(duration, constraint_ends)?;
        println!("{}:", sim.name);
        let mut y = sim.graph.initial_state();
        let start = std::time::Instant::now();
        let cpu0 = cpu_seconds();
        let stats = undertow::graph::run(
            &mut sim.graph,
            &sim.method,
            &sim.span,
            &mut y,
            &mut EveryMinute(Vec::new()),
        )
        .map_err(|f| anyhow!("{f}"))?;
        let wall = start.elapsed().as_secs_f64();
        let cpu = cpu_seconds().zip(cpu0).map(|(a, b)| a - b);
        println!(
            "  {} steps ({} rejected), {} RHS evaluations, {wall:.3} s wall (integration and \
             the recorder): real-time factor {:.0} by wall time, {} by CPU time",
            stats.accepted,
            stats.rejected,
            stats.rhs_evals,
            duration / wall,
            cpu.map_or("n/a".to_string(), |c| format!(
                "{:.0} ({c:.2} s)",
                duration / c.max(0.01)
            ))
        );
    }
    Ok(())
}
