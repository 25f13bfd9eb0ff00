//! Paper section 4.5: elements wholly in the coiled part of the tether "stop interacting with
//! liquid". Unit-level: one evaluation of the tether's right-hand side with a winch, at an
//! instant where links are coiled, with and without a current.

use nalgebra::{Matrix3, Vector3};
use undertow_core::{Component, Env, PortId, PortKinematics, Ports};
use undertow_core::{Current, Water};
use undertow_tether::{
    lay_along_polyline, DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack, Tether,
    TetherParams, Winch, WinchEnd, WinchSegment, COILED_TRACKING,
};

const L: f64 = 100.0;
const N: usize = 101;

fn env(current: Vector3<f64>) -> Env {
    Env {
        gravity: 9.81,
        water: Some(Water {
            density: 1024.0,
            current: Current::Uniform(current),
        }),
    }
}

fn paper_winch() -> Winch {
    Winch::new(
        WinchEnd::From,
        vec![
            WinchSegment {
                from: 10.0,
                until: 35.0,
                rate: -0.5,
            },
            WinchSegment {
                from: 45.0,
                until: 70.0,
                rate: 0.5,
            },
        ],
        None,
    )
}

/// The paper's tether (Table 1) on the triangle of docs/spec/paper_scenarios.md, with the
/// scenario 5.2 winch, ports 0 (root, fixed at the origin) and 1 (fast end, fixed at z = -50).
fn paper_tether(e: &Env) -> (Tether, Ports) {
    paper_tether_with(e, paper_winch())
}

/// [`paper_tether`] on the drum `winch`.
fn paper_tether_with(e: &Env, winch: Winch) -> (Tether, Ports) {
    let l_link = L / (N + 1) as f64;
    let triangle = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(-43.30127, 0.0, -25.0),
        Vector3::new(0.0, 0.0, -50.0),
    ];
    let params = TetherParams {
        name: "umbilical".into(),
        length: L,
        elements: N,
        diameter: 0.01,
        linear_density: 0.080_424_77,
        drag: DragCoefficients {
            normal: 1.0,
            tangential: 0.1,
        },
        added_mass: 1.0.into(),
        model: InternalModel::Aceam {
            regulator: Regulator::Exact,
            t0: 0.1,
            t1: 0.025,
            ends: Ends::Spring { k: 1e4 },
            slack: Slack::Rod,
        },
        from: PortId(0),
        to: FarEnd::Port(PortId(1)),
        initial_positions: lay_along_polyline(&triangle, l_link, N).unwrap(),
        initial_velocities: Vec::new(),
        winch: Some(winch),
    };
    let mut ports = Ports::new(2);
    ports.kinematics[0] = PortKinematics {
        p_w: Vector3::zeros(),
        v_w: Vector3::zeros(),
        a_w: Vector3::zeros(),
        inv_mass_w: Matrix3::zeros(),
    };
    ports.kinematics[1] = PortKinematics {
        p_w: Vector3::new(0.0, 0.0, -50.0),
        ..ports.kinematics[0]
    };
    (Tether::new(params, e).unwrap(), ports)
}

/// A state with every element moving (so that drag would act on each), from the triangle.
fn moving_state(t: &Tether) -> Vec<f64> {
    let mut y = vec![0.0; t.state_len()];
    t.initial_state(&mut y);
    for i in 0..N {
        y[6 * i + 3] = 0.3 * (i as f64 * 0.7).sin();
        y[6 * i + 4] = 0.2;
        y[6 * i + 5] = -0.1 * (i as f64 * 0.3).cos();
    }
    y
}

fn derivative(current: Vector3<f64>, t: f64, y: &[f64]) -> Vec<f64> {
    let e = env(current);
    let (mut tether, mut ports) = paper_tether(&e);
    let mut dydt = vec![0.0; tether.state_len()];
    tether
        .derivative(t, &e, y, &mut ports, &mut dydt)
        .expect("evaluation");
    dydt
}

#[test]
fn coiled_elements_feel_no_water() {
    let e = env(Vector3::zeros());
    let (probe, _) = paper_tether(&e);
    let y = moving_state(&probe);
    let l_link = probe.link_length();
    // t = 20 s: 5 m hauled in, q_r = floor(5 / l_link) = 5: elements 1..5 are coiled.
    let t = 20.0;
    let coiled_len = L - probe.paid_out(t);
    let q_r = (coiled_len / l_link).floor() as usize;
    assert_eq!(q_r, 5);
    let still = derivative(Vector3::zeros(), t, &y);
    let flow = derivative(Vector3::new(-1.0, 0.0, 0.0), t, &y);
    let fast_flow = derivative(Vector3::new(2.0, -1.0, 0.5), t, &y);
    // Coiled elements: the same derivative bit for bit whatever the water does.
    for i in 0..6 * q_r {
        assert_eq!(still[i], flow[i], "entry {i} (element {})", i / 6 + 1);
        assert_eq!(still[i], fast_flow[i], "entry {i} (element {})", i / 6 + 1);
    }
    // ... and it is the drum-tracking law (docs/model.md): places laid out behind the drum
    // along the drum link (drum -> element q_r + 1) at their arc length, shifted out by the drum
    // link's stretch, moving with the pay-out rate, followed with time constant
    // COILED_TRACKING. The drum is fixed at the origin.
    let p_next = Vector3::new(y[6 * q_r], y[6 * q_r + 1], y[6 * q_r + 2]);
    let axis = p_next.normalize();
    let partial = l_link * (q_r as f64 + 1.0) - coiled_len;
    let stretch = (p_next.norm() - partial).max(0.0);
    let rate = -0.5;
    let v_target = axis * rate;
    let mut worst: f64 = 0.0;
    for i in 1..=q_r {
        let s = 6 * (i - 1);
        let p = Vector3::new(y[s], y[s + 1], y[s + 2]);
        let v = Vector3::new(y[s + 3], y[s + 4], y[s + 5]);
        let p_target = axis * (i as f64 * l_link - coiled_len + stretch);
        let dp = v_target + (p_target - p) / COILED_TRACKING;
        let dv = (v_target - v) / COILED_TRACKING;
        for a in 0..3 {
            worst = worst
                .max((still[s + a] - dp[a]).abs() / (1.0 + dp[a].abs()))
                .max((still[s + 3 + a] - dv[a]).abs() / (1.0 + dv[a].abs()));
        }
    }
    // Released elements do feel the current (otherwise the comparison above proves nothing).
    let mut released_change: f64 = 0.0;
    for i in 6 * q_r..6 * N {
        if i % 6 >= 3 {
            released_change = released_change.max((still[i] - flow[i]).abs());
        }
    }
    eprintln!(
        "t = {t} s: {q_r} coiled elements unchanged by the current; drum-law residual \
         {worst:.2e}; largest acceleration change of a released element {released_change:.3} \
         m/s^2"
    );
    assert!(
        worst < 1e-12,
        "coiled elements do not follow the drum: {worst}"
    );
    assert!(released_change > 0.1, "{released_change}");
}

#[test]
fn coiled_element_count_follows_eq_7_over_the_haul() {
    // Output column released_elements = N - q_r at several instants of the haul.
    let e = env(Vector3::zeros());
    let (mut tether, mut ports) = paper_tether(&e);
    let y = moving_state(&tether);
    let l_link = tether.link_length();
    let cols = tether.columns();
    let idx = cols.iter().position(|c| c == "released_elements").unwrap();
    let i_paid = cols.iter().position(|c| c == "paid_out").unwrap();
    let mut dydt = vec![0.0; tether.state_len()];
    let mut out = vec![0.0; cols.len()];
    for &t in &[0.0, 10.0, 12.0, 20.0, 34.99, 35.0, 40.0, 45.5, 60.0, 70.0] {
        tether.derivative(t, &e, &y, &mut ports, &mut dydt).unwrap();
        tether.outputs(t, &y, &mut out);
        let paid = 100.0 - 0.5 * (f64::clamp(t, 10.0, 35.0) - 10.0)
            + 0.5 * (f64::clamp(t, 45.0, 70.0) - 45.0);
        let q_r = ((L - paid).max(0.0) / l_link).floor() as usize;
        assert_eq!(out[idx], (N - q_r) as f64, "t = {t}");
        assert!((out[i_paid] - paid).abs() < 1e-12, "t = {t}");
    }
}

#[test]
fn with_a_coil_floor_an_element_is_coiled_while_its_drum_link_is_still_that_long() {
    // half a link: q_r = floor((L_coiled + l_link / 2) / l_link), and the breakpoints are where
    // L_coiled + l_link / 2 crosses a multiple of l_link
    let e = env(Vector3::zeros());
    let (mut tether, mut ports) = paper_tether_with(&e, paper_winch().with_coil_floor(0.5));
    let y = moving_state(&tether);
    let l_link = tether.link_length();
    let cols = tether.columns();
    let idx = cols.iter().position(|c| c == "released_elements").unwrap();
    let mut dydt = vec![0.0; tether.state_len()];
    let mut out = vec![0.0; cols.len()];
    let mut earlier = 0;
    for k in 0..=700 {
        let t = 0.1 * k as f64;
        tether.derivative(t, &e, &y, &mut ports, &mut dydt).unwrap();
        tether.outputs(t, &y, &mut out);
        let coiled = L - tether.paid_out(t);
        let q_r = ((coiled + 0.5 * l_link) / l_link).floor() as usize;
        assert_eq!(out[idx], (N - q_r) as f64, "t = {t}");
        // the drum link's given length l_link (q_r + 1) - L_coiled stays in (l/2, 3l/2]
        let given = l_link * (q_r as f64 + 1.0) - coiled;
        assert!(
            given > 0.5 * l_link - 1e-9 && given <= 1.5 * l_link + 1e-9,
            "t = {t}"
        );
        earlier += usize::from(q_r > (coiled / l_link).floor() as usize);
    }
    assert!(
        earlier > 100,
        "coiled earlier than eq. 7 at {earlier} instants"
    );
    let bps = tether.breakpoints();
    let crossings: Vec<f64> = bps
        .iter()
        .copied()
        .filter(|t| ![10.0, 35.0, 45.0, 70.0].contains(t))
        .collect();
    // 12.5 m = 12.75 links hauled in, 13.25 with the floor: 13 crossings each way
    assert_eq!(crossings.len(), 2 * 13, "{bps:?}");
    for t in crossings {
        let k = (L - tether.paid_out(t) + 0.5 * l_link) / l_link;
        assert!((k - k.round()).abs() < 1e-9, "t = {t}: {k}");
    }
}

/// A run's copy of a tether (`Component::boxed_clone`, what `undertow_graph::Model::data` makes
/// per run) shares the parameters with the tether it was copied from; a winch commanded in the
/// copy leaves the original's drum as built.
#[test]
fn copies_share_the_parameters_and_keep_their_own_drum() {
    let e = env(Vector3::zeros());
    let (a, _) = paper_tether(&e);
    let mut b = a.clone();
    assert!(std::sync::Arc::ptr_eq(a.shared_params(), b.shared_params()));
    assert_eq!(std::sync::Arc::strong_count(a.shared_params()), 2);
    b.set_input_at(20.0, 0, &[0.25]).unwrap();
    assert_eq!(b.winch().unwrap().commanded(), Some(0.25));
    assert_eq!(a.winch().unwrap().commanded(), None);
    assert_eq!(
        a.paid_out(30.0),
        87.5 + 2.5,
        "the original follows its segments"
    );
    assert!(
        (b.paid_out(30.0) - (95.0 + 2.5)).abs() < 1e-12,
        "{}",
        b.paid_out(30.0)
    );
    assert_eq!(b.params().winch.as_ref().unwrap().commanded(), None);
}
