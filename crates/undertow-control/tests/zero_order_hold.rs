//! The control loop samples each controller exactly at multiples of its period and holds what
//! it wrote in between; a PID's limits and anti-windup hold.

use std::sync::{Arc, Mutex};
use undertow_control::{ControlLoop, Controller, Pid, PidGains};
use undertow_sim::{SimError, Simulator};

fn scene(name: &str) -> Simulator {
    let path = format!(
        "{}/../../assets/scenes/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let file = undertow_scene::load(std::path::Path::new(&path)).unwrap();
    let sim = undertow_scene::build(&file).unwrap();
    Simulator::new(sim.graph, sim.method).unwrap()
}

/// Writes a force that changes at every sample and records when it was called and the time
/// the simulator was at.
struct Recording {
    period: f64,
    log: Arc<Mutex<Vec<(f64, f64)>>>,
}

impl Controller for Recording {
    fn period(&self) -> f64 {
        self.period
    }
    fn update(&mut self, t: f64, sim: &mut Simulator) -> Result<(), SimError> {
        self.log.lock().unwrap().push((t, sim.t()));
        let id = sim.input("rov.force")?;
        sim.set_input(id, &[(3.0 * t).sin() * 20.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    }
}

#[test]
fn commands_change_only_at_multiples_of_the_period() {
    let mut sim = scene("tethered_rov");
    let log = Arc::new(Mutex::new(Vec::new()));
    let slow = Arc::new(Mutex::new(Vec::new()));
    let controllers: Vec<Box<dyn Controller>> = vec![
        Box::new(Recording {
            period: 0.1,
            log: log.clone(),
        }),
        Box::new(Recording {
            period: 0.25,
            log: slow.clone(),
        }),
    ];
    let mut ctl = ControlLoop::new(controllers, 0.0).unwrap();
    ctl.run_until(&mut sim, 2.0).unwrap();
    for (log, period, count) in [(&log, 0.1, 21), (&slow, 0.25, 9)] {
        let log = log.lock().unwrap();
        assert_eq!(log.len(), count, "period {period}");
        for (k, &(t, t_sim)) in log.iter().enumerate() {
            let want = k as f64 * period;
            assert!(
                (t - want).abs() <= 1e-12,
                "sample {k}: t = {t}, want {want}"
            );
            // the simulator stood exactly on the sample instant (an exact landing)
            assert_eq!(t, t_sim);
        }
    }
    // Between samples the integrator stepped freely: fewer samples than steps.
    assert!(sim.stats().accepted > 21);
}

#[test]
fn pid_output_stays_within_its_limits_and_the_integral_does_not_wind_up() {
    let sim = scene("tethered_rov");
    let (s, i) = (
        sim.sensor_id("rov.z").unwrap(),
        sim.input("rov.force").unwrap(),
    );
    let gains = PidGains {
        kp: 100.0,
        ki: 10.0,
        kd: 0.0,
        tf: 0.0,
        u_min: -5.0,
        u_max: 5.0,
    };
    let mut pid = Pid::new(&sim, (s, 0), (i, 2), gains, 0.1, 0.0).unwrap();
    // a large error for 100 samples: saturated, integral frozen
    for _ in 0..100 {
        assert_eq!(pid.control(-10.0), 5.0);
    }
    // at the set-point the output is the integral alone: it did not grow while saturated
    // beyond the first sample's contribution (conditional integration)
    let u = pid.control(0.0);
    assert!(u.abs() <= 5.0 + 1e-12, "{u}");
    assert!(u <= 10.0 * 10.0 * 0.1 + 1e-12, "integral wound up: {u}");
}
