//! The tether as a component of the scene graph: its state, ports, outputs and statistics, and
//! one evaluation of its right-hand side around the passes of the other files.

use nalgebra::Vector3;
use undertow_core::{Component, Env, InputError, InputSpec, PortId, Ports, RhsError, Role};

use super::{Tether, STRIDE};
use crate::params::{Ends, InternalModel};

/// The tether's output columns (`<tether>.<column>` in timeseries.csv, docs/outputs.md), in
/// the order of [`Component::outputs`]; a tether with seabed or obstacle contact appends
/// [`crate::contact::COLUMNS`].
pub const OUTPUT_COLUMNS: [&str; 14] = [
    "tension_from",
    "tension_to",
    "force_from_x",
    "force_from_y",
    "force_from_z",
    "force_to_x",
    "force_to_y",
    "force_to_z",
    "length",
    "paid_out",
    "length_error",
    "max_link_error",
    "slack_links",
    "released_elements",
];

impl Tether {
    /// Largest relative error |l - l_g| / l_g over the links held by the regulator (or, for
    /// LMS, over all released links) in the last evaluation.
    fn link_error(&self, first: usize) -> f64 {
        let d = &self.data;
        let (lo, hi) = match self.params.model {
            InternalModel::Aceam {
                ends: Ends::Spring { .. },
                ..
            } => (first + 1, self.n.saturating_sub(1)),
            // every link is held (constraint ends) or a spring (LMS); on a winch, the partly
            // coiled link's relative error is meaningless as its given length goes to zero
            _ if self.winch.is_some() => (first + 1, self.links - 1),
            _ => (first, self.links - 1),
        };
        (lo..=hi.min(self.links - 1))
            .filter(|&k| k < self.links)
            .map(|k| {
                let lg = self.given(k);
                ((d.len[k] - lg) / lg).abs()
            })
            .fold(0.0, f64::max)
    }
}

impl Component for Tether {
    fn name(&self) -> &str {
        &self.params.name
    }

    fn role(&self) -> Role {
        Role::Edge
    }

    fn boxed_clone(&self) -> Box<dyn Component> {
        Box::new(self.clone())
    }

    fn state_len(&self) -> usize {
        STRIDE * self.n
    }

    fn initial_state(&self, y: &mut [f64]) {
        for i in 0..self.n {
            let j = self.layout.element(i);
            let p = self.params.initial_positions[j];
            let v = self
                .params
                .initial_velocities
                .get(j)
                .copied()
                .unwrap_or_else(Vector3::zeros);
            y[STRIDE * i..STRIDE * (i + 1)].copy_from_slice(&[p.x, p.y, p.z, v.x, v.y, v.z]);
        }
    }

    fn kinematic_mask(&self, mask: &mut [bool]) {
        for (i, m) in mask.iter_mut().enumerate() {
            *m = i % STRIDE < 3;
        }
    }

    fn describe(&self, index: usize) -> String {
        const NAMES: [&str; 6] = ["x", "y", "z", "vx", "vy", "vz"];
        // numbered from the scene's `from` end
        let element = self.layout.element(index / STRIDE) + 1;
        format!(
            "tether {}, element {element}, {}",
            self.params.name,
            NAMES[index % STRIDE]
        )
    }

    fn ports(&self) -> Vec<PortId> {
        std::iter::once(self.from).chain(self.to).collect()
    }

    fn force_depends_on_acceleration(&self, port: PortId) -> bool {
        // a regulated end link's tension follows from the acceleration its port is given
        matches!(
            self.params.model,
            InternalModel::Aceam {
                ends: Ends::Constraint,
                ..
            }
        ) && self.ports().contains(&port)
    }

    fn jacobian_bandwidth(&self) -> Option<(usize, usize)> {
        // LMS couples each element to its neighbours only. In the interleaved layout the
        // acceleration rows of element i (6i + 3 .. 6i + 5) reach the position of i - 1 (from
        // column 6i - 6: 11 below the diagonal) and that of i + 1 (to 6i + 8: 5 above); only
        // axial damping reaches the neighbours' velocities (to 6i + 11: 8 above). Declaring
        // the damped band for an undamped tether would cost 3 needless evaluations of the 17
        // per Jacobian. A regulator's solve couples every element: dense (the exact
        // regulator for rods gives the implicit scheme its augmented Jacobian instead, which
        // is banded: `augmented.rs`).
        match self.params.model {
            InternalModel::LumpedMass { damping, .. } if damping > 0.0 => {
                Some((2 * STRIDE - 1, STRIDE + 2))
            }
            InternalModel::LumpedMass { .. } => Some((2 * STRIDE - 1, STRIDE - 1)),
            InternalModel::Aceam { .. } => None,
        }
    }

    fn port_force_entries(&self, port: PortId) -> Option<std::ops::Range<usize>> {
        // an end spring's force (and an LMS end link's) follows from its link: the port and
        // the end element
        if !matches!(
            self.params.model,
            InternalModel::Aceam {
                ends: Ends::Spring { .. },
                ..
            } | InternalModel::LumpedMass { .. }
        ) {
            return None;
        }
        let (n, first) = (self.n, self.data.first);
        if port == self.from && first < n {
            Some(STRIDE * first..STRIDE * (first + 1))
        } else if Some(port) == self.to && n > 0 {
            Some(STRIDE * (n - 1)..STRIDE * n)
        } else {
            None
        }
    }

    fn port_tension(&self, port: PortId) -> Option<undertow_core::PortTension> {
        Tether::port_tension(self, port)
    }

    fn port_force_jacobian(&self, port: PortId, out: &mut [Vector3<f64>]) -> bool {
        self.end_force_jacobian(port, out)
    }

    fn augmented_jacobian_layout(&self) -> Option<undertow_core::AugmentedLayout> {
        self.augmented_layout()
    }

    fn augmented_jacobian(
        &mut self,
        t: f64,
        env: &Env,
        y: &[f64],
        ports: &mut Ports,
        jac: &mut undertow_core::BandMatrix,
    ) -> Result<Option<u64>, RhsError> {
        Tether::augmented_jacobian(self, t, env, y, ports, jac)
    }

    fn set_analytic_jacobian(&mut self, on: bool) {
        self.analytic_allowed = on;
    }

    fn exact_band_rows(
        &self,
        t: f64,
        y: &[f64],
        ports: &Ports,
        jac: &mut undertow_core::BandMatrix,
    ) {
        self.coiled_jacobian(t, ports.kin(self.from), y, |j| j, jac);
    }

    fn input_specs(&self) -> Vec<InputSpec> {
        match &self.winch {
            Some(_) => vec![InputSpec {
                name: "winch_rate".into(),
                size: 1,
                units: "m/s (positive pays out)".into(),
                frame: String::new(),
            }],
            None => Vec::new(),
        }
    }

    fn set_input(&mut self, index: usize, values: &[f64]) -> Result<(), InputError> {
        Err(InputError::NeedsTime {
            kind: "tether",
            component: self.params.name.clone(),
            index,
            values: values.to_vec(),
        })
    }

    fn set_input_at(&mut self, t: f64, index: usize, values: &[f64]) -> Result<(), InputError> {
        match (&mut self.winch, index, values) {
            (Some(w), 0, &[rate]) if rate.is_finite() && t.is_finite() => {
                w.command(t, rate);
                Ok(())
            }
            (Some(_), 0, _) => Err(InputError::Values {
                kind: "tether",
                component: self.params.name.clone(),
                input: "winch_rate".into(),
                values: values.to_vec(),
                at: Some(t),
                expected: "one finite rate [m/s]",
            }),
            _ => Err(InputError::NoSuchInput {
                kind: "tether",
                component: self.params.name.clone(),
                index,
            }),
        }
    }

    fn clear_input(&mut self, index: usize) {
        if let (Some(w), 0) = (&mut self.winch, index) {
            w.clear_commands();
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        match &self.winch {
            Some(w) => w.breakpoints(
                self.l_link,
                self.params.length - w.initial_length().unwrap_or(self.params.length),
                self.params.length,
            ),
            None => Vec::new(),
        }
    }

    fn derivative(
        &mut self,
        t: f64,
        env: &Env,
        y: &[f64],
        ports: &mut Ports,
        dydt: &mut [f64],
    ) -> Result<(), RhsError> {
        let c = self.coiling(t);
        let first = c.first;
        let paid_out = self.paid_out(t);
        let feed = self.feed_forward(t, paid_out, first);
        let d = &mut self.data;
        d.first = first;
        d.paid_out = paid_out;
        d.lg_feed = feed;
        d.force_from = Vector3::zeros();
        d.force_to = Vector3::zeros();
        d.lg_first = first;
        d.lg_partial = c.partial;
        self.clear_coiled(first);
        // borrowed, not copied: at N = 10 the copies are a measurable part of the call
        let from = ports.kin(self.from);
        let to = self.to.map(|id| ports.kin(id));
        self.rhs_in(t, env, y, from, to, c, dydt)?;
        if first > 0 {
            self.track_coiled(t, c, from, y, dydt);
        }
        let d = &self.data;
        ports.add_force(self.from, d.force_from);
        if let Some(to) = self.to {
            ports.add_force(to, d.force_to);
        }
        Ok(())
    }

    fn columns(&self) -> Vec<String> {
        OUTPUT_COLUMNS
            .iter()
            .chain(if self.contact.is_some() {
                crate::contact::COLUMNS.iter()
            } else {
                [].iter()
            })
            .map(|s| s.to_string())
            .collect()
    }

    fn outputs(&self, _t: f64, y: &[f64], out: &mut [f64]) {
        let d = &self.data;
        let (ff, ft) = self.layout.ends(d.force_from, d.force_to);
        let vals = [
            ff.norm(),
            ft.norm(),
            ff.x,
            ff.y,
            ff.z,
            ft.x,
            ft.y,
            ft.z,
            d.length,
            d.paid_out,
            (d.length - d.paid_out) / d.paid_out,
            self.link_error(d.first),
            d.slack_links as f64,
            (self.n - d.first) as f64,
        ];
        out[..vals.len()].copy_from_slice(&vals);
        if let Some(c) = &self.contact {
            out[vals.len()..].copy_from_slice(&self.contact_outputs(c, y));
        }
    }

    fn force_columns(&self, _attached: &dyn Fn(PortId) -> String) -> Vec<String> {
        self.source_columns()
    }

    fn force_outputs(&self, t: f64, env: &Env, y: &[f64], ports: &Ports, out: &mut [f64]) {
        self.source_outputs(t, env, y, ports, out);
    }

    fn accepted_step(&mut self, t: f64, y: &[f64], ports: &Ports) {
        let c = self.coiling(t);
        let from = ports.kin(self.from).p_w;
        let to = self.to.map(|id| ports.kin(id).p_w);
        // node k: the `from` port (or, for coiled elements, the drum in slot `first`), the
        // elements, the `to` port
        let node = |k: usize| {
            if k == c.first {
                from
            } else if k <= self.n {
                let s = &y[STRIDE * (k - 1)..STRIDE * k - 3];
                Vector3::new(s[0], s[1], s[2])
            } else {
                to.unwrap_or(from)
            }
        };
        let mut total = 0.0;
        for k in c.first..self.links {
            let l = (node(k + 1) - node(k)).norm();
            self.data.len[k] = l;
            total += l;
        }
        self.data.lg_first = c.first;
        self.data.lg_partial = c.partial;
        let released = self.paid_out(t);
        let err = ((total - released) / released).abs();
        let link_err = self.link_error(c.first);
        let d = &mut self.data;
        d.max_abs_length_error = d.max_abs_length_error.max(err);
        d.max_link_error = d.max_link_error.max(link_err);
        d.max_tension_from = d.max_tension_from.max(d.force_from.norm());
        d.max_tension_to = d.max_tension_to.max(d.force_to.norm());
        d.max_slack_links = d.max_slack_links.max(d.slack_links);
        // the released links only: a coiled link reads 0
        if let Some((k, &tk)) = d.tension[c.first..self.links]
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
        {
            if tk < d.min_tension {
                d.min_tension = tk;
                d.min_tension_link = c.first + k;
                d.min_tension_t = t;
            }
        }
    }

    fn summary(&self) -> Vec<(String, f64)> {
        let d = &self.data;
        let (tf, tt) = self.layout.ends(d.max_tension_from, d.max_tension_to);
        // no accepted step yet: no tension seen
        let min_tension = if d.min_tension.is_finite() {
            d.min_tension
        } else {
            0.0
        };
        let mut out = vec![
            ("max_abs_length_error".into(), d.max_abs_length_error),
            ("max_tension_from".into(), tf),
            ("max_tension_to".into(), tt),
            ("max_link_error".into(), d.max_link_error),
            ("max_slack_links".into(), d.max_slack_links as f64),
            ("min_tension".into(), min_tension),
            ("min_tension_link".into(), d.min_tension_link as f64),
            ("min_tension_t".into(), d.min_tension_t),
        ];
        if self.augmented_layout().is_some() {
            // how the augmented Jacobian's A and C were taken (augmented.rs, analytic.rs):
            // whether the closed form applies to this tether, and the Jacobians of each kind
            out.push((
                "analytic_jacobian".into(),
                f64::from(u8::from(self.analytic && self.analytic_allowed)),
            ));
            out.push(("jacobians_analytic".into(), d.jacobians_analytic as f64));
            out.push((
                "jacobians_differenced".into(),
                d.jacobians_differenced as f64,
            ));
        }
        out
    }

    fn shape(&self, t: f64, y: &[f64], ports: &Ports, out: &mut Vec<(Vector3<f64>, bool)>) {
        let first = self.coiling(t).first;
        let start = out.len();
        out.push((ports.kin(self.from).p_w, true));
        for i in 0..self.n {
            let s = &y[STRIDE * i..STRIDE * i + 3];
            out.push((Vector3::new(s[0], s[1], s[2]), i >= first));
        }
        if let Some(to) = self.to {
            out.push((ports.kin(to).p_w, true));
        }
        // listed from the scene's `from` end
        self.layout.reorder(&mut out[start..]);
    }
}
