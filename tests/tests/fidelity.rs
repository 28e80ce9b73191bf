//! Fidelity against the real SimSpark: each command stream recorded from rcssserver3d 0.7.3 in
//! `../shared/reference/trajectories/` is replayed against the real `spark-server` in sync
//! mode with `--simspark-lag` (SimSpark applies a command one cycle late), and the perceptions
//! are compared one by one with the recorded ones.
//!
//! Asserted: every joint's RMS angle difference ≤ 2°, the perceptions line up best at no
//! shift (the lag is right), and the robot ends standing or tipped as in SimSpark. Printed (for the project's note): ACC and GYR RMS differences, FRP force
//! difference, final tilt, and the joint RMS at a one-cycle shift either way, which shows
//! whether the cycles are aligned (the RMS at shift 0 must be the smallest).

use std::collections::BTreeMap;
use std::path::PathBuf;

use spark_e2e::{Server, myquat, tilt_deg};
use spark_protocol::agent::Perception;

/// The asserted bound on each joint's RMS angle difference, degrees.
const JOINT_RMS_LIMIT: f64 = 2.0;
/// A torso tilted more than this from vertical at the end has tipped, degrees.
const TIPPED_DEG: f64 = 30.0;
/// Cycles SimSpark's recordings let the robot settle after the beam.
const SETTLE: usize = 150;
/// Perceptions averaged for the final tilt (the robot may still rock a little).
const FINAL: usize = 10;

/// One recorded trajectory: the first perception (after settling) and then the commands,
/// each followed by SimSpark's answer.
struct Recording {
    first: Perception,
    steps: Vec<(String, Perception)>,
}

fn trajectory_path(file: &str) -> PathBuf {
    // Relative to the workspace root, next to the project: read in place, never copied.
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/reference/trajectories")
        .join(file)
}

fn load(file: &str) -> Recording {
    let path = trajectory_path(file);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("reference trajectory {}: {e}", path.display()));
    let mut perceptions = Vec::new();
    let mut commands = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let (kind, message) = line
            .split_once('\t')
            .unwrap_or_else(|| panic!("{file}:{}: no KIND<TAB>MESSAGE", n + 1));
        match kind {
            "P" => {
                // Each perception follows the command before it: P C P C ... P.
                assert_eq!(perceptions.len(), commands.len(), "{file}:{}", n + 1);
                perceptions.push(Perception::parse(message.as_bytes()).unwrap_or_else(|e| {
                    panic!("{file}:{}: recorded perception does not parse: {e}", n + 1)
                }));
            }
            "C" => {
                assert_eq!(perceptions.len(), commands.len() + 1, "{file}:{}", n + 1);
                commands.push(message.to_owned());
            }
            other => panic!("{file}:{}: unexpected kind {other:?}", n + 1),
        }
    }
    assert_eq!(
        perceptions.len(),
        commands.len() + 1,
        "{file}: ends with a P"
    );
    let mut perceptions = perceptions.into_iter();
    let first = perceptions.next().expect("a first perception");
    Recording {
        first,
        steps: commands.into_iter().zip(perceptions).collect(),
    }
}

/// Spark-RS's perceptions for the same script: the same setup as the recording, then the
/// recorded commands, each answered by one perception.
fn replay(rec: &Recording) -> Vec<Perception> {
    let server = Server::start(&[
        "--sync",
        "--no-real-time",
        "--simspark-lag",
        "--ground-truth",
    ]);
    let mut a = server.agent();
    a.send("(scene rsg/agent/nao/nao.rsg)");
    a.recv();
    a.send("(init (unum 1)(teamname Ref))(syn)");
    a.recv();
    a.send("(beam -5 0 0)(syn)");
    for _ in 0..SETTLE {
        a.recv();
        a.send("(syn)");
    }
    let mut out = vec![a.recv()];
    for (command, _) in &rec.steps {
        a.send(command);
        out.push(a.recv());
    }
    out
}

fn joints(p: &Perception) -> BTreeMap<String, f64> {
    p.hinge_joints()
        .map(|j| (j.name.to_string(), j.angle))
        .collect()
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn rms(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt()
}

/// RMS angle difference per joint, degrees, comparing ours[i + shift] with reference[i].
fn joint_rms(ours: &[Perception], reference: &[Perception], shift: isize) -> BTreeMap<String, f64> {
    let mut diffs: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for (i, r) in reference.iter().enumerate() {
        let Some(o) = i.checked_add_signed(shift).and_then(|k| ours.get(k)) else {
            continue;
        };
        let mine = joints(o);
        for (name, angle) in joints(r) {
            let other = mine
                .get(&name)
                .unwrap_or_else(|| panic!("Spark-RS has no HJ {name}"));
            diffs.entry(name).or_default().push(other - angle);
        }
    }
    diffs.into_iter().map(|(n, d)| (n, rms(&d))).collect()
}

fn worst(per_joint: &BTreeMap<String, f64>) -> (String, f64) {
    per_joint
        .iter()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(n, v)| (n.clone(), *v))
        .unwrap_or_default()
}

/// Tilt of the torso from vertical, degrees, from the direction of the accelerometer (which
/// reads +g along the torso's up axis at rest), averaged over the last perceptions.
fn final_tilt_from_acc(ps: &[Perception]) -> f64 {
    let tail = &ps[ps.len().saturating_sub(FINAL)..];
    let mut sum = [0.0; 3];
    for p in tail {
        let a = p.accelerometer().expect("ACC").value;
        for k in 0..3 {
            sum[k] += a[k];
        }
    }
    let norm = dist(sum, [0.0; 3]);
    if norm == 0.0 {
        return 0.0;
    }
    (sum[2] / norm).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Vector sensor RMS difference (norm of the difference per perception).
fn sensor_rms(
    ours: &[Perception],
    reference: &[Perception],
    get: impl Fn(&Perception) -> Option<[f64; 3]>,
) -> f64 {
    let d: Vec<f64> = ours
        .iter()
        .zip(reference)
        .filter_map(|(o, r)| Some(dist(get(o)?, get(r)?)))
        .collect();
    rms(&d)
}

/// FRP differences over perceptions where both servers report the foot: RMS of the force
/// vector difference and of its vertical (foot z) part alone, N; and the number of
/// (perception, foot) pairs where only one of them reports a contact.
fn frp_diff(ours: &[Perception], reference: &[Perception]) -> (f64, f64, usize) {
    let mut d = Vec::new();
    let mut dz = Vec::new();
    let mut mismatched = 0;
    for (o, r) in ours.iter().zip(reference) {
        for foot in ["lf", "rf"] {
            let f = |p: &Perception| {
                p.force_resistances()
                    .find(|f| f.name == foot)
                    .map(|f| f.force)
            };
            match (f(o), f(r)) {
                (Some(a), Some(b)) => {
                    d.push(dist(a, b));
                    dz.push(a[2] - b[2]);
                }
                (None, None) => {}
                _ => mismatched += 1,
            }
        }
    }
    (rms(&d), rms(&dz), mismatched)
}

fn outcome(tilt: f64) -> &'static str {
    if tilt > TIPPED_DEG {
        "tipped"
    } else {
        "standing"
    }
}

/// Replays one file, prints its row of figures and asserts the target.
fn check(file: &str) {
    let rec = load(file);
    let ours = replay(&rec);
    let reference: Vec<Perception> = std::iter::once(rec.first.clone())
        .chain(rec.steps.iter().map(|(_, p)| p.clone()))
        .collect();
    assert_eq!(ours.len(), reference.len());
    // One perception per cycle, none dropped or repeated: the alignment rests on it.
    for w in ours.windows(2) {
        let (t0, t1) = (w[0].time().expect("time"), w[1].time().expect("time"));
        assert!((t1 - t0 - 0.02).abs() < 1e-6, "{file}: time {t0} then {t1}");
    }

    let per_joint = joint_rms(&ours, &reference, 0);
    let (worst_name, worst_rms) = worst(&per_joint);
    let mean_rms = per_joint.values().sum::<f64>() / per_joint.len().max(1) as f64;
    let early = worst(&joint_rms(&ours, &reference, -1)).1;
    let late = worst(&joint_rms(&ours, &reference, 1)).1;
    let acc = sensor_rms(&ours, &reference, |p| p.accelerometer().map(|s| s.value));
    let gyr = sensor_rms(&ours, &reference, |p| p.gyro().map(|s| s.value));
    let (frp, frp_z, frp_mismatch) = frp_diff(&ours, &reference);
    let (tilt_ours, tilt_ref) = (final_tilt_from_acc(&ours), final_tilt_from_acc(&reference));
    let tilt_truth = ours
        .last()
        .and_then(myquat)
        .map(tilt_deg)
        .unwrap_or(f64::NAN);
    eprintln!(
        "fidelity {file:<10} | joint RMS max {worst_rms:5.2}° ({worst_name}) mean {mean_rms:4.2}° \
         [shift -1: {early:5.2}°, +1: {late:5.2}°] | ACC RMS {acc:5.2} m/s² | GYR RMS {gyr:6.2} °/s \
         | FRP RMS {frp:5.2} N (z {frp_z:5.2} N), contact mismatches {frp_mismatch} | final tilt ours {tilt_ours:5.1}° \
         (truth {tilt_truth:5.1}°) SimSpark {tilt_ref:5.1}°: {} vs {}",
        outcome(tilt_ours),
        outcome(tilt_ref),
    );
    for (name, v) in per_joint.iter().filter(|(_, v)| **v > JOINT_RMS_LIMIT) {
        eprintln!("fidelity {file:<10} |   {name}: {v:.2}°");
    }
    assert!(
        worst_rms <= JOINT_RMS_LIMIT,
        "{file}: joint RMS {worst_rms:.2}° ({worst_name}) over {JOINT_RMS_LIMIT}°"
    );
    // Off by one cycle, a moving joint's RMS would stay under 2° for the slower scripts, so the
    // timing is checked on its own: --simspark-lag must line up best with SimSpark at shift 0.
    if early.min(late) > 0.1 {
        assert!(
            worst_rms < early.min(late),
            "{file}: cycles misaligned: RMS {worst_rms:.2}° at shift 0, {early:.2}° / {late:.2}° at -1 / +1"
        );
    }
    assert_eq!(
        outcome(tilt_ours),
        outcome(tilt_ref),
        "{file}: final tilt {tilt_ours:.1}° vs SimSpark {tilt_ref:.1}°"
    );
}

#[test]
fn stand() {
    check("stand.txt");
}

#[test]
fn arms() {
    check("arms.txt");
}

#[test]
fn squat() {
    check("squat.txt");
}

#[test]
fn topple() {
    check("topple.txt");
}
