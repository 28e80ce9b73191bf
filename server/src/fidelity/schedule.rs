//! When SimSpark applied each trainer message, derived from the recording, and so when the
//! replay hands it to Spark-RS.
//!
//! Cycles are numbered by the perception that first shows their step: cycle `c` steps the
//! world into the state of the file's perception `c` (1-based). Under SimSpark's timing an
//! agent command sent after perception `j` runs in cycle `j + 2`, on both servers.
//!
//! SimSpark reads the monitor port right after the `(syn)` it waited for, and only in every
//! second cycle; a trainer message takes effect at the first such read after it was sent, so
//! one sent after perception `k` runs in cycle `k + 2` or `k + 3`, whichever has the read
//! parity. The parity differs between SimSpark starts and is read off the recording:
//!
//! 1. the monitor messages, once game time runs: SimSpark sends them in its read cycles, and
//!    a message timed `t` goes out in the cycle after the perception timed `t` (the state it
//!    shows is that perception's, plus whatever the read just applied);
//! 2. failing that, the cycle whose perception first shows a `(playMode ...)` it was sent;
//! 3. failing both, parity 0, with a warning.
//!
//! A message SimSpark read later than that (the recordings have two: its socket had not
//! delivered it by the read) is found from what it did: a `move`/`pos` or a `ball (pos ...)`
//! not shown by the monitor message of its cycle but by the one two cycles later, or a play
//! mode that appears two cycles late. Such a message goes to Spark-RS two cycles later too.
//!
//! Spark-RS applies trainer commands in the cycle collecting when they arrive; the replay
//! sends a message right before the agent command of its cycle (the one sent after
//! perception `c - 2`) and waits for the server's acknowledgement (`(ack ID)`) before that
//! command, so both land in the same cycle.

use spark_protocol::PlayMode;
use spark_protocol::trainer::{TrainerCommand, parse_commands};
use tracing::warn;

use super::recording::Recording;
use super::track::MonitorSample;

/// How far from a trainer's placement the monitor message two cycles later may show the
/// torso or ball and still show that placement, m: SimSpark re-sends a transform only once
/// it moved more than 5 mm, so what it shows is up to that old, plus a margin.
const PLACED_SEEN: f64 = 6e-3;
/// How far a torso placed in the air falls in those two cycles: from rest, two steps of
/// 0.02 s fall g·dt²·(1 + 2), m.
const TWO_CYCLES_FALL: f64 = 9.81 * 0.02 * 0.02 * 3.0;

/// How the read parity was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PhaseSource {
    /// From the game time of the monitor messages.
    MonitorTime,
    /// From the perception that first shows a trainer's play mode.
    PlayMode,
    /// Nothing in the file tells: parity 0 assumed.
    Assumed,
}

/// Trainer messages sent together (after the same perception) and when they run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainerGroup {
    /// Perceptions before them in the file.
    pub after: usize,
    /// The messages, in order.
    pub messages: Vec<String>,
    /// The cycle the read rule gives.
    pub expected: usize,
    /// The cycle SimSpark applied them in (`expected`, or two later).
    pub cycle: usize,
}

/// The trainer side of a replay.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// Parity of SimSpark's monitor reads (cycle % 2).
    pub parity: usize,
    /// How it was found.
    pub source: PhaseSource,
    /// Every trainer message, grouped.
    pub groups: Vec<TrainerGroup>,
    /// The cycle each of SimSpark's monitor messages was sent in (same order as the file's
    /// `M` lines); `None` where it cannot be told.
    pub monitor_cycles: Vec<Option<usize>>,
}

impl Schedule {
    /// Derives the schedule of `rec`; `monitor` are its `M` lines taken in.
    pub fn derive(rec: &Recording, monitor: &[MonitorSample]) -> Schedule {
        let monitor_cycles = monitor_cycles(rec, monitor);
        let anchor = monitor_cycles.iter().flatten().next().copied();
        let groups = group(rec);
        let (parity, source) = match anchor {
            Some(c) => (c % 2, PhaseSource::MonitorTime),
            None => match play_mode_parity(rec, &groups) {
                Some(p) => (p, PhaseSource::PlayMode),
                None => {
                    if !groups.is_empty() {
                        warn!(
                            "{}: nothing tells when SimSpark read the monitor port; assuming even cycles",
                            rec.name
                        );
                    }
                    (0, PhaseSource::Assumed)
                }
            },
        };
        let mut schedule = Schedule {
            parity,
            source,
            groups,
            monitor_cycles,
        };
        for i in 0..schedule.groups.len() {
            let g = &schedule.groups[i];
            let expected = first_read(g.after + 2, parity);
            let on_time = schedule.seen(rec, monitor, g, expected);
            let later = schedule.seen(rec, monitor, g, expected + 2);
            tracing::debug!(
                "{}: trainer group after P#{}: cycle {expected} shows it: {on_time:?}, {} shows it: {later:?}",
                rec.name,
                g.after,
                expected + 2
            );
            let late = on_time == Some(false) && later == Some(true);
            let g = &mut schedule.groups[i];
            g.expected = expected;
            g.cycle = if late { expected + 2 } else { expected };
        }
        schedule
    }

    /// The trainer messages to send right before the agent command sent after perception
    /// `j`, in order.
    pub fn before_command(&self, j: usize) -> impl Iterator<Item = &str> {
        self.groups
            .iter()
            .filter(move |g| g.cycle == j + 2)
            .flat_map(|g| g.messages.iter().map(String::as_str))
    }

    /// The groups SimSpark applied later than the read rule says.
    pub fn late(&self) -> impl Iterator<Item = &TrainerGroup> {
        self.groups.iter().filter(|g| g.cycle != g.expected)
    }

    /// Whether `group` took effect in `cycle`: `None` when nothing in it can be seen. A
    /// monitor message shows the state before its own cycle's read, so a placement in
    /// `cycle` shows in the message of `cycle + 2`, two steps later.
    fn seen(
        &self,
        rec: &Recording,
        monitor: &[MonitorSample],
        group: &TrainerGroup,
        cycle: usize,
    ) -> Option<bool> {
        let sample = self
            .monitor_cycles
            .iter()
            .position(|c| *c == Some(cycle + 2))
            .and_then(|i| monitor.get(i));
        let mut verdict = None;
        for command in group
            .messages
            .iter()
            .filter_map(|m| parse_commands(m).ok())
            .flatten()
            .flatten()
        {
            let one = match command {
                TrainerCommand::Agent(a) => {
                    let target = a.move_to.map(|m| m.pos).or(a.pos);
                    match (a.target.both(), target, sample) {
                        (Some((team, unum)), Some(p), Some(s)) => {
                            s.torso(team, unum).map(|t| placed(t, p, TWO_CYCLES_FALL))
                        }
                        _ => None,
                    }
                }
                TrainerCommand::Ball { pos: Some(p), .. } => {
                    sample.and_then(|s| s.ball).map(|b| placed(b, p, 0.0))
                }
                TrainerCommand::PlayMode(mode) => Some(
                    play_mode(rec, cycle) == Some(mode)
                        && play_mode(rec, cycle.saturating_sub(1)) != Some(mode),
                ),
                _ => None,
            };
            verdict = match (verdict, one) {
                (Some(false), _) | (_, Some(false)) => Some(false),
                (v, None) => v,
                (_, Some(true)) => Some(true),
            };
        }
        verdict
    }
}

/// The first cycle from `from` on with the read parity.
fn first_read(from: usize, parity: usize) -> usize {
    if from % 2 == parity { from } else { from + 1 }
}

/// Whether `shown` is where something placed at `target` can be two cycles later, having
/// fallen up to `fall`.
fn placed(shown: [f64; 3], target: [f64; 3], fall: f64) -> bool {
    let dz = shown[2] - target[2];
    (shown[0] - target[0]).abs() <= PLACED_SEEN
        && (shown[1] - target[1]).abs() <= PLACED_SEEN
        && dz <= PLACED_SEEN
        && dz >= -(fall + PLACED_SEEN)
}

/// The play mode of the file's perception `cycle` (1-based).
fn play_mode(rec: &Recording, cycle: usize) -> Option<PlayMode> {
    rec.perceptions
        .get(cycle.checked_sub(1)?)?
        .game_state()?
        .play_mode
}

/// Consecutive trainer messages after the same perception.
fn group(rec: &Recording) -> Vec<TrainerGroup> {
    let mut groups: Vec<TrainerGroup> = Vec::new();
    for t in &rec.trainer {
        match groups.last_mut() {
            Some(g) if g.after == t.after => g.messages.push(t.text.clone()),
            _ => groups.push(TrainerGroup {
                after: t.after,
                messages: vec![t.text.clone()],
                expected: 0,
                cycle: 0,
            }),
        }
    }
    groups
}

/// The cycle each monitor message was sent in: the cycle after the perception with the same
/// game time, for messages once time runs; counted back two cycles a message from the first
/// of those for the ones before.
fn monitor_cycles(rec: &Recording, monitor: &[MonitorSample]) -> Vec<Option<usize>> {
    let by_time = |t: f64| {
        rec.perceptions.iter().position(|p| {
            p.game_state()
                .and_then(|g| g.time)
                .is_some_and(|pt| (pt - t).abs() < 1e-6)
        })
    };
    let mut cycles: Vec<Option<usize>> = monitor
        .iter()
        .map(|s| {
            s.time
                .filter(|t| *t > 0.0)
                .and_then(by_time)
                .map(|index| index + 2)
        })
        .collect();
    if let Some(first) = cycles.iter().position(Option::is_some)
        && let Some(c0) = cycles[first]
    {
        for i in (0..first).rev() {
            cycles[i] = (c0 + 2 * i).checked_sub(2 * first);
        }
        // After it, a message whose time names no perception (the last ones can show a
        // state after the recording's end) follows the one before it.
        for i in first + 1..cycles.len() {
            if cycles[i].is_none() {
                cycles[i] = cycles[i - 1].map(|c| c + 2);
            }
        }
    }
    cycles
}

/// Read parity from the first play-mode message whose effect shows in the perceptions.
fn play_mode_parity(rec: &Recording, groups: &[TrainerGroup]) -> Option<usize> {
    groups.iter().find_map(|g| {
        let mode = g
            .messages
            .iter()
            .filter_map(|m| parse_commands(m).ok())
            .flatten()
            .flatten()
            .find_map(|c| match c {
                TrainerCommand::PlayMode(m) => Some(m),
                _ => None,
            })?;
        (g.after + 2..=g.after + 3)
            .find(|&c| play_mode(rec, c) == Some(mode) && play_mode(rec, c - 1) != Some(mode))
            .map(|c| c % 2)
    })
}
