//! Forces per source (`output: Output(forces: true)`, docs/outputs.md "Forces per source"), on
//! scenes as the CLI runs them: a body's sources sum to its mass matrix (rigid body and added
//! mass) times its acceleration; a tether's end force is the pull the body reports at that
//! mount; a moving tether's sources sum to its elements' mass times acceleration; a tether
//! started at its static equilibrium (in a current, and lying on a seabed) has sources that sum
//! to zero. Scenes without the flag write no such column.

use nalgebra::{Matrix3, Vector3};
use undertow_body::frames::{flu6_to_frd, frd6_to_flu};
use undertow_body::Vector6;
use undertow_ode::OdeSystem;
use undertow_sim::{Landing, Simulator};

fn scene_file(name: &str) -> String {
    let path = format!(
        "{}/../../assets/scenes/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path).unwrap()
}

/// A column triple (`_fx`, `_fy`, `_fz`) or its moment (`_mx`..) of `prefix` in a row.
fn vec3(columns: &[String], row: &[f64], prefix: &str, f: char) -> Vector3<f64> {
    let at = |a: char| {
        let name = format!("{prefix}_{f}{a}");
        row[columns
            .iter()
            .position(|c| *c == name)
            .unwrap_or_else(|| panic!("no column {name}"))]
    };
    Vector3::new(at('x'), at('y'), at('z'))
}

/// The simulator of a scene source with `output.forces` on, and the scene file.
fn simulator(src: &str) -> (Simulator, undertow_scene::SceneFile) {
    let file = undertow_scene::parse(src, "case.ron").unwrap_or_else(|e| panic!("{e}"));
    let sim = undertow_scene::build(&file).unwrap();
    (Simulator::new(sim.graph, sim.method).unwrap(), file)
}

fn with_forces(src: &str) -> String {
    let out = src.find("output: Output(").expect("an output line") + "output: Output(".len();
    format!("{}forces: true, {}", &src[..out], &src[out..])
}

/// The row at the simulator's (t, y) and dy/dt there.
fn row_and_rate(sim: &mut Simulator) -> (Vec<String>, Vec<f64>, Vec<f64>) {
    let (t, y) = (sim.t(), sim.y().to_vec());
    let row = sim.row().unwrap().to_vec();
    let g = sim.graph();
    let mut dydt = vec![0.0; y.len()];
    g.rhs(t, &y, &mut dydt).unwrap();
    (g.columns().to_vec(), row, dydt)
}

/// Index in the state of the entry `describe` calls `name`.
fn state_index(sim: &mut Simulator, name: &str) -> usize {
    let g = sim.graph();
    (0..g.dim())
        .find(|&i| g.describe(i) == name)
        .unwrap_or_else(|| panic!("no state entry {name}"))
}

#[test]
fn a_bodys_sources_sum_to_its_mass_times_acceleration_and_its_pull_is_the_tethers_end() {
    let (mut sim, file) = simulator(&with_forces(&scene_file("tethered_rov")));
    sim.advance_to_landing(7.3, Landing::Exact).unwrap();
    let (cols, row, dydt) = row_and_rate(&mut sim);
    let sources = [
        "thrust",
        "damping",
        "restoring",
        "coriolis",
        "current_inertia",
        "pull_umbilical",
    ];
    let mut sum = Vector6::zeros();
    let mut scale: f64 = 0.0;
    for s in sources {
        let f = vec3(&cols, &row, &format!("rov.{s}"), 'f');
        let m = vec3(&cols, &row, &format!("rov.{s}"), 'm');
        sum += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        scale = scale.max(f.norm());
        eprintln!("rov.{s}: force {:?} N, moment {:?} N m", f.data.0, m.data.0);
    }
    // M nu_dot in body FRD, to body FLU, to world axes
    let env = undertow_core::Env {
        gravity: file.gravity,
        water: None,
    };
    let body = undertow_body::spec::build_in(&file.bodies[0], &env).unwrap();
    let u = state_index(&mut sim, "body rov, u");
    let q0 = state_index(&mut sim, "body rov, qw");
    let nu_dot = Vector6::from_column_slice(&dydt[u..u + 6]);
    let m_nu_dot = frd6_to_flu(&(body.model().mass_matrix(true) * flu6_to_frd(&nu_dot)));
    let y = sim.y();
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        y[q0],
        y[q0 + 1],
        y[q0 + 2],
        y[q0 + 3],
    ));
    let r: Matrix3<f64> = q.to_rotation_matrix().into_inner();
    let f_expect = r * Vector3::new(m_nu_dot[0], m_nu_dot[1], m_nu_dot[2]);
    let m_expect = r * Vector3::new(m_nu_dot[3], m_nu_dot[4], m_nu_dot[5]);
    let ef = (Vector3::new(sum[0], sum[1], sum[2]) - f_expect).norm() / scale;
    let em = (Vector3::new(sum[3], sum[4], sum[5]) - m_expect).norm() / scale;
    eprintln!(
        "sum of sources {:?} vs M a {:?} {:?}: force off {ef:e}, moment off {em:e} of the \
         largest source ({scale:.3} N)",
        sum.data.0, f_expect.data.0, m_expect.data.0
    );
    assert!(ef < 1e-12 && em < 1e-12, "force {ef:e}, moment {em:e}");
    // the ROV is accelerating: the check is not 0 = 0
    assert!(f_expect.norm() > 1e-3 * scale, "M a = {f_expect:?}");
    // the tether's end at the ROV is the opposite of the pull the ROV reports
    let pull = vec3(&cols, &row, "rov.pull_umbilical", 'f');
    let end = vec3(&cols, &row, "umbilical.end_to", 'f');
    let force_to = Vector3::new(
        row[cols
            .iter()
            .position(|c| c == "umbilical.force_to_x")
            .unwrap()],
        row[cols
            .iter()
            .position(|c| c == "umbilical.force_to_y")
            .unwrap()],
        row[cols
            .iter()
            .position(|c| c == "umbilical.force_to_z")
            .unwrap()],
    );
    let e = (pull + end).norm() / pull.norm();
    eprintln!(
        "pull {:?} N, tether end {:?} N: off {e:e}",
        pull.data.0, end.data.0
    );
    assert!(e < 1e-14, "pull and end differ by {e:e}");
    assert!((pull - force_to).norm() < 1e-14 * pull.norm());
}

/// The sum over a tether's sources (forces on it, N, world) in a row.
fn tether_sum(cols: &[String], row: &[f64], tether: &str, sources: &[&str]) -> (Vector3<f64>, f64) {
    let mut sum = Vector3::zeros();
    let mut scale: f64 = 0.0;
    for s in sources {
        let f = vec3(cols, row, &format!("{tether}.{s}"), 'f');
        sum += f;
        scale = scale.max(f.norm());
        eprintln!("{tether}.{s}: {:?} N", f.data.0);
    }
    (sum, scale)
}

const SOURCES: [&str; 6] = [
    "weight",
    "buoyancy",
    "drag",
    "wave_inertia",
    "end_from",
    "end_to",
];

#[test]
fn a_moving_tethers_sources_sum_to_its_elements_mass_times_acceleration() {
    let (mut sim, file) = simulator(&with_forces(&scene_file("tethered_rov")));
    sim.advance_to_landing(7.3, Landing::Exact).unwrap();
    let (cols, row, dydt) = row_and_rate(&mut sim);
    let (sum, scale) = tether_sum(&cols, &row, "umbilical", &SOURCES);
    // element mass with added mass (one coefficient: isotropic), the link L / (N + 1)
    let tb = &file.tethers[0];
    let l_link = tb.length / (tb.elements + 1) as f64;
    let rho = file.water.as_ref().unwrap().density;
    let area = std::f64::consts::PI * tb.diameter * tb.diameter / 4.0;
    let mu = tb.linear_density * l_link + 1.0 * rho * area * l_link;
    let mut ma = Vector3::zeros();
    for i in 1..=tb.elements {
        let k = state_index(&mut sim, &format!("tether umbilical, element {i}, vx"));
        ma += mu * Vector3::new(dydt[k], dydt[k + 1], dydt[k + 2]);
    }
    let e = (sum - ma).norm() / scale;
    eprintln!(
        "umbilical: sources {:?} vs sum mu a {:?}: off {e:e}",
        sum.data.0, ma.data.0
    );
    assert!(e < 1e-12, "off by {e:e} of the largest source");
    assert!(ma.norm() > 1e-3 * scale, "the tether accelerates: {ma:?}");
}

/// A line between two points started at `Equilibrium`: 150 m hanging in a current, or 60 m
/// lying on a flat seabed 22 m deep in still water (the grounded catenary of tests/seabed.rs,
/// 2 m deeper, clear of the free surface that the static solve does not know).
const STATIC: &str = r#"Scene(
    name: "static",
    duration: 1.0,
    gravity: 9.81,
    water: Some(Water(density: 1024.0, current: CURRENT)),
    solver: Dopri5(rtol: 1e-6, atol: 1e-8),
    output: Output(dt: 0.5),
    points: [
        Point(name: "anchor", motion: Fixed((0.0, 0.0, BOTTOM))),
        Point(name: "top", motion: Fixed((SPAN, 0.0, TOP))),
    ],
    tethers: [
        Tether(
            name: "line",
            from: Mount(at: "anchor"),
            to: Mount(at: "top"),
            length: LENGTH,
            elements: ELEMENTS,
            diameter: 0.03,
            linear_density: 2.0,
            drag: Drag(normal: 1.2, tangential: 0.01, lateral: 0.0),
            added_mass: 1.0,
            model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),
            initial_shape: Equilibrium,
            winch: None,
        ),
    ],
    SEABED
)"#;

#[test]
fn a_tether_at_static_equilibrium_has_sources_that_sum_to_zero() {
    // the laid element's centre where its wet weight rests on the contact spring
    let wet = (2.0 - 1024.0 * std::f64::consts::PI * 0.03 * 0.03 / 4.0) * 9.81;
    let rest = format!("{:?}", -22.0 + 0.015 - wet / (3.0e6 * 0.03));
    let hanging = [
        ("CURRENT", "Uniform((0.3, 0.1, 0.0))"),
        ("BOTTOM", "-60.0"),
        ("SPAN", "90.0"),
        ("TOP", "-10.0"),
        ("LENGTH", "150.0"),
        ("ELEMENTS", "149"),
        ("SEABED", ""),
    ];
    let lying = [
        ("CURRENT", "Uniform((0.0, 0.0, 0.0))"),
        ("BOTTOM", rest.as_str()),
        ("SPAN", "50.0"),
        ("TOP", "-2.0"),
        ("LENGTH", "60.0"),
        ("ELEMENTS", "239"),
        (
            "SEABED",
            "seabed: Some(Flat(depth: 22.0)),\n    contact: Contact(),",
        ),
    ];
    let with_contact = [
        "weight",
        "buoyancy",
        "drag",
        "wave_inertia",
        "contact",
        "end_from",
        "end_to",
    ];
    let cases = [
        ("hanging in a current", &hanging, &SOURCES[..]),
        ("lying on a seabed", &lying, &with_contact[..]),
    ];
    for (what, values, sources) in cases {
        let src = values
            .iter()
            .fold(STATIC.to_string(), |s, (k, v)| s.replace(k, v));
        let (mut sim, _) = simulator(&with_forces(&src));
        let (cols, row, _) = row_and_rate(&mut sim);
        let (sum, _) = tether_sum(&cols, &row, "line", sources);
        let weight =
            vec3(&cols, &row, "line.weight", 'f') + vec3(&cols, &row, "line.buoyancy", 'f');
        let e = sum.norm() / weight.norm();
        eprintln!(
            "{what}: sum of sources {:?} N, {e:e} of the wet weight",
            sum.data.0
        );
        assert!(
            e < 1e-9,
            "{what}: sources sum to {sum:?} N ({e:e} of the wet weight)"
        );
    }
}

#[test]
fn a_scene_without_the_flag_writes_no_force_column() {
    let (mut sim, _) = simulator(&scene_file("tethered_rov"));
    let (mut with, _) = simulator(&with_forces(&scene_file("tethered_rov")));
    let (plain, forces) = (
        sim.graph().columns().to_vec(),
        with.graph().columns().to_vec(),
    );
    assert!(!plain.iter().any(|c| c.ends_with("_fx")));
    // the flag appends columns and changes none of the others
    assert_eq!(forces[..plain.len()], plain[..]);
    // the ROV's six sources (force and moment), the tether's six sources (force) and its two
    // ends with their share of the line (force and tension at each)
    assert_eq!(forces.len() - plain.len(), 6 * 6 + 6 * 3 + 2 * 4);
}
