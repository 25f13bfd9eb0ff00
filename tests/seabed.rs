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
    let motion = |p: [f64; 3]| {
        if drift == 0.0 {
            format!("Fixed(({:?}, {:?}, {:?}))", p[0], p[1], p[2])
        } else {
            format!(
                "Piecewise(start: ({:?}, {:?}, {:?}), segments: [(until: {duration:?}, velocity: ({drift:?}, 0.0, 0.0))])",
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
    let out = run(from_text(&catenary_scene(elements, 120.0, "Contact()", 0.0)));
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
