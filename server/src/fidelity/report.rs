//! The harness's report: per file, the figures of both servers and the targets, as a table
//! for people and as JSON (`--json`) for tests and scripts.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::schedule::PhaseSource;

/// Every file's report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// One per file, in the order given.
    pub files: Vec<FileReport>,
}

/// What kind of recording a file is, from its contents.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// Scripted commands after a fixed preamble (stand, arms, squat, topple): whole-run
    /// figures only.
    Scripted,
    /// A walk: the agent's motion carries SimSpark's torso a metre or more.
    Walk,
    /// A kick: the motion sends SimSpark's ball a metre or more.
    Kick,
    /// A motion that is neither.
    Motion,
    /// A recording from the connection on without a motion in PlayOn.
    Still,
}

/// One recording against Spark-RS.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileReport {
    /// The file name.
    pub file: String,
    /// The robot type the agent built.
    pub robot_type: u8,
    /// What kind of recording it is.
    pub kind: Kind,
    /// Perceptions compared.
    pub perceptions: usize,
    /// Flags the server under test got after the harness's own.
    pub server_flags: Vec<String>,
    /// When SimSpark applied the trainer's messages.
    pub trainer: TrainerTiming,
    /// The first perception (1-based) the motion can affect, when there is a motion.
    pub motion_start: Option<usize>,
    /// Figures over perception windows: the standing phase and the first 1 / 2 / 5 s of
    /// the motion when there is one, and the whole run.
    pub windows: Vec<Window>,
    /// Per kind of reading (joints, GYR, ACC, FRP), the first perception whose reading
    /// differs from SimSpark's by more than rounding; a kind that never differs is absent.
    pub first_differences: Vec<Difference>,
    /// The whole run's worst joint RMS with Spark-RS's perceptions one cycle early, aligned
    /// and one cycle late: aligned must be the smallest when the timing is right.
    pub alignment: Alignment,
    /// Each foot's load of a robot of this type standing still after the standard preamble
    /// (init, beam, 150 cycles), left then right.
    pub spawn_loads: Loads,
    /// Each foot's mean load over the standing phase.
    pub standing_loads: Option<Loads>,
    /// Foot-strike load peaks over the first 5 s of the motion (until a fall).
    pub heel_strikes: Option<Strikes>,
    /// The torso (ground truth).
    pub torso: Torso,
    /// The torso's tilt at the end from the accelerometer, degrees.
    pub final_tilt: Pair<f64>,
    /// The ball, when the recording shows it.
    pub ball: Option<Ball>,
    /// The targets for this kind of recording.
    pub targets: Vec<Target>,
}

/// A value on both servers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pair<T> {
    /// SimSpark's (the recording).
    pub simspark: T,
    /// Spark-RS's (the replay).
    pub spark: T,
}

/// When SimSpark applied the trainer's messages.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainerTiming {
    /// Parity of the cycles SimSpark read the monitor port in.
    pub parity: usize,
    /// How it was found.
    pub source: PhaseSource,
    /// Groups of messages sent together.
    pub groups: usize,
    /// The groups SimSpark applied a read later than the rule says.
    pub late: Vec<LateGroup>,
}

/// A trainer group SimSpark applied a read late.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LateGroup {
    /// Perceptions before it in the file.
    pub after: usize,
    /// The cycle the read rule gives.
    pub expected: usize,
    /// The cycle it took effect in.
    pub cycle: usize,
}

/// Figures over one window of perceptions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// `standing`, `motion 1 s`, ..., `whole run`.
    pub name: String,
    /// First perception (1-based).
    pub first: usize,
    /// Last perception (1-based).
    pub last: usize,
    /// The recording is long enough for the whole window.
    pub complete: bool,
    /// Joint angles.
    pub joints: JointFigures,
    /// ACC, GYR and FRP.
    pub sensors: SensorFigures,
}

/// Joint angle differences (RMS over the window, per joint), degrees.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointFigures {
    /// The joint with the largest RMS.
    pub worst_joint: String,
    /// Its RMS.
    pub worst_deg: f64,
    /// The mean of the joints' RMS.
    pub mean_deg: f64,
}

/// Sensor differences (RMS over the window).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SensorFigures {
    /// Accelerometer, norm of the difference, m/s².
    pub acc: f64,
    /// Gyroscope, norm of the difference, °/s.
    pub gyr: f64,
    /// Foot force vectors where both report a contact, norm of the difference, N.
    pub frp: f64,
    /// Their z parts alone, N.
    pub frp_z: f64,
    /// (perception, foot) pairs where only one server reports a contact.
    pub contact_mismatches: usize,
}

/// Where one kind of reading stops reading as SimSpark's recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Difference {
    /// `joints`, `GYR`, `ACC` or `FRP`.
    pub reading: String,
    /// The perception (1-based).
    pub perception: usize,
    /// The first value that differs there, Spark-RS's then SimSpark's.
    pub what: String,
}

/// Worst joint RMS at three alignments, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Alignment {
    /// Spark-RS's perceptions one cycle early.
    pub early_deg: f64,
    /// Aligned.
    pub aligned_deg: f64,
    /// One cycle late.
    pub late_deg: f64,
}

/// Each foot's load, N, `[left, right]`; `None` where the recording cannot tell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Loads {
    /// SimSpark's.
    pub simspark: Option<[f64; 2]>,
    /// Spark-RS's.
    pub spark: Option<[f64; 2]>,
}

/// Foot-strike peaks on both servers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Strikes {
    /// SimSpark's.
    pub simspark: StrikeStats,
    /// Spark-RS's.
    pub spark: StrikeStats,
}

/// Foot-strike load peaks (the most FRP z of each stretch a foot carries weight after
/// having been off the ground).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StrikeStats {
    /// Strikes.
    pub count: usize,
    /// Mean peak, N.
    pub mean_n: f64,
    /// Largest peak, N.
    pub max_n: f64,
}

/// The torso's track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Torso {
    /// SimSpark's track is known (from the recording's monitor messages).
    pub simspark_tracked: bool,
    /// Travel along x after 2, 5 and 10 s of the motion, m.
    pub travel: Vec<Travel>,
    /// Seconds from the motion start (from the first perception without a motion) until
    /// the torso centre is below 0.25 m; `None`: never (or not tracked).
    pub fall_s: Pair<Option<f64>>,
}

/// Torso travel along x after some seconds of the motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Travel {
    /// Seconds after the motion started.
    pub seconds: f64,
    /// SimSpark's, m (`None` where the recording ends before or has no track).
    pub simspark: Option<f64>,
    /// Spark-RS's, m.
    pub spark: Option<f64>,
}

/// The ball.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ball {
    /// Where it ended.
    pub end: Pair<Option<[f64; 3]>>,
    /// How far it went along +x from the motion start, m.
    pub travel_x: Pair<Option<f64>>,
}

/// One target: a figure against its limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Target {
    /// What is measured.
    pub name: String,
    /// The figure (`None`: not measured, which fails).
    pub value: Option<f64>,
    /// The limit, as the issue states it.
    pub limit: String,
    /// Met.
    pub pass: bool,
}

impl Report {
    /// The report as JSON (what `--json` prints).
    pub fn json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }

    /// The report as aligned text, one block per file.
    pub fn table(&self) -> String {
        let mut out = String::new();
        for f in &self.files {
            f.write_table(&mut out);
            out.push('\n');
        }
        let (met, all) = self
            .files
            .iter()
            .flat_map(|f| &f.targets)
            .fold((0, 0), |(m, a), t| (m + usize::from(t.pass), a + 1));
        let _ = writeln!(out, "targets met: {met} of {all}");
        out
    }
}

fn opt(v: Option<f64>, width: usize, decimals: usize) -> String {
    match v {
        Some(v) => format!("{v:>width$.decimals$}"),
        None => format!("{:>width$}", "-"),
    }
}

fn loads(l: Option<[f64; 2]>) -> String {
    match l {
        Some([left, right]) => format!("{left:5.1} / {right:5.1}"),
        None => format!("{:>13}", "-"),
    }
}

impl FileReport {
    fn write_table(&self, out: &mut String) {
        let t = &self.trainer;
        let late: Vec<String> = t
            .late
            .iter()
            .map(|l| {
                format!(
                    "after P#{} in cycle {} not {}",
                    l.after, l.cycle, l.expected
                )
            })
            .collect();
        let _ = writeln!(
            out,
            "{}: type {}, {:?}, {} perceptions{}{}",
            self.file,
            self.robot_type,
            self.kind,
            self.perceptions,
            self.motion_start
                .map(|w| format!(", motion from P#{w}"))
                .unwrap_or_default(),
            if self.server_flags.is_empty() {
                String::new()
            } else {
                format!(", server flags {}", self.server_flags.join(" "))
            }
        );
        if t.groups > 0 {
            let _ = writeln!(
                out,
                "  trainer: {} groups, SimSpark read the monitor on {} cycles ({:?}); late: {}",
                t.groups,
                if t.parity == 0 { "even" } else { "odd" },
                t.source,
                if late.is_empty() {
                    "none".into()
                } else {
                    late.join(", ")
                }
            );
        }
        let _ = writeln!(
            out,
            "  {:<11} {:>9}  {:>19} {:>6}  {:>7} {:>7} {:>7} {:>7} {:>5}",
            "window", "P#", "joints worst (°)", "mean", "ACC", "GYR", "FRP", "FRP z", "1-sided"
        );
        for w in &self.windows {
            let _ = writeln!(
                out,
                "  {:<11} {:>9}  {:>12} {:6.2} {:6.2}  {:7.2} {:7.2} {:7.2} {:7.2} {:>5}",
                w.name,
                format!(
                    "{}-{}{}",
                    w.first,
                    w.last,
                    if w.complete { "" } else { "*" }
                ),
                w.joints.worst_joint,
                w.joints.worst_deg,
                w.joints.mean_deg,
                w.sensors.acc,
                w.sensors.gyr,
                w.sensors.frp,
                w.sensors.frp_z,
                w.sensors.contact_mismatches
            );
        }
        if self.first_differences.is_empty() {
            let _ = writeln!(
                out,
                "  as printed  every reading as SimSpark's (within one unit of the last digit)"
            );
        }
        for d in &self.first_differences {
            let _ = writeln!(
                out,
                "  as printed  {} first differ at P#{}: {}",
                d.reading, d.perception, d.what
            );
        }
        let a = &self.alignment;
        let _ = writeln!(
            out,
            "  alignment   worst joint one cycle early {:.2}°, aligned {:.2}°, late {:.2}°",
            a.early_deg, a.aligned_deg, a.late_deg
        );
        let _ = writeln!(
            out,
            "  loads L/R N spawned: SimSpark {} Spark-RS {}",
            loads(self.spawn_loads.simspark),
            loads(self.spawn_loads.spark)
        );
        if let Some(s) = &self.standing_loads {
            let _ = writeln!(
                out,
                "              standing: SimSpark {} Spark-RS {}",
                loads(s.simspark),
                loads(s.spark)
            );
        }
        if let Some(h) = &self.heel_strikes {
            let _ = writeln!(
                out,
                "  strikes     SimSpark {} × mean {:.0} N max {:.0} N; Spark-RS {} × mean {:.0} N max {:.0} N",
                h.simspark.count,
                h.simspark.mean_n,
                h.simspark.max_n,
                h.spark.count,
                h.spark.mean_n,
                h.spark.max_n
            );
        }
        let travel: Vec<String> = self
            .torso
            .travel
            .iter()
            .map(|t| {
                format!(
                    "{:.0} s {} / {}",
                    t.seconds,
                    opt(t.simspark, 1, 2).trim(),
                    opt(t.spark, 1, 2).trim()
                )
            })
            .collect();
        let fall = |f: Option<f64>, known: bool| match (f, known) {
            (Some(s), _) => format!("{s:.2} s"),
            (None, true) => "never".into(),
            (None, false) => "-".into(),
        };
        let _ = writeln!(
            out,
            "  torso       x travel SimSpark / Spark-RS: {}; falls: SimSpark {}, Spark-RS {}; final tilt {:.1}° / {:.1}°",
            if travel.is_empty() {
                "-".into()
            } else {
                travel.join(", ")
            },
            fall(self.torso.fall_s.simspark, self.torso.simspark_tracked),
            fall(self.torso.fall_s.spark, true),
            self.final_tilt.simspark,
            self.final_tilt.spark
        );
        if let Some(b) = &self.ball {
            let pos = |p: Option<[f64; 3]>| {
                p.map(|p| format!("({:.2}, {:.2})", p[0], p[1]))
                    .unwrap_or_else(|| "-".into())
            };
            let _ = writeln!(
                out,
                "  ball        ends SimSpark {} Spark-RS {}; travel x {} / {} m",
                pos(b.end.simspark),
                pos(b.end.spark),
                opt(b.travel_x.simspark, 1, 2).trim(),
                opt(b.travel_x.spark, 1, 2).trim()
            );
        }
        for t in &self.targets {
            let _ = writeln!(
                out,
                "  {} {:<44} {} (target {})",
                if t.pass { "PASS" } else { "FAIL" },
                t.name,
                opt(t.value, 8, 2),
                t.limit
            );
        }
    }
}
