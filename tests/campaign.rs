//! The reliability campaign of issue 14: scenes made by mutating the asset scenes (numbers set to
//! 0, negative, NaN, inf, 1e300, 5e-324, u64::MAX; lines dropped and duplicated, many times for
//! huge lists; variants swapped; files truncated; random bytes) are loaded, checked and, where
//! accepted, built and run for a bounded number of steps. Every case must end in `Ok` or a
//! positioned error: no panic, no failed allocation (the limits bound every allocation), no case
//! past its step and row budget.
//!
//! CI runs 1,000 cases; the big campaign is `PROPTEST_CASES=100000 cargo test --release --test
//! campaign -- --nocapture` (docs/limits.md).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use undertow::graph::{Graph, Recorder};
use undertow::ode::Flow;
use undertow::scene::{build::build_with, parse_with, Limits};

const SCENES: &[(&str, &str)] = &[
    (
        "spec_paper_5_1.ron",
        include_str!("../assets/scenes/spec_paper_5_1.ron"),
    ),
    (
        "paper_5_1.ron",
        include_str!("../assets/scenes/paper_5_1.ron"),
    ),
    (
        "paper_5_1_axial.ron",
        include_str!("../assets/scenes/paper_5_1_axial.ron"),
    ),
    (
        "paper_5_1_constraint.ron",
        include_str!("../assets/scenes/paper_5_1_constraint.ron"),
    ),
    (
        "paper_5_1_lms.ron",
        include_str!("../assets/scenes/paper_5_1_lms.ron"),
    ),
    (
        "paper_5_2.ron",
        include_str!("../assets/scenes/paper_5_2.ron"),
    ),
    (
        "paper_5_2_constraint.ron",
        include_str!("../assets/scenes/paper_5_2_constraint.ron"),
    ),
    (
        "paper_5_2_winch_at_to.ron",
        include_str!("../assets/scenes/paper_5_2_winch_at_to.ron"),
    ),
    (
        "body_bluerov2.ron",
        include_str!("../assets/scenes/body_bluerov2.ron"),
    ),
    (
        "body_otter.ron",
        include_str!("../assets/scenes/body_otter.ron"),
    ),
    (
        "body_supply.ron",
        include_str!("../assets/scenes/body_supply.ron"),
    ),
    (
        "tethered_rov.ron",
        include_str!("../assets/scenes/tethered_rov.ron"),
    ),
    (
        "tethered_rov_constraint.ron",
        include_str!("../assets/scenes/tethered_rov_constraint.ron"),
    ),
    (
        "vessel_cage_rov.ron",
        include_str!("../assets/scenes/vessel_cage_rov.ron"),
    ),
    (
        "vessel_cage_rov_constraint.ron",
        include_str!("../assets/scenes/vessel_cage_rov_constraint.ron"),
    ),
];

const NUMBERS: &[&str] = &[
    "0",
    "0.0",
    "-1.0",
    "-0.0",
    "NaN",
    "inf",
    "-inf",
    "1e300",
    "-1e300",
    "5e-324",
    "1e-300",
    "1e9",
    "1e7",
    "18446744073709551615",
    "4294967296",
    "100000",
    "3",
];

const VARIANTS: &[&str] = &[
    "Dopri5",
    "Rk4",
    "Implicit",
    "SymplecticEuler",
    "Fixed",
    "Piecewise",
    "Free",
    "Mount",
    "Straight",
    "Polyline",
    "Exact",
    "Axial",
    "Spring",
    "Constraint",
    "Rope",
    "Rod",
    "From",
    "To",
    "None",
    "Some",
    "Aceam",
    "LumpedMass",
    "Uniform",
    "Profile",
    "Preset",
    "Force",
    "Constant",
    "Jonswap",
    "Regular",
    "Esdirk32",
    "Esdirk43",
];

/// Steps a run of one case may take before it is stopped (the case's bound).
const STEP_BUDGET: u64 = 200;
/// Output rows a run of one case may write before it is stopped.
const ROW_BUDGET: u64 = 400;
/// Wall time after which a case's run is stopped at its next step \[s\]: a bound, not a
/// measurement (the paper scene with `solver: Implicit` takes about 0.3 s a step: its exact
/// regulator's Jacobian is dense, issue 15).
const TIME_BUDGET: f64 = 2.0;

/// Limits of the campaign: small enough that a case's allocations and each step stay small.
fn limits() -> Limits {
    Limits {
        max_output_rows: 100_000,
        max_node_rows: 1_000_000,
        max_steps: 100_000_000,
        max_wave_components: 400,
        max_elements: 400,
        max_breakpoints: 10_000,
        max_vertices: 10_000,
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Number(usize, &'static str),
    DropLine(usize),
    DupLine(usize, usize),
    Variant(usize, &'static str),
    Truncate(usize),
    Bytes(usize, Vec<u8>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        6 => (any::<usize>(), prop::sample::select(NUMBERS)).prop_map(|(i, n)| Mutation::Number(i, n)),
        2 => any::<usize>().prop_map(Mutation::DropLine),
        2 => (any::<usize>(), prop_oneof![Just(1usize), 1usize..4, Just(2000)])
            .prop_map(|(i, n)| Mutation::DupLine(i, n)),
        2 => (any::<usize>(), prop::sample::select(VARIANTS)).prop_map(|(i, v)| Mutation::Variant(i, v)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
        1 => (any::<usize>(), prop::collection::vec(any::<u8>(), 1..12)).prop_map(|(i, b)| Mutation::Bytes(i, b)),
    ]
}

/// Byte ranges of the number tokens of `s`.
fn numbers(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = (b[i].is_ascii_digit()
            || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let j0 = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_alphanumeric() || matches!(b[i], b'.' | b'-' | b'+'))
            {
                i += 1;
            }
            out.push((j0, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Byte ranges of identifiers followed by `(` (struct and variant names).
fn variants(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_uppercase() && (i == 0 || !b[i - 1].is_ascii_alphanumeric()) {
            let j0 = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            if b.get(i) == Some(&b'(') {
                out.push((j0, i));
            }
        } else {
            i += 1;
        }
    }
    out
}

fn apply(src: &str, m: &Mutation) -> String {
    let splice = |r: (usize, usize), with: &str| format!("{}{with}{}", &src[..r.0], &src[r.1..]);
    match m {
        Mutation::Number(i, n) => {
            let t = numbers(src);
            if t.is_empty() {
                return src.to_string();
            }
            splice(t[i % t.len()], n)
        }
        Mutation::Variant(i, v) => {
            let t = variants(src);
            if t.is_empty() {
                return src.to_string();
            }
            splice(t[i % t.len()], v)
        }
        Mutation::DropLine(i) | Mutation::DupLine(i, _) => {
            let mut lines: Vec<&str> = src.split_inclusive('\n').collect();
            if lines.is_empty() {
                return src.to_string();
            }
            let k = i % lines.len();
            match m {
                Mutation::DropLine(_) => {
                    lines.remove(k);
                }
                Mutation::DupLine(_, n) => {
                    let l = lines[k];
                    for _ in 0..*n {
                        lines.insert(k, l);
                    }
                }
                _ => unreachable!(),
            }
            lines.concat()
        }
        Mutation::Truncate(i) => {
            let mut k = i % (src.len() + 1);
            while !src.is_char_boundary(k) {
                k -= 1;
            }
            src[..k].to_string()
        }
        Mutation::Bytes(i, bytes) => {
            let mut v = src.as_bytes().to_vec();
            let k = i % (v.len() + 1);
            v.splice(k..k, bytes.iter().copied());
            String::from_utf8_lossy(&v).into_owned()
        }
    }
}

/// Stops a run at its step or row budget.
struct Budget {
    steps: u64,
    rows: u64,
    start: Instant,
    out_of_time: bool,
}

impl Recorder for Budget {
    fn row(&mut self, _: &mut Graph, _: f64, _: &[f64], _: &[f64]) -> Flow {
        self.rows += 1;
        if self.rows >= ROW_BUDGET {
            Flow::Stop
        } else {
            Flow::Continue
        }
    }
    fn step(&mut self, _: f64) -> Flow {
        self.steps += 1;
        self.out_of_time |= self.start.elapsed().as_secs_f64() > TIME_BUDGET;
        if self.steps >= STEP_BUDGET || self.out_of_time {
            Flow::Stop
        } else {
            Flow::Continue
        }
    }
}

#[derive(Default)]
struct Counts {
    parse_errors: AtomicU64,
    build_errors: AtomicU64,
    finished: AtomicU64,
    diverged: AtomicU64,
    stopped_at_budget: AtomicU64,
    stopped_at_time: AtomicU64,
    slowest_case_ms: AtomicU64,
}

/// One case: Ok, or the reason it broke a rule.
fn case(file: &str, text: &str, counts: &Counts) -> Result<(), TestCaseError> {
    let start = Instant::now();
    let limits = limits();
    let scene = match parse_with(text, file, &limits) {
        Ok(s) => s,
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(
                msg.lines().count() == 1,
                "a message over several lines: {msg}"
            );
            prop_assert!(!e.field.is_empty() && !e.expected.is_empty(), "{msg}");
            counts.parse_errors.fetch_add(1, Ordering::Relaxed);
            return Ok(());
        }
    };
    let mut sim = match build_with(&scene, &limits, false) {
        Ok(s) => s,
        Err(e) => {
            prop_assert!(!e.field.is_empty(), "a build error without a field: {e}");
            counts.build_errors.fetch_add(1, Ordering::Relaxed);
            return Ok(());
        }
    };
    let mut y = sim.graph.initial_state();
    let mut rec = Budget {
        steps: 0,
        rows: 0,
        start: Instant::now(),
        out_of_time: false,
    };
    let r = undertow::graph::run(&mut sim.graph, &sim.method, &sim.span, &mut y, &mut rec);
    let stats = match &r {
        Ok(s) => *s,
        Err(f) => f.stats,
    };
    prop_assert!(stats.accepted <= STEP_BUDGET, "{} steps", stats.accepted);
    prop_assert!(rec.rows <= ROW_BUDGET, "{} rows", rec.rows);
    if r.is_err() {
        counts.diverged.fetch_add(1, Ordering::Relaxed);
    } else if rec.out_of_time {
        counts.stopped_at_time.fetch_add(1, Ordering::Relaxed);
    } else if rec.steps >= STEP_BUDGET || rec.rows >= ROW_BUDGET {
        counts.stopped_at_budget.fetch_add(1, Ordering::Relaxed);
    } else {
        counts.finished.fetch_add(1, Ordering::Relaxed);
    }
    let ms = start.elapsed().as_millis() as u64;
    if ms > counts.slowest_case_ms.fetch_max(ms, Ordering::Relaxed) {
        if let Ok(dir) = std::env::var("UNDERTOW_CAMPAIGN_SLOWEST") {
            let _ = std::fs::write(dir, format!("// {file}, {ms} ms\n{text}"));
        }
    }
    Ok(())
}

#[test]
fn mutated_asset_scenes_never_panic_abort_or_run_past_their_bound() {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let counts = Counts::default();
    let strategy = (
        prop::sample::select(SCENES),
        prop::collection::vec(mutation(), 1..4),
    );
    let result = runner.run(&strategy, |((file, src), muts)| {
        let text = muts.iter().fold(src.to_string(), |t, m| apply(&t, m));
        case(file, &text, &counts)
    });
    let c = |a: &AtomicU64| a.load(Ordering::Relaxed);
    eprintln!(
        "campaign: {cases} cases: {} refused by check, {} refused by the build, {} finished, \
         {} diverged (reported), {} stopped at the {STEP_BUDGET}-step / {ROW_BUDGET}-row budget, \
         {} at the {TIME_BUDGET} s budget; slowest case {} ms",
        c(&counts.parse_errors),
        c(&counts.build_errors),
        c(&counts.finished),
        c(&counts.diverged),
        c(&counts.stopped_at_budget),
        c(&counts.stopped_at_time),
        c(&counts.slowest_case_ms),
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}
