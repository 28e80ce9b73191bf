//! The BVH reader.

use nalgebra::Vector3;

use super::{Bvh, BvhJoint, Channel};
use crate::error::{BvhError, BvhErrorKind};

/// A whitespace-separated word with its 1-based line.
struct Tok<'a> {
    text: &'a str,
    line: usize,
}

/// Splits on whitespace, counting `\r\n`, lone `\r` and `\n` each as one line break, so mixed
/// endings give the line numbers an editor shows.
fn tokenize(src: &str) -> Vec<Tok<'_>> {
    let mut out = Vec::new();
    let mut line = 1;
    let bytes = src.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c == b'\n' {
            line += 1;
            i += 1;
        } else if c == b'\r' {
            line += 1;
            i += if bytes.get(i + 1) == Some(&b'\n') {
                2
            } else {
                1
            };
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else {
            let start = i;
            while i < bytes.len() && !bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            out.push(Tok {
                text: &src[start..i],
                line,
            });
        }
    }
    out
}

struct Parser<'a> {
    toks: Vec<Tok<'a>>,
    pos: usize,
    last_line: usize,
}

impl<'a> Parser<'a> {
    fn err(&self, kind: BvhErrorKind) -> BvhError {
        let line = self.toks.get(self.pos).map_or(self.last_line, |t| t.line);
        BvhError { line, kind }
    }

    fn next(&mut self, expected: &'static str) -> Result<&'a str, BvhError> {
        match self.toks.get(self.pos) {
            Some(t) => {
                self.pos += 1;
                Ok(t.text)
            }
            None => Err(self.err(BvhErrorKind::UnexpectedEof(expected))),
        }
    }

    fn peek(&self) -> Option<&'a str> {
        self.toks.get(self.pos).map(|t| t.text)
    }

    fn keyword(&mut self, kw: &'static str) -> Result<(), BvhError> {
        let t = self.next(kw)?;
        if t.eq_ignore_ascii_case(kw) {
            Ok(())
        } else {
            self.pos -= 1;
            Err(self.err(BvhErrorKind::Expected {
                expected: kw,
                found: t.to_string(),
            }))
        }
    }

    fn number(&mut self, what: &'static str) -> Result<f64, BvhError> {
        let t = self.next(what)?;
        parse_number(t).ok_or_else(|| {
            self.pos -= 1;
            self.err(BvhErrorKind::BadNumber(t.to_string()))
        })
    }

    fn vec3(&mut self) -> Result<Vector3<f64>, BvhError> {
        Ok(Vector3::new(
            self.number("offset x")?,
            self.number("offset y")?,
            self.number("offset z")?,
        ))
    }

    /// Parses the body of a joint after its name: `{ OFFSET .. CHANNELS .. children }`.
    fn joint(
        &mut self,
        name: String,
        parent: Option<usize>,
        joints: &mut Vec<BvhJoint>,
        channel_total: &mut usize,
        depth: usize,
    ) -> Result<(), BvhError> {
        if depth > 256 {
            return Err(self.err(BvhErrorKind::Expected {
                expected: "at most 256 nested joints",
                found: name,
            }));
        }
        if joints.iter().any(|j| j.name == name) {
            self.pos -= 1;
            return Err(self.err(BvhErrorKind::DuplicateJoint(name)));
        }
        self.keyword("{")?;
        self.keyword("OFFSET")?;
        let offset = self.vec3()?;
        let mut channels = Vec::new();
        if self
            .peek()
            .is_some_and(|t| t.eq_ignore_ascii_case("CHANNELS"))
        {
            self.pos += 1;
            let n = self.number("channel count")?;
            if !(0.0..=6.0).contains(&n) || n.fract() != 0.0 {
                self.pos -= 1;
                return Err(self.err(BvhErrorKind::BadNumber(format!("{n} channels"))));
            }
            for _ in 0..n as usize {
                let t = self.next("channel name")?;
                let ch = Channel::from_name(t).ok_or_else(|| {
                    self.pos -= 1;
                    self.err(BvhErrorKind::UnknownChannel(t.to_string()))
                })?;
                channels.push(ch);
            }
        }
        let index = joints.len();
        let first_channel = *channel_total;
        *channel_total += channels.len();
        joints.push(BvhJoint {
            name,
            parent,
            offset,
            channels,
            end_site: None,
            first_channel,
        });
        loop {
            let t = self.next("JOINT, End Site or }")?;
            if t == "}" {
                return Ok(());
            } else if t.eq_ignore_ascii_case("JOINT") {
                let child = self.next("joint name")?.to_string();
                self.joint(child, Some(index), joints, channel_total, depth + 1)?;
            } else if t.eq_ignore_ascii_case("End") {
                // `End Site` (some exporters append a name after `Site`; it is skipped by `{`).
                self.keyword("Site")?;
                while self.peek().is_some_and(|t| t != "{") {
                    self.pos += 1;
                }
                self.keyword("{")?;
                self.keyword("OFFSET")?;
                let end = self.vec3()?;
                self.keyword("}")?;
                joints[index].end_site = Some(end);
            } else {
                self.pos -= 1;
                return Err(self.err(BvhErrorKind::Expected {
                    expected: "JOINT, End Site or }",
                    found: t.to_string(),
                }));
            }
        }
    }
}

/// Parses a number as exporters write it (`.0083333`, `-.5`, `1e-3`); rejects non-finite values.
fn parse_number(t: &str) -> Option<f64> {
    t.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Reads a BVH file from text.
///
/// ```
/// let bvh = spark_motions::bvh::parse("HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n End Site\n { OFFSET 0 1 0 }\n}\nMOTION\nFrames: 1\nFrame Time: .5\n1 2 3\n").unwrap();
/// assert_eq!(bvh.frames, vec![vec![1.0, 2.0, 3.0]]);
/// ```
pub fn parse(src: &str) -> Result<Bvh, BvhError> {
    // A UTF-8 byte order mark is not whitespace to the tokenizer.
    let src = src.strip_prefix('\u{feff}').unwrap_or(src);
    let toks = tokenize(src);
    let last_line = toks.last().map_or(1, |t| t.line);
    let mut p = Parser {
        toks,
        pos: 0,
        last_line,
    };
    p.keyword("HIERARCHY")?;
    let mut joints = Vec::new();
    let mut total = 0;
    while p.peek().is_some_and(|t| t.eq_ignore_ascii_case("ROOT")) {
        p.pos += 1;
        let name = p.next("root name")?.to_string();
        p.joint(name, None, &mut joints, &mut total, 0)?;
    }
    if joints.is_empty() {
        return Err(p.err(BvhErrorKind::NoRoot));
    }
    p.keyword("MOTION")?;
    // `Frames:` may be glued to its number or split from it by a tab.
    let frames_tok = p.next("Frames:")?;
    let n_frames = if let Some(rest) = strip_ci(frames_tok, "Frames:") {
        if rest.is_empty() {
            p.number("frame count")?
        } else {
            parse_number(rest).ok_or_else(|| p.err(BvhErrorKind::BadNumber(rest.into())))?
        }
    } else {
        p.pos -= 1;
        return Err(p.err(BvhErrorKind::Expected {
            expected: "Frames:",
            found: frames_tok.into(),
        }));
    };
    if n_frames < 0.0 || n_frames.fract() != 0.0 {
        return Err(p.err(BvhErrorKind::BadNumber(n_frames.to_string())));
    }
    p.keyword("Frame")?;
    let time_tok = p.next("Time:")?;
    let frame_time = match strip_ci(time_tok, "Time:") {
        Some("") => p.number("frame time")?,
        Some(rest) => {
            parse_number(rest).ok_or_else(|| p.err(BvhErrorKind::BadNumber(rest.into())))?
        }
        None => {
            p.pos -= 1;
            return Err(p.err(BvhErrorKind::Expected {
                expected: "Time:",
                found: time_tok.into(),
            }));
        }
    };
    if frame_time <= 0.0 {
        p.pos -= 1;
        return Err(p.err(BvhErrorKind::BadFrameTime(frame_time)));
    }
    let n_frames = n_frames as usize;
    let expected = n_frames.saturating_mul(total);
    let mut values = Vec::with_capacity(expected.min(1 << 24));
    while values.len() < expected {
        match p.peek() {
            Some(_) => values.push(p.number("channel value")?),
            None => {
                return Err(p.err(BvhErrorKind::ShortMotion {
                    values: values.len(),
                    expected,
                    frames: n_frames,
                    channels: total,
                }));
            }
        }
    }
    if p.pos < p.toks.len() {
        tracing::warn!(
            line = p.toks[p.pos].line,
            extra = p.toks.len() - p.pos,
            "values after the declared frames are ignored"
        );
    }
    let frames = if total == 0 {
        vec![Vec::new(); n_frames]
    } else {
        values.chunks(total).map(<[f64]>::to_vec).collect()
    };
    Ok(Bvh {
        joints,
        frame_time,
        frames,
    })
}

fn strip_ci<'a>(t: &'a str, prefix: &str) -> Option<&'a str> {
    if t.len() >= prefix.len()
        && t.is_char_boundary(prefix.len())
        && t[..prefix.len()].eq_ignore_ascii_case(prefix)
    {
        Some(&t[prefix.len()..])
    } else {
        None
    }
}
