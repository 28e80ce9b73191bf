//! Real-time pacing: 50 cycles per second of wall time on an absolute schedule, so a slow
//! cycle is made up by the next ones instead of stretching every later one; the loop never
//! sleeps while it is behind. A backlog of more than [`MAX_BACKLOG`] is dropped (as SimSpark
//! drops it, §1.5) rather than run as a burst.
//!
//! [`Lateness`] keeps how late each cycle started against its deadline (wall clock, after
//! the wait) in a fixed histogram: recording a cycle is an index and an add, no allocation.

use std::time::{Duration, Instant};

/// Wall time of one cycle.
pub const PERIOD: Duration = Duration::from_millis(20);
/// The most the schedule may lag behind wall time before it is reset.
pub const MAX_BACKLOG: Duration = Duration::from_millis(200);
/// How long before a deadline the loop stops sleeping and spins: a timed wake-up on the
/// development machine (a 2-core VM under load) comes 0.1-0.2 ms late at the median and
/// about 0.5 ms late at the 99th percentile, a spin starts the cycle within microseconds.
/// Costs up to this much CPU per cycle (5 % of a core at 50 cycles/s).
pub const SPIN: Duration = Duration::from_millis(1);

/// What the loop should do about the current deadline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wait {
    /// The deadline has come: start the cycle.
    Go,
    /// Within [`SPIN`] of the deadline: spin.
    Spin,
    /// Sleep until this instant ([`SPIN`] before the deadline), then ask again.
    Sleep(Instant),
}

/// The schedule of cycle deadlines.
#[derive(Debug, Default)]
pub struct Pacer {
    next: Option<Instant>,
}

impl Pacer {
    /// A stopped schedule.
    pub fn new() -> Self {
        Pacer { next: None }
    }

    /// When the current cycle may start; the first cycle after a (re)start may start now.
    pub fn deadline(&mut self, now: Instant) -> Instant {
        *self.next.get_or_insert(now)
    }

    /// Whether the cycle may start at `now`, the loop should spin, or sleep first.
    pub fn wait(&mut self, now: Instant) -> Wait {
        let d = self.deadline(now);
        if now >= d {
            Wait::Go
        } else if now + SPIN >= d {
            Wait::Spin
        } else {
            Wait::Sleep(d - SPIN)
        }
    }

    /// Moves to the next cycle's deadline; returns how late the cycle starting `now` is
    /// against the deadline it waited for (zero for the first cycle of a schedule).
    pub fn advance(&mut self, now: Instant) -> Duration {
        let late = self
            .next
            .map_or(Duration::ZERO, |d| now.saturating_duration_since(d));
        let next = self.next.map_or(now, |n| n + PERIOD);
        self.next = Some(if now > next + MAX_BACKLOG { now } else { next });
        late
    }
}

/// Width of the fine buckets, µs.
const FINE_US: u64 = 10;
/// Fine buckets cover 0 to 5 ms.
const FINE: usize = 500;
/// Width of the coarse buckets above 5 ms, µs.
const COARSE_US: u64 = 1000;
/// Coarse buckets cover 5 ms to 250 ms; the last bucket holds everything later.
const COARSE: usize = 245;
const BUCKETS: usize = FINE + COARSE + 1;
/// The lateness from which an overrun counts in [`Lateness::late_overruns`].
const OVERRUN_LATE: Duration = Duration::from_millis(2);

/// How late cycles started: a histogram of 10 µs buckets up to 5 ms and 1 ms buckets up to
/// 250 ms (then one overflow bucket), plus the exact maximum and how many cycles overran
/// (found their deadline already past when the loop came to wait, so the lateness was the
/// previous cycle's work, not a late wake-up).
#[derive(Clone, PartialEq, Eq)]
pub struct Lateness {
    counts: [u32; BUCKETS],
    total: u64,
    max: Duration,
    overruns: u64,
    late_overruns: u64,
}

impl Default for Lateness {
    fn default() -> Self {
        Lateness {
            counts: [0; BUCKETS],
            total: 0,
            max: Duration::ZERO,
            overruns: 0,
            late_overruns: 0,
        }
    }
}

impl std::fmt::Debug for Lateness {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Lateness")
            .field("cycles", &self.total)
            .field("p50", &self.percentile(0.5))
            .field("p99", &self.percentile(0.99))
            .field("max", &self.max)
            .field("overruns", &self.overruns)
            .finish()
    }
}

/// The bucket of a lateness of `us` microseconds.
fn bucket(us: u64) -> usize {
    let fine_end = FINE as u64 * FINE_US;
    if us < fine_end {
        (us / FINE_US) as usize
    } else {
        (FINE + ((us - fine_end) / COARSE_US) as usize).min(BUCKETS - 1)
    }
}

/// The lower and upper bounds of bucket `b`, µs (the overflow bucket's upper bound is
/// unbounded: `u64::MAX`).
fn bounds(b: usize) -> (u64, u64) {
    let fine_end = FINE as u64 * FINE_US;
    if b < FINE {
        (b as u64 * FINE_US, (b as u64 + 1) * FINE_US)
    } else if b < BUCKETS - 1 {
        let lo = fine_end + (b - FINE) as u64 * COARSE_US;
        (lo, lo + COARSE_US)
    } else {
        (fine_end + COARSE as u64 * COARSE_US, u64::MAX)
    }
}

impl Lateness {
    /// No cycles recorded.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records one cycle that started `late` after its deadline; `overran` if the deadline
    /// had passed before the loop came to wait for it.
    pub fn record(&mut self, late: Duration, overran: bool) {
        let us = u64::try_from(late.as_micros()).unwrap_or(u64::MAX);
        let b = bucket(us);
        self.counts[b] = self.counts[b].saturating_add(1);
        self.total += 1;
        self.max = self.max.max(late);
        if overran {
            self.overruns += 1;
            if late >= OVERRUN_LATE {
                self.late_overruns += 1;
            }
        }
    }

    /// Cycles whose deadline had passed before the loop came to wait (work overran).
    pub fn overruns(&self) -> u64 {
        self.overruns
    }

    /// Overrun cycles that started 2 ms late or more: of [`Lateness::at_least`] 2 ms, these
    /// are the work's fault, the rest a late wake-up.
    pub fn late_overruns(&self) -> u64 {
        self.late_overruns
    }

    /// Cycles recorded.
    pub fn cycles(&self) -> u64 {
        self.total
    }

    /// The latest start recorded (zero if none).
    pub fn max(&self) -> Duration {
        self.max
    }

    /// The lateness at or below which a fraction `q` (0-1, clamped) of the cycles started:
    /// the upper bound of the bucket holding the `ceil(q · cycles)`-th smallest sample (at
    /// least the first), never above [`Lateness::max`] (which the overflow bucket gives);
    /// zero if nothing was recorded.
    pub fn percentile(&self, q: f64) -> Duration {
        if self.total == 0 {
            return Duration::ZERO;
        }
        let q = if q.is_nan() { 1.0 } else { q.clamp(0.0, 1.0) };
        // The rank (1-based) of the sample asked for; at least the first.
        let rank = ((q * self.total as f64).ceil() as u64).clamp(1, self.total);
        let mut seen = 0u64;
        for (b, &c) in self.counts.iter().enumerate() {
            seen += u64::from(c);
            if seen >= rank {
                let (_, hi) = bounds(b);
                return if hi == u64::MAX {
                    self.max
                } else {
                    Duration::from_micros(hi).min(self.max)
                };
            }
        }
        self.max
    }

    /// Cycles that started at least `threshold` late (exact when `threshold` is a multiple
    /// of 10 µs below 5 ms or of 1 ms up to 250 ms; otherwise counted from the bucket holding
    /// it on).
    pub fn at_least(&self, threshold: Duration) -> u64 {
        let us = u64::try_from(threshold.as_micros()).unwrap_or(u64::MAX);
        let from = bucket(us);
        self.counts[from..].iter().map(|&c| u64::from(c)).sum()
    }
}

/// The phases of a cycle's work timed by [`Phases`], in order.
pub const PHASE_NAMES: [&str; 5] = ["apply", "step", "referee", "sense", "feed"];

/// Wall time of each phase of the cycle's work (real-time mode): sum and maximum per phase,
/// in the order of [`PHASE_NAMES`].
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Phases {
    /// Summed over the cycles recorded.
    pub total: [Duration; 5],
    /// The longest one.
    pub max: [Duration; 5],
    /// Cycles recorded.
    pub cycles: u64,
}

impl Phases {
    /// Records one cycle from the instants at the start of each phase and the end of the last.
    pub fn record(&mut self, marks: &[Instant; 6]) {
        for (i, w) in marks.windows(2).enumerate() {
            let d = w[1].saturating_duration_since(w[0]);
            self.total[i] += d;
            self.max[i] = self.max[i].max(d);
        }
        self.cycles += 1;
    }

    /// Mean wall time of phase `i` (zero if none recorded or out of range).
    pub fn mean(&self, i: usize) -> Duration {
        match (self.total.get(i), u32::try_from(self.cycles)) {
            (Some(t), Ok(n)) if n > 0 => *t / n,
            _ => Duration::ZERO,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absolute_schedule_with_bounded_backlog() {
        let t0 = Instant::now();
        let mut p = Pacer::new();
        assert_eq!(p.deadline(t0), t0);
        p.advance(t0);
        assert_eq!(p.deadline(t0), t0 + PERIOD);
        // A late cycle does not push the schedule: the next deadline is still on the grid.
        p.advance(t0 + Duration::from_millis(35));
        assert_eq!(p.deadline(t0), t0 + 2 * PERIOD);
        // Far behind: the schedule restarts at now.
        let late = t0 + Duration::from_secs(2);
        p.advance(late);
        assert_eq!(p.deadline(late), late);
    }

    #[test]
    fn phases_sum_and_max() {
        let t0 = Instant::now();
        let ms = Duration::from_millis;
        let mut p = Phases::default();
        let at = |v: [u64; 6]| v.map(|m| t0 + ms(m));
        p.record(&at([0, 1, 5, 5, 7, 8]));
        p.record(&at([0, 3, 6, 6, 7, 8]));
        assert_eq!(p.cycles, 2);
        assert_eq!(p.max, [ms(3), ms(4), ms(0), ms(2), ms(1)]);
        assert_eq!(p.mean(0), ms(2));
        assert_eq!(p.mean(1), Duration::from_micros(3_500));
        assert_eq!(p.mean(9), Duration::ZERO);
        assert_eq!(Phases::default().mean(0), Duration::ZERO);
    }

    #[test]
    fn sleep_then_spin_then_go() {
        let t0 = Instant::now();
        let mut p = Pacer::new();
        assert_eq!(p.wait(t0), Wait::Go);
        p.advance(t0);
        let d = t0 + PERIOD;
        assert_eq!(p.wait(t0), Wait::Sleep(d - SPIN));
        assert_eq!(
            p.wait(d - SPIN - Duration::from_micros(1)),
            Wait::Sleep(d - SPIN)
        );
        assert_eq!(p.wait(d - SPIN), Wait::Spin);
        assert_eq!(p.wait(d - Duration::from_micros(1)), Wait::Spin);
        assert_eq!(p.wait(d), Wait::Go);
        assert_eq!(p.wait(d + PERIOD), Wait::Go);
    }

    #[test]
    fn advance_reports_lateness_against_the_deadline_waited_for() {
        let t0 = Instant::now();
        let mut p = Pacer::new();
        p.deadline(t0);
        assert_eq!(
            p.advance(t0 + Duration::from_micros(300)),
            Duration::from_micros(300)
        );
        // The next deadline is t0 + 20 ms; starting early (impossible in the loop) is 0 late.
        assert_eq!(p.advance(t0 + Duration::from_millis(5)), Duration::ZERO);
        assert_eq!(p.deadline(t0), t0 + 2 * PERIOD);
        assert_eq!(
            p.advance(t0 + 2 * PERIOD + Duration::from_millis(3)),
            Duration::from_millis(3)
        );
        // A fresh schedule's first cycle is on time.
        assert_eq!(Pacer::new().advance(t0), Duration::ZERO);
    }

    #[test]
    fn bucket_bounds_cover_every_lateness() {
        for us in [
            0,
            9,
            10,
            4_999,
            5_000,
            5_999,
            6_000,
            249_999,
            250_000,
            u64::MAX,
        ] {
            let (lo, hi) = bounds(bucket(us));
            assert!(
                lo <= us && us < hi || hi == u64::MAX,
                "{us} in [{lo}, {hi})"
            );
        }
        assert_eq!(bucket(u64::MAX), BUCKETS - 1);
    }

    #[test]
    fn percentiles_of_a_known_distribution() {
        let mut l = Lateness::new();
        assert_eq!(l.percentile(0.99), Duration::ZERO);
        assert_eq!(l.max(), Duration::ZERO);
        // 1,000 cycles: 980 at 42 µs, 15 at 1.5 ms, 4 at 2.5 ms, one at 30 ms.
        let us = |n| Duration::from_micros(n);
        for _ in 0..980 {
            l.record(us(42), false);
        }
        for _ in 0..15 {
            l.record(us(1_500), false);
        }
        for _ in 0..4 {
            l.record(us(2_500), true);
        }
        l.record(Duration::from_millis(30), false);
        assert_eq!(l.cycles(), 1_000);
        // Bucket upper bounds: 42 µs is in [40, 50).
        assert_eq!(l.percentile(0.5), us(50));
        assert_eq!(l.percentile(0.98), us(50));
        assert_eq!(l.percentile(0.981), us(1_510));
        assert_eq!(l.percentile(0.99), us(1_510));
        assert_eq!(l.percentile(0.996), us(2_510));
        assert_eq!(l.percentile(0.999), us(2_510));
        // The top is the exact maximum, not the bucket bound.
        assert_eq!(l.percentile(1.0), Duration::from_millis(30));
        assert_eq!(l.max(), Duration::from_millis(30));
        assert_eq!(l.percentile(0.0), us(50));
        assert_eq!(l.percentile(f64::NAN), Duration::from_millis(30));
        assert_eq!(l.at_least(Duration::from_millis(2)), 5);
        assert_eq!(l.at_least(Duration::from_millis(1)), 20);
        assert_eq!(l.at_least(Duration::ZERO), 1_000);
        assert_eq!(l.at_least(Duration::from_secs(1)), 0);
        // The 2.5 ms cycles overran; the 30 ms one woke late.
        assert_eq!((l.overruns(), l.late_overruns()), (4, 4));
    }

    #[test]
    fn lateness_beyond_the_histogram_is_counted_and_kept_as_max() {
        let mut l = Lateness::new();
        l.record(Duration::from_secs(3), true);
        l.record(Duration::MAX, false);
        assert_eq!(l.cycles(), 2);
        assert_eq!(l.max(), Duration::MAX);
        assert_eq!(l.percentile(0.5), Duration::MAX);
        assert_eq!(l.at_least(Duration::from_secs(1)), 2);
        assert_eq!((l.overruns(), l.late_overruns()), (1, 1));
    }
}
