//! The motion subcommands through the real `spark-agent` binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use spark_motions::clip::Clip;

fn agent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spark-agent"))
        .args(args)
        .output()
        .expect("spark-agent runs")
}

fn ok(args: &[&str]) -> String {
    let o = agent(args);
    assert!(
        o.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A fresh scratch directory per test (the tests run in parallel).
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("spark-agent-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

fn shared(name: &str) -> String {
    format!("{}/../../shared/mocap/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(p: &Path) -> (u32, u32) {
    let b = std::fs::read(p).expect("png written");
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        p.display()
    );
    assert_eq!(&b[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

#[test]
fn clip_make_then_info_reports_a_clean_clip() {
    let d = scratch("make");
    let out = d.join("squat.json");
    let made = ok(&["clip", "make", "squat", "--out", s(&out), "--type", "4"]);
    assert!(made.contains("limit violations       0"), "{made}");
    let clip = Clip::load(&out).expect("a valid clip");
    assert_eq!(clip.robot_type, 4);
    assert_eq!(clip.joints.len(), 24);
    assert!(!clip.frames.is_empty());
    let info = ok(&["clip", "info", s(&out)]);
    assert!(info.contains("type 4"), "{info}");
    assert!(info.contains("speed violations       0"), "{info}");
    assert!(info.contains("CoM over support       100.0 %"), "{info}");
}

#[test]
fn clip_make_rejects_an_unknown_kind() {
    let d = scratch("bad-kind");
    let o = agent(&["clip", "make", "cartwheel", "--out", s(&d.join("x.json"))]);
    assert!(!o.status.success());
    assert!(!String::from_utf8_lossy(&o.stderr).is_empty());
}

#[test]
fn retarget_a_shared_clip_and_render_it() {
    let src = shared("cmu_10_01_idle_daz_excerpt.bvh");
    if !Path::new(&src).exists() {
        eprintln!("{src} missing: shared clips not available");
        return;
    }
    let d = scratch("retarget");
    let clip = d.join("idle.json");
    let out = ok(&["retarget", &src, "--out", s(&clip)]);
    assert!(out.contains("cmu-daz convention"), "{out}");
    assert!(out.contains("limit violations       0"), "{out}");
    let c = Clip::load(&clip).expect("a valid clip");
    assert_eq!(c.joints.len(), 22);
    // 351 source frames at 120 fps, the T-pose dropped: 2.9 s at 0.02 s.
    let n = c.frames.len();
    assert!((140..=150).contains(&n), "{n} frames");
    // Nao only: 2 rows of 180 px cells; with the source beside it: 4 rows.
    let sheet = d.join("sheet.png");
    ok(&[
        "clip",
        "render",
        s(&clip),
        "--out",
        s(&sheet),
        "--columns",
        "5",
    ]);
    assert_eq!(png_size(&sheet), (5 * 180, 2 * 180));
    let both = d.join("both.png");
    let curves = d.join("curves.png");
    ok(&[
        "clip",
        "render",
        s(&clip),
        "--out",
        s(&both),
        "--bvh",
        &src,
        "--columns",
        "6",
        "--curves",
        s(&curves),
    ]);
    assert_eq!(png_size(&both), (6 * 180, 4 * 180));
    let (w, h) = png_size(&curves);
    assert!(w > 0 && h > 0);
}

#[test]
fn retarget_fps_override_stretches_the_clip() {
    let src = shared("cmu_141_16_wave_mb_reexport.bvh");
    if !Path::new(&src).exists() {
        eprintln!("{src} missing: shared clips not available");
        return;
    }
    let d = scratch("fps");
    let frames = |args: &[&str], name: &str| {
        let clip = d.join(name);
        let mut a = vec!["retarget", src.as_str(), "--out", s(&clip)];
        a.extend_from_slice(args);
        ok(&a);
        Clip::load(&clip).expect("a valid clip").frames.len()
    };
    let at_120 = frames(&[], "a.json");
    let at_60 = frames(&["--fps", "60"], "b.json");
    // 299 frames: 2.48 s at the header's 120 fps, twice that at 60.
    assert_eq!(at_120, 125);
    assert_eq!(at_60, 249);
    let o = agent(&[
        "retarget",
        &src,
        "--out",
        s(&d.join("c.json")),
        "--fps",
        "0",
    ]);
    assert!(!o.status.success(), "--fps 0 accepted");
}

#[test]
fn retarget_reports_a_missing_file() {
    let d = scratch("missing");
    let o = agent(&[
        "retarget",
        s(&d.join("nope.bvh")),
        "--out",
        s(&d.join("x.json")),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope.bvh"));
}

/// The shared Daz-style idle clip renamed into the issue's anatomical rig
/// (`LeftCollar > LeftShoulder > LeftElbow > LeftWrist`, `LeftHip > LeftKnee > LeftAnkle`,
/// `Chest/Chest2`) at 30 fps, written to `path`; `toes` false drops the feet's End Sites.
fn anatomical_rig(path: &Path, toes: bool) {
    let text =
        std::fs::read_to_string(shared("cmu_10_01_idle_daz_excerpt.bvh")).expect("shared clip");
    let mut b = spark_motions::bvh::parse(&text).expect("shared clip parses");
    let mut names = vec![
        ("hip".to_string(), "Hips".to_string()),
        ("abdomen".into(), "Chest".into()),
        ("chest".into(), "Chest2".into()),
    ];
    for (s, long) in [("l", "Left"), ("r", "Right")] {
        for (a, z) in [
            ("Collar", "Collar"),
            ("Shldr", "Shoulder"),
            ("ForeArm", "Elbow"),
            ("Hand", "Wrist"),
            ("Thigh", "Hip"),
            ("Shin", "Knee"),
            ("Foot", "Ankle"),
        ] {
            names.push((format!("{s}{a}"), format!("{long}{z}")));
        }
    }
    for (old, new) in &names {
        let j = b.joint_index(old).expect("a Daz joint");
        b.joints[j].name = new.clone();
        if !toes && new.ends_with("Ankle") {
            b.joints[j].end_site = None;
        }
    }
    b.frames = b.frames.iter().step_by(4).cloned().collect();
    b.frame_time *= 4.0;
    std::fs::write(path, spark_motions::bvh::write(&b)).expect("rig written");
}

#[test]
fn an_anatomical_rig_retargets_without_a_map_and_writes_its_map() {
    if !Path::new(&shared("cmu_10_01_idle_daz_excerpt.bvh")).exists() {
        eprintln!("shared clips not available");
        return;
    }
    let d = scratch("anatomical");
    let rig = d.join("rig.bvh");
    anatomical_rig(&rig, true);
    let clip = d.join("clip.json");
    let out = ok(&["retarget", s(&rig), "--out", s(&clip)]);
    assert!(out.contains("structure convention"), "{out}");
    assert!(out.contains("chatter"), "{out}");
    let map = d.join("map.toml");
    let wrote = ok(&["retarget", s(&rig), "--write-map", s(&map)]);
    assert!(wrote.contains("complete"), "{wrote}");
    let text = std::fs::read_to_string(&map).expect("map written");
    assert!(text.contains("hand = \"LeftWrist\""), "{text}");
    assert!(text.contains("knee = \"RightKnee\""), "{text}");
    // The written map is a map the retargeting takes.
    ok(&[
        "retarget",
        s(&rig),
        "--map",
        s(&map),
        "--out",
        s(&d.join("again.json")),
    ]);
}

#[test]
fn an_unmappable_rig_is_told_its_chains_and_gets_a_template() {
    if !Path::new(&shared("cmu_10_01_idle_daz_excerpt.bvh")).exists() {
        eprintln!("shared clips not available");
        return;
    }
    let d = scratch("unmappable");
    let rig = d.join("rig.bvh");
    anatomical_rig(&rig, false);
    let o = agent(&["retarget", s(&rig), "--out", s(&d.join("clip.json"))]);
    assert!(!o.status.success(), "a rig without toes retargeted");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("LeftHip > LeftKnee > LeftAnkle") && err.contains("--write-map"),
        "{err}"
    );
    let map = d.join("map.toml");
    let wrote = ok(&["retarget", s(&rig), "--write-map", s(&map)]);
    assert!(wrote.contains("fill in"), "{wrote}");
    let text = std::fs::read_to_string(&map).expect("template written");
    assert!(
        text.contains("toe = \"\"") && text.contains("ankle = \"LeftAnkle\""),
        "{text}"
    );
}

#[test]
fn train_resume_takes_the_runs_clip_and_needs_its_folder() {
    let d = scratch("resume");
    // No --clip: the run's settings name it; a folder without a run says so.
    let o = agent(&["train", "--resume", "--out", s(&d), "--minutes", "0.1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(!err.contains("required arguments"), "{err}");
    assert!(err.contains("run.json"), "{err}");
    // Without --resume the clip is required, and said to be.
    let o = agent(&["train", "--out", s(&d), "--minutes", "0.1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("--clip is required"), "{err}");
    // --resume without the folder it resumes.
    let o = agent(&["train", "--resume", "--minutes", "0.1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--resume needs the run's --out folder"),
        "{err}"
    );
}
