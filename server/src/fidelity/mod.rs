//! `spark-server fidelity FILE... [-- FLAGS]`: replays recordings of the shared format
//! (`shared/reference/trajectories/*.txt`, recorded from the real SimSpark) against this
//! binary started as a real server, and reports per file how far Spark-RS's answers are from
//! SimSpark's, with the targets ([`targets`]).
//!
//! The server under test runs in sync mode with SimSpark's timing ([`SERVER_FLAGS`], then
//! the flags after `--`). The replay sends each agent command after as many perceptions as
//! preceded it in the file, connects the trainer where the recording connected it and
//! delivers each trainer message in the cycle SimSpark applied it ([`Schedule`]); a scripted
//! recording (one that starts at the first perception after a fixed preamble) gets that
//! preamble first. Then the `metrics` module compares the two perception streams and the
//! ground truth: SimSpark's from the recording's monitor messages, Spark-RS's from
//! `--ground-truth` and its monitor stream.

mod metrics;
mod recording;
mod replay;
pub mod report;
mod schedule;
pub mod targets;
mod track;

use std::path::{Path, PathBuf};

use clap::Args;
use spark_protocol::agent::Perception;
use tracing::{info, warn};

pub use recording::{Preamble, Recording, Start};
pub use replay::SERVER_FLAGS;
pub use schedule::{PhaseSource, Schedule};

use metrics::{CYCLES_PER_S, FEET, STANDING_CYCLES, Track};
use replay::Replayed;
use report::{
    Alignment, Ball, FileReport, Kind, LateGroup, Loads, Pair, Report, Strikes, Torso,
    TrainerTiming, Travel, Window,
};
use track::{MonitorReader, MonitorSample, Taken};

/// `spark-server fidelity` options.
#[derive(Debug, Clone, Args)]
pub struct FidelityArgs {
    /// Recordings of the shared format (shared/reference/trajectories/*.txt).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Print the report as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Flags for the server under test, after `--` (e.g. `-- --spawn standing`).
    #[arg(last = true, value_name = "SERVER FLAGS")]
    pub server_args: Vec<String>,
}

/// Why a file could not be replayed.
#[derive(Debug, thiserror::Error)]
pub enum FidelityError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a recording of the shared format.
    #[error("{file}:{line}: {why}")]
    Format {
        /// The file.
        file: String,
        /// The line (0: the file as a whole).
        line: usize,
        /// What is wrong.
        why: String,
    },
    /// The server under test did not start.
    #[error("{0}")]
    Server(#[from] crate::child::ChildError),
    /// A connection to it failed.
    #[error("{what} connection: {source}")]
    Io {
        /// Which connection.
        what: &'static str,
        /// Why.
        source: std::io::Error,
    },
    /// It answered something unexpected (or nothing).
    #[error("{0}")]
    Protocol(String),
    /// The report could not be written as JSON.
    #[error("cannot write the report as JSON: {0}")]
    Json(#[from] serde_json::Error),
}

impl FidelityError {
    fn io(what: &'static str, source: std::io::Error) -> FidelityError {
        FidelityError::Io { what, source }
    }
}

/// Replays every file and reports; stops at the first file that cannot be replayed.
pub fn run(args: &FidelityArgs) -> Result<Report, FidelityError> {
    let mut files = Vec::new();
    for (i, path) in args.files.iter().enumerate() {
        info!(
            "fidelity: {} ({} of {})",
            path.display(),
            i + 1,
            args.files.len()
        );
        files.push(analyse(path, &args.server_args)?);
    }
    Ok(Report { files })
}

/// Replays one recording and compares.
pub fn analyse(path: &Path, server_args: &[String]) -> Result<FileReport, FidelityError> {
    let rec = Recording::read(path)?;
    let simspark_monitor = take_all(&rec);
    let schedule = Schedule::derive(&rec, &simspark_monitor);
    for g in schedule.late() {
        info!(
            "{}: the trainer messages after perception {} took effect in cycle {}, a read after {}",
            rec.name, g.after, g.cycle, g.expected
        );
    }
    let replayed = {
        let server = replay::start(server_args)?;
        replay::replay(&server, &rec, &schedule)?
    };
    let spawned = {
        let server = replay::start(server_args)?;
        replay::spawned(&server, rec.robot_type())?
    };
    let mut report = compare(
        &rec,
        &schedule,
        &simspark_monitor,
        &replayed,
        &spawned,
        server_args,
    );
    report.targets = targets::evaluate(&report);
    Ok(report)
}

/// SimSpark's monitor messages taken in, one sample each (an empty one where a message
/// does not parse or fit, so the indices stay those of the file).
fn take_all(rec: &Recording) -> Vec<MonitorSample> {
    let mut reader = MonitorReader::new();
    let mut complained = false;
    rec.monitor
        .iter()
        .map(|m| match reader.take(m.text.as_bytes()) {
            Ok(Taken::Sample(s)) => s,
            Ok(Taken::Ack(_)) => MonitorSample::default(),
            Err(e) => {
                if !complained {
                    warn!(
                        "{}: a recorded monitor message is unreadable: {e}",
                        rec.name
                    );
                    complained = true;
                }
                MonitorSample::default()
            }
        })
        .collect()
}

/// The ground-truth tracks of SimSpark: each monitor message shows the state of the
/// perception before its cycle.
fn simspark_tracks(schedule: &Schedule, monitor: &[MonitorSample]) -> (Track, Track) {
    let (mut torso, mut ball) = (Vec::new(), Vec::new());
    for (cycle, s) in schedule.monitor_cycles.iter().zip(monitor) {
        let Some(index) = cycle.and_then(|c| c.checked_sub(2)) else {
            continue;
        };
        torso.extend(s.first_torso().map(|p| (index, p)));
        ball.extend(s.ball.map(|p| (index, p)));
    }
    (Track(torso), Track(ball))
}

/// Spark-RS's: the torso from `--ground-truth`, the ball from its monitor messages, each
/// placed at the perception with the same game time (once it runs).
fn spark_tracks(replayed: &Replayed) -> (Track, Track) {
    let ps = &replayed.perceptions;
    let torso = ps
        .iter()
        .enumerate()
        .filter_map(|(i, p)| Some((i, p.ground_truth()?.position)))
        .collect();
    let cycle_of = |t: f64| (t / crate::sim::CYCLE).round() as i64;
    let by_time: std::collections::BTreeMap<i64, usize> = ps
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            let t = p.game_state()?.time?;
            (t > 0.0).then(|| (cycle_of(t), i))
        })
        .collect();
    let ball = replayed
        .monitor
        .iter()
        .filter_map(|s| {
            let i = by_time.get(&cycle_of(s.time.filter(|t| *t > 0.0)?))?;
            Some((*i, s.ball?))
        })
        .collect();
    (Track(torso), Track(ball))
}

fn feet(p: &Perception) -> [f64; 2] {
    FEET.map(|f| metrics::load(p, f))
}

/// Every figure of the report but the targets.
fn compare(
    rec: &Recording,
    schedule: &Schedule,
    simspark_monitor: &[MonitorSample],
    replayed: &Replayed,
    spawned: &Perception,
    server_args: &[String],
) -> FileReport {
    let (reference, ours) = (&rec.perceptions, &replayed.perceptions);
    let n = reference.len();
    let start = metrics::motion_start(rec);
    let (ss_torso, ss_ball) = simspark_tracks(schedule, simspark_monitor);
    let (rs_torso, rs_ball) = spark_tracks(replayed);

    let mut windows = Vec::new();
    let mut window = |name: &str, from: usize, to: usize| {
        let end = to.min(n);
        windows.push(Window {
            name: name.to_owned(),
            first: from + 1,
            last: end,
            complete: to <= n && from < end,
            joints: metrics::joints(ours, reference, from..end, 0),
            sensors: metrics::sensors(ours, reference, from..end),
        });
    };
    if let Some(w) = start {
        window("standing", w.saturating_sub(STANDING_CYCLES), w);
        for s in [1, 2, 5] {
            window(&format!("motion {s} s"), w, w + s * CYCLES_PER_S);
        }
    }
    window("whole run", 0, n);

    let shift = |s| metrics::joints(ours, reference, 0..n, s).worst_deg;
    let alignment = Alignment {
        early_deg: shift(-1),
        aligned_deg: shift(0),
        late_deg: shift(1),
    };
    let standing = start.map(|w| w.saturating_sub(STANDING_CYCLES)..w);
    let fall_from = standing.as_ref().map_or(0, |r| r.start);
    let falls = Pair {
        simspark: ss_torso.fall(fall_from),
        spark: rs_torso.fall(fall_from),
    };
    let since_start = |i: usize| (i as f64 - start.unwrap_or(0) as f64) * crate::sim::CYCLE;
    // The motion's reference pose: the last state before its first step.
    let travel_x = |track: &Track, seconds: usize| {
        let w = start?.checked_sub(1)?;
        Some(track.at(w + seconds * CYCLES_PER_S)?[0] - track.at(w)?[0])
    };
    let travel = if start.is_some() {
        [2, 5, 10]
            .into_iter()
            .map(|s| Travel {
                seconds: s as f64,
                simspark: travel_x(&ss_torso, s),
                spark: travel_x(&rs_torso, s),
            })
            .collect()
    } else {
        Vec::new()
    };
    let strikes = start.map(|w| {
        let to = |fall: Option<usize>| (w + 5 * CYCLES_PER_S).min(fall.unwrap_or(n)).min(n);
        Strikes {
            simspark: metrics::strikes(reference, w..to(falls.simspark).max(w)),
            spark: metrics::strikes(ours, w..to(falls.spark).max(w)),
        }
    });
    // The ball is part of the report where the trainer placed it or it moved.
    let placed = rec.trainer.iter().any(|t| t.text.contains("(ball"));
    let rolled = match (ss_ball.0.first(), ss_ball.last()) {
        (Some((_, a)), Some(b)) => (a[0] - b[0]).hypot(a[1] - b[1]) > 0.1,
        _ => false,
    };
    let ball = (placed || rolled).then(|| {
        let moved = |track: &Track, end: Option<[f64; 3]>| {
            let from = match start {
                Some(w) => track.at(w.saturating_sub(1))?,
                None => track.0.first()?.1,
            };
            Some(end?[0] - from[0])
        };
        let rs_end = replayed.monitor.last().and_then(|s| s.ball);
        Ball {
            end: Pair {
                simspark: ss_ball.last(),
                spark: rs_end,
            },
            travel_x: Pair {
                simspark: moved(&ss_ball, ss_ball.last()),
                spark: moved(&rs_ball, rs_end),
            },
        }
    });
    let kind = match (&rec.start, start) {
        (Start::Settled(_), _) => Kind::Scripted,
        (_, None) => Kind::Still,
        _ if ball
            .and_then(|b| b.travel_x.simspark)
            .is_some_and(|x| x.abs() >= 1.0) =>
        {
            Kind::Kick
        }
        _ if travel
            .iter()
            .filter_map(|t| t.simspark)
            .any(|x| x.abs() >= 1.0) =>
        {
            Kind::Walk
        }
        _ => Kind::Motion,
    };
    FileReport {
        file: rec.name.clone(),
        robot_type: rec.robot_type(),
        kind,
        perceptions: n,
        server_flags: server_args.to_vec(),
        trainer: TrainerTiming {
            parity: schedule.parity,
            source: schedule.source,
            groups: schedule.groups.len(),
            late: schedule
                .late()
                .map(|g| LateGroup {
                    after: g.after,
                    expected: g.expected,
                    cycle: g.cycle,
                })
                .collect(),
        },
        motion_start: start.map(|w| w + 1),
        first_differences: metrics::first_differences(ours, reference)
            .into_iter()
            .map(|(reading, i, what)| report::Difference {
                reading: reading.to_owned(),
                perception: i + 1,
                what,
            })
            .collect(),
        windows,
        alignment,
        spawn_loads: Loads {
            simspark: matches!(rec.start, Start::Settled(_)).then(|| feet(&reference[0])),
            spark: Some(feet(spawned)),
        },
        standing_loads: standing.map(|r| Loads {
            simspark: Some(metrics::mean_loads(reference, r.clone())),
            spark: Some(metrics::mean_loads(ours, r)),
        }),
        heel_strikes: strikes,
        torso: Torso {
            simspark_tracked: !ss_torso.is_empty(),
            travel,
            fall_s: Pair {
                simspark: falls.simspark.map(since_start),
                spark: falls.spark.map(since_start),
            },
        },
        final_tilt: Pair {
            simspark: metrics::final_tilt(reference),
            spark: metrics::final_tilt(ours),
        },
        ball,
        targets: Vec::new(),
    }
}
