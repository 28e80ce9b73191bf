//! BVH reader/writer on generated fixtures: every pitfall of SOURCES.md and located errors.

use spark_motions::BvhErrorKind;
use spark_motions::bvh::{self, Channel};
use spark_motions::skeleton::{Skeleton, forward_kinematics};

/// A two-joint chain with mixed rotation orders, a leaf JOINT with channels, CRLF/CR/LF endings and tabs.
fn fixture(eol: &[&str]) -> String {
    let lines = [
        "HIERARCHY",
        "ROOT Hips",
        "{",
        "\tOFFSET 0 0 0",
        "\tCHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation",
        "\tJOINT Arm",
        "\t{",
        "\t\tOFFSET 1 0 0",
        "\t\tCHANNELS 3 Yrotation Xrotation Zrotation",
        "\t\tJOINT HandEnd",
        "\t\t{",
        "\t\t\tOFFSET 0 2 0",
        "\t\t\tCHANNELS 3 Zrotation Yrotation Xrotation",
        "\t\t}",
        "\t}",
        "}",
        "MOTION",
        "Frames:\t2",
        "Frame Time:\t.0083333",
        "0 0 0 0 0 0 0 0 0 0 0 0",
        "1 2 3 0 0 90 0 0 0 0 0 0",
    ];
    let mut s = String::new();
    for (i, l) in lines.iter().enumerate() {
        s.push_str(l);
        s.push_str(eol[i % eol.len()]);
    }
    s
}

#[test]
fn reads_mixed_endings_tabs_and_orders() {
    let b = bvh::parse(&fixture(&["\r\n", "\n", "\r"])).unwrap();
    assert_eq!(b.joints.len(), 3);
    assert!((b.frame_time - 0.0083333).abs() < 1e-12);
    assert_eq!(
        b.joints[1].channels,
        vec![Channel::Yrot, Channel::Xrot, Channel::Zrot]
    );
    assert_eq!(
        b.joints[2].channels.len(),
        3,
        "leaf JOINT keeps its channels"
    );
    assert_eq!(b.frames[1][..3], [1.0, 2.0, 3.0]);
    // Root turned 90° about Z: the arm offset (1,0,0) points along +Y, the hand 2 further along −X.
    let skel = Skeleton::from_bvh(&b);
    let (mut p, mut r) = (Vec::new(), Vec::new());
    forward_kinematics(&b, &skel, &b.frames[1], &mut p, &mut r);
    assert!(
        (p[1] - nalgebra::Point3::new(1.0, 3.0, 3.0)).norm() < 1e-9,
        "{:?}",
        p[1]
    );
    assert!(
        (p[2] - nalgebra::Point3::new(-1.0, 3.0, 3.0)).norm() < 1e-9,
        "{:?}",
        p[2]
    );
}

#[test]
fn write_then_read_round_trips() {
    let b = bvh::parse(&fixture(&["\n"])).unwrap();
    let again = bvh::parse(&bvh::write(&b)).unwrap();
    assert_eq!(again.joints, b.joints);
    assert_eq!(again.frames, b.frames);
}

#[test]
fn errors_carry_line_numbers() {
    let good = fixture(&["\r\n"]);
    let bad = good.replace("\t\tOFFSET 1 0 0", "\t\tOFFSET 1 x 0");
    let e = bvh::parse(&bad).unwrap_err();
    assert_eq!(e.line, 8);
    assert_eq!(e.kind, BvhErrorKind::BadNumber("x".into()));
    let bad = good.replace(
        "Yrotation Xrotation Zrotation",
        "Yrotation Wrotation Zrotation",
    );
    let e = bvh::parse(&bad).unwrap_err();
    assert_eq!(
        (e.line, e.kind),
        (9, BvhErrorKind::UnknownChannel("Wrotation".into()))
    );
    let truncated: String = good.lines().take(20).map(|l| format!("{l}\n")).collect();
    let e = bvh::parse(&truncated).unwrap_err();
    assert!(
        matches!(
            e.kind,
            BvhErrorKind::ShortMotion {
                values: 12,
                expected: 24,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(e.line, 20);
    let e = bvh::parse(&good.replace("\t}\r\n}", "\t}\r\n")).unwrap_err();
    assert!(e.to_string().starts_with("line "), "{e}");
}

#[test]
fn garbage_never_panics() {
    for s in [
        "",
        "HIERARCHY",
        "HIERARCHY ROOT a { OFFSET 0 0 0 CHANNELS 99",
        "MOTION Frames: -1",
        "HIERARCHY ROOT a { OFFSET 0 0 0 } MOTION Frames: 1 Frame Time: 0",
    ] {
        assert!(bvh::parse(s).is_err(), "{s}");
    }
}
