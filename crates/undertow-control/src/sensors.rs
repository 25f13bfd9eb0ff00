//! Sensors as a controller sees them: the simulator's value at each sample, refreshed at the
//! sensor's own rate and held in between (a USBL fix at 1 Hz), with seeded white Gaussian noise
//! added at every refresh, and read `delay` late.
//!
//! The delay is resolved on the controller's samples: the value read at sample t is the latest
//! one measured at or before t − delay (the first one until then). The noise is a SplitMix64
//! stream per sensor (Box–Muller), so that a seed gives the same noise on every machine and in
//! every run, whatever else the scene does.

use std::collections::VecDeque;

use undertow_sim::{SensorId, SimError, Simulator};

/// How one sensor is seen (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct SensorModel {
    /// Delay \[s\], >= 0.
    pub delay: f64,
    /// Refresh rate \[Hz\] (`None`: every sample).
    pub rate: Option<f64>,
    /// Noise standard deviation per channel (one value: every channel; empty: none).
    pub noise: Vec<f64>,
    /// Seed of the noise.
    pub seed: u64,
}

/// A seeded normal stream: SplitMix64 and Box–Muller (two normals per pair of draws).
#[derive(Debug, Clone)]
struct Normal {
    state: u64,
    spare: Option<f64>,
}

impl Normal {
    fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // 53 bits in (0, 1]
        ((z >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// One sensor seen through a [`SensorModel`].
#[derive(Debug, Clone)]
struct Seen {
    id: SensorId,
    model: SensorModel,
    normal: Normal,
    /// When the next refresh is due \[s\].
    next_refresh: Option<f64>,
    /// The measurements (time, values) still within the delay, oldest first.
    history: VecDeque<(f64, Vec<f64>)>,
    /// Spare buffers of popped measurements (no allocation once warm).
    spare: Vec<Vec<f64>>,
}

/// The sensors a controller reads: perfect ones straight from the simulator, modelled ones
/// through their [`SensorModel`].
#[derive(Debug, Clone, Default)]
pub struct Sensors {
    seen: Vec<Seen>,
    out: Vec<f64>,
}

/// Slack for comparing sample instants built as k T (rounding of the product).
fn slack(t: f64) -> f64 {
    16.0 * f64::EPSILON * t.abs().max(1.0)
}

impl Sensors {
    /// Perfect sensors.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sensor `id` is seen through `model` from now on.
    pub fn model(&mut self, id: SensorId, model: SensorModel) {
        self.seen.retain(|s| s.id != id);
        self.seen.push(Seen {
            id,
            normal: Normal::new(model.seed),
            model,
            next_refresh: None,
            history: VecDeque::new(),
            spare: Vec::new(),
        });
    }

    /// Reads sensor `id` at sample instant `t` \[s\] (= `sim.t()`). Call it once per sample
    /// per sensor: a modelled sensor measures (and draws its noise) at each call.
    pub fn read(&mut self, sim: &mut Simulator, id: SensorId, t: f64) -> Result<&[f64], SimError> {
        let Some(s) = self.seen.iter_mut().find(|s| s.id == id) else {
            let v = sim.sensor(id)?;
            self.out.clear();
            self.out.extend_from_slice(v);
            return Ok(&self.out);
        };
        let due = s.next_refresh.is_none_or(|n| t + slack(t) >= n);
        if due {
            let raw = sim.sensor(id)?;
            let mut v = s.spare.pop().unwrap_or_default();
            v.clear();
            v.extend_from_slice(raw);
            for (k, x) in v.iter_mut().enumerate() {
                let sigma = match s.model.noise.as_slice() {
                    [] => 0.0,
                    [one] => *one,
                    many => many.get(k).copied().unwrap_or(0.0),
                };
                if sigma > 0.0 {
                    *x += sigma * s.normal.sample();
                }
            }
            s.history.push_back((t, v));
            if let Some(rate) = s.model.rate {
                // refresh instants on a grid from the first one (no drift)
                let period = 1.0 / rate;
                let n = s.next_refresh.map_or(t, |n| n);
                let mut next = n + period;
                while next <= t + slack(t) {
                    next += period;
                }
                s.next_refresh = Some(next);
            } else {
                s.next_refresh = None;
            }
        }
        // the latest measurement at or before t - delay; older ones are dropped
        let cut = t - s.model.delay + slack(t);
        while s.history.len() > 1 && s.history[1].0 <= cut {
            if let Some((_, v)) = s.history.pop_front() {
                s.spare.push(v);
            }
        }
        self.out.clear();
        self.out.extend_from_slice(&s.history[0].1);
        Ok(&self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::Normal;

    #[test]
    fn the_normal_stream_has_zero_mean_and_unit_variance() {
        let mut n = Normal::new(7);
        let k = 200_000;
        let (mut m, mut m2) = (0.0, 0.0);
        for _ in 0..k {
            let x = n.sample();
            m += x;
            m2 += x * x;
        }
        let mean = m / k as f64;
        let var = m2 / k as f64 - mean * mean;
        // standard errors: 1/sqrt(k) = 0.0022 for the mean, sqrt(2/k) = 0.0032 for the variance
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.015, "{var}");
    }
}
