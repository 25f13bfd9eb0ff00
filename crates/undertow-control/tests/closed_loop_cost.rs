//! The closed loop at 10 Hz on the warm integrator (each sample instant an exact landing and a
//! breakpoint, not a restart) costs less than the loop that restarted the integrator every
//! interval (2.1x the open loop, docs/control.md before the simulator), and reading the sensors
//! at exact landings costs no evaluation. Against the open loop started from the same state
//! (the same motion) the closed loop costs within the 1.15x; against the scene's own
//! open loop (40 N forward, the ROV staying near its start) it costs 1.92x, because the closed
//! loop's ROV crosses 8 m downstream at 0.9 m/s with its tether's end slack, which costs about
//! three times the steps per second with no controller at all (docs/control.md "Where the cost
//! goes"). The transit's steps are DOPRI5's stability limit on one mode: the tether's last
//! element ringing on its end spring across the kinked end (|lambda| = sqrt(k / (l_link mu)),
//! 314 rad/s, nearly undamped), whose bound alone over the closed loop exceeds the 1.15x; the
//! implicit scheme does not meet it either (docs/control.md "The stiff mode of the transit").

use std::sync::{Arc, Mutex};
use undertow_control::{ControlLoop, Controller, StationKeeping, StationKeepingGains};
use undertow_sim::{Landing, SimError, Simulator};

/// Wraps a controller and records the force it wrote at each sample.
struct Logged {
    inner: StationKeeping,
    log: Arc<Mutex<Vec<[f64; 6]>>>,
}

impl Controller for Logged {
    fn period(&self) -> f64 {
        self.inner.period()
    }
    fn update(&mut self, t: f64, sim: &mut Simulator) -> Result<(), SimError> {
        self.inner.update(t, sim)?;
        self.log.lock().unwrap().push(self.inner.force());
        Ok(())
    }
}

/// Writes a recorded command sequence, one entry per sample: the open loop fed the closed
/// loop's commands (the fair baseline).
struct Replay {
    commands: Vec<[f64; 6]>,
    k: usize,
}

impl Controller for Replay {
    fn period(&self) -> f64 {
        0.1
    }
    fn update(&mut self, _t: f64, sim: &mut Simulator) -> Result<(), SimError> {
        let id = sim.input("rov.force")?;
        let u = self.commands[self.k.min(self.commands.len() - 1)];
        self.k += 1;
        sim.set_input(id, &u)
    }
}

fn scene(name: &str) -> Simulator {
    let path = format!(
        "{}/../../assets/scenes/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let file = undertow_scene::load(std::path::Path::new(&path)).unwrap();
    let sim = undertow_scene::build(&file).unwrap();
    Simulator::new(sim.graph, sim.method).unwrap()
}

/// `tethered_rov` with one pinned line replaced (parsed from memory, no file written).
fn tethered_rov_with(pinned: &str, replacement: &str) -> Simulator {
    let path = format!(
        "{}/../../assets/scenes/tethered_rov.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(pinned), "the scene's line {pinned:?} changed");
    let file = undertow_scene::parse(&text.replace(pinned, replacement), &path).unwrap();
    let sim = undertow_scene::build(&file).unwrap();
    Simulator::new(sim.graph, sim.method).unwrap()
}

/// `tethered_rov` with its `solver` line replaced.
fn scene_with_solver(solver: &str) -> Simulator {
    tethered_rov_with("solver: Dopri5(rtol: 1e-4, atol: 1e-6)", solver)
}

/// `tethered_rov` with its end law replaced.
fn scene_with_ends(ends: &str) -> Simulator {
    tethered_rov_with("ends: Spring(k: 10000.0)", ends)
}

#[test]
fn station_keeping_at_10_hz_costs_less_than_the_restarting_loop_and_sensors_cost_nothing() {
    let t_end = 60.0;
    let mut open = scene("tethered_rov");
    open.advance_to(t_end).unwrap();
    let mut sim = scene("tethered_rov");
    let gains = StationKeepingGains {
        kp: 150.0,
        ki: 20.0,
        kd: 300.0,
        kp_yaw: 20.0,
        ki_yaw: 0.0,
        kd_yaw: 10.0,
        f_max: 60.0,
        n_max: 20.0,
        omega_ref: f64::INFINITY,
    };
    let sk = StationKeeping::new(&sim, "rov", [-7.8, 0.0, -20.2, 0.0], gains, 0.1).unwrap();
    let pose = sim.sensor_id("rov.pose").unwrap();
    let log = Arc::new(Mutex::new(Vec::new()));
    let logged = Logged {
        inner: sk,
        log: log.clone(),
    };
    let mut ctl = ControlLoop::new(vec![Box::new(logged)], 0.0).unwrap();
    ctl.run_until(&mut sim, t_end).unwrap();
    let p = sim.sensor(pose).unwrap().to_vec();
    let closed = sim.stats().rhs_evals + sim.sensor_evals();
    let opened = open.stats().rhs_evals;
    let ratio = closed as f64 / opened as f64;
    println!(
        "closed loop {closed} (sensor evaluations {}), open loop {opened}: ratio {ratio:.3}; \
         closed steps {} rejected {}, open steps {} rejected {}; end position {:?}",
        sim.sensor_evals(),
        sim.stats().accepted,
        sim.stats().rejected,
        open.stats().accepted,
        open.stats().rejected,
        &p[..3]
    );
    // the fair baseline: the open loop fed the same command sequence at the same instants
    let commands = log.lock().unwrap().clone();
    let mut replay = scene("tethered_rov");
    let mut fed = ControlLoop::new(vec![Box::new(Replay { commands, k: 0 })], 0.0).unwrap();
    fed.run_until(&mut replay, t_end).unwrap();
    let fed_evals = replay.stats().rhs_evals + replay.sensor_evals();
    println!(
        "open loop fed the same commands: {fed_evals} evaluations, steps {} rejected {}; \
         closed / fed = {:.3}",
        replay.stats().accepted,
        replay.stats().rejected,
        closed as f64 / fed_evals as f64
    );
    // the closed loop costs what its command sequence costs: the loop itself adds nothing
    assert!(
        (closed as f64 / fed_evals as f64 - 1.0).abs() < 0.05,
        "{closed} vs {fed_evals}"
    );
    let err = ((p[0] + 7.8).powi(2) + p[1].powi(2) + (p[2] + 20.2).powi(2)).sqrt();
    assert!(err < 0.1, "station not held: {err} m");
    assert!(ratio < 2.1, "{ratio}");
    // the only sensor evaluation is the first read, at t = 0, before any step
    assert!(sim.sensor_evals() <= 1, "{}", sim.sensor_evals());
}

/// Writes `force` at every sample, scaled by `1 + jitter` at odd samples: with `jitter = 0`
/// the inputs never change (the exact landings alone), with a tiny one every sample is a
/// breakpoint whose jump is negligible, with 0.1 every sample jumps by 4 N.
struct Constant {
    force: [f64; 6],
    jitter: f64,
    k: usize,
}

impl Controller for Constant {
    fn period(&self) -> f64 {
        0.1
    }
    fn update(&mut self, _t: f64, sim: &mut Simulator) -> Result<(), SimError> {
        let id = sim.input("rov.force")?;
        let s = if self.k % 2 == 1 {
            1.0 + self.jitter
        } else {
            1.0
        };
        self.k += 1;
        sim.set_input(id, &self.force.map(|f| f * s))
    }
}

/// Where the closed loop's cost goes (docs/control.md, "The closed loop's cost"): the
/// integrator's share, exact landings on every sample and one evaluation on the right of each
/// breakpoint with the step size and controller memory kept, stays within the 1.15x target;
/// what is left is the size of the command jumps (the thrusters' 0.1 s transients).
#[test]
fn landings_and_breakpoints_cost_within_the_target_the_jumps_cost_the_rest() {
    let t_end = 60.0;
    let mut open = scene("tethered_rov");
    open.advance_to(t_end).unwrap();
    let o = open.stats();
    println!(
        "tethered_rov open loop: {} evaluations, {} steps, {} rejected",
        o.rhs_evals, o.accepted, o.rejected
    );
    let mut ratios = Vec::new();
    for jitter in [0.0, 1e-12, 1e-3, 1e-1] {
        let mut sim = scene("tethered_rov");
        let c = Constant {
            force: [40.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            jitter,
            k: 0,
        };
        let mut ctl = ControlLoop::new(vec![Box::new(c)], 0.0).unwrap();
        ctl.run_until(&mut sim, t_end).unwrap();
        let s = sim.stats();
        let ratio = s.rhs_evals as f64 / o.rhs_evals as f64;
        println!(
            "40 N written at 10 Hz, jump {jitter:e}: {} evaluations ({ratio:.3}x), {} steps, {} \
             rejected",
            s.rhs_evals, s.accepted, s.rejected
        );
        ratios.push(ratio);
    }
    // exact landings alone; plus a breakpoint per sample (600 evaluations on the right)
    assert!(ratios[0] < 1.10, "landings {:.3}x", ratios[0]);
    assert!(ratios[1] < 1.15 && ratios[2] < 1.15, "{ratios:?}");
    // 4 N jumps cost steps: the transients, not the loop
    assert!(ratios[3] > ratios[2] + 0.2, "{ratios:?}");
}

fn station_keeping(sim: &Simulator) -> StationKeeping {
    let gains = StationKeepingGains {
        kp: 150.0,
        ki: 20.0,
        kd: 300.0,
        kp_yaw: 20.0,
        ki_yaw: 0.0,
        kd_yaw: 10.0,
        f_max: 60.0,
        n_max: 20.0,
        omega_ref: f64::INFINITY,
    };
    StationKeeping::new(sim, "rov", [-7.8, 0.0, -20.2, 0.0], gains, 0.1).unwrap()
}

/// The closed loop from a split instant on, against the open loop from the same state (the
/// snapshot taken there, its command held, no landings): within the 1.15x from every
/// split, during the transit (10 s) and at station (20, 30 s). The rest of the 1.92x is the
/// transit itself: its first 20 s cost about 3.4 times the scene's open loop over the same
/// span, and the open loop with the closed loop's saturated command (60 N astern, held from
/// t = 0, no controller, no breakpoint) costs about three times the scene's open loop too.
#[test]
fn closed_loop_costs_what_the_open_loop_from_the_same_state_costs_the_transit_costs_the_rest() {
    let t_end = 60.0;
    let mut open = scene("tethered_rov");
    open.advance_to(20.0).unwrap();
    let open_20 = open.stats().rhs_evals;
    for split in [10.0, 20.0, 30.0] {
        let mut sim = scene("tethered_rov");
        let sk = station_keeping(&sim);
        let mut ctl = ControlLoop::new(vec![Box::new(sk)], 0.0).unwrap();
        ctl.run_until(&mut sim, split).unwrap();
        let at_split = sim.stats().rhs_evals;
        let snapshot = sim.state();
        ctl.run_until(&mut sim, t_end).unwrap();
        let closed = sim.stats().rhs_evals - at_split;
        sim.set_state(&snapshot).unwrap();
        sim.advance_to(t_end).unwrap();
        let held = sim.stats().rhs_evals - at_split;
        let ratio = closed as f64 / held as f64;
        println!(
            "from {split} s: closed loop {closed} evaluations, open loop from the same state \
             (command held) {held}: {ratio:.3}x; closed loop before {split} s: {at_split}"
        );
        assert!(ratio < 1.15, "from {split} s: {ratio:.3}x");
        if split == 20.0 {
            let transit = at_split as f64 / open_20 as f64;
            println!(
                "the first 20 s: closed loop {at_split}, the scene's open loop {open_20}: \
                 {transit:.2}x"
            );
            assert!(transit > 2.5, "{transit}");
        }
    }
    // the transit's motion alone: the saturated command held from the start, no controller
    let mut astern = scene("tethered_rov");
    let force = astern.input("rov.force").unwrap();
    astern
        .set_input(force, &[-60.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        .unwrap();
    astern.advance_to_landing(20.0, Landing::Exact).unwrap();
    let moving = astern.stats().rhs_evals as f64 / open_20 as f64;
    println!(
        "60 N astern held over 20 s (no controller): {} evaluations, {moving:.2}x the scene's \
         open loop",
        astern.stats().rhs_evals
    );
    assert!(moving > 2.5, "{moving}");
}

/// DOPRI5's stability function, the polynomial of its fifth-order solution:
/// R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 + z^5/120 + z^6/600; |R(h lambda)|.
fn dopri5_amplification(h: f64, re: f64, im: f64) -> f64 {
    let c = [
        1.0,
        1.0,
        0.5,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 600.0,
    ];
    let (zr, zi) = (h * re, h * im);
    let (mut pr, mut pi) = (0.0, 0.0);
    for ck in c.iter().rev() {
        (pr, pi) = (pr * zr - pi * zi + ck, pr * zi + pi * zr);
    }
    pr.hypot(pi)
}

/// The largest step h with |R(h lambda)| <= 1 on all of (0, h] (a scan in steps of 0.01 / |lambda|,
/// then bisection). An eigenvalue with a positive real part (a slow physical growth) is judged
/// by its mirror image -|Re| + i Im.
fn dopri5_step_limit(re: f64, im: f64) -> f64 {
    let re = -re.abs();
    let mag = re.hypot(im);
    let unstable = |h: f64| dopri5_amplification(h, re, im) > 1.0 + 1e-12;
    let mut h = 0.0;
    while h * mag < 10.0 {
        let next = h + 0.01 / mag;
        if unstable(next) {
            let (mut lo, mut hi) = (h, next);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if unstable(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return lo;
        }
        h = next;
    }
    f64::INFINITY
}

/// DOPRI5's step limit at the simulator's state: the smallest over the eigenvalues of the
/// scene's Jacobian (central differences, `Simulator::linearize`), with that eigenvalue.
fn step_limit(sim: &mut Simulator) -> Option<(f64, f64, f64)> {
    let lin = sim.linearize().unwrap();
    let eigenvalues = lin.eigenvalues().ok()?;
    eigenvalues
        .iter()
        .filter(|l| l.norm() > 1e-6)
        .map(|l| (dopri5_step_limit(l.re, l.im), l.re, l.im))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// The end spring's own frequency on the last element: sqrt(k / (l_link mu)), k = 1e4 N,
/// l_link = 30 m / 30 links, mu the element's mass plus its added mass (C = 1) [rad/s].
fn end_spring_frequency() -> f64 {
    let (k, l_link, density, d, rho) = (1e4, 1.0, 0.0515, 0.008, 1000.0);
    let mu = density * l_link + rho * std::f64::consts::PI * d * d / 4.0 * l_link;
    (k / (l_link * mu)).sqrt()
}

/// During the transit (t = 3 s) DOPRI5's step is bounded by one mode: the tether's last
/// element ringing on its end spring (|lambda| = sqrt(k / (l_link mu)) = 313.5 rad/s within
/// 2 %, damping ratio below 1 %, the eigenvector led by element 29's velocity), free to move
/// along the spring because the last regulated link is at 81 degrees to it (the ROV pushed into
/// its tether's end); its step limit is 4-5 ms, the steps the run takes. At station (40 s) the
/// end is straight, that mode is gone into the regulated chain and the limit is about 22 ms.
#[test]
fn the_transit_steps_are_the_stability_limit_of_the_end_element_ringing_on_its_spring() {
    let w0 = end_spring_frequency();
    let mut sim = scene("tethered_rov");
    let sk = station_keeping(&sim);
    let mut ctl = ControlLoop::new(vec![Box::new(sk)], 0.0).unwrap();
    ctl.run_until(&mut sim, 3.0).unwrap();
    let lin = sim.linearize().unwrap();
    let modes = lin.modes(2).unwrap();
    let (h, m) = modes
        .iter()
        .map(|m| (dopri5_step_limit(m.real, m.imag), m))
        .filter(|(_, m)| m.omega_n > 1e-6)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap();
    println!(
        "t = 3 s: the limiting mode {:.2} {:+.2}i (|lambda| {:.1} rad/s, damping {:.4}; \
         sqrt(k / (l mu)) = {w0:.1}), step limit {:.2} ms, led by {:?}",
        m.real,
        m.imag,
        m.omega_n,
        m.damping,
        h * 1e3,
        m.dominant
    );
    assert!((m.omega_n / w0 - 1.0).abs() < 0.02, "{} vs {w0}", m.omega_n);
    assert!(m.damping < 0.01, "{}", m.damping);
    assert!(
        m.dominant[0]
            .0
            .starts_with("tether umbilical, element 29, v"),
        "{:?}",
        m.dominant
    );
    assert!(h > 4e-3 && h < 5.5e-3, "{h}");
    ctl.run_until(&mut sim, 40.0).unwrap();
    let (h, re, im) = step_limit(&mut sim).unwrap();
    println!(
        "t = 40 s: the limiting eigenvalue {re:.2} {im:+.2}i (|lambda| {:.1}), step limit {:.2} ms",
        re.hypot(im),
        h * 1e3
    );
    assert!(h > 20e-3, "{h}");
    assert!(re.hypot(im) < 0.4 * w0, "{re} {im}");
}

/// DOPRI5's stability limit sampled every 0.5 s (the Jacobian's eigenvalues), summed as
/// 6 evaluations per step of that limit: a lower bound of the evaluations of any run that
/// stays stable (no rejections, no accuracy limit). Over the closed loop it exceeds 1.15 times
/// the scene's open-loop evaluations: the target cannot be met by DOPRI5 on this scene's end
/// springs. The open loop's own bound is below its evaluations (the bound is a bound).
#[test]
fn dopri5s_stability_bound_over_the_closed_loop_exceeds_the_target() {
    let mut open = scene("tethered_rov");
    open.advance_to(60.0).unwrap();
    let opened = open.stats().rhs_evals as f64;
    let dt = 0.5;
    let mut bounds = Vec::new();
    for closed in [true, false] {
        let mut sim = scene("tethered_rov");
        let sk = station_keeping(&sim);
        let mut ctl = ControlLoop::new(vec![Box::new(sk)], 0.0).unwrap();
        if !closed {
            // linearize holds inputs: hold the scene's own command
            let force = sim.input("rov.force").unwrap();
            sim.set_input(force, &[40.0, 0.0, 0.0, 0.0, 0.0, 0.0])
                .unwrap();
        }
        let (mut bound, mut first_20, mut h_last) = (0.0, 0.0, f64::NAN);
        let mut t = 0.5 * dt;
        while t < 60.0 {
            if closed {
                ctl.run_until(&mut sim, t).unwrap();
            } else {
                sim.advance_to(t).unwrap();
            }
            // (a Schur iteration that does not converge keeps the last limit)
            if let Some((h, _, _)) = step_limit(&mut sim) {
                h_last = h;
            }
            bound += 6.0 * dt / h_last;
            if t < 20.0 {
                first_20 += 6.0 * dt / h_last;
            }
            t += dt;
        }
        println!(
            "closed loop {closed}: DOPRI5's stability bound {bound:.0} evaluations ({:.2}x the \
             open loop's {opened}), first 20 s {first_20:.0}",
            bound / opened
        );
        bounds.push(bound);
    }
    assert!(bounds[0] > 1.15 * opened, "{bounds:?} vs {opened}");
    assert!(bounds[1] < opened, "{bounds:?} vs {opened}");
}

/// The implicit scheme (ESDIRK 3(2), the block Jacobian) on the same scene and tolerance: the
/// open loop takes a quarter of DOPRI5's evaluations, but the closed loop costs more than 3
/// times its open loop (the transit's Newton failures and Jacobians, then the 0.1 s landings at
/// station where the open loop steps 0.5 s), so it does not meet the 1.15x either (and costs
/// 3.4x DOPRI5's closed loop in instructions, docs/control.md).
#[test]
fn the_implicit_scheme_does_not_meet_the_target_either() {
    let solver = "solver: Implicit(rtol: 1e-4, atol: 1e-6)";
    let mut open = scene_with_solver(solver);
    open.advance_to(60.0).unwrap();
    let mut sim = scene_with_solver(solver);
    let sk = station_keeping(&sim);
    let pose = sim.sensor_id("rov.pose").unwrap();
    let mut ctl = ControlLoop::new(vec![Box::new(sk)], 0.0).unwrap();
    ctl.run_until(&mut sim, 20.0).unwrap();
    let transit = sim.stats();
    ctl.run_until(&mut sim, 60.0).unwrap();
    let p = sim.sensor(pose).unwrap().to_vec();
    let (o, c) = (open.stats(), sim.stats());
    let closed = c.rhs_evals + sim.sensor_evals();
    let ratio = closed as f64 / o.rhs_evals as f64;
    println!(
        "implicit: open loop {} evaluations, {} steps ({} rejected), {} Jacobians, {} \
         factorizations; closed loop {closed} ({} for sensors), {} steps ({} rejected, {} Newton \
         failures), {} Jacobians, {} factorizations: {ratio:.2}x; the first 20 s {} evaluations, \
         {} Jacobians, {} Newton failures",
        o.rhs_evals,
        o.accepted,
        o.rejected,
        o.jacobian_evals,
        o.factorizations,
        sim.sensor_evals(),
        c.accepted,
        c.rejected,
        c.newton_failures,
        c.jacobian_evals,
        c.factorizations,
        transit.rhs_evals,
        transit.jacobian_evals,
        transit.newton_failures
    );
    let err = ((p[0] + 7.8).powi(2) + p[1].powi(2) + (p[2] + 20.2).powi(2)).sqrt();
    assert!(err < 0.1, "station not held: {err} m");
    assert!(ratio > 3.0, "{ratio}");
    // the transit costs the Newton failures and most of the Jacobians
    assert!(transit.jacobian_evals > 5 * o.jacobian_evals);
    assert!(2 * transit.newton_failures > c.newton_failures);
}

/// Constraint ends (the tether's ends held on the ROV's mount exactly, no end spring) remove
/// the transit's stiff mode: the same closed loop holds the same point (to 1e-6 m) for about a
/// fifth of the evaluations, and its open loop costs a quarter of the spring ends'. What is left
/// of the ratio is the 10 Hz grid itself, not a stiff mode: no step is rejected, the open loop's
/// steps (about 80 ms) are near the 0.1 s period, so steps are cut at the sample instants
/// (562 for 400 intervals over 20-60 s), and each
/// command jump costs one evaluation of the new derivative (DOPRI5's first stage is no longer
/// the last one's). Measured: 6806 against 4370 evaluations, 1.56x (docs/control.md).
#[test]
fn constraint_ends_remove_the_stiff_mode_and_leave_the_cost_of_the_sample_grid() {
    let t_end = 60.0;
    let mut runs = Vec::new();
    for ends in ["ends: Spring(k: 10000.0)", "ends: Constraint"] {
        let mut open = scene_with_ends(ends);
        open.advance_to(t_end).unwrap();
        let mut sim = scene_with_ends(ends);
        let sk = station_keeping(&sim);
        let pose = sim.sensor_id("rov.pose").unwrap();
        let mut ctl = ControlLoop::new(vec![Box::new(sk)], 0.0).unwrap();
        ctl.run_until(&mut sim, t_end).unwrap();
        let p = sim.sensor(pose).unwrap()[..3].to_vec();
        let closed = sim.stats().rhs_evals + sim.sensor_evals();
        let opened = open.stats().rhs_evals;
        println!(
            "{ends}: closed loop {closed} evaluations ({} steps, {} rejected), open loop \
             {opened} ({} steps): {:.3}x; end position {p:?}",
            sim.stats().accepted,
            sim.stats().rejected,
            open.stats().accepted,
            closed as f64 / opened as f64
        );
        runs.push((closed as f64, opened as f64, p, sim.stats().rejected));
    }
    let (spring, constraint) = (&runs[0], &runs[1]);
    // the same station held
    for k in 0..3 {
        assert!((spring.2[k] - constraint.2[k]).abs() < 1e-6, "{runs:?}");
    }
    // the stiff mode gone: about a fifth of the cost, no rejected step
    assert!(constraint.0 < 0.25 * spring.0, "{runs:?}");
    assert!(constraint.1 < 0.3 * spring.1, "{runs:?}");
    assert_eq!(constraint.3, 0, "{runs:?}");
    // what is left is the sample grid's cost (1.56x measured)
    let ratio = constraint.0 / constraint.1;
    assert!(ratio > 1.4 && ratio < 1.7, "{ratio}");
}
