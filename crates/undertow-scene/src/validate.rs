//! Checks every value of a parsed scene against its physical range and the scene's own
//! cross-references (names, mounts, shapes, winch schedules).
//!
//! Validation works on the parsed [`SceneFile`] and reports [`Issue`]s by field path;
//! [`crate::load()`] then finds each path in the source text to give it a line and column.

use std::collections::HashSet;

use crate::limits::{excesses, Limits};
use crate::schema::*;

mod terrain;
pub use terrain::{MAX_OBSTACLES, MAX_TRIANGLES};

/// Relative tolerance on lengths compared against the tether's length (the spec's polyline,
/// written with 7 significant digits, is 3e-7 m shorter than its 100 m tether).
const LENGTH_RTOL: f64 = 1e-6;

/// How close (m) a polyline's first vertex must be to the `from` mount's start position.
const MOUNT_TOL: f64 = 1e-6;

/// One problem found by validation, before it is given a position in the source.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Issue {
    /// Path of the field, e.g. `tethers[0].length`.
    pub field: String,
    /// The value, formatted from the parsed scene.
    pub value: String,
    /// Whether the value's text in the source should be shown instead of [`Issue::value`]
    /// (true for plain values, false where `value` is derived, e.g. a computed length).
    pub show_source: bool,
    /// What was expected, in plain words.
    pub expected: String,
}

/// Checks every value of `scene` with the default [`Limits`]; returns all problems found, in
/// file order (empty: valid).
pub fn validate(scene: &SceneFile) -> Vec<Issue> {
    validate_with(scene, &Limits::default(), false)
}

/// Checks every value of `scene`, then (if they are all valid) the resources it implies against
/// `limits`; `nodes`: `nodes.csv` is written even if the scene does not ask for it.
pub fn validate_with(scene: &SceneFile, limits: &Limits, nodes: bool) -> Vec<Issue> {
    let mut v = Checker::default();
    v.scene(scene);
    if v.issues.is_empty() {
        let nodes = nodes || scene.output.nodes || scene.output.figures.any();
        for e in excesses(scene, limits, nodes) {
            v.bad_derived(&e.field, e.value.clone(), e.expected());
        }
    }
    v.issues
}

/// Formats a number as the file would write it.
fn num(x: f64) -> String {
    format!("{x:?}")
}

/// Formats a computed number to 6 decimals, without trailing zeros (keeps one).
fn short(x: f64) -> String {
    if !x.is_finite() {
        return num(x);
    }
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0');
    if s.ends_with('.') {
        format!("{s}0")
    } else {
        s.to_string()
    }
}

fn vec3(p: Vec3) -> String {
    format!("({}, {}, {})", short(p[0]), short(p[1]), short(p[2]))
}

fn distance(a: Vec3, b: Vec3) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[derive(Default)]
struct Checker {
    issues: Vec<Issue>,
}

impl Checker {
    fn bad(&mut self, field: &str, value: String, expected: impl Into<String>) {
        self.issues.push(Issue {
            field: field.to_string(),
            value,
            show_source: true,
            expected: expected.into(),
        });
    }

    fn bad_derived(&mut self, field: &str, value: String, expected: impl Into<String>) {
        self.issues.push(Issue {
            field: field.to_string(),
            value,
            show_source: false,
            expected: expected.into(),
        });
    }

    fn finite(&mut self, field: &str, x: f64, what: &str) -> bool {
        if x.is_finite() {
            return true;
        }
        self.bad(field, num(x), format!("a finite number ({what})"));
        false
    }

    /// x > 0 and finite.
    fn positive(&mut self, field: &str, x: f64, what: &str) -> bool {
        if !self.finite(field, x, what) {
            return false;
        }
        if x > 0.0 {
            return true;
        }
        self.bad(field, num(x), format!("a number > 0 ({what})"));
        false
    }

    /// x >= 0 and finite.
    fn non_negative(&mut self, field: &str, x: f64, what: &str) -> bool {
        if !self.finite(field, x, what) {
            return false;
        }
        if x >= 0.0 {
            return true;
        }
        self.bad(field, num(x), format!("a number >= 0 ({what})"));
        false
    }

    fn finite_vec(&mut self, field: &str, p: impl Into<Vec3>, what: &str) -> bool {
        let p: Vec3 = p.into();
        let mut ok = true;
        for (i, x) in p.iter().enumerate() {
            ok &= self.finite(&format!("{field}[{i}]"), *x, what);
        }
        ok
    }

    /// A name usable as a mount reference and in output column names (`<name>.x`).
    fn name(&mut self, field: &str, name: &str, seen: &mut HashSet<String>, kind: &str) {
        let value = format!("{name:?}");
        if name.is_empty() {
            self.bad(field, value, format!("a non-empty {kind} name"));
        } else if let Some(c) = name
            .chars()
            .find(|c| matches!(c, '.' | ',' | '"') || c.is_whitespace() || c.is_control())
        {
            self.bad(
                field,
                value,
                format!(
                    "a {kind} name without {c:?}: names become output column names \
                     (`<name>.x`), so they may not hold '.', ',', '\"' or white space"
                ),
            );
        } else if !seen.insert(name.to_string()) {
            self.bad(
                field,
                value,
                format!(
                    "a unique {kind} name: a point, body or tether is already called {name:?} \
                     (names share one namespace: summary.json and the figures look them up)"
                ),
            );
        }
    }

    fn scene(&mut self, s: &SceneFile) {
        if s.name.trim().is_empty() {
            self.bad("name", format!("{:?}", s.name), "a non-empty scene name");
        }
        let duration_ok = self.positive("duration", s.duration, "the simulated time span, s");
        self.non_negative("gravity", s.gravity, "magnitude of gravity, m/s^2");
        if let Some(w) = &s.water {
            self.water(w);
        }
        self.solver(&s.solver, duration_ok.then_some(s.duration));
        if self.positive("output.dt", s.output.dt, "interval between output rows, s")
            && duration_ok
            && s.output.dt > s.duration
        {
            self.bad(
                "output.dt",
                num(s.output.dt),
                format!("an interval <= duration ({} s)", num(s.duration)),
            );
        }
        for (field, value, expected) in crate::controllers::check_values(s) {
            self.bad(&field, value, expected);
        }
        let mut names = HashSet::new();
        for (i, p) in s.points.iter().enumerate() {
            self.point(&format!("points[{i}]"), p, &mut names);
        }
        for (i, b) in s.bodies.iter().enumerate() {
            self.name(
                &format!("bodies[{i}].name"),
                &b.name,
                &mut names,
                "point or body",
            );
        }
        for (i, t) in s.tethers.iter().enumerate() {
            self.tether(&format!("tethers[{i}]"), t, s, &mut names);
        }
        self.terrain(s);
    }

    fn water(&mut self, w: &Water) {
        // 0 is allowed: the spec's vacuum is `water: None` or density 0.
        self.non_negative("water.density", w.density, "water density, kg/m^3");
        if !w.free_surface && w.waves.is_some() {
            self.bad_derived(
                "water.free_surface",
                "false".into(),
                "true where the scene has `water.waves` (waves need a surface)",
            );
        }
        match &w.current {
            Current::Uniform(v) => {
                self.finite_vec("water.current", *v, "current velocity, m/s");
            }
            Current::Profile(table) => {
                if table.is_empty() {
                    self.bad_derived(
                        "water.current",
                        "Profile([])".into(),
                        "a profile with at least one (z, (vx, vy, vz)) entry",
                    );
                }
                let mut prev_z = f64::NEG_INFINITY;
                for (i, (z, v)) in table.iter().enumerate() {
                    let f = format!("water.current[{i}]");
                    let z_ok = self.finite(&format!("{f}[0]"), *z, "height z of the entry, m");
                    self.finite_vec(&format!("{f}[1]"), *v, "current velocity, m/s");
                    if z_ok {
                        if *z <= prev_z {
                            self.bad(
                                &format!("{f}[0]"),
                                num(*z),
                                format!(
                                    "heights z strictly increasing down the list \
                                     (the entry before is at z = {})",
                                    num(prev_z)
                                ),
                            );
                        }
                        prev_z = *z;
                    }
                }
            }
        }
    }

    fn solver(&mut self, solver: &Solver, duration: Option<f64>) {
        match solver {
            Solver::Dopri5 { rtol, atol, h_max }
            | Solver::Auto { rtol, atol, h_max }
            | Solver::Implicit {
                rtol, atol, h_max, ..
            } => {
                for (f, x) in [("solver.rtol", *rtol), ("solver.atol", *atol)] {
                    if self.positive(f, x, "an error tolerance") && x >= 1.0 {
                        self.bad(f, num(x), "a tolerance < 1");
                    }
                }
                if let Some(h) = h_max {
                    self.positive("solver.h_max", *h, "largest step, s");
                }
            }
            Solver::Rk4 { h } | Solver::SymplecticEuler { h } => {
                if self.positive("solver.h", *h, "fixed step, s") {
                    if let Some(d) = duration.filter(|d| h > d) {
                        self.bad(
                            "solver.h",
                            num(*h),
                            format!("a step <= duration ({} s)", num(d)),
                        );
                    }
                }
            }
        }
    }

    fn point(&mut self, f: &str, p: &PointSpec, names: &mut HashSet<String>) {
        self.name(&format!("{f}.name"), &p.name, names, "point");
        match &p.motion {
            MotionSpec::Fixed(x) => {
                self.finite_vec(&format!("{f}.motion"), *x, "position, m");
            }
            MotionSpec::Piecewise {
                start,
                segments,
                ramp,
            } => {
                self.finite_vec(&format!("{f}.motion.start"), *start, "position, m");
                self.segments(&format!("{f}.motion.segments"), segments);
                if let Some(r) = ramp {
                    self.ramp(&format!("{f}.motion"), *r, segments);
                }
            }
            MotionSpec::Harmonic {
                mean,
                components,
                ramp,
                drift,
            } => {
                let g = format!("{f}.motion");
                self.finite_vec(&format!("{g}.mean"), *mean, "mean position, m");
                if components.is_empty() {
                    self.bad(
                        &format!("{g}.components"),
                        "[]".into(),
                        "at least one harmonic component",
                    );
                }
                for (i, c) in components.iter().enumerate() {
                    let h = format!("{g}.components[{i}]");
                    self.finite_vec(&format!("{h}.amplitude"), c.amplitude, "amplitude, m");
                    self.positive(&format!("{h}.period"), c.period, "period, s");
                    self.finite(&format!("{h}.phase"), c.phase, "phase, rad");
                }
                if let Some(r) = ramp {
                    self.positive(&format!("{g}.ramp"), *r, "ramp-in time, s");
                }
                self.segments(&format!("{g}.drift"), drift);
            }
        }
    }

    /// Velocity segments: `until` finite and strictly increasing from > 0, velocities finite.
    fn segments(&mut self, f: &str, segments: &[VelocitySegment]) {
        let mut prev = 0.0;
        for (i, s) in segments.iter().enumerate() {
            let g = format!("{f}[{i}]");
            let until = format!("{g}.until");
            if self.finite(&until, s.until, "end time of the segment, s") {
                if s.until <= prev {
                    let what = if i == 0 {
                        "an end time > 0 s".to_string()
                    } else {
                        format!(
                            "an end time after the previous segment's ({} s): \
                             `until` must strictly increase",
                            num(prev)
                        )
                    };
                    self.bad(&until, num(s.until), what);
                }
                prev = prev.max(s.until);
            }
            self.finite_vec(&format!("{g}.velocity"), s.velocity, "velocity, m/s");
        }
    }

    /// A piecewise motion's blend duration: > 0, finite, and short enough that the blends
    /// (centred on each segment's `until`) neither overlap nor start before t = 0.
    fn ramp(&mut self, f: &str, ramp: f64, segments: &[VelocitySegment]) {
        let field = format!("{f}.ramp");
        if !self.positive(&field, ramp, "blend duration of each velocity switch, s") {
            return;
        }
        let mut prev = 0.0;
        for (i, s) in segments.iter().enumerate() {
            let g = format!("{f}.segments[{i}]");
            let (room, why) = if i == 0 {
                (
                    2.0 * s.until,
                    format!(
                        "{g} ends at {} s, and the blend there would start before t = 0",
                        num(s.until)
                    ),
                )
            } else {
                (
                    s.until - prev,
                    format!(
                        "{g} ({} to {} s) is {} s long, and the blends at its two ends would \
                         overlap",
                        num(prev),
                        num(s.until),
                        num(s.until - prev)
                    ),
                )
            };
            if ramp > room {
                let what = format!("a blend duration of at most {} s: {why}", num(room));
                self.bad(&field, num(ramp), what);
                return;
            }
            prev = s.until;
        }
    }

    /// Checks a mount; returns the start position of the point it names, or of the attachment
    /// point on the body it names.
    fn mount(&mut self, f: &str, end: &End, scene: &SceneFile) -> Option<Vec3> {
        let End::Mount { at, offset } = end else {
            return None;
        };
        let point = scene.points.iter().find(|p| &p.name == at);
        let body = scene.bodies.iter().find(|b| &b.name == at);
        if point.is_none() && body.is_none() {
            let known: Vec<String> = scene
                .points
                .iter()
                .map(|p| format!("{:?}", p.name))
                .chain(scene.bodies.iter().map(|b| format!("{:?}", b.name)))
                .collect();
            let list = if known.is_empty() {
                "the scene has none".to_string()
            } else {
                format!("one of {}", known.join(", "))
            };
            self.bad(
                &format!("{f}.at"),
                format!("{at:?}"),
                format!("the name of a point or body ({list})"),
            );
        }
        if let Some(o) = offset {
            if point.is_some() {
                self.bad(
                    &format!("{f}.offset"),
                    vec3(*o),
                    "no offset on a point mount: an offset is in body axes, and a point has none",
                );
            } else {
                self.finite_vec(&format!("{f}.offset"), *o, "offset in body axes, m");
            }
        }
        if let Some(p) = point {
            return Some(p.motion.start().into());
        }
        body.map(|b| crate::build::body_point_start(b, offset.unwrap_or([0.0; 3])))
    }

    fn tether(&mut self, f: &str, t: &TetherSpec, scene: &SceneFile, names: &mut HashSet<String>) {
        self.name(&format!("{f}.name"), &t.name, names, "tether");
        if matches!(t.from, End::Free) {
            self.bad(
                &format!("{f}.from"),
                "Free".into(),
                "Mount(at: \"...\"): a tether's `from` end must be mounted (only `to` may be Free)",
            );
        }
        let from = self.mount(&format!("{f}.from"), &t.from, scene);
        let to = self.mount(&format!("{f}.to"), &t.to, scene);
        let length_ok = self.positive(&format!("{f}.length"), t.length, "full length, m");
        let el = format!("{f}.elements");
        if t.elements == 0 {
            self.bad(&el, "0".into(), "at least 1 element");
        }
        self.positive(&format!("{f}.diameter"), t.diameter, "outer diameter, m");
        self.positive(
            &format!("{f}.linear_density"),
            t.linear_density,
            "mass per unit length, kg/m",
        );
        for (k, c) in [("normal", t.drag.normal), ("tangential", t.drag.tangential)] {
            self.non_negative(&format!("{f}.drag.{k}"), c, "drag coefficient");
        }
        if t.drag.lateral != 0.0 {
            self.bad(
                &format!("{f}.drag.lateral"),
                num(t.drag.lateral),
                "0 (or leave it out): in the element's natural frame the relative velocity has no \
                 lateral component (k is normal to it), so a lateral coefficient cannot act; the \
                 normal coefficient covers every direction across a round tether",
            );
        }
        match t.added_mass {
            AddedMass::Isotropic(c) => {
                self.non_negative(&format!("{f}.added_mass"), c, "added-mass coefficient C_a");
            }
            AddedMass::PerDirection { normal, axial } => {
                self.non_negative(
                    &format!("{f}.added_mass"),
                    normal,
                    "normal added-mass coefficient",
                );
                self.non_negative(
                    &format!("{f}.added_mass"),
                    axial,
                    "axial added-mass coefficient",
                );
            }
        }
        self.model(&format!("{f}.model"), &t.model);
        if length_ok {
            self.shape(f, t, from, to);
            if let Some(w) = &t.winch {
                self.winch(&format!("{f}.winch"), w, t, scene.duration);
            }
        }
    }

    fn model(&mut self, f: &str, m: &TetherModelSpec) {
        match m {
            TetherModelSpec::Aceam { t0, t1, ends, .. } => {
                self.positive(
                    &format!("{f}.t0"),
                    *t0,
                    "reference model time constant T0, s",
                );
                self.positive(
                    &format!("{f}.t1"),
                    *t1,
                    "reference model time constant T1, s",
                );
                if let Ends::Spring { k } = ends {
                    self.positive(&format!("{f}.ends.k"), *k, "end-link proportional gain, N");
                }
            }
            TetherModelSpec::LumpedMass { stiffness, damping } => {
                self.positive(&format!("{f}.stiffness"), *stiffness, "axial stiffness, N");
                self.non_negative(&format!("{f}.damping"), *damping, "axial damping, N*s");
            }
        }
    }

    fn shape(&mut self, f: &str, t: &TetherSpec, from: Option<Vec3>, to: Option<Vec3>) {
        let g = format!("{f}.initial_shape");
        // what is laid out: the released part (the rest is on the drum)
        let length = t.released_at_start();
        let what = if length < t.length {
            format!("the tether's released length {} m", num(length))
        } else {
            format!("the tether's length {} m", num(length))
        };
        match &t.initial_shape {
            InitialShape::Polyline(vertices) => {
                if vertices.len() < 2 {
                    self.bad(
                        &g,
                        format!("[{} vertices]", vertices.len()),
                        "a polyline with at least 2 vertices",
                    );
                    return;
                }
                let mut ok = true;
                for (i, p) in vertices.iter().enumerate() {
                    ok &= self.finite_vec(&format!("{g}[{i}]"), *p, "vertex, m");
                }
                if !ok {
                    return;
                }
                if let Some(start) = from {
                    let d = distance(vertices[0], start);
                    if d > MOUNT_TOL {
                        self.bad(
                            &format!("{g}[0]"),
                            vec3(vertices[0]),
                            format!(
                                "the `from` mount's start position {} (the tether is laid \
                                 along the polyline from its first vertex; this one is {} m away)",
                                vec3(start),
                                short(d)
                            ),
                        );
                        return;
                    }
                }
                let total: f64 = vertices.windows(2).map(|w| distance(w[0], w[1])).sum();
                if total < length * (1.0 - LENGTH_RTOL) {
                    self.bad_derived(
                        &g,
                        format!("a {}-vertex polyline", vertices.len()),
                        format!(
                            "a polyline at least as long as the tether: initial_shape polyline \
                             is {} m long, shorter than {what}",
                            short(total),
                        ),
                    );
                    return;
                }
                if let Some(target) = to {
                    let end = point_along(vertices, length);
                    let d = distance(end, target);
                    if d > MOUNT_TOL.max(LENGTH_RTOL * length) {
                        self.bad_derived(
                            &g,
                            format!("a polyline on which the tether ends at {}", vec3(end)),
                            format!(
                                "a polyline along which {what} ends at the `to` mount's start \
                                 position {} (it ends {} m away)",
                                vec3(target),
                                short(d)
                            ),
                        );
                    }
                }
            }
            InitialShape::Straight => {
                if let (Some(a), Some(b)) = (from, to) {
                    let d = distance(a, b);
                    if d > length * (1.0 + LENGTH_RTOL) {
                        self.bad_derived(
                            &g,
                            format!("Straight between mounts {} m apart", short(d)),
                            format!(
                                "mounts no farther apart than {what} (they start {} m apart)",
                                short(d)
                            ),
                        );
                    } else if d < MOUNT_TOL {
                        self.bad_derived(
                            &g,
                            "Straight between mounts at the same position".into(),
                            "a Polyline: both mounts start at the same position, so a straight \
                             tether has no direction",
                        );
                    }
                }
            }
            InitialShape::Equilibrium => {
                if length < t.length {
                    self.bad(
                        &g,
                        "Equilibrium".into(),
                        format!(
                            "Straight or Polyline: the winch starts with {what} released, and \
                             Equilibrium needs the whole tether released"
                        ),
                    );
                }
                if let (Some(a), Some(b)) = (from, to) {
                    let d = distance(a, b);
                    let rigid = matches!(
                        t.model,
                        TetherModelSpec::Aceam {
                            ends: Ends::Constraint,
                            ..
                        }
                    );
                    if rigid && d > length * (1.0 + LENGTH_RTOL) {
                        self.bad_derived(
                            &g,
                            format!("Equilibrium between mounts {} m apart", short(d)),
                            format!(
                                "mounts no farther apart than {what}: its links are held at \
                                 their length (they start {} m apart)",
                                short(d)
                            ),
                        );
                    } else if d < MOUNT_TOL {
                        self.bad_derived(
                            &g,
                            "Equilibrium between mounts at the same position".into(),
                            "mounts at different positions",
                        );
                    }
                }
            }
        }
    }

    fn winch(&mut self, f: &str, w: &WinchSpec, t: &TetherSpec, duration: f64) {
        if w.at == WinchEnd::To && matches!(t.to, End::Free) {
            self.bad(
                &format!("{f}.at"),
                "To".into(),
                "From: the `to` end is Free, so there is no drum there",
            );
        }
        let min_ok = match w.min_length {
            Some(m) => {
                let f = format!("{f}.min_length");
                self.non_negative(&f, m, "shortest released length, m")
                    && (m <= t.length
                        || self.fail(
                            &f,
                            num(m),
                            format!("at most the tether's length {} m", num(t.length)),
                        ))
            }
            None => true,
        };
        let max_ok = match w.max_length {
            Some(m) => {
                let f = format!("{f}.max_length");
                self.positive(&f, m, "longest released length, m")
                    && (m >= t.length
                        || self.fail(
                            &f,
                            num(m),
                            format!(
                                "at least the tether's length {} m (the drum must hold what is \
                                 released at the start)",
                                num(t.length)
                            ),
                        ))
            }
            None => true,
        };
        let initial_ok = match w.initial_length {
            Some(l0) => {
                let f = format!("{f}.initial_length");
                self.positive(&f, l0, "released length at the start, m")
                    && (l0 <= t.length
                        || self.fail(
                            &f,
                            num(l0),
                            format!(
                                "at most the tether's length {} m (the rest is on the drum)",
                                num(t.length)
                            ),
                        ))
                    && (w.min_length.is_none_or(|m| l0 >= m)
                        || self.fail(
                            &f,
                            num(l0),
                            format!("at least min_length {} m", num(w.min_length.unwrap_or(0.0))),
                        ))
            }
            None => true,
        };
        let rate_limit = match w.max_rate {
            Some(r) => self
                .positive(&format!("{f}.max_rate"), r, "largest winch speed, m/s")
                .then_some(r),
            None => None,
        };
        if let Some(a) = w.max_accel {
            self.positive(
                &format!("{f}.max_accel"),
                a,
                "largest winch acceleration, m/s^2",
            );
        }
        if let Some(c) = w.coil_floor {
            let field = format!("{f}.coil_floor");
            let what = "the drum link's shortest given length, a fraction of a link";
            if self.non_negative(&field, c, what) && c >= 1.0 {
                self.bad(&field, num(c), format!("a number < 1 ({what})"));
            }
        }
        let mut prev_until = 0.0_f64;
        let mut ok = true;
        for (i, s) in w.segments.iter().enumerate() {
            let g = format!("{f}.segments[{i}]");
            let from_ok = self.non_negative(&format!("{g}.from"), s.from, "start time, s");
            let until_ok = self.finite(&format!("{g}.until"), s.until, "end time, s");
            let rate_ok = self.finite(&format!("{g}.rate"), s.rate, "winch rate, m/s");
            ok &= from_ok && until_ok && rate_ok;
            if from_ok && s.from < prev_until {
                ok = false;
                self.bad(
                    &format!("{g}.from"),
                    num(s.from),
                    format!(
                        "a start time >= the previous segment's end ({} s): segments may not \
                         overlap and must be in time order",
                        num(prev_until)
                    ),
                );
            }
            if from_ok && until_ok {
                if s.until <= s.from {
                    ok = false;
                    self.bad(
                        &format!("{g}.until"),
                        num(s.until),
                        format!("an end time after the segment's start ({} s)", num(s.from)),
                    );
                }
                prev_until = prev_until.max(s.until);
            }
            if let (true, Some(r)) = (rate_ok, rate_limit) {
                if s.rate.abs() > r {
                    self.bad(
                        &format!("{g}.rate"),
                        num(s.rate),
                        format!("|rate| <= max_rate ({} m/s)", num(r)),
                    );
                }
            }
        }
        if !(ok && min_ok && max_ok && initial_ok) {
            return;
        }
        // The released length as the drum runs it (ramped at max_accel): monotonic between the
        // drum's phase boundaries, so its extremes over the run are found there.
        let drum = w.drum(duration);
        let ((l_min, t_min), (l_max, t_max)) = drum.extremes(t.released_at_start(), duration);
        // the segment that was running (or whose ramp was) when the extreme was reached
        let segment = |at: f64| {
            let i = w.segments.iter().rposition(|s| s.from < at).unwrap_or(0);
            (format!("{f}.segments[{i}].rate"), num(w.segments[i].rate))
        };
        // The tether starts fully released: whatever the drum could hold, no more than its
        // `length` can be paid out (there are no more elements).
        let max = t.length;
        if l_max > max * (1.0 + 1e-12) {
            let holds = match w.max_length {
                Some(m) if m > t.length => format!(
                    "the tether's length {} m (it starts fully released; the drum could hold \
                     max_length {} m, but the tether has no more)",
                    num(t.length),
                    num(m)
                ),
                _ => format!(
                    "the tether's length {} m (it starts fully released)",
                    num(t.length)
                ),
            };
            let (g, v) = segment(t_max);
            self.bad(
                &g,
                v,
                format!(
                    "a schedule that pays out at most {holds}; by t = {} s this one has paid out \
                     to {} m",
                    short(t_max),
                    short(l_max)
                ),
            );
            return;
        }
        let too_short = match w.min_length {
            Some(m) => l_min < m * (1.0 - 1e-12),
            None => l_min <= 0.0,
        };
        if too_short {
            let floor = match w.min_length {
                Some(m) => format!(">= min_length {} m", num(m)),
                None => "> 0 m (no min_length)".to_string(),
            };
            let (g, v) = segment(t_min);
            self.bad(
                &g,
                v,
                format!(
                    "a schedule that keeps the released length {floor}; by t = {} s this one has \
                     hauled in to {} m",
                    short(t_min),
                    short(l_min)
                ),
            );
        }
    }

    /// Records a problem and returns false (for use in `&&` chains).
    fn fail(&mut self, field: &str, value: String, expected: String) -> bool {
        self.bad(field, value, expected);
        false
    }
}

/// The point at arc length `s` (m) along the polyline (its last vertex if `s` is beyond it).
fn point_along(vertices: &[Vec3], s: f64) -> Vec3 {
    let mut left = s;
    for w in vertices.windows(2) {
        let d = distance(w[0], w[1]);
        if left <= d && d > 0.0 {
            let a = left / d;
            return [
                w[0][0] + a * (w[1][0] - w[0][0]),
                w[0][1] + a * (w[1][1] - w[0][1]),
                w[0][2] + a * (w[1][2] - w[0][2]),
            ];
        }
        left -= d;
    }
    vertices.last().copied().unwrap_or([0.0; 3])
}
