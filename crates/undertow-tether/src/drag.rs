//! Drag in each element's natural frame (paper section 4.2).
//!
//! With i the element's unit tangent and v_f its velocity relative to the water, the paper's
//! natural frame has k = i x v_f / |i x v_f| and j = k x i, so v_f has a tangential component
//! v_t = v_f . i, a normal one v_n = v_f . j = |v_f - v_t i| and a lateral one v_f . k = 0 (by
//! construction). Each component gets F = -0.5 rho S c v |v| (the paper's formula with the sign
//! of the velocity kept). Written without the frame, the force is
//!
//! F = -(ct |v_t| v_t i + cn |v_perp| v_perp),  v_perp = v_f - v_t i,
//!
//! which needs no normalisation of i x v_f: where v_f is parallel to i the force is purely
//! tangential and no NaN can appear.

use nalgebra::{Matrix3, Vector3};

/// Drag constants of one element: 0.5 rho S c for the tangential and normal directions [kg/m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragConstants {
    /// 0.5 rho (pi d l_link) c_t [kg/m].
    pub tangential: f64,
    /// 0.5 rho (d l_link) c_n [kg/m].
    pub normal: f64,
}

/// Drag force \[N\], world frame, on an element with unit tangent `i` and velocity relative to the
/// water `v_f` [m/s], world frame.
#[inline(always)]
pub fn force(c: &DragConstants, i: &Vector3<f64>, v_f: &Vector3<f64>) -> Vector3<f64> {
    let vt = i.dot(v_f);
    let v_perp = v_f - i * vt;
    let vn = v_perp.norm();
    -(i * (c.tangential * vt.abs() * vt) + v_perp * (c.normal * vn))
}

/// The derivatives of [`force`]: (dF/dv_f, dF/di) \[kg/s\], \[N\] per unit of the tangent, at
/// tangent `i` and relative velocity `v_f`, i taken as a free vector (the caller composes dF/di
/// with the tangent's own derivative, which keeps it a unit vector). With v_t = i . v_f,
/// v_perp = v_f - v_t i, P = I - i i^T and N = |v_perp| I + v_perp v_perp^T / |v_perp| (the
/// derivative of |v_perp| v_perp by v_perp; |v_perp| I where v_perp = 0):
///
/// dF/dv_f = -(2 ct |v_t| i i^T + cn N P),
/// dF/di = -(ct (|v_t| v_t I + 2 |v_t| i v_f^T) - cn N (v_t I + i v_f^T)).
///
/// (|v_t| v_t has the derivative 2 |v_t|, continuous through v_t = 0.)
#[inline(always)]
pub fn force_jacobian(
    c: &DragConstants,
    i: &Vector3<f64>,
    v_f: &Vector3<f64>,
) -> (Matrix3<f64>, Matrix3<f64>) {
    let vt = i.dot(v_f);
    let v_perp = v_f - i * vt;
    let vn = v_perp.norm();
    let id = Matrix3::identity();
    let nn = if vn > 0.0 {
        id * vn + v_perp * (v_perp.transpose() / vn)
    } else {
        Matrix3::zeros()
    };
    let p = id - i * i.transpose();
    let ivt = i * v_f.transpose();
    let avt = vt.abs();
    let dv = -((i * i.transpose()) * (2.0 * c.tangential * avt) + nn * p * c.normal);
    let di =
        -((id * (avt * vt) + ivt * (2.0 * avt)) * c.tangential - nn * (id * vt + ivt) * c.normal);
    (dv, di)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drag_jacobian_equals_central_differences_of_the_force() {
        let i = Vector3::new(0.3, -0.5, 0.8).normalize();
        for v in [
            Vector3::new(0.7, 0.2, -1.1),
            Vector3::new(-0.05, 0.4, 0.01),
            // nearly along the tangent
            i * 0.9 + Vector3::new(1e-3, 0.0, 0.0),
        ] {
            let (dv, di) = force_jacobian(&C, &i, &v);
            let h = 1e-6;
            let mut worst: f64 = 0.0;
            for j in 0..3 {
                let mut e = Vector3::zeros();
                e[j] = h;
                let fv = (force(&C, &i, &(v + e)) - force(&C, &i, &(v - e))) / (2.0 * h);
                let fi = (force(&C, &(i + e), &v) - force(&C, &(i - e), &v)) / (2.0 * h);
                worst = worst
                    .max((dv.column(j) - fv).norm() / dv.norm())
                    .max((di.column(j) - fi).norm() / di.norm());
            }
            assert!(worst < 1e-7, "v = {v:?}: {worst:e}");
        }
    }

    const C: DragConstants = DragConstants {
        tangential: 2.0,
        normal: 5.0,
    };

    #[test]
    fn cross_flow_drag_is_normal_and_quadratic() {
        let f = force(&C, &Vector3::x(), &Vector3::new(0.0, 0.0, -2.0));
        assert_eq!(f, Vector3::new(0.0, 0.0, 5.0 * 4.0));
    }

    #[test]
    fn axial_flow_drag_is_tangential_without_nan() {
        let f = force(&C, &Vector3::x(), &Vector3::new(3.0, 0.0, 0.0));
        assert_eq!(f, Vector3::new(-18.0, 0.0, 0.0));
        let f = force(&C, &Vector3::x(), &Vector3::zeros());
        assert_eq!(f, Vector3::zeros());
    }

    #[test]
    fn oblique_flow_splits_into_the_natural_frame() {
        let i = Vector3::new(1.0, 1.0, 0.0).normalize();
        let v = Vector3::new(1.0, 0.0, 0.0);
        let f = force(&C, &i, &v);
        let vt = 1.0 / 2f64.sqrt();
        // tangential part along i, normal part along v - vt i; nothing along i x v
        assert!((f.dot(&i) + 2.0 * vt * vt).abs() < 1e-12);
        assert!(f.dot(&i.cross(&v)).abs() < 1e-12);
    }
}
