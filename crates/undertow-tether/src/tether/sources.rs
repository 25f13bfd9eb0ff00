//! The forces on a tether by source, for the runs that ask for them (`output.forces`,
//! docs/outputs.md "Forces per source"): each released element's external force split into
//! its weight, its buoyancy, the drag, the inertia of the water's acceleration (waves) and the
//! contact with the seabed and obstacles, summed over the elements, and the forces the two
//! mounts put on the tether. Recomputed at an output row from its state and the tangents of the
//! evaluation there, with the same constants as the external-force pass ([`super::external`]),
//! so the right-hand side pays nothing for them; their sum is the pass's force to rounding.

use nalgebra::Matrix3;
use undertow_core::{Env, PortId, Ports};

use super::surface::water_at;
use super::{Tether, STRIDE, V3};
use crate::drag;

/// The sources of a tether's per-source force columns, summed over its released elements
/// (`contact` only for a tether with a seabed or obstacles), then `end_from` and `end_to` (the
/// force each mount puts on the tether, the opposite of `force_from` / `force_to`; none for a
/// free end).
pub const FORCE_SOURCES: [&str; 5] = ["weight", "buoyancy", "drag", "wave_inertia", "contact"];

/// The three columns of one source: the force \[N\], world frame.
pub const FORCE_AXES: [&str; 3] = ["fx", "fy", "fz"];

/// The end forces with the end's share of the line, after the sources (docs/outputs.md, "What
/// the end forces include"), per mounted end: `force_from_line_x`, `_y`, `_z`,
/// `tension_from_line` (then the same for `to`): the force \[N\], world frame, and its
/// magnitude \[N\].
pub const LINE_END_COLUMNS: [&str; 4] = [
    "force_{}_line_x",
    "force_{}_line_y",
    "force_{}_line_z",
    "tension_{}_line",
];

impl Tether {
    /// The names of the per-source force columns.
    pub(super) fn source_columns(&self) -> Vec<String> {
        let n = if self.contact.is_some() { 5 } else { 4 };
        let ends = if self.to.is_some() {
            &["end_from", "end_to"][..]
        } else {
            &["end_from"][..]
        };
        let line_ends = if self.to.is_some() {
            &["from", "to"][..]
        } else {
            &["from"][..]
        };
        FORCE_SOURCES[..n]
            .iter()
            .chain(ends)
            .flat_map(|s| FORCE_AXES.map(|a| format!("{s}_{a}")))
            .chain(
                line_ends
                    .iter()
                    .flat_map(|e| LINE_END_COLUMNS.map(|c| c.replace("{}", e))),
            )
            .collect()
    }

    /// The force \[N\], world frame, the line puts on the mount at internal end `port` with its
    /// share of the line: the end link's tension `pull` (`force_from` / `force_to`) plus the
    /// loads on the `share` \[m\] of the end link next to the mount that no element carries
    /// (half a link between two mounts; nothing at a free end's root, whose elements carry the
    /// whole line), less that piece's inertia at the mount's acceleration. The piece runs from
    /// the mount along the end link's unit vector `e` (pointing into the line; given with `share` as one pair) and moves with
    /// the mount: its weight in air, and by its submerged part its buoyancy, its drag on the
    /// mount's velocity relative to the current and the wave particles, the inertia of the
    /// water's acceleration and its added mass. The mount's acceleration is
    /// `a_w + inv_mass_w force_w` of the last evaluation (its loads' share included).
    fn with_line_share(
        &self,
        t: f64,
        env: &Env,
        ports: &Ports,
        port: PortId,
        (e, share): (&V3, f64),
        pull: V3,
    ) -> V3 {
        if share <= 0.0 {
            return pull;
        }
        let h = &self.hydro;
        let q = share / self.l_link;
        let k = ports.kin(port);
        let (p, v) = (k.p_w, k.v_w);
        let a = k.a_w + k.inv_mass_w * ports.force_w[port.0 as usize];
        let (eta, w) = water_at(self.sea.as_deref(), t, &p);
        // the piece's centre and half its vertical extent (at least half a diameter)
        let zc = p.z + 0.5 * share * e.z;
        let half = (0.5 * share * e.z.abs()).max(h.half_diameter);
        let f = if !self.wet {
            0.0
        } else if h.crest == f64::NEG_INFINITY {
            1.0
        } else {
            ((eta - zc + half) / (2.0 * half)).clamp(0.0, 1.0)
        };
        let ee = e * e.transpose();
        let mass = (Matrix3::identity() * (h.mass + f * h.added.0)
            + ee * (f * (h.added.1 - h.added.0)))
            * q;
        let mut load = V3::new(0.0, 0.0, f * h.buoyancy - h.weight) * q;
        if f > 0.0 {
            let along = e * e.dot(&w.acceleration);
            let inertia = (w.acceleration - along) * h.inertia.0 + along * h.inertia.1;
            let drag = drag::force(&self.drag, e, &(v - env.current_at(&p) - w.velocity));
            load += (drag + inertia) * (f * q);
        }
        pull + load - mass * a
    }

    /// One element's external force by source (weight, buoyancy, drag, wave inertia, contact)
    /// \[N\], world frame, at (`p`, `v`) with tangent `i`, as the external-force pass computes
    /// its sum.
    fn element_sources(&self, t: f64, env: &Env, p: &V3, v: &V3, i: &V3) -> [V3; 5] {
        let h = &self.hydro;
        let (eta, w) = water_at(self.sea.as_deref(), t, p);
        let f = match (self.wet, self.data.surface) {
            (false, _) => 0.0,
            (true, true) => h.wet_fraction(p.z, eta, i.z),
            (true, false) => 1.0,
        };
        let mut out = [V3::zeros(); 5];
        out[0] = V3::new(0.0, 0.0, -h.weight);
        if f > 0.0 {
            out[1] = V3::new(0.0, 0.0, f * h.buoyancy);
            out[2] = drag::force(&self.drag, i, &(v - env.current_at(p) - w.velocity)) * f;
            let along = i * i.dot(&w.acceleration);
            out[3] = ((w.acceleration - along) * h.inertia.0 + along * h.inertia.1) * f;
        }
        if let Some(c) = &self.contact {
            out[4] = c.force(p, v, i);
        }
        out
    }

    /// The values of [`Tether::source_columns`] at (t, y), after an evaluation there.
    pub(super) fn source_outputs(
        &self,
        t: f64,
        env: &Env,
        y: &[f64],
        ports: &Ports,
        out: &mut [f64],
    ) {
        let mut sum = [V3::zeros(); 5];
        for i in self.data.first + 1..=self.n {
            let s = &y[STRIDE * (i - 1)..STRIDE * i];
            let (p, v) = (V3::new(s[0], s[1], s[2]), V3::new(s[3], s[4], s[5]));
            let parts = self.element_sources(t, env, &p, &v, &self.tangent(i));
            for (total, part) in sum.iter_mut().zip(parts) {
                *total += part;
            }
        }
        let n = if self.contact.is_some() { 5 } else { 4 };
        let (from, to) = self.layout.ends(self.data.force_from, self.data.force_to);
        let ends = [-from, -to];
        let ends = &ends[..if self.to.is_some() { 2 } else { 1 }];
        let k = 3 * (n + ends.len());
        for (c, f) in out[..k]
            .chunks_exact_mut(3)
            .zip(sum[..n].iter().chain(ends))
        {
            c.copy_from_slice(f.as_slice());
        }
        // the ends with their shares, in the layout's order, then in the scene's
        let d = &self.data;
        let first = d.first;
        let line_from = match self.to {
            Some(_) => self.with_line_share(
                t,
                env,
                ports,
                self.from,
                (&d.soa.e(first), 0.5 * self.given(first)),
                d.force_from,
            ),
            None => d.force_from,
        };
        let line_to = self.to.map(|to| {
            let n = self.n;
            self.with_line_share(
                t,
                env,
                ports,
                to,
                (&(-d.soa.e(n)), 0.5 * self.l_link),
                d.force_to,
            )
        });
        let (a, b) = self
            .layout
            .ends(line_from, line_to.unwrap_or_else(V3::zeros));
        let line = [a, b];
        for (c, f) in out[k..]
            .chunks_exact_mut(4)
            .zip(&line[..if self.to.is_some() { 2 } else { 1 }])
        {
            c.copy_from_slice(&[f.x, f.y, f.z, f.norm()]);
        }
    }
}
