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

use nalgebra::Vector3;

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

#[cfg(test)]
mod tests {
    use super::*;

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
