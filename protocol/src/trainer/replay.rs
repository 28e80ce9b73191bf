//! Replay commands: what a monitor sends to `spark-server replay` on port 3200 to steer the
//! playback of a recorded game log (pause, play, speed, step, seek), in the trainer
//! commands' syntax.
//!
//! | command | effect |
//! |---|---|
//! | `(pause)` | stop advancing |
//! | `(play)` | advance again, one log line per log step divided by the speed |
//! | `(speed X)` | play X times real speed (X > 0) |
//! | `(step)`, `(step N)` | move N lines (default 1; negative goes back) and pause |
//! | `(seek T)` | jump to log time T s (the line at T / step), keep playing or pausing |
//! | `(seekTime T)` | jump to the first line whose game time has reached T s |
//! | `(reqfullstate)` | resend the current moment as a full state |
//! | `(killsim)` | stop the replay server |
//! | `(init)`, `(getAck)` | ignored, as the live server does |
//!
//! Like [`super::parse_commands`], each top-level predicate gives its own `Result`, and a
//! name this module does not know is kept as [`ReplayCommand::Unknown`] to be logged.

use std::fmt;

use crate::decode;
use crate::error::ParseError;
use crate::monitor::util::{integer, no_args, number};
use crate::sexp::{Document, Expr, Sexp};

use super::parse::out_of_range;

/// Largest step accepted in one `(step N)`, in lines either way.
pub const MAX_STEP_LINES: i64 = 1_000_000;

/// One replay command.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ReplayCommand {
    /// `(pause)`.
    Pause,
    /// `(play)`.
    Play,
    /// `(speed X)`, X > 0 and finite.
    Speed(f64),
    /// `(step [N])`: lines to move (positive forward).
    Step(i64),
    /// `(seek T)`: log time in seconds, T ≥ 0.
    Seek(f64),
    /// `(seekTime T)`: game time in seconds, T ≥ 0.
    SeekGameTime(f64),
    /// `(reqfullstate)`.
    RequestFullState,
    /// `(killsim)`.
    KillSim,
    /// `(init)` or `(getAck)`: accepted and ignored.
    Ignored,
    /// A command replay does not know (trainer commands that change a live game, say).
    Unknown(Sexp),
}

impl fmt::Display for ReplayCommand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReplayCommand::Pause => f.write_str("(pause)"),
            ReplayCommand::Play => f.write_str("(play)"),
            ReplayCommand::Speed(x) => write!(f, "(speed {x})"),
            ReplayCommand::Step(n) => write!(f, "(step {n})"),
            ReplayCommand::Seek(t) => write!(f, "(seek {t})"),
            ReplayCommand::SeekGameTime(t) => write!(f, "(seekTime {t})"),
            ReplayCommand::RequestFullState => f.write_str("(reqfullstate)"),
            ReplayCommand::KillSim => f.write_str("(killsim)"),
            ReplayCommand::Ignored => f.write_str("(init)"),
            ReplayCommand::Unknown(s) => write!(f, "{s}"),
        }
    }
}

/// Parses every top-level predicate of a message; the outer error is for text that is not
/// s-expressions at all.
pub fn parse_replay_commands(
    text: &str,
) -> Result<Vec<Result<ReplayCommand, ParseError>>, ParseError> {
    let doc = Document::parse(text)?;
    Ok(doc.roots().map(command).collect())
}

fn command(e: Expr<'_, '_>) -> Result<ReplayCommand, ParseError> {
    let name = super::parse::command_name(e)?;
    Ok(match name {
        "pause" => bare(e, ReplayCommand::Pause)?,
        "play" => bare(e, ReplayCommand::Play)?,
        "reqfullstate" => bare(e, ReplayCommand::RequestFullState)?,
        "killsim" => bare(e, ReplayCommand::KillSim)?,
        "init" | "getAck" => bare(e, ReplayCommand::Ignored)?,
        "speed" => {
            let v = decode::single(e, "speed")?;
            let x = number(v, "speed (a finite number)")?;
            if x <= 0.0 {
                return Err(out_of_range(v, "speed"));
            }
            ReplayCommand::Speed(x)
        }
        "seek" => ReplayCommand::Seek(time(e)?),
        "seekTime" => ReplayCommand::SeekGameTime(time(e)?),
        "step" => {
            let mut args = e.args();
            match args.next() {
                None => ReplayCommand::Step(1),
                Some(v) => {
                    decode::finish(&mut args, "end of list")?;
                    let n = integer(v, "step (a whole number of lines)")?;
                    if n.abs() > MAX_STEP_LINES {
                        return Err(out_of_range(v, "step"));
                    }
                    ReplayCommand::Step(n)
                }
            }
        }
        _ => ReplayCommand::Unknown(e.to_sexp()),
    })
}

fn time(e: Expr<'_, '_>) -> Result<f64, ParseError> {
    let v = decode::single(e, "seek time")?;
    let t = number(v, "seek time (a finite number)")?;
    if t < 0.0 {
        return Err(out_of_range(v, "seek time"));
    }
    Ok(t)
}

fn bare(e: Expr<'_, '_>, c: ReplayCommand) -> Result<ReplayCommand, ParseError> {
    no_args(e)?;
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(text: &str) -> Result<ReplayCommand, ParseError> {
        let mut all = parse_replay_commands(text).expect("s-expressions");
        assert_eq!(all.len(), 1);
        all.remove(0)
    }

    #[test]
    fn every_command() {
        assert_eq!(one("(pause)").unwrap(), ReplayCommand::Pause);
        assert_eq!(one("(play)").unwrap(), ReplayCommand::Play);
        assert_eq!(one("(speed 2.5)").unwrap(), ReplayCommand::Speed(2.5));
        assert_eq!(one("(step)").unwrap(), ReplayCommand::Step(1));
        assert_eq!(one("(step -3)").unwrap(), ReplayCommand::Step(-3));
        assert_eq!(one("(seek 12.4)").unwrap(), ReplayCommand::Seek(12.4));
        assert_eq!(
            one("(seekTime 3)").unwrap(),
            ReplayCommand::SeekGameTime(3.0)
        );
        assert!(one("(seekTime -3)").is_err());
        assert_eq!(
            one("(reqfullstate)").unwrap(),
            ReplayCommand::RequestFullState
        );
        assert_eq!(one("(killsim)").unwrap(), ReplayCommand::KillSim);
        assert_eq!(one("(init)").unwrap(), ReplayCommand::Ignored);
        assert!(matches!(
            one("(kickOff Left)").unwrap(),
            ReplayCommand::Unknown(_)
        ));
    }

    #[test]
    fn bad_values_are_errors_and_do_not_hide_the_rest() {
        for bad in [
            "(speed 0)",
            "(speed -1)",
            "(speed nan)",
            "(seek -1)",
            "(seek inf)",
            "(step 1.5)",
            "(step 1 2)",
            "(step 99999999999)",
            "(pause 1)",
            "(\"pause\")",
        ] {
            assert!(one(bad).is_err(), "{bad}");
        }
        let all = parse_replay_commands("(speed x)(pause)").unwrap();
        assert!(all[0].is_err());
        assert_eq!(all[1], Ok(ReplayCommand::Pause));
        assert!(parse_replay_commands("(pause").is_err());
    }
}
