//! First-order (wave-frequency) motion of a surface vessel from motion RAOs, superposed on its
//! low-frequency motion (Fossen 2021, ch. 10.2; MSS `waveMotionRAO`):
//!
//! ```text
//! η_WF,j(t) = Σ_k A_k |H_j(ω_k, β)| cos(ω_k t − k_k (p · e_χ) + ε_k + ∠H_j(ω_k, β))
//! ```
//!
//! with `A_k`, `ω_k`, `ε_k` the wave components (one for a regular wave, many for an irregular
//! sea from a JONSWAP spectrum and a seeded PRNG: the scene's sea state, `undertow_ocean::waves`),
//! `k_k` its wavenumber (ω_k²/g in deep water), `p` the vessel
//! position and `e_χ` the direction the waves travel. β is MSS's relative wave direction
//! `β = β_wave − ψ` (NED, 0 following sea, π head sea); in world axes `β = ψ_w − χ_w`. The RAO
//! is interpolated like MSS: its real and imaginary parts, linearly, first in frequency then in
//! heading (periodic over 0..2π). DOFs are Fossen's (surge, sway, heave down, roll, pitch, yaw)
//! in the vessel's heading axes.
//!
//! Nothing here runs unless a scene asks for waves: the RAO table is parsed on demand.

use crate::frames::Vector6;
use crate::BodyError;
use nalgebra::Vector3;
use std::f64::consts::TAU;

pub use undertow_ocean::waves::{jonswap, Sea, SeaState, SplitMix64, WaveComponent};

/// A table of complex motion RAOs H_j(ω, β) (6 DOFs × headings × frequencies).
#[derive(Debug, Clone, PartialEq)]
pub struct RaoTable {
    omegas: Vec<f64>,
    headings: Vec<f64>,
    re: Vec<f64>,
    im: Vec<f64>,
}

impl RaoTable {
    /// Parses the CSV layout of `assets/data/supply_shipx_motionRAO_U0.csv`: `#` comments, a
    /// header line, then rows `dof (1..6), heading_deg, omega_rad_s, amp, phase_rad`, amplitude
    /// in m/m (DOFs 1–3) or rad/m (4–6), a full grid.
    pub fn from_csv(text: &str) -> Result<Self, BodyError> {
        let mut rows: Vec<(usize, f64, f64, f64, f64)> = Vec::new();
        for (ln, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') || line.starts_with("dof") {
                continue;
            }
            let v: Vec<f64> = line
                .split(',')
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| BodyError::invalid(format!("RAO table line {}: {e}", ln + 1)))?;
            if v.len() != 5 || !(1.0..=6.0).contains(&v[0]) || v[0].fract() != 0.0 {
                return Err(BodyError::invalid(format!(
                    "RAO table line {}: expected `dof (1..6), heading_deg, omega, amp, phase`",
                    ln + 1
                )));
            }
            rows.push((v[0] as usize - 1, v[1], v[2], v[3], v[4]));
        }
        let uniq = |mut xs: Vec<f64>| {
            xs.sort_by(f64::total_cmp);
            xs.dedup();
            xs
        };
        let headings_deg = uniq(rows.iter().map(|r| r.1).collect());
        let omegas = uniq(rows.iter().map(|r| r.2).collect());
        let (nh, nw) = (headings_deg.len(), omegas.len());
        if nh < 1 || nw < 2 || rows.len() != 6 * nh * nw {
            return Err(BodyError::invalid(format!(
                "RAO table: {} rows do not fill 6 DOFs x {nh} headings x {nw} frequencies",
                rows.len()
            )));
        }
        if headings_deg[0] < 0.0 || headings_deg[nh - 1] >= 360.0 {
            return Err(BodyError::invalid(
                "RAO table: headings must lie in [0, 360) deg",
            ));
        }
        let mut re = vec![f64::NAN; rows.len()];
        let mut im = vec![f64::NAN; rows.len()];
        for (dof, h, w, amp, ph) in rows {
            let hi = headings_deg
                .binary_search_by(|x| x.total_cmp(&h))
                .unwrap_or(0);
            let wi = omegas.binary_search_by(|x| x.total_cmp(&w)).unwrap_or(0);
            let idx = (dof * nh + hi) * nw + wi;
            re[idx] = amp * ph.cos();
            im[idx] = amp * ph.sin();
        }
        if re.iter().any(|v| !v.is_finite()) {
            return Err(BodyError::invalid(
                "RAO table: duplicate or missing grid points",
            ));
        }
        Ok(Self {
            omegas,
            headings: headings_deg.iter().map(|d| d.to_radians()).collect(),
            re,
            im,
        })
    }

    /// Frequencies of the table [rad/s], increasing.
    pub fn omegas(&self) -> &[f64] {
        &self.omegas
    }

    /// Headings of the table \[rad\], increasing in [0, 2π).
    pub fn headings(&self) -> &[f64] {
        &self.headings
    }

    /// (Re, Im) of H_dof at table heading index `hi`, interpolated linearly in ω (held constant
    /// beyond the table's frequencies).
    pub fn at_heading_index(&self, dof: usize, hi: usize, omega: f64) -> (f64, f64) {
        let nw = self.omegas.len();
        let base = (dof * self.headings.len() + hi) * nw;
        let w = &self.omegas;
        if omega <= w[0] {
            return (self.re[base], self.im[base]);
        }
        if omega >= w[nw - 1] {
            return (self.re[base + nw - 1], self.im[base + nw - 1]);
        }
        let j = w.partition_point(|&x| x <= omega).clamp(1, nw - 1);
        let s = (omega - w[j - 1]) / (w[j] - w[j - 1]);
        let lerp = |v: &[f64]| v[base + j - 1] + s * (v[base + j] - v[base + j - 1]);
        (lerp(&self.re), lerp(&self.im))
    }

    /// (Re, Im) of H_dof(ω, β), DOF index 0..6, β \[rad\] any value (wrapped periodically).
    pub fn at(&self, dof: usize, omega: f64, beta: f64) -> (f64, f64) {
        let (i0, i1, s) = heading_bracket(&self.headings, beta);
        let a = self.at_heading_index(dof, i0, omega);
        let b = self.at_heading_index(dof, i1, omega);
        (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1))
    }
}

/// Bracketing table headings `(i0, i1, s)` of β with weight `s` of `i1`, periodic over 2π.
fn heading_bracket(h: &[f64], beta: f64) -> (usize, usize, f64) {
    let n = h.len();
    if n == 1 {
        return (0, 0, 0.0);
    }
    let b = beta.rem_euclid(TAU);
    let j = h.partition_point(|&x| x <= b);
    let (i0, i1) = if j == 0 || j == n {
        (n - 1, 0)
    } else {
        (j - 1, j)
    };
    let (lo, mut hi) = (h[i0], h[i1]);
    let mut bb = b;
    if i1 <= i0 {
        hi += TAU;
        if bb < lo {
            bb += TAU;
        }
    }
    (i0, i1, ((bb - lo) / (hi - lo)).clamp(0.0, 1.0))
}

/// Wave-frequency motion of one vessel at one instant, Fossen's DOFs in its heading axes:
/// (surge, sway, heave down \[m\], roll, pitch, yaw \[rad\]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WaveFrequencyMotion {
    /// η_WF [m, rad].
    pub eta: Vector6,
    /// Its rate [m/s, rad/s].
    pub eta_dot: Vector6,
    /// Its second rate [m/s², rad/s²].
    pub eta_ddot: Vector6,
}

/// The RAO-driven wave-frequency motion of one vessel in one sea. The RAO is interpolated in
/// frequency once, at build; per call only the heading interpolation and the sums remain.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveMotion {
    sea: Sea,
    headings: Vec<f64>,
    // (Re, Im) per (component, dof, table heading): index (k * 6 + dof) * n_headings + hi.
    h_re: Vec<f64>,
    h_im: Vec<f64>,
}

impl WaveMotion {
    /// The motion of a vessel with RAO table `rao` in `sea`.
    pub fn new(sea: Sea, rao: &RaoTable) -> Self {
        let nh = rao.headings().len();
        let n = sea.components.len() * 6 * nh;
        let (mut h_re, mut h_im) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for c in &sea.components {
            for dof in 0..6 {
                for hi in 0..nh {
                    let (re, im) = rao.at_heading_index(dof, hi, c.omega);
                    h_re.push(re);
                    h_im.push(im);
                }
            }
        }
        Self {
            sea,
            headings: rao.headings().to_vec(),
            h_re,
            h_im,
        }
    }

    /// The realized sea.
    pub fn sea(&self) -> &Sea {
        &self.sea
    }

    /// The motion at time `t` \[s\] of a vessel whose low-frequency origin is at `p_w` \[m\] moving
    /// at `v_w` [m/s] (world frame) with heading `yaw_w` \[rad\] (world frame). The vessel's
    /// acceleration is neglected in `eta_ddot` (it changes the encounter frequency only
    /// slowly).
    pub fn evaluate(
        &self,
        t: f64,
        p_w: &Vector3<f64>,
        v_w: &Vector3<f64>,
        yaw_w: f64,
    ) -> WaveFrequencyMotion {
        let (s, c) = self.sea.direction.sin_cos();
        let x = p_w.x * c + p_w.y * s;
        let xdot = v_w.x * c + v_w.y * s;
        let beta = yaw_w - self.sea.direction;
        let (i0, i1, w) = heading_bracket(&self.headings, beta);
        let nh = self.headings.len();
        let mut out = WaveFrequencyMotion::default();
        for (k, comp) in self.sea.components.iter().enumerate() {
            let theta = comp.omega * t - comp.wavenumber * x + comp.phase;
            let we = comp.omega - comp.wavenumber * xdot;
            let (st, ct) = theta.sin_cos();
            for dof in 0..6 {
                let base = (k * 6 + dof) * nh;
                let re = self.h_re[base + i0] + w * (self.h_re[base + i1] - self.h_re[base + i0]);
                let im = self.h_im[base + i0] + w * (self.h_im[base + i1] - self.h_im[base + i0]);
                // A |H| cos(θ + ∠H) = A (Re H cos θ − Im H sin θ).
                let a = comp.amplitude;
                let val = a * (re * ct - im * st);
                let der = -a * (re * st + im * ct);
                out.eta[dof] += val;
                out.eta_dot[dof] += we * der;
                out.eta_ddot[dof] -= we * we * val;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heading_bracket_wraps_around_zero() {
        let h: Vec<f64> = (0..36).map(|i| (i as f64 * 10.0).to_radians()).collect();
        let (i0, i1, s) = heading_bracket(&h, 355f64.to_radians());
        assert_eq!((i0, i1), (35, 0));
        assert!((s - 0.5).abs() < 1e-12);
        let (i0, i1, s) = heading_bracket(&h, -5f64.to_radians());
        assert_eq!((i0, i1), (35, 0));
        assert!((s - 0.5).abs() < 1e-12);
        let (i0, _, s) = heading_bracket(&h, std::f64::consts::PI);
        assert!(i0 == 18 && s.abs() < 1e-12 || i0 == 17 && (s - 1.0).abs() < 1e-12);
    }
}
