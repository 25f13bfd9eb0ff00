//! The external force on an element (gravity, buoyancy, drag on the velocity relative to the
//! water), in one place: `ext(p, v, tangent)` is chosen here once per evaluation for the medium
//! (vacuum, uniform current, varying current), so that the element loops it is inlined into test
//! nothing about the medium. A new per-element load is one more term here.

use undertow_core::{Env, PortKinematics, RhsError};

use super::data::Nodes;
use super::surface::water_at;
use super::{Tether, STRIDE, V3};
use crate::drag;
use crate::winch::Coiling;

impl Tether {
    /// The passes of one evaluation with the external force of the medium `env`: one copy of
    /// them per medium.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn rhs_in(
        &mut self,
        t: f64,
        env: &Env,
        y: &[f64],
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        c: Coiling,
        dydt: &mut [f64],
    ) -> Result<(), RhsError> {
        // the free surface matters once an element may reach it; the waves wherever they are
        self.data.surface =
            self.wet && (self.hydro).reaches_surface(y, &from.p_w, to.map(|t| &t.p_w));
        if self.wet && (self.data.surface || self.sea.is_some()) {
            return self.rhs_sea(t, env, y, from, to, c, dydt);
        }
        let (weight, dc) = (self.net_weight, self.drag);
        match &env.water {
            _ if self.contact.is_some() => {
                let contact = self.contact.clone().expect("contact is set");
                let wet = self.wet;
                let ext = move |p: &V3, v: &V3, i: &V3| {
                    let drag = if wet {
                        drag::force(&dc, i, &(v - env.current_at(p)))
                    } else {
                        V3::zeros()
                    };
                    weight + drag + contact.force(p, v, i)
                };
                self.rhs(ext, t, y, from, to, c, dydt)
            }
            _ if !self.wet => self.rhs(|_: &V3, _: &V3, _: &V3| weight, t, y, from, to, c, dydt),
            Some(w) if w.current.is_uniform() => {
                let vc = w.current.velocity_at(&V3::zeros());
                let ext = move |_: &V3, v: &V3, i: &V3| weight + drag::force(&dc, i, &(v - vc));
                self.rhs(ext, t, y, from, to, c, dydt)
            }
            _ => {
                let ext =
                    |p: &V3, v: &V3, i: &V3| weight + drag::force(&dc, i, &(v - env.current_at(p)));
                self.rhs(ext, t, y, from, to, c, dydt)
            }
        }
    }

    /// The passes with the external force of an element at the free surface or in waves
    /// (docs/model.md, "The free surface", "Waves on the tether"): weight in air, and by the
    /// submerged fraction f of the element the buoyancy, the drag on its velocity relative to
    /// the current and the wave particles, and the inertia of the water's acceleration
    /// (1 + C_a) rho V a_w across and along it; the contact force as everywhere.
    #[allow(clippy::too_many_arguments)]
    fn rhs_sea(
        &mut self,
        t: f64,
        env: &Env,
        y: &[f64],
        from: &PortKinematics,
        to: Option<&PortKinematics>,
        c: Coiling,
        dydt: &mut [f64],
    ) -> Result<(), RhsError> {
        let (h, dc, surface) = (self.hydro, self.drag, self.data.surface);
        let sea = self.sea.clone();
        let contact = self.contact.clone();
        let ext = move |p: &V3, v: &V3, i: &V3| {
            let (eta, w) = water_at(sea.as_deref(), t, p);
            let f = if surface {
                h.wet_fraction(p.z, eta, i.z)
            } else {
                1.0
            };
            let mut force = V3::new(0.0, 0.0, f * h.buoyancy - h.weight);
            if f > 0.0 {
                let along = i * i.dot(&w.acceleration);
                let inertia = (w.acceleration - along) * h.inertia.0 + along * h.inertia.1;
                let drag = drag::force(&dc, i, &(v - env.current_at(p) - w.velocity));
                force += (drag + inertia) * f;
            }
            match &contact {
                Some(c) => force + c.force(p, v, i),
                None => force,
            }
        };
        self.rhs(ext, t, y, from, to, c, dydt)
    }

    /// The free end's external force (its tangent is the last link's).
    #[inline(always)]
    pub(super) fn free_end<E: Fn(&V3, &V3, &V3) -> V3>(&mut self, ext: &E, nodes: &Nodes) {
        let n = self.n;
        let s = &mut self.data.soa;
        let (p, v) = nodes.at(n);
        let f = ext(&p, &v, &s.e(n - 1));
        s.set_f(n, &f);
    }
}

/// The external force `ext(p, v, e)` on elements (states `yel`) with tangent `e`.
#[inline(always)]
pub(super) fn external_kernel<E: Fn(&V3, &V3, &V3) -> V3>(
    ext: &E,
    [ex, ey, ez]: [&[f64]; 3],
    yel: &[[f64; STRIDE]],
    [fx, fy, fz]: [&mut [f64]; 3],
) {
    let m = yel.len();
    let (ex, ey, ez, fx, fy, fz) = (
        &ex[..m],
        &ey[..m],
        &ez[..m],
        &mut fx[..m],
        &mut fy[..m],
        &mut fz[..m],
    );
    for k in 0..m {
        let st = &yel[k];
        let (p, v) = (V3::new(st[0], st[1], st[2]), V3::new(st[3], st[4], st[5]));
        let f = ext(&p, &v, &V3::new(ex[k], ey[k], ez[k]));
        (fx[k], fy[k], fz[k]) = (f.x, f.y, f.z);
    }
}
