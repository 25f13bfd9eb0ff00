//! Body presets: `supply` and `otter` exactly as the Python Vehicle Simulator (PVS, T. I. Fossen,
//! MIT licence) builds them, read from `assets/data/pvs/model_params.json`; `bluerov2_heavy`
//! from the published identification of von Benzon et al. (2022). Every number's origin is
//! given next to it and in `docs/bodies.md`. All geometry in body FRD (see [`crate::frames`]).

use crate::fossen::{
    hoerner_cd, rigid_body_mass_matrix, BodyParams, Coriolis, CrossFlow, PointWeight, Restoring,
};
use crate::frames::{Matrix6, Vector6};
use crate::thruster::Thruster;
use crate::waves::RaoTable;
use crate::BodyError;
use nalgebra::{Matrix3, Vector3};
use serde_json::Value;

/// The PVS model parameters, as exported from PVS (see `assets/data/README.md`).
const PVS_PARAMS: &str = include_str!("../../../assets/data/pvs/model_params.json");
/// MSS supply vessel motion RAOs at U = 0 (see `assets/data/README.md`).
const SUPPLY_RAO: &str = include_str!("../../../assets/data/supply_shipx_motionRAO_U0.csv");

/// Names accepted by [`preset`].
pub const PRESET_NAMES: [&str; 3] = ["supply", "otter", "bluerov2_heavy"];

/// The preset called `name` (one of [`PRESET_NAMES`]).
pub fn preset(name: &str) -> Result<BodyParams, BodyError> {
    match name {
        "supply" => supply(),
        "otter" => otter(),
        "bluerov2_heavy" => Ok(bluerov2_heavy()),
        _ => Err(BodyError::UnknownPreset(name.to_string())),
    }
}

/// Outer dimensions (length, width, height) \[m\] of a preset's drawing box, body axes.
///
/// * `supply`: length 76.2 m (PVS `supply`, `L`); the beam 18.8 m and height 8 m are not in the
///   data set and only set the drawing's proportions.
/// * `otter`: length 2.0 m and beam 1.08 m (PVS `otter`, `L`, `B`); height 0.8 m for drawing.
/// * `bluerov2_heavy`: 0.457 × 0.575 × 0.254 m, Blue Robotics' published frame size of the Heavy
///   configuration.
pub fn preset_dimensions(name: &str) -> Option<[f64; 3]> {
    match name {
        "supply" => Some([76.2, 18.8, 8.0]),
        "otter" => Some([2.0, 1.08, 0.8]),
        "bluerov2_heavy" => Some([0.457, 0.575, 0.254]),
        _ => None,
    }
}

/// The RAO table that goes with a preset, if it has one (`supply`).
pub fn preset_rao(name: &str) -> Result<Option<RaoTable>, BodyError> {
    match name {
        "supply" => supply_motion_rao().map(Some),
        _ => Ok(None),
    }
}

/// The MSS supply vessel motion RAO table (U = 0), parsed on each call.
pub fn supply_motion_rao() -> Result<RaoTable, BodyError> {
    RaoTable::from_csv(SUPPLY_RAO)
}

fn pvs(vessel: &str) -> Result<Value, BodyError> {
    let all: Value = serde_json::from_str(PVS_PARAMS)
        .map_err(|e| BodyError::invalid(format!("model_params.json: {e}")))?;
    all.get(vessel)
        .cloned()
        .ok_or_else(|| BodyError::invalid(format!("model_params.json has no `{vessel}`")))
}

fn num(v: &Value, key: &str) -> Result<f64, BodyError> {
    v.get(key)
        .and_then(Value::as_f64)
        .ok_or_else(|| BodyError::invalid(format!("model_params.json: `{key}` is not a number")))
}

fn vec_of(v: &Value, key: &str) -> Result<Vec<f64>, BodyError> {
    let bad = || BodyError::invalid(format!("model_params.json: `{key}` is not a number list"));
    v.get(key)
        .and_then(Value::as_array)
        .ok_or_else(bad)?
        .iter()
        .map(|x| x.as_f64().ok_or_else(bad))
        .collect()
}

fn mat_of(v: &Value, key: &str, rows: usize, cols: usize) -> Result<Vec<Vec<f64>>, BodyError> {
    let bad = || {
        BodyError::invalid(format!(
            "model_params.json: `{key}` is not a {rows}x{cols} matrix"
        ))
    };
    let arr = v.get(key).and_then(Value::as_array).ok_or_else(bad)?;
    if arr.len() != rows {
        return Err(bad());
    }
    arr.iter()
        .map(|row| {
            let r = row.as_array().ok_or_else(bad)?;
            if r.len() != cols {
                return Err(bad());
            }
            r.iter().map(|x| x.as_f64().ok_or_else(bad)).collect()
        })
        .collect()
}

fn mat6(v: &Value, key: &str) -> Result<Matrix6, BodyError> {
    let m = mat_of(v, key, 6, 6)?;
    Ok(Matrix6::from_fn(|i, j| m[i][j]))
}

/// Indices of surge, sway and yaw in the 6-DOF vector (PVS's 3-DOF models).
const DOF3: [usize; 3] = [0, 1, 5];

/// PVS `supply`: the 76.2 m offshore supply vessel (Fossen, Sagatun & Sørensen 1996), a planar
/// 3-DOF model (surge, sway, yaw; heave, roll and pitch locked) exactly as PVS integrates it:
///
/// `M3 ν̇3 = B (n|n|) − D3 ν_r3`, no Coriolis, no restoring, six thrusters with a first-order
/// lag `T_n` on the propeller speed (RPM).
///
/// From `model_params.json` (`supply`): `m`, `M3`, `D3` (PVS's bis-scaled matrices times m and
/// √(g/L)), `B` (3×6, thrust coefficient times configuration), `n_max`, `T_n`.
/// `M3` lumps rigid-body and added mass (PVS does not split them): it is stored as `m_rb` with
/// `m_a = 0`; heave carries the mass `m` for completeness (locked). The thrusters' points are
/// the feet of the perpendiculars from the origin to their lines of action (the table gives
/// only the moment arm, which is all the 3-DOF model uses), at z = 0.
pub fn supply() -> Result<BodyParams, BodyError> {
    let v = pvs("supply")?;
    let m = num(&v, "m")?;
    let t_n = num(&v, "T_n")?;
    let n_max = vec_of(&v, "n_max")?;
    let b = mat_of(&v, "B", 3, 6)?;
    let m3 = mat_of(&v, "M3", 3, 3)?;
    let d3 = mat_of(&v, "D3", 3, 3)?;
    let mut m_rb = Matrix6::zeros();
    let mut d_linear = Matrix6::zeros();
    for (a, &i) in DOF3.iter().enumerate() {
        for (c, &j) in DOF3.iter().enumerate() {
            m_rb[(i, j)] = m3[a][c];
            d_linear[(i, j)] = d3[a][c];
        }
    }
    m_rb[(2, 2)] = m;
    // PVS's control names (supply.py `controls`).
    const NAMES: [&str; 6] = [
        "bow_tunnel_1",
        "bow_tunnel_2",
        "stern_tunnel_1",
        "stern_tunnel_2",
        "main_right",
        "main_left",
    ];
    if n_max.len() != 6 {
        return Err(BodyError::invalid(
            "model_params.json: supply n_max needs 6 entries",
        ));
    }
    let mut thrusters = Vec::with_capacity(6);
    for j in 0..6 {
        let (bx, by, bn) = (b[0][j], b[1][j], b[2][j]);
        let k = bx.hypot(by);
        if k <= 0.0 {
            return Err(BodyError::invalid(
                "model_params.json: supply B has a zero column",
            ));
        }
        let d = Vector3::new(bx / k, by / k, 0.0);
        // Foot of the perpendicular: p = (N/K) (d_y, −d_x, 0) gives (p × d)_z = N/K.
        let arm = bn / k;
        thrusters.push(Thruster {
            name: NAMES[j].to_string(),
            position_frd: Vector3::new(arm * d.y, -arm * d.x, 0.0),
            direction_frd: d,
            k_forward: k,
            k_reverse: k,
            command_min: -n_max[j],
            command_max: n_max[j],
            time_constant: t_n,
        });
    }
    Ok(BodyParams {
        mass: m,
        r_g_frd: Vector3::zeros(),
        m_rb,
        m_a: Matrix6::zeros(),
        d_linear,
        d_quadratic: Matrix6::zeros(),
        cross_flow: None,
        restoring: Restoring::None,
        coriolis: Coriolis {
            rigid: false,
            added: false,
        },
        dofs: [true, true, false, false, false, true],
        thrusters,
    })
}

/// Beam of one Otter pontoon \[m\]: PVS `otter.py` (`B_pont = 0.25`), not in the JSON.
pub const OTTER_PONTOON_BEAM: f64 = 0.25;
/// Water density of PVS's cross-flow strip integral [kg/m³] (`gnc.py` `crossFlowDrag`).
pub const PVS_CROSSFLOW_DENSITY: f64 = 1026.0;
/// Strips of PVS's cross-flow integral (`gnc.py` `crossFlowDrag`, `n = 20`).
pub const PVS_CROSSFLOW_STRIPS: usize = 20;
/// Gain of the Otter's quadratic yaw damping relative to `D[5][5]` [s/rad] (PVS `otter.py`:
/// `tau_damp[5] -= 10 * D[5,5] * |r| r`), not in the JSON.
pub const OTTER_YAW_QUADRATIC_GAIN: f64 = 10.0;

/// PVS `otter`: the Maritime Robotics Otter USV (L = 2 m) with its 25 kg payload, 6-DOF:
///
/// `M ν̇_r + C_RB ν_r + C_A(ν_r) ν_r + D ν_r + G η = τ + τ_cf + g_0`, `ν̇ = ν̇_r + ν̇_c`.
///
/// From `model_params.json` (`otter`): `M` and `MA` (so `M_RB = M − MA`, mass `m + mp`, CG
/// from `M_RB`), `D` (linear), `G` (restoring about the waterline), `mp`, `rp` (payload weight
/// as a point weight), `T_draft`, `L`, `k_pos`, `k_neg`, `n_max`, `n_min`, `l1`, `l2`, `T_n`
/// (propellers at (0, l_i, 0) thrusting along x, as PVS applies them: X and N only).
/// From `otter.py`: pontoon beam 0.25 m and the cross-flow drag of `gnc.py`
/// (ρ = 1026 kg/m³, 20 strips, Hoerner C_d), quadratic yaw damping `10 D[5][5] |r| r`.
pub fn otter() -> Result<BodyParams, BodyError> {
    let v = pvs("otter")?;
    let m_total = mat6(&v, "M")?;
    let m_a = mat6(&v, "MA")?;
    let d = mat6(&v, "D")?;
    let g = mat6(&v, "G")?;
    let mass = num(&v, "m")? + num(&v, "mp")?;
    let rp = vec_of(&v, "rp")?;
    if rp.len() != 3 {
        return Err(BodyError::invalid(
            "model_params.json: otter rp needs 3 entries",
        ));
    }
    let m_rb = m_total - m_a;
    // M_RB lower-left block is m S(r_g): S[2][1] = x_g, S[0][2] = y_g, S[1][0] = z_g.
    let r_g = Vector3::new(
        m_rb[(5, 1)] / mass,
        m_rb[(3, 2)] / mass,
        m_rb[(4, 0)] / mass,
    );
    let mut d_quadratic = Matrix6::zeros();
    d_quadratic[(5, 5)] = OTTER_YAW_QUADRATIC_GAIN * d[(5, 5)];
    let draft = num(&v, "T_draft")?;
    let prop = |name: &str, y: f64| -> Result<Thruster, BodyError> {
        Ok(Thruster {
            name: name.to_string(),
            position_frd: Vector3::new(0.0, y, 0.0),
            direction_frd: Vector3::x(),
            k_forward: num(&v, "k_pos")?,
            k_reverse: num(&v, "k_neg")?,
            command_min: num(&v, "n_min")?,
            command_max: num(&v, "n_max")?,
            time_constant: num(&v, "T_n")?,
        })
    };
    Ok(BodyParams {
        mass,
        r_g_frd: r_g,
        m_rb,
        m_a,
        d_linear: d,
        d_quadratic,
        cross_flow: Some(CrossFlow {
            length: num(&v, "L")?,
            draft,
            cd_2d: hoerner_cd(OTTER_PONTOON_BEAM, draft),
            density: PVS_CROSSFLOW_DENSITY,
            strips: PVS_CROSSFLOW_STRIPS,
        }),
        restoring: Restoring::Surface {
            g_matrix: g,
            point_weights: vec![PointWeight {
                mass: num(&v, "mp")?,
                r_frd: Vector3::new(rp[0], rp[1], rp[2]),
            }],
        },
        coriolis: Coriolis {
            rigid: true,
            added: true,
        },
        dofs: [true; 6],
        thrusters: vec![
            prop("left", num(&v, "l1")?)?,
            prop("right", num(&v, "l2")?)?,
        ],
    })
}

/// BlueROV2 Heavy: mass \[kg\] (von Benzon et al. 2022, Table of model parameters).
pub const BLUEROV2_MASS: f64 = 13.5;
/// BlueROV2 Heavy: displaced volume ∇ \[m³\] (von Benzon et al. 2022).
pub const BLUEROV2_VOLUME: f64 = 0.0134;
/// BlueROV2 Heavy: principal inertia about the CG, (I_x, I_y, I_z) [kg m²] (von Benzon 2022).
pub const BLUEROV2_INERTIA: [f64; 3] = [0.26, 0.23, 0.37];
/// BlueROV2 Heavy: centre of buoyancy relative to the CG (= CO) \[m\], FRD: 1 cm above
/// (von Benzon 2022).
pub const BLUEROV2_CB: [f64; 3] = [0.0, 0.0, -0.01];
/// BlueROV2 Heavy: added mass −(X_u̇, Y_v̇, Z_ẇ, K_ṗ, M_q̇, N_ṙ) [kg, kg m²] (von Benzon 2022).
pub const BLUEROV2_ADDED_MASS: [f64; 6] = [6.36, 7.12, 18.68, 0.189, 0.135, 0.222];
/// BlueROV2 Heavy: linear damping −(X_u, Y_v, Z_w, K_p, M_q, N_r) [N s/m, N m s]
/// (von Benzon 2022).
pub const BLUEROV2_LINEAR_DAMPING: [f64; 6] = [13.7, 0.0, 33.0, 0.0, 0.8, 0.0];
/// BlueROV2 Heavy: quadratic damping −(X_u|u|, Y_v|v|, Z_w|w|, K_p|p|, M_q|q|, N_r|r|)
/// [N s²/m², N m s²] (von Benzon 2022).
pub const BLUEROV2_QUADRATIC_DAMPING: [f64; 6] = [141.0, 217.0, 190.0, 1.19, 0.47, 1.5];
/// T200 thruster, largest forward thrust \[N\] at full normalized command +1: 3.71 kgf, the Blue
/// Robotics T200 datasheet value at 12 V.
pub const T200_MAX_FORWARD: f64 = 3.71 * 9.806_65;
/// T200 thruster, largest reverse thrust \[N\] at command −1: 2.92 kgf (T200 datasheet, 12 V).
pub const T200_MAX_REVERSE: f64 = 2.92 * 9.806_65;
/// T200 command lag \[s\]: an assumption (not from the identification), short against the
/// vehicle's time constants (m'/X_u ≈ 1.5 s).
pub const T200_TIME_CONSTANT: f64 = 0.1;
/// Yaw arm of the horizontal thrusters \[m\]: the configuration matrix of von Benzon et al. (2022)
/// (|N| = 0.1888 per newton).
pub const BLUEROV2_HORIZONTAL_ARM: f64 = 0.1888;
/// Positions (x, y) \[m\], FRD, of the vertical thrusters 5–8: von Benzon et al. (2022)
/// configuration matrix (roll arm 0.218 m, pitch arm 0.12 m).
pub const BLUEROV2_VERTICAL_XY: [[f64; 2]; 4] = [
    [0.12, -0.218],
    [-0.12, -0.218],
    [0.12, 0.218],
    [-0.12, 0.218],
];

/// BlueROV2 Heavy (8 thrusters, 6-DOF), from von Benzon, Sørensen, Uth, Jouffroy, Liniger &
/// Pedersen (2022), "An Open-Source Benchmark Simulator: Control of a BlueROV2 Underwater
/// Robot", J. Mar. Sci. Eng. 10(12):1898 (see the constants above for each number):
///
/// * rigid body: m = 13.5 kg, CG at the origin, diagonal inertia; submerged restoring with
///   ∇ = 0.0134 m³ and the CB 1 cm above the CG (buoyancy uses the scene's water density: with
///   ρ = 1000 kg/m³ as in the paper, B = 131.5 N < W = 132.4 N, slightly heavy);
/// * diagonal added mass, linear and quadratic damping; both Coriolis terms on;
/// * thrusters: four horizontal at ±45° (yaw arm 0.1888 m) and four vertical, directions and
///   arms from the paper's thruster configuration matrix; each horizontal thruster is placed at
///   the point of its line of action nearest the origin, z = 0 (the matrix has no roll/pitch
///   moment from them); T200 curve `F = F_max,fwd u|u|` (u ≥ 0), `F_max,rev u|u|` (u < 0), on a
///   normalized command u ∈ [−1, 1], about +36 N / −29 N, with an assumed 0.1 s lag.
pub fn bluerov2_heavy() -> BodyParams {
    let i_g = Matrix3::from_diagonal(&Vector3::from(BLUEROV2_INERTIA));
    let m_rb = rigid_body_mass_matrix(BLUEROV2_MASS, &Vector3::zeros(), &i_g);
    let c = std::f64::consts::FRAC_1_SQRT_2;
    // Horizontal directions (FRD) of thrusters 1–4, columns 1–4 of the configuration matrix;
    // the sign of the yaw moment per newton is that of the matrix's last row.
    let horizontal: [([f64; 2], f64); 4] = [
        ([c, -c], -1.0),
        ([c, c], 1.0),
        ([-c, -c], 1.0),
        ([-c, c], -1.0),
    ];
    let mut thrusters = Vec::with_capacity(8);
    let t200 = |name: String, p: Vector3<f64>, d: Vector3<f64>| Thruster {
        name,
        position_frd: p,
        direction_frd: d,
        k_forward: T200_MAX_FORWARD,
        k_reverse: T200_MAX_REVERSE,
        command_min: -1.0,
        command_max: 1.0,
        time_constant: T200_TIME_CONSTANT,
    };
    for (i, (d, sign)) in horizontal.iter().enumerate() {
        let dir = Vector3::new(d[0], d[1], 0.0);
        let arm = sign * BLUEROV2_HORIZONTAL_ARM;
        thrusters.push(t200(
            format!("t{}", i + 1),
            Vector3::new(arm * dir.y, -arm * dir.x, 0.0),
            dir,
        ));
    }
    for (i, xy) in BLUEROV2_VERTICAL_XY.iter().enumerate() {
        // Positive thrust pushes up: −z in FRD.
        thrusters.push(t200(
            format!("t{}", i + 5),
            Vector3::new(xy[0], xy[1], 0.0),
            -Vector3::z(),
        ));
    }
    BodyParams {
        mass: BLUEROV2_MASS,
        r_g_frd: Vector3::zeros(),
        m_rb,
        m_a: Matrix6::from_diagonal(&Vector6::from(BLUEROV2_ADDED_MASS)),
        d_linear: Matrix6::from_diagonal(&Vector6::from(BLUEROV2_LINEAR_DAMPING)),
        d_quadratic: Matrix6::from_diagonal(&Vector6::from(BLUEROV2_QUADRATIC_DAMPING)),
        cross_flow: None,
        restoring: Restoring::Submerged {
            volume: BLUEROV2_VOLUME,
            r_b_frd: Vector3::from(BLUEROV2_CB),
        },
        coriolis: Coriolis {
            rigid: true,
            added: true,
        },
        dofs: [true; 6],
        thrusters,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fossen::BodyModel;

    #[test]
    fn every_preset_builds() {
        for name in PRESET_NAMES {
            BodyModel::new(preset(name).unwrap()).unwrap();
        }
        assert!(matches!(preset("nope"), Err(BodyError::UnknownPreset(_))));
    }

    #[test]
    fn supply_thrusters_reproduce_the_pvs_configuration_matrix() {
        let v = pvs("supply").unwrap();
        let b = mat_of(&v, "B", 3, 6).unwrap();
        let p = supply().unwrap();
        for (j, t) in p.thrusters.iter().enumerate() {
            let w = t.unit_wrench_frd() * t.k_forward;
            for (a, &i) in DOF3.iter().enumerate() {
                assert!((w[i] - b[a][j]).abs() < 1e-9, "B[{a}][{j}]");
            }
        }
    }

    #[test]
    fn otter_rigid_body_matrix_has_the_payload_corrected_cg() {
        // otter.py: r_g = (55 (0.2, 0, -0.2) + 25 (0.05, 0, -0.35)) / 80.
        let p = otter().unwrap();
        let expect = Vector3::new(12.25 / 80.0, 0.0, -19.75 / 80.0);
        assert!((p.r_g_frd - expect).norm() < 1e-12, "{:?}", p.r_g_frd);
        assert!((p.mass - 80.0).abs() < 1e-12);
    }

    #[test]
    fn bluerov2_thrusters_reproduce_the_von_benzon_configuration_matrix() {
        // Columns of the thruster configuration matrix (von Benzon et al. 2022), as printed
        // (4 digits): 0.7071 is the paper's cos 45°.
        #[allow(clippy::approx_constant)]
        let k: [[f64; 6]; 8] = [
            [0.7071, -0.7071, 0.0, 0.0, 0.0, -0.1888],
            [0.7071, 0.7071, 0.0, 0.0, 0.0, 0.1888],
            [-0.7071, -0.7071, 0.0, 0.0, 0.0, 0.1888],
            [-0.7071, 0.7071, 0.0, 0.0, 0.0, -0.1888],
            [0.0, 0.0, -1.0, 0.218, 0.12, 0.0],
            [0.0, 0.0, -1.0, 0.218, -0.12, 0.0],
            [0.0, 0.0, -1.0, -0.218, 0.12, 0.0],
            [0.0, 0.0, -1.0, -0.218, -0.12, 0.0],
        ];
        for (t, col) in bluerov2_heavy().thrusters.iter().zip(k.iter()) {
            let w = t.unit_wrench_frd();
            for i in 0..6 {
                assert!(
                    (w[i] - col[i]).abs() < 1e-4,
                    "{} entry {i}: {}",
                    t.name,
                    w[i]
                );
            }
        }
    }

    #[test]
    fn supply_rao_table_parses_the_full_grid() {
        let t = supply_motion_rao().unwrap();
        assert_eq!((t.omegas().len(), t.headings().len()), (36, 36));
    }
}
