//! Fidelity against the real SimSpark: `spark-server fidelity --json` replays each recording
//! of `../shared/reference/trajectories/` against the real server binary (it starts it as a
//! child with SimSpark's timing) and every target it reports for that kind of recording must
//! be met. The thresholds are in one place, `spark_server::fidelity::targets`.
//!
//! The scripted recordings (stand, arms, squat, topple) get whole-run figures; the walks and
//! the kick get the standing phase, the first seconds of the motion, foot strikes, the torso
//! track and the ball. Each test prints its file's report, so a failure shows every figure.

use std::process::Command;

use spark_e2e::{server_binary, trajectory};
use spark_server::fidelity::report::{FileReport, Kind, Report};

/// Runs the harness over `files` with `server_flags` for the server under test.
fn harness(files: &[&str], server_flags: &[&str]) -> Report {
    let out = Command::new(server_binary())
        .arg("fidelity")
        .arg("--json")
        .args(files.iter().map(|f| trajectory(f)))
        .arg("--")
        .args(server_flags)
        .env("RUST_LOG", "warn")
        .output()
        .expect("run spark-server fidelity");
    assert!(
        out.status.success(),
        "spark-server fidelity {files:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "the harness's JSON does not parse ({e}):\n{}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// The targets `f` misses, one line each.
fn missed(f: &FileReport) -> Vec<String> {
    f.targets
        .iter()
        .filter(|t| !t.pass)
        .map(|t| format!("{}: {:?} (target {})", t.name, t.value, t.limit))
        .collect()
}

/// Replays `file`, checks it was understood as `kind`, prints the report and asserts every
/// target.
fn check(file: &str, kind: Kind) {
    let report = harness(&[file], &[]);
    eprintln!("{}", report.table());
    let [f] = report.files.as_slice() else {
        panic!("one report for one file: {report:?}");
    };
    assert_eq!(f.kind, kind, "{file}");
    // One perception per recorded one, the trainer's timing found from the recording.
    assert_eq!(f.perceptions, expected_perceptions(file));
    assert!(!f.targets.is_empty());
    let missed = missed(f);
    assert!(
        missed.is_empty(),
        "{file}: {} of {} targets missed:\n  {}",
        missed.len(),
        f.targets.len(),
        missed.join("\n  ")
    );
}

/// Perceptions in a recording (its `P` lines).
fn expected_perceptions(file: &str) -> usize {
    std::fs::read_to_string(trajectory(file))
        .expect("recording")
        .lines()
        .filter(|l| l.starts_with("P\t"))
        .count()
}

#[test]
fn stand() {
    check("stand.txt", Kind::Scripted);
}

#[test]
fn arms() {
    check("arms.txt", Kind::Scripted);
}

#[test]
fn squat() {
    check("squat.txt", Kind::Scripted);
}

#[test]
fn topple() {
    check("topple.txt", Kind::Scripted);
}

#[test]
fn walk_t0() {
    check("walk_t0.txt", Kind::Walk);
}

#[test]
fn walk_t1() {
    check("walk_t1.txt", Kind::Walk);
}

#[test]
fn walk_t2() {
    check("walk_t2.txt", Kind::Walk);
}

#[test]
fn walk_t3() {
    check("walk_t3.txt", Kind::Walk);
}

#[test]
fn walk_t4() {
    check("walk_t4.txt", Kind::Walk);
}

#[test]
fn kick_t0() {
    check("kick_t0.txt", Kind::Kick);
}

/// The tests above cover every shared recording: a new one needs a test of its own.
#[test]
fn every_shared_recording_has_a_test() {
    let source = include_str!("fidelity.rs");
    let dir = trajectory("");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".txt"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "{files:?}");
    for f in &files {
        assert!(
            source.contains(&format!("check(\"{f}\"")),
            "no fidelity test replays {f}"
        );
    }
}

/// The targets tell a wrong model: with every motor's force limit halved (FMax 5 N·m
/// instead of 10) the walk misses its first-second and no-fall targets, and its joints over
/// the first second are further from SimSpark's than the real model's.
#[test]
fn a_deliberately_wrong_model_fails_the_targets() {
    let right = harness(&["walk_t0.txt"], &[]);
    let wrong = harness(&["walk_t0.txt"], &["--joint-fmax", "5"]);
    eprintln!("{}", wrong.table());
    let (right, wrong) = (&right.files[0], &wrong.files[0]);
    assert_eq!(wrong.server_flags, ["--joint-fmax", "5"]);
    let failed = |f: &FileReport, name: &str| {
        f.targets
            .iter()
            .find(|t| t.name.starts_with(name))
            .is_some_and(|t| !t.pass)
    };
    for name in ["walk 1 s: worst joint RMS", "walk: seconds before a fall"] {
        assert!(failed(wrong, name), "FMax 5 passes {name:?}");
    }
    let first_second = |f: &FileReport| {
        f.windows
            .iter()
            .find(|w| w.name == "motion 1 s")
            .map(|w| w.joints.worst_deg)
            .expect("a first second of walking")
    };
    assert!(
        first_second(wrong) > first_second(right) + 1.0,
        "FMax 5 walks {:.2}° from SimSpark, the model {:.2}°",
        first_second(wrong),
        first_second(right)
    );
}
