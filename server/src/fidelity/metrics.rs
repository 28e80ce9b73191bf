//! The figures that compare a replay with its recording: perception by perception (joints,
//! ACC, GYR, FRP), per foot (loads, heel strikes), and along the ground-truth tracks (torso,
//! ball). Indices are 0-based positions in the perception lists (index `i` is the file's
//! perception `i + 1`).

use std::collections::BTreeMap;
use std::ops::Range;

use spark_protocol::PlayMode;
use spark_protocol::agent::{Command, Perception};

use super::recording::Recording;
use super::report::{JointFigures, SensorFigures, StrikeStats};

/// Cycles per simulated second.
pub const CYCLES_PER_S: usize = 50;
/// The standing phase: this many cycles before the motion starts.
pub const STANDING_CYCLES: usize = 50;
/// A torso centre below this height has fallen, m.
pub const FALL_HEIGHT: f64 = 0.25;
/// A torso tilted more than this from vertical at the end has tipped, degrees.
pub const TIPPED_DEG: f64 = 30.0;
/// Perceptions averaged for the final tilt (the robot may still rock a little).
const FINAL: usize = 10;
/// A foot carrying more than this (FRP z) is on the ground, N.
const LOADED: f64 = 1.0;
/// A foot off the ground for at least this many perceptions has swung.
const SWING_MIN: usize = 3;
/// Perceptions from touchdown that make up a strike's impact.
const IMPACT: usize = 3;
/// A limb command faster than this starts the motion, rad/s (the head scans all along).
const LIMB_MOVING: f64 = 0.5;
/// A track is extrapolated at most this many cycles past its ends.
const NEAREST: usize = 4;

/// The feet of the Nao's force perceptors, left first.
pub const FEET: [&str; 2] = ["lf", "rf"];

/// Where the recorded agent's motion (walk, kick) starts: the first perception that can
/// show a limb command sent in PlayOn after a standing phase (at least
/// [`STANDING_CYCLES`] commands that move no limb; the head scans all along), two after
/// the perception it answered (SimSpark's lag). Without such a phase, the first limb
/// command in PlayOn; `None` without PlayOn or without one.
pub fn motion_start(rec: &Recording) -> Option<usize> {
    let play_on = rec
        .perceptions
        .iter()
        .position(|p| p.game_state().and_then(|g| g.play_mode) == Some(PlayMode::PlayOn))?;
    let in_play = || rec.commands.iter().filter(|c| c.after > play_on);
    let mut still = 0;
    let after_standing = in_play().find(|c| {
        if moves_a_limb(&c.text) {
            still >= STANDING_CYCLES || {
                still = 0;
                false
            }
        } else {
            still += 1;
            false
        }
    });
    after_standing
        .or_else(|| in_play().find(|c| moves_a_limb(&c.text)))
        .map(|c| c.after + 1)
}

fn moves_a_limb(text: &str) -> bool {
    let Ok(commands) = Command::parse_message(text.as_bytes()) else {
        return false;
    };
    commands.into_iter().flatten().any(|c| match c {
        Command::Hinge { name, velocity } => {
            !name.starts_with("he") && velocity.abs() >= LIMB_MOVING
        }
        Command::Universal { velocities, .. } => velocities.iter().any(|v| v.abs() >= LIMB_MOVING),
        _ => false,
    })
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Per-joint RMS angle difference over `range`, comparing `ours[i + shift]` with
/// `reference[i]`: the worst joint and the mean over joints. Joints only one side reports
/// are left out.
pub fn joints(
    ours: &[Perception],
    reference: &[Perception],
    range: Range<usize>,
    shift: isize,
) -> JointFigures {
    let mut diffs: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    for i in range {
        let (Some(r), Some(o)) = (
            reference.get(i),
            i.checked_add_signed(shift).and_then(|k| ours.get(k)),
        ) else {
            continue;
        };
        for j in r.hinge_joints() {
            if let Some(angle) = o.joint_angle(&j.name) {
                diffs
                    .entry(j.name.as_str())
                    .or_default()
                    .push(angle - j.angle);
            }
        }
    }
    let per_joint: Vec<(&str, f64)> = diffs
        .iter()
        .map(|(n, d)| (*n, rms(d.iter().copied())))
        .collect();
    let (worst_joint, worst_deg) = per_joint
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(n, v)| (n.to_string(), *v))
        .unwrap_or_default();
    let mean_deg = per_joint.iter().map(|(_, v)| v).sum::<f64>() / per_joint.len().max(1) as f64;
    JointFigures {
        worst_joint,
        worst_deg,
        mean_deg,
    }
}

/// ACC, GYR and FRP differences over `range`.
pub fn sensors(
    ours: &[Perception],
    reference: &[Perception],
    range: Range<usize>,
) -> SensorFigures {
    let pairs = || {
        range
            .clone()
            .filter_map(|i| Some((ours.get(i)?, reference.get(i)?)))
    };
    let vector = |get: fn(&Perception) -> Option<[f64; 3]>| {
        rms(pairs().filter_map(|(o, r)| Some(distance(get(o)?, get(r)?))))
    };
    let (mut frp, mut frp_z, mut mismatches) = (Vec::new(), Vec::new(), 0);
    for (o, r) in pairs() {
        for foot in FEET {
            match (force(o, foot), force(r, foot)) {
                (Some(a), Some(b)) => {
                    frp.push(distance(a, b));
                    frp_z.push(a[2] - b[2]);
                }
                (None, None) => {}
                _ => mismatches += 1,
            }
        }
    }
    SensorFigures {
        acc: vector(|p| p.accelerometer().map(|s| s.value)),
        gyr: vector(|p| p.gyro().map(|s| s.value)),
        frp: rms(frp.into_iter()),
        frp_z: rms(frp_z.into_iter()),
        contact_mismatches: mismatches,
    }
}

fn force(p: &Perception, foot: &str) -> Option<[f64; 3]> {
    p.force_resistances()
        .find(|f| f.name == foot)
        .map(|f| f.force)
}

/// What differs between Spark-RS's and SimSpark's perception in one kind of reading.
type Reading = dyn Fn(&Perception, &Perception) -> Option<String>;

/// Per kind of reading (joints, GYR, ACC, FRP), the first perception (index) where
/// Spark-RS's differs from SimSpark's by more than rounding (one unit of the 2 printed
/// decimals) and what differs: where a replay stops reading as the recording.
pub fn first_differences(
    ours: &[Perception],
    reference: &[Perception],
) -> Vec<(&'static str, usize, String)> {
    let joint = |o: &Perception, r: &Perception| {
        r.hinge_joints().find_map(|j| {
            let mine = o.joint_angle(&j.name);
            mine.is_none_or(|m| apart(&[m], &[j.angle]))
                .then(|| format!("{} {mine:?}, SimSpark {}", j.name, j.angle))
        })
    };
    let gyr = |o: &Perception, r: &Perception| {
        vector(o.gyro().map(|s| s.value), r.gyro().map(|s| s.value))
    };
    let acc = |o: &Perception, r: &Perception| {
        vector(
            o.accelerometer().map(|s| s.value),
            r.accelerometer().map(|s| s.value),
        )
    };
    let frp = |o: &Perception, r: &Perception| {
        FEET.iter().find_map(|f| {
            let get = |p: &Perception| {
                p.force_resistances()
                    .find(|x| x.name == *f)
                    .map(|x| [x.point, x.force].concat())
            };
            let (a, b) = (get(o), get(r));
            let differ = match (&a, &b) {
                (Some(a), Some(b)) => apart(a, b),
                _ => a.is_some() != b.is_some(),
            };
            differ.then(|| format!("{f} {a:?}, SimSpark {b:?}"))
        })
    };
    let kinds: [(&'static str, &Reading); 4] = [
        ("joints", &joint),
        ("GYR", &gyr),
        ("ACC", &acc),
        ("FRP", &frp),
    ];
    kinds
        .into_iter()
        .filter_map(|(what, differs)| {
            let (i, detail) = reference
                .iter()
                .zip(ours)
                .enumerate()
                .find_map(|(i, (r, o))| Some((i, differs(o, r)?)))?;
            Some((what, i, detail))
        })
        .collect()
}

/// Two printed values differ by more than this: more than one unit of their last digit
/// (rounding the same number on two servers can differ by one).
const PRINTED_UNIT: f64 = 0.011;

fn apart(a: &[f64], b: &[f64]) -> bool {
    a.len() != b.len() || a.iter().zip(b).any(|(x, y)| (x - y).abs() > PRINTED_UNIT)
}

/// What differs between two vector readings beyond rounding (`ours` first).
fn vector(ours: Option<[f64; 3]>, reference: Option<[f64; 3]>) -> Option<String> {
    let differ = match (ours, reference) {
        (Some(a), Some(b)) => apart(&a, &b),
        (a, b) => a.is_some() != b.is_some(),
    };
    differ.then(|| format!("{ours:?}, SimSpark {reference:?}"))
}

/// A foot's load: its FRP z, 0 when it reports no contact.
pub fn load(p: &Perception, foot: &str) -> f64 {
    force(p, foot).map_or(0.0, |f| f[2])
}

/// Each foot's mean load over `range`, left first.
pub fn mean_loads(ps: &[Perception], range: Range<usize>) -> [f64; 2] {
    let ps = &ps[range.start.min(ps.len())..range.end.min(ps.len())];
    FEET.map(|foot| ps.iter().map(|p| load(p, foot)).sum::<f64>() / ps.len().max(1) as f64)
}

/// The impact peaks of the foot strikes in `range`: a foot that lands after at least
/// [`SWING_MIN`] perceptions off the ground strikes, and its peak is the most it carries in
/// the [`IMPACT`] perceptions from touchdown (a stance's own dips and rebounds are not
/// strikes). Both feet together.
pub fn strikes(ps: &[Perception], range: Range<usize>) -> StrikeStats {
    let mut peaks = Vec::new();
    for foot in FEET {
        let loads: Vec<f64> = range
            .clone()
            .map_while(|i| ps.get(i))
            .map(|p| load(p, foot))
            .collect();
        let mut off = 0;
        for (i, &l) in loads.iter().enumerate() {
            if l <= LOADED {
                off += 1;
                continue;
            }
            if off >= SWING_MIN {
                let impact = &loads[i..(i + IMPACT).min(loads.len())];
                peaks.push(impact.iter().copied().fold(0.0, f64::max));
            }
            off = 0;
        }
    }
    StrikeStats {
        count: peaks.len(),
        mean_n: peaks.iter().sum::<f64>() / peaks.len().max(1) as f64,
        max_n: peaks.iter().copied().fold(0.0, f64::max),
    }
}

/// The torso's tilt from vertical at the end, degrees, from the direction of the
/// accelerometer (+g along the torso's up axis at rest) over the last perceptions.
pub fn final_tilt(ps: &[Perception]) -> f64 {
    let mut sum = [0.0; 3];
    for p in &ps[ps.len().saturating_sub(FINAL)..] {
        if let Some(a) = p.accelerometer() {
            for (s, v) in sum.iter_mut().zip(a.value) {
                *s += v;
            }
        }
    }
    let norm = distance(sum, [0.0; 3]);
    if norm == 0.0 {
        return 0.0;
    }
    (sum[2] / norm).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Standing or tipped, by the final tilt.
pub fn outcome(tilt_deg: f64) -> &'static str {
    if tilt_deg > TIPPED_DEG {
        "tipped"
    } else {
        "standing"
    }
}

/// A ground-truth track: positions by perception index, in index order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Track(pub Vec<(usize, [f64; 3])>);

impl Track {
    /// The position at `index`: a sample's, interpolated between the two around it, or
    /// extrapolated from the last (first) two when it is at most [`NEAREST`] cycles past
    /// the end (before the start); `None` further out.
    pub fn at(&self, index: usize) -> Option<[f64; 3]> {
        let s = &self.0;
        let after = s.partition_point(|(i, _)| *i < index);
        let pair = match (after.checked_sub(1), s.get(after)) {
            (_, Some((i, p))) if *i == index => return Some(*p),
            (Some(b), Some(_)) => (b, after),
            (Some(b), None) if index - s[b].0 <= NEAREST && b >= 1 => (b - 1, b),
            (None, Some((i, _))) if i - index <= NEAREST && s.len() >= 2 => (0, 1),
            _ => return None,
        };
        let ((i0, p0), (i1, p1)) = (s[pair.0], s[pair.1]);
        let t = (index as f64 - i0 as f64) / (i1 as f64 - i0 as f64);
        Some([0, 1, 2].map(|k| p0[k] + t * (p1[k] - p0[k])))
    }

    /// The first index from `from` on where the position is below [`FALL_HEIGHT`].
    pub fn fall(&self, from: usize) -> Option<usize> {
        self.0
            .iter()
            .find(|(i, p)| *i >= from && p[2] < FALL_HEIGHT)
            .map(|(i, _)| *i)
    }

    /// The last sample.
    pub fn last(&self) -> Option<[f64; 3]> {
        self.0.last().map(|(_, p)| *p)
    }

    /// Whether there is anything in it.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn perception(lf: Option<f64>, rf: Option<f64>, hj1: f64) -> Perception {
        let mut text = format!(
            "(time (now 1.00))(GS (t 0.00) (pm PlayOn))(ACC (n torso) (a 0.00 0.00 9.81))(HJ (n hj1) (ax {hj1:.2}))"
        );
        for (name, f) in [("lf", lf), ("rf", rf)] {
            if let Some(f) = f {
                text.push_str(&format!(
                    "(FRP (n {name}) (c 0.00 0.00 -0.01) (f 0.00 0.00 {f:.2}))"
                ));
            }
        }
        Perception::parse(text.as_bytes()).unwrap()
    }

    #[test]
    fn strikes_are_landings_after_a_swing_with_their_impact_peak() {
        // Left foot: loaded from the start (no strike), a swing, a strike peaking at 150
        // within its impact, a one-cycle dip (still the same stance), a swing, a strike at
        // 120. Right foot: always loaded (no strike).
        let lf = [
            22.0, 0.5, 0.0, 0.0, 90.0, 150.0, 40.0, 0.0, 60.0, 0.0, 0.0, 0.0, 120.0, 30.0,
        ];
        let ps: Vec<Perception> = lf
            .iter()
            .map(|&l| perception((l > 0.0).then_some(l), Some(22.0), 0.0))
            .collect();
        let s = strikes(&ps, 0..ps.len());
        assert_eq!(s.count, 2);
        assert!((s.mean_n - 135.0).abs() < 1e-9 && s.max_n == 150.0, "{s:?}");
        assert_eq!(mean_loads(&ps, 0..1), [22.0, 22.0]);
        assert_eq!(mean_loads(&ps, 1..3), [0.25, 22.0]);
    }

    #[test]
    fn joints_compare_at_a_shift_and_sensors_count_contact_mismatches() {
        let reference: Vec<Perception> = (0..4)
            .map(|i| perception(Some(20.0), Some(20.0), i as f64))
            .collect();
        let ours: Vec<Perception> = (0..4)
            .map(|i| perception(Some(20.0), None, i as f64 - 1.0))
            .collect();
        let off = joints(&ours, &reference, 0..4, 0);
        assert!((off.worst_deg - 1.0).abs() < 1e-9 && off.worst_joint == "hj1");
        let aligned = joints(&ours, &reference, 0..3, 1);
        assert!(aligned.worst_deg < 1e-9, "{aligned:?}");
        let s = sensors(&ours, &reference, 0..4);
        assert_eq!(s.contact_mismatches, 4);
        assert!(s.frp < 1e-9 && s.acc < 1e-9);
    }

    #[test]
    fn tracks_interpolate_extrapolate_a_little_and_find_the_fall() {
        let t = Track(vec![
            (10, [0.0, 0.0, 0.35]),
            (12, [0.1, 0.0, 0.3]),
            (14, [0.2, 0.0, 0.2]),
        ]);
        let x = |i| t.at(i).map(|p| (p[0] * 1e6).round() / 1e6);
        assert_eq!(x(12), Some(0.1));
        assert_eq!(x(11), Some(0.05));
        assert_eq!(x(17), Some(0.35));
        assert_eq!(x(7), Some(-0.15));
        assert_eq!(x(19), None);
        assert_eq!(x(5), None);
        assert_eq!(Track(vec![(3, [1.0; 3])]).at(3), Some([1.0; 3]));
        assert_eq!(Track(vec![(3, [1.0; 3])]).at(4), None);
        assert_eq!(t.fall(0), Some(14));
        assert_eq!(t.fall(15), None);
        assert_eq!(
            outcome(final_tilt(&[perception(None, None, 0.0)])),
            "standing"
        );
    }
}
