//! The rigid-body and hydrodynamic model: Fossen's 6-DOF equations in body FRD axes.
//!
//! ```text
//! M_RB ν̇ + C_RB(ν) ν + M_A ν̇_r + C_A(ν_r) ν_r + D(ν_r) ν_r + g(η) = τ,   ν_r = ν − ν_c
//! ```
//!
//! (Fossen 2021, eq. 10.1 with an irrotational current), solved as
//!
//! ```text
//! (M_RB + M_A) ν̇ = τ − C_RB(ν) ν − C_A(ν_r) ν_r − D_l ν_r − D_q (|ν_r| ∘ ν_r) + τ_cf(ν_r)
//!                  + M_A ν̇_c − g(η)
//! ```
//!
//! where `ν̇_c` is the body-axes rate of the current velocity (`−ω × v_c` for a current that is
//! constant in the world, plus its change along the path for a depth profile), `D_q` multiplies
//! the element-wise `|ν_r| ν_r` (diagonal in most data sets, a full matrix allowed) and `τ_cf`
//! is the optional strip-theory cross-flow drag of PVS. All quantities are in FRD about the
//! body origin (CO). Locked degrees of freedom (a planar 3-DOF ship) get ν̇ = 0: the inverse mass
//! matrix is that of the free ones.
//!
//! `C_RB` is the parametrization independent of the linear velocity (Fossen 2021, eq. 3.57):
//! `C_RB(ν) ν = [m (ω×v + ω×(ω×r_g)); m r_g×(ω×v) + ω×(I_o ω)]`. With it,
//! `M_RB ν̇_c + C_RB(ν) ν_c = 0` for an irrotational current, so this form equals PVS's
//! `M ν̇_r + C_RB(ν) ν_r + …` (Fossen 2021, Property 10.1). `C_A` is PVS's `m2c` of the
//! symmetrized `M_A`. Both satisfy `νᵀ C(ν) ν = 0`: without damping and forces, the kinetic
//! energy `½ νᵀ (M_RB + M_A) ν` is constant.
//!
//! In vacuum (`Fluid::in_water == false`) the hydrodynamic terms (M_A, C_A, D, cross-flow) and
//! buoyancy vanish; the weight `m g` acts at the centre of gravity.

use crate::frames::{Matrix6, Vector6};
use crate::thruster::Thruster;
use crate::BodyError;
use nalgebra::{Matrix3, Vector3};

/// Whether each Coriolis–centripetal term is modelled ("model only what a scene requires").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Coriolis {
    /// Rigid-body term `C_RB(ν) ν` (needs a rigid-body `M_RB`).
    pub rigid: bool,
    /// Added-mass term `C_A(ν_r) ν_r` (Munk moments included).
    pub added: bool,
}

/// A point mass whose weight acts in the world vertical (PVS Otter payload), body FRD.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointWeight {
    /// Mass \[kg\] (its weight `mass · g` pulls along NED +z).
    pub mass: f64,
    /// Position \[m\], body FRD.
    pub r_frd: Vector3<f64>,
}

/// Hydrostatic restoring forces g(η).
// Built once per body, never moved in a hot loop: the size of the 6×6 variant is irrelevant.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Restoring {
    /// None (neutral everywhere, e.g. for energy checks).
    None,
    /// A fully submerged body (Fossen 2021, eq. 4.6): weight `W = m g` at the CG, buoyancy
    /// `B = ρ g ∇` at the CB, with `g` and `ρ` of the scene's environment.
    Submerged {
        /// Displaced volume ∇ \[m³\].
        volume: f64,
        /// Centre of buoyancy \[m\], body FRD.
        r_b_frd: Vector3<f64>,
    },
    /// A surface vessel: linear restoring `G η` about the floating equilibrium at η = 0
    /// (Fossen 2021, eq. 4.44), with `η = (x, y, z, φ, θ, ψ)` in NED, plus point weights
    /// not balanced at that equilibrium.
    Surface {
        /// Restoring matrix G (6×6) [N/m, N, N m/m, N m], NED/FRD; columns of x, y and ψ must be
        /// zero (no restoring in the horizontal plane).
        g_matrix: Matrix6,
        /// Extra weights (their force is added to τ: `+[f; r × f]`, `f = R_nbᵀ (0, 0, m g)`).
        point_weights: Vec<PointWeight>,
    },
}

/// Strip-theory cross-flow drag of PVS `crossFlowDrag`: `strips + 1` sections `dx = L/strips`
/// apart from `x = −L/2`, each with `dY = −½ ρ T C_d |v + x r| (v + x r) dx`, `dN = x dY`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossFlow {
    /// Length L \[m\].
    pub length: f64,
    /// Draft T \[m\].
    pub draft: f64,
    /// 2-D drag coefficient C_d [-] (see [`hoerner_cd`]).
    pub cd_2d: f64,
    /// Water density used by the strip integral [kg/m³] (PVS hard-codes 1026).
    pub density: f64,
    /// Number of strips (PVS: 20).
    pub strips: usize,
}

impl CrossFlow {
    /// Sway force and yaw moment (X, Y, Z, K, M, N) [N, N m] at the relative velocity `nu_r`.
    #[inline]
    pub fn forces(&self, nu_r: &Vector6) -> Vector6 {
        let dx = self.length / self.strips as f64;
        let c = 0.5 * self.density * self.draft * self.cd_2d * dx;
        let (v, r) = (nu_r[1], nu_r[5]);
        let (mut y, mut n) = (0.0, 0.0);
        // Accumulate x as PVS does (x += dx), to follow its rounding too.
        let mut x = -0.5 * self.length;
        for _ in 0..=self.strips {
            let u = v + x * r;
            let q = u.abs() * u;
            y -= c * q;
            n -= c * x * q;
            x += dx;
        }
        Vector6::new(0.0, y, 0.0, 0.0, 0.0, n)
    }
}

/// Hoerner's 2-D cross-flow drag coefficient for beam `beam` \[m\] and draft `draft` \[m\]:
/// linear interpolation in `B/(2T)` of the digitized curve in PVS `gnc.py` (`Hoerner`), held
/// constant beyond the table (as `np.interp`).
pub fn hoerner_cd(beam: f64, draft: f64) -> f64 {
    const X: [f64; 20] = [
        0.0109, 0.1766, 0.3530, 0.4519, 0.4728, 0.4929, 0.4933, 0.5585, 0.6464, 0.8336, 0.9880,
        1.3081, 1.6392, 1.8600, 2.3129, 2.6000, 3.0088, 3.4508, 3.7379, 4.0031,
    ];
    const Y: [f64; 20] = [
        1.9661, 1.9657, 1.8976, 1.7872, 1.5837, 1.2786, 1.2108, 1.0836, 0.9986, 0.8796, 0.8284,
        0.7599, 0.6914, 0.6571, 0.6307, 0.5962, 0.5868, 0.5859, 0.5599, 0.5593,
    ];
    let r = beam / (2.0 * draft);
    if r <= X[0] {
        return Y[0];
    }
    for i in 1..X.len() {
        if r <= X[i] {
            let s = (r - X[i - 1]) / (X[i] - X[i - 1]);
            return Y[i - 1] + s * (Y[i] - Y[i - 1]);
        }
    }
    Y[X.len() - 1]
}

/// The parameters of a body model, as plain data (presets return this; [`BodyModel::new`]
/// checks and freezes it). All axes are body FRD about the body origin (CO), world NED.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyParams {
    /// Rigid-body mass m \[kg\] (weight, rigid-body Coriolis).
    pub mass: f64,
    /// Centre of gravity r_g \[m\], body FRD.
    pub r_g_frd: Vector3<f64>,
    /// Rigid-body mass matrix M_RB about CO [kg, kg m, kg m²] (6×6). Normally
    /// `rigid_body_mass_matrix(m, r_g, I_o)`; may be a lumped matrix (PVS supply) when
    /// `coriolis.rigid` is off.
    pub m_rb: Matrix6,
    /// Added mass M_A [kg, kg m, kg m²] (6×6, a full matrix allowed).
    pub m_a: Matrix6,
    /// Linear damping D_l [N s/m, N s, N m s] (6×6): force `−D_l ν_r`.
    pub d_linear: Matrix6,
    /// Quadratic damping D_q [N s²/m², …] (6×6) on `|ν_r| ∘ ν_r`: force `−D_q (|ν_r| ∘ ν_r)`.
    pub d_quadratic: Matrix6,
    /// Optional cross-flow drag (PVS Otter).
    pub cross_flow: Option<CrossFlow>,
    /// Restoring forces.
    pub restoring: Restoring,
    /// Which Coriolis terms are modelled.
    pub coriolis: Coriolis,
    /// Free degrees of freedom (surge, sway, heave, roll, pitch, yaw); locked ones keep ν̇ = 0.
    pub dofs: [bool; 6],
    /// Thrusters (geometry in body FRD).
    pub thrusters: Vec<Thruster>,
}

/// `M_RB` about the origin of a rigid body of mass `m` \[kg\], centre of gravity `r_g` \[m\] and
/// inertia `i_g` [kg m²] about the CG (Fossen 2021, eq. 3.44):
/// `[[m I, −m S(r_g)], [m S(r_g), I_g − m S(r_g)²]]`.
pub fn rigid_body_mass_matrix(m: f64, r_g: &Vector3<f64>, i_g: &Matrix3<f64>) -> Matrix6 {
    let s = skew(r_g);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * s));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * s));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(i_g - m * s * s));
    out
}

/// Skew-symmetric matrix S(a) with `S(a) b = a × b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The fluid seen by a body at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fluid {
    /// Gravitational acceleration [m/s²].
    pub gravity: f64,
    /// Water density [kg/m³] (buoyancy of a submerged body).
    pub density: f64,
    /// Whether the body is in water (false: vacuum, no hydrodynamics).
    pub in_water: bool,
}

/// The motion of a body at one instant, NED/FRD.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionState {
    /// Rotation body FRD → NED.
    pub r_nb: Matrix3<f64>,
    /// Pose η = (x, y, z, φ, θ, ψ) [m, rad], NED (used by the linear restoring of surface
    /// vessels: z, φ, θ).
    pub eta_ned: Vector6,
    /// Velocity ν = (u, v, w, p, q, r) [m/s, rad/s], body FRD.
    pub nu: Vector6,
    /// Current velocity ν_c [m/s], body FRD (angular part zero).
    pub nu_c: Vector6,
    /// Rate of ν_c in body axes [m/s²].
    pub nu_c_dot: Vector6,
}

/// Where a passive force comes from ([`BodyModel::passive_by_source`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Passive {
    Coriolis,
    Damping,
    CurrentInertia,
}

/// One term of a sum of generalized forces, added or subtracted.
#[derive(Debug, Clone, Copy)]
enum Term {
    Plus(Vector6),
    Minus(Vector6),
}

impl Term {
    #[inline(always)]
    fn apply(self, to: &mut Vector6) {
        match self {
            Term::Plus(v) => *to += v,
            Term::Minus(v) => *to -= v,
        }
    }
}

/// The passive generalized forces of a body by source [N, N m], FRD about the body origin, as
/// they enter the right-hand side (signs included: each is a force on the body).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PassiveForces {
    /// Gravity and buoyancy (or a vessel's linear restoring and point weights): `−g(η)`.
    pub restoring: Vector6,
    /// Rigid-body and added-mass Coriolis-centripetal forces: `−C_RB(ν) ν − C_A(ν_r) ν_r`.
    pub coriolis: Vector6,
    /// Linear and quadratic damping and cross-flow drag on the velocity relative to the
    /// current: `−D_l ν_r − D_q (|ν_r| ∘ ν_r) + τ_cf`.
    pub damping: Vector6,
    /// The added mass's share of the current's acceleration in body axes: `M_A ν̇_c`.
    pub current_inertia: Vector6,
}

/// A checked, immutable body model with its precomputed inverse mass matrices.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyModel {
    params: BodyParams,
    m_a_sym: Matrix6,
    inertia_o: Matrix3<f64>,
    m_inv_water: Matrix6,
    m_inv_vacuum: Option<Matrix6>,
}

fn restricted_inverse(m: &Matrix6, dofs: &[bool; 6]) -> Option<Matrix6> {
    let mut a = *m;
    for i in (0..6).filter(|&i| !dofs[i]) {
        a.row_mut(i).fill(0.0);
        a.column_mut(i).fill(0.0);
        a[(i, i)] = 1.0;
    }
    let mut inv = a.try_inverse()?;
    for i in (0..6).filter(|&i| !dofs[i]) {
        inv.row_mut(i).fill(0.0);
        inv.column_mut(i).fill(0.0);
    }
    inv.iter().all(|v| v.is_finite()).then_some(inv)
}

fn all_finite6(m: &Matrix6) -> bool {
    m.iter().all(|v| v.is_finite())
}

impl BodyModel {
    /// Checks `params` and precomputes the inverse mass matrices.
    pub fn new(params: BodyParams) -> Result<Self, BodyError> {
        let p = &params;
        if !(p.mass > 0.0 && p.mass.is_finite()) {
            return Err(BodyError::invalid("mass must be > 0 kg"));
        }
        if !p.r_g_frd.iter().all(|v| v.is_finite()) {
            return Err(BodyError::invalid("centre of gravity must be finite"));
        }
        for (m, what) in [
            (&p.m_rb, "rigid-body mass matrix"),
            (&p.m_a, "added-mass matrix"),
            (&p.d_linear, "linear damping"),
            (&p.d_quadratic, "quadratic damping"),
        ] {
            if !all_finite6(m) {
                return Err(BodyError::invalid(format!("{what} must be finite")));
            }
        }
        let inertia_o: Matrix3<f64> = p.m_rb.fixed_view::<3, 3>(3, 3).into_owned();
        if p.coriolis.rigid {
            let expect = rigid_body_mass_matrix(p.mass, &p.r_g_frd, &Matrix3::zeros());
            let scale = p.m_rb.amax().max(1.0);
            let mut worst: f64 = 0.0;
            for i in 0..6 {
                for j in 0..6 {
                    if i < 3 || j < 3 {
                        worst = worst.max((p.m_rb[(i, j)] - expect[(i, j)]).abs());
                    }
                }
            }
            if worst > 1e-9 * scale {
                return Err(BodyError::invalid(
                    "rigid-body Coriolis needs M_RB = [[m I, -m S(r_g)], [m S(r_g), I_o]] with \
                     the body's mass and centre of gravity (turn coriolis.rigid off for a lumped \
                     mass matrix)",
                ));
            }
        }
        if let Restoring::Surface {
            g_matrix,
            point_weights,
        } = &p.restoring
        {
            if !all_finite6(g_matrix) {
                return Err(BodyError::invalid("restoring matrix must be finite"));
            }
            if [0usize, 1, 5]
                .iter()
                .any(|&j| g_matrix.column(j).iter().any(|v| *v != 0.0))
            {
                return Err(BodyError::invalid(
                    "restoring matrix columns of x, y and yaw must be zero",
                ));
            }
            if point_weights
                .iter()
                .any(|w| !w.mass.is_finite() || !w.r_frd.iter().all(|v| v.is_finite()))
            {
                return Err(BodyError::invalid("point weights must be finite"));
            }
        }
        if let Restoring::Submerged { volume, r_b_frd } = &p.restoring {
            if !(*volume >= 0.0 && volume.is_finite() && r_b_frd.iter().all(|v| v.is_finite())) {
                return Err(BodyError::invalid(
                    "submerged restoring needs a volume >= 0 m^3 and a finite centre of buoyancy",
                ));
            }
        }
        if let Some(cf) = &p.cross_flow {
            let ok = |v: f64| v > 0.0 && v.is_finite();
            if !(ok(cf.length) && ok(cf.draft) && ok(cf.density) && cf.cd_2d >= 0.0)
                || cf.strips == 0
            {
                return Err(BodyError::invalid(
                    "cross-flow drag needs positive length, draft, density and strips",
                ));
            }
        }
        for (i, t) in p.thrusters.iter().enumerate() {
            t.validate()?;
            if p.thrusters[..i].iter().any(|o| o.name == t.name) {
                return Err(BodyError::invalid(format!(
                    "thruster name `{}` is used twice",
                    t.name
                )));
            }
        }
        if !p.dofs.iter().any(|&d| d) {
            return Err(BodyError::invalid(
                "at least one degree of freedom must be free",
            ));
        }
        let m_water = p.m_rb + p.m_a;
        let m_inv_water = restricted_inverse(&m_water, &p.dofs).ok_or_else(|| {
            BodyError::invalid("mass matrix M_RB + M_A is singular on the free DOFs")
        })?;
        for i in (0..6).filter(|&i| p.dofs[i]) {
            if m_water[(i, i)] <= 0.0 {
                return Err(BodyError::invalid(format!(
                    "mass matrix diagonal entry {i} must be > 0"
                )));
            }
        }
        let m_inv_vacuum = restricted_inverse(&p.m_rb, &p.dofs);
        let m_a_sym = 0.5 * (p.m_a + p.m_a.transpose());
        Ok(Self {
            m_a_sym,
            inertia_o,
            m_inv_water,
            m_inv_vacuum,
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &BodyParams {
        &self.params
    }

    /// Thrusters (geometry in body FRD).
    pub fn thrusters(&self) -> &[Thruster] {
        &self.params.thrusters
    }

    /// The mass matrix `M_RB + M_A` (in water) or `M_RB` (vacuum), FRD.
    pub fn mass_matrix(&self, in_water: bool) -> Matrix6 {
        if in_water {
            self.params.m_rb + self.params.m_a
        } else {
            self.params.m_rb
        }
    }

    /// The inverse mass matrix restricted to the free DOFs (zero rows and columns for locked
    /// ones), FRD; `None` in vacuum when `M_RB` alone is singular (a lumped vessel model).
    pub fn inverse_mass_matrix(&self, in_water: bool) -> Option<&Matrix6> {
        if in_water {
            Some(&self.m_inv_water)
        } else {
            self.m_inv_vacuum.as_ref()
        }
    }

    /// Kinetic energy `½ νᵀ M ν` \[J\] with `M = M_RB + sym(M_A)` in water, `M_RB` in vacuum.
    pub fn kinetic_energy(&self, nu: &Vector6, in_water: bool) -> f64 {
        let m = if in_water {
            self.params.m_rb + self.m_a_sym
        } else {
            self.params.m_rb
        };
        0.5 * nu.dot(&(m * nu))
    }

    /// `C_RB(ν) ν` [N, N m], FRD.
    #[inline(always)]
    pub fn rigid_coriolis(&self, nu: &Vector6) -> Vector6 {
        let m = self.params.mass;
        let rg = self.params.r_g_frd;
        let v = nu.fixed_rows::<3>(0).into_owned();
        let w = nu.fixed_rows::<3>(3).into_owned();
        let wxv = w.cross(&v);
        let lin = m * (wxv + w.cross(&w.cross(&rg)));
        let ang = m * rg.cross(&wxv) + w.cross(&(self.inertia_o * w));
        Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
    }

    /// `C_A(ν_r) ν_r` [N, N m], FRD (PVS `m2c` of the symmetrized `M_A`).
    #[inline(always)]
    pub fn added_coriolis(&self, nu_r: &Vector6) -> Vector6 {
        let a6 = self.m_a_sym * nu_r;
        let a = a6.fixed_rows::<3>(0).into_owned();
        let b = a6.fixed_rows::<3>(3).into_owned();
        let v = nu_r.fixed_rows::<3>(0).into_owned();
        let w = nu_r.fixed_rows::<3>(3).into_owned();
        let lin = w.cross(&a);
        let ang = v.cross(&a) + w.cross(&b);
        Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
    }

    /// Hydrostatic and gravity forces as they enter the right-hand side (`−g(η)` plus point
    /// weights; the weight alone in vacuum) [N, N m], FRD.
    pub fn restoring_forces(&self, s: &MotionState, fluid: &Fluid) -> Vector6 {
        let p = &self.params;
        let down = |w: f64| s.r_nb.transpose() * Vector3::new(0.0, 0.0, w);
        let wrench = |f: Vector3<f64>, r: &Vector3<f64>| {
            let m = r.cross(&f);
            Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
        };
        if !fluid.in_water {
            return wrench(down(p.mass * fluid.gravity), &p.r_g_frd);
        }
        match &p.restoring {
            Restoring::None => Vector6::zeros(),
            Restoring::Submerged { volume, r_b_frd } => {
                let f_g = down(p.mass * fluid.gravity);
                let f_b = down(-fluid.density * fluid.gravity * volume);
                wrench(f_g, &p.r_g_frd) + wrench(f_b, r_b_frd)
            }
            Restoring::Surface {
                g_matrix,
                point_weights,
            } => {
                let mut f = -(g_matrix * s.eta_ned);
                for w in point_weights {
                    f += wrench(down(w.mass * fluid.gravity), &w.r_frd);
                }
                f
            }
        }
    }

    /// Every generalized force except τ: `−C_RB ν − C_A ν_r − D(ν_r) ν_r + τ_cf + M_A ν̇_c − g`
    /// [N, N m], FRD.
    pub fn passive_forces(&self, s: &MotionState, fluid: &Fluid) -> Vector6 {
        let mut f = self.restoring_forces(s, fluid);
        self.motion_forces(s, fluid, |_, term| term.apply(&mut f));
        f
    }

    /// [`BodyModel::passive_forces`] by source, FRD: their sum is it to rounding.
    pub fn passive_by_source(&self, s: &MotionState, fluid: &Fluid) -> PassiveForces {
        let mut out = PassiveForces {
            restoring: self.restoring_forces(s, fluid),
            ..PassiveForces::default()
        };
        self.motion_forces(s, fluid, |source, term| match source {
            Passive::Coriolis => term.apply(&mut out.coriolis),
            Passive::Damping => term.apply(&mut out.damping),
            Passive::CurrentInertia => term.apply(&mut out.current_inertia),
        });
        out
    }

    /// The passive forces that depend on the motion, each handed to `add` with its source and
    /// its sign, in the order [`BodyModel::passive_forces`] sums them.
    #[inline(always)]
    fn motion_forces(&self, s: &MotionState, fluid: &Fluid, mut add: impl FnMut(Passive, Term)) {
        let p = &self.params;
        if p.coriolis.rigid {
            add(Passive::Coriolis, Term::Minus(self.rigid_coriolis(&s.nu)));
        }
        if fluid.in_water {
            let nu_r = s.nu - s.nu_c;
            if p.coriolis.added {
                add(Passive::Coriolis, Term::Minus(self.added_coriolis(&nu_r)));
            }
            add(Passive::Damping, Term::Minus(p.d_linear * nu_r));
            add(
                Passive::Damping,
                Term::Minus(p.d_quadratic * nu_r.map(|x| x.abs() * x)),
            );
            if let Some(cf) = &p.cross_flow {
                add(Passive::Damping, Term::Plus(cf.forces(&nu_r)));
            }
            add(Passive::CurrentInertia, Term::Plus(p.m_a * s.nu_c_dot));
        }
    }

    /// ν̇ [m/s², rad/s²], FRD, under the generalized force `tau` [N, N m] (thrusters, ports).
    /// Errors in vacuum for a model whose `M_RB` alone is singular.
    #[inline]
    pub fn nu_dot(
        &self,
        s: &MotionState,
        fluid: &Fluid,
        tau: &Vector6,
    ) -> Result<Vector6, BodyError> {
        let m_inv = self.inverse_mass_matrix(fluid.in_water).ok_or_else(|| {
            BodyError::invalid("this model has no rigid-body mass matrix for vacuum")
        })?;
        Ok(m_inv * (self.passive_forces(s, fluid) + tau))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_body() -> BodyModel {
        let rg = Vector3::new(0.1, -0.05, 0.2);
        let ig = Matrix3::new(2.0, 0.1, 0.0, 0.1, 3.0, 0.2, 0.0, 0.2, 4.0);
        let mut m_a = Matrix6::from_diagonal(&Vector6::new(5.0, 8.0, 12.0, 0.5, 0.7, 0.9));
        m_a[(1, 5)] = 0.8;
        m_a[(5, 1)] = 0.8;
        m_a[(2, 4)] = -0.6;
        m_a[(4, 2)] = -0.6;
        BodyModel::new(BodyParams {
            mass: 20.0,
            r_g_frd: rg,
            m_rb: rigid_body_mass_matrix(20.0, &rg, &ig),
            m_a,
            d_linear: Matrix6::zeros(),
            d_quadratic: Matrix6::zeros(),
            cross_flow: None,
            restoring: Restoring::None,
            coriolis: Coriolis {
                rigid: true,
                added: true,
            },
            dofs: [true; 6],
            thrusters: vec![],
        })
        .unwrap()
    }

    #[test]
    fn coriolis_terms_do_no_work() {
        let b = test_body();
        let nu = Vector6::new(1.0, -0.4, 0.3, 0.2, -0.5, 0.7);
        assert!(nu.dot(&b.rigid_coriolis(&nu)).abs() < 1e-12);
        assert!(nu.dot(&b.added_coriolis(&nu)).abs() < 1e-12);
    }

    #[test]
    fn rigid_coriolis_matches_the_matrix_form_of_fossen() {
        // C_RB = [[m S(w), -m S(w) S(rg)], [m S(rg) S(w), -S(I_o w)]] (Fossen 2021, eq. 3.57).
        let b = test_body();
        let p = b.params();
        let nu = Vector6::new(1.0, -0.4, 0.3, 0.2, -0.5, 0.7);
        let w = Vector3::new(nu[3], nu[4], nu[5]);
        let io = p.m_rb.fixed_view::<3, 3>(3, 3).into_owned();
        let mut c = Matrix6::zeros();
        c.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(p.mass * skew(&w)));
        c.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-p.mass * skew(&w) * skew(&p.r_g_frd)));
        c.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(p.mass * skew(&p.r_g_frd) * skew(&w)));
        c.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(-skew(&(io * w))));
        assert!((c * nu - b.rigid_coriolis(&nu)).norm() < 1e-12);
    }

    #[test]
    fn locked_dofs_get_no_acceleration() {
        let mut p = test_body().params().clone();
        p.dofs = [true, true, false, false, false, true];
        p.coriolis.rigid = false;
        let b = BodyModel::new(p).unwrap();
        let s = MotionState {
            r_nb: Matrix3::identity(),
            eta_ned: Vector6::zeros(),
            nu: Vector6::zeros(),
            nu_c: Vector6::zeros(),
            nu_c_dot: Vector6::zeros(),
        };
        let fluid = Fluid {
            gravity: 9.81,
            density: 1025.0,
            in_water: true,
        };
        let tau = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        let a = b.nu_dot(&s, &fluid, &tau).unwrap();
        assert_eq!((a[2], a[3], a[4]), (0.0, 0.0, 0.0));
        // The free ones solve the reduced system M_ff a_f = tau_f.
        let m = b.mass_matrix(true);
        for &i in &[0usize, 1, 5] {
            let row: f64 = [0usize, 1, 5].iter().map(|&j| m[(i, j)] * a[j]).sum();
            assert!((row - tau[i]).abs() < 1e-12, "row {i}: {row}");
        }
    }

    #[test]
    fn hoerner_interpolates_the_pvs_table() {
        assert!((hoerner_cd(2.0 * 0.5585, 1.0) - 1.0836).abs() < 1e-12);
        assert!((hoerner_cd(0.0, 1.0) - 1.9661).abs() < 1e-12);
        assert!((hoerner_cd(100.0, 1.0) - 0.5593).abs() < 1e-12);
    }

    #[test]
    fn submerged_restoring_is_zero_for_a_neutral_upright_body() {
        let mut p = test_body().params().clone();
        p.r_g_frd = Vector3::zeros();
        p.m_rb = rigid_body_mass_matrix(20.0, &Vector3::zeros(), &Matrix3::identity());
        p.restoring = Restoring::Submerged {
            volume: 20.0 / 1000.0,
            r_b_frd: Vector3::new(0.0, 0.0, -0.02),
        };
        let b = BodyModel::new(p).unwrap();
        let fluid = Fluid {
            gravity: 9.81,
            density: 1000.0,
            in_water: true,
        };
        let mut s = MotionState {
            r_nb: Matrix3::identity(),
            eta_ned: Vector6::zeros(),
            nu: Vector6::zeros(),
            nu_c: Vector6::zeros(),
            nu_c_dot: Vector6::zeros(),
        };
        assert!(b.restoring_forces(&s, &fluid).norm() < 1e-12);
        // Rolled by φ > 0: the buoyancy above the CG rights it (K < 0), magnitude B z_b sin φ.
        s.r_nb = crate::kinematics::rotation_from_euler_zyx(0.1, 0.0, 0.0);
        let f = b.restoring_forces(&s, &fluid);
        let expect = -20.0 * 9.81 * 0.02 * 0.1f64.sin();
        assert!((f[3] - expect).abs() < 1e-12, "{} vs {expect}", f[3]);
    }
}
