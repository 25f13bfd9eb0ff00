//! The accelerations pass, shared by every model: each released element's acceleration from its
//! external force and the tensions of its two links (eq. 2), and its velocity, into dydt. Where
//! the external force comes from is a type parameter: computed in the pass ([`Computed`], LMS,
//! whose links are known before) or read from the links pass ([`Known`], the regulators, which
//! needed it for their solve).

use std::ops::Range;

use super::data::Soa;
use super::mass::{InvMass, Masses};
use super::{Tether, STRIDE, V3};

/// Where the accelerations pass finds the external force on an element.
pub(super) trait ElementForce: Copy {
    /// The same source for elements `r` only, numbered from 0 (so that a loop over them needs
    /// no bounds checks).
    fn slice(self, r: Range<usize>) -> Self;
    /// The external force \[N\] on element `k` with state (`p`, `v`) and tangent `e`.
    fn at(&self, k: usize, p: &V3, v: &V3, e: &V3) -> V3;
}

/// The external forces the links pass stored (`fx`, `fy`, `fz`).
#[derive(Clone, Copy)]
pub(super) struct Known<'a>([&'a [f64]; 3]);

impl<'a> Known<'a> {
    pub fn of(s: &'a Soa) -> Self {
        Self([&s.fx, &s.fy, &s.fz])
    }
}

impl ElementForce for Known<'_> {
    #[inline(always)]
    fn slice(self, r: Range<usize>) -> Self {
        let [x, y, z] = self.0;
        Self([&x[r.clone()], &y[r.clone()], &z[r]])
    }

    #[inline(always)]
    fn at(&self, k: usize, _: &V3, _: &V3, _: &V3) -> V3 {
        V3::new(self.0[0][k], self.0[1][k], self.0[2][k])
    }
}

/// The external force `ext(p, v, e)`, computed where it is needed.
pub(super) struct Computed<'a, E>(pub &'a E);

impl<E> Clone for Computed<'_, E> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<E> Copy for Computed<'_, E> {}

impl<E: Fn(&V3, &V3, &V3) -> V3> ElementForce for Computed<'_, E> {
    #[inline(always)]
    fn slice(self, _: Range<usize>) -> Self {
        self
    }

    #[inline(always)]
    fn at(&self, _: usize, p: &V3, v: &V3, e: &V3) -> V3 {
        (self.0)(p, v, e)
    }
}

impl Tether {
    /// [`Tether::accel_pass`] for the regulators, out of line: their `Known` forces do not
    /// depend on the medium, so one copy serves every medium (inlined into each, it took about
    /// 5 more instructions per element). LMS's pass computes the medium's force, so it is
    /// inlined into each medium's passes (out of line, it took 1-8 more).
    #[inline(never)]
    pub(super) fn accel_known<M: Masses>(
        &self,
        mass: M,
        y: &[f64],
        first: usize,
        dydt: &mut [f64],
    ) {
        self.accel_pass(Known::of(&self.data.soa), mass, y, first, dydt);
    }

    /// Vectorised pass over the released elements `first + 1..=n`: acceleration from the
    /// external force (`src`, by element number) and the tensions of the element's two links,
    /// and the velocity, into dydt.
    #[inline(always)]
    pub(super) fn accel_pass<S: ElementForce, M: Masses>(
        &self,
        src: S,
        mass: M,
        y: &[f64],
        first: usize,
        dydt: &mut [f64],
    ) {
        let (n, links) = (self.n, self.links);
        let d = &self.data;
        let s = &d.soa;
        // elements with both links; a free end after
        let last = links.min(n + 1) - 1;
        let (a, b) = (first + 1..last + 1, first..last);
        let (yel, _) = y[STRIDE * first..STRIDE * n].as_chunks::<STRIDE>();
        let (del, _) = dydt[STRIDE * first..STRIDE * n].as_chunks_mut::<STRIDE>();
        let m = last - first;
        accel_kernel(
            src.slice(a.clone()),
            mass.slice(a.clone()),
            [&s.ex[a.clone()], &s.ey[a.clone()], &s.ez[a.clone()]],
            &d.tension[a],
            [&s.ex[b.clone()], &s.ey[b.clone()], &s.ez[b.clone()]],
            &d.tension[b],
            &yel[..m],
            &mut del[..m],
        );
        if last < n {
            let st = &yel[n - 1 - first];
            let g = s.e(n - 1);
            let (p, v) = (V3::new(st[0], st[1], st[2]), V3::new(st[3], st[4], st[5]));
            let f = mass
                .at(n)
                .apply(&g, &(src.at(n, &p, &v, &g) - g * d.tension[n - 1]));
            del[n - 1 - first] = [st[3], st[4], st[5], f.x, f.y, f.z];
        }
    }
}

/// Accelerations of elements (states `yel`, inverse mass `mass` with their own link as tangent)
/// from their external forces `src` and the tensions `t` along `e` (their own link) and `u`
/// along `g` (the link before), and velocities, into the state derivative.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn accel_kernel<S: ElementForce, M: Masses>(
    src: S,
    mass: M,
    [ex, ey, ez]: [&[f64]; 3],
    t: &[f64],
    [gx, gy, gz]: [&[f64]; 3],
    u: &[f64],
    yel: &[[f64; STRIDE]],
    del: &mut [[f64; STRIDE]],
) {
    let m = yel.len();
    let (src, mass) = (src.slice(0..m), mass.slice(0..m));
    let (ex, ey, ez, gx, gy, gz) = (&ex[..m], &ey[..m], &ez[..m], &gx[..m], &gy[..m], &gz[..m]);
    let (t, u, del) = (&t[..m], &u[..m], &mut del[..m]);
    for k in 0..m {
        let st = &yel[k];
        let (p, v) = (V3::new(st[0], st[1], st[2]), V3::new(st[3], st[4], st[5]));
        let e = V3::new(ex[k], ey[k], ez[k]);
        let f = src.at(k, &p, &v, &e) + e * t[k] - V3::new(gx[k], gy[k], gz[k]) * u[k];
        let a = mass.at(k).apply(&e, &f);
        del[k] = [st[3], st[4], st[5], a.x, a.y, a.z];
    }
}
