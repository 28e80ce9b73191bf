//! Reading a recording of the shared format (`shared/reference/README.md`): `KIND<TAB>MESSAGE`
//! lines, `P` perceptions, `C` agent commands, `T` trainer commands, `M` monitor messages,
//! and `#` comments, some of which say when a client connected.

use std::path::Path;

use spark_protocol::agent::{Command, Perception};

use super::FidelityError;

/// One line of a client's stream, with the number of perceptions before it in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Perceptions in the file before this line.
    pub after: usize,
    /// The message, as it crossed the socket.
    pub text: String,
}

/// How the recorded agent got to its first perception.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// A proxy recording from the connection on: the file has the agent's own `scene`,
    /// `init` and everything after.
    Connected,
    /// A scripted recording that starts at the first perception after a fixed preamble the
    /// header describes ("after the robot (type 0) was built, init (unum 1)(teamname Ref),
    /// beam -5 0 0, and 150 cycles of (syn) to settle").
    Settled(Preamble),
}

/// The setup before a [`Start::Settled`] recording's first perception.
#[derive(Debug, Clone, PartialEq)]
pub struct Preamble {
    /// Robot type (0-4).
    pub robot_type: u8,
    /// Uniform number.
    pub unum: i64,
    /// Team name.
    pub team: String,
    /// `(beam X Y ROT)`.
    pub beam: [f64; 3],
    /// Cycles of `(syn)` after the beam.
    pub settle: usize,
}

impl Preamble {
    /// The shared recordings' own: type 0, unum 1 of team Ref, beamed to (-5, 0), 150 cycles.
    pub fn standard(robot_type: u8) -> Preamble {
        Preamble {
            robot_type,
            unum: 1,
            team: "Ref".into(),
            beam: [-5.0, 0.0, 0.0],
            settle: 150,
        }
    }

    /// The `scene` command building this robot type.
    pub fn scene(&self) -> String {
        scene_command(self.robot_type)
    }
}

/// `(scene ...)` for a robot type: `nao.rsg` for type 0 (as the scripted recordings used),
/// `nao_hetero.rsg T` otherwise.
pub fn scene_command(robot_type: u8) -> String {
    if robot_type == 0 {
        "(scene rsg/agent/nao/nao.rsg)".into()
    } else {
        format!("(scene rsg/agent/nao/nao_hetero.rsg {robot_type})")
    }
}

/// A recording, read whole.
#[derive(Debug, Clone)]
pub struct Recording {
    /// The file name (for the report).
    pub name: String,
    /// The comment lines, without `#`.
    pub comments: Vec<String>,
    /// How the agent started.
    pub start: Start,
    /// Perceptions after which the monitor (trainer) client connected, if it did.
    pub monitor_after: Option<usize>,
    /// The perceptions (`P`), parsed; index 0 is the file's first.
    pub perceptions: Vec<Perception>,
    /// The agent's messages (`C`).
    pub commands: Vec<Line>,
    /// The trainer's messages (`T`).
    pub trainer: Vec<Line>,
    /// The monitor messages (`M`), unparsed until needed.
    pub monitor: Vec<Line>,
}

impl Recording {
    /// Reads and checks a recording file.
    pub fn read(path: &Path) -> Result<Recording, FidelityError> {
        let text = std::fs::read_to_string(path).map_err(|source| FidelityError::Read {
            path: path.to_owned(),
            source,
        })?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string());
        Recording::parse(&name, &text)
    }

    /// Reads a recording from its text; `name` labels errors and the report.
    pub fn parse(name: &str, text: &str) -> Result<Recording, FidelityError> {
        let bad = |line: usize, why: String| FidelityError::Format {
            file: name.to_owned(),
            line,
            why,
        };
        let mut rec = Recording {
            name: name.to_owned(),
            comments: Vec::new(),
            start: Start::Connected,
            monitor_after: None,
            perceptions: Vec::new(),
            commands: Vec::new(),
            trainer: Vec::new(),
            monitor: Vec::new(),
        };
        let mut agent_connected = false;
        for (i, line) in text.lines().enumerate() {
            let n = i + 1;
            if let Some(comment) = line.strip_prefix('#') {
                let comment = comment.trim();
                if let Some(after) = connected_after(comment, "agent") {
                    agent_connected = true;
                    if after != rec.perceptions.len() {
                        return Err(bad(
                            n,
                            format!(
                                "agent connected after {after} perceptions, but {} came before",
                                rec.perceptions.len()
                            ),
                        ));
                    }
                } else if let Some(after) = connected_after(comment, "monitor") {
                    rec.monitor_after = Some(after);
                }
                rec.comments.push(comment.to_owned());
                continue;
            }
            if line.trim().is_empty() {
                continue;
            }
            let (kind, message) = line
                .split_once('\t')
                .ok_or_else(|| bad(n, "not KIND<TAB>MESSAGE".into()))?;
            let entry = Line {
                after: rec.perceptions.len(),
                text: message.to_owned(),
            };
            match kind {
                "P" => rec.perceptions.push(
                    Perception::parse(message.as_bytes())
                        .map_err(|e| bad(n, format!("perception does not parse: {e}")))?,
                ),
                "C" => rec.commands.push(entry),
                "T" => rec.trainer.push(entry),
                "M" => rec.monitor.push(entry),
                other => return Err(bad(n, format!("unknown line kind {other:?}"))),
            }
        }
        if !agent_connected {
            rec.start = Start::Settled(preamble(&rec.comments));
        }
        rec.check().map_err(|why| bad(0, why))?;
        Ok(rec)
    }

    /// The replay needs one answered perception per command in order: a command after the
    /// same count of perceptions as the one before it could not be told apart in time.
    fn check(&self) -> Result<(), String> {
        if self.perceptions.is_empty() {
            return Err("no perceptions".into());
        }
        let first = match self.start {
            Start::Connected => 0,
            Start::Settled(_) => 1,
        };
        for (k, c) in self.commands.iter().enumerate() {
            if c.after != first + k {
                return Err(format!(
                    "command {} comes after {} perceptions, expected {}",
                    k + 1,
                    c.after,
                    first + k
                ));
            }
        }
        if self.commands.len() + first < self.perceptions.len() {
            return Err(format!(
                "{} perceptions but only {} commands",
                self.perceptions.len(),
                self.commands.len()
            ));
        }
        Ok(())
    }

    /// Robot type the recorded agent built (from its `scene`, or the preamble).
    pub fn robot_type(&self) -> u8 {
        match &self.start {
            Start::Settled(p) => p.robot_type,
            Start::Connected => self
                .commands
                .iter()
                .find_map(|c| {
                    Command::parse_message(c.text.as_bytes())
                        .ok()?
                        .into_iter()
                        .find_map(|r| match r {
                            Ok(Command::Scene { params, .. }) => {
                                Some(params.first().and_then(|p| p.parse().ok()).unwrap_or(0))
                            }
                            _ => None,
                        })
                })
                .unwrap_or(0),
        }
    }
}

/// `N` of a `<who> client connected (after N perceptions)` comment.
fn connected_after(comment: &str, who: &str) -> Option<usize> {
    let rest = comment.strip_prefix(who)?.trim_start_matches(['-', ' ']);
    let rest = rest.strip_prefix("client connected (after ")?;
    rest.split_whitespace().next()?.parse().ok()
}

/// The preamble a scripted recording's header describes, the standard one where it says
/// nothing different.
fn preamble(comments: &[String]) -> Preamble {
    let header = comments.join(" ");
    let mut p = Preamble::standard(0);
    let after = |key: &str| header.split_once(key).map(|(_, rest)| rest);
    if let Some(t) = after("(type ").and_then(|r| r.split(')').next()?.trim().parse().ok()) {
        p.robot_type = t;
    }
    if let Some(u) = after("(unum ").and_then(|r| r.split(')').next()?.trim().parse().ok()) {
        p.unum = u;
    }
    if let Some(t) = after("(teamname ").and_then(|r| r.split(')').next()) {
        p.team = t.trim().to_owned();
    }
    if let Some(rest) = after("beam ") {
        let v: Vec<f64> = rest
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|w| !w.is_empty())
            .take(3)
            .map_while(|w| w.parse().ok())
            .collect();
        if let [x, y, r] = v[..] {
            p.beam = [x, y, r];
        }
    }
    if let Some(n) = header
        .split_once(" cycles of (syn)")
        .and_then(|(before, _)| before.split_whitespace().last()?.parse().ok())
    {
        p.settle = n;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: &str = "(time (now 1.00))(GS (t 0.00) (pm BeforeKickOff))(HJ (n hj1) (ax 0.00))";

    #[test]
    fn proxy_recordings_keep_every_stream_with_its_perception_count() {
        let text = format!(
            "# agent client connected (after 0 perceptions)\nC\t(scene rsg/agent/nao/nao_hetero.rsg 3)\n\
             P\t{P}\nC\t(init (unum 1) (teamname A))\n# monitor client connected (after 1 perceptions)\n\
             T\t(playMode PlayOn)\nM\t((time 0))(RDS 0 1)()\nP\t{P}\nC\t(syn)\nP\t{P}\n"
        );
        let rec = Recording::parse("x.txt", &text).unwrap();
        assert_eq!(rec.start, Start::Connected);
        assert_eq!(rec.monitor_after, Some(1));
        assert_eq!(rec.perceptions.len(), 3);
        assert_eq!(rec.commands.len(), 3);
        assert_eq!(rec.trainer[0].after, 1);
        assert_eq!(rec.monitor[0].after, 1);
        assert_eq!(rec.robot_type(), 3);
    }

    #[test]
    fn scripted_recordings_describe_their_preamble() {
        let text = format!(
            "# after the robot (type 2) was built, init (unum 4)(teamname Ref), beam -3 1 90, and 20 cycles of (syn) to settle,\n\
             P\t{P}\nC\t(syn)\nP\t{P}\n"
        );
        let rec = Recording::parse("s.txt", &text).unwrap();
        let Start::Settled(p) = &rec.start else {
            panic!("{:?}", rec.start)
        };
        assert_eq!(
            (p.robot_type, p.unum, p.team.as_str(), p.beam, p.settle),
            (2, 4, "Ref", [-3.0, 1.0, 90.0], 20)
        );
        assert_eq!(rec.robot_type(), 2);
        let bare = Recording::parse("b.txt", &format!("P\t{P}\n")).unwrap();
        assert_eq!(bare.start, Start::Settled(Preamble::standard(0)));
    }

    #[test]
    fn broken_recordings_are_refused_with_the_line() {
        for (text, line) in [
            ("P\t(time (now 1.00)\n".to_owned(), 1),
            (format!("P\t{P}\nX\tsomething\n"), 2),
            (format!("P\t{P}\nno tab\n"), 2),
            (format!("P\t{P}\nC\t(syn)\nC\t(syn)\nP\t{P}\n"), 0),
            ("# nothing\n".to_owned(), 0),
        ] {
            match Recording::parse("bad.txt", &text) {
                Err(FidelityError::Format { line: l, .. }) => assert_eq!(l, line, "{text:?}"),
                other => panic!("{text:?}: {other:?}"),
            }
        }
    }
}
