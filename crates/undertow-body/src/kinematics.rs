//! Attitude kinematics: unit quaternions in the state (no gimbal lock), zyx Euler angles on
//! output only.
//!
//! Quaternions are `(w, x, y, z)` with `w` the scalar part, stored in that order in the state.
//! The same formulas hold in either pair of axes of [`crate::frames`]; the body works with
//! `q_wb` (body FLU in world z up).

use nalgebra::{Matrix3, Quaternion, Vector3};

/// Gain λ [1/s] of the norm-restoring term `λ (1 − |q|²) q` added to the quaternion rate
/// (Fossen 2021, eq. 2.93). Integration errors move |q| off 1; this pulls it back with time
/// constant 1/(2λ) = 50 ms, slow against the semi-implicit Euler step of PVS (20 ms, λh = 0.2)
/// so the term never destabilizes a step, fast against any manoeuvre. The rotation itself is
/// always computed from the normalized quaternion, so the residual drift of |q| never shows.
pub const QUATERNION_NORM_GAIN: f64 = 10.0;

/// Rotation matrix of the quaternion `q` after normalization (body → parent frame).
/// `q` must not be zero (callers check [`quaternion_norm_ok`]).
#[inline]
pub fn rotation_matrix(q: &Quaternion<f64>) -> Matrix3<f64> {
    let n = q.norm();
    let (w, x, y, z) = (q.w / n, q.i / n, q.j / n, q.k / n);
    Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// Whether `q` is usable: finite and not (nearly) zero.
#[inline]
pub fn quaternion_norm_ok(q: &Quaternion<f64>) -> bool {
    let n2 = q.norm_squared();
    n2.is_finite() && n2 > 1e-12
}

/// Quaternion rate `q̇ = ½ q ⊗ (0, ω_b) + λ (1 − |q|²) q` for the body angular velocity
/// `omega_b` [rad/s] in body axes, with λ = `gain` [1/s] (Fossen 2021, eqs. 2.84 and 2.93).
#[inline]
pub fn quaternion_rate(q: &Quaternion<f64>, omega_b: &Vector3<f64>, gain: f64) -> Quaternion<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let (p, qq, r) = (omega_b.x, omega_b.y, omega_b.z);
    let c = gain * (1.0 - q.norm_squared());
    Quaternion::new(
        -0.5 * (x * p + y * qq + z * r) + c * w,
        0.5 * (w * p + y * r - z * qq) + c * x,
        0.5 * (w * qq + z * p - x * r) + c * y,
        0.5 * (w * r + x * qq - y * p) + c * z,
    )
}

/// zyx Euler angles `[roll φ, pitch θ, yaw ψ]` \[rad\] of the rotation `r = Rz(ψ) Ry(θ) Rx(φ)`,
/// with φ, ψ in (−π, π] and θ in [−π/2, π/2].
#[inline]
pub fn euler_zyx(r: &Matrix3<f64>) -> [f64; 3] {
    let phi = r[(2, 1)].atan2(r[(2, 2)]);
    let theta = -r[(2, 0)].clamp(-1.0, 1.0).asin();
    let psi = r[(1, 0)].atan2(r[(0, 0)]);
    [phi, theta, psi]
}

/// Rotation `Rz(ψ) Ry(θ) Rx(φ)` from zyx Euler angles \[rad\] (Fossen's `Rzyx`).
pub fn rotation_from_euler_zyx(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    Matrix3::new(
        cp * ct,
        -sp * cf + cp * st * sf,
        sp * sf + cp * cf * st,
        sp * ct,
        cp * cf + sf * st * sp,
        -cp * sf + st * sp * cf,
        -st,
        ct * sf,
        ct * cf,
    )
}

/// Unit quaternion (w, x, y, z) of `Rz(ψ) Ry(θ) Rx(φ)`.
pub fn quaternion_from_euler_zyx(phi: f64, theta: f64, psi: f64) -> Quaternion<f64> {
    let (sf, cf) = (0.5 * phi).sin_cos();
    let (st, ct) = (0.5 * theta).sin_cos();
    let (sp, cp) = (0.5 * psi).sin_cos();
    Quaternion::new(
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    )
}

/// The angle equal to `angle` modulo 2π that is nearest to `reference` \[rad\] (unwrapping).
#[inline]
pub fn unwrap_near(angle: f64, reference: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    angle + two_pi * ((reference - angle) / two_pi).round()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_and_euler_give_the_same_rotation() {
        for &(f, t, p) in &[(0.1, 0.2, 0.3), (-1.0, 1.2, -2.5), (3.0, -0.4, 3.1)] {
            let r = rotation_from_euler_zyx(f, t, p);
            let q = quaternion_from_euler_zyx(f, t, p);
            assert!((rotation_matrix(&q) - r).norm() < 1e-14);
            let e = euler_zyx(&r);
            assert!((rotation_from_euler_zyx(e[0], e[1], e[2]) - r).norm() < 1e-13);
            assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-14);
        }
    }

    #[test]
    fn quaternion_rate_of_a_steady_spin_matches_the_exact_rotation() {
        // Constant ω: q(t) = q0 ⊗ (cos(|ω|t/2), sin(|ω|t/2) ω/|ω|); check q̇ at t = 0 by a
        // central difference of the exact solution.
        let q0 = quaternion_from_euler_zyx(0.2, -0.3, 0.5);
        let w = Vector3::new(0.3, -0.7, 1.1);
        let exact = |t: f64| {
            let a: f64 = 0.5 * w.norm() * t;
            let ax = w.normalize() * a.sin();
            q0 * Quaternion::new(a.cos(), ax.x, ax.y, ax.z)
        };
        let dt = 1e-5;
        let fd = (exact(dt) - exact(-dt)) / (2.0 * dt);
        let rate = quaternion_rate(&q0, &w, QUATERNION_NORM_GAIN);
        assert!((fd - rate).norm() < 1e-9, "{:?} vs {:?}", fd, rate);
    }

    #[test]
    fn pitching_through_the_vertical_has_no_gimbal_lock() {
        // Constant pitch rate 1 rad/s for π s: through θ = ±90°, where zyx Euler rates are
        // singular. RK4 on the quaternion must land on the exact rotation Ry(π).
        let w = Vector3::new(0.0, 1.0, 0.0);
        let mut q = quaternion_from_euler_zyx(0.1, 0.0, 0.2);
        let q0 = q;
        let n = 1000;
        let h = std::f64::consts::PI / n as f64;
        let f = |q: &Quaternion<f64>| quaternion_rate(q, &w, QUATERNION_NORM_GAIN);
        for _ in 0..n {
            let k1 = f(&q);
            let k2 = f(&(q + k1 * (0.5 * h)));
            let k3 = f(&(q + k2 * (0.5 * h)));
            let k4 = f(&(q + k3 * h));
            q += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        // Body-axes rotation by π about y.
        let exact =
            rotation_matrix(&q0) * Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
        assert!((rotation_matrix(&q) - exact).norm() < 1e-10);
        // RK4 truncation moves the norm by ~1e-10 here; the correction term holds it.
        assert!((q.norm() - 1.0).abs() < 1e-9, "{}", q.norm());
    }

    #[test]
    fn norm_correction_pulls_the_quaternion_back_to_unit_length() {
        let q = Quaternion::new(1.1, 0.0, 0.0, 0.0);
        let rate = quaternion_rate(&q, &Vector3::zeros(), QUATERNION_NORM_GAIN);
        assert!(rate.w < 0.0);
        assert!((rate.w - 10.0 * (1.0 - 1.21) * 1.1).abs() < 1e-12);
    }

    #[test]
    fn unwrap_picks_the_branch_nearest_the_reference() {
        assert!((unwrap_near(-3.0, 3.0) - (-3.0 + std::f64::consts::TAU)).abs() < 1e-15);
        assert!((unwrap_near(0.5, 13.0) - (0.5 + 2.0 * std::f64::consts::TAU)).abs() < 1e-12);
        assert_eq!(unwrap_near(1.0, 1.2), 1.0);
    }
}
