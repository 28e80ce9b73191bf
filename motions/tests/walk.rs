//! Retargeting the shared walks: a foot stands in every frame, the double supports are there, a
//! gait cycle repeats into a walk longer than the capture, and the CoM sways over the feet.

mod common;

use common::load;
use spark_motions::clip::Clip;
use spark_motions::nao::NaoModel;
use spark_motions::quality::QualityReport;
use spark_motions::retarget::{
    GaitCycle, JointMap, RetargetOptions, SourceTrack, retarget_bvh, source_track,
};
use spark_motions::skeleton::Skeleton;

const WALK: &str = "cmu_02_01_walk_mb.bvh";

fn track(opts: &RetargetOptions) -> SourceTrack {
    let b = load(WALK);
    let map = JointMap::detect(&Skeleton::from_bvh(&b)).unwrap();
    source_track(&b, &map, opts).unwrap()
}

/// Contacts of a clip as one letter a frame: B both, L, R, - neither.
fn pattern(clip: &Clip) -> String {
    clip.frames
        .iter()
        .map(|f| match f.contacts.map(|c| (c.left, c.right)) {
            Some((true, true)) => 'B',
            Some((true, false)) => 'L',
            Some((false, true)) => 'R',
            _ => '-',
        })
        .collect()
}

#[test]
fn a_walk_stands_on_a_foot_in_every_frame_and_changes_feet_through_double_support() {
    let model = NaoModel::load(0).unwrap();
    let clip = retarget_bvh(&load(WALK), &model, &RetargetOptions::default()).unwrap();
    let p = pattern(&clip);
    println!("{p}");
    // Before: the floor was the clip's lowest ankle, and the rising floor of the capture left the
    // last 32 frames standing on neither foot; push-off was counted as lifted, so the feet
    // changed through 3-8 frames of neither.
    assert!(!p.contains('-'), "a frame with neither foot standing: {p}");
    let changes: Vec<(char, char)> = p
        .chars()
        .zip(p.chars().skip(1))
        .filter(|(a, b)| a != b)
        .collect();
    assert!(
        changes
            .iter()
            .all(|c| matches!(c, ('L', 'B') | ('B', 'R') | ('R', 'B') | ('B', 'L'))),
        "the feet change without a double support: {changes:?}"
    );
    // Five steps in 2.9 s.
    let steps = changes.iter().filter(|c| c.0 == 'B').count();
    assert!(steps >= 4, "{steps} steps: {p}");
}

#[test]
fn a_gait_cycle_repeats_into_a_longer_walk_that_keeps_advancing() {
    let src = track(&RetargetOptions::default());
    let cycle = GaitCycle::find(&src).expect("02_01 has a gait cycle");
    // A cycle of 02_01 is two steps, about 1.1 s (55-57 frames at 50 per second).
    assert!((50..=62).contains(&cycle.len()), "{cycle:?}");
    let opts = RetargetOptions {
        loop_seconds: Some(8.0),
        ..RetargetOptions::default()
    };
    let long = track(&opts);
    assert_eq!(long.len(), 401);
    let model = NaoModel::load(0).unwrap();
    let clip = spark_motions::retarget::retarget(&long, &model, &opts).unwrap();
    let p = pattern(&clip);
    assert!(!p.contains('-'), "{p}");
    // The torso advances at the same pace in every cycle after the first (which starts from
    // rest: the pendulum plan sets off more slowly).
    let y = |k: usize| {
        let t = clip.frames[k].torso.unwrap();
        nalgebra::Vector2::new(t.position[0], t.position[1])
    };
    let per_cycle: Vec<f64> = (0..6)
        .map(|c| (y((c + 1) * cycle.len()) - y(c * cycle.len())).norm())
        .collect();
    println!("advance per cycle {per_cycle:?}");
    assert!(per_cycle[0] > 0.2, "{per_cycle:?}");
    for a in &per_cycle[1..] {
        assert!(
            (a - per_cycle[1]).abs() < 0.01 && *a > per_cycle[0],
            "{per_cycle:?}"
        );
    }
    // A seam does not jump: no joint moves further across it than the motors allow in a frame.
    let q = QualityReport::of(&clip, &model);
    println!("{q}");
    assert_eq!(q.speed_violations, 0);
    assert!(q.smoothness.reversals_per_s <= 1.0, "{q}");
    assert!(q.stance_slide_cm <= 1.0, "{q}");
}

#[test]
fn a_walk_played_faster_covers_the_same_ground_in_less_time() {
    let model = NaoModel::load(0).unwrap();
    let b = load(WALK);
    let normal = retarget_bvh(&b, &model, &RetargetOptions::default()).unwrap();
    let fast = retarget_bvh(
        &b,
        &model,
        &RetargetOptions {
            speed: 1.25,
            ..RetargetOptions::default()
        },
    )
    .unwrap();
    let n = normal.frames.len() as f64;
    let f = fast.frames.len() as f64;
    assert!((n / f - 1.25).abs() < 0.03, "{n} and {f} frames");
    let bad = RetargetOptions {
        speed: 0.0,
        ..RetargetOptions::default()
    };
    let e = retarget_bvh(&b, &model, &bad).unwrap_err().to_string();
    assert!(e.contains("speed"), "{e}");
}

#[test]
fn a_lead_in_holds_the_first_pose_and_the_walk_shifts_its_weight_there() {
    let model = NaoModel::load(0).unwrap();
    let opts = RetargetOptions {
        loop_seconds: Some(4.0),
        lead_in: 1.0,
        ..RetargetOptions::default()
    };
    let clip = retarget_bvh(&load(WALK), &model, &opts).unwrap();
    assert_eq!(clip.frames.len(), 50 + 201);
    // Both feet stand through the lead-in, and they do not move.
    let feet = |k: usize| {
        let e = clip.frames[k].effectors.unwrap();
        (e.left_foot, e.right_foot)
    };
    let p = pattern(&clip);
    assert!(p[..50].chars().all(|c| c == 'B'), "{p}");
    let (l0, r0) = feet(0);
    let (l1, r1) = feet(49);
    let moved = |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    assert!(
        moved(l0, l1) < 0.01 && moved(r0, r1) < 0.01,
        "feet slid in the lead-in"
    );
    // The torso moves across, towards the foot that will stand, before the other lifts: the
    // pendulum plan starts the weight shift ahead of the step.
    let x = |k: usize| clip.frames[k].torso.unwrap().position;
    let first_single = p.find(['L', 'R']).unwrap();
    let standing = if p.as_bytes()[first_single] == b'L' {
        l1
    } else {
        r1
    };
    let towards = |k: usize| {
        let t = x(k);
        ((t[0] - standing[0]).powi(2) + (t[1] - standing[1]).powi(2)).sqrt()
    };
    assert!(
        towards(first_single) < towards(0) - 0.01,
        "torso {:.3} m from the standing foot at the start, {:.3} m when the other lifts",
        towards(0),
        towards(first_single)
    );
}
