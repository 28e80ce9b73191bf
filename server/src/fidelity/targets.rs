//! The fidelity targets (issue 13), their thresholds in one place. The harness prints them
//! and the end-to-end tests assert them; the thresholds are what the physics is meant to
//! reach, so they move here, nowhere else.
//!
//! Joint figures are the worst joint's RMS over the window (the strict reading of "joint
//! RMS").

use super::report::{FileReport, Kind, Target};

/// A robot standing still after the preamble: its feet's loads differ by at most this, N
/// (SimSpark: 22.6 / 22.6).
pub const SPAWN_LOAD_SPLIT_MAX_N: f64 = 1.0;
/// Standing phase (the 50 cycles before the motion): worst joint RMS, degrees.
pub const STANDING_JOINT_RMS_MAX_DEG: f64 = 0.5;
/// Standing phase: each foot's mean load within this of SimSpark's, N.
pub const STANDING_LOAD_DIFF_MAX_N: f64 = 2.0;
/// The first second of a walk: worst joint RMS, degrees.
pub const WALK_1S_JOINT_RMS_MAX_DEG: f64 = 1.5;
/// The first two seconds of a walk: worst joint RMS, degrees.
pub const WALK_2S_JOINT_RMS_MAX_DEG: f64 = 3.0;
/// A walk's mean foot-strike peak within this fraction of SimSpark's.
pub const STRIKE_PEAK_TOLERANCE: f64 = 0.20;
/// A walk replayed open loop stands for at least this long after it starts, s.
pub const WALK_WITHOUT_FALL_S: f64 = 3.0;
/// A kick sends the ball at least this far toward +x, m.
pub const KICK_BALL_TRAVEL_MIN_M: f64 = 4.0;
/// Scripted recordings (stand, arms, squat, topple): worst joint RMS over the run, degrees.
pub const SCRIPTED_JOINT_RMS_MAX_DEG: f64 = 2.0;
/// Below this worst-joint RMS at a one-cycle shift the alignment is not judged (a robot
/// that barely moves looks the same a cycle off), degrees.
pub const ALIGNMENT_JUDGED_FROM_DEG: f64 = 0.1;

fn target(name: &str, value: Option<f64>, limit: String, pass: impl Fn(f64) -> bool) -> Target {
    Target {
        name: name.to_owned(),
        value,
        limit,
        pass: value.is_some_and(pass),
    }
}

fn window<'a>(f: &'a FileReport, name: &str) -> Option<&'a super::report::Window> {
    f.windows.iter().find(|w| w.name == name && w.complete)
}

/// The targets that apply to `f`'s kind of recording, evaluated.
pub fn evaluate(f: &FileReport) -> Vec<Target> {
    let mut t = Vec::new();
    let split = f.spawn_loads.spark.map(|[l, r]| (l - r).abs());
    t.push(target(
        "spawned robot: |left - right| load, N",
        split,
        format!("<= {SPAWN_LOAD_SPLIT_MAX_N}"),
        |v| v <= SPAWN_LOAD_SPLIT_MAX_N,
    ));
    if f.kind == Kind::Scripted {
        scripted(f, &mut t);
        return t;
    }
    if let (Some(w), Some(loads)) = (window(f, "standing"), &f.standing_loads) {
        t.push(target(
            "standing: worst joint RMS, deg",
            Some(w.joints.worst_deg),
            format!("<= {STANDING_JOINT_RMS_MAX_DEG}"),
            |v| v <= STANDING_JOINT_RMS_MAX_DEG,
        ));
        for (i, foot) in ["left", "right"].iter().enumerate() {
            let diff = match (loads.simspark, loads.spark) {
                (Some(a), Some(b)) => Some((a[i] - b[i]).abs()),
                _ => None,
            };
            t.push(target(
                &format!("standing: {foot} foot load vs SimSpark, N"),
                diff,
                format!("<= {STANDING_LOAD_DIFF_MAX_N}"),
                |v| v <= STANDING_LOAD_DIFF_MAX_N,
            ));
        }
    }
    match f.kind {
        Kind::Walk => walk(f, &mut t),
        Kind::Kick => {
            let travel = f.ball.and_then(|b| b.travel_x.spark);
            t.push(target(
                "kick: ball travel toward +x, m",
                travel,
                format!(">= {KICK_BALL_TRAVEL_MIN_M}"),
                |v| v >= KICK_BALL_TRAVEL_MIN_M,
            ));
        }
        _ => {}
    }
    t
}

fn walk(f: &FileReport, t: &mut Vec<Target>) {
    for (name, window_name, limit) in [
        (
            "walk 1 s: worst joint RMS, deg",
            "motion 1 s",
            WALK_1S_JOINT_RMS_MAX_DEG,
        ),
        (
            "walk 2 s: worst joint RMS, deg",
            "motion 2 s",
            WALK_2S_JOINT_RMS_MAX_DEG,
        ),
    ] {
        t.push(target(
            name,
            window(f, window_name).map(|w| w.joints.worst_deg),
            format!("<= {limit}"),
            |v| v <= limit,
        ));
    }
    let strike = f.heel_strikes.and_then(|h| {
        (h.simspark.count > 0 && h.spark.count > 0)
            .then(|| (h.spark.mean_n - h.simspark.mean_n).abs() / h.simspark.mean_n)
    });
    t.push(target(
        "walk: mean strike peak vs SimSpark, fraction",
        strike,
        format!("<= {STRIKE_PEAK_TOLERANCE}"),
        |v| v <= STRIKE_PEAK_TOLERANCE,
    ));
    // Standing to the end of the recording counts as not falling.
    let walked = match f.torso.fall_s.spark {
        Some(s) => Some(s),
        None => f
            .motion_start
            .map(|w| (f.perceptions.saturating_sub(w) + 1) as f64 * 0.02),
    };
    t.push(target(
        "walk: seconds before a fall (open loop)",
        walked,
        format!(">= {WALK_WITHOUT_FALL_S}"),
        |v| v >= WALK_WITHOUT_FALL_S,
    ));
}

fn scripted(f: &FileReport, t: &mut Vec<Target>) {
    let whole = window(f, "whole run");
    t.push(target(
        "run: worst joint RMS, deg",
        whole.map(|w| w.joints.worst_deg),
        format!("<= {SCRIPTED_JOINT_RMS_MAX_DEG}"),
        |v| v <= SCRIPTED_JOINT_RMS_MAX_DEG,
    ));
    let a = f.alignment;
    let off = a.early_deg.min(a.late_deg);
    let name = "run: alignment margin (best shift - aligned), deg";
    if off > ALIGNMENT_JUDGED_FROM_DEG {
        // Aligned best: the margin to the best shifted alignment must be positive.
        t.push(target(name, Some(off - a.aligned_deg), "> 0".into(), |v| {
            v > 0.0
        }));
    } else {
        t.push(Target {
            name: name.to_owned(),
            value: None,
            limit: format!("not judged: shifted RMS under {ALIGNMENT_JUDGED_FROM_DEG}°"),
            pass: true,
        });
    }
    let tipped = |deg: f64| deg > super::metrics::TIPPED_DEG;
    t.push(target(
        "run: ends standing/tipped as SimSpark (tilt diff, deg)",
        Some((f.final_tilt.spark - f.final_tilt.simspark).abs()),
        format!(
            "same side of {}° (SimSpark {})",
            super::metrics::TIPPED_DEG,
            super::metrics::outcome(f.final_tilt.simspark)
        ),
        |_| tipped(f.final_tilt.spark) == tipped(f.final_tilt.simspark),
    ));
}
