//! The restricted vision perceptor `See` (facts §2.4): what each robot's camera reports every
//! third perception, from the world as it is after the step.
//!
//! Per vision cycle the simulation takes one [`Snapshot`] of every robot's visible parts (and
//! the ball, once there is one); each agent whose turn it is then turns that snapshot, the
//! field's landmarks and lines into its own [`Vision`] with its [`Eye`].

mod geometry;
mod noise;

pub use geometry::{HALF_CONE_DEG, MIN_DISTANCE, clip_line, in_view, normalize_deg, polar};
pub use noise::{
    CALIBRATION, Noise, SIGMA_DISTANCE_PERCENT, SIGMA_HORIZONTAL_DEG, SIGMA_VERTICAL_DEG,
};

use nalgebra::{Isometry3, Point3, Vector3};
use smol_str::SmolStr;
use spark_protocol::agent::{Polar, Seen, SeenPlayer, Vision};
use spark_rsg::{PhysicsView, SearchPath};
use tracing::warn;

use crate::world::{RobotId, World};

/// Perceptions per vision frame (SimSpark's `setInterval 3`).
pub const INTERVAL: u64 = 3;

/// The parts other cameras see, in SimSpark's message order (the Nao's ObjectState ids).
pub const VISIBLE_PARTS: [&str; 5] = ["head", "rlowerarm", "llowerarm", "rfoot", "lfoot"];

/// The body carrying the camera (at its centre, axes = the camera frame).
pub const CAMERA_PART: &str = "head";

/// The ball's vision name.
pub const BALL: &str = "B";

/// Vision settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VisionConfig {
    /// SimSpark's calibration error and measurement noise (on by default, as SimSpark).
    pub noise: bool,
    /// Seed of the noise generators.
    pub seed: u64,
}

impl Default for VisionConfig {
    fn default() -> Self {
        VisionConfig {
            noise: true,
            seed: 0,
        }
    }
}

/// The static things a camera can see: landmarks and field lines, in scene order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Field {
    /// Flags and goal posts with their vision names.
    pub landmarks: Vec<(SmolStr, Point3<f64>)>,
    /// Field line segments.
    pub lines: Vec<(Point3<f64>, Point3<f64>)>,
}

impl Field {
    /// The built-in soccer field (`spark_rsg::SOCCER_FIELD`). A field that does not load is
    /// logged and leaves vision with robots only.
    pub fn soccer() -> Field {
        match spark_rsg::load_scene(&SearchPath::new(), spark_rsg::SOCCER_FIELD, &[]) {
            Ok(scene) => Field::from_view(&PhysicsView::from_scene(&scene)),
            Err(e) => {
                warn!("cannot load the soccer field, no landmarks or lines in vision: {e}");
                Field::default()
            }
        }
    }

    /// Landmarks and lines of a scene. The ball is a moving body, not a landmark: it comes
    /// with each [`Snapshot`].
    pub fn from_view(view: &PhysicsView) -> Field {
        Field {
            landmarks: view
                .landmarks()
                .filter_map(|o| {
                    let name = o.percept_name.as_deref()?;
                    (name != BALL).then(|| (SmolStr::new(name), o.position))
                })
                .collect(),
            lines: view.lines.iter().map(|l| (l.begin, l.end)).collect(),
        }
    }
}

/// A robot as cameras see it this cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// The robot.
    pub robot: RobotId,
    /// Its team name.
    pub team: SmolStr,
    /// Its uniform number.
    pub unum: i64,
    /// World positions of its visible parts, in [`VISIBLE_PARTS`] order.
    pub parts: Vec<(&'static str, Point3<f64>)>,
}

/// Everything that moves, as seen in one cycle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Snapshot {
    /// Robots with a team (SimSpark reports no others), in robot id order.
    pub targets: Vec<Target>,
    /// The ball centre, when the world has a ball.
    pub ball: Option<Point3<f64>>,
}

impl Snapshot {
    /// The visible parts of `robots` (robot, team name, uniform number) in `world`.
    pub fn take<'a>(
        world: &World,
        robots: impl IntoIterator<Item = (RobotId, &'a SmolStr, i64)>,
        ball: Option<Point3<f64>>,
    ) -> Snapshot {
        let mut targets: Vec<Target> = robots
            .into_iter()
            .map(|(robot, team, unum)| Target {
                robot,
                team: team.clone(),
                unum,
                parts: VISIBLE_PARTS
                    .iter()
                    .filter_map(|&p| {
                        Some((p, world.body_pose(robot, p)?.translation.vector.into()))
                    })
                    .collect(),
            })
            .collect();
        targets.sort_by_key(|t| t.robot);
        Snapshot { targets, ball }
    }
}

/// One agent's camera: its perception counter and noise.
#[derive(Debug, Clone)]
pub struct Eye {
    counter: u64,
    noise: Noise,
}

impl Eye {
    /// The camera of `robot`.
    pub fn new(cfg: &VisionConfig, robot: RobotId) -> Eye {
        Eye {
            counter: 0,
            noise: Noise::new(cfg.seed, u64::from(robot.0), cfg.noise),
        }
    }

    /// Whether the next [`Eye::tick`] is a vision frame.
    pub fn next_sees(&self) -> bool {
        (self.counter + 1) % INTERVAL == 0
    }

    /// Counts one perception (the first is 1, as SimSpark's per-agent counter); true when this
    /// perception carries `See`.
    pub fn tick(&mut self) -> bool {
        self.counter += 1;
        self.counter % INTERVAL == 0
    }

    /// What the camera at `camera` (world pose of the head) reports.
    pub fn see(&mut self, camera: &Isometry3<f64>, field: &Field, snap: &Snapshot) -> Vision {
        let inv = CameraFrame::new(camera);
        let mut items = Vec::with_capacity(field.landmarks.len() + snap.targets.len() + 8);
        for (name, pos) in &field.landmarks {
            if let Some(pol) = self.point(&inv, pos) {
                items.push(Seen::Object {
                    name: name.clone(),
                    pol,
                });
            }
        }
        if let Some(ball) = &snap.ball {
            if let Some(pol) = self.point(&inv, ball) {
                items.push(Seen::Object {
                    name: SmolStr::new_static(BALL),
                    pol,
                });
            }
        }
        for t in &snap.targets {
            // The own head is at distance 0 and drops out by the distance rule; the own
            // arms and feet are reported like anyone's (§10.3 item 17).
            let parts: Vec<(SmolStr, Polar)> = t
                .parts
                .iter()
                .filter_map(|(name, pos)| Some((SmolStr::new_static(name), self.point(&inv, pos)?)))
                .collect();
            if !parts.is_empty() {
                items.push(Seen::Player(SeenPlayer {
                    team: t.team.clone(),
                    id: t.unum,
                    parts,
                }));
            }
        }
        let calibration = self.noise.calibration();
        for (a, b) in &field.lines {
            let ca = inv.relative(a) + calibration;
            let cb = inv.relative(b) + calibration;
            if let Some((ca, cb)) = clip_line(ca, cb) {
                let pa = self.noise.perturb(polar(&ca));
                let pb = self.noise.perturb(polar(&cb));
                items.push(Seen::Line(pa, pb));
            }
        }
        Vision { items }
    }

    /// One point object: dropped within [`MIN_DISTANCE`] (before the calibration offset) or
    /// outside the cones (after it), noise added to what remains.
    fn point(&mut self, inv: &CameraFrame, world_pos: &Point3<f64>) -> Option<Polar> {
        let rel = inv.relative(world_pos);
        if rel.norm_squared() <= MIN_DISTANCE * MIN_DISTANCE {
            return None;
        }
        // Far outside the view (behind, or beyond the side planes with margin for the
        // calibration offset, which moves |x| and y·tan 60° by up to (1 + tan 60°)·0.005):
        // skip the trigonometry, the bulk of the robots' parts.
        let t = HALF_CONE_DEG.to_radians().tan();
        let slack = 3.0 * CALIBRATION;
        if rel.y * t + slack < rel.x.abs() {
            return None;
        }
        let p = polar(&(rel + self.noise.calibration()));
        in_view(&p).then(|| self.noise.perturb(p))
    }
}

/// World → camera frame as plain numbers (the rows of the inverse rotation): one matrix
/// product per point instead of a quaternion rotation.
struct CameraFrame {
    rows: [[f64; 3]; 3],
    origin: [f64; 3],
}

impl CameraFrame {
    fn new(camera: &Isometry3<f64>) -> Self {
        let m = camera.rotation.to_rotation_matrix().into_inner();
        let t = camera.translation.vector;
        CameraFrame {
            // The transpose: row i of the inverse is column i of the rotation.
            rows: [
                [m[(0, 0)], m[(1, 0)], m[(2, 0)]],
                [m[(0, 1)], m[(1, 1)], m[(2, 1)]],
                [m[(0, 2)], m[(1, 2)], m[(2, 2)]],
            ],
            origin: [t.x, t.y, t.z],
        }
    }

    /// A world point in camera coordinates.
    fn relative(&self, p: &Point3<f64>) -> Vector3<f64> {
        let d = [
            p.x - self.origin[0],
            p.y - self.origin[1],
            p.z - self.origin[2],
        ];
        let r = |row: &[f64; 3]| row[0] * d[0] + row[1] * d[1] + row[2] * d[2];
        Vector3::new(r(&self.rows[0]), r(&self.rows[1]), r(&self.rows[2]))
    }
}

/// The simulation's vision: settings and the field.
#[derive(Debug, Clone)]
pub struct Sight {
    cfg: VisionConfig,
    field: Field,
}

impl Sight {
    /// Vision on the built-in soccer field.
    pub fn new(cfg: VisionConfig) -> Sight {
        Sight {
            cfg,
            field: Field::soccer(),
        }
    }

    /// The field cameras see.
    pub fn field(&self) -> &Field {
        &self.field
    }

    /// Counts one perception of `robot` on its `eye` (made on the first one) and, on a vision
    /// frame, returns what its camera sees. `snap` is `None` only when no agent sees this
    /// cycle, so a frame without it (or without a head) reports nothing.
    pub fn perceive(
        &self,
        eye: &mut Option<Eye>,
        robot: RobotId,
        world: &World,
        snap: Option<&Snapshot>,
    ) -> Option<Vision> {
        let eye = eye.get_or_insert_with(|| Eye::new(&self.cfg, robot));
        if !eye.tick() {
            return None;
        }
        let camera = world.body_pose(robot, CAMERA_PART)?;
        Some(eye.see(&camera, &self.field, snap?))
    }
}

impl super::Sim {
    /// This cycle's [`Snapshot`], if any agent's camera reports in this perception.
    pub(super) fn vision_snapshot(&self) -> Option<Snapshot> {
        let live = || self.agents.values().filter(|a| !a.closed);
        if !live().any(|a| a.eye.as_ref().is_some_and(Eye::next_sees)) {
            return None;
        }
        let robots = live().filter_map(|a| {
            let (side, unum) = a.registration?;
            Some((a.robot?, self.teams.name(side)?, unum))
        });
        Some(Snapshot::take(
            &self.world,
            robots,
            Some(self.world.ball_position()),
        ))
    }
}

#[cfg(test)]
mod tests;
