//! The tether's right-hand side against an oracle: a direct, unoptimised transcription of the
//! model equations of docs/model.md, written independently of the crate's fused passes.
//!
//! - drag in the paper's natural frame, built explicitly (k = i x v_f / |i x v_f|, j = k x i);
//! - the exact regulator: every node's acceleration written as an affine function of the
//!   unknown tensions, the link conditions lddot_m = alpha_m assembled into a dense matrix and
//!   solved by LU (no tridiagonal structure assumed); the rope's active set by re-solving;
//! - the axial regulator: the paper's B H = R of eq. (6) assembled densely and solved by LU;
//! - LMS: springs that cannot push;
//! - a winch: the released length integrated from the schedule, eq. (7) for the coiled links,
//!   coiled elements tracking their places behind the drum; with constraint ends the link at
//!   the drum regulated with its rate fed forward and its centripetal term floored.
//!
//! Random states (fixed seed) for N in {1, 2, 3, 10, 57}, a free end and two ports (fixed, and
//! with bodies' inverse masses), in vacuum, in a uniform current and in a current profile. The
//! component must give the oracle's dydt, tensions, link lengths, end forces, port loads and
//! output columns to 1e-9 relative to the size of each quantity.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::f64::consts::PI;
use undertow_core::{Component, Env, PortId, PortKinematics, Ports};
use undertow_core::{Current, Water};
use undertow_tether::{
    DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack, Tether, TetherParams, Winch,
    WinchEnd, WinchSegment,
};

const SIZES: [usize; 5] = [1, 2, 3, 10, 57];
const TOL: f64 = 1e-9;
const T0: f64 = 0.1;
const T1: f64 = 0.025;
const K_END: f64 = 3e3;
const BAND: f64 = 1e-3;
const TRACKING: f64 = 0.02;

/// SplitMix64: a fixed-seed generator, so every run checks the same states.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [-a, a].
    fn sym(&mut self, a: f64) -> f64 {
        a * (2.0 * self.next() - 1.0)
    }
    fn vec(&mut self, a: f64) -> Vector3<f64> {
        Vector3::new(self.sym(a), self.sym(a), self.sym(a))
    }
    /// A symmetric positive definite 3x3 inverse mass [1/kg] of a body of tens of kg.
    fn inv_mass(&mut self) -> Matrix3<f64> {
        let r = Matrix3::from_fn(|_, _| self.sym(1.0));
        (r * r.transpose() + Matrix3::identity() * 0.2) / 40.0
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Medium {
    Vacuum,
    Uniform,
    Profile,
}

fn environment(m: Medium) -> Env {
    let water = |current| {
        Some(Water {
            density: 1025.0,
            current,
        })
    };
    Env {
        gravity: 9.81,
        water: match m {
            Medium::Vacuum => None,
            Medium::Uniform => water(Current::Uniform(Vector3::new(-0.8, 0.3, 0.05))),
            Medium::Profile => water(Current::Profile(vec![
                (-30.0, Vector3::new(0.1, 0.0, 0.0)),
                (-5.0, Vector3::new(-0.6, 0.4, 0.0)),
                (0.0, Vector3::new(-1.2, 0.2, 0.0)),
            ])),
        },
    }
}

/// One scene to check: a tether of `n` elements, its ports, a state and an instant.
struct Case {
    params: TetherParams,
    env: Env,
    ports: Ports,
    t: f64,
    y: Vec<f64>,
}

/// A random tether: elements along a random walk of steps l_link (1 +- 3 %) from the `from`
/// port, random velocities, ports with random motion; `bodies` gives the ports inverse masses
/// (else they are prescribed points). With a winch, the first `coiled` elements lie near the
/// drum and the first released one at about `fraction` of a link from it (the partly coiled
/// link's given length).
#[allow(clippy::too_many_arguments)]
fn case(
    rng: &mut Rng,
    n: usize,
    free: bool,
    medium: Medium,
    model: InternalModel,
    bodies: bool,
    winch: Option<(usize, f64)>,
) -> Case {
    let length = 12.0;
    let links = if free { n } else { n + 1 };
    let l_link = length / links as f64;
    let mut ports = Ports::new(2);
    for k in 0..2 {
        ports.kinematics[k] = PortKinematics {
            p_w: Vector3::new(0.0, 0.0, -2.0) + rng.vec(0.5),
            v_w: rng.vec(0.4),
            a_w: rng.vec(0.3),
            inv_mass_w: if bodies {
                rng.inv_mass()
            } else {
                Matrix3::zeros()
            },
        };
    }
    // a winch hauling in at 0.5 m/s from t = 0: at t the coiled length is 0.5 t
    let (schedule, t) = match winch {
        Some((q, fraction)) => (
            Some(Winch::new(
                WinchEnd::From,
                vec![WinchSegment {
                    from: 0.0,
                    until: 1e3,
                    rate: -0.5,
                }],
                None,
            )),
            (q as f64 + 1.0 - fraction) * l_link / 0.5,
        ),
        None => (None, 0.3),
    };
    let coiled = winch.map_or(0, |w| w.0);
    let fraction = winch.map_or(1.0, |w| w.1);
    let mut dir = Vector3::new(0.6, 0.1, -0.8).normalize();
    let mut p = ports.kinematics[0].p_w;
    let mut pos = Vec::new();
    for i in 1..=n {
        if i <= coiled {
            pos.push(p + rng.vec(0.3 * l_link));
            continue;
        }
        dir = (dir + rng.vec(0.5)).normalize();
        let step = if i == coiled + 1 && coiled > 0 {
            fraction
        } else {
            1.0
        };
        p += dir * l_link * step * (1.0 + rng.sym(0.03));
        pos.push(p);
    }
    if !free {
        dir = (dir + rng.vec(0.5)).normalize();
        ports.kinematics[1].p_w = p + dir * l_link * (1.0 + rng.sym(0.03));
    }
    let vel: Vec<Vector3<f64>> = (0..n).map(|_| rng.vec(0.6)).collect();
    let params = TetherParams {
        name: "oracle".into(),
        length,
        elements: n,
        diameter: 0.02,
        linear_density: 0.45,
        drag: DragCoefficients {
            normal: 1.2,
            tangential: 0.05,
        },
        added_mass: 0.9.into(),
        model,
        from: PortId(0),
        to: if free {
            FarEnd::Free
        } else {
            FarEnd::Port(PortId(1))
        },
        initial_positions: pos.clone(),
        initial_velocities: vel.clone(),
        winch: schedule,
    };
    let y = pos
        .iter()
        .zip(&vel)
        .flat_map(|(p, v)| [p.x, p.y, p.z, v.x, v.y, v.z])
        .collect();
    Case {
        params,
        env: environment(medium),
        ports,
        t,
        y,
    }
}

/// What the model equations give for one evaluation.
struct Expected {
    dydt: Vec<f64>,
    tensions: Vec<f64>,
    lengths: Vec<f64>,
    force_from: Vector3<f64>,
    force_to: Vector3<f64>,
    slack_links: usize,
    released: usize,
    paid_out: f64,
    released_length: f64,
}

/// Drag [N] on an element with unit tangent `i` moving at `v_f` through the water, in the
/// paper's natural frame (i, j, k) built explicitly.
fn natural_frame_drag(ct: f64, cn: f64, i: &Vector3<f64>, v_f: &Vector3<f64>) -> Vector3<f64> {
    let v_t = v_f.dot(i);
    let k = i.cross(v_f);
    let (j, v_n) = if k.norm() > 0.0 {
        let k = k / k.norm();
        let j = k.cross(i);
        (j, v_f.dot(&j))
    } else {
        (Vector3::zeros(), 0.0)
    };
    // v_f . k = 0 by construction: no lateral drag
    -(i * (ct * v_t.abs() * v_t) + j * (cn * v_n.abs() * v_n))
}

/// Solves the dense system `a x = b` by LU.
fn dense_solve(a: DMatrix<f64>, b: DVector<f64>) -> DVector<f64> {
    a.lu().solve(&b).expect("a regular system")
}

fn oracle(c: &Case) -> Expected {
    let p = &c.params;
    let n = p.elements;
    let free = matches!(p.to, FarEnd::Free);
    let links = if free { n } else { n + 1 };
    let l_link = p.length / links as f64;
    let rho = c.env.water.as_ref().map_or(0.0, |w| w.density);
    let volume = PI * p.diameter * p.diameter / 4.0 * l_link;
    let mass = p.linear_density * l_link;
    let added = p.added_mass.normal() * rho * volume;
    let ct = 0.5 * rho * PI * p.diameter * l_link * p.drag.tangential;
    let cn = 0.5 * rho * p.diameter * l_link * p.drag.normal;
    let from = c.ports.kinematics[0];
    let to = c.ports.kinematics[1];

    // eq. (7): the released length from the schedule, the coiled links
    let paid_out = match &p.winch {
        Some(w) => {
            let mut l = p.length;
            for s in w.segments() {
                l += s.rate * (c.t.clamp(s.from, s.until) - s.from);
            }
            l
        }
        None => p.length,
    };
    let coiled = p.length - paid_out;
    let first = ((coiled / l_link).floor() as usize).min(n - 1);
    let partial = l_link * (first as f64 + 1.0) - coiled;
    let given = |m: usize| if m == first { partial } else { l_link };

    // nodes 0..=n+1: the from port, the elements, the to port; the drum takes node `first`
    let node = |j: usize| -> (Vector3<f64>, Vector3<f64>) {
        if j == 0 || j == first {
            (from.p_w, from.v_w)
        } else if j <= n {
            let s = &c.y[6 * (j - 1)..6 * j];
            (
                Vector3::new(s[0], s[1], s[2]),
                Vector3::new(s[3], s[4], s[5]),
            )
        } else {
            (to.p_w, to.v_w)
        }
    };
    let mut e = vec![Vector3::zeros(); links];
    let mut len = vec![0.0; links];
    let mut ldot = vec![0.0; links];
    let mut centripetal = vec![0.0; links];
    for m in first..links {
        let (pa, va) = node(m);
        let (pb, vb) = node(m + 1);
        let dp = pb - pa;
        let dv = vb - va;
        len[m] = dp.norm();
        e[m] = dp / len[m];
        ldot[m] = e[m].dot(&dv);
        centripetal[m] = (dv.norm_squared() - ldot[m] * ldot[m]) / len[m];
    }
    let rate = p.winch.as_ref().map_or(0.0, |w| {
        w.segments()
            .iter()
            .find(|s| s.from <= c.t && c.t < s.until)
            .map_or(0.0, |s| s.rate)
    });
    // the link at the drum, regulated (constraint ends): its given length changes at the
    // pay-out rate, fed forward (no acceleration: the schedule's rate is constant), and its
    // centripetal term taken at radius 0.1 l_link when it is shorter than that
    let drum_regulated = p.winch.is_some()
        && matches!(
            p.model,
            InternalModel::Aceam {
                ends: Ends::Constraint,
                ..
            }
        );
    if drum_regulated && len[first] < 0.1 * l_link {
        centripetal[first] *= len[first] / (0.1 * l_link);
    }
    // the reference model of section 4.4
    let alpha = |m: usize| {
        let feed = if drum_regulated && m == first {
            rate / T1
        } else {
            0.0
        };
        ((given(m) - len[m]) / T0 - ldot[m]) / T1 + feed
    };
    let tangent = |i: usize| if i < links { e[i] } else { e[i - 1] };
    // the free surface at z = 0: element i spans its tangent's vertical projection of one
    // link about its node (at least one diameter); buoyancy, drag and added mass by the part
    // of that span below the surface
    let wet: Vec<f64> = (0..n + 2)
        .map(|i| {
            if i <= first || i > n || rho == 0.0 {
                return 1.0;
            }
            let half = (0.5 * l_link * tangent(i).z.abs()).max(0.5 * p.diameter);
            ((half - node(i).0.z) / (2.0 * half)).clamp(0.0, 1.0)
        })
        .collect();
    let mu_of = |i: usize| mass + wet[i] * added;
    let mut external = vec![Vector3::zeros(); n + 2];
    for (i, f) in external.iter_mut().enumerate().take(n + 1).skip(first + 1) {
        let (pi, vi) = node(i);
        *f = Vector3::new(0.0, 0.0, (wet[i] * rho * volume - mass) * c.env.gravity);
        if rho > 0.0 {
            let drag = natural_frame_drag(ct, cn, &tangent(i), &(vi - c.env.current_at(&pi)));
            *f += drag * wet[i];
        }
    }

    // Tensions known before any regulator (end springs, LMS springs) and the regulated links.
    let mut tension = vec![0.0; links];
    let mut regulated: Vec<usize> = Vec::new();
    let mut slack_links = 0;
    match p.model {
        InternalModel::LumpedMass { stiffness, damping } => {
            for m in first..links {
                let strain = (len[m] - given(m)) / l_link;
                tension[m] = (stiffness * strain + damping * ldot[m] / l_link).max(0.0);
            }
        }
        InternalModel::Aceam { ends, .. } => match ends {
            Ends::Spring { k } => {
                tension[first] = k * (len[first] - given(first)) / l_link;
                if !free {
                    tension[n] = k * (len[n] - l_link) / l_link;
                }
                let last = if free { links - 1 } else { n - 1 };
                regulated.extend(first + 1..=last);
            }
            Ends::Constraint => regulated.extend(first..links),
        },
    }
    // the force on node j of tension t in link m
    let pull = |m: usize, j: usize, t: f64| -> Vector3<f64> {
        if j == m {
            e[m] * t
        } else if j == m + 1 {
            -e[m] * t
        } else {
            Vector3::zeros()
        }
    };
    let known_force = |j: usize, tension: &[f64]| -> Vector3<f64> {
        let mut f = external[j];
        for (m, &t) in tension.iter().enumerate().skip(first) {
            if !regulated.contains(&m) {
                f += pull(m, j, t);
            }
        }
        f
    };

    if let InternalModel::Aceam {
        regulator, slack, ..
    } = p.model
    {
        match regulator {
            Regulator::Exact => {
                // node j's acceleration: base[j] + sum_r gain[j][r] T_{regulated[r]}
                let r = regulated.len();
                let inv_mass = |j: usize| -> Matrix3<f64> {
                    if j == 0 || j == first {
                        from.inv_mass_w
                    } else if j <= n {
                        Matrix3::identity() / mu_of(j)
                    } else {
                        to.inv_mass_w
                    }
                };
                let base = |j: usize| -> Vector3<f64> {
                    let f = known_force(j, &tension);
                    if j == 0 || j == first {
                        from.a_w
                    } else if j <= n {
                        f / mu_of(j)
                    } else {
                        to.a_w
                    }
                };
                let mut active: Vec<bool> = regulated
                    .iter()
                    .map(|&m| slack == Slack::Rod || len[m] >= given(m) * (1.0 - BAND))
                    .collect();
                let mut x = DVector::zeros(r);
                // the active set: solve, drop the links asked to push, solve again
                if r > 0 {
                    loop {
                        let mut a = DMatrix::zeros(r, r);
                        let mut b = DVector::zeros(r);
                        for (row, &m) in regulated.iter().enumerate() {
                            if !active[row] {
                                a[(row, row)] = 1.0;
                                continue;
                            }
                            // lddot_m = e_m . (a_{m+1} - a_m) + centripetal = alpha_m
                            b[row] = alpha(m) - centripetal[m] - e[m].dot(&(base(m + 1) - base(m)));
                            for (col, &mm) in regulated.iter().enumerate() {
                                if !active[col] {
                                    continue;
                                }
                                let da = inv_mass(m + 1) * pull(mm, m + 1, 1.0)
                                    - inv_mass(m) * pull(mm, m, 1.0);
                                a[(row, col)] = e[m].dot(&da);
                            }
                        }
                        x = dense_solve(a, b);
                        let mut dropped = false;
                        if slack == Slack::Rope {
                            for row in 0..r {
                                if active[row] && x[row] < 0.0 {
                                    active[row] = false;
                                    dropped = true;
                                }
                            }
                        }
                        if !dropped {
                            break;
                        }
                    }
                }
                for (row, &m) in regulated.iter().enumerate() {
                    tension[m] = if active[row] { x[row] } else { 0.0 };
                }
                slack_links = active.iter().filter(|a| !**a).count();
            }
            Regulator::Axial => {
                // eq. (6): H = [F(1..c-1), a_d(1..c)] over the released elements
                let els: Vec<usize> = (first + 1..=n).collect();
                let cnt = els.len();
                let f_ax: Vec<f64> = els
                    .iter()
                    .map(|&i| known_force(i, &tension).dot(&tangent(i)))
                    .collect();
                let v_ax: Vec<f64> = els.iter().map(|&i| node(i).1.dot(&tangent(i))).collect();
                let size = 2 * cnt - 1;
                let mut b = DMatrix::zeros(size, size);
                let mut rhs = DVector::zeros(size);
                for j in 0..cnt {
                    // -F(j-1) + F(j) - mu a_d(j) = -F_ext(j)
                    if j > 0 {
                        b[(j, j - 1)] = -1.0;
                    }
                    if j + 1 < cnt {
                        b[(j, j)] = 1.0;
                    }
                    b[(j, cnt - 1 + j)] = -mu_of(els[j]);
                    rhs[j] = -f_ax[j];
                }
                for j in 0..cnt - 1 {
                    // a_d(j+1) - a_d(j) = alpha(link between them)
                    let m = els[j];
                    let gamma = v_ax[j + 1] - v_ax[j];
                    b[(cnt + j, cnt - 1 + j)] = -1.0;
                    b[(cnt + j, cnt + j)] = 1.0;
                    rhs[cnt + j] = ((given(m) - len[m]) / T0 - gamma) / T1;
                }
                let h = dense_solve(b, rhs);
                for j in 0..cnt - 1 {
                    tension[els[j]] = h[j];
                }
            }
        }
    }

    let mut dydt = vec![0.0; 6 * n];
    for i in first + 1..=n {
        let mut f = external[i];
        for (m, &t) in tension.iter().enumerate().skip(first) {
            f += pull(m, i, t);
        }
        let (_, v) = node(i);
        let a = f / mu_of(i);
        dydt[6 * (i - 1)..6 * i].copy_from_slice(&[v.x, v.y, v.z, a.x, a.y, a.z]);
    }
    // coiled elements track places behind the drum along the drum link at their arc length,
    // shifted out by the drum link's stretch (never negative), moving with the pay-out rate
    let stretch = (len[first] - partial).max(0.0);
    for i in 1..=first {
        let s = &c.y[6 * (i - 1)..6 * i];
        let place = from.p_w + e[first] * (i as f64 * l_link - coiled + stretch);
        let speed = from.v_w + e[first] * rate;
        for a in 0..3 {
            dydt[6 * (i - 1) + a] = speed[a] + (place[a] - s[a]) / TRACKING;
            dydt[6 * (i - 1) + 3 + a] = from.a_w[a] + (speed[a] - s[3 + a]) / TRACKING;
        }
    }
    Expected {
        dydt,
        force_from: e[first] * tension[first],
        force_to: if free {
            Vector3::zeros()
        } else {
            -e[n] * tension[n]
        },
        released_length: len.iter().sum(),
        tensions: tension,
        lengths: len,
        slack_links,
        released: n - first,
        paid_out,
    }
}

/// Largest |got - want| over the entries, relative to the largest |want| (the quantity's size).
fn relative_error(got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len());
    let scale = want.iter().fold(f64::MIN_POSITIVE, |s, w| s.max(w.abs()));
    got.iter()
        .zip(want)
        .map(|(g, w)| (g - w).abs() / scale)
        .fold(0.0, f64::max)
}

/// Evaluates the component on the case and compares every result with the oracle; returns the
/// largest relative error seen.
fn check(c: &Case, label: &str) -> f64 {
    let want = oracle(c);
    let mut tether = Tether::new(c.params.clone(), &c.env).expect("a valid tether");
    let mut ports = c.ports.clone();
    let mut dydt = vec![f64::NAN; tether.state_len()];
    tether
        .derivative(c.t, &c.env, &c.y, &mut ports, &mut dydt)
        .unwrap_or_else(|e| panic!("{label}: {}", e.message));
    let (ff, ft) = tether.end_forces();
    let out = outputs_by_name(&tether, c);
    let vec3 = |v: Vector3<f64>| [v.x, v.y, v.z];
    let ends_got = [vec3(ff), vec3(ft)].concat();
    let ends_want = [vec3(want.force_from), vec3(want.force_to)].concat();
    let loads_got = [vec3(ports.force_w[0]), vec3(ports.force_w[1])].concat();
    let out_want = [
        want.force_from.norm(),
        want.force_to.norm(),
        want.released_length,
        want.paid_out,
    ];
    let out_got = [
        out("tension_from"),
        out("tension_to"),
        out("length"),
        out("paid_out"),
    ];
    let mut worst: f64 = 0.0;
    for (what, got, expected) in [
        ("dydt", &dydt[..], &want.dydt[..]),
        ("tensions", tether.tensions(), &want.tensions[..]),
        ("link lengths", tether.link_lengths(), &want.lengths[..]),
        ("end forces", &ends_got[..], &ends_want[..]),
        ("port loads", &loads_got[..], &ends_want[..]),
        ("outputs", &out_got[..], &out_want[..]),
    ] {
        let err = relative_error(got, expected);
        assert!(
            err <= TOL,
            "{label}: {what} differ from the model equations by {err:e} (relative)\n got \
             {got:?}\nwant {expected:?}"
        );
        worst = worst.max(err);
    }
    assert_eq!(
        out("slack_links"),
        want.slack_links as f64,
        "{label}: slack links"
    );
    assert_eq!(
        out("released_elements"),
        want.released as f64,
        "{label}: released elements"
    );
    worst
}

/// The tether's output columns after its last evaluation, read by column name (a renamed or
/// missing column fails the test naming it).
fn outputs_by_name(tether: &Tether, c: &Case) -> impl Fn(&str) -> f64 {
    let mut values = vec![0.0; tether.columns().len()];
    tether.outputs(c.t, &c.y, &mut values);
    let columns = tether.columns();
    move |name| {
        let i = columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no output column {name:?} in {columns:?}"));
        values[i]
    }
}

fn aceam(regulator: Regulator, ends: Ends, slack: Slack) -> InternalModel {
    InternalModel::Aceam {
        regulator,
        t0: T0,
        t1: T1,
        ends,
        slack,
    }
}

/// Every size, both far ends, every medium; prescribed ports and (for `bodies`) ports with
/// inverse masses.
fn sweep(model: InternalModel, seed: u64, bodies: bool) {
    let mut rng = Rng(seed);
    for n in SIZES {
        for free in [false, true] {
            for medium in [Medium::Vacuum, Medium::Uniform, Medium::Profile] {
                for draw in 0..2 {
                    let c = case(&mut rng, n, free, medium, model, bodies, None);
                    let label = format!("{model:?} N={n} free={free} {medium:?} draw {draw}");
                    check(&c, &label);
                }
            }
        }
    }
}

#[test]
fn exact_regulator_with_spring_ends_matches_dense_solve_of_the_model_equations() {
    sweep(
        aceam(Regulator::Exact, Ends::Spring { k: K_END }, Slack::Rod),
        1,
        false,
    );
}

#[test]
fn exact_regulator_with_constraint_ends_matches_dense_solve_at_prescribed_ports() {
    sweep(
        aceam(Regulator::Exact, Ends::Constraint, Slack::Rod),
        2,
        false,
    );
}

#[test]
fn exact_regulator_with_constraint_ends_matches_dense_solve_at_body_ports() {
    sweep(
        aceam(Regulator::Exact, Ends::Constraint, Slack::Rod),
        3,
        true,
    );
}

#[test]
fn rope_active_set_matches_dense_resolves_without_the_pushing_and_slack_links() {
    // the random lengths (+- 3 %) leave many links slack and the random velocities ask others
    // to push: the active set is exercised
    let mut seen_slack = 0.0;
    let mut rng = Rng(4);
    for model in [
        aceam(Regulator::Exact, Ends::Spring { k: K_END }, Slack::Rope),
        aceam(Regulator::Exact, Ends::Constraint, Slack::Rope),
    ] {
        for n in SIZES {
            for free in [false, true] {
                for medium in [Medium::Vacuum, Medium::Uniform] {
                    let c = case(&mut rng, n, free, medium, model, true, None);
                    check(&c, &format!("{model:?} N={n} free={free} {medium:?}"));
                    seen_slack += oracle(&c).slack_links as f64;
                }
            }
        }
    }
    assert!(seen_slack > 20.0, "only {seen_slack} slack links were met");
}

#[test]
fn axial_regulator_matches_dense_solve_of_the_papers_b_h_equals_r() {
    sweep(
        aceam(Regulator::Axial, Ends::Spring { k: K_END }, Slack::Rod),
        5,
        false,
    );
}

#[test]
fn lumped_mass_springs_match_the_model_equations() {
    sweep(
        InternalModel::LumpedMass {
            stiffness: 2e4,
            damping: 15.0,
        },
        6,
        false,
    );
}

#[test]
fn lumped_mass_springs_cannot_push() {
    // the oracle clamps at zero: the sweep's random lengths give both signs of strain
    let mut rng = Rng(7);
    let model = InternalModel::LumpedMass {
        stiffness: 2e4,
        damping: 0.0,
    };
    let c = case(&mut rng, 57, false, Medium::Uniform, model, false, None);
    check(&c, "LMS N=57");
    let t = oracle(&c).tensions;
    assert!(t.contains(&0.0) && t.iter().any(|&t| t > 0.0));
}

#[test]
fn winch_scene_with_coiled_elements_matches_the_drum_law_and_the_model_equations() {
    let mut rng = Rng(8);
    for model in [
        aceam(Regulator::Exact, Ends::Spring { k: K_END }, Slack::Rod),
        aceam(Regulator::Exact, Ends::Spring { k: K_END }, Slack::Rope),
        aceam(Regulator::Axial, Ends::Spring { k: K_END }, Slack::Rod),
        aceam(Regulator::Exact, Ends::Constraint, Slack::Rod),
        aceam(Regulator::Exact, Ends::Constraint, Slack::Rope),
        InternalModel::LumpedMass {
            stiffness: 2e4,
            damping: 15.0,
        },
    ] {
        // a drum link at half its length, and one of 4 % (the centripetal floor)
        for (n, coiled, fraction) in [(3, 1, 0.5), (10, 3, 0.5), (57, 20, 0.5), (10, 3, 0.04)] {
            for free in [false, true] {
                for medium in [Medium::Vacuum, Medium::Uniform, Medium::Profile] {
                    let c = case(
                        &mut rng,
                        n,
                        free,
                        medium,
                        model,
                        true,
                        Some((coiled, fraction)),
                    );
                    let label = format!(
                        "{model:?} N={n} coiled={coiled} drum link {fraction} free={free} \
                         {medium:?}"
                    );
                    let want = oracle(&c);
                    assert!(want.tensions[..coiled].iter().all(|&t| t == 0.0));
                    check(&c, &label);
                    let mut t = Tether::new(c.params.clone(), &c.env).unwrap();
                    let mut ports = c.ports.clone();
                    let mut dydt = vec![0.0; t.state_len()];
                    t.derivative(c.t, &c.env, &c.y, &mut ports, &mut dydt)
                        .unwrap();
                    assert_eq!(
                        outputs_by_name(&t, &c)("released_elements"),
                        (n - coiled) as f64,
                        "{label}: released elements"
                    );
                }
            }
        }
    }
}
