//! The per-frame retargeting solve.

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

use super::arms::ArmSolver;
use super::balance;
use super::legs::{
    BLEND, Balance, LegSolver, LegTargets, ankle_clearance, flat_swing, foot_rot, lower_torso,
    replant, sole_offsets,
};
use super::map::{JointMap, SideIdx};
use super::source::{SourceTrack, torso_frame};
use super::{speed, zmp};
use crate::bvh::Bvh;
use crate::clip::{Clip, Contacts, DT, Effectors, Frame, TorsoPose, arr};
use crate::error::MotionError;
use crate::nao::{IkSolver, LimbSites, NaoModel, window};

/// Retargeting options.
#[derive(Debug, Clone, PartialEq)]
pub struct RetargetOptions {
    /// Joint map; `None` = built-in by detection, else guessed from names.
    pub map: Option<JointMap>,
    /// IK settings.
    pub ik: IkSolver,
    /// Keep the centre of mass over the support polygon where both feet stand, and where one stands
    /// while the source stands still (shifting it over that foot in time: see `retarget::balance`).
    pub balance: bool,
    /// Inner margin of the support polygon used for balancing (m).
    pub support_margin: f64,
    /// Clip name (defaults to the caller's choice).
    pub name: String,
    /// Source description stored in the clip.
    pub source: Option<String>,
    /// How many times faster than the source the clip plays (1 = the source's timing).
    pub speed: f64,
    /// Repeat the source's middle gait cycle for this many seconds of clip (a walk longer than its
    /// capture; see `retarget::gait`).
    pub loop_seconds: Option<f64>,
    /// Seconds the first pose is held before the motion starts (see `retarget::gait::lead_in`).
    pub lead_in: f64,
}

impl Default for RetargetOptions {
    fn default() -> Self {
        RetargetOptions {
            map: None,
            ik: IkSolver::default(),
            balance: true,
            support_margin: 0.012,
            name: "clip".into(),
            source: None,
            speed: 1.0,
            loop_seconds: None,
            lead_in: 0.0,
        }
    }
}

/// Reads, maps and retargets a BVH file.
pub fn retarget_bvh(
    bvh: &Bvh,
    model: &NaoModel,
    opts: &RetargetOptions,
) -> Result<Clip, MotionError> {
    let map = match &opts.map {
        Some(m) => m.clone(),
        None => JointMap::detect(&crate::skeleton::Skeleton::from_bvh(bvh))?,
    };
    tracing::debug!(convention = %map.convention, "joint map");
    retarget(&source_track(bvh, &map, opts)?, model, opts)
}

/// The source track a retargeting with `opts` solves: sampled at the clip's frame time times
/// `opts.speed`, its gait cycle repeated where `opts.loop_seconds` asks.
pub fn source_track(
    bvh: &Bvh,
    map: &JointMap,
    opts: &RetargetOptions,
) -> Result<SourceTrack, MotionError> {
    if !(opts.speed.is_finite() && opts.speed > 0.0) {
        return Err(MotionError::Invalid(format!(
            "speed {}: expected a positive number",
            opts.speed
        )));
    }
    if !(opts.lead_in.is_finite() && opts.lead_in >= 0.0) {
        return Err(MotionError::Invalid(format!(
            "lead-in of {} s: expected a number of seconds, 0 or more",
            opts.lead_in
        )));
    }
    let track = SourceTrack::build(bvh, map, DT * opts.speed)?;
    let track = match opts.loop_seconds {
        Some(s) if !(s.is_finite() && s > 0.0) => {
            return Err(MotionError::Invalid(format!(
                "loop of {s} s: expected a positive number of seconds"
            )));
        }
        Some(seconds) => super::gait::loop_gait(&track, seconds, DT)?,
        None => track,
    };
    Ok(super::gait::lead_in(&track, opts.lead_in, DT))
}

fn dist(a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    (a - b).norm()
}

/// Foot yaw (about z, 0 = +y forward) and pitch (toes up > 0) of an ankle→toe vector.
fn yaw_pitch(v: &Vector3<f64>) -> (f64, f64) {
    (
        f64::atan2(-v.x, v.y),
        f64::atan2(v.z, (v.x * v.x + v.y * v.y).sqrt()),
    )
}

/// Weight per rad² of the pull towards the previous frame's pose: a joint 0.1 rad (5.7°) away
/// costs as much as a target missed by 5.5 mm. It decides what the targets leave free, and it
/// keeps a limb on its branch where another branch would reach a little better: measured on the
/// shared clips, 1e-4 still let swing legs and arms jump between branches (idle right arm,
/// squats right shoulder, walk hip yaws: 1-14 reversals per second), 3e-3 brought every clip
/// to at most 1 with hand and foot errors within 1 cm.
const CONTINUITY: f64 = 3e-3;

/// Extra solves of the first frame before the clip starts.
const SETTLE: usize = 3;

/// Retargets a prepared source track.
// Parallel per-frame, per-side arrays read best with index loops.
#[allow(clippy::needless_range_loop)]
pub fn retarget(
    src: &SourceTrack,
    model: &NaoModel,
    opts: &RetargetOptions,
) -> Result<Clip, MotionError> {
    let n = src.len();
    if n == 0 {
        return Err(MotionError::Invalid("empty source".into()));
    }
    let idx = src.idx;
    let rest = &src.rest;
    let zero = vec![0.0; model.joints.len()];
    let d0 = model.deltas(&Isometry3::identity(), &zero);
    let arms = [model.arm(false), model.arm(true)];
    let legs = [model.leg(false), model.leg(true)];
    let sides = [idx.left, idx.right];
    let seg = |l: &LimbSites| {
        (
            dist(&model.site(&d0, l.root), &model.site(&d0, l.middle)),
            dist(&model.site(&d0, l.middle), &model.site(&d0, l.end)),
        )
    };
    let src_seg = |a: usize, b: usize, c: usize| {
        (
            dist(&rest[a], &rest[b]).max(1e-6),
            dist(&rest[b], &rest[c]).max(1e-6),
        )
    };
    let arm_r: Vec<(f64, f64)> = (0..2)
        .map(|s| {
            let (nu, nf) = seg(&arms[s]);
            let (su, sf) = src_seg(sides[s].shoulder, sides[s].elbow, sides[s].hand);
            (nu / su, nf / sf)
        })
        .collect();
    let leg_r: Vec<(f64, f64)> = (0..2)
        .map(|s| {
            let (nt, ns) = seg(&legs[s]);
            let (st, ss) = src_seg(sides[s].hip, sides[s].knee, sides[s].ankle);
            (nt / st, ns / ss)
        })
        .collect();
    let leg_len: [f64; 2] = [
        seg(&legs[0]).0 + seg(&legs[0]).1,
        seg(&legs[1]).0 + seg(&legs[1]).1,
    ];
    let r_leg = (leg_len[0] + leg_len[1])
        / (src_seg(idx.left.hip, idx.left.knee, idx.left.ankle).0
            + src_seg(idx.left.hip, idx.left.knee, idx.left.ankle).1
            + src_seg(idx.right.hip, idx.right.knee, idx.right.ankle).0
            + src_seg(idx.right.hip, idx.right.knee, idx.right.ankle).1);
    let hip_local = nalgebra::center(&legs[0].root.rest, &legs[1].root.rest);
    // Ankle site height above the soles when the foot is flat.
    let ankle_h = model.site(&d0, legs[1].end).z + model.stand_height;
    let rest_pitch: Vec<f64> = sides
        .iter()
        .map(|s| yaw_pitch(&(rest[s.toe] - rest[s.ankle])).1)
        .collect();
    let rest_torso = torso_frame(rest, &idx);
    let rest_head = rest_torso.inverse() * src_head_rot_rest(src);
    let mut stance = [
        src.stance(&idx.left, src.dt),
        src.stance(&idx.right, src.dt),
    ];
    super::source::double_supports(&mut stance);
    let src_leg = src_seg(idx.left.hip, idx.left.knee, idx.left.ankle);
    let foot_gap = dist(&legs[0].root.rest, &legs[1].root.rest);
    let walking = opts.balance && balance::walks(src, &stance, src_leg.0 + src_leg.1);
    let support = if opts.balance && !walking {
        balance::plan(src, &stance, src_leg.0 + src_leg.1, foot_gap)
    } else {
        vec![[None, None]; n]
    };

    let arm_solvers = [
        ArmSolver::new(model.chain("laj"), arms[0], model),
        ArmSolver::new(model.chain("raj"), arms[1], model),
    ];
    let reach_band = [
        arm_solvers[0].reach_band(model),
        arm_solvers[1].reach_band(model),
    ];
    // Targets before planting.
    let mut torso_rot = Vec::with_capacity(n);
    let mut torso_pos = Vec::with_capacity(n);
    let mut arm_t = Vec::with_capacity(n);
    let mut leg_t: Vec<[LegTargets; 2]> = Vec::with_capacity(n);
    let mut head_angles = Vec::with_capacity(n);
    for k in 0..n {
        let p = &src.pos[k];
        let rs = torso_frame(p, &idx);
        let rq = UnitQuaternion::from_rotation_matrix(&rs);
        let hipc = nalgebra::center(&p[idx.left.hip], &p[idx.right.hip]);
        let nao_hipc = Point3::from(hipc.coords * r_leg);
        let tpos = nao_hipc - rs * hip_local.coords;
        let torso = Isometry3::from_parts(Translation3::from(tpos.coords), rq);
        let mut at = [(Point3::origin(), Point3::origin()); 2];
        for s in 0..2 {
            let si = &sides[s];
            let sh = arms[s].root.rest;
            let el = sh + arm_r[s].0 * (rs.inverse() * (p[si.elbow] - p[si.shoulder]));
            let ha = el + arm_r[s].1 * (rs.inverse() * (p[si.hand] - p[si.elbow]));
            // Limb scaling keeps the source's elbow angle, but the Nao's elbow stops at 90°: a hand
            // closer to the shoulder than the fully bent arm reaches is moved out along the
            // shoulder-hand ray onto the Nao's reach shell (GMR-style workspace scaling), so the
            // reported error is what the retargeting misses, not what no Nao pose can do.
            let (near, far) = reach_band[s];
            let v = ha - sh;
            let ha = match v.try_normalize(1e-9) {
                Some(u) => sh + u * v.norm().clamp(near, far),
                None => ha,
            };
            at[s] = (el, ha);
        }
        let mk = |s: usize| {
            let si: &SideIdx = &sides[s];
            let hip = torso * legs[s].root.rest;
            let knee = hip + leg_r[s].0 * (p[si.knee] - p[si.hip]);
            let ankle = knee + leg_r[s].1 * (p[si.ankle] - p[si.knee]);
            let (yaw, pitch) = yaw_pitch(&(p[si.toe] - p[si.ankle]));
            LegTargets {
                knee,
                ankle,
                foot: foot_rot(yaw, pitch - rest_pitch[s]),
                flat: 0.0,
            }
        };
        leg_t.push([mk(0), mk(1)]);
        // Head: source head rotation relative to the torso, from its rest relation; yaw then pitch.
        let rel = rs.inverse() * src.head_rot[k].to_rotation_matrix() * rest_head.inverse();
        let f = rel * Vector3::y();
        head_angles.push((f64::atan2(-f.x, f.y), f.z.clamp(-1.0, 1.0).asin()));
        torso_rot.push(rq);
        torso_pos.push(tpos);
        arm_t.push(at);
    }
    // Vertical offset: stance ankles at the Nao's flat-foot ankle height.
    let mut zs: Vec<f64> = Vec::new();
    for k in 0..n {
        for s in 0..2 {
            if stance[s][k] {
                zs.push(leg_t[k][s].ankle.z);
            }
        }
    }
    if zs.is_empty() {
        zs = (0..n)
            .map(|k| leg_t[k][0].ankle.z.min(leg_t[k][1].ankle.z))
            .collect();
    }
    zs.sort_by(f64::total_cmp);
    let dz = ankle_h - zs[zs.len() / 2];
    for k in 0..n {
        torso_pos[k].z += dz;
        for s in 0..2 {
            leg_t[k][s].knee.z += dz;
            leg_t[k][s].ankle.z += dz;
        }
    }
    // Plant stance feet: one flat pose per stance run, blended in and out.
    for s in 0..2 {
        let mut k = 0;
        while k < n {
            if !stance[s][k] {
                k += 1;
                continue;
            }
            let e = (k..n).find(|&j| !stance[s][j]).unwrap_or(n);
            let m = (e - k) as f64;
            let c = (k..e).fold(Vector3::zeros(), |a, j| a + leg_t[j][s].ankle.coords) / m;
            let fwd = (k..e).fold(Vector3::zeros(), |a, j| a + leg_t[j][s].foot * Vector3::y());
            let yaw = f64::atan2(-fwd.x, fwd.y);
            let plant = Point3::new(c.x, c.y, ankle_h);
            let q = foot_rot(yaw, 0.0);
            for j in k.saturating_sub(BLEND)..(e + BLEND).min(n) {
                let w = if j < k {
                    1.0 - (k - j) as f64 / (BLEND + 1) as f64
                } else if j >= e {
                    1.0 - (j + 1 - e) as f64 / (BLEND + 1) as f64
                } else {
                    1.0
                };
                let t = &mut leg_t[j][s];
                t.ankle += (plant - t.ankle) * w;
                t.foot = t.foot.try_slerp(&q, w, 1e-9).unwrap_or(q);
                // The orientation's weight comes in quadratically: a swing foot pointing far from
                // flat (08_08: 61° of ankle pitch) turned 30° in one frame when the first blend
                // frame gave it a fifth of the stance weight at once.
                t.flat = t.flat.max(w * w);
            }
            k = e;
        }
    }
    // A walk swings its feet flat, as robots walk: the Nao has no toes to roll over, and the
    // source's toe-off pitch (heel up, toes down) drove the Nao's toes into the floor as the
    // foot left it.
    if walking {
        for s in 0..2 {
            flat_swing(&mut leg_t, s, &stance[s]);
        }
    }
    // Swing feet above the ground: the source's foot may pass lower than the Nao's sole allows at
    // the Nao's proportions and foot pitch (measured: walks went 5-6 cm into the floor).
    let soles = [
        sole_offsets(model, &legs[0], false),
        sole_offsets(model, &legs[1], true),
    ];
    for frame in leg_t.iter_mut() {
        for (t, o) in frame.iter_mut().zip(&soles) {
            t.ankle.z = t.ankle.z.max(ankle_clearance(o, &t.foot));
        }
    }
    // A walk's CoM: planned so its pendulum ZMP stays on the standing soles.
    let lipm = walking.then(|| zmp::plan(model, &leg_t, &stance, &soles, &torso_pos));
    // Solve.
    let chains = [
        model.chain("laj"),
        model.chain("raj"),
        model.chain("llj"),
        model.chain("rlj"),
    ];
    let (hj1, hj2) = (model.joint_index("hj1"), model.joint_index("hj2"));
    let mut clip = Clip::new(&opts.name, opts.source.clone(), model, false);
    let mut angles = vec![0.0; model.joints.len()];
    // Start with bent knees so the first solve does not sit in the straight-leg singularity.
    for c in &chains[2..] {
        if let [_, _, h, kn, an, ..] = c[..] {
            angles[h] = 0.2;
            angles[kn] = -0.4;
            angles[an] = 0.2;
        }
    }
    let leg_solver = LegSolver {
        model,
        ik: &opts.ik,
        chains: [chains[2].clone(), chains[3].clone()],
        sites: legs,
        margin: opts.support_margin,
    };
    // One frame's solve: arms, head, then legs and torso; returns the torso.
    let solve_frame = |k: usize,
                       angles: &mut Vec<f64>,
                       near: Option<(&[f64], f64)>,
                       torso_pos: &[Point3<f64>],
                       leg_t: &[[LegTargets; 2]],
                       com_plan: &[Option<[f64; 2]>]| {
        for s in 0..2 {
            let (hand, elbow) = (arm_t[k][s].1, arm_t[k][s].0);
            arm_solvers[s].solve(model, &opts.ik, angles, hand, elbow, near);
        }
        if let (Some(a), Some(b)) = (hj1, hj2) {
            for (j, v) in [(a, head_angles[k].0), (b, head_angles[k].1)] {
                let (lo, hi) = window(&model.joints[j], None);
                angles[j] = v.clamp(lo, hi);
            }
        }
        let mut torso =
            Isometry3::from_parts(Translation3::from(torso_pos[k].coords), torso_rot[k]);
        // A foot touching down is solved as a swing foot and then planted where it arrived: when
        // the motors cannot bring it onto its plant in time (measured on the squats: 1.5 cm after
        // a balanced step), forcing it there would drag the other, standing foot (the rigid
        // correction meets halfway) and slide it on the next frame. (Planting only feet that were
        // more than 5 mm off the frame before left 141_16 on type 4 sliding 1.1 cm instead of 0.5.)
        let touchdown = [0, 1].map(|s| stance[s][k] && k > 0 && !stance[s][k - 1]);
        leg_solver.solve(
            angles,
            &mut torso,
            &leg_t[k],
            [0, 1].map(|s| stance[s][k] && !touchdown[s]),
            com_plan[k].map_or(Balance::Over(&support[k]), Balance::At),
            near,
        );
        (torso, touchdown)
    };
    // Pass 1, forward: every solve is pulled towards the frame before (continuity). The solves
    // are not held inside the motors' speed window: where a target was out of the legs' reach,
    // the window-bound leg solve and the rigid plant correction after it swung between two poses
    // on alternate frames, each step exactly at the limit (fair1: right knee -17.6, -10.6, -17.6,
    // ...; 104 reversals per second). The speed limit is applied to the solved motion afterwards.
    // The first frame is solved SETTLE + 1 times, each pulled towards the last, so the clip
    // starts from a settled pose rather than from wherever the zero pose's solve stopped.
    let start_angles = angles.clone();
    let solve_all = |torso_pos: &[Point3<f64>],
                     leg_t: &mut Vec<[LegTargets; 2]>,
                     com_plan: &[Option<[f64; 2]>]| {
        let mut angles = start_angles.clone();
        let mut all = Vec::with_capacity(n);
        let mut torsos = Vec::with_capacity(n);
        let mut previous = angles.clone();
        for pass in 0..n + SETTLE {
            let k = pass.saturating_sub(SETTLE);
            let near = (pass > 0).then_some((&previous[..], CONTINUITY));
            let (torso, touchdown) = solve_frame(k, &mut angles, near, torso_pos, leg_t, com_plan);
            if touchdown.iter().any(|&t| t) {
                let d = model.deltas(&torso, &angles);
                for s in (0..2).filter(|&s| touchdown[s]) {
                    let off = model.site(&d, legs[s].end) - leg_t[k][s].ankle;
                    let off = Vector3::new(off.x, off.y, 0.0);
                    let end = (k..n).find(|&j| !stance[s][j]).unwrap_or(n);
                    replant(leg_t, s, k, end, off);
                }
            }
            previous.copy_from_slice(&angles);
            if pass < SETTLE {
                continue;
            }
            torsos.push(torso);
            all.push(angles.clone());
        }
        (all, torsos)
    };
    // A walk's CoM follows the pendulum plan sideways; along the walk it keeps the source's path
    // (see [`SAGITTAL_ZMP`]). The plan is taken relative to the CoM a first solve without it
    // gives, and the torso targets are moved by that shift (and by the plant corrections the first
    // solve made) before the lowering, so the legs the final solve gets can reach.
    let mut com_plan = vec![None; n];
    if let Some(lipm) = &lipm {
        let (mut tp, mut lt) = (torso_pos.clone(), leg_t.clone());
        lower_torso(&mut tp, &mut lt, &torso_rot, &legs, &leg_len);
        let (first_angles, first) = solve_all(&tp, &mut lt, &com_plan);
        let coms: Vec<Point3<f64>> = first
            .iter()
            .zip(&first_angles)
            .map(|(t, a)| model.com(&model.deltas(t, a)))
            .collect();
        let pose =
            |k: usize| Isometry3::from_parts(Translation3::from(torso_pos[k].coords), torso_rot[k]);
        let along = crate::clip::travel_direction(&pose(0), &pose(n - 1));
        for k in 0..n {
            let (target, shift) = zmp::com_target(lipm[k], &coms[k], &along);
            com_plan[k] = Some(target);
            let moved = first[k].translation.vector - tp[k].coords;
            torso_pos[k].x += moved.x + shift.x;
            torso_pos[k].y += moved.y + shift.y;
        }
    }
    lower_torso(&mut torso_pos, &mut leg_t, &torso_rot, &legs, &leg_len);
    let (mut all, torsos) = solve_all(&torso_pos, &mut leg_t, &com_plan);
    // Motor speed limit, slightly inside it, with sharp turns at the cap rounded off.
    speed::limit(&mut all, model);
    for k in 0..n {
        let d = model.deltas(&torsos[k], &all[k]);
        let eff = Effectors::of(model, &d);
        let to_w = |p: Point3<f64>| arr(torsos[k] * p);
        let targets = Effectors {
            head: eff.head,
            left_hand: to_w(arm_t[k][0].1),
            right_hand: to_w(arm_t[k][1].1),
            left_foot: arr(leg_t[k][0].ankle),
            right_foot: arr(leg_t[k][1].ankle),
        };
        clip.frames.push(Frame {
            angles_deg: all[k].iter().map(|a| a.to_degrees()).collect(),
            torso: Some(TorsoPose::from_iso(&torsos[k])),
            contacts: Some(Contacts {
                left: stance[0][k],
                right: stance[1][k],
            }),
            effectors: Some(eff),
            targets: Some(targets),
        });
    }
    Ok(clip)
}

/// Head joint world rotation in the rest pose: identity in the file, turned to Z up.
fn src_head_rot_rest(src: &SourceTrack) -> Rotation3<f64> {
    src.normalisation.up.to_z_up()
}
