//! Real-time pacing: 50 cycles per second of wall time on an absolute schedule, so a slow
//! cycle is made up by the next ones instead of stretching every later one; the loop never
//! sleeps while it is behind. A backlog of more than [`MAX_BACKLOG`] is dropped (as SimSpark
//! drops it, §1.5) rather than run as a burst.

use std::time::{Duration, Instant};

/// Wall time of one cycle.
pub const PERIOD: Duration = Duration::from_millis(20);
/// The most the schedule may lag behind wall time before it is reset.
pub const MAX_BACKLOG: Duration = Duration::from_millis(200);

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

    /// Moves to the next cycle's deadline.
    pub fn advance(&mut self, now: Instant) {
        let next = self.next.map_or(now, |n| n + PERIOD);
        self.next = Some(if now > next + MAX_BACKLOG { now } else { next });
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
}
