//! The external force on an element (gravity, buoyancy, drag on the velocity relative to the
//! water), in one place: `ext(p, v, tangent)` is chosen here once per evaluation for the medium
//! (vacuum, uniform current, varying current), so that the element loops it is inlined into test
//! nothing about the medium. A new per-element load is one more term here.

use undertow_core::{Env, PortKinematics, RhsError};

use super::data::Nodes;
use super::surface::sea_force;
use super::{Tether, STRIDE, V3};
use crate::drag;
use crate::winch::Coiling;

impl Tether {
    /// The passes of one evaluation with the external force of the medium `env`: one copy of
    /// them per medium, each with the force by the submerged part for an evaluation where some
    /// element reaches the free surface (decided after the links pass, `Tether::at_surface`).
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
        let (weight, dc, h) = (self.net_weight, self.drag, self.hydro);
        let contact = self.contact.clone();
        let contact = contact.as_ref();
        if self.wet && self.sea.is_some() {
            // the waves load every element, wherever it is
            let sea = self.sea.clone();
            let sea = sea.as_deref();
            let deep = sea_force::<false>(h, dc, env, sea, contact, t);
            let wet = sea_force::<true>(h, dc, env, sea, contact, t);
            return self.rhs(deep, wet, t, y, from, to, c, dydt);
        }
        let wet = sea_force::<true>(h, dc, env, None, contact, t);
        match &env.water {
            _ if contact.is_some() => {
                let contact = contact.expect("contact is set");
                let wet_medium = self.wet;
                let ext = move |p: &V3, v: &V3, i: &V3| {
                    let drag = if wet_medium {
                        drag::force(&dc, i, &(v - env.current_at(p)))
                    } else {
                        V3::zeros()
                    };
                    weight + drag + contact.force(p, v, i)
                };
                self.rhs(ext, wet, t, y, from, to, c, dydt)
            }
            _ if !self.wet => {
                let ext = |_: &V3, _: &V3, _: &V3| weight;
                self.rhs(ext, wet, t, y, from, to, c, dydt)
            }
            Some(w) if w.current.is_uniform() => {
                let vc = w.current.velocity_at(&V3::zeros());
                let ext = move |_: &V3, v: &V3, i: &V3| weight + drag::force(&dc, i, &(v - vc));
                self.rhs(ext, wet, t, y, from, to, c, dydt)
            }
            _ => {
                let ext =
                    |p: &V3, v: &V3, i: &V3| weight + drag::force(&dc, i, &(v - env.current_at(p)));
                self.rhs(ext, wet, t, y, from, to, c, dydt)
            }
        }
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
