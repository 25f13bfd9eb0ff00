//! **The one place** where Fossen's axes (NED world, FRD body) meet undertow's (world z up, body
//! FLU).
//!
//! # The choice
//!
//! * **World** (undertow, `_w`): right-handed, z up, origin at the mean free surface. Its x axis
//!   is NED's x axis (north); its y axis is NED's −y (west). So world = "NWU".
//! * **Body, public** (`_b`, everything a scene or a tether sees: port offsets, spec geometry,
//!   the `u v w p q r` output columns): FLU, x forward, y to port (left), z up.
//! * **Body, internal** (`_frd`, inside [`crate::fossen`], [`crate::thruster`],
//!   [`crate::allocation`] and [`crate::presets`]): Fossen's FRD, x forward, y starboard, z down,
//!   with the world seen as NED.
//!
//! Why: every published coefficient (PVS, MSS, von Benzon et al.) is in NED/FRD, including full
//! 6×6 matrices with off-diagonal couplings and sign conventions (Munk moments, cross-flow,
//! restoring about the waterline). Keeping the model in those axes means the numbers are typed
//! in exactly as published and the equations read as in Fossen (2021); converting only at the
//! boundary keeps the rest of undertow in one z-up frame.
//!
//! # The conversion
//!
//! Both pairs differ by the same proper rotation, a half turn about x:
//! `T = diag(1, −1, −1) = T⁻¹ = Tᵀ`. Hence
//!
//! * vectors (positions, velocities, forces, angular velocities, moments): `v_w = T v_ned`,
//!   `v_flu = T v_frd`;
//! * generalized 6-vectors (ν, τ): `T6 = diag(1, −1, −1, 1, −1, −1)`;
//! * rotations: `R_wb = T R_nb T` (body FLU in world, from body FRD in NED);
//! * quaternions (w, x, y, z): conjugation by the half turn about x gives
//!   `q_wb = (w, x, −y, −z)` of `q_nb`;
//! * zyx Euler angles: `Rz(ψ)` and `Ry(θ)` change sign under conjugation by `T`, `Rx(φ)` does
//!   not: `(φ, θ, ψ)_w = (φ, −θ, −ψ)_ned`;
//! * 6×6 matrices acting on ν or τ (mass, damping, restoring): `M_flu = T6 M_frd T6`, which
//!   leaves diagonal matrices unchanged and flips the sign of the couplings between one of
//!   {v, w, q, r} and one of {u, p}.
//!
//! Every function here is its own inverse; the names say which way a call site means it.

use nalgebra::{Matrix3, Quaternion, SMatrix, SVector, Vector3};

/// Generalized 6-vector (ν or τ): (u, v, w, p, q, r) or (X, Y, Z, K, M, N).
pub type Vector6 = SVector<f64, 6>;
/// 6×6 matrix acting on generalized vectors.
pub type Matrix6 = SMatrix<f64, 6, 6>;

/// Sign pattern of `T6 = diag(1, −1, −1, 1, −1, −1)`.
pub const T6_DIAG: [f64; 6] = [1.0, -1.0, -1.0, 1.0, -1.0, -1.0];

/// A 3-vector from NED to world (or world to NED): `(x, −y, −z)`.
#[inline]
pub fn ned_to_world(v_ned: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v_ned.x, -v_ned.y, -v_ned.z)
}

/// A 3-vector from world to NED: `(x, −y, −z)`.
#[inline]
pub fn world_to_ned(v_w: &Vector3<f64>) -> Vector3<f64> {
    ned_to_world(v_w)
}

/// A 3-vector from body FRD to body FLU: `(x, −y, −z)`.
#[inline]
pub fn frd_to_flu(v_frd: &Vector3<f64>) -> Vector3<f64> {
    ned_to_world(v_frd)
}

/// A 3-vector from body FLU to body FRD: `(x, −y, −z)`.
#[inline]
pub fn flu_to_frd(v_flu: &Vector3<f64>) -> Vector3<f64> {
    ned_to_world(v_flu)
}

/// A generalized 6-vector from FRD to FLU: `T6 ν`.
#[inline]
pub fn frd6_to_flu(v: &Vector6) -> Vector6 {
    Vector6::from_fn(|i, _| T6_DIAG[i] * v[i])
}

/// A generalized 6-vector from FLU to FRD: `T6 ν`.
#[inline]
pub fn flu6_to_frd(v: &Vector6) -> Vector6 {
    frd6_to_flu(v)
}

/// A 6×6 matrix from FLU to FRD (or back): `T6 M T6`.
pub fn matrix6_swap(m: &Matrix6) -> Matrix6 {
    Matrix6::from_fn(|i, j| T6_DIAG[i] * T6_DIAG[j] * m[(i, j)])
}

/// A 3×3 matrix (inertia, rotation block) from FLU to FRD (or back): `T M T`.
pub fn matrix3_swap(m: &Matrix3<f64>) -> Matrix3<f64> {
    const T: [f64; 3] = [1.0, -1.0, -1.0];
    Matrix3::from_fn(|i, j| T[i] * T[j] * m[(i, j)])
}

/// Rotation body FLU → world from rotation body FRD → NED (or back): `T R T`.
#[inline]
pub fn rotation_swap(r: &Matrix3<f64>) -> Matrix3<f64> {
    matrix3_swap(r)
}

/// Quaternion (w, x, y, z) of body FLU in world from that of body FRD in NED (or back):
/// `(w, x, −y, −z)`.
#[inline]
pub fn quaternion_swap(q: &Quaternion<f64>) -> Quaternion<f64> {
    Quaternion::new(q.w, q.i, -q.j, -q.k)
}

/// zyx Euler angles (roll, pitch, yaw) \[rad\] from NED/FRD to world/FLU (or back):
/// `(φ, −θ, −ψ)`.
#[inline]
pub fn euler_swap(rpy: [f64; 3]) -> [f64; 3] {
    [rpy[0], -rpy[1], -rpy[2]]
}

/// A 6-DOF pose (x, y, z, φ, θ, ψ) from NED (Fossen η) to world (or back).
#[inline]
pub fn eta_swap(eta: &Vector6) -> Vector6 {
    frd6_to_flu(eta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{euler_zyx, rotation_from_euler_zyx, rotation_matrix};

    #[test]
    fn rotation_swap_is_a_half_turn_conjugation() {
        let r_nb = rotation_from_euler_zyx(0.3, -0.2, 1.1);
        let r_wb = rotation_swap(&r_nb);
        // A body vector expressed in both pairs of axes gives the same physical vector.
        let v_frd = Vector3::new(0.4, -1.2, 2.0);
        let via_ned = ned_to_world(&(r_nb * v_frd));
        let via_w = r_wb * frd_to_flu(&v_frd);
        assert!((via_ned - via_w).norm() < 1e-14);
        assert!((r_wb.determinant() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn euler_and_quaternion_swaps_agree_with_the_rotation_swap() {
        let (phi, theta, psi) = (0.3, -0.2, 1.1);
        let r_nb = rotation_from_euler_zyx(phi, theta, psi);
        let r_wb = rotation_swap(&r_nb);
        let e_w = euler_swap([phi, theta, psi]);
        let r_w = rotation_from_euler_zyx(e_w[0], e_w[1], e_w[2]);
        assert!((r_w - r_wb).norm() < 1e-14);
        let back = euler_zyx(&r_wb);
        assert!((back[0] - e_w[0]).abs() < 1e-14 && (back[2] - e_w[2]).abs() < 1e-14);
        let q_nb = crate::kinematics::quaternion_from_euler_zyx(phi, theta, psi);
        let q_wb = quaternion_swap(&q_nb);
        assert!((rotation_matrix(&q_wb) - r_wb).norm() < 1e-14);
    }

    #[test]
    fn matrix_swap_preserves_quadratic_forms() {
        let m = Matrix6::from_fn(|i, j| (1 + i + 2 * j) as f64 + if i == j { 10.0 } else { 0.0 });
        let nu_frd = Vector6::new(1.0, -2.0, 0.5, 0.1, 0.3, -0.7);
        let e_frd = nu_frd.dot(&(m * nu_frd));
        let e_flu = frd6_to_flu(&nu_frd).dot(&(matrix6_swap(&m) * frd6_to_flu(&nu_frd)));
        assert!((e_frd - e_flu).abs() < 1e-12);
        assert_eq!(matrix6_swap(&Matrix6::identity()), Matrix6::identity());
    }
}
