//! `initial_shape: Equilibrium` on paper 5.1's tether at N = 101, 3001 and 10 001 (docs/model.md,
//! "Static equilibrium"): the shape the solver returns is checked here without its residual,
//! from the positions alone. Each element's external force (weight less buoyancy, the current's
//! drag on its own link) must be balanced by the tensions along its two links (one tension per
//! link, marched from the root along the links and the root's fitted; the force left over must
//! vanish), a regulated link must have its given length and an end spring the stretch its
//! tension asks for. At N = 10 001 the solve accepts a residual at its round-off
//! floor, above the fixed tolerance; these checks hold it to a physical bound all the same.

use nalgebra::Vector3;
use undertow_core::{Current, Env, PortId, Water};
use undertow_tether::{
    drag, equilibrium_on, DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack,
    TetherParams,
};

type V3 = Vector3<f64>;

const FROM: V3 = V3::new(0.0, 0.0, 0.0);
const TO: V3 = V3::new(0.0, 0.0, -50.0);
const CURRENT: V3 = V3::new(-1.0, 0.0, 0.0);
const K: f64 = 10_000.0;

/// The force left unbalanced at an element, relative to the largest external force on one.
const BALANCE_BOUND: f64 = 1e-6;
/// A link's length error, relative to l_link.
const LENGTH_BOUND: f64 = 1e-9;

fn env() -> Env {
    Env {
        gravity: 9.81,
        water: Some(Water {
            density: 1024.0,
            current: Current::Uniform(CURRENT),
        }),
    }
}

/// Paper 5.1's tether (assets/scenes/paper_5_1.ron) with `n` elements.
fn params(n: usize, ends: Ends) -> TetherParams {
    TetherParams {
        name: "umbilical".into(),
        length: 100.0,
        elements: n,
        diameter: 0.01,
        linear_density: 0.08042477,
        drag: DragCoefficients {
            normal: 1.0,
            tangential: 0.1,
        },
        added_mass: 1.0.into(),
        model: InternalModel::Aceam {
            regulator: Regulator::Exact,
            t0: 0.1,
            t1: 0.025,
            ends,
            slack: Slack::Rod,
        },
        from: PortId(0),
        to: FarEnd::Port(PortId(1)),
        initial_positions: Vec::new(),
        initial_velocities: Vec::new(),
        winch: None,
    }
}

/// The worst of each check over the tether, each relative to its bound's scale.
#[derive(Debug)]
struct Balance {
    /// the largest force left over at an element / the largest external force on one
    force: f64,
    /// the largest length error of a link (regulated: against l_link; an end spring: against
    /// l_link (1 + T / k)) / l_link
    length: f64,
    /// the smallest and largest tension \[N\]
    t_min: f64,
    t_max: f64,
}

/// The balance of the shape `x` (elements 1..N between FROM and TO), from the positions alone.
/// The tensions: T_0 = s, and each next one from the element's balance along its own link,
/// T_i = T_{i-1} e_{i-1}.e_i - f_i.e_i (no division by the small angle between neighbouring
/// links), so T_i = a_i + s b_i; s is the least-squares fit of what is left of the balances,
/// F_i = T_i e_i - T_{i-1} e_{i-1} + f_i, across the links (the curvature's part).
fn balance(p: &TetherParams, env: &Env, x: &[V3]) -> Balance {
    let n = p.elements;
    let l_link = p.link_length();
    let nodes: Vec<V3> = std::iter::once(FROM)
        .chain(x.iter().copied())
        .chain(std::iter::once(TO))
        .collect();
    let e: Vec<V3> = nodes
        .windows(2)
        .map(|w| (w[1] - w[0]).normalize())
        .collect();
    let len: Vec<f64> = nodes.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let (w, c) = (p.element_net_weight(env), p.drag_constants(env));
    // element i (1..=n) is pulled by its own link i, on which its drag acts
    let f: Vec<V3> = (1..=n)
        .map(|i| w + drag::force(&c, &e[i], &(-CURRENT)))
        .collect();
    let f_max = f.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let (mut a, mut b) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    b[0] = 1.0;
    for i in 1..=n {
        let cos = e[i - 1].dot(&e[i]);
        a[i] = a[i - 1] * cos - f[i - 1].dot(&e[i]);
        b[i] = b[i - 1] * cos;
    }
    let left = |i: usize, s: f64| {
        (a[i] + s * b[i]) * e[i] - (a[i - 1] + s * b[i - 1]) * e[i - 1] + f[i - 1]
    };
    // F_i = F_i(0) + s (F_i(1) - F_i(0)), least squares in s
    let (mut num, mut den) = (0.0, 0.0);
    for i in 1..=n {
        let (f0, df) = (left(i, 0.0), left(i, 1.0) - left(i, 0.0));
        num -= f0.dot(&df);
        den += df.dot(&df);
    }
    let s = num / den;
    let force = (1..=n)
        .map(|i| left(i, s).norm() / f_max)
        .fold(0.0, f64::max);
    let t = |k: usize| a[k] + s * b[k];
    let t_max = (0..=n).map(t).fold(0.0, f64::max);
    let t_min = (0..=n).map(t).fold(f64::INFINITY, f64::min);
    let spring_ends = matches!(
        p.model,
        InternalModel::Aceam {
            ends: Ends::Spring { .. },
            ..
        }
    );
    let length = (0..=n)
        .map(|k| {
            let given = if spring_ends && (k == 0 || k == n) {
                l_link * (1.0 + t(k) / K)
            } else {
                l_link
            };
            (len[k] - given).abs() / l_link
        })
        .fold(0.0, f64::max);
    Balance {
        force,
        length,
        t_min,
        t_max,
    }
}

fn solved(n: usize, ends: Ends) -> (TetherParams, Vec<V3>) {
    let p = params(n, ends);
    let x = equilibrium_on(&p, &env(), FROM, Some(TO), None, false)
        .unwrap_or_else(|e| panic!("N = {n}, {ends:?}: {e}"));
    (p, x)
}

fn assert_balanced(n: usize) {
    for ends in [Ends::Spring { k: K }, Ends::Constraint] {
        let (p, x) = solved(n, ends);
        let b = balance(&p, &env(), &x);
        eprintln!("N = {n}, {ends:?}: {b:?}");
        assert!(b.force < BALANCE_BOUND, "N = {n}, {ends:?}: {b:?}");
        assert!(b.length < LENGTH_BOUND, "N = {n}, {ends:?}: {b:?}");
        // the tensions of the paper's 100 m line in a 1 m/s current: about 108 N at the top
        assert!(b.t_min > 0.0 && (100.0..115.0).contains(&b.t_max), "{b:?}");
    }
}

#[test]
fn the_static_shape_balances_every_element_and_link_at_n_101() {
    assert_balanced(101);
}

#[test]
fn the_static_shape_balances_every_element_and_link_at_n_3001() {
    assert_balanced(3001);
}

/// The size at which the fixed tolerance 1e-11 is below the residual's round-off floor (which
/// grows as N^2): the solve accepts the floor, the shape is still balanced.
#[test]
fn the_static_shape_balances_every_element_and_link_at_n_10001() {
    assert_balanced(10_001);
}

/// The checks can fail: one element moved by a millionth of a link's length, across the
/// current (y) or along it (x), breaks the balance by far more than the bounds.
#[test]
fn an_element_moved_by_a_millionth_of_a_link_breaks_the_balance() {
    let (p, x) = solved(3001, Ends::Constraint);
    let dl = 1e-6 * p.link_length();
    for d in [V3::new(0.0, dl, 0.0), V3::new(dl, 0.0, 0.0)] {
        let mut moved = x.clone();
        moved[1500] += d;
        let b = balance(&p, &env(), &moved);
        eprintln!("moved by {d:?}: {b:?}");
        assert!(
            b.force > 100.0 * BALANCE_BOUND || b.length > 100.0 * LENGTH_BOUND,
            "{b:?}"
        );
    }
}
