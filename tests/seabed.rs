//! Tethers on the seabed and against obstacles, against closed forms (docs/model.md, "Seabed
//! and obstacle contact"): the catenary with a grounded part, friction on a laid tether, no
//! tunnelling through flat, sloped and grid seabeds, a tether dragged over a cylinder.

mod common;

use common::*;

const RHO: f64 = 1024.0;
const G: f64 = 9.81;
const D: f64 = 0.03;
const LINEAR_DENSITY: f64 = 2.0;
/// MoorDyn's (and our default) contact stiffness per area, Pa/m
const KB: f64 = 3.0e6;

/// Net (wet) weight per metre, N/m.
fn wet_weight() -> f64 {
    (LINEAR_DENSITY - RHO * std::f64::consts::PI * D * D / 4.0) * G
}

/// Where the centres of laid elements rest: a radius above the seabed, less the static
/// penetration w / (k_b d) of the penalty contact.
fn rest_z(depth: f64) -> f64 {
    -depth + 0.5 * D - wet_weight() / (KB * D)
}

struct Setup<'a> {
    duration: f64,
    solver: &'a str,
    points: String,
    tether: String,
    seabed: &'a str,
    obstacles: &'a str,
    contact: &'a str,
    current: &'a str,
}

impl Setup<'_> {
    fn text(&self) -> String {
        format!(
            "Scene(name: \"seabed-test\", duration: {d:?}, gravity: {G:?},
             water: Some(Water(density: {RHO:?}, current: {cur})),
             solver: {solver}, output: Output(dt: 0.5),
             points: [{points}], tethers: [{tether}],
             seabed: {seabed}, obstacles: [{obstacles}], contact: {contact})",
            d = self.duration,
            cur = self.current,
            solver = self.solver,
            points = self.points,
            tether = self.tether,
            seabed = self.seabed,
            obstacles = self.obstacles,
            contact = self.contact,
        )
    }
}

fn tether(to: &str, length: f64, elements: usize, shape: &str) -> String {
    format!(
        "Tether(name: \"line\", from: Mount(at: \"a\"), to: {to}, length: {length:?},
         elements: {elements}, diameter: {D:?}, linear_density: {LINEAR_DENSITY:?},
         drag: Drag(normal: 1.2, tangential: 0.01, lateral: 0.0), added_mass: 1.0,
         model: Aceam(regulator: Exact, t0: 0.1, t1: 0.025, ends: Constraint),
         initial_shape: {shape}, winch: None)"
    )
}

/// The mean of the last `k` rows (what is left of the settling swing averages out).
fn tail_mean(v: &[f64], k: usize) -> f64 {
    v[v.len() - k..].iter().sum::<f64>() / k as f64
}

/// Largest minus smallest of the last `k` rows.
fn tail_spread(v: &[f64], k: usize) -> f64 {
    let t = &v[v.len() - k..];
    t.iter().copied().fold(f64::MIN, f64::max) - t.iter().copied().fold(f64::MAX, f64::min)
}

/// The inextensible catenary with a grounded part on a frictionless flat seabed (Faltinsen,
/// Sea Loads on Ships and Offshore Structures, 1990, section 8.1; Irvine, Cable Structures,
/// 1981): a line of length `l` and wet weight `w` per metre from an anchor on the seabed to a
/// fairlead `h` above it and `x` away horizontally. With a = H / w, the suspended part has
/// length sqrt(h^2 + 2 a h) and horizontal extent a acosh(1 + h / a), so
/// x = l - sqrt(h^2 + 2 a h) + a acosh(1 + h / a). Returns (H, laid length, top tension H + w h).
fn grounded_catenary(l: f64, h: f64, x: f64, w: f64) -> (f64, f64, f64) {
    let span = |a: f64| l - (h * h + 2.0 * a * h).sqrt() + a * (1.0 + h / a).acosh();
    let (mut lo, mut hi) = (1e-6, 1e6);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if span(mid) > x {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let a = 0.5 * (lo + hi);
    (a * w, l - (h * h + 2.0 * a * h).sqrt(), a * w + w * h)
}

const DEPTH: f64 = 20.0;
const LENGTH: f64 = 60.0;
const SPAN: f64 = 50.0;

/// The catenary scene: anchor `a` on the seabed at x = 0, fairlead `f` at the surface, the
/// tether laid first along the seabed then straight up to the fairlead (a polyline of its own
/// length), frictionless unless `contact` says otherwise; both mounts move at `drift` m/s
/// along x.
fn catenary_scene(elements: usize, duration: f64, contact: &str, drift: f64) -> String {
    let za = rest_z(DEPTH);
    let h = -za;
    // the polyline anchor -> b -> fairlead with |ab| + |bf| = LENGTH
    let b = (LENGTH * LENGTH - SPAN * SPAN - h * h) / (2.0 * (LENGTH - SPAN));
    // (drifting on past the end, so that the last row is still sliding)
    let until = 2.0 * duration;
    let motion = |p: [f64; 3]| {
        if drift == 0.0 {
            format!("Fixed(({:?}, {:?}, {:?}))", p[0], p[1], p[2])
        } else {
            format!(
                "Piecewise(start: ({:?}, {:?}, {:?}), segments: [(until: {until:?}, velocity: ({drift:?}, 0.0, 0.0))])",
                p[0], p[1], p[2]
            )
        }
    };
    Setup {
        duration,
        solver: "Dopri5(rtol: 1e-5, atol: 1e-6)",
        points: format!(
            "Point(name: \"a\", motion: {}), Point(name: \"f\", motion: {})",
            motion([0.0, 0.0, za]),
            motion([SPAN, 0.0, 0.0])
        ),
        tether: tether(
            "Mount(at: \"f\")",
            LENGTH,
            elements,
            &format!("Polyline([(0.0, 0.0, {za:?}), ({b:?}, 0.0, {za:?}), ({SPAN:?}, 0.0, 0.0)])"),
        ),
        seabed: &format!("Some(Flat(depth: {DEPTH:?}))"),
        obstacles: "",
        contact,
        current: "Uniform((0.0, 0.0, 0.0))",
    }
    .text()
}

#[test]
fn catenary_with_a_grounded_part_matches_the_closed_form_touchdown_laid_length_and_top_tension() {
    let elements = 239;
    let out = run(from_text(&catenary_scene(
        elements,
        120.0,
        "Contact()",
        0.0,
    )));
    let w = wet_weight();
    let h = -rest_z(DEPTH);
    let (hz, laid, top) = grounded_catenary(LENGTH, h, SPAN, w);
    let l_link = LENGTH / (elements + 1) as f64;
    let r = &out.rows;
    // the last 10 s (20 rows)
    let t_top = tail_mean(&r.col("line.tension_to"), 20);
    let reaction = tail_mean(&r.col("line.seabed_reaction"), 20);
    let touchdown = tail_mean(&r.col("line.touchdown"), 20);
    let h_anchor = tail_mean(&r.col("line.force_from_x"), 20).abs();
    // the laid length from the seabed's reaction (it carries the laid part's weight), and
    // the touchdown element's arc length (resolved to one link)
    let laid_from_reaction = reaction / w;
    let e_top = (t_top - top) / top;
    let e_laid = (laid_from_reaction - laid) / laid;
    let e_td = (touchdown - laid) / laid;
    let e_h = (h_anchor - hz) / hz;
    println!(
        "closed form: H {hz:.3} N, laid {laid:.4} m, top {top:.3} N; model: H {h_anchor:.3}, \
         laid (reaction / w) {laid_from_reaction:.4}, touchdown {touchdown:.4} (link {l_link:.3}), \
         top {t_top:.3}; errors: top {e_top:.2e}, laid {e_laid:.2e}, touchdown {e_td:.2e}, H {e_h:.2e}"
    );
    // settled: what is left of the swing is well inside the tolerance
    let swing = tail_spread(&r.col("line.tension_to"), 20) / top;
    println!("top tension swing over the last 10 s: {swing:.2e} of it");
    assert!(swing < 3e-3, "not settled: {swing:.2e}");
    assert!(e_top.abs() < 0.01, "top tension error {e_top:.3e}");
    assert!(e_laid.abs() < 0.01, "laid length error {e_laid:.3e}");
    assert!(e_td.abs() < 0.01, "touchdown error {e_td:.3e}");
    assert!(e_h.abs() < 0.01, "horizontal tension error {e_h:.3e}");
}

#[test]
fn catenary_with_friction_sliding_toward_the_fairlead_loses_mu_w_laid_length_to_the_anchor() {
    // Both mounts drift toward the fairlead's side at 0.02 m/s, ten times the slip speed: the
    // laid part slides, its friction fully mobilised toward the anchor, so the tension falls
    // from H at the touchdown to H - mu_k w L_b at the anchor (the suspended part, and so H,
    // is the frictionless one: the friction acts on the laid part only).
    let (mu_s, mu_k) = (0.25, 0.2);
    let contact = format!(
        "Contact(friction: Friction(axial: Coulomb(mu_static: {mu_s:?}, mu_kinetic: {mu_k:?}), \
         lateral: Coulomb(mu_static: 0.5, mu_kinetic: 0.4), slip_speed: 0.002))"
    );
    let elements = 239;
    let out = run(from_text(&catenary_scene(elements, 120.0, &contact, 0.02)));
    let w = wet_weight();
    let (hz, laid, _) = grounded_catenary(LENGTH, -rest_z(DEPTH), SPAN, w);
    let expected = hz - mu_k * w * laid;
    let r = &out.rows;
    let t_anchor = tail_mean(&r.col("line.tension_from"), 20);
    let friction = tail_mean(&r.col("line.seabed_friction"), 20);
    let e = (t_anchor - expected) / expected;
    println!(
        "closed form: H {hz:.3} N, mu_k w L_b {:.3} N, anchor tension {expected:.3} N; model: \
         anchor tension {t_anchor:.3} N, seabed friction {friction:.3} N; error {e:.2e}",
        mu_k * w * laid
    );
    assert!(e.abs() < 0.02, "anchor tension error {e:.3e}");
}

/// A free point pushed by a constant force `force` along `axis` and by the tether's load (no
/// weight, no water): a force-controlled puller for a tether end.
#[derive(Clone)]
struct Puller {
    port: undertow::core::PortId,
    start: nalgebra::Vector3<f64>,
    axis: nalgebra::Vector3<f64>,
    mass: f64,
    force: f64,
}

impl undertow::core::Component for Puller {
    fn name(&self) -> &str {
        "puller"
    }
    fn role(&self) -> undertow::core::Role {
        undertow::core::Role::Node
    }
    fn state_len(&self) -> usize {
        6
    }
    fn initial_state(&self, y: &mut [f64]) {
        y[..3].copy_from_slice(self.start.as_slice());
        y[3..].fill(0.0);
    }
    fn kinematic_mask(&self, mask: &mut [bool]) {
        mask.copy_from_slice(&[true, true, true, false, false, false]);
    }
    fn ports(&self) -> Vec<undertow::core::PortId> {
        vec![self.port]
    }
    fn boxed_clone(&self) -> Box<dyn undertow::core::Component> {
        Box::new(self.clone())
    }
    fn publish(
        &self,
        _t: f64,
        _env: &undertow::core::Env,
        y: &[f64],
        ports: &mut undertow::core::Ports,
    ) {
        let k = &mut ports.kinematics[self.port.0 as usize];
        k.p_w = nalgebra::Vector3::new(y[0], y[1], y[2]);
        k.v_w = nalgebra::Vector3::new(y[3], y[4], y[5]);
        k.a_w = self.axis * (self.force / self.mass);
        k.inv_mass_w = nalgebra::Matrix3::identity() / self.mass;
    }
    fn derivative(
        &mut self,
        _t: f64,
        _env: &undertow::core::Env,
        y: &[f64],
        ports: &mut undertow::core::Ports,
        dydt: &mut [f64],
    ) -> Result<(), undertow::core::RhsError> {
        let a = (self.axis * self.force + ports.force_w[self.port.0 as usize]) / self.mass;
        dydt.copy_from_slice(&[y[3], y[4], y[5], a.x, a.y, a.z]);
        Ok(())
    }
    fn columns(&self) -> Vec<String> {
        vec!["speed".into()]
    }
    fn outputs(&self, _t: f64, y: &[f64], out: &mut [f64]) {
        out[0] = nalgebra::Vector3::new(y[3], y[4], y[5]).norm();
    }
}

/// A tether of `length` lying straight along x on `seabed` (at z = `z` \[m\]), its `from` end
/// on a puller pulled by `pull` \[N\] along -x (away from the tether), its `to` end free. Returns the speed [m/s] of
/// its middle element after `duration` \[s\].
fn slide(
    length: f64,
    seabed: undertow::ocean::Seabed,
    z: f64,
    pull: f64,
    friction: undertow::ocean::Friction,
    duration: f64,
) -> f64 {
    use nalgebra::Vector3;
    use undertow::core::{Current, Water};
    use undertow::ocean::{ContactLaw, Terrain};
    use undertow::tether::{
        DragCoefficients, Ends, FarEnd, InternalModel, Regulator, Slack, Tether, TetherParams,
    };
    let env = undertow::core::Env {
        gravity: G,
        water: Some(Water {
            density: RHO,
            current: Current::Uniform(Vector3::zeros()),
        }),
    };
    let mut b = undertow::graph::Builder::new(env.clone());
    let port = b.new_port();
    b.add(Box::new(Puller {
        port,
        start: Vector3::new(0.0, 0.0, z),
        // away from the tether, which lies along +x: a pull
        axis: -Vector3::x(),
        mass: 1.0,
        force: pull,
    }))
    .unwrap();
    let elements = 80;
    let l_link = length / elements as f64;
    let params = TetherParams {
        name: "line".into(),
        length,
        elements,
        diameter: D,
        linear_density: LINEAR_DENSITY,
        drag: DragCoefficients {
            normal: 1.2,
            tangential: 0.01,
        },
        added_mass: 1.0.into(),
        model: InternalModel::Aceam {
            regulator: Regulator::Exact,
            t0: 0.1,
            t1: 0.025,
            ends: Ends::Constraint,
            slack: Slack::Rod,
        },
        from: port,
        to: FarEnd::Free,
        initial_positions: (1..=elements)
            .map(|i| Vector3::new(i as f64 * l_link, 0.0, z))
            .collect(),
        initial_velocities: Vec::new(),
        winch: None,
    };
    let mut t = Tether::new(params, &env).unwrap();
    let law = ContactLaw {
        stiffness: KB,
        damping: None,
        friction,
    };
    t.set_contact(Terrain::shared(Some(seabed), None).unwrap(), &law);
    b.add(Box::new(t)).unwrap();
    let mut g = b.finish();
    let mut y = g.initial_state();
    let span = undertow::ode::Span {
        t0: 0.0,
        t_end: duration,
        breakpoints: vec![],
        outputs: vec![0.0, duration],
    };
    let method = undertow::ode::Method::Dopri5(undertow::ode::Dopri5Settings::new(1e-6, 1e-7));
    let mut rows = Rows::default();
    undertow::graph::run(&mut g, &method, &span, &mut y, &mut rows).unwrap();
    // the middle element's speed (the weightless puller trails a free slide)
    let mid = 6 + 6 * (elements / 2 - 1);
    nalgebra::Vector3::new(y[mid + 3], y[mid + 4], y[mid + 5]).norm()
}

const FRICTION: undertow::ocean::Friction = undertow::ocean::Friction {
    axial: undertow::ocean::Coulomb {
        static_: 0.6,
        kinetic: 0.5,
    },
    lateral: undertow::ocean::Coulomb {
        static_: 0.9,
        kinetic: 0.8,
    },
    slip_speed: 1e-3,
};

#[test]
fn tether_on_a_flat_seabed_pulled_axially_slides_only_beyond_mu_static_times_its_wet_weight() {
    let length = 20.0;
    // the seabed carries the whole wet weight w L (the puller has none)
    let threshold = FRICTION.axial.static_ * wet_weight() * length;
    let flat = || undertow::ocean::Seabed::Flat { depth: 20.0 };
    let below = slide(
        length,
        flat(),
        rest_z(20.0),
        0.98 * threshold,
        FRICTION,
        10.0,
    );
    let above = slide(
        length,
        flat(),
        rest_z(20.0),
        1.02 * threshold,
        FRICTION,
        10.0,
    );
    let slip = FRICTION.slip_speed;
    println!(
        "axial: threshold mu_s w L = {threshold:.2} N; speed after 10 s at 0.98 of it \
         {below:.3e} m/s, at 1.02 of it {above:.3e} m/s (slip speed {slip:.0e})"
    );
    // held: creeping within the regularisation band; pulled harder: sliding away
    assert!(below < slip, "moved at 0.98 of the threshold: {below:.3e}");
    assert!(
        above > 100.0 * slip,
        "held at 1.02 of the threshold: {above:.3e}"
    );
}

#[test]
fn tether_across_a_slope_slides_sideways_only_beyond_the_lateral_static_coefficient() {
    // Lying along x on a seabed sloping across it (dz/dy = s), every element is pushed
    // sideways by w sin(theta) against a friction limit mu_lat w cos(theta): it slides when
    // s = tan(theta) exceeds mu_lat (the axial coefficient, lower, must not matter).
    let length = 20.0;
    let mu = FRICTION.lateral.static_;
    let speed = |s: f64| {
        let cos = 1.0 / (1.0 + s * s).sqrt();
        // the centre a radius (less the static penetration) off the plane along its normal
        let off = 0.5 * D - wet_weight() * cos / (KB * D);
        let seabed = undertow::ocean::Seabed::Plane {
            depth: 20.0,
            slope_x: 0.0,
            slope_y: s,
        };
        slide(length, seabed, -20.0 + off / cos, 0.0, FRICTION, 10.0)
    };
    let (below, above) = (speed(0.98 * mu), speed(1.02 * mu));
    let slip = FRICTION.slip_speed;
    println!(
        "lateral: slope at 0.98 mu_s,lat: speed after 10 s {below:.3e} m/s; at 1.02 mu_s,lat: \
         {above:.3e} m/s (slip speed {slip:.0e})"
    );
    assert!(below < slip, "slid at 0.98 of the threshold: {below:.3e}");
    assert!(
        above > 100.0 * slip,
        "held at 1.02 of the threshold: {above:.3e}"
    );
}

/// A point as the scene file writes it.
fn t3(p: [f64; 3]) -> String {
    format!("({:?}, {:?}, {:?})", p[0], p[1], p[2])
}

/// The deepest any element's centre and its sphere went into the seabed over a run, from the
/// states at every output instant.
struct Deepest {
    seabed: undertow::ocean::Seabed,
    elements: usize,
    centre: f64,
    sphere: f64,
    last: f64,
}

impl undertow::graph::Recorder for Deepest {
    fn row(
        &mut self,
        _g: &mut undertow::graph::Graph,
        _t: f64,
        y: &[f64],
        _row: &[f64],
    ) -> undertow::ode::Flow {
        self.last = 0.0;
        for i in 0..self.elements {
            let p = nalgebra::Vector3::new(y[6 * i], y[6 * i + 1], y[6 * i + 2]);
            // how far the centre is below the surface (negative: above), along the normal
            let below = self
                .seabed
                .touch(&p, 0.5 * D)
                .map_or(-1.0, |t| t.depth - 0.5 * D);
            self.centre = self.centre.max(below);
            let pen = below + 0.5 * D;
            self.sphere = self.sphere.max(pen);
            self.last = self.last.max(pen);
        }
        undertow::ode::Flow::Continue
    }
}

#[test]
fn elements_dropped_onto_flat_sloped_and_grid_seabeds_stay_above_them_at_the_default_tolerance() {
    // A 6 m tether of 12 elements hangs from a point 1 m above the seabed, laid out straight
    // 1 m above it: it swings down and whips onto the seabed. The shipped scenes' tolerance, rtol 1e-3.
    let depth = 20.0;
    let xs = [-10.0, -5.0, 0.0, 5.0, 10.0];
    let bumps = |x: f64, y: f64| depth + 0.4 * (0.7 * x).sin() * (0.5 * y).cos();
    let grid_rows: Vec<String> = xs
        .iter()
        .map(|&y| {
            let row: Vec<String> = xs.iter().map(|&x| format!("{:?}", bumps(x, y))).collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    let grid = format!(
        "Some(Grid(x: {xs:?}, y: {xs:?}, depth: [{}]))",
        grid_rows.join(", ")
    );
    let grid_z: Vec<Vec<f64>> = xs
        .iter()
        .map(|&y| xs.iter().map(|&x| -bumps(x, y)).collect())
        .collect();
    let cases = [
        (
            "flat",
            "Some(Flat(depth: 20.0))".to_string(),
            undertow::ocean::Seabed::Flat { depth },
        ),
        (
            "sloped",
            "Some(Plane(depth: 20.0, slope_x: 0.3, slope_y: -0.1))".to_string(),
            undertow::ocean::Seabed::Plane {
                depth,
                slope_x: 0.3,
                slope_y: -0.1,
            },
        ),
        (
            "grid",
            grid,
            undertow::ocean::Seabed::Grid(
                undertow::ocean::Bathymetry::new(xs.to_vec(), xs.to_vec(), grid_z).unwrap(),
            ),
        ),
    ];
    for (name, spec, seabed) in cases {
        let (h0, ..) = seabed.height(0.0, 0.0);
        let top = [0.0, 0.0, h0 + 1.0];
        let text = Setup {
            duration: 6.0,
            solver: "Dopri5(rtol: 1e-3, atol: 1e-6)",
            points: format!("Point(name: \"a\", motion: Fixed({}))", t3(top)),
            tether: tether(
                "Free",
                6.0,
                12,
                &format!(
                    "Polyline([{}, {}])",
                    t3(top),
                    t3([6.0, 0.0, seabed.height(6.0, 0.0).0 + 1.0])
                ),
            ),
            seabed: &spec,
            obstacles: "",
            contact: "Contact()",
            current: "Uniform((0.0, 0.0, 0.0))",
        }
        .text();
        let mut sim = from_text(&text);
        let mut span = sim.span.clone();
        span.outputs = (0..=3000).map(|k| k as f64 * 0.002).collect();
        let mut y = sim.graph.initial_state();
        let mut rec = Deepest {
            seabed,
            elements: 12,
            centre: f64::NEG_INFINITY,
            sphere: 0.0,
            last: 0.0,
        };
        undertow::graph::run(&mut sim.graph, &sim.method, &span, &mut y, &mut rec).unwrap();
        let r = 0.5 * D;
        println!(
            "{name}: deepest sphere penetration {:.3e} m ({:.1} % of the radius), centre at \
             least {:.3e} m above the surface, at rest {:.3e} m (static w / (k_b d) = {:.3e})",
            rec.sphere,
            100.0 * rec.sphere / r,
            -rec.centre,
            rec.last,
            wet_weight() / (KB * D)
        );
        assert!(rec.centre < 0.0, "{name}: a centre went below the seabed");
        assert!(
            rec.sphere < 0.5 * r,
            "{name}: penetration {:.3e} m",
            rec.sphere
        );
        assert!(rec.last > 0.0, "{name}: the tether did not land");
    }
}

/// How close element centres came to a pipe's surface (a cylinder along y through (0, y, zc)).
struct PipeClearance {
    elements: usize,
    zc: f64,
    radius: f64,
    closest: f64,
    over: bool,
}

impl undertow::graph::Recorder for PipeClearance {
    fn row(
        &mut self,
        _g: &mut undertow::graph::Graph,
        _t: f64,
        y: &[f64],
        _row: &[f64],
    ) -> undertow::ode::Flow {
        for i in 0..self.elements {
            let (x, z) = (y[6 * i], y[6 * i + 2]);
            let d = (x * x + (z - self.zc).powi(2)).sqrt() - self.radius;
            self.closest = self.closest.min(d);
            // some element has ridden over the top
            self.over |= x.abs() < 0.05 && z > self.zc;
        }
        undertow::ode::Flow::Continue
    }
}

#[test]
fn tether_dragged_across_a_pipeline_rides_over_it_and_stays_outside() {
    // A 24 m tether between two points 20 m apart, 1 m above a flat seabed, lies on it; both
    // points move across a pipeline (radius 0.25 m, lying on the seabed along y) at 0.2 m/s
    // for 60 s and drag the tether over it.
    let depth = 20.0;
    let radius = 0.25;
    let zc = -depth + radius;
    let z_ends = -depth + 1.0;
    let points = |y: f64, name: &str| {
        format!(
            "Point(name: \"{name}\", motion: Piecewise(start: (-3.0, {y:?}, {z_ends:?}), \
             segments: [(until: 100.0, velocity: (0.2, 0.0, 0.0))]))"
        )
    };
    let elements = 95;
    // laid on the seabed in a V trailing behind the points, its length exactly the tether's
    let z = rest_z(depth);
    let e = (1.0 + (z_ends - z).powi(2)).sqrt();
    let xm = -3.0 - ((12.0 - e).powi(2) - 81.0).sqrt();
    let text = Setup {
        duration: 60.0,
        solver: "Dopri5(rtol: 1e-3, atol: 1e-6)",
        points: format!("{}, {}", points(-10.0, "a"), points(10.0, "b")),
        tether: tether(
            "Mount(at: \"b\")",
            24.0,
            elements,
            &format!(
                "Polyline([(-3.0, -10.0, {z_ends:?}), (-3.0, -9.0, {z:?}), ({xm:?}, 0.0, {z:?}), \
                 (-3.0, 9.0, {z:?}), (-3.0, 10.0, {z_ends:?})])"
            ),
        ),
        seabed: "Some(Flat(depth: 20.0))",
        obstacles: &format!(
            "Obstacle(name: \"pipe\", shape: Cylinder(radius: {radius:?}, length: 100.0), \
             position: (0.0, 0.0, {zc:?}), orientation: (0.0, 0.0, 1.5707963267948966))"
        ),
        contact: "Contact(friction: Friction(axial: Coulomb(mu_static: 0.3, mu_kinetic: 0.3), \
                  lateral: Coulomb(mu_static: 0.5, mu_kinetic: 0.5)))",
        current: "Uniform((0.0, 0.0, 0.0))",
    }
    .text();
    let mut sim = from_text(&text);
    let mut span = sim.span.clone();
    span.outputs = (0..=6000).map(|k| k as f64 * 0.01).collect();
    let mut y = sim.graph.initial_state();
    let mut rec = PipeClearance {
        elements,
        zc,
        radius,
        closest: f64::INFINITY,
        over: false,
    };
    undertow::graph::run(&mut sim.graph, &sim.method, &span, &mut y, &mut rec).unwrap();
    let x_mid = y[6 * (elements / 2)];
    println!(
        "pipeline: closest element centre {:.3e} m outside the pipe's surface (the element's \
         radius is {:.3e} m), an element rode over the top: {}, middle element now at x = {x_mid:.2} m",
        rec.closest,
        0.5 * D,
        rec.over
    );
    assert!(rec.over, "no element went over the pipe");
    assert!(
        x_mid > 1.0,
        "the tether did not cross: middle at x = {x_mid}"
    );
    assert!(rec.closest > 0.0, "an element centre went inside the pipe");
}

#[test]
fn rov_resting_on_its_skids_is_carried_by_a_seabed_reaction_equal_to_its_wet_weight() {
    // A BlueROV2 Heavy (13.5 kg, 0.0134 m^3) in fresh water, 5 cm above a flat seabed on four
    // skid points, settles on them.
    let rho = 1000.0;
    let text = format!(
        "Scene(name: \"rov-on-seabed\", duration: 40.0, gravity: {G:?},
         water: Some(Water(density: {rho:?}, current: Uniform((0.0, 0.0, 0.0)))),
         solver: Dopri5(rtol: 1e-6, atol: 1e-8), output: Output(dt: 0.5),
         points: [], tethers: [],
         bodies: [Body(name: \"rov\", model: Preset(\"bluerov2_heavy\"),
             pose: (position: (0.0, 0.0, -19.8), orientation: (0.0, 0.0, 0.0)),
             contact_points: [
                 ContactPoint(offset: (0.2, 0.2, -0.15), radius: 0.02, area: 0.01),
                 ContactPoint(offset: (0.2, -0.2, -0.15), radius: 0.02, area: 0.01),
                 ContactPoint(offset: (-0.2, 0.2, -0.15), radius: 0.02, area: 0.01),
                 ContactPoint(offset: (-0.2, -0.2, -0.15), radius: 0.02, area: 0.01),
             ])],
         seabed: Some(Flat(depth: 20.0)))"
    );
    let out = run(from_text(&text));
    let wet = (undertow::body::presets::BLUEROV2_MASS
        - rho * undertow::body::presets::BLUEROV2_VOLUME)
        * G;
    let r = &out.rows;
    let reaction = tail_mean(&r.col("rov.seabed_reaction"), 10);
    let on = last_row(&r.col("rov.on_seabed"));
    let e = (reaction - wet) / wet;
    println!(
        "ROV on its skids: wet weight {wet:.4} N, seabed reaction {reaction:.4} N ({on} points \
         in contact), error {e:.2e}; its z {:.5} m",
        last_row(&r.col("rov.z"))
    );
    assert_eq!(on, 4.0);
    assert!(e.abs() < 0.01, "reaction error {e:.3e}");
}

fn last_row(v: &[f64]) -> f64 {
    *v.last().expect("rows")
}

#[test]
fn shipped_seabed_scenes_ground_their_tethers_and_the_pipeline_is_crossed_from_outside() {
    let out = run(load("seabed_touchdown.ron"));
    let r = &out.rows;
    let (on, td) = (
        last_row(&r.col("umbilical.on_seabed")),
        last_row(&r.col("umbilical.touchdown")),
    );
    println!("seabed_touchdown.ron: {on} elements on the seabed, touchdown at {td:.2} m from the surface end");
    assert!(on > 5.0 && td > 100.0 && td < 150.0);
    let out = run(load("pipeline_crossing.ron"));
    let r = &out.rows;
    let force = r.col("excursion.obstacle_force");
    let x = last_row(&r.col("rov.x"));
    println!(
        "pipeline_crossing.ron: ROV at x = {x:.2} m at the end, largest pipeline force on the \
         tether {:.2} N, elements on the seabed at the end {}",
        max_abs(&force),
        last_row(&r.col("excursion.on_seabed"))
    );
    assert!(x > 6.0, "the ROV did not cross the pipeline");
    assert!(
        max_abs(&force) > 0.0,
        "the tether never touched the pipeline"
    );
}

/// The cage-landing scene, rewritten by `edit`, written beside a copy of its bathymetry file
/// (the scene names it by a relative path) and built.
fn cage_landing(edit: impl Fn(String) -> String) -> undertow::scene::Simulation {
    let dir = std::env::temp_dir().join(format!("undertow-cage-landing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bathymetry = "cage_landing_bathymetry.txt";
    std::fs::copy(scene_path(bathymetry), dir.join(bathymetry)).unwrap();
    let text = edit(std::fs::read_to_string(scene_path("cage_landing.ron")).unwrap());
    let file = dir.join("cage_landing.ron");
    std::fs::write(&file, text).unwrap();
    let scene = undertow::scene::load(&file).unwrap_or_else(|e| panic!("{e}"));
    undertow::scene::build(&scene).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn cage_lowered_onto_a_sloped_bathymetry_unloads_the_lift_umbilical_to_its_own_weight() {
    // The shipped scene in still water (no waves, no current), so that the static answer is a
    // vertical hanging line: once the seabed carries the cage, the top tension is the wet weight
    // of the umbilical's height h above its cage mount, w h (its slack bottom adds a few newtons,
    // measured as the tension at the cage), and the seabed carries the cage's wet weight.
    let replace = |s: String, from: &str, to: &str| {
        assert!(s.contains(from), "the scene no longer has `{from}`");
        s.replace(from, to)
    };
    let sim = cage_landing(|s| {
        let s = replace(
            s,
            "current: Uniform((-0.3, 0.0, 0.0))",
            "current: Uniform((0.0, 0.0, 0.0))",
        );
        let i = s
            .find("waves: Some(Regular(amplitude: 0.25")
            .expect("the vessel's waves");
        let j = i + s[i..].find("),\n").unwrap() + 2;
        format!("{}waves: None,{}", &s[..i], &s[j..])
    });
    let out = run(sim);
    let r = &out.rows;
    let rho = 1025.0;
    let w = (1.5 - rho * std::f64::consts::PI * 0.03 * 0.03 / 4.0) * G;
    let cage_wet = (800.0 - rho * 0.4) * G;
    let (z_top, z_cage) = (last_row(&r.col("vessel.z")), last_row(&r.col("cage.z")));
    let h = z_top - (z_cage + 0.5);
    let top = tail_mean(&r.col("lift.tension_from"), 50);
    let bottom = tail_mean(&r.col("lift.tension_to"), 50);
    let reaction = tail_mean(&r.col("cage.seabed_reaction"), 50);
    let skids = last_row(&r.col("cage.on_seabed"));
    let before = r.col("lift.tension_from")[r.col("t").iter().position(|&t| t >= 4.0).unwrap()];
    let e_top = (top - w * h) / (w * h);
    let e_reaction = (reaction + bottom - cage_wet) / cage_wet;
    println!(
        "cage landing: top tension {before:.1} N hanging, {top:.2} N landed against w h = \
         {:.2} N ({e_top:+.3e}); tension at the cage {bottom:.2} N; seabed reaction {reaction:.1} N \
         + {bottom:.2} N against the cage's wet weight {cage_wet:.1} N ({e_reaction:+.3e}); \
         {skids} skids down, cage at z = {z_cage:.4} m",
        w * h
    );
    assert!(
        before > cage_wet,
        "the cage was not hanging before: {before} N"
    );
    assert_eq!(skids, 4.0);
    assert!(e_top.abs() < 0.01, "top tension error {e_top:.3e}");
    assert!(
        bottom < 0.01 * cage_wet,
        "the umbilical still carries the cage: {bottom} N"
    );
    // the excursion tether's pull (a few newtons) is the rest
    assert!(
        e_reaction.abs() < 0.01,
        "seabed reaction error {e_reaction:.3e}"
    );
}

#[test]
fn shipped_cage_landing_scene_lands_the_cage_in_waves() {
    let out = run(cage_landing(|s| s));
    let r = &out.rows;
    let cage_wet = (800.0 - 1025.0 * 0.4) * G;
    let reaction = tail_mean(&r.col("cage.seabed_reaction"), 50);
    let skids = last_row(&r.col("cage.on_seabed"));
    println!(
        "cage_landing.ron: {skids} skids down, seabed reaction {reaction:.1} N (wet weight \
         {cage_wet:.1} N), top tension at the end {:.1} N",
        last_row(&r.col("lift.tension_from"))
    );
    assert_eq!(skids, 4.0);
    assert!((reaction - cage_wet).abs() < 0.05 * cage_wet);
}

#[test]
fn catenary_started_at_equilibrium_on_the_seabed_is_the_grounded_closed_form_and_stays_still() {
    // The grounded catenary's scene with its hand-laid polyline replaced by `Equilibrium`: the
    // static solve rests the laid part on the seabed (the contact law's normal reaction at rest),
    // so the run starts on the closed form and does not move.
    let elements = 239;
    let text = catenary_scene(elements, 10.0, "Contact()", 0.0);
    let i = text.find("initial_shape: Polyline(").expect("the polyline");
    let j = i + text[i..].find("]),").unwrap() + 3;
    let text = format!("{}initial_shape: Equilibrium,{}", &text[..i], &text[j..]);
    let sim = from_text(&text);
    let y0 = sim.graph.initial_state();
    let out = run(sim);
    let w = wet_weight();
    let h = -rest_z(DEPTH);
    let (hz, laid, top) = grounded_catenary(LENGTH, h, SPAN, w);
    let r = &out.rows;
    let (t_top, reaction) = (
        r.col("line.tension_to")[0],
        r.col("line.seabed_reaction")[0],
    );
    let h_anchor = r.col("line.force_from_x")[0].abs();
    let (e_top, e_laid, e_h) = (
        (t_top - top) / top,
        (reaction / w - laid) / laid,
        (h_anchor - hz) / hz,
    );
    // largest element speed and displacement over the run
    let y1 = &out.y;
    let moved = (0..elements)
        .map(|k| {
            (0..3)
                .map(|a| (y1[6 * k + a] - y0[6 * k + a]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max);
    let speed = (0..elements)
        .map(|k| (3..6).map(|a| y1[6 * k + a].powi(2)).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    println!(
        "grounded catenary at Equilibrium: top {t_top:.3} N against {top:.3} ({e_top:+.2e}), laid \
         (reaction / w) {:.4} m against {laid:.4} ({e_laid:+.2e}), H {h_anchor:.3} against {hz:.3} \
         ({e_h:+.2e}); after 10 s the elements moved at most {moved:.2e} m and move at most \
         {speed:.2e} m/s",
        reaction / w
    );
    assert!(e_top.abs() < 0.01, "top tension error {e_top:.3e}");
    assert!(e_laid.abs() < 0.01, "laid length error {e_laid:.3e}");
    assert!(e_h.abs() < 0.01, "horizontal tension error {e_h:.3e}");
    assert!(moved < 1e-6, "the line moved {moved} m");
    assert!(speed < 1e-5, "the line moves at {speed} m/s");
}
