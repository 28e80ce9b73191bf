//! Retargeted clips of sources that stand with their feet planted play open loop on a real
//! `spark-server` without falling, and `spark-agent clip check` says so, or says that a walk fell.

use std::path::Path;
use std::process::Command;
use std::sync::Arc;

use spark_agent::check::check_clip;
use spark_agent::evaluate::EvalWorld;
use spark_agent::servers::ServerSpec;
use spark_agent::train::RunSettings;
use spark_agent::train::settings::ClipSource;
use spark_motions::nao::NaoModel;
use spark_motions::retarget::{RetargetOptions, retarget_bvh};

fn shared(name: &str) -> String {
    format!("{}/../../shared/mocap/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Retargets a shared clip (at `fps` if given) onto type 0 and writes it into `dir`.
fn retargeted(dir: &Path, name: &str, fps: Option<f64>) -> std::path::PathBuf {
    let text = std::fs::read_to_string(shared(name)).expect("shared clip");
    let mut b = spark_motions::bvh::parse(&text).expect("parses");
    if let Some(f) = fps {
        b.frame_time = 1.0 / f;
    }
    let model = NaoModel::load(0).unwrap();
    let clip = retarget_bvh(&b, &model, &RetargetOptions::default()).expect("retargets");
    let path = dir.join(name.replace(".bvh", ".json"));
    clip.save(&path).expect("saved");
    path
}

/// A fresh debug server per episode, default flags, no log.
fn server() -> ServerSpec {
    ServerSpec {
        binary: spark_e2e::server_binary(),
        flags: Vec::new(),
        log: None,
    }
}

#[test]
fn standing_sources_play_open_loop_without_falling() {
    if !Path::new(&shared("cmu_10_01_idle_daz_excerpt.bvh")).exists() {
        eprintln!("shared clips not available");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let spec = server();
    // Clip, source rate override, lowest share of frames the robot's CoM must be over the feet
    // its force sensors say are down, about 10 points under what the ODE physics gave
    // (2026-12-21: 100, 93, 99, 56, 87 %; 141_16 at its header's 120 fps moves its left foot
    // for a third of a second, so the clip itself has that foot off the ground then).
    for (name, fps, com) in [
        ("fair1_wave_hello_animdrawings.bvh", None, 0.85),
        ("cmu_13_29_squats_mb_excerpt.bvh", None, 0.85),
        ("cmu_10_01_idle_daz_excerpt.bvh", None, 0.85),
        ("cmu_141_16_wave_mb_reexport.bvh", None, 0.45),
        // The rate SOURCES.md suggests for subject 141.
        ("cmu_141_16_wave_mb_reexport.bvh", Some(60.0), 0.75),
    ] {
        let path = retargeted(dir.path(), name, fps);
        let mut settings = RunSettings::new(ClipSource::File(path.clone()));
        let clip = settings.clip.load(0).unwrap();
        settings.max_steps = clip.frames.len();
        let reference = Arc::new(settings.reference().unwrap());
        let report = check_clip(
            &clip,
            reference,
            settings.env_config(None),
            &EvalWorld::Spawn(spec.clone()),
            1,
            None,
        )
        .unwrap();
        println!("{report}");
        let played = &report.episodes[0];
        assert!(!played.fell, "{name} at {fps:?} fps fell:\n{report}");
        assert!(
            played.seconds + 0.05 >= report.clip_seconds,
            "{name}: played {} s of {}",
            played.seconds,
            report.clip_seconds
        );
        assert!(played.robot.com_support_share >= com, "{name}: {report}");
    }
}

#[test]
fn clip_check_reports_a_walk_and_fails_exactly_when_it_fell() {
    if !Path::new(&shared("cmu_02_01_walk_mb.bvh")).exists() {
        eprintln!("shared clips not available");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = retargeted(dir.path(), "cmu_02_01_walk_mb.bvh", None);
    let o = Command::new(env!("CARGO_BIN_EXE_spark-agent"))
        .args(["clip", "check", path.to_str().unwrap(), "--server-bin"])
        .arg(spark_e2e::server_binary())
        .output()
        .expect("spark-agent runs");
    let out = String::from_utf8_lossy(&o.stdout);
    let row = out
        .lines()
        .find(|l| l.starts_with("robot 0"))
        .unwrap_or_else(|| panic!("no robot row:\n{out}"));
    let fell = row.split_whitespace().nth(2) == Some("yes");
    assert_eq!(
        o.status.success(),
        !fell,
        "{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        out.contains("foot slip") && out.contains("CoM share"),
        "{out}"
    );
}

#[test]
fn a_looped_walk_with_a_lead_in_walks_forward_open_loop() {
    if !Path::new(&shared("cmu_02_01_walk_mb.bvh")).exists() {
        eprintln!("shared clips not available");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let clip_path = dir.path().join("walk.json");
    let o = Command::new(env!("CARGO_BIN_EXE_spark-agent"))
        .arg("retarget")
        .arg(shared("cmu_02_01_walk_mb.bvh"))
        .args([
            "--speed",
            "1.15",
            "--loop-gait",
            "6",
            "--lead-in",
            "1.5",
            "--out",
        ])
        .arg(&clip_path)
        .output()
        .expect("spark-agent runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut settings = RunSettings::new(ClipSource::File(clip_path));
    let clip = settings.clip.load(0).unwrap();
    assert_eq!(clip.frames.len(), 75 + 301);
    settings.max_steps = clip.frames.len();
    let reference = Arc::new(settings.reference().unwrap());
    let spec = server();
    let report = spark_agent::evaluate::evaluate(
        &spark_agent::evaluate::Driver::Baseline,
        reference,
        settings.env_config(None),
        &EvalWorld::Spawn(spec),
        1,
        None,
    )
    .unwrap();
    let e = &report.episodes[0];
    println!(
        "{} steps, fell {}, travelled {:.2} m (clip {:.2} m)",
        e.steps, e.fallen, e.travel_m, e.clip_travel_m
    );
    // Measured on the ODE physics (2026-12-23): the baseline alone walks 3.9 s past the lead-in
    // and 0.92 m before it falls (the same walk looped for 10 s walks all 10 s, 2.84 m; at 1.2
    // times the source's speed 2.6 s and 0.66 m: open loop a walk is chaotic, and learning is
    // what keeps it up). The retargeting of before fell in the
    // first step, 0.4 s in, having moved 3 cm. The bar tells a walk from a fall, not one physics
    // constant from another.
    assert!(
        e.steps as f64 * 0.02 > 1.5 + 1.0,
        "fell {:.2} s in, in the lead-in or the first step",
        e.steps as f64 * 0.02
    );
    assert!(e.travel_m > 0.2, "travelled {:.2} m", e.travel_m);
}
