//! The contract file and every scene in `assets/scenes/` load, with the values they write.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use undertow_scene::*;

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/scenes")
}

fn load_scene(file: &str) -> SceneFile {
    let path = scenes_dir().join(file);
    load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn spec_file_loads_with_every_value_as_written() {
    let s = load_scene("spec_paper_5_1.ron");
    assert_eq!(s.name, "paper-5.1");
    assert_eq!((s.duration, s.gravity), (70.0, 9.81));
    let water = s.water.as_ref().unwrap();
    assert_eq!(water.density, 1024.0);
    assert_eq!(
        water.current,
        Current::Uniform(Vector3::new(-1.0, 0.0, 0.0))
    );
    assert_eq!(
        s.solver,
        Solver::Dopri5 {
            rtol: 1e-3,
            atol: 1e-6,
            h_max: None
        }
    );
    assert_eq!(
        s.output,
        Output {
            dt: 0.1,
            nodes: false,
            figures: Figures::Complex,
            forces: false,
        }
    );
    assert!(s.bodies.is_empty());
    assert_eq!(s.points.len(), 2);
    assert_eq!(s.points[0].motion, MotionSpec::Fixed(Vector3::zeros()));
    let MotionSpec::Piecewise {
        start,
        segments,
        ramp: None,
    } = &s.points[1].motion
    else {
        panic!("fast end should be Piecewise");
    };
    assert_eq!(*start, Vector3::new(0.0, 0.0, -50.0));
    let untils: Vec<f64> = segments.iter().map(|g| g.until).collect();
    assert_eq!(untils, [10.0, 35.0, 45.0, 70.0]);
    assert_eq!(segments[3].velocity, Vector3::new(1.0, 0.0, 0.0));

    let t = &s.tethers[0];
    assert_eq!(t.name, "umbilical");
    assert_eq!(
        t.from,
        End::Mount {
            at: "root".into(),
            offset: None
        }
    );
    assert_eq!(
        t.to,
        End::Mount {
            at: "fast".into(),
            offset: None
        }
    );
    assert_eq!((t.length, t.elements), (100.0, 101));
    assert_eq!((t.diameter, t.linear_density), (0.01, 0.08042477));
    assert_eq!(
        t.drag,
        Drag {
            normal: 1.0,
            tangential: 0.1,
            lateral: 0.0
        }
    );
    assert_eq!(t.added_mass, AddedMass::Isotropic(1.0));
    assert_eq!(
        t.model,
        TetherModelSpec::Aceam {
            regulator: Regulator::Exact,
            t0: 0.1,
            t1: 0.025,
            ends: Ends::Spring { k: 10000.0 },
            slack: Slack::Rod,
        }
    );
    assert_eq!(
        t.initial_shape,
        InitialShape::Polyline(vec![
            [0.0, 0.0, 0.0],
            [-43.30127, 0.0, -25.0],
            [0.0, 0.0, -50.0]
        ])
    );
    assert!(t.winch.is_none());
}

#[test]
fn spec_linear_density_is_the_displaced_water() {
    // Zero buoyancy (paper): rho * pi d^2 / 4 = 1024 * pi * 1e-4 / 4 kg/m.
    let s = load_scene("spec_paper_5_1.ron");
    let rho_a = 1024.0 * std::f64::consts::PI * 0.01_f64.powi(2) / 4.0;
    assert!((s.tethers[0].linear_density - rho_a).abs() < 1e-8);
}

#[test]
fn every_scene_in_assets_loads() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(scenes_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let scene = load(&path).unwrap_or_else(|e| panic!("{e}"));
            names.push(scene.name);
        }
    }
    names.sort();
    for expected in [
        "paper-5.1",
        "paper-5.1-axial",
        "paper-5.1-constraint",
        "paper-5.1-lms",
        "paper-5.2",
    ] {
        assert!(
            names.iter().any(|n| n == expected),
            "{expected} not in {names:?}"
        );
    }
}

/// Everything but the name, the model, the winch and the output flags; and `a`, a paper
/// scene, has no free surface (`water.free_surface: false`, the paper's wholly submerged
/// tether), where the pinned contract file `b` keeps the default (its 101 elements never reach
/// z = 0: the same outputs either way, docs/paper_reproduction.md).
fn same_physics(a: &SceneFile, b: &SceneFile) {
    assert_eq!(a.water.as_ref().map(|w| w.free_surface), Some(false));
    let with_surface = |s: &SceneFile| {
        s.water.clone().map(|mut w| {
            w.free_surface = true;
            w
        })
    };
    assert_eq!(with_surface(a), b.water);
    assert_eq!(
        (a.duration, a.gravity, &a.solver, &a.points),
        (b.duration, b.gravity, &b.solver, &b.points)
    );
    let (ta, tb) = (&a.tethers[0], &b.tethers[0]);
    assert_eq!(
        (&ta.from, &ta.to, ta.length, ta.elements, &ta.initial_shape),
        (&tb.from, &tb.to, tb.length, tb.elements, &tb.initial_shape)
    );
    assert_eq!(
        (ta.diameter, ta.linear_density, &ta.drag, ta.added_mass),
        (tb.diameter, tb.linear_density, &tb.drag, tb.added_mass)
    );
}

#[test]
fn paper_variants_differ_from_the_spec_only_where_named() {
    let spec = load_scene("spec_paper_5_1.ron");
    let all_outputs = Output {
        dt: 0.1,
        nodes: true,
        figures: Figures::Paper {
            figure: 5,
            bound: Some(0.0003),
        },
        forces: false,
    };
    let cases = [
        (
            "paper_5_1.ron",
            "paper-5.1",
            Regulator::Exact,
            Some(10000.0),
        ),
        (
            "paper_5_1_axial.ron",
            "paper-5.1-axial",
            Regulator::Axial,
            Some(10000.0),
        ),
        (
            "paper_5_1_constraint.ron",
            "paper-5.1-constraint",
            Regulator::Exact,
            None,
        ),
    ];
    for (file, name, regulator, k) in cases {
        let s = load_scene(file);
        assert_eq!(s.name, name);
        assert_eq!(s.output, all_outputs);
        same_physics(&s, &spec);
        let ends = match k {
            Some(k) => Ends::Spring { k },
            None => Ends::Constraint,
        };
        assert_eq!(
            s.tethers[0].model,
            TetherModelSpec::Aceam {
                regulator,
                t0: 0.1,
                t1: 0.025,
                ends,
                slack: Slack::Rod
            },
            "{file}"
        );
        assert!(s.tethers[0].winch.is_none());
    }
    let lms = load_scene("paper_5_1_lms.ron");
    assert_eq!(
        (lms.name.as_str(), &lms.output),
        ("paper-5.1-lms", &all_outputs)
    );
    same_physics(&lms, &spec);
    assert_eq!(
        lms.tethers[0].model,
        TetherModelSpec::LumpedMass {
            stiffness: 4.0e5,
            damping: 0.0
        }
    );
}

#[test]
fn paper_5_2_winch_hauls_in_to_87_5_m_and_pays_back_out_to_100_m() {
    let s = load_scene("paper_5_2.ron");
    assert_eq!(s.name, "paper-5.2");
    same_physics(&s, &load_scene("spec_paper_5_1.ron"));
    let t = &s.tethers[0];
    let w = t.winch.as_ref().unwrap();
    assert_eq!(w.at, WinchEnd::From);
    assert_eq!(
        (w.min_length, w.max_length, w.max_rate, w.max_accel),
        (None, None, None, None)
    );
    // The drum the simulator runs (rates switching instantly: no acceleration limit here).
    let drum = w.drum(s.duration);
    let l = |time: f64| drum.paid_out(t.length, time);
    assert_eq!(
        [l(0.0), l(10.0), l(35.0), l(45.0), l(70.0)],
        [100.0, 100.0, 87.5, 87.5, 100.0]
    );
    assert_eq!(l(20.0), 95.0);
    assert_eq!(
        [
            drum.rate(5.0),
            drum.rate(20.0),
            drum.rate(40.0),
            drum.rate(50.0)
        ],
        [0.0, -0.5, 0.0, 0.5]
    );
}

#[test]
fn fast_end_follows_the_paper_path() {
    // Paper 5.1: (0,0,-50) until 10 s, up 1 m/s to (0,0,-25) at 35 s, still, then +x to (25,0,-25).
    let s = load_scene("spec_paper_5_1.ron");
    // The motion the simulator runs.
    let m = s.points[1].motion.motion();
    let position_at = |t: f64| <[f64; 3]>::from(m.at(t).0);
    let velocity_at = |t: f64| <[f64; 3]>::from(m.at(t).1);
    assert_eq!(position_at(10.0), [0.0, 0.0, -50.0]);
    assert_eq!(position_at(22.5), [0.0, 0.0, -37.5]);
    assert_eq!(position_at(35.0), [0.0, 0.0, -25.0]);
    assert_eq!(position_at(45.0), [0.0, 0.0, -25.0]);
    assert_eq!(position_at(70.0), [25.0, 0.0, -25.0]);
    assert_eq!(position_at(100.0), [25.0, 0.0, -25.0]);
    assert_eq!(velocity_at(20.0), [0.0, 0.0, 1.0]);
    assert_eq!(velocity_at(50.0), [1.0, 0.0, 0.0]);
    assert_eq!(velocity_at(80.0), [0.0, 0.0, 0.0]);
}

#[test]
fn optional_fields_and_other_variants_load() {
    let source = r#"Scene(
        name: "variants", duration: 1.0, gravity: 0.0, water: None,
        solver: Rk4(h: 0.001),
        output: Output(dt: 0.5),
        points: [Point(name: "top", motion: Fixed((0.0, 0.0, 0.0)))],
        tethers: [Tether(
            name: "chain", from: Mount(at: "top"), to: Free,
            length: 10.0, elements: 10, diameter: 0.02, linear_density: 1.0,
            drag: Drag(normal: 1.2, tangential: 0.0), added_mass: (1.0, 0.0),
            model: Aceam(regulator: Axial, t0: 0.1, t1: 0.025, ends: Constraint, slack: Rod),
            initial_shape: Straight,
            winch: Some(Winch(at: From, segments: [(from: 0.0, until: 1.0, rate: -0.5)],
                              max_length: Some(12.0), max_rate: Some(1.0), max_accel: Some(2.0))),
        )],
    )"#;
    let s = parse(source, "variants.ron").unwrap_or_else(|e| panic!("{e}"));
    assert!(s.bodies.is_empty());
    assert_eq!((s.output.nodes, s.output.figures), (false, Figures::None));
    assert_eq!(s.solver, Solver::Rk4 { h: 0.001 });
    assert_eq!(s.tethers[0].to, End::Free);
    assert!(matches!(
        s.tethers[0].model,
        TetherModelSpec::Aceam {
            slack: Slack::Rod,
            ..
        }
    ));
    assert_eq!(s.tethers[0].winch.as_ref().unwrap().max_accel, Some(2.0));
    // `lateral` may be left out (it must be 0); added mass per direction is (normal, axial)
    assert_eq!(s.tethers[0].drag.lateral, 0.0);
    assert_eq!(
        s.tethers[0].added_mass,
        AddedMass::PerDirection {
            normal: 1.0,
            axial: 0.0
        }
    );

    let other = source
        .replace("Rk4(h: 0.001)", "SymplecticEuler(h: 0.001)")
        .replace(
            "water: None",
            "water: Some(Water(density: 1000.0, current: Profile([(-100.0, (0.0, 0.0, 0.0)), (0.0, (2.0, 0.0, 0.0))])))",
        );
    let s = parse(&other, "variants.ron").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.solver, Solver::SymplecticEuler { h: 0.001 });
    // The current the simulator runs: linear in z between the entries, constant outside them.
    let water = s.water.unwrap().medium();
    let at = |z: f64| {
        let v = water
            .current
            .velocity_at(&nalgebra::Vector3::new(0.0, 0.0, z));
        [v.x, v.y, v.z]
    };
    assert_eq!(at(-50.0), [1.0, 0.0, 0.0]);
    assert_eq!(at(-25.0), [1.5, 0.0, 0.0]);
    assert_eq!(at(-500.0), [0.0, 0.0, 0.0]);
    assert_eq!(at(10.0), [2.0, 0.0, 0.0]);
}

#[test]
fn dopri5_h_max_loads_when_given() {
    let source = std::fs::read_to_string(scenes_dir().join("spec_paper_5_1.ron")).unwrap();
    let source = source.replace("atol: 1e-6)", "atol: 1e-6, h_max: Some(0.01))");
    let s = parse(&source, "h.ron").unwrap();
    assert_eq!(
        s.solver,
        Solver::Dopri5 {
            rtol: 1e-3,
            atol: 1e-6,
            h_max: Some(0.01)
        }
    );
}

#[test]
fn a_scene_written_back_by_ron_reads_the_same() {
    let s = load_scene("paper_5_2.ron");
    let text = ron::ser::to_string_pretty(&s, ron::ser::PrettyConfig::default()).unwrap();
    let again = parse(&text, "written.ron").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(again, s);
}
