//! The forces on a tether by source, for the runs that ask for them (`output.forces`,
//! docs/outputs.md "Forces per source"): each released element's external force split into
//! its weight, its buoyancy, the drag, the inertia of the water's acceleration (waves) and the
//! contact with the seabed and obstacles, summed over the elements, and the forces the two
//! mounts put on the tether. Recomputed at an output row from its state and the tangents of the
//! evaluation there, with the same constants as the external-force pass ([`super::external`]),
//! so the right-hand side pays nothing for them; their sum is the pass's force to rounding.

use undertow_core::Env;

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

impl Tether {
    /// The names of the per-source force columns.
    pub(super) fn source_columns(&self) -> Vec<String> {
        let n = if self.contact.is_some() { 5 } else { 4 };
        let ends = if self.to.is_some() {
            &["end_from", "end_to"][..]
        } else {
            &["end_from"][..]
        };
        FORCE_SOURCES[..n]
            .iter()
            .chain(ends)
            .flat_map(|s| FORCE_AXES.map(|a| format!("{s}_{a}")))
            .collect()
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
    pub(super) fn source_outputs(&self, t: f64, env: &Env, y: &[f64], out: &mut [f64]) {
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
        for (c, f) in out.chunks_exact_mut(3).zip(sum[..n].iter().chain(ends)) {
            c.copy_from_slice(f.as_slice());
        }
    }
}
