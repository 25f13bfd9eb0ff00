//! A winch at one end of a tether: the released length as a function of time, with the drum's
//! rate limited in acceleration, and the consecutive coiling of links (paper section 4.5,
//! eq. 7).

/// One interval of constant commanded pay-out rate; a scene file writes
/// `(from: .., until: .., rate: ..)`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct WinchSegment {
    /// Start \[s\].
    pub from: f64,
    /// End \[s\], > `from`.
    pub until: f64,
    /// Commanded pay-out rate [m/s]: positive releases tether, negative hauls it in.
    pub rate: f64,
}

/// Which end of the tether the drum is at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum WinchEnd {
    /// At the `from` port (the paper's root).
    #[default]
    From,
    /// At the `to` port (needs a `to` port, not a free end).
    To,
}

/// One interval of the drum's motion: from `t` the rate is `rate + accel (t' - t)` until the
/// next phase starts. Within a phase the rate keeps one sign, so the released length is
/// monotonic there.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Phase {
    /// start \[s\]
    t: f64,
    /// length paid out since the start of the schedule \[m\] (negative: hauled in)
    paid: f64,
    /// rate at `t` [m/s]
    rate: f64,
    /// acceleration over the phase [m/s^2]
    accel: f64,
}

impl Phase {
    fn paid_at(&self, t: f64) -> f64 {
        let dt = t - self.t;
        if self.rate == 0.0 && self.accel == 0.0 {
            self.paid
        } else {
            self.paid + dt * (self.rate + 0.5 * self.accel * dt)
        }
    }
}

/// A winch schedule. The drum follows the commanded rate of each segment (0 between and after
/// the segments); with `max_accel` the actual rate moves towards the command at that
/// acceleration (a rate limiter: a trapezoidal speed profile whose ramps start at the switch
/// instants), without it the rate switches instantly.
#[derive(Debug, Clone, PartialEq)]
pub struct Winch {
    at: WinchEnd,
    segments: Vec<WinchSegment>,
    max_accel: Option<f64>,
    initial: Option<f64>,
    /// Given length of the drum link \[fraction of l_link\] at which its element is coiled
    /// (hauling in) or released (paying out); 0: eq. 7.
    coil_floor: f64,
    phases: Vec<Phase>,
    /// The phases of the segments alone (before any command).
    scheduled: Vec<Phase>,
    /// Commanded rates in time order, each with the index of the first phase it made.
    commands: Vec<Command>,
}

/// A pay-out rate commanded at `t` (see [`Winch::command`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Command {
    t: f64,
    rate: f64,
    first_phase: usize,
}

impl Winch {
    /// A winch at `at` following `segments` (increasing in time, non-overlapping; validated by
    /// the scene), its rate changing by at most `max_accel` [m/s^2] per second (`None`: no
    /// limit).
    pub fn new(at: WinchEnd, segments: Vec<WinchSegment>, max_accel: Option<f64>) -> Self {
        let phases = phases(&segments, Self::limit(max_accel));
        Self {
            at,
            segments,
            max_accel,
            initial: None,
            coil_floor: 0.0,
            scheduled: phases.clone(),
            phases,
            commands: Vec::new(),
        }
    }

    fn limit(max_accel: Option<f64>) -> Option<f64> {
        max_accel.filter(|a| *a > 0.0 && a.is_finite())
    }

    /// Commands the pay-out rate `rate` [m/s] (positive pays out) from `t` \[s\] on, replacing
    /// the segments and every command at or after `t`: the drum's rate moves from its rate at
    /// `t` towards `rate` at `max_accel` (instantly without a limit) and holds it. The phases
    /// are a function of the commands alone, so that commanding again at `t` what was in force
    /// there (a restored snapshot) rebuilds them bit for bit. Keeps the drum's length and rate
    /// continuous; the caller keeps the command within the drum's speed and length limits.
    pub fn command(&mut self, t: f64, rate: f64) {
        let keep = self.commands.partition_point(|c| c.t < t);
        if keep < self.commands.len() {
            self.commands.truncate(keep);
            match self.commands.last().copied() {
                Some(c) => {
                    self.phases.truncate(c.first_phase);
                    self.extend(c.t, c.rate);
                }
                None => {
                    self.phases.clear();
                    self.phases.extend_from_slice(&self.scheduled);
                }
            }
        }
        let in_force = self.commands.last().map(|c| c.rate);
        if in_force == Some(rate) {
            return;
        }
        let first_phase = self.phases.partition_point(|p| p.t < t);
        self.phases.truncate(first_phase);
        self.extend(t, rate);
        self.commands.push(Command {
            t,
            rate,
            first_phase,
        });
    }

    /// Forgets every command: the drum follows its segments again.
    pub fn clear_commands(&mut self) {
        self.commands.clear();
        self.phases.clear();
        self.phases.extend_from_slice(&self.scheduled);
    }

    /// The rate commanded last [m/s], if any.
    pub fn commanded(&self) -> Option<f64> {
        self.commands.last().map(|c| c.rate)
    }

    /// Appends the phases from `t` under the command `rate`, from the drum's length and rate at
    /// `t` of the phases kept.
    fn extend(&mut self, t: f64, rate: f64) {
        let (paid, r0) = match self.phases.last() {
            Some(p) => (p.paid_at(t), p.rate + p.accel * (t - p.t)),
            None => (0.0, 0.0),
        };
        let accel = Self::limit(self.max_accel);
        ramp(
            &mut self.phases,
            (t, paid, r0, rate),
            &[(f64::INFINITY, rate)],
            accel,
        );
    }

    /// The same winch with `length` \[m\] released at the start (the rest of the tether coiled on
    /// the drum); without it the tether starts fully released.
    pub fn with_initial_length(mut self, length: f64) -> Self {
        self.initial = Some(length);
        self
    }

    /// The same winch coiling each element when its drum link's given length falls to
    /// `floor` l_link (`floor` in [0, 1); hauling in) and releasing it at that length (paying
    /// out), instead of at zero (eq. 7, `floor` = 0): see [`Coiling::with_floor`].
    pub fn with_coil_floor(mut self, floor: f64) -> Self {
        self.coil_floor = floor;
        self
    }

    /// The drum link's shortest given length \[fraction of l_link\] (0: eq. 7).
    pub fn coil_floor(&self) -> f64 {
        self.coil_floor
    }

    /// The released length \[m\] at the start, if not the whole tether.
    pub fn initial_length(&self) -> Option<f64> {
        self.initial
    }

    /// Which end the drum is at.
    pub fn at(&self) -> WinchEnd {
        self.at
    }

    /// The commanded segments.
    pub fn segments(&self) -> &[WinchSegment] {
        &self.segments
    }

    /// The acceleration limit [m/s^2], if any.
    pub fn max_accel(&self) -> Option<f64> {
        self.max_accel
    }

    /// The phase in force at `t` (the first one before the schedule starts).
    fn phase(&self, t: f64) -> Option<&Phase> {
        let i = self.phases.partition_point(|p| p.t <= t);
        if i == 0 {
            None
        } else {
            Some(&self.phases[i - 1])
        }
    }

    /// Released length L_r(t) \[m\] given the released length `l0` \[m\] before the schedule
    /// starts (exact: the integral of a piecewise-linear rate).
    pub fn paid_out(&self, l0: f64, t: f64) -> f64 {
        self.phase(t).map_or(l0, |p| l0 + p.paid_at(t))
    }

    /// Pay-out rate dL_r/dt [m/s] at `t` (phases are closed on the left, so that at a switch
    /// instant the rate of the step that starts there is returned).
    pub fn rate(&self, t: f64) -> f64 {
        self.phase(t).map_or(0.0, |p| p.rate + p.accel * (t - p.t))
    }

    /// Pay-out acceleration d^2L_r/dt^2 [m/s^2] at `t`.
    pub fn accel(&self, t: f64) -> f64 {
        self.phase(t).map_or(0.0, |p| p.accel)
    }

    /// Smallest and largest released length \[m\] over [0, `until`] for a tether released at
    /// `l0` \[m\] at the start, with the instants \[s\] where they are reached.
    pub fn extremes(&self, l0: f64, until: f64) -> ((f64, f64), (f64, f64)) {
        let mut lo = (l0, 0.0);
        let mut hi = (l0, 0.0);
        let ends = self.phases.iter().map(|p| p.t).chain([until]);
        for t in ends.filter(|t| *t >= 0.0 && *t <= until) {
            let l = self.paid_out(l0, t);
            if l < lo.0 {
                lo = (l, t);
            }
            if l > hi.0 {
                hi = (l, t);
            }
        }
        (lo, hi)
    }

    /// The instants where the drum's acceleration jumps, and those where a link is wholly
    /// coiled or starts to be released (the coiled length, plus the coil floor's
    /// `coil_floor` `link`, crosses a multiple of `link` \[m\]),
    /// with `coiled0` \[m\] coiled at the start of the schedule, on a tether `full` \[m\]
    /// long. A commanded rate held for ever (the last phase after [`Winch::command`]) gives
    /// its crossings until the tether is wholly released (paying out) or wholly coiled
    /// (hauling in): at most one per link.
    pub fn breakpoints(&self, link: f64, coiled0: f64, full: f64) -> Vec<f64> {
        // with a coil floor the crossings are those of the coiled length plus the floor
        let floor = self.coil_floor * link;
        let (coiled0, full) = (coiled0 + floor, full + floor);
        let mut out = Vec::new();
        for (j, p) in self.phases.iter().enumerate() {
            // the first phase starts the schedule (the run's start or the first segment's)
            if j > 0 {
                out.push(p.t);
            }
            if p.rate == 0.0 && p.accel == 0.0 {
                continue;
            }
            // coiled length c(t) = coiled0 - paid(t), monotonic over the phase
            let c0 = coiled0 - p.paid;
            let c1 = match self.phases.get(j + 1) {
                Some(next) => coiled0 - next.paid,
                // held for ever at a constant rate: paying out down to nothing coiled (the
                // crossing at 0 included), hauling in up to the whole tether
                None if p.accel == 0.0 && p.rate > 0.0 && c0 > 0.0 => -0.5 * link,
                None if p.accel == 0.0 && p.rate < 0.0 && c0 < full => full,
                None => break,
            };
            let (lo, hi) = if c0 < c1 { (c0, c1) } else { (c1, c0) };
            let sign = if c1 > c0 { -1.0 } else { 1.0 }; // sign of the rate over the phase
            let mut k = (lo / link).floor() + 1.0;
            while k * link < hi {
                // paid(t) = coiled0 - k link: solve rate tau + accel tau^2 / 2 = delta
                // without cancellation (the root with the rate's sign)
                let delta = coiled0 - k * link - p.paid;
                let disc = (p.rate * p.rate + 2.0 * p.accel * delta).max(0.0);
                let den = p.rate + sign * disc.sqrt();
                if den != 0.0 {
                    out.push(p.t + 2.0 * delta / den);
                }
                k += 1.0;
            }
        }
        out.retain(|t| t.is_finite());
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }
}

/// The drum's phases: the commanded rate is each segment's inside it and 0 elsewhere; the rate
/// follows it at `accel` (instantly when `None`). A phase ends where the command changes, where
/// the rate reaches the command, and where the rate passes through zero.
fn phases(segments: &[WinchSegment], accel: Option<f64>) -> Vec<Phase> {
    let mut events: Vec<(f64, f64)> = Vec::with_capacity(2 * segments.len() + 1);
    for s in segments {
        events.push((s.from, s.rate));
        events.push((s.until, 0.0));
    }
    events.push((f64::INFINITY, 0.0));
    let Some(&(t0, _)) = events.first().filter(|e| e.0.is_finite()) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    ramp(&mut out, (t0.min(0.0), 0.0, 0.0, 0.0), &events, accel);
    out
}

/// Appends to `out` the phases from `start` = (t \[s\], paid \[m\], rate [m/s], command
/// [m/s]) through `events` (instant \[s\], the command from then on), the last at infinity.
fn ramp(
    out: &mut Vec<Phase>,
    start: (f64, f64, f64, f64),
    events: &[(f64, f64)],
    accel: Option<f64>,
) {
    let (mut t, mut paid, mut rate, mut cmd) = start;
    out.push(Phase {
        t,
        paid,
        rate,
        accel: 0.0,
    });
    let push = |out: &mut Vec<Phase>, p: Phase| {
        // a phase of no length is replaced by the one that starts at the same instant
        match out.last_mut() {
            Some(last) if last.t >= p.t => *last = p,
            _ => out.push(p),
        }
    };
    for &(te, next_cmd) in events {
        // advance from t to te under the command `cmd`
        while t < te {
            match accel {
                Some(a) if rate != cmd => {
                    let acc = a * (cmd - rate).signum();
                    let t_reach = t + (cmd - rate).abs() / a;
                    // decelerating: the phase ends where the rate passes through zero
                    let t_zero = if rate * acc < 0.0 {
                        t + rate.abs() / a
                    } else {
                        f64::INFINITY
                    };
                    let t_end = t_reach.min(t_zero).min(te);
                    push(
                        out,
                        Phase {
                            t,
                            paid,
                            rate,
                            accel: acc,
                        },
                    );
                    let dt = t_end - t;
                    paid += dt * (rate + 0.5 * acc * dt);
                    rate = if t_end == t_reach {
                        cmd
                    } else if t_end == t_zero {
                        0.0
                    } else {
                        rate + acc * dt
                    };
                    t = t_end;
                }
                _ => {
                    rate = cmd;
                    push(
                        out,
                        Phase {
                            t,
                            paid,
                            rate,
                            accel: 0.0,
                        },
                    );
                    if te.is_infinite() {
                        return;
                    }
                    paid += rate * (te - t);
                    t = te;
                }
            }
        }
        cmd = next_cmd;
    }
}

/// The given lengths of eq. (7) at one instant: links `0..first` are wholly coiled, link
/// `first` is partly released with given length `partial`, the rest have the full link length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coiling {
    /// q_r: index of the first link that is (partly) released. Elements 1..=q_r are coiled.
    pub first: usize,
    /// Given length of link q_r \[m\], in (0, l_link].
    pub partial: f64,
}

impl Coiling {
    /// Eq. (7): from the full length, the released length and the link length \[m\]. `max_first`
    /// keeps at least one element released.
    pub fn at(full: f64, released: f64, link: f64, max_first: usize) -> Self {
        Self::with_floor(full, released, link, max_first, 0.0)
    }

    /// As [`Coiling::at`], but element q_r is coiled when the given length of its link falls
    /// to `floor` \[m\] (in [0, `link`)) instead of to nothing, and released again at that
    /// length: q_r = floor((L_coiled + floor) / l_link), so that the drum link's given length
    /// lies in (floor, link + floor] (floor = 0: eq. 7, bit for bit).
    pub fn with_floor(full: f64, released: f64, link: f64, max_first: usize, floor: f64) -> Self {
        let coiled = (full - released).max(0.0);
        let mut first = ((coiled + floor) / link).floor() as usize;
        if first > max_first {
            first = max_first;
        }
        let partial = (link * (first as f64 + 1.0) - coiled).clamp(0.0, link + floor);
        Self { first, partial }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn segments(list: &[(f64, f64, f64)]) -> Vec<WinchSegment> {
        list.iter()
            .map(|&(from, until, rate)| WinchSegment { from, until, rate })
            .collect()
    }

    fn paper_winch() -> Winch {
        Winch::new(
            WinchEnd::From,
            segments(&[(10.0, 35.0, -0.5), (45.0, 70.0, 0.5)]),
            None,
        )
    }

    #[test]
    fn released_length_integrates_the_rate_exactly() {
        let w = paper_winch();
        assert_eq!(w.paid_out(100.0, 5.0), 100.0);
        assert_eq!(w.paid_out(100.0, 35.0), 87.5);
        assert_eq!(w.paid_out(100.0, 40.0), 87.5);
        assert_eq!(w.paid_out(100.0, 70.0), 100.0);
        assert!((w.paid_out(100.0, 20.0) - 95.0).abs() < 1e-12);
        assert_eq!(w.rate(10.0), -0.5);
        assert_eq!(w.rate(35.0), 0.0);
    }

    #[test]
    fn a_commanded_rate_keeps_length_and_rate_continuous_and_ramps_at_max_accel() {
        let mut w = Winch::new(WinchEnd::From, segments(&[(0.0, 10.0, 0.5)]), Some(0.25));
        // on the schedule at t = 4 s: ramped to 0.5 m/s by 2 s, 0.5 m then 1 m paid out
        let (l4, r4) = (w.paid_out(10.0, 4.0), w.rate(4.0));
        assert!((l4 - 11.5).abs() < 1e-12 && r4 == 0.5, "{l4} {r4}");
        w.command(4.0, -0.5);
        assert_eq!(w.paid_out(10.0, 4.0), l4);
        assert_eq!(w.rate(4.0), r4);
        // reverses at 0.25 m/s^2: through zero at 6 s, -0.5 m/s at 8 s, then held
        assert!(w.rate(6.0).abs() < 1e-12);
        assert!((w.rate(8.0) + 0.5).abs() < 1e-12);
        assert!(
            (w.rate(20.0) + 0.5).abs() < 1e-12,
            "the schedule's end no longer applies"
        );
        // 4-6 s: +0.5 m; 6-8 s: -0.5 m; 8-20 s: -6 m
        assert!((w.paid_out(10.0, 20.0) - (l4 - 6.0)).abs() < 1e-12);
        // commanding again at 4 s what is in force is a no-op; an earlier command drops it
        let before = w.clone();
        w.command(4.0, -0.5);
        assert_eq!(w, before);
        w.command(2.0, 0.0);
        assert_eq!(w.commanded(), Some(0.0));
        assert!((w.rate(12.0)).abs() < 1e-12);
    }

    #[test]
    fn coiling_follows_eq_7() {
        let link = 100.0 / 102.0;
        let c = Coiling::at(100.0, 100.0, link, 100);
        assert_eq!((c.first, c.partial), (0, link));
        let c = Coiling::at(100.0, 100.0 - 1.5 * link, link, 100);
        assert_eq!(c.first, 1);
        assert!((c.partial - 0.5 * link).abs() < 1e-12);
    }

    #[test]
    fn a_coil_floor_keeps_the_drum_link_above_it_and_zero_is_eq_7() {
        let link = 0.01;
        let floor = 0.5 * link;
        for j in 0..=4000 {
            let coiled = j as f64 * 2.5e-5 + 1e-7;
            let released = 100.0 - coiled;
            let eq7 = Coiling::at(100.0, released, link, 10_000);
            assert_eq!(
                eq7,
                Coiling::with_floor(100.0, released, link, 10_000, 0.0),
                "floor 0 is eq. 7 bit for bit"
            );
            let c = Coiling::with_floor(100.0, released, link, 10_000, floor);
            assert!(
                c.partial > floor - 1e-12 && c.partial <= link + floor + 1e-12,
                "coiled {coiled}: drum link {} outside ({floor}, {}]",
                c.partial,
                link + floor
            );
            // the same released length: the drum link and the whole links after it
            let whole = |c: Coiling| (10_000 - c.first) as f64 * link;
            assert!((c.partial + whole(c) - (eq7.partial + whole(eq7))).abs() < 1e-9);
            // one element more coiled exactly while eq. 7's link is shorter than the floor
            let early = u64::from(eq7.partial < floor);
            assert_eq!(c.first as u64, eq7.first as u64 + early, "coiled {coiled}");
        }
    }

    #[test]
    fn breakpoints_with_a_coil_floor_fall_where_the_drum_link_reaches_it() {
        let link = 100.0 / 102.0;
        let floor = 0.5 * link;
        let w = paper_winch().with_coil_floor(0.5);
        assert_eq!(w.coil_floor(), 0.5);
        let b = w.breakpoints(link, 0.0, 100.0);
        let mut crossings = 0;
        for &t in &b {
            let coiled = 100.0 - w.paid_out(100.0, t);
            let k = (coiled + floor) / link;
            if (k - k.round()).abs() < 1e-9 {
                crossings += 1;
                // the drum link is at its floor there, on one side, and a whole link longer on
                // the other
                let c = Coiling::with_floor(100.0, 100.0 - coiled, link, 100, floor);
                assert!(
                    (c.partial - floor).abs() < 1e-9 || (c.partial - link - floor).abs() < 1e-9,
                    "t = {t}: {}",
                    c.partial
                );
            }
        }
        // 12.5 m hauled in is 12.75 links, 13.25 with the floor: 13 crossings each way, one
        // more than eq. 7's 12
        assert_eq!(b.len(), 4 + crossings);
        assert_eq!(crossings, 2 * 13, "{b:?}");
    }

    #[test]
    fn breakpoints_fall_where_a_link_is_wholly_coiled() {
        let link = 100.0 / 102.0;
        let w = paper_winch();
        let b = w.breakpoints(link, 0.0, 100.0);
        // 12.5 m hauled in: 12 whole links plus the 4 switch instants
        assert_eq!(b.len(), 4 + 2 * 12);
        for &t in &b {
            if t > 10.0 && t < 35.0 {
                let coiled = 100.0 - w.paid_out(100.0, t);
                let k = coiled / link;
                assert!((k - k.round()).abs() < 1e-9, "t={t} k={k}");
            }
        }
    }

    #[test]
    fn commanded_rates_give_the_scheduled_breakpoints_and_a_held_rate_stops_at_the_drum() {
        let link = 100.0 / 102.0;
        let scheduled = paper_winch().breakpoints(link, 0.0, 100.0);
        let mut w = Winch::new(WinchEnd::From, Vec::new(), None);
        for (t, rate) in [(10.0, -0.5), (35.0, 0.0), (45.0, 0.5), (70.0, 0.0)] {
            w.command(t, rate);
        }
        // the first command's instant starts the commanded phases (a simulator's breakpoint
        // already: the input changes there)
        let after: Vec<f64> = scheduled.iter().copied().filter(|&t| t > 10.0).collect();
        assert_eq!(w.breakpoints(link, 0.0, 100.0), after);
        // hauling in for ever: a crossing per link until the whole tether is coiled
        // (k link < 100 m for k = 1..=101)
        let mut held = Winch::new(WinchEnd::From, Vec::new(), None);
        held.command(10.0, -0.5);
        let b = held.breakpoints(link, 0.0, 100.0);
        assert_eq!(b.len(), 101);
        assert!(
            (b[100] - (10.0 + 101.0 * link / 0.5)).abs() < 1e-9,
            "{}",
            b[100]
        );
        // paying out from 5 m coiled: crossings down to nothing coiled, the one at 0 included
        let mut out = Winch::new(WinchEnd::From, Vec::new(), None).with_initial_length(95.0);
        out.command(2.0, 0.25);
        let b = out.breakpoints(link, 5.0, 100.0);
        assert_eq!(b.len(), 6, "{b:?}");
        assert!((b[5] - 22.0).abs() < 1e-12, "{b:?}");
        for &t in &b {
            let k = (100.0 - out.paid_out(95.0, t)) / link;
            assert!((k - k.round()).abs() < 1e-9, "t = {t}: {k} links coiled");
        }
    }

    /// Simpson's rule over [0, t] on a grid that resolves every phase.
    fn integral_of_rate(w: &Winch, t: f64) -> f64 {
        let n = 200_000;
        let h = t / n as f64;
        let mut sum = w.rate(0.0) + w.rate(t);
        for i in 1..n {
            sum += w.rate(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * h / 3.0
    }

    #[test]
    fn ramped_rate_stays_within_max_accel_and_reaches_the_command() {
        // a direct reversal (in at 0.5 m/s, then out at 0.5 m/s with no pause) and a short
        // segment the ramp cannot complete
        let w = Winch::new(
            WinchEnd::From,
            segments(&[(10.0, 35.0, -0.5), (35.0, 60.0, 0.5), (64.0, 64.5, -1.0)]),
            Some(0.2),
        );
        let dt = 1e-3;
        let mut worst: f64 = 0.0;
        for i in 0..80_000 {
            let t = i as f64 * dt;
            worst = worst.max((w.rate(t + dt) - w.rate(t)).abs() / dt);
        }
        assert!(worst <= 0.2 * (1.0 + 1e-9), "largest |dr/dt| = {worst}");
        assert_eq!(w.rate(5.0), 0.0);
        assert!(
            (w.rate(10.0 + 2.5 + 1e-6) + 0.5).abs() < 1e-12,
            "reached -0.5 after 2.5 s"
        );
        assert!((w.rate(11.25) + 0.25).abs() < 1e-12);
        assert!(
            (w.rate(35.0 + 5.0 + 1e-6) - 0.5).abs() < 1e-12,
            "reversed in 5 s"
        );
        // down to 0 by 62.5 s; the short segment: 0.5 s of ramp from 0 towards -1 reaches -0.1,
        // then back to 0
        assert!((w.rate(61.0) - 0.3).abs() < 1e-12);
        assert_eq!(w.rate(63.0), 0.0);
        assert!((w.rate(64.5) + 0.1).abs() < 1e-12);
        assert_eq!(w.rate(65.1), 0.0);
        assert!(w.accel(36.0) == 0.2 && w.accel(20.0) == 0.0 && w.accel(10.5) == -0.2);
    }

    #[test]
    fn ramped_released_length_integrates_the_rate_exactly() {
        let w = Winch::new(
            WinchEnd::From,
            segments(&[(10.0, 35.0, -0.5), (35.0, 60.0, 0.5), (64.0, 64.5, -1.0)]),
            Some(0.2),
        );
        for t in [
            5.0, 11.0, 12.5, 20.0, 35.0, 37.5, 40.0, 60.0, 62.3, 64.3, 64.5, 70.0,
        ] {
            let exact = w.paid_out(100.0, t) - 100.0;
            let quad = integral_of_rate(&w, t);
            // Simpson's error in a panel holding a kink of the rate: ~ h^2 x 0.2 m/s^2 = 2e-8 m
            assert!((exact - quad).abs() < 1e-7, "t={t}: {exact} against {quad}");
        }
        // the ramps of one segment cancel: it pays out rate x duration in the end
        let one = Winch::new(WinchEnd::From, segments(&[(10.0, 35.0, -0.5)]), Some(0.2));
        assert!((one.paid_out(100.0, 40.0) - 87.5).abs() < 1e-12);
        // but lags the instant schedule by rate^2 / (2 a) while it runs
        let lag = one.paid_out(100.0, 20.0) - paper_winch().paid_out(100.0, 20.0);
        assert!((lag - 0.25 / 0.4).abs() < 1e-12, "lag {lag}");
    }

    #[test]
    fn ramped_breakpoints_fall_where_a_link_is_wholly_coiled() {
        let link = 100.0 / 102.0;
        let w = Winch::new(
            WinchEnd::From,
            segments(&[(10.0, 35.0, -0.5), (35.0, 60.0, 0.5)]),
            Some(0.2),
        );
        let b = w.breakpoints(link, 0.0, 100.0);
        let mut crossings = 0;
        for &t in &b {
            let k = (100.0 - w.paid_out(100.0, t)) / link;
            if (k - k.round()).abs() < 1e-9 && k.round() > 0.0 {
                crossings += 1;
            }
        }
        // hauled in 12.5 m by 37.5 s (12 whole links coiled); paid out 11.25 m by 62.5 s
        // (1.25 m stay coiled: 11 links released again)
        let ((low, t_low), _) = w.extremes(100.0, 100.0);
        assert!(
            (100.0 - low - 12.5).abs() < 1e-9 && t_low == 37.5,
            "{low} at {t_low}"
        );
        assert!((w.paid_out(100.0, 100.0) - 98.75).abs() < 1e-9);
        assert_eq!(crossings, 12 + 11, "{b:?}");
    }
}
