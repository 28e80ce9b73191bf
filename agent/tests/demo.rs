//! The main job through the real binaries: `spark-agent demo` takes a shared motion capture
//! BVH to a learned policy (retarget, open-loop check on a real server, A3C, evaluation,
//! pictures), here with a few seconds of training.

use std::path::Path;
use std::process::Command;

fn shared(name: &str) -> String {
    format!("{}/../../shared/mocap/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_demo_goes_from_a_bvh_to_an_evaluated_policy() {
    let bvh = shared("fair1_wave_hello_animdrawings.bvh");
    if !Path::new(&bvh).exists() {
        eprintln!("shared clips not available");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let o = Command::new(env!("CARGO_BIN_EXE_spark-agent"))
        .args(["--server-bin"])
        .arg(spark_e2e::server_binary())
        .args(["demo", "--bvh", &bvh, "--minutes", "0.1", "--out"])
        .arg(&out)
        .output()
        .expect("spark-agent runs");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "demo failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // Each stage left its result.
    for file in [
        "clip.json",
        "retarget_sheet.png",
        "checkpoint/model.safetensors",
        "progress.csv",
        "learning_curve.png",
        "eval/episode-0.json",
        "eval/motion_sheet.png",
        "eval/reference_sheet.png",
    ] {
        assert!(out.join(file).is_file(), "{file} missing:\n{stdout}");
    }
    // The clip check played the retargeted wave on a server and it stood.
    assert!(stdout.contains("played open loop 1 time(s)"), "{stdout}");
    let robot = stdout
        .lines()
        .find(|l| l.starts_with("robot 0"))
        .unwrap_or_else(|| panic!("no check line:\n{stdout}"));
    assert_eq!(robot.split_whitespace().nth(2), Some("no"), "{robot}");
    // The whole 7 s clip is evaluated, for the policy and the baseline, without a fall.
    for label in ["policy:", "open-loop baseline:"] {
        let line = stdout
            .lines()
            .find(|l| l.starts_with(label))
            .unwrap_or_else(|| panic!("no {label} line:\n{stdout}"));
        assert!(line.contains("of 7.0 s"), "{line}");
        assert!(line.contains("falls 0%"), "{line}");
    }
}
