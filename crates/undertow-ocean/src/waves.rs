//! The sea state of a scene, shared by everything in it: a vessel's wave-frequency motion
//! (undertow-body, from its RAOs) and the water particles around a tether (Morison loading).
//!
//! Long-crested linear (Airy) waves, one regular component or many from a JONSWAP spectrum with
//! seeded random phases. With θ_k = ω_k t − k_k (p · e_χ) + ε_k, e_χ the direction the waves
//! travel and z up from the mean free surface:
//!
//! ```text
//! ζ       = Σ A_k cos θ_k
//! u_h     = Σ A_k ω_k  C_k(z) cos θ_k   (along e_χ)      u_z = −Σ A_k ω_k  S_k(z) sin θ_k
//! ∂u_h/∂t = −Σ A_k ω_k² C_k(z) sin θ_k                   ∂u_z/∂t = −Σ A_k ω_k² S_k(z) cos θ_k
//! C_k = cosh k(z + h) / sinh kh,  S_k = sinh k(z + h) / sinh kh   (e^{kz} both in deep water)
//! ω²  = g k tanh kh   (k = ω²/g in deep water)
//! ```
//!
//! The dispersion relation is solved once per component when the sea is realized. The formulas
//! hold up to the mean surface z = 0; how they are taken up to the instantaneous surface ζ is
//! the sea's [`Stretching`]: `None` (the formulas as they stand below z = 0, those at z = 0 in a
//! crest above it: constant extrapolation) or `Wheeler` (Wheeler 1970: the water column from
//! the bed to ζ mapped onto the one from the bed to z = 0, every depth factor taken at
//! z' = (z − ζ) h / (h + ζ), z' = z − ζ in deep water, its limit; the surface's particles then
//! move as those at z = 0). Above ζ the kinematics are those at ζ; below the bed, those at the
//! bed. The acceleration is the local one (∂u/∂t), as linear theory has it (with Wheeler, the
//! local acceleration at the stretched point, as OrcaFlex and MoorDyn take it).

use nalgebra::Vector3;
use std::f64::consts::TAU;

/// A sea state that cannot be realized: what is wrong and what was expected.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveError(pub String);

impl std::fmt::Display for WaveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for WaveError {}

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

/// The wavenumber k [rad/m] of frequency `omega` [rad/s] in water of depth `depth` \[m\]
/// (`None`: deep water, k = ω²/g exactly), from ω² = g k tanh(k h) by Newton's method from the
/// deep-water value (the residual's relative size is below 1e-14 on return).
pub fn wavenumber(omega: f64, gravity: f64, depth: Option<f64>) -> f64 {
    let k_deep = omega * omega / gravity;
    let Some(h) = depth else {
        return k_deep;
    };
    // x = k h solves x tanh x = ω² h / g =: y; start from Fenton's (1990) explicit estimate
    let y = k_deep * h;
    let mut x = if y >= 1.0 {
        y
    } else {
        y.sqrt() * (1.0 + y / 6.0)
    };
    for _ in 0..50 {
        let th = x.tanh();
        let f = x * th - y;
        let df = th + x * (1.0 - th * th);
        let dx = f / df;
        x -= dx;
        if dx.abs() <= 1e-15 * x {
            break;
        }
    }
    x / h
}

/// A sea state (long-crested: one direction), before its components are drawn.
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
    /// Wavenumber k [rad/m] from the dispersion relation (ω²/g in deep water).
    pub wavenumber: f64,
    /// Phase ε \[rad\] at t = 0 at the world origin.
    pub phase: f64,
}

/// How the linear kinematics are taken up to the instantaneous surface (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Stretching {
    /// The formulas at the point below z = 0, at z = 0 above it (in a crest).
    #[default]
    None,
    /// Wheeler's: at z' = (z − ζ) h / (h + ζ) (z − ζ in deep water).
    Wheeler,
}

/// The realized wave components of a sea state: immutable during a run, shared (by `Arc`)
/// by every component that feels the waves.
#[derive(Debug, Clone, PartialEq)]
pub struct Sea {
    /// Components.
    pub components: Vec<WaveComponent>,
    /// Direction the waves travel χ \[rad\], world frame.
    pub direction: f64,
    /// Water depth h \[m\] of the dispersion relation and the depth decay; `None`: deep water.
    pub depth: Option<f64>,
    /// How the kinematics are taken up to the instantaneous surface (default `None`;
    /// [`Sea::with_stretching`]).
    pub stretching: Stretching,
    /// Per component, 1 / (1 − e^{−2kh}) (1 in deep water): the depth factors' common
    /// denominator, computed once.
    decay: Vec<f64>,
}

/// The water particles' velocity and local acceleration at one point and instant, world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Kinematics {
    /// Velocity [m/s], world frame.
    pub velocity: Vector3<f64>,
    /// Acceleration ∂u/∂t [m/s²], world frame.
    pub acceleration: Vector3<f64>,
}

impl SeaState {
    /// Realizes the components in deep water with gravity `gravity` [m/s²].
    pub fn realize(&self, gravity: f64) -> Result<Sea, WaveError> {
        self.realize_in(gravity, None)
    }

    /// Realizes the components with gravity `gravity` [m/s²] in water of depth `depth` \[m\]
    /// (`None`: deep water): each wavenumber from the dispersion relation, once.
    pub fn realize_in(&self, gravity: f64, depth: Option<f64>) -> Result<Sea, WaveError> {
        let bad = |m: &str| Err(WaveError(m.to_string()));
        if gravity.is_nan() || gravity <= 0.0 {
            return bad("waves need gravity > 0");
        }
        if let Some(h) = depth {
            if !(h.is_finite() && h > 0.0) {
                return Err(WaveError(format!(
                    "water depth {h}: expected a finite depth > 0 m (or none: deep water)"
                )));
            }
        }
        let components = match *self {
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
                    return bad("regular wave: amplitude >= 0 m and omega > 0 rad/s");
                }
                vec![WaveComponent {
                    amplitude,
                    omega,
                    wavenumber: wavenumber(omega, gravity, depth),
                    phase,
                }]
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
                    return bad(
                        "JONSWAP: hs >= 0 m, tp > 0 s, gamma in [1, 7], components >= 1, \
                         0 < omega_min < omega_max",
                    );
                }
                let mut rng = SplitMix64::new(seed);
                let dw = (omega_max - omega_min) / components as f64;
                (0..components)
                    .map(|k| {
                        let omega = omega_min + (k as f64 + rng.next_f64()) * dw;
                        let phase = TAU * rng.next_f64();
                        WaveComponent {
                            amplitude: (2.0 * jonswap(omega, hs, tp, gamma) * dw).sqrt(),
                            omega,
                            wavenumber: wavenumber(omega, gravity, depth),
                            phase,
                        }
                    })
                    .collect()
            }
        };
        let direction = match *self {
            SeaState::Regular { direction, .. } | SeaState::Jonswap { direction, .. } => direction,
        };
        Ok(Sea::new(components, direction, depth))
    }
}

impl Sea {
    /// A sea of the given components (their wavenumbers already those of `depth`).
    pub fn new(components: Vec<WaveComponent>, direction: f64, depth: Option<f64>) -> Self {
        let decay = components
            .iter()
            .map(|c| match depth {
                Some(h) => 1.0 / (1.0 - (-2.0 * c.wavenumber * h).exp()),
                None => 1.0,
            })
            .collect();
        Self {
            components,
            direction,
            depth,
            stretching: Stretching::None,
            decay,
        }
    }

    /// The same sea with its kinematics taken up to the instantaneous surface by `stretching`.
    pub fn with_stretching(mut self, stretching: Stretching) -> Self {
        self.stretching = stretching;
        self
    }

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

    /// The elevation ζ \[m\] and the water particles' kinematics at world point `p_w` \[m\] and
    /// time `t` \[s\] (module docs: the depth factors at z, or Wheeler's stretched z', taken
    /// at 0 above it and at the bed below the bed).
    pub fn kinematics(&self, t: f64, p_w: &Vector3<f64>) -> (f64, Kinematics) {
        let (s, c) = self.direction.sin_cos();
        let x = p_w.x * c + p_w.y * s;
        let z = match self.stretching {
            Stretching::None => p_w.z,
            Stretching::Wheeler => {
                let zeta = self.elevation(t, p_w);
                match self.depth {
                    // a trough down to the bed (h + ζ <= 0) leaves no water column: the bed's
                    Some(h) if h + zeta <= 0.0 => -h,
                    Some(h) => (p_w.z - zeta) * h / (h + zeta),
                    None => p_w.z - zeta,
                }
            }
        };
        let z = match self.depth {
            Some(h) => z.clamp(-h, 0.0),
            None => z.min(0.0),
        };
        let (mut zeta, mut uh, mut uz, mut ah, mut az) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (w, &den) in self.components.iter().zip(&self.decay) {
            let (st, ct) = (w.omega * t - w.wavenumber * x + w.phase).sin_cos();
            // cosh k(z+h) / sinh kh = (e^{kz} ± e^{−k(z+2h)}) / (1 − e^{−2kh}): no overflow
            let up = (w.wavenumber * z).exp();
            let down = match self.depth {
                Some(h) => (-w.wavenumber * (z + 2.0 * h)).exp(),
                None => 0.0,
            };
            let (ch, sh) = ((up + down) * den, (up - down) * den);
            let aw = w.amplitude * w.omega;
            let aww = aw * w.omega;
            zeta += w.amplitude * ct;
            uh += aw * ch * ct;
            uz -= aw * sh * st;
            ah -= aww * ch * st;
            az -= aww * sh * ct;
        }
        (
            zeta,
            Kinematics {
                velocity: Vector3::new(uh * c, uh * s, uz),
                acceleration: Vector3::new(ah * c, ah * s, az),
            },
        )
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

    #[test]
    fn dispersion_relation_residual_below_1e_12_shallow_to_deep() {
        let g = 9.81;
        for h in [0.5, 5.0, 30.0, 200.0, 5000.0] {
            for omega in [0.05, 0.3, 0.6, 1.2, 3.0] {
                let k = wavenumber(omega, g, Some(h));
                let res = (g * k * (k * h).tanh() - omega * omega) / (omega * omega);
                assert!(res.abs() < 1e-12, "h {h} omega {omega}: residual {res}");
            }
        }
        assert_eq!(wavenumber(0.6, g, None), 0.6 * 0.6 / g);
    }

    #[test]
    fn airy_kinematics_satisfy_the_surface_conditions_and_continuity() {
        let sea = SeaState::Regular {
            amplitude: 1.5,
            omega: 0.7,
            direction: 0.4,
            phase: 0.3,
        };
        for depth in [None, Some(20.0)] {
            let sea = sea.realize_in(9.81, depth).unwrap();
            let (t, p) = (3.7, Vector3::new(12.0, -5.0, 0.0));
            let (zeta, k) = sea.kinematics(t, &p);
            assert_eq!(zeta, sea.elevation(t, &p));
            // kinematic surface condition (linear): u_z(0) = ∂ζ/∂t
            let dt = 1e-5;
            let dzeta = (sea.elevation(t + dt, &p) - sea.elevation(t - dt, &p)) / (2.0 * dt);
            assert!((k.velocity.z - dzeta).abs() < 1e-8);
            // the acceleration is the velocity's time derivative
            let q = Vector3::new(12.0, -5.0, -7.0);
            let v = |t| sea.kinematics(t, &q).1.velocity;
            let a = (v(t + dt) - v(t - dt)) / (2.0 * dt);
            assert!((a - sea.kinematics(t, &q).1.acceleration).norm() < 1e-8);
            // continuity: ∂u_h/∂x_h + ∂u_z/∂z = 0
            let e = Vector3::new(0.4f64.cos(), 0.4f64.sin(), 0.0);
            let dx = 1e-4;
            let uh = |p: Vector3<f64>| sea.kinematics(t, &p).1.velocity.dot(&e);
            let uz = |p: Vector3<f64>| sea.kinematics(t, &p).1.velocity.z;
            let div = (uh(q + e * dx) - uh(q - e * dx)) / (2.0 * dx)
                + (uz(q + Vector3::z() * dx) - uz(q - Vector3::z() * dx)) / (2.0 * dx);
            assert!(div.abs() < 1e-7, "divergence {div}");
        }
        // on the bed the vertical velocity vanishes
        let sea = sea.realize_in(9.81, Some(20.0)).unwrap();
        let (_, k) = sea.kinematics(1.0, &Vector3::new(3.0, 0.0, -20.0));
        assert!(k.velocity.z.abs() < 1e-15);
    }

    #[test]
    fn wheeler_stretching_takes_the_kinematics_at_the_stretched_depth_in_a_crest() {
        let (a, omega, h, g) = (1.5, 0.7, 20.0, 9.81);
        // a point 0.8 m above the mean surface, under a crest 1.5 cos(0.6) = 1.238 m high
        let theta: f64 = 0.6;
        let (t, p) = (theta / omega, Vector3::new(0.0, 0.0, 0.8));
        let wave = SeaState::Regular {
            amplitude: a,
            omega,
            direction: 0.0,
            phase: 0.0,
        };
        let zeta = a * theta.cos();
        for depth in [Some(h), None] {
            let k = wavenumber(omega, g, depth);
            let sea = wave.realize_in(g, depth).unwrap();
            let wheeler = sea.clone().with_stretching(Stretching::Wheeler);
            // the closed forms: Airy's depth factors at z' = (z - zeta) h / (h + zeta)
            let factors = |z: f64| -> (f64, f64) {
                match depth {
                    Some(h) => (
                        (k * (z + h)).cosh() / (k * h).sinh(),
                        (k * (z + h)).sinh() / (k * h).sinh(),
                    ),
                    None => ((k * z).exp(), (k * z).exp()),
                }
            };
            let stretched = match depth {
                Some(h) => (p.z - zeta) * h / (h + zeta),
                None => p.z - zeta,
            };
            for (s, z) in [(&wheeler, stretched), (&sea, 0.0)] {
                let (c, sn) = factors(z);
                let want = [
                    a * omega * c * theta.cos(),
                    -a * omega * sn * theta.sin(),
                    -a * omega * omega * c * theta.sin(),
                    -a * omega * omega * sn * theta.cos(),
                ];
                let (e, kin) = s.kinematics(t, &p);
                let got = [
                    kin.velocity.x,
                    kin.velocity.z,
                    kin.acceleration.x,
                    kin.acceleration.z,
                ];
                assert!((e - zeta).abs() < 1e-12);
                for (g, w) in got.iter().zip(want) {
                    assert!(
                        (g - w).abs() < 1e-12,
                        "{depth:?} {:?}: {got:?} vs {want:?}",
                        s.stretching
                    );
                }
            }
            // stretched below the mean level: smaller than the unstretched value at z = 0
            let below = wheeler.kinematics(t, &p).1.velocity.x;
            assert!(below < sea.kinematics(t, &p).1.velocity.x && stretched < 0.0);
            // at the surface itself, Wheeler's kinematics are those of z = 0
            let at = Vector3::new(0.0, 0.0, zeta);
            assert!(
                (wheeler.kinematics(t, &at).1.velocity
                    - sea.kinematics(t, &Vector3::zeros()).1.velocity)
                    .norm()
                    < 1e-12
            );
        }
    }
}
