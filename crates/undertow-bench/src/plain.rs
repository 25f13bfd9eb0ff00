//! A plain implementation of the paper scene's tether right-hand side, with nothing the paper
//! scene does not use: one tether between a fixed root and a prescribed fast end, uniform
//! current, no winch, no bodies, no current profile, no seabed, no waves, no ports, no trait
//! objects, no slack handling (the paper's rod regulator).
//!
//! It is the "build without those features" of `docs/performance.md`: the benchmarks run it next
//! to the product's [`undertow_tether::Tether`] to show what the product's generality costs on
//! the paper scene, and the tests check that both compute the same derivative. Two models: the
//! exact regulator with spring end links ([`PlainModel::ExactSpring`]) and lumped masses on
//! springs ([`PlainModel::Lms`]).
//!
//! State layout as the product's: element i (0-based) at `y[6 i .. 6 i + 6]` = position \[m\] then
//! velocity [m/s], world frame, z up.

use nalgebra::Vector3;

/// The internal model of the plain tether.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlainModel {
    /// ACEAM, exact regulator, rod links, end links on springs of gain `k` \[N\].
    ExactSpring {
        /// Reference model time constant T0 \[s\].
        t0: f64,
        /// Reference model time constant T1 \[s\].
        t1: f64,
        /// End-link gain \[N\] (tension per unit strain).
        k: f64,
    },
    /// Every link a spring of stiffness `k` \[N\] (tension per unit strain) that cannot push.
    Lms {
        /// Link stiffness \[N\].
        k: f64,
    },
}

/// The parameters of the plain tether (the paper's Table 1 by [`PlainTether::paper`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlainTether {
    /// Elements N (>= 1); N + 1 links between the two mounts.
    pub n: usize,
    /// Link length \[m\].
    pub l: f64,
    /// Element mass with added mass \[kg\].
    pub mu: f64,
    /// Net weight of an element (gravity minus buoyancy) \[N\], world frame.
    pub weight: Vector3<f64>,
    /// 0.5 rho (pi d l) c_t [kg/m].
    pub c_t: f64,
    /// 0.5 rho (d l) c_n [kg/m].
    pub c_n: f64,
    /// Uniform current [m/s], world frame.
    pub current: Vector3<f64>,
    /// The internal model.
    pub model: PlainModel,
    work: Work,
}

#[derive(Debug, Clone, PartialEq, Default)]
struct Work {
    /// link unit vectors (N + 1)
    e: Vec<Vector3<f64>>,
    /// link lengths (N + 1)
    len: Vec<f64>,
    /// link length rates (N + 1)
    ldot: Vec<f64>,
    /// centripetal terms (|dv|^2 - ldot^2) / l (N + 1)
    cen: Vec<f64>,
    /// external force per element (N)
    f: Vec<Vector3<f64>>,
    /// Thomas: modified super-diagonal and right-hand side (N + 1)
    cp: Vec<f64>,
    dp: Vec<f64>,
    /// link tensions (N + 1)
    t: Vec<f64>,
}

impl PlainTether {
    /// The paper's tether (Table 1, zero buoyancy, C_a = 1) with `n` elements and `model`, in
    /// the uniform current `current` [m/s] of water of density 1024 kg/m^3, gravity 9.81 m/s^2.
    pub fn paper(n: usize, model: PlainModel, current: Vector3<f64>) -> Self {
        let (rho, d, lin, g, length) = (1024.0, 0.01, 0.08042477, 9.81, 100.0);
        let l = length / (n as f64 + 1.0);
        let area = std::f64::consts::PI * d * d / 4.0;
        let m = lin * l;
        let mu = m + rho * area * l;
        let links = n + 1;
        PlainTether {
            n,
            l,
            mu,
            weight: Vector3::new(0.0, 0.0, -(m - rho * area * l) * g),
            c_t: 0.5 * rho * std::f64::consts::PI * d * l * 0.1,
            c_n: 0.5 * rho * d * l * 1.0,
            current,
            model,
            work: Work {
                e: vec![Vector3::zeros(); links],
                len: vec![0.0; links],
                ldot: vec![0.0; links],
                cen: vec![0.0; links],
                f: vec![Vector3::zeros(); n],
                cp: vec![0.0; links],
                dp: vec![0.0; links],
                t: vec![0.0; links],
            },
        }
    }

    /// The derivative of the state `y` (6 N) into `dydt` (6 N), with the root at `p0` (at rest)
    /// and the fast end at `p1` moving with `v1` (no acceleration) [m, m/s, world frame].
    /// Returns `false` if a link has zero length (its direction is undefined).
    pub fn rhs(
        &mut self,
        y: &[f64],
        p0: &Vector3<f64>,
        p1: &Vector3<f64>,
        v1: &Vector3<f64>,
        dydt: &mut [f64],
    ) -> bool {
        let n = self.n;
        let w = &mut self.work;
        let node = |i: usize| -> (Vector3<f64>, Vector3<f64>) {
            if i == 0 {
                (*p0, Vector3::zeros())
            } else if i == n + 1 {
                (*p1, *v1)
            } else {
                let s = &y[6 * (i - 1)..6 * i];
                (
                    Vector3::new(s[0], s[1], s[2]),
                    Vector3::new(s[3], s[4], s[5]),
                )
            }
        };
        // Pass 1: link geometry, one square root and one division per link.
        let (mut pa, mut va) = node(0);
        for k in 0..=n {
            let (pb, vb) = node(k + 1);
            let dp = pb - pa;
            let dv = vb - va;
            let l2 = dp.norm_squared();
            let l = l2.sqrt();
            if !(l > 0.0 && l.is_finite()) {
                return false;
            }
            let inv = 1.0 / l;
            let e = dp * inv;
            let ld = e.dot(&dv);
            w.e[k] = e;
            w.len[k] = l;
            w.ldot[k] = ld;
            w.cen[k] = (dv.norm_squared() - ld * ld) * inv;
            (pa, va) = (pb, vb);
        }
        // Pass 2: external forces (gravity, buoyancy, drag on the element's own link tangent).
        for i in 1..=n {
            let vr = Vector3::new(y[6 * i - 3], y[6 * i - 2], y[6 * i - 1]) - self.current;
            let e = w.e[i];
            let vt = e.dot(&vr);
            let vp = vr - e * vt;
            let vn = vp.norm_squared().sqrt();
            w.f[i - 1] = self.weight - e * (self.c_t * vt.abs() * vt) - vp * (self.c_n * vn);
        }
        let inv_mu = 1.0 / self.mu;
        let inv_l = 1.0 / self.l;
        match self.model {
            PlainModel::Lms { k } => {
                for j in 0..=n {
                    w.t[j] = (k * (w.len[j] - self.l) * inv_l).max(0.0);
                }
            }
            PlainModel::ExactSpring { t0, t1, k } => {
                // spring end links
                w.t[0] = k * (w.len[0] - self.l) * inv_l;
                w.t[n] = k * (w.len[n] - self.l) * inv_l;
                // the interior links 1 ..= n - 1: sub T_{j-1} + diag T_j + sup T_{j+1} = r_j with
                // diag = -2 / mu, sub/sup = (e_j . e_{j-1/j+1}) / mu and
                // r_j = alpha_j - cen_j - e_j . (b_{j+1} - b_j), b = (external + spring) / mu.
                if n >= 2 {
                    let b = |i: usize, w: &Work| -> Vector3<f64> {
                        let mut f = w.f[i - 1];
                        if i == 1 {
                            f -= w.e[0] * w.t[0];
                        }
                        if i == n {
                            f += w.e[n] * w.t[n];
                        }
                        f * inv_mu
                    };
                    let (inv_t0, inv_t1) = (1.0 / t0, 1.0 / t1);
                    let diag = -2.0 * inv_mu;
                    let mut prev_cp = 0.0;
                    let mut prev_dp = 0.0;
                    let mut b_lo = b(1, w);
                    for j in 1..n {
                        let e = w.e[j];
                        let b_hi = b(j + 1, w);
                        let alpha = ((self.l - w.len[j]) * inv_t0 - w.ldot[j]) * inv_t1;
                        let r = alpha - w.cen[j] - e.dot(&(b_hi - b_lo));
                        let sub = if j > 1 {
                            inv_mu * e.dot(&w.e[j - 1])
                        } else {
                            0.0
                        };
                        let sup = if j < n - 1 {
                            inv_mu * e.dot(&w.e[j + 1])
                        } else {
                            0.0
                        };
                        let m = 1.0 / (diag - sub * prev_cp);
                        prev_cp = sup * m;
                        prev_dp = (r - sub * prev_dp) * m;
                        w.cp[j] = prev_cp;
                        w.dp[j] = prev_dp;
                        b_lo = b_hi;
                    }
                    let mut next = 0.0;
                    for j in (1..n).rev() {
                        next = w.dp[j] - w.cp[j] * next;
                        w.t[j] = next;
                    }
                }
            }
        }
        // Accelerations: external force plus the tensions of the two links at each element.
        for i in 1..=n {
            let a = (w.f[i - 1] + w.e[i] * w.t[i] - w.e[i - 1] * w.t[i - 1]) * inv_mu;
            let s = 6 * (i - 1);
            dydt[s] = y[s + 3];
            dydt[s + 1] = y[s + 4];
            dydt[s + 2] = y[s + 5];
            dydt[s + 3] = a.x;
            dydt[s + 4] = a.y;
            dydt[s + 5] = a.z;
        }
        true
    }

    /// Link tensions \[N\] of the last evaluation (spring links included).
    pub fn tensions(&self) -> &[f64] {
        &self.work.t
    }
}
