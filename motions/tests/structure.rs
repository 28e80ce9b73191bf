//! Joint maps found from a skeleton's structure: the shared clips renamed and restructured into
//! other rigs' conventions (Mixamo, game engine, anatomical names at 30 fps, names that say
//! nothing) map without a map file onto the same points, and a skeleton that cannot be mapped gets
//! an error naming the chains found and a template to fill in.

mod common;

use common::{decimate, load, prune, rename, reread};
use spark_motions::MotionError;
use spark_motions::bvh::Bvh;
use spark_motions::nao::NaoModel;
use spark_motions::quality::QualityReport;
use spark_motions::retarget::{JointMap, RetargetOptions, analyse, retarget_bvh};
use spark_motions::skeleton::Skeleton;

/// The rest positions of every role of a map (hips, neck, head, then each side's seven).
fn role_points(b: &Bvh, m: &JointMap) -> Vec<[f64; 3]> {
    let skel = Skeleton::from_bvh(b);
    let rest = skel.rest_positions();
    let idx = m.resolve(&skel).expect("the map resolves");
    let side = |s: &spark_motions::retarget::map::SideIdx| {
        [s.shoulder, s.elbow, s.hand, s.hip, s.knee, s.ankle, s.toe]
    };
    [idx.hips, idx.neck, idx.head]
        .into_iter()
        .chain(side(&idx.left))
        .chain(side(&idx.right))
        .map(|i| [rest[i].x, rest[i].y, rest[i].z])
        .collect()
}

/// Maps `rig` without a map, checks it lands on the points `canonical` maps on `original`, and
/// retargets it with the quality the shared clips have.
fn maps_like(name: &str, rig: &Bvh, original: &Bvh, canonical: &JointMap) {
    let skel = Skeleton::from_bvh(rig);
    let draft = analyse(&skel);
    assert_eq!(draft.problem, None, "{name}: {:?}", draft.chains);
    let found = JointMap::detect(&skel).unwrap_or_else(|e| panic!("{name}: {e}"));
    let (got, want) = (role_points(rig, &found), role_points(original, canonical));
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        let d = ((g[0] - w[0]).powi(2) + (g[1] - w[1]).powi(2) + (g[2] - w[2]).powi(2)).sqrt();
        assert!(
            d < 1e-9,
            "{name}: role {k} at {g:?}, the original's at {w:?} ({found:?})"
        );
    }
    let model = NaoModel::load(0).unwrap();
    let clip = retarget_bvh(rig, &model, &RetargetOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let q = QualityReport::of(&clip, &model);
    println!("{name} ({} convention)\n{q}\n", found.convention);
    assert!(q.hand_error_mean_cm.unwrap() <= 2.0, "{name}: {q}");
    assert!(q.foot_error_mean_cm.unwrap() <= 2.0, "{name}: {q}");
    assert!(q.smoothness.reversals_per_s <= 1.0, "{name}: {q}");
}

#[test]
fn the_shared_clips_map_by_structure_onto_their_conventions() {
    for (f, want) in [
        ("cmu_13_29_squats_mb_excerpt.bvh", "cmu-motionbuilder"),
        ("cmu_10_01_idle_daz_excerpt.bvh", "cmu-daz"),
        ("fair1_wave_hello_animdrawings.bvh", "animated-drawings"),
    ] {
        let b = load(f);
        let m = JointMap::detect(&Skeleton::from_bvh(&b)).unwrap();
        assert_eq!(m.convention, want, "{f}");
    }
}

#[test]
fn mixamo_names_map_without_a_map() {
    let original = load("fair1_wave_hello_animdrawings.bvh");
    let mut rig = original.clone();
    for j in &mut rig.joints {
        j.name = format!("mixamorig:{}", j.name);
    }
    maps_like(
        "mixamo",
        &reread(&rig),
        &original,
        &JointMap::animated_drawings(),
    );
}

#[test]
fn game_engine_names_map_without_a_map() {
    let original = load("cmu_13_29_squats_mb_excerpt.bvh");
    let mut rig = original.clone();
    let mut pairs: Vec<(String, String)> = [
        ("Hips", "pelvis"),
        ("LowerBack", "spine_01"),
        ("Spine", "spine_02"),
        ("Spine1", "spine_03"),
        ("Neck", "neck_01"),
        ("Neck1", "neck_02"),
        ("Head", "head"),
    ]
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .to_vec();
    for (long, s) in [("Left", "l"), ("Right", "r")] {
        let short = &long[..1];
        pairs.extend([
            (format!("{short}HipJoint"), format!("thigh_root_{s}")),
            (format!("{long}UpLeg"), format!("thigh_{s}")),
            (format!("{long}Leg"), format!("calf_{s}")),
            (format!("{long}Foot"), format!("foot_{s}")),
            (format!("{long}ToeBase"), format!("ball_{s}")),
            (format!("{long}Shoulder"), format!("clavicle_{s}")),
            (format!("{long}Arm"), format!("upperarm_{s}")),
            (format!("{long}ForeArm"), format!("lowerarm_{s}")),
            (format!("{long}Hand"), format!("hand_{s}")),
            (format!("{long}FingerBase"), format!("index_metacarpal_{s}")),
            (format!("{long}HandIndex1"), format!("index_01_{s}")),
            (format!("{short}Thumb"), format!("thumb_01_{s}")),
        ]);
    }
    rename(&mut rig, &pairs);
    maps_like(
        "game engine",
        &reread(&rig),
        &original,
        &JointMap::cmu_motionbuilder(),
    );
}

/// `LeftCollar > LeftShoulder > LeftElbow > LeftWrist`, `LeftHip > LeftKnee > LeftAnkle`,
/// `Chest/Chest2`, no fingers or eyes, 30 fps: the rig of the issue's report.
#[test]
fn anatomical_names_at_30_fps_map_without_a_map() {
    let original = load("cmu_10_01_idle_daz_excerpt.bvh");
    let mut rig = original.clone();
    for side in ["l", "r"] {
        for finger in ["Thumb1", "Index1", "Ring1", "Pinky1"] {
            prune(&mut rig, &format!("{side}{finger}"), false);
        }
        prune(&mut rig, &format!("{side}Mid1"), true);
    }
    prune(&mut rig, "leftEye", false);
    prune(&mut rig, "rightEye", true);
    let mut pairs: Vec<(String, String)> = [
        ("hip", "Hips"),
        ("abdomen", "Chest"),
        ("chest", "Chest2"),
        ("neck", "Neck"),
        ("head", "Head"),
    ]
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .to_vec();
    for (s, long) in [("l", "Left"), ("r", "Right")] {
        for (a, b) in [
            ("Collar", "Collar"),
            ("Shldr", "Shoulder"),
            ("ForeArm", "Elbow"),
            ("Hand", "Wrist"),
            ("Buttock", "Buttock"),
            ("Thigh", "Hip"),
            ("Shin", "Knee"),
            ("Foot", "Ankle"),
        ] {
            pairs.push((format!("{s}{a}"), format!("{long}{b}")));
        }
    }
    rename(&mut rig, &pairs);
    let rig = reread(&decimate(&rig, 4));
    assert!((1.0 / rig.frame_time - 30.0).abs() < 0.01);
    // The canonical map's hand is the Daz hand, which the anatomical rig calls the wrist.
    maps_like("anatomical", &rig, &original, &JointMap::cmu_daz());
}

/// Names that say nothing: geometry alone finds the limbs and tells left from right.
#[test]
fn meaningless_names_map_by_geometry_alone() {
    let original = load("cmu_08_08_walk_daz.bvh");
    let mut rig = original.clone();
    for (i, j) in rig.joints.iter_mut().enumerate() {
        j.name = format!("Bone{i:03}");
    }
    maps_like("opaque", &reread(&rig), &original, &JointMap::cmu_daz());
}

#[test]
fn an_unmappable_skeleton_names_its_chains_and_gets_a_template() {
    // Feet without toes or End Sites: nothing says which way is forward or where the toe is.
    let mut rig = load("cmu_13_29_squats_mb_excerpt.bvh");
    prune(&mut rig, "LeftToeBase", false);
    prune(&mut rig, "RightToeBase", false);
    let rig = reread(&rig);
    let skel = Skeleton::from_bvh(&rig);
    let err = JointMap::detect(&skel).expect_err("no toes: not mappable");
    let text = err.to_string();
    assert!(matches!(err, MotionError::Unmappable { .. }), "{text}");
    assert!(
        text.contains("LeftUpLeg > LeftLeg > LeftFoot") && text.contains("--write-map"),
        "{text}"
    );
    let draft = analyse(&skel);
    let template = draft.template(&skel);
    assert!(template.contains("toe = \"\""), "{template}");
    assert!(template.contains("hip = \"LeftUpLeg\""), "{template}");
    // Filled in by hand (here: the ankles' parents as toes, only to show the form reads back),
    // the template is a map.
    let filled = template
        .replacen("toe = \"\"", "toe = \"LeftLeg\"", 1)
        .replacen("toe = \"\"", "toe = \"RightLeg\"", 1);
    let m = JointMap::from_toml(&filled).unwrap_or_else(|e| panic!("{e}\n{filled}"));
    m.resolve(&skel).expect("the filled template resolves");
}

#[test]
fn the_template_of_a_mappable_skeleton_is_its_map() {
    let b = load("fair1_wave_hello_animdrawings.bvh");
    let skel = Skeleton::from_bvh(&b);
    let draft = analyse(&skel);
    let m = JointMap::from_toml(&draft.template(&skel)).unwrap();
    assert_eq!(
        role_points(&b, &m),
        role_points(&b, &JointMap::animated_drawings())
    );
}
