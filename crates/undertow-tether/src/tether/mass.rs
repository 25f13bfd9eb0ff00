//! The elements' mass: the paper's scalar mu, the same in every direction, or the tensor
//! m I + rho V (C_n (I - t t^T) + C_a t t^T) of a slender element with normal and axial added
//! mass, for its unit tangent t (the element's own link, as for its drag; a free end's is the
//! link before). Its inverse, (I - t t^T) / mu_n + t t^T / mu_a, is what the passes apply: as a
//! type parameter, so that an isotropic tether runs the arithmetic it always ran.

use std::ops::Range;

use super::V3;

/// An element's inverse mass W for its tangent `t`.
pub(super) trait InvMass: Copy {
    /// W f.
    fn apply(&self, t: &V3, f: &V3) -> V3;
    /// a . W b.
    fn quad(&self, t: &V3, a: &V3, b: &V3) -> f64;
    /// e . W e for a unit vector e.
    fn along(&self, t: &V3, e: &V3) -> f64;
}

/// The paper's isotropic element: W = I / mu.
#[derive(Clone, Copy)]
pub(super) struct Iso(pub f64);

impl InvMass for Iso {
    #[inline(always)]
    fn apply(&self, _: &V3, f: &V3) -> V3 {
        f * self.0
    }

    #[inline(always)]
    fn quad(&self, _: &V3, a: &V3, b: &V3) -> f64 {
        self.0 * a.dot(b)
    }

    #[inline(always)]
    fn along(&self, _: &V3, _: &V3) -> f64 {
        self.0
    }
}

/// An element with normal and axial added mass: W = wn (I - t t^T) + wa t t^T.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Aniso {
    /// 1 / mu_n [1/kg]
    pub wn: f64,
    /// 1 / mu_a [1/kg]
    pub wa: f64,
}

impl Aniso {
    /// W as a matrix, for the tangent `t`.
    pub fn matrix(&self, t: &V3) -> nalgebra::Matrix3<f64> {
        nalgebra::Matrix3::identity() * self.wn + t * t.transpose() * (self.wa - self.wn)
    }

    /// The derivative of W(t) f by the tangent t (a free vector):
    /// (wa - wn) (t f^T + (t . f) I).
    pub fn tangent_jacobian(&self, t: &V3, f: &V3) -> nalgebra::Matrix3<f64> {
        (t * f.transpose() + nalgebra::Matrix3::identity() * t.dot(f)) * (self.wa - self.wn)
    }
}

impl InvMass for Aniso {
    #[inline(always)]
    fn apply(&self, t: &V3, f: &V3) -> V3 {
        f * self.wn + t * ((self.wa - self.wn) * t.dot(f))
    }

    #[inline(always)]
    fn quad(&self, t: &V3, a: &V3, b: &V3) -> f64 {
        self.wn * a.dot(b) + (self.wa - self.wn) * t.dot(a) * t.dot(b)
    }

    #[inline(always)]
    fn along(&self, t: &V3, e: &V3) -> f64 {
        let c = t.dot(e);
        self.wn + (self.wa - self.wn) * c * c
    }
}

/// The elements' inverse masses, by element number: one value for them all (the two types
/// above) or one per element (the free surface's [`PerElement`]). The loops slice it like the
/// forces they apply it to.
pub(super) trait Masses: Copy {
    /// One element's inverse mass.
    type One: InvMass;
    /// The same masses for elements `r` only, numbered from 0.
    fn slice(self, r: Range<usize>) -> Self;
    /// Element k's inverse mass.
    fn at(&self, k: usize) -> Self::One;
}

impl Masses for Iso {
    type One = Iso;

    #[inline(always)]
    fn slice(self, _: Range<usize>) -> Self {
        self
    }

    #[inline(always)]
    fn at(&self, _: usize) -> Iso {
        *self
    }
}

impl Masses for Aniso {
    type One = Aniso;

    #[inline(always)]
    fn slice(self, _: Range<usize>) -> Self {
        self
    }

    #[inline(always)]
    fn at(&self, _: usize) -> Aniso {
        *self
    }
}

/// Each element's own normal and axial inverse mass (an element crossing the free surface
/// carries added mass for its submerged part only: docs/model.md, "The free surface").
#[derive(Clone, Copy)]
pub(super) struct PerElement<'a> {
    pub wn: &'a [f64],
    pub wa: &'a [f64],
}

impl Masses for PerElement<'_> {
    type One = Aniso;

    #[inline(always)]
    fn slice(self, r: Range<usize>) -> Self {
        Self {
            wn: &self.wn[r.clone()],
            wa: &self.wa[r],
        }
    }

    #[inline(always)]
    fn at(&self, k: usize) -> Aniso {
        Aniso {
            wn: self.wn[k],
            wa: self.wa[k],
        }
    }
}
