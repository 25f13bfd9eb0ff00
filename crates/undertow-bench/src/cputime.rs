//! CPU time of the calling thread, without libc.
//!
//! Linux reports the time a thread has spent on a CPU, in nanoseconds, as the first field of
//! `/proc/thread-self/schedstat`. On a loaded machine (another build, the other case running on
//! the second core) wall time counts the time a case waited for a CPU; thread CPU time does not,
//! so cost ratios between cases measured in the same run stay meaningful. Where the file is not
//! available (another OS, a kernel without scheduler statistics), wall time is used instead and
//! [`cpu_clock_available`] says so.

use std::time::Instant;

/// CPU time the calling thread has used so far \[s\], or `None` where the OS does not report it.
///
/// The kernel brings a running thread's total up to date only when it schedules (a tick, a
/// switch), so a read on its own can be a tick (several ms) stale; yielding first makes the
/// scheduler account the time used up to now (a system call of about a microsecond).
pub fn thread_cpu_seconds() -> Option<f64> {
    std::thread::yield_now();
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

/// Whether [`thread_cpu_seconds`] works here (otherwise "CPU seconds" are wall seconds).
pub fn cpu_clock_available() -> bool {
    thread_cpu_seconds().is_some()
}

/// Measures one stretch of work on the calling thread.
#[derive(Debug, Clone, Copy)]
pub struct Stopwatch {
    wall: Instant,
    cpu: Option<f64>,
}

impl Stopwatch {
    /// Starts both clocks.
    pub fn start() -> Self {
        Self {
            cpu: thread_cpu_seconds(),
            wall: Instant::now(),
        }
    }

    /// (CPU seconds, wall seconds) since [`Stopwatch::start`]; CPU seconds are the wall seconds
    /// where the thread's CPU time is not available.
    pub fn stop(&self) -> (f64, f64) {
        let wall = self.wall.elapsed().as_secs_f64();
        let cpu = match (self.cpu, thread_cpu_seconds()) {
            (Some(a), Some(b)) => b - a,
            _ => wall,
        };
        (cpu, wall)
    }
}

/// The median of `v` (the mean of the two middle values for an even count); NaN if empty.
pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    }
}

/// The machine: logical CPU count and the CPU model name (from /proc/cpuinfo where readable).
pub fn machine() -> (usize, String) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| format!("unknown ({})", std::env::consts::ARCH));
    (cores, model)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn thread_cpu_time_advances_with_busy_work_and_never_exceeds_wall_time() {
        let Some(a) = thread_cpu_seconds() else {
            // No scheduler statistics here: the fallback (wall time) is used; nothing to check.
            return;
        };
        let wall = Instant::now();
        let mut x = 0u64;
        while wall.elapsed().as_millis() < 30 {
            for i in 0..1000u64 {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(i);
            }
            std::hint::black_box(x);
        }
        let b = thread_cpu_seconds().unwrap();
        let w = wall.elapsed().as_secs_f64();
        // one thread cannot use more CPU time than the wall time that passed (a little slack
        // for the two reads themselves), and busy work uses some
        assert!(b > a, "CPU time did not advance: {a} -> {b}");
        assert!(b - a <= w + 1e-3, "CPU {} s in {w} s of wall time", b - a);
    }
}
