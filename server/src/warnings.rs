//! Warnings a client can cause, summarised by kind so no client (or thousand clients) can
//! fill the log.
//!
//! Every warning names a *kind* (a short static phrase such as "bad frame from an agent").
//! After a quiet spell the first [`BURST`] warnings of a kind are logged in full; while more
//! keep coming, they are counted instead, and one line per [`INTERVAL`] says how many there
//! were. A kind that stays quiet for a whole interval starts over with full lines. The first
//! occurrence is therefore always in the log, and every suppressed one is in a count:
//! [`Summary::flush`] writes the counts still pending (the server calls it every interval and
//! when it stops).
//!
//! Use it for anything one client can trigger per message or per connection:
//! `client_warn!(kind::FRAME, "agent {id} ({peer}): {e}")`.

use std::collections::HashMap;
use std::fmt;
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

/// The kinds of warning clients can cause, each summarised on its own.
pub mod kind {
    /// A frame that closes the connection: longer than `--max-frame-len`, or cut off by the
    /// close.
    pub const FRAME: &str = "bad frame from a client";
    /// A message that is not s-expressions (or not UTF-8 on the monitor port).
    pub const MALFORMED: &str = "malformed message from a client";
    /// A command that does not parse, or a trainer command that is unknown or refused.
    pub const COMMAND: &str = "command from a client ignored";
    /// A command SimSpark acts on although it is not written as the protocol says (extra
    /// arguments, a number `atof` reads, a quoted word): carried out as SimSpark does.
    pub const LENIENT: &str = "agent command read as SimSpark reads it";
    /// A command for an effector the agent does not have (yet).
    pub const NO_EFFECTOR: &str = "agent command for a missing effector";
    /// A `scene` refused.
    pub const SCENE: &str = "agent scene refused";
    /// An `init` refused.
    pub const INIT: &str = "agent init refused";
    /// A `beam` ignored.
    pub const BEAM: &str = "agent beam ignored";
    /// A joint command the robot cannot take.
    pub const JOINT: &str = "agent joint command ignored";
    /// A `say` dropped.
    pub const SAY: &str = "agent say dropped";
    /// A `pass` ignored.
    pub const PASS: &str = "agent pass ignored";
    /// The robot could not be built.
    pub const BUILD: &str = "agent robot not built";
    /// Perceptions dropped because the agent does not read them.
    pub const SEND_QUEUE: &str = "agent send queue full";
    /// An agent silent past the sync timeout, disconnected.
    pub const SYNC_TIMEOUT: &str = "agent sync timeout";
    /// A trainer command that could not be carried out (no such robot, bad time, ...).
    pub const TRAINER: &str = "trainer command not carried out";
    /// Monitor updates skipped because the monitor does not read them.
    pub const MONITOR_QUEUE: &str = "monitor send queue full";
    /// A connection that could not be accepted (out of descriptors and the like).
    pub const ACCEPT: &str = "accept failed";
}

/// Full lines per kind after a quiet spell.
pub const BURST: u32 = 5;
/// How often a count of suppressed warnings is written while a kind keeps coming, and how
/// long a kind must be quiet before it is logged in full again.
pub const INTERVAL: Duration = Duration::from_secs(10);

/// One kind's state.
#[derive(Debug, Clone, Copy)]
struct Kind {
    /// Full lines left before counting starts.
    full_left: u32,
    /// Warnings counted, not shown, since `since`.
    suppressed: u64,
    /// Start of the current counting interval.
    since: Instant,
    /// The last warning of this kind.
    last: Instant,
}

/// Rate-limited warnings keyed by kind (one per process: [`global`]; tests make their own).
#[derive(Debug)]
pub struct Summary {
    kinds: Mutex<HashMap<&'static str, Kind>>,
    burst: u32,
    interval: Duration,
}

/// What [`Summary::note`] decided for one warning.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Log it in full; `last_full` on the last full line before counting starts.
    Full {
        /// No more full lines of this kind until it has been quiet for an interval.
        last_full: bool,
    },
    /// Counted, not logged.
    Counted,
}

/// A count to write: `count` warnings of `kind` not shown over `seconds`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pending {
    /// The kind.
    pub kind: &'static str,
    /// Warnings not shown.
    pub count: u64,
    /// Over how many seconds.
    pub seconds: f64,
}

impl fmt::Display for Pending {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} more like this in the last {:.0} s (not shown one by one)",
            self.kind, self.count, self.seconds
        )
    }
}

impl Summary {
    /// A summary with its own burst size and interval.
    pub fn new(burst: u32, interval: Duration) -> Summary {
        Summary {
            kinds: Mutex::new(HashMap::new()),
            burst: burst.max(1),
            interval,
        }
    }

    fn kinds(&self) -> std::sync::MutexGuard<'_, HashMap<&'static str, Kind>> {
        // A panic while holding the lock cannot leave the counts inconsistent.
        self.kinds.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Decides about one warning of `kind` at `now`; a count that fell due is returned to be
    /// written first.
    pub fn note(&self, kind: &'static str, now: Instant) -> (Verdict, Option<Pending>) {
        let mut kinds = self.kinds();
        let k = kinds.entry(kind).or_insert(Kind {
            full_left: self.burst,
            suppressed: 0,
            since: now,
            last: now,
        });
        let mut due = None;
        if now.duration_since(k.since) >= self.interval {
            due = take_pending(kind, k, now);
        }
        if now.duration_since(k.last) >= self.interval {
            k.full_left = self.burst;
        }
        k.last = now;
        let verdict = if k.full_left > 0 {
            k.full_left -= 1;
            if k.full_left == 0 {
                k.since = now;
            }
            Verdict::Full {
                last_full: k.full_left == 0,
            }
        } else {
            k.suppressed += 1;
            Verdict::Counted
        };
        (verdict, due)
    }

    /// The counts due at `now` (every kind whose interval has passed), or all pending counts
    /// if `all` (at shutdown).
    pub fn take_due(&self, now: Instant, all: bool) -> Vec<Pending> {
        let mut kinds = self.kinds();
        let mut out: Vec<Pending> = kinds
            .iter_mut()
            .filter(|(_, k)| all || now.duration_since(k.since) >= self.interval)
            .filter_map(|(kind, k)| take_pending(kind, k, now))
            .collect();
        out.sort_by_key(|p| p.kind);
        out
    }

    /// The note on the last full line of a kind before its warnings are counted.
    pub fn counting_note(&self, kind: &'static str) -> String {
        format!(
            "[more of this kind ({kind}) are counted, a line every {:.0} s]",
            self.interval.as_secs_f64()
        )
    }

    /// Logs the counts due now (`all`: every pending count, e.g. when the server stops).
    pub fn flush(&self, all: bool) {
        for p in self.take_due(Instant::now(), all) {
            tracing::warn!("{p}");
        }
    }
}

/// The pending count of `k`, starting a new interval at `now`; `None` if nothing was
/// suppressed.
fn take_pending(kind: &'static str, k: &mut Kind, now: Instant) -> Option<Pending> {
    let count = std::mem::take(&mut k.suppressed);
    let seconds = now.duration_since(k.since).as_secs_f64();
    k.since = now;
    (count > 0).then_some(Pending {
        kind,
        count,
        seconds,
    })
}

/// The process's summary of client warnings ([`BURST`], [`INTERVAL`]).
pub fn global() -> &'static Summary {
    static GLOBAL: OnceLock<Summary> = OnceLock::new();
    GLOBAL.get_or_init(|| Summary::new(BURST, INTERVAL))
}

/// Writes the counts due every [`INTERVAL`] until the runtime stops (spawn it on the
/// server's runtime), so the count of a flood that stopped is not held back.
pub async fn flush_every_interval() {
    let mut tick = tokio::time::interval(INTERVAL);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    loop {
        tick.tick().await;
        global().flush(false);
    }
}

/// Logs a warning a client caused, summarised by kind ([`global`]), under the caller's
/// module as its target: `client_warn!(kind::FRAME, "agent {id}: {e}")`.
#[macro_export]
macro_rules! client_warn {
    ($kind:expr, $($arg:tt)+) => {{
        let summary = $crate::warnings::global();
        let (verdict, due) = summary.note($kind, ::std::time::Instant::now());
        if let Some(pending) = due {
            ::tracing::warn!("{pending}");
        }
        match verdict {
            $crate::warnings::Verdict::Full { last_full: false } => ::tracing::warn!($($arg)+),
            $crate::warnings::Verdict::Full { last_full: true } => ::tracing::warn!(
                "{} {}",
                format_args!($($arg)+),
                summary.counting_note($kind)
            ),
            $crate::warnings::Verdict::Counted => {}
        }
    }};
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flood_is_shown_in_full_then_counted_once_per_interval() {
        let s = Summary::new(3, Duration::from_secs(10));
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        let mut full = 0;
        let mut counts = Vec::new();
        // 1,000 warnings over 25 s, one every 25 ms.
        for i in 0..1000 {
            let (v, due) = s.note("k", at(25 * i));
            if matches!(v, Verdict::Full { .. }) {
                full += 1;
            }
            counts.extend(due);
        }
        counts.extend(s.take_due(at(25_000), true));
        assert_eq!(full, 3, "the first three in full");
        // Counts at 10 s and 20 s while it goes on, the rest at the end.
        assert_eq!(counts.len(), 3, "{counts:?}");
        let total: u64 = counts.iter().map(|p| p.count).sum();
        assert_eq!(total + full, 1000, "every warning shown or counted");
        assert!(counts.iter().all(|p| p.kind == "k"));
    }

    #[test]
    fn kinds_are_apart_and_a_quiet_kind_starts_over() {
        let s = Summary::new(2, Duration::from_secs(10));
        let t0 = Instant::now();
        for _ in 0..5 {
            s.note("a", t0);
        }
        // Another kind is not held back by the first one's flood.
        assert_eq!(s.note("b", t0).0, Verdict::Full { last_full: false });
        // Quiet for an interval: full again, after the pending count of the flood.
        let later = t0 + Duration::from_secs(11);
        let (v, due) = s.note("a", later);
        assert_eq!(v, Verdict::Full { last_full: false });
        assert_eq!(due.map(|p| p.count), Some(3));
        assert!(s.take_due(later, true).is_empty(), "nothing left to count");
    }
}
