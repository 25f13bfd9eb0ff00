//! First-order (wave-frequency) motion of a surface vessel from motion RAOs, superposed on its
//! low-frequency motion (Fossen 2021, ch. 10.2; MSS `waveMotionRAO`):
//!
//! ```text
//! η_WF,j(t) = Σ_k A_k |H_j(ω_k, β)| cos(ω_k t − k_k (p · e_χ) + ε_k + ∠H_j(ω_k, β))
//! ```
//!
//! with `A_k`, `ω_k`, `ε_k` the wave components (one for a regular wave, many for an irregular
//! sea from a JONSWAP spectrum and a seeded PRNG), `k_k = ω_k²/g` (deep water), `p` the vessel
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

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny, fast, deterministic PRNG. Enough for random
/// wave phases; not for cryptography.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1) (53 random bits).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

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

/// JONSWAP spectral density S(ω) [m² s/rad] for significant wave height `hs` \[m\], peak period
/// `tp` \[s\] and peakedness `gamma` [-] (DNV-RP-C205 eq. 3.5.5: Pierson–Moskowitz times
/// `A_γ γ^r`, `A_γ = 1 − 0.287 ln γ`, σ = 0.07 below the peak and 0.09 above).
pub fn jonswap(omega: f64, hs: f64, tp: f64, gamma: f64) -> f64 {
    if omega <= 0.0 {
        return 0.0;
    }
    let wp = TAU / tp;
    let pm =
        5.0 / 16.0 * hs * hs * wp.powi(4) * omega.powi(-5) * (-1.25 * (wp / omega).powi(4)).exp();
    let sigma = if omega <= wp { 0.07 } else { 0.09 };
    let r = (-(omega - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp();
    (1.0 - 0.287 * gamma.ln()) * pm * gamma.powf(r)
}

/// A sea state (long-crested: one direction).
#[derive(Debug, Clone, PartialEq)]
pub enum SeaState {
    /// A regular wave `ζ = A cos(ω t − k (p · e_χ) + phase)`.
    Regular {
        /// Amplitude A \[m\], >= 0.
        amplitude: f64,
        /// Frequency ω [rad/s], > 0.
        omega: f64,
        /// Direction the waves travel χ \[rad\], world frame (angle from world x toward y).
        direction: f64,
        /// Phase \[rad\] at t = 0 at the world origin.
        phase: f64,
    },
    /// An irregular sea from a JONSWAP spectrum, `components` frequencies drawn one per equal
    /// bin of `[omega_min, omega_max]` (a uniform random position in each bin) with uniform
    /// random phases, all from SplitMix64(`seed`): the same seed gives the same sea.
    Jonswap {
        /// Significant wave height Hs \[m\], >= 0.
        hs: f64,
        /// Peak period Tp \[s\], > 0.
        tp: f64,
        /// Peakedness γ [-], in [1, 7] (3.3 typical).
        gamma: f64,
        /// Direction the waves travel χ \[rad\], world frame.
        direction: f64,
        /// Number of components, >= 1.
        components: usize,
        /// Lowest frequency [rad/s], > 0.
        omega_min: f64,
        /// Highest frequency [rad/s], > omega_min.
        omega_max: f64,
        /// PRNG seed.
        seed: u64,
    },
}

/// One harmonic wave component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveComponent {
    /// Amplitude \[m\].
    pub amplitude: f64,
    /// Frequency [rad/s].
    pub omega: f64,
    /// Wavenumber k = ω²/g [rad/m] (deep water).
    pub wavenumber: f64,
    /// Phase ε \[rad\] at t = 0 at the world origin.
    pub phase: f64,
}

/// The realized wave components of a sea state.
#[derive(Debug, Clone, PartialEq)]
pub struct Sea {
    /// Components.
    pub components: Vec<WaveComponent>,
    /// Direction the waves travel χ \[rad\], world frame.
    pub direction: f64,
}

impl SeaState {
    /// Realizes the components with gravity `gravity` [m/s²].
    pub fn realize(&self, gravity: f64) -> Result<Sea, BodyError> {
        if gravity.is_nan() || gravity <= 0.0 {
            return Err(BodyError::invalid("waves need gravity > 0"));
        }
        match *self {
            SeaState::Regular {
                amplitude,
                omega,
                direction,
                phase,
            } => {
                let finite = [amplitude, omega, direction, phase]
                    .iter()
                    .all(|v| v.is_finite());
                if !(amplitude >= 0.0 && omega > 0.0 && finite) {
                    return Err(BodyError::invalid(
                        "regular wave: amplitude >= 0 m and omega > 0 rad/s",
                    ));
                }
                Ok(Sea {
                    components: vec![WaveComponent {
                        amplitude,
                        omega,
                        wavenumber: omega * omega / gravity,
                        phase,
                    }],
                    direction,
                })
            }
            SeaState::Jonswap {
                hs,
                tp,
                gamma,
                direction,
                components,
                omega_min,
                omega_max,
                seed,
            } => {
                if !(hs >= 0.0 && tp > 0.0 && (1.0..=7.0).contains(&gamma))
                    || components == 0
                    || !(omega_min > 0.0 && omega_max > omega_min && omega_max.is_finite())
                    || !direction.is_finite()
                {
                    return Err(BodyError::invalid(
                        "JONSWAP: hs >= 0 m, tp > 0 s, gamma in [1, 7], components >= 1, \
                         0 < omega_min < omega_max",
                    ));
                }
                let mut rng = SplitMix64::new(seed);
                let dw = (omega_max - omega_min) / components as f64;
                let comps = (0..components)
                    .map(|k| {
                        let omega = omega_min + (k as f64 + rng.next_f64()) * dw;
                        let phase = TAU * rng.next_f64();
                        WaveComponent {
                            amplitude: (2.0 * jonswap(omega, hs, tp, gamma) * dw).sqrt(),
                            omega,
                            wavenumber: omega * omega / gravity,
                            phase,
                        }
                    })
                    .collect();
                Ok(Sea {
                    components: comps,
                    direction,
                })
            }
        }
    }
}

impl Sea {
    /// Wave elevation ζ \[m\] (up) at world point `p_w` at time `t` \[s\].
    pub fn elevation(&self, t: f64, p_w: &Vector3<f64>) -> f64 {
        let (s, c) = self.direction.sin_cos();
        let x = p_w.x * c + p_w.y * s;
        self.components
            .iter()
            .map(|w| w.amplitude * (w.omega * t - w.wavenumber * x + w.phase).cos())
            .sum()
    }

    /// Variance of the elevation \[m²\]: `Σ A²/2` (the zeroth spectral moment m0).
    pub fn variance(&self) -> f64 {
        self.components
            .iter()
            .map(|w| 0.5 * w.amplitude.powi(2))
            .sum()
    }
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
    fn splitmix64_matches_the_reference_sequence() {
        // First outputs of SplitMix64 seeded with 0 (reference implementation by S. Vigna).
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(r.next_u64(), 0x06C4_5D18_8009_454F);
        let x = SplitMix64::new(7).next_f64();
        assert!((0.0..1.0).contains(&x));
    }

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

    #[test]
    fn jonswap_sea_has_the_variance_of_its_significant_height() {
        let sea = SeaState::Jonswap {
            hs: 3.0,
            tp: 10.0,
            gamma: 3.3,
            direction: 0.0,
            components: 400,
            omega_min: 0.5 * TAU / 10.0,
            omega_max: 4.0 * TAU / 10.0,
            seed: 42,
        }
        .realize(9.81)
        .unwrap();
        // m0 = Hs²/16 for the continuous spectrum; DNV's A_γ normalisation is approximate
        // (about 1 %) and the tail beyond 4 ω_p holds about 0.5 %.
        let rel = sea.variance() / (3.0f64 * 3.0 / 16.0) - 1.0;
        assert!(rel.abs() < 0.02, "relative variance error {rel}");
    }

    #[test]
    fn same_seed_same_sea_other_seed_other_sea() {
        let mk = |seed| {
            SeaState::Jonswap {
                hs: 2.0,
                tp: 8.0,
                gamma: 3.3,
                direction: 0.3,
                components: 50,
                omega_min: 0.3,
                omega_max: 3.0,
                seed,
            }
            .realize(9.81)
            .unwrap()
        };
        let p = Vector3::new(10.0, -4.0, 0.0);
        assert_eq!(mk(1).elevation(12.3, &p), mk(1).elevation(12.3, &p));
        assert!((mk(1).elevation(12.3, &p) - mk(2).elevation(12.3, &p)).abs() > 1e-6);
    }
}
