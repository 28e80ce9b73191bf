//! Retargeting the shared mocap clips: the quality targets.

mod common;

use common::{ALL, load};
use spark_motions::nao::NaoModel;
use spark_motions::quality::QualityReport;
use spark_motions::retarget::{RetargetOptions, retarget_bvh};

fn report(name: &str, ty: u8) -> QualityReport {
    let model = NaoModel::load(ty).unwrap();
    let clip = retarget_bvh(&load(name), &model, &RetargetOptions::default()).unwrap();
    let r = QualityReport::of(&clip, &model);
    println!("{name} type {ty}\n{r}\n");
    r
}

/// The targets as reached (see the crate README): on types 0 and 4, hand and foot error mean
/// <= 2 cm and stance sliding <= 1 cm on every clip, CoM over support in every frame of idle and
/// squats. The waves' and walks' CoM shares are not targets (single stance while walking is dynamic)
/// and are asserted at the measured level to catch regressions.
#[test]
fn measured_quality_does_not_regress() {
    // file, type, foot mean max cm, slide max cm, min CoM share
    let cases = [
        ("cmu_141_16_wave_mb_reexport.bvh", 0, 2.0, 1.0, 0.85),
        ("fair1_wave_hello_animdrawings.bvh", 0, 2.0, 1.0, 1.0),
        ("cmu_10_01_idle_daz_excerpt.bvh", 0, 2.0, 1.0, 1.0),
        ("cmu_13_29_squats_mb_excerpt.bvh", 0, 2.0, 1.0, 1.0),
        ("cmu_02_01_walk_mb.bvh", 0, 2.0, 1.0, 0.40),
        ("cmu_08_08_walk_daz.bvh", 0, 2.0, 1.0, 0.12),
        ("cmu_141_16_wave_mb_reexport.bvh", 4, 2.0, 1.0, 0.85),
        ("fair1_wave_hello_animdrawings.bvh", 4, 2.0, 1.0, 1.0),
        ("cmu_10_01_idle_daz_excerpt.bvh", 4, 2.0, 1.0, 1.0),
        ("cmu_13_29_squats_mb_excerpt.bvh", 4, 2.0, 1.0, 1.0),
        ("cmu_02_01_walk_mb.bvh", 4, 2.0, 1.0, 0.40),
        ("cmu_08_08_walk_daz.bvh", 4, 2.0, 1.0, 0.12),
    ];
    for (f, ty, foot, slide, com) in cases {
        let r = report(f, ty);
        // Met by construction: the solves keep the limits, the speed cap comes last.
        assert_eq!(r.limit_violations, 0, "{f} type {ty}");
        assert_eq!(r.speed_violations, 0, "{f} type {ty}");
        assert!(r.hand_error_mean_cm.unwrap() <= 2.0, "{f} type {ty}: {r}");
        assert!(r.foot_error_mean_cm.unwrap() <= foot, "{f} type {ty}: {r}");
        assert!(r.stance_slide_cm <= slide, "{f} type {ty}: {r}");
        assert!(r.com_support_share >= com, "{f} type {ty}: {r}");
    }
}

#[test]
fn builtin_maps_are_detected_and_guessing_agrees() {
    use spark_motions::retarget::JointMap;
    use spark_motions::skeleton::Skeleton;
    let want = [
        "cmu-motionbuilder",
        "cmu-motionbuilder",
        "cmu-motionbuilder",
        "cmu-daz",
        "cmu-daz",
        "animated-drawings",
    ];
    for (f, w) in ALL.iter().zip(want) {
        let skel = Skeleton::from_bvh(&load(f));
        let m = JointMap::detect(&skel).unwrap();
        assert_eq!(m.convention, w, "{f}");
        let g = spark_motions::retarget::analyse(&skel).into_map().unwrap();
        assert_eq!(
            (g.left.hip.as_str(), g.right.elbow.as_str()),
            (m.left.hip.as_str(), m.right.elbow.as_str()),
            "{f}"
        );
        let toml = format!(
            "convention = \"t\"\nhips = \"{}\"\nneck = \"{}\"\nhead = \"{}\"\n[left]\n{}\n[right]\n{}\n",
            m.hips,
            m.neck,
            m.head,
            side(&m.left),
            side(&m.right)
        );
        let t = JointMap::from_toml(&toml).unwrap();
        assert_eq!(t.left, m.left);
    }
}

fn side(s: &spark_motions::retarget::SideMap) -> String {
    format!(
        "shoulder = \"{}\"\nelbow = \"{}\"\nhand = \"{}\"\nhip = \"{}\"\nknee = \"{}\"\nankle = \"{}\"\ntoe = \"{}\"",
        s.shoulder, s.elbow, s.hand, s.hip, s.knee, s.ankle, s.toe
    )
}

#[test]
fn tpose_frames_and_floor_are_handled() {
    use spark_motions::retarget::{JointMap, SourceTrack};
    use spark_motions::skeleton::Skeleton;
    for (f, tpose) in [
        ("cmu_13_29_squats_mb_excerpt.bvh", true),
        ("cmu_10_01_idle_daz_excerpt.bvh", true),
        ("cmu_141_16_wave_mb_reexport.bvh", false),
        ("fair1_wave_hello_animdrawings.bvh", false),
    ] {
        let b = load(f);
        let m = JointMap::detect(&Skeleton::from_bvh(&b)).unwrap();
        let t = SourceTrack::build(&b, &m, 0.02).unwrap();
        assert_eq!(t.dropped_tpose, tpose, "{f}");
        let head = t.pos[0][t.idx.head].z;
        assert!((1.3..1.9).contains(&head), "{f}: head at {head} m");
    }
    let b = load("cmu_08_08_walk_daz.bvh");
    let m = JointMap::detect(&Skeleton::from_bvh(&b)).unwrap();
    let t = SourceTrack::build(&b, &m, 0.02).unwrap();
    let low = t
        .pos
        .iter()
        .map(|p| p[t.idx.left.ankle].z)
        .fold(f64::INFINITY, f64::min);
    assert!(
        low.abs() < 0.12,
        "floor of 08_08 not removed: lowest ankle {low}"
    );
}

/// Sources standing with their feet planted give clips whose centre of mass is over the support
/// polygon in every frame, on types 0 and 4: the waves, the squats and the idle clip (CMU 141_16
/// at the 60 fps SOURCES.md suggests; at its header's 120 fps its left foot moves at 0.38 m/s for
/// a third of a second, which is no longer standing).
#[test]
fn standing_sources_keep_the_com_over_the_feet_in_every_frame() {
    for ty in [0u8, 4] {
        let model = NaoModel::load(ty).unwrap();
        for (f, fps) in [
            ("fair1_wave_hello_animdrawings.bvh", None),
            ("cmu_13_29_squats_mb_excerpt.bvh", None),
            ("cmu_10_01_idle_daz_excerpt.bvh", None),
            ("cmu_141_16_wave_mb_reexport.bvh", Some(60.0)),
        ] {
            let mut b = load(f);
            if let Some(fps) = fps {
                b.frame_time = 1.0 / fps;
            }
            let clip = retarget_bvh(&b, &model, &RetargetOptions::default()).unwrap();
            let r = QualityReport::of(&clip, &model);
            assert_eq!(r.com_support_share, 1.0, "{f} type {ty}: {r}");
            assert!(r.stance_slide_cm <= 1.0, "{f} type {ty}: {r}");
        }
    }
}
