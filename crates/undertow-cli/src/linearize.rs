//! `undertow linearize SCENE --at T --out DIR`: the scene run to `T` with its inputs held,
//! then its linear model (`undertow_sim::Simulator::linearize`) written as `A.npy`, `B.npy`,
//! `C.npy`, `D.npy` (numpy's format 1.0, little-endian float64, C order) and
//! `linearization.json` (names, operating point, eigenvalues, the slowest and least-damped
//! modes); docs/linearization.md.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context, Result};
use nalgebra::DMatrix;
use serde_json::json;
use undertow_scene::Limits;
use undertow_sim::{Linearization, Mode, Simulator};

/// Arguments of `undertow linearize`.
#[derive(Debug, clap::Args)]
pub struct LinearizeArgs {
    /// The scene file (RON).
    scene: PathBuf,
    /// Time of the operating point, s: the scene is integrated to it first.
    #[arg(long, default_value_t = 0.0)]
    at: f64,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// An input held from t = 0, `NAME=v1,v2,...` (e.g. `rov.force=40,0,0,0,0,0`); repeatable.
    /// Inputs not given are held at zero (the scene's own command schedule is replaced).
    #[arg(long = "input", value_name = "NAME=VALUES")]
    inputs: Vec<String>,
    /// How many modes of each kind (slowest, least damped) to list.
    #[arg(long, default_value_t = 5)]
    modes: usize,
}

/// Writes a matrix as a `.npy` file (format 1.0: magic, header length, a Python dict literal
/// padded with spaces to a multiple of 64 bytes and ended by a newline, then the data).
pub fn write_npy(path: &Path, m: &DMatrix<f64>) -> Result<()> {
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {}), }}",
        m.nrows(),
        m.ncols()
    );
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut bytes = Vec::with_capacity(10 + header.len() + 8 * m.len());
    bytes.extend_from_slice(b"\x93NUMPY\x01\x00");
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            bytes.extend_from_slice(&m[(i, j)].to_le_bytes());
        }
    }
    let mut f = std::fs::File::create(path).with_context(|| format!("{}", path.display()))?;
    f.write_all(&bytes)
        .with_context(|| format!("{}", path.display()))
}

fn parse_input(s: &str) -> Result<(String, Vec<f64>)> {
    let (name, values) = s
        .split_once('=')
        .ok_or_else(|| anyhow!("--input {s}: expected NAME=v1,v2,..."))?;
    let values = values
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .map_err(|_| anyhow!("--input {s}: `{v}` is not a number"))
        })
        .collect::<Result<Vec<f64>>>()?;
    Ok((name.trim().to_string(), values))
}

fn mode_json(m: &Mode) -> serde_json::Value {
    json!({
        "real": m.real,
        "imag": m.imag,
        "omega_n": m.omega_n,
        "frequency_hz": m.imag / std::f64::consts::TAU,
        "damping": if m.damping.is_finite() { json!(m.damping) } else { json!(null) },
        "dominant": m.dominant.iter().map(|(s, w)| json!({"state": s, "weight": w})).collect::<Vec<_>>(),
    })
}

/// The slowest modes (smallest |λ| above 1e-9 rad/s: zero eigenvalues are the model's neutral
/// directions) and the least-damped oscillatory ones (smallest damping ratio).
pub fn notable_modes(modes: &[Mode], count: usize) -> (Vec<&Mode>, Vec<&Mode>) {
    let slowest: Vec<&Mode> = modes
        .iter()
        .filter(|m| m.omega_n > 1e-9)
        .take(count)
        .collect();
    let mut oscillatory: Vec<&Mode> = modes.iter().filter(|m| m.imag > 1e-9).collect();
    oscillatory.sort_by(|a, b| a.damping.total_cmp(&b.damping));
    oscillatory.truncate(count);
    (slowest, oscillatory)
}

/// Writes the four matrices and linearization.json into `out`.
pub fn write_linearization(lin: &Linearization, out: &Path, count: usize) -> Result<Vec<Mode>> {
    std::fs::create_dir_all(out).with_context(|| format!("{}", out.display()))?;
    for (name, m) in [("A", &lin.a), ("B", &lin.b), ("C", &lin.c), ("D", &lin.d)] {
        write_npy(&out.join(format!("{name}.npy")), m)?;
    }
    let modes = lin.modes(3)?;
    let (slowest, least_damped) = notable_modes(&modes, count);
    let doc = json!({
        "t": lin.t,
        "states": lin.states,
        "inputs": lin.inputs,
        "outputs": lin.outputs,
        "x0": lin.x0,
        "u0": lin.u0,
        "y0": lin.y0,
        "state_steps": lin.state_steps,
        "eigenvalues": modes.iter().map(|m| [m.real, m.imag]).collect::<Vec<_>>(),
        "slowest_modes": slowest.iter().map(|m| mode_json(m)).collect::<Vec<_>>(),
        "least_damped_modes": least_damped.iter().map(|m| mode_json(m)).collect::<Vec<_>>(),
    });
    let path = out.join("linearization.json");
    std::fs::write(&path, serde_json::to_string_pretty(&doc)?)
        .with_context(|| format!("{}", path.display()))?;
    Ok(modes)
}

/// `undertow linearize`.
pub fn linearize_command(args: LinearizeArgs) -> Result<()> {
    if !(args.at.is_finite() && args.at >= 0.0) {
        bail!("--at {}: expected a time >= 0 s", args.at);
    }
    let built = crate::runner::load_simulation_with(&args.scene, &Limits::default(), false)?;
    let mut sim = Simulator::new(built.graph, built.method).map_err(|e| anyhow!("{e}"))?;
    let mut given = Vec::new();
    for s in &args.inputs {
        let (name, values) = parse_input(s)?;
        let id = sim.input(&name).map_err(|e| anyhow!("--input {s}: {e}"))?;
        sim.set_input(id, &values)
            .map_err(|e| anyhow!("--input {s}: {e}"))?;
        given.push(name);
    }
    let entries: Vec<(String, usize)> = sim.inputs().map(|e| (e.name.clone(), e.size)).collect();
    for (name, size) in entries {
        if !given.contains(&name) {
            let id = sim.input(&name).map_err(|e| anyhow!("{e}"))?;
            // held at zero from the start: the operating point is the one linearized
            sim.set_input(id, &vec![0.0; size])
                .map_err(|e| anyhow!("{e}"))?;
        }
    }
    sim.advance_to(args.at)
        .map_err(|e| anyhow!("{}: {e}", args.scene.display()))?;
    let lin = sim.linearize()?;
    let modes = write_linearization(&lin, &args.out, args.modes)?;
    println!(
        "{}: linearized at t = {} s: {} states, {} inputs, {} outputs -> {}",
        args.scene.display(),
        lin.t,
        lin.states.len(),
        lin.inputs.len(),
        lin.outputs.len(),
        args.out.display()
    );
    let (slowest, least_damped) = notable_modes(&modes, args.modes);
    let show = |m: &Mode| {
        let top = m.dominant.first().map_or("", |d| d.0.as_str());
        format!(
            "  {:+.4e} {:+.4e}i  |lambda| {:.4e} rad/s  damping {:.4}  ({top})",
            m.real, m.imag, m.omega_n, m.damping
        )
    };
    println!("slowest modes:");
    for m in slowest {
        println!("{}", show(m));
    }
    println!("least-damped modes:");
    for m in least_damped {
        println!("{}", show(m));
    }
    Ok(())
}
