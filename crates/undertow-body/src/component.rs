//! [`Body`]: a rigid body as a scene component (`Role::Node`).
//!
//! State block (length `13 + n_thrusters`):
//!
//! | entries | meaning | frame |
//! |---|---|---|
//! | 0..3 | position of the body origin \[m\] | world |
//! | 3..7 | unit quaternion (w, x, y, z) of body FLU in world | |
//! | 7..13 | ν = (u, v, w, p, q, r) [m/s, rad/s] | body FLU |
//! | 13.. | thruster actuator states [their unit] | |
//!
//! Position and quaternion are kinematic (semi-implicit Euler steps them with the new ν, as
//! PVS does); ν and the thruster states are dynamic. The model runs in FRD ([`crate::fossen`]);
//! conversions happen in [`crate::frames`] only.
//!
//! A body with waves reports its pose as low-frequency + wave-frequency motion (Fossen's
//! superposition `y = η + η_WF`), and moves its ports with the wave-frequency motion too; the
//! velocity columns are the low-frequency ν.

use std::sync::Arc;

use crate::allocation::{Allocation, Allocator};
use crate::contact::{BodyContact, BodyContactPoint};
use crate::fossen::skew;
use crate::fossen::{BodyModel, Fluid, MotionState};
use crate::frames::{
    flu6_to_frd, frd6_to_flu, matrix6_swap, ned_to_world, rotation_swap, world_to_ned, Vector6,
};
use crate::kinematics::{
    euler_zyx, quaternion_norm_ok, quaternion_rate, rotation_matrix, unwrap_near,
    QUATERNION_NORM_GAIN,
};
use crate::waves::{RaoTable, Sea, WaveFrequencyMotion, WaveMotion};
use crate::BodyError;
use nalgebra::{Matrix3, Quaternion, SMatrix, Vector3};
use undertow_core::{
    Component, Env, InputError, InputSpec, PortId, PortKinematics, Ports, RhsError, Role,
    SensorSpec,
};

/// Index of the first quaternion entry in the state block.
pub const QUAT: usize = 3;
/// Index of the first velocity entry.
pub const NU: usize = 7;
/// Index of the first thruster state.
pub const THRUSTERS: usize = 13;

/// Base output columns (without the `<body>.` prefix).
pub const POSE_COLUMNS: [&str; 12] = [
    "x", "y", "z", "roll", "pitch", "yaw", "u", "v", "w", "p", "q", "r",
];

/// The sources of a body's per-source force columns ([`Component::force_columns`],
/// docs/outputs.md "Forces per source"), before its `contact` (with contact points) and one
/// `pull_<tether>` per port.
pub const FORCE_SOURCES: [&str; 5] = [
    "thrust",
    "damping",
    "restoring",
    "coriolis",
    "current_inertia",
];

/// The six columns of one source: force \[N\] and moment about the body origin \[N m\], world
/// axes.
pub const WRENCH_AXES: [&str; 6] = ["fx", "fy", "fz", "mx", "my", "mz"];

/// One step of a piecewise-constant thruster command.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandStep {
    /// Start \[s\]; the step holds until the next one starts.
    pub t: f64,
    /// One command per thruster, in each thruster's unit (RPM, rad/s, normalized).
    pub values: Vec<f64>,
}

/// One step of a piecewise-constant desired generalized force (through allocation).
#[derive(Debug, Clone, PartialEq)]
pub struct ForceStep {
    /// Start \[s\].
    pub t: f64,
    /// Desired (X, Y, Z, K, M, N) [N, N m], body FLU, about the body origin.
    pub tau_b: Vector6,
}

/// What drives the thrusters.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Command {
    /// Zero command.
    #[default]
    None,
    /// Thruster commands, piecewise constant in time (one step for a constant command). Before
    /// the first step the command is zero.
    Thrusters(Vec<CommandStep>),
    /// A desired body force, piecewise constant, allocated to the thrusters once per step at
    /// build ([`Body::allocations`] reports whether each could be met). Zero before the first
    /// step.
    Force(Vec<ForceStep>),
}

/// The initial state of a body.
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    /// Position of the body origin \[m\], world frame.
    pub position_w: Vector3<f64>,
    /// Orientation of body FLU in world (normalized on use).
    pub orientation: Quaternion<f64>,
    /// ν [m/s, rad/s], body FLU.
    pub nu_b: Vector6,
    /// Thruster states [their unit]; `None`: zero.
    pub thruster_states: Option<Vec<f64>>,
}

impl Default for InitialState {
    fn default() -> Self {
        Self {
            position_w: Vector3::zeros(),
            orientation: Quaternion::identity(),
            nu_b: Vector6::zeros(),
            thruster_states: None,
        }
    }
}

#[derive(Debug, Clone)]
struct BodyPort {
    offset_b: Vector3<f64>,
    id: PortId,
    k_water: Matrix3<f64>,
    k_vacuum: Matrix3<f64>,
}

#[derive(Debug, Clone)]
struct PlannedForce {
    t: f64,
    commands: Vec<f64>,
    allocation: Allocation,
}

/// What a body is built from and never changes in a run: shared by every run of a scene (a
/// run's copy of the body copies the pointer, not the thrusters, the command plan and the
/// RAO tables).
#[derive(Debug, Clone)]
struct Built {
    name: String,
    model: BodyModel,
    initial: InitialState,
    command: Command,
    plan: Vec<PlannedForce>,
    unit_wrenches: Vec<Vector6>,
    waves: Option<WaveMotion>,
    ports: Vec<BodyPort>,
    /// drawing box (length, width, height) \[m\], body axes; reported in the summary only
    dimensions: Option<[f64; 3]>,
}

/// A rigid body in a scene. See the module docs for the state layout.
#[derive(Debug, Clone)]
pub struct Body {
    /// The parameters (set-up only: the builder methods change them before any copy).
    built: Arc<Built>,
    yaw_ref: f64,
    /// thruster commands set by a controller ([`Component::set_inputs`]), replacing `command`
    live: Option<Vec<f64>>,
    /// contact points against the scene's seabed and obstacles (none: nothing is computed)
    contact: Option<BodyContact>,
    /// The allocator of the `force` input (None without thrusters), its work buffers, and the
    /// outcome of its last allocation (saturation, unmet part).
    allocator: Option<Allocator>,
    thrust_buf: Vec<f64>,
    command_buf: Vec<f64>,
    last_allocation: Option<Allocation>,
}

/// Wave-frequency displacement of the body, world frame: translation, its rates, and the small
/// rotation vector with its rates.
#[derive(Debug, Clone, Copy, Default)]
struct WaveOffset {
    dp: Vector3<f64>,
    dp_dot: Vector3<f64>,
    dp_ddot: Vector3<f64>,
    dth: Vector3<f64>,
    dth_dot: Vector3<f64>,
    dth_ddot: Vector3<f64>,
    /// (roll, pitch, yaw) increments in the world convention.
    d_euler: [f64; 3],
}

impl WaveOffset {
    fn new(wf: &WaveFrequencyMotion, yaw_w: f64) -> Self {
        // Heading axes (x fwd, y stbd, z down) rotated by ψ_ned in NED, then to world:
        // v_w = T Rz(ψ_ned) s = Rz(ψ_w) (T s).
        let (s, c) = yaw_w.sin_cos();
        let rot = |x: f64, y: f64, z: f64| {
            let (x, y, z) = (x, -y, -z);
            Vector3::new(c * x - s * y, s * x + c * y, z)
        };
        let e = &wf.eta;
        Self {
            dp: rot(e[0], e[1], e[2]),
            dp_dot: rot(wf.eta_dot[0], wf.eta_dot[1], wf.eta_dot[2]),
            dp_ddot: rot(wf.eta_ddot[0], wf.eta_ddot[1], wf.eta_ddot[2]),
            dth: rot(e[3], e[4], e[5]),
            dth_dot: rot(wf.eta_dot[3], wf.eta_dot[4], wf.eta_dot[5]),
            dth_ddot: rot(wf.eta_ddot[3], wf.eta_ddot[4], wf.eta_ddot[5]),
            d_euler: [e[3], -e[4], -e[5]],
        }
    }
}

fn check_times(times: impl Iterator<Item = f64>) -> Result<(), BodyError> {
    let mut prev: Option<f64> = None;
    for t in times {
        // −∞ is allowed: a constant command holds from the start, whenever that is.
        if t.is_nan() || t == f64::INFINITY || prev.is_some_and(|p| t <= p) {
            return Err(BodyError::invalid(
                "command step times must be strictly increasing (and not NaN or +inf)",
            ));
        }
        prev = Some(t);
    }
    Ok(())
}

impl Body {
    /// A body called `name` with model `model`, initial state `initial` and command `command`.
    /// A force command is allocated here, once per step.
    pub fn new(
        name: impl Into<String>,
        model: BodyModel,
        initial: InitialState,
        command: Command,
    ) -> Result<Self, BodyError> {
        let name = name.into();
        let nt = model.thrusters().len();
        if !quaternion_norm_ok(&initial.orientation)
            || !initial.position_w.iter().all(|v| v.is_finite())
            || !initial.nu_b.iter().all(|v| v.is_finite())
        {
            return Err(BodyError::invalid(
                "initial position, velocity and orientation must be finite (orientation non-zero)",
            ));
        }
        if let Some(s) = &initial.thruster_states {
            if s.len() != nt || s.iter().any(|v| !v.is_finite()) {
                return Err(BodyError::invalid(format!(
                    "initial thruster states: {nt} finite values expected"
                )));
            }
        }
        let mut plan = Vec::new();
        match &command {
            Command::None => {}
            Command::Thrusters(steps) => {
                check_times(steps.iter().map(|s| s.t))?;
                for s in steps {
                    if s.values.len() != nt {
                        return Err(BodyError::invalid(format!(
                            "thruster command at t = {} s: {nt} values expected (one per \
                             thruster), got {}",
                            s.t,
                            s.values.len()
                        )));
                    }
                    if let Some((k, v)) = s.values.iter().enumerate().find(|(_, v)| !v.is_finite())
                    {
                        return Err(BodyError::invalid(format!(
                            "thruster command at t = {} s: finite values expected, value {k} \
                             is {v}",
                            s.t
                        )));
                    }
                }
            }
            Command::Force(steps) => {
                check_times(steps.iter().map(|s| s.t))?;
                let mut alloc = Allocator::new(model.thrusters(), None)?;
                let mut thrust = vec![0.0; nt];
                for s in steps {
                    if s.tau_b.iter().any(|v| !v.is_finite()) {
                        return Err(BodyError::invalid("desired force must be finite"));
                    }
                    let allocation = alloc.allocate(&flu6_to_frd(&s.tau_b), &mut thrust);
                    let commands = model
                        .thrusters()
                        .iter()
                        .zip(&thrust)
                        .map(|(t, &f)| t.command_for_thrust(f))
                        .collect();
                    plan.push(PlannedForce {
                        t: s.t,
                        commands,
                        allocation,
                    });
                }
            }
        }
        let yaw_ref = euler_zyx(&rotation_matrix(&initial.orientation))[2];
        let n_thrusters = model.thrusters().len();
        let allocator = if n_thrusters > 0 {
            Some(Allocator::new(model.thrusters(), None)?)
        } else {
            None
        };
        let built = Built {
            unit_wrenches: model
                .thrusters()
                .iter()
                .map(|t| t.unit_wrench_frd())
                .collect(),
            name,
            model,
            initial,
            command,
            plan,
            waves: None,
            ports: Vec::new(),
            dimensions: None,
        };
        Ok(Self {
            built: Arc::new(built),
            yaw_ref,
            live: None,
            contact: None,
            allocator,
            thrust_buf: vec![0.0; n_thrusters],
            command_buf: Vec::with_capacity(n_thrusters),
            last_allocation: None,
        })
    }

    /// The outcome of the last allocation of the `force` input (what was achieved, what was
    /// not met, whether a thruster saturated), body FRD; `None` before the first.
    pub fn last_allocation(&self) -> Option<&Allocation> {
        self.last_allocation.as_ref()
    }

    /// Whether this body and `other` share their parameters (one a copy of the other, as each
    /// run of a scene made with `undertow_graph::Model::data` is): the model, the command
    /// plan, the ports and the RAO tables are one allocation, not copies.
    pub fn shares_parameters_with(&self, other: &Body) -> bool {
        Arc::ptr_eq(&self.built, &other.built)
    }

    /// The model.
    pub fn model(&self) -> &BodyModel {
        &self.built.model
    }

    /// The command.
    pub fn command(&self) -> &Command {
        &self.built.command
    }

    /// For a force command: each step's start \[s\] and allocation outcome (achieved and unmet
    /// generalized force in body FRD, saturation, feasibility).
    pub fn allocations(&self) -> Vec<(f64, Allocation)> {
        self.built
            .plan
            .iter()
            .map(|p| (p.t, p.allocation))
            .collect()
    }

    /// Adds wave-frequency motion from the realized sea `sea` and the vessel's RAO table.
    pub fn set_waves(&mut self, sea: Sea, rao: &RaoTable) {
        Arc::make_mut(&mut self.built).waves = Some(WaveMotion::new(sea, rao));
    }

    /// The wave-frequency motion, if the body has waves.
    pub fn waves(&self) -> Option<&WaveMotion> {
        self.built.waves.as_ref()
    }

    /// Puts the body's contact `points` in contact with `terrain` under `law`
    /// ([`crate::contact`]); their default damping is critical for the body's heave mass.
    pub fn set_contact(
        &mut self,
        terrain: std::sync::Arc<undertow_ocean::Terrain>,
        law: &undertow_ocean::ContactLaw,
        points: &[BodyContactPoint],
    ) {
        let mass = self.built.model.mass_matrix(true)[(2, 2)];
        self.contact = Some(BodyContact::new(terrain, law, points, mass));
    }

    /// Attaches port `id` at `offset_b` \[m\], body FLU, from the body origin. Its effective
    /// inverse mass `J M⁻¹ Jᵀ` (J the 3×6 map from ν to the point's velocity) is computed here.
    pub fn add_port(&mut self, offset_b: Vector3<f64>, id: PortId) {
        let (k_water, k_vacuum) = (
            self.point_inverse_mass(true, &offset_b, &offset_b),
            self.point_inverse_mass(false, &offset_b, &offset_b),
        );
        Arc::make_mut(&mut self.built).ports.push(BodyPort {
            offset_b,
            id,
            k_water,
            k_vacuum,
        });
    }

    /// `J_p M⁻¹ J_qᵀ` in body FLU axes: the acceleration of the point at `p_b` per unit force at
    /// the point at `q_b` (offsets from the body origin, m); zero for a body that has no
    /// inverse mass in this medium.
    fn point_inverse_mass(
        &self,
        in_water: bool,
        p_b: &Vector3<f64>,
        q_b: &Vector3<f64>,
    ) -> Matrix3<f64> {
        let j = |r: &Vector3<f64>| {
            let mut j = SMatrix::<f64, 3, 6>::zeros();
            j.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&Matrix3::identity());
            j.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
            j
        };
        self.built
            .model
            .inverse_mass_matrix(in_water)
            .map_or(Matrix3::zeros(), |m_inv| {
                j(p_b) * matrix6_swap(m_inv) * j(q_b).transpose()
            })
    }

    /// The thrusters' commands held at time `t` (one per thruster), `None` for all zero
    /// (before the first command).
    #[inline]
    fn commands_at(&self, t: f64) -> Option<&[f64]> {
        if let Some(u) = &self.live {
            return Some(u);
        }
        match &self.built.command {
            Command::None => None,
            Command::Thrusters(steps) => {
                let k = steps.partition_point(|s| s.t <= t);
                (k > 0).then(|| steps[k - 1].values.as_slice())
            }
            Command::Force(_) => self.active_plan(t).map(|p| p.commands.as_slice()),
        }
    }

    fn active_plan(&self, t: f64) -> Option<&PlannedForce> {
        let k = self.built.plan.partition_point(|s| s.t <= t);
        (k > 0).then(|| &self.built.plan[k - 1])
    }

    /// ν̇ in body FLU from the state block, with or without the port loads.
    fn nu_dot_b(
        &self,
        env: &Env,
        y: &[f64],
        r_wb: &Matrix3<f64>,
        ports: Option<&Ports>,
    ) -> Result<Vector6, RhsError> {
        let mut tau = self.thrust_frd(y);
        // Port loads (world forces at body points) as a generalized force about the origin.
        if let Some(ports) = ports {
            let mut tau_b = Vector6::zeros();
            for port in &self.built.ports {
                tau_b += port_wrench_b(port, ports, r_wb);
            }
            tau += flu6_to_frd(&tau_b);
        }
        if let Some(c) = &self.contact {
            tau += flu6_to_frd(&self.contact_wrench_b(c, y, r_wb));
        }
        let (state, fluid) = self.motion_state(env, y, r_wb);
        let nu_dot = self
            .built
            .model
            .nu_dot(&state, &fluid, &tau)
            .map_err(|e| RhsError {
                message: format!("body `{}`: {e}", self.built.name),
            })?;
        Ok(frd6_to_flu(&nu_dot))
    }

    /// The thrusters' generalized force at their states in `y` [N, N m], FRD.
    #[inline(always)]
    fn thrust_frd(&self, y: &[f64]) -> Vector6 {
        let mut tau = Vector6::zeros();
        for (i, (t, w)) in self
            .built
            .model
            .thrusters()
            .iter()
            .zip(&self.built.unit_wrenches)
            .enumerate()
        {
            tau += w * t.thrust(y[THRUSTERS + i]);
        }
        tau
    }

    /// The contact points' generalized force [N, N m], body FLU.
    #[inline(always)]
    fn contact_wrench_b(&self, c: &BodyContact, y: &[f64], r_wb: &Matrix3<f64>) -> Vector6 {
        let p_w = Vector3::new(y[0], y[1], y[2]);
        let v_b = Vector3::new(y[NU], y[NU + 1], y[NU + 2]);
        let w_b = Vector3::new(y[NU + 3], y[NU + 4], y[NU + 5]);
        c.wrench_b(&p_w, r_wb, &v_b, &w_b)
    }

    /// The motion (pose, velocity, the current and its rate in body axes) and the fluid at the
    /// state `y`, NED/FRD, as the passive forces take them.
    #[inline(always)]
    fn motion_state(&self, env: &Env, y: &[f64], r_wb: &Matrix3<f64>) -> (MotionState, Fluid) {
        let p_w = Vector3::new(y[0], y[1], y[2]);
        let nu_b = Vector6::from_column_slice(&y[NU..NU + 6]);
        let nu = flu6_to_frd(&nu_b);
        let r_nb = rotation_swap(r_wb);
        // Pose and current in NED/FRD.
        let p_ned = world_to_ned(&p_w);
        let e = euler_zyx(&r_nb);
        let eta_ned = Vector6::new(p_ned.x, p_ned.y, p_ned.z, e[0], e[1], e[2]);
        let in_water = env.water.is_some();
        let (mut nu_c, mut nu_c_dot) = (Vector6::zeros(), Vector6::zeros());
        if let Some(water) = &env.water {
            let vc1 = r_nb.transpose() * world_to_ned(&water.current.velocity_at(&p_w));
            let w = Vector3::new(nu[3], nu[4], nu[5]);
            // Body-axes rate of a current fixed in the world: −ω × v_c.
            let mut vc1_dot = -w.cross(&vc1);
            if !water.current.is_uniform() {
                // Plus its change along the path through a depth profile.
                const DZ: f64 = 1e-3;
                let dz = Vector3::new(0.0, 0.0, DZ);
                let dvdz = (water.current.velocity_at(&(p_w + dz))
                    - water.current.velocity_at(&(p_w - dz)))
                    / (2.0 * DZ);
                let zdot = (r_wb * Vector3::new(nu_b[0], nu_b[1], nu_b[2])).z;
                vc1_dot += r_nb.transpose() * world_to_ned(&(dvdz * zdot));
            }
            nu_c = Vector6::new(vc1.x, vc1.y, vc1.z, 0.0, 0.0, 0.0);
            nu_c_dot = Vector6::new(vc1_dot.x, vc1_dot.y, vc1_dot.z, 0.0, 0.0, 0.0);
        }
        let state = MotionState {
            r_nb,
            eta_ned,
            nu,
            nu_c,
            nu_c_dot,
        };
        let fluid = Fluid {
            gravity: env.gravity,
            density: env.density(),
            in_water,
        };
        (state, fluid)
    }

    fn quaternion(&self, y: &[f64]) -> Result<Quaternion<f64>, RhsError> {
        let q = Quaternion::new(y[QUAT], y[QUAT + 1], y[QUAT + 2], y[QUAT + 3]);
        if quaternion_norm_ok(&q) {
            Ok(q)
        } else {
            Err(RhsError {
                message: format!(
                    "body `{}`: orientation quaternion is zero or not finite",
                    self.built.name
                ),
            })
        }
    }

    fn wave_offset(&self, t: f64, y: &[f64], r_wb: &Matrix3<f64>) -> Option<WaveOffset> {
        let wm = self.built.waves.as_ref()?;
        let p_w = Vector3::new(y[0], y[1], y[2]);
        let v_w = r_wb * Vector3::new(y[NU], y[NU + 1], y[NU + 2]);
        let yaw = euler_zyx(r_wb)[2];
        Some(WaveOffset::new(&wm.evaluate(t, &p_w, &v_w, yaw), yaw))
    }
}

impl Component for Body {
    fn name(&self) -> &str {
        &self.built.name
    }

    fn ports(&self) -> Vec<PortId> {
        self.built.ports.iter().map(|p| p.id).collect()
    }

    fn inputs(&self) -> Vec<String> {
        self.built
            .model
            .thrusters()
            .iter()
            .map(|t| format!("{}.command", t.name))
            .collect()
    }

    fn input_specs(&self) -> Vec<InputSpec> {
        let n = self.built.model.thrusters().len();
        if n == 0 {
            return Vec::new();
        }
        vec![
            InputSpec {
                name: "thrusters".into(),
                size: n,
                units: "thruster command (each thruster's unit)".into(),
                frame: String::new(),
            },
            InputSpec {
                name: "force".into(),
                size: 6,
                units: "N, N m".into(),
                frame: "body FLU, about the body origin".into(),
            },
        ]
    }

    fn set_input(&mut self, index: usize, values: &[f64]) -> Result<(), InputError> {
        match index {
            0 => self.set_inputs(values),
            1 => {
                if values.len() != 6 || values.iter().any(|v| !v.is_finite()) {
                    return Err(InputError::Values {
                        kind: "body",
                        component: self.built.name.clone(),
                        input: "force input".into(),
                        values: values.to_vec(),
                        at: None,
                        expected: "6 finite numbers (X, Y, Z [N], K, M, N [N m], body FLU)",
                    });
                }
                let thrusters = self.built.model.thrusters();
                let Some(alloc) = self.allocator.as_mut() else {
                    return Err(InputError::Missing {
                        kind: "body",
                        component: self.built.name.clone(),
                        missing: "thrusters",
                    });
                };
                let tau = Vector6::from_column_slice(values);
                let mut thrust = std::mem::take(&mut self.thrust_buf);
                thrust.resize(thrusters.len(), 0.0);
                self.last_allocation = Some(alloc.allocate(&flu6_to_frd(&tau), &mut thrust));
                let mut commands = std::mem::take(&mut self.command_buf);
                commands.clear();
                commands.extend(
                    thrusters
                        .iter()
                        .zip(&thrust)
                        .map(|(th, &f)| th.command_for_thrust(f)),
                );
                let r = self.set_inputs(&commands);
                self.thrust_buf = thrust;
                self.command_buf = commands;
                r
            }
            _ => Err(InputError::NoSuchInput {
                kind: "body",
                component: self.built.name.clone(),
                index,
            }),
        }
    }

    fn clear_input(&mut self, _index: usize) {
        // both inputs write the held thruster commands
        self.live = None;
        self.last_allocation = None;
    }

    fn sensor_specs(&self) -> Vec<SensorSpec> {
        let group =
            |name: &str, columns: std::ops::Range<usize>, units: &str, frame: &str| SensorSpec {
                name: name.into(),
                columns: columns.collect(),
                units: units.into(),
                frame: frame.into(),
            };
        let mut s = vec![
            group(
                "pose",
                0..6,
                "m, rad",
                "position world (z up); roll, pitch, yaw of body FLU in world (Euler ZYX)",
            ),
            group("position", 0..3, "m", "world (z up)"),
            group("velocity", 6..12, "m/s, rad/s", "body FLU"),
            group("heading", 5..6, "rad", "yaw of body FLU in world"),
        ];
        s.extend(
            self.columns()
                .iter()
                .enumerate()
                .map(|(i, c)| SensorSpec::from_column(i, c)),
        );
        s
    }

    fn set_inputs(&mut self, values: &[f64]) -> Result<(), InputError> {
        let thrusters = self.built.model.thrusters();
        if values.len() != thrusters.len() {
            return Err(InputError::Count {
                kind: "body",
                component: self.built.name.clone(),
                given: values.len(),
                expected: thrusters.len(),
                per: "one command per thruster",
            });
        }
        // commands beyond [command_min, command_max] saturate in the thruster model
        for (t, &u) in thrusters.iter().zip(values) {
            if !u.is_finite() {
                return Err(InputError::Values {
                    kind: "body",
                    component: self.built.name.clone(),
                    input: format!("thruster `{}` command", t.name),
                    values: vec![u],
                    at: None,
                    expected: "a finite number",
                });
            }
        }
        match &mut self.live {
            Some(u) => u.copy_from_slice(values),
            None => self.live = Some(values.to_vec()),
        }
        Ok(())
    }

    fn cross_inverse_mass(
        &self,
        env: &Env,
        y: &[f64],
        p: PortId,
        q: PortId,
    ) -> Option<Matrix3<f64>> {
        let find = |id: PortId| self.built.ports.iter().find(|b| b.id == id);
        let (bp, bq) = (find(p)?, find(q)?);
        // the rotation as publish computes it (a broken quaternion: NaN, as publish does)
        let r_wb = self
            .quaternion(y)
            .map_or(Matrix3::repeat(f64::NAN), |q| rotation_matrix(&q));
        let k = self.point_inverse_mass(env.water.is_some(), &bp.offset_b, &bq.offset_b);
        Some(r_wb * k * r_wb.transpose())
    }

    fn port_load_response(&self, env: &Env, y: &[f64], port: PortId, out: &mut [f64]) -> bool {
        // ν̇ = T6 M⁻¹ T6 (τ_b + ...) in body FLU (`nu_dot_b`), τ_b the port loads' generalized
        // force (`wrench_b`): linear in each load; nothing else in the derivative sees them
        let Some(bp) = self.built.ports.iter().find(|b| b.id == port) else {
            return false;
        };
        let Some(m_inv) = self.built.model.inverse_mass_matrix(env.water.is_some()) else {
            return false;
        };
        let Ok(q) = self.quaternion(y) else {
            return false;
        };
        let (r_wb, m, n) = (rotation_matrix(&q), matrix6_swap(m_inv), self.state_len());
        out[..3 * n].fill(0.0);
        for c in 0..3 {
            let mut f_w = Vector3::zeros();
            f_w[c] = 1.0;
            let nu_dot = m * wrench_b(&bp.offset_b, &f_w, &r_wb);
            out[c * n + NU..c * n + NU + 6].copy_from_slice(nu_dot.as_slice());
        }
        true
    }

    fn boxed_clone(&self) -> Box<dyn Component> {
        Box::new(self.clone())
    }

    fn role(&self) -> Role {
        Role::Node
    }

    fn state_len(&self) -> usize {
        THRUSTERS + self.built.model.thrusters().len()
    }

    fn initial_state(&self, y: &mut [f64]) {
        let s = &self.built.initial;
        let q = s.orientation.normalize();
        y[0..3].copy_from_slice(s.position_w.as_slice());
        y[QUAT..QUAT + 4].copy_from_slice(&[q.w, q.i, q.j, q.k]);
        y[NU..NU + 6].copy_from_slice(s.nu_b.as_slice());
        let nt = self.built.model.thrusters().len();
        match &s.thruster_states {
            Some(n) => y[THRUSTERS..THRUSTERS + nt].copy_from_slice(n),
            None => y[THRUSTERS..THRUSTERS + nt].fill(0.0),
        }
    }

    fn kinematic_mask(&self, mask: &mut [bool]) {
        mask.fill(false);
        mask[..NU].fill(true);
    }

    fn describe(&self, index: usize) -> String {
        const NAMES: [&str; 13] = [
            "x", "y", "z", "qw", "qx", "qy", "qz", "u", "v", "w", "p", "q", "r",
        ];
        match NAMES.get(index) {
            Some(n) => format!("body {}, {n}", self.built.name),
            None => match self.built.model.thrusters().get(index - THRUSTERS) {
                Some(t) => format!("body {}, thruster {} state", self.built.name, t.name),
                None => format!("body {}, entry {index}", self.built.name),
            },
        }
    }

    fn breakpoints(&self) -> Vec<f64> {
        if self.live.is_some() {
            // a controller's commands replace the schedule: its switches no longer happen
            return Vec::new();
        }
        match &self.built.command {
            Command::None => Vec::new(),
            Command::Thrusters(s) => s.iter().map(|s| s.t).filter(|t| t.is_finite()).collect(),
            Command::Force(s) => s.iter().map(|s| s.t).filter(|t| t.is_finite()).collect(),
        }
    }

    fn publish(&self, t: f64, env: &Env, y: &[f64], ports: &mut Ports) {
        if self.built.ports.is_empty() {
            return;
        }
        let Ok(q) = self.quaternion(y) else {
            // A broken state: publish NaN so that the failure shows where it started.
            for port in &self.built.ports {
                ports.kinematics[port.id.0 as usize] = PortKinematics {
                    p_w: Vector3::repeat(f64::NAN),
                    v_w: Vector3::repeat(f64::NAN),
                    a_w: Vector3::repeat(f64::NAN),
                    inv_mass_w: Matrix3::repeat(f64::NAN),
                };
            }
            return;
        };
        let r_wb = rotation_matrix(&q);
        let p_w = Vector3::new(y[0], y[1], y[2]);
        let v_b = Vector3::new(y[NU], y[NU + 1], y[NU + 2]);
        let w_b = Vector3::new(y[NU + 3], y[NU + 4], y[NU + 5]);
        let nu_dot = self.nu_dot_b(env, y, &r_wb, None).ok();
        let in_water = env.water.is_some();
        let wave = self.wave_offset(t, y, &r_wb);
        for port in &self.built.ports {
            let r = port.offset_b;
            let r_w = r_wb * r;
            let mut p = p_w + r_w;
            let mut v = r_wb * (v_b + w_b.cross(&r));
            let mut a = match &nu_dot {
                Some(nd) => {
                    let vd = Vector3::new(nd[0], nd[1], nd[2]);
                    let wd = Vector3::new(nd[3], nd[4], nd[5]);
                    r_wb * (vd + w_b.cross(&v_b) + wd.cross(&r) + w_b.cross(&w_b.cross(&r)))
                }
                None => Vector3::zeros(),
            };
            if let Some(wo) = &wave {
                p += wo.dp + wo.dth.cross(&r_w);
                v += wo.dp_dot + wo.dth_dot.cross(&r_w);
                a += wo.dp_ddot + wo.dth_ddot.cross(&r_w);
            }
            let k = if in_water {
                &port.k_water
            } else {
                &port.k_vacuum
            };
            ports.kinematics[port.id.0 as usize] = PortKinematics {
                p_w: p,
                v_w: v,
                a_w: a,
                inv_mass_w: r_wb * k * r_wb.transpose(),
            };
        }
    }

    fn derivative(
        &mut self,
        t: f64,
        env: &Env,
        y: &[f64],
        ports: &mut Ports,
        dydt: &mut [f64],
    ) -> Result<(), RhsError> {
        let q = self.quaternion(y)?;
        let r_wb = rotation_matrix(&q);
        let with_ports = (!self.built.ports.is_empty()).then_some(&*ports);
        let nu_dot = self.nu_dot_b(env, y, &r_wb, with_ports)?;
        let v_b = Vector3::new(y[NU], y[NU + 1], y[NU + 2]);
        let w_b = Vector3::new(y[NU + 3], y[NU + 4], y[NU + 5]);
        let p_dot = r_wb * v_b;
        let q_dot = quaternion_rate(&q, &w_b, QUATERNION_NORM_GAIN);
        dydt[0..3].copy_from_slice(p_dot.as_slice());
        dydt[QUAT..QUAT + 4].copy_from_slice(&[q_dot.w, q_dot.i, q_dot.j, q_dot.k]);
        dydt[NU..NU + 6].copy_from_slice(nu_dot.as_slice());
        let commands = self.commands_at(t);
        for (i, th) in self.built.model.thrusters().iter().enumerate() {
            let u = commands.map_or(0.0, |u| u[i]);
            dydt[THRUSTERS + i] = th.rate(y[THRUSTERS + i], u);
        }
        Ok(())
    }

    fn columns(&self) -> Vec<String> {
        let mut c: Vec<String> = POSE_COLUMNS.iter().map(|s| s.to_string()).collect();
        c.extend(
            self.built
                .model
                .thrusters()
                .iter()
                .map(|t| format!("{}.thrust", t.name)),
        );
        if matches!(self.built.command, Command::Force(_)) {
            c.extend(
                ["alloc_unmet_force", "alloc_unmet_moment", "alloc_saturated"].map(String::from),
            );
        }
        if self.contact.is_some() {
            c.extend(crate::contact::COLUMNS.map(String::from));
        }
        c
    }

    fn outputs(&self, t: f64, y: &[f64], out: &mut [f64]) {
        let q = Quaternion::new(y[QUAT], y[QUAT + 1], y[QUAT + 2], y[QUAT + 3]);
        let r_wb = if quaternion_norm_ok(&q) {
            rotation_matrix(&q)
        } else {
            Matrix3::repeat(f64::NAN)
        };
        let mut e = euler_zyx(&r_wb);
        e[2] = unwrap_near(e[2], self.yaw_ref);
        let mut p = Vector3::new(y[0], y[1], y[2]);
        if let Some(wo) = self.wave_offset(t, y, &r_wb) {
            p += wo.dp;
            for (ek, d) in e.iter_mut().zip(wo.d_euler) {
                *ek += d;
            }
        }
        out[0..3].copy_from_slice(p.as_slice());
        out[3..6].copy_from_slice(&e);
        out[6..12].copy_from_slice(&y[NU..NU + 6]);
        let nt = self.built.model.thrusters().len();
        for (i, th) in self.built.model.thrusters().iter().enumerate() {
            out[12 + i] = th.thrust(y[THRUSTERS + i]);
        }
        if matches!(self.built.command, Command::Force(_)) {
            let (f, m, s) = match self.active_plan(t) {
                Some(p) => {
                    let u = &p.allocation.unmet;
                    (
                        Vector3::new(u[0], u[1], u[2]).norm(),
                        Vector3::new(u[3], u[4], u[5]).norm(),
                        if p.allocation.saturated { 1.0 } else { 0.0 },
                    )
                }
                None => (0.0, 0.0, 0.0),
            };
            out[12 + nt..15 + nt].copy_from_slice(&[f, m, s]);
        }
        if let Some(c) = &self.contact {
            let v_b = Vector3::new(y[NU], y[NU + 1], y[NU + 2]);
            let w_b = Vector3::new(y[NU + 3], y[NU + 4], y[NU + 5]);
            let p_w = Vector3::new(y[0], y[1], y[2]);
            let k = out.len() - crate::contact::COLUMNS.len();
            out[k..].copy_from_slice(&c.outputs(&p_w, &r_wb, &v_b, &w_b));
        }
    }

    fn force_columns(&self, attached: &dyn Fn(PortId) -> String) -> Vec<String> {
        let mut sources: Vec<String> = FORCE_SOURCES.iter().map(|s| s.to_string()).collect();
        if self.contact.is_some() {
            sources.push("contact".into());
        }
        sources.extend(
            self.built
                .ports
                .iter()
                .map(|p| format!("pull_{}", attached(p.id))),
        );
        sources
            .iter()
            .flat_map(|s| WRENCH_AXES.map(|a| format!("{s}_{a}")))
            .collect()
    }

    fn force_outputs(&self, _t: f64, env: &Env, y: &[f64], ports: &Ports, out: &mut [f64]) {
        let Ok(q) = self.quaternion(y) else {
            out.fill(f64::NAN);
            return;
        };
        let r_wb = rotation_matrix(&q);
        let (state, fluid) = self.motion_state(env, y, &r_wb);
        let passive = self.built.model.passive_by_source(&state, &fluid);
        let mut chunks = out.chunks_exact_mut(6);
        let mut put = |w_b: Vector6| {
            if let Some(c) = chunks.next() {
                let f = r_wb * Vector3::new(w_b[0], w_b[1], w_b[2]);
                let m = r_wb * Vector3::new(w_b[3], w_b[4], w_b[5]);
                c.copy_from_slice(&[f.x, f.y, f.z, m.x, m.y, m.z]);
            }
        };
        put(frd6_to_flu(&self.thrust_frd(y)));
        put(frd6_to_flu(&passive.damping));
        put(frd6_to_flu(&passive.restoring));
        put(frd6_to_flu(&passive.coriolis));
        put(frd6_to_flu(&passive.current_inertia));
        if let Some(c) = &self.contact {
            put(self.contact_wrench_b(c, y, &r_wb));
        }
        for port in &self.built.ports {
            put(port_wrench_b(port, ports, &r_wb));
        }
    }

    fn accepted_step(&mut self, _t: f64, y: &[f64], _ports: &Ports) {
        let q = Quaternion::new(y[QUAT], y[QUAT + 1], y[QUAT + 2], y[QUAT + 3]);
        if quaternion_norm_ok(&q) {
            let yaw = euler_zyx(&rotation_matrix(&q))[2];
            self.yaw_ref = unwrap_near(yaw, self.yaw_ref);
        }
    }

    fn summary(&self) -> Vec<(String, f64)> {
        let mut out = self.allocation_summary();
        if let Some([l, w, h]) = self.built.dimensions {
            out.extend([
                ("length".to_string(), l),
                ("width".to_string(), w),
                ("height".to_string(), h),
            ]);
        }
        for th in self.built.model.thrusters() {
            out.push((format!("{}.max_thrust", th.name), th.max_thrust()));
            out.push((format!("{}.min_thrust", th.name), th.min_thrust()));
        }
        out
    }
}

impl Body {
    /// The allocation counters of a `Force` command's plan (empty without one).
    fn allocation_summary(&self) -> Vec<(String, f64)> {
        if self.built.plan.is_empty() {
            return Vec::new();
        }
        let infeasible = self
            .built
            .plan
            .iter()
            .filter(|p| !p.allocation.feasible)
            .count();
        let worst = self
            .built
            .plan
            .iter()
            .map(|p| p.allocation.unmet.amax())
            .fold(0.0, f64::max);
        vec![
            ("allocation_infeasible_steps".to_string(), infeasible as f64),
            ("allocation_max_unmet".to_string(), worst),
        ]
    }

    /// Sets the drawing box (length, width, height) \[m\], body axes, centred on the body
    /// origin, that the summary reports for figures and the replay (no physics).
    pub fn set_dimensions(&mut self, dimensions: [f64; 3]) {
        Arc::make_mut(&mut self.built).dimensions = Some(dimensions);
    }

    /// The drawing box set by [`Body::set_dimensions`], if any.
    pub fn dimensions(&self) -> Option<[f64; 3]> {
        self.built.dimensions
    }
}

/// The load gathered at `port` (a world force at a body point) as a generalized force about
/// the body origin [N, N m], body FLU.
#[inline(always)]
fn port_wrench_b(port: &BodyPort, ports: &Ports, r_wb: &Matrix3<f64>) -> Vector6 {
    wrench_b(&port.offset_b, &ports.force_w[port.id.0 as usize], r_wb)
}

/// A world force `f_w` \[N\] at the body point `offset_b` \[m\] as a generalized force about the
/// body origin [N, N m], body FLU.
#[inline(always)]
fn wrench_b(offset_b: &Vector3<f64>, f_w: &Vector3<f64>, r_wb: &Matrix3<f64>) -> Vector6 {
    let f_b = r_wb.transpose() * f_w;
    let m_b = offset_b.cross(&f_b);
    Vector6::new(f_b.x, f_b.y, f_b.z, m_b.x, m_b.y, m_b.z)
}

/// World-frame position of a body point: helper for tests and examples.
pub fn point_w(y: &[f64], offset_b: &Vector3<f64>) -> Vector3<f64> {
    let q = Quaternion::new(y[QUAT], y[QUAT + 1], y[QUAT + 2], y[QUAT + 3]);
    Vector3::new(y[0], y[1], y[2]) + rotation_matrix(&q) * offset_b
}

/// The pose of a state block as Fossen's η = (x, y, z, φ, θ, ψ) in NED (for comparisons with
/// NED reference data), without wave motion and with ψ in (−π, π].
pub fn eta_ned(y: &[f64]) -> Vector6 {
    let q = Quaternion::new(y[QUAT], y[QUAT + 1], y[QUAT + 2], y[QUAT + 3]);
    let r_nb = rotation_swap(&rotation_matrix(&q));
    let p = world_to_ned(&Vector3::new(y[0], y[1], y[2]));
    let e = euler_zyx(&r_nb);
    Vector6::new(p.x, p.y, p.z, e[0], e[1], e[2])
}

/// The velocity of a state block as Fossen's ν in body FRD.
pub fn nu_frd(y: &[f64]) -> Vector6 {
    flu6_to_frd(&Vector6::from_column_slice(&y[NU..NU + 6]))
}

/// A state block's pose and velocity from Fossen's η (NED) and ν (FRD): the inverse of
/// [`eta_ned`] / [`nu_frd`] (thruster states untouched).
pub fn set_from_ned(y: &mut [f64], eta: &Vector6, nu: &Vector6) {
    let p = ned_to_world(&Vector3::new(eta[0], eta[1], eta[2]));
    let e = crate::frames::euler_swap([eta[3], eta[4], eta[5]]);
    let q = crate::kinematics::quaternion_from_euler_zyx(e[0], e[1], e[2]);
    y[0..3].copy_from_slice(p.as_slice());
    y[QUAT..QUAT + 4].copy_from_slice(&[q.w, q.i, q.j, q.k]);
    y[NU..NU + 6].copy_from_slice(frd6_to_flu(nu).as_slice());
}
