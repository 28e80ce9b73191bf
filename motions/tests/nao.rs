//! Nao model, FK, IK, BVH export and hand-made clips.

use nalgebra::{Isometry3, Point3};
use spark_motions::bvh;
use spark_motions::handmade::{Handmade, make};
use spark_motions::nao::{NaoModel, to_bvh};
use spark_motions::quality::QualityReport;
use spark_motions::skeleton::{Skeleton, forward_kinematics};

#[test]
fn models_of_all_types() {
    for t in 0..=4u8 {
        let m = NaoModel::load(t).unwrap();
        assert_eq!(m.joints.len(), if t == 4 { 24 } else { 22 });
        assert!(
            (m.stand_height - [0.385, 0.42164, 0.385, 0.440737, 0.385][t as usize]).abs() < 1e-5,
            "type {t}: {}",
            m.stand_height
        );
    }
    assert!(NaoModel::load(5).is_err());
}

#[test]
fn fk_follows_the_sign_conventions() {
    let m = NaoModel::load(0).unwrap();
    let mut a = vec![0.0; m.joints.len()];
    // lj3 > 0 swings the thigh forward: the knee moves to +y.
    a[m.joint_index("rlj3").unwrap()] = 0.5;
    // aj1 = −90° points the arm down.
    a[m.joint_index("laj1").unwrap()] = -std::f64::consts::FRAC_PI_2;
    let d = m.deltas(&Isometry3::identity(), &a);
    assert!(m.site(&d, m.leg(true).middle).y > 0.04);
    let hand = m.site(&d, m.arm(false).end);
    assert!(hand.z < -0.1 && hand.y.abs() < 0.02, "{hand:?}");
    let com = m.com(&m.deltas(&Isometry3::identity(), &vec![0.0; m.joints.len()]));
    assert!((m.bodies.iter().map(|b| b.mass).sum::<f64>() - 4.607).abs() < 0.01);
    assert!(com.x.abs() < 1e-9);
}

#[test]
fn bvh_export_reproduces_the_anchors() {
    for t in [0u8, 4] {
        let m = NaoModel::load(t).unwrap();
        let mut a = vec![0.0; m.joints.len()];
        for (k, j) in m.joints.iter().enumerate() {
            a[k] = 0.3 * j.min + 0.5 * j.max;
        }
        let torso = Isometry3::translation(0.1, 0.2, 0.35);
        let b = bvh::parse(&bvh::write(&to_bvh(
            &m,
            &[torso],
            std::slice::from_ref(&a),
            0.02,
        )))
        .unwrap();
        let skel = Skeleton::from_bvh(&b);
        let (mut p, mut r) = (Vec::new(), Vec::new());
        forward_kinematics(&b, &skel, &b.frames[0], &mut p, &mut r);
        let d = m.deltas(&torso, &a);
        for j in &m.joints {
            let want = d[j.parent] * j.anchor;
            let got = p[b.joint_index(&j.name).unwrap()];
            // BVH axes: (x, z, −y) of the Nao's.
            let got = Point3::new(got.x, -got.z, got.y);
            assert!(
                (want - got).norm() < 1e-5,
                "type {t} {}: {want:?} vs {got:?}",
                j.name
            );
        }
        let ch = |n: &str| b.joints[b.joint_index(n).unwrap()].channels.len();
        assert_eq!(ch("rlj3"), 1);
        assert_eq!(ch("rlj1"), 1);
    }
}

#[test]
fn handmade_clips_are_stable_and_legal() {
    for t in [0u8, 4] {
        let m = NaoModel::load(t).unwrap();
        for k in [
            Handmade::Wave,
            Handmade::HandsOpposite,
            Handmade::Squat,
            Handmade::WalkInPlace,
        ] {
            let c = make(k, &m);
            let json = c.to_json().unwrap();
            let back = spark_motions::clip::Clip::from_json(&json).unwrap();
            assert_eq!(back.frames.len(), c.frames.len());
            let r = QualityReport::of(&c, &m);
            assert_eq!(r.limit_violations, 0, "{k:?}");
            assert_eq!(r.speed_violations, 0, "{k:?}");
            assert_eq!(r.com_support_share, 1.0, "{k:?} type {t}: {r}");
            assert!(r.penetration_cm < 0.1, "{k:?}: {r}");
            assert!(r.stance_slide_cm < 1.0, "{k:?}: {r}");
        }
    }
}

/// The ankle site lies on the roll axis right under the pitch axis (5 mm apart on every type), so foot
/// pitch and roll barely move it: type 4's lj6 anchor sits 1.8 cm behind the pitch axis, and using it as the ankle coupled every
/// ankle target with the foot's pitch (fair1 wave on type 4: foot error 3.6 cm, sliding 9.7 cm).
#[test]
fn ankle_site_is_under_the_pitch_axis() {
    for t in 0..=4u8 {
        let m = NaoModel::load(t).unwrap();
        for right in [false, true] {
            let p = if right { "r" } else { "l" };
            let zero = vec![0.0; m.joints.len()];
            let rest = m.site(&m.deltas(&Isometry3::identity(), &zero), m.leg(right).end);
            let mut a = zero.clone();
            a[m.joint_index(&format!("{p}lj5")).unwrap()] = 0.6;
            a[m.joint_index(&format!("{p}lj6")).unwrap()] = 0.3;
            let moved = m.site(&m.deltas(&Isometry3::identity(), &a), m.leg(right).end);
            // 0.6 rad of pitch on the 5 mm lever between the axes; roll does not move it.
            assert!(
                (moved - rest).norm() < 0.6 * 5.5e-3,
                "type {t} {p}: {rest} -> {moved}"
            );
        }
    }
}
