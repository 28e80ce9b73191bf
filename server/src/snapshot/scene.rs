//! What a snapshot draws, taken from a monitor scene: each robot's body parts as boxes in
//! world coordinates, the ball, and the game caption.
//!
//! The scene only names meshes (`models/rthigh.obj`, ...), so each part's box is the Nao's
//! physics box for that part (facts §4.1, type 0 sizes for every type; the head sphere as
//! its bounding cube), centred where the mesh is and turned like the body it belongs to.
//! The torso and head meshes sit under an extra transform that turns the mesh file into the
//! body frame (§6.1); that turn is undone, so the boxes line up with the bodies.

use spark_protocol::PlayMode;
use spark_protocol::monitor::{
    FieldParam, Matrix4, MeshLoad, Node, NodeKind, SceneState, find_robots,
};
use spark_protocol::trainer::Team;

/// Box extents (x, y, z in the body frame) of the parts, by a piece of the mesh's file name.
const PARTS: [(&str, [f64; 3]); 7] = [
    ("naobody", [0.1, 0.1, 0.18]),
    ("naohead", [0.13, 0.13, 0.13]),
    ("upperarm", [0.07, 0.08, 0.06]),
    ("lowerarm", [0.05, 0.11, 0.05]),
    ("thigh", [0.07, 0.07, 0.14]),
    ("shank", [0.08, 0.07, 0.11]),
    ("foot", [0.08, 0.16, 0.02]),
];

/// One body part: the eight corners of its box, world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct PartBox {
    /// Corners.
    pub corners: [[f64; 3]; 8],
    /// Centre.
    pub centre: [f64; 3],
}

/// One robot.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotView {
    /// Its team.
    pub team: Team,
    /// Its number.
    pub unum: i64,
    /// Body parts.
    pub parts: Vec<PartBox>,
}

/// Everything a snapshot shows.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// Robots found the RoboViz way (team and number from their materials).
    pub robots: Vec<RobotView>,
    /// Ball centre, if the scene has a ball mesh.
    pub ball: Option<[f64; 3]>,
    /// Field length, width; goal width, depth, height; centre-circle radius; ball radius.
    pub field: FieldSize,
    /// Game time, s.
    pub time: f64,
    /// Play-mode name.
    pub play_mode: String,
    /// Team names and scores, left then right.
    pub teams: [(String, i64); 2],
}

/// Field dimensions (from the game state's parameters, SimSpark's values when missing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldSize {
    /// Length (x).
    pub length: f64,
    /// Width (y).
    pub width: f64,
    /// Goal width (y).
    pub goal_width: f64,
    /// Goal depth (x, behind the line).
    pub goal_depth: f64,
    /// Goal height.
    pub goal_height: f64,
    /// Centre-circle radius (the free-kick distance).
    pub circle: f64,
    /// Ball radius.
    pub ball_radius: f64,
}

fn part_size(mesh: &str) -> Option<[f64; 3]> {
    PARTS
        .iter()
        .find(|(key, _)| mesh.contains(key))
        .map(|(_, size)| *size)
}

fn is_rotated(m: &Matrix4) -> bool {
    let r = m.0;
    let id = Matrix4::IDENTITY.0;
    [0, 1, 2, 4, 5, 6, 8, 9, 10]
        .iter()
        .any(|&i| (r[i] - id[i]).abs() > 1e-3)
}

/// The box of a part whose mesh is at `centre`, turned like `frame`.
fn part_box(size: [f64; 3], scale_ratio: [f64; 3], frame: &Matrix4, centre: [f64; 3]) -> PartBox {
    let mut f = *frame;
    f.0[12] = centre[0];
    f.0[13] = centre[1];
    f.0[14] = centre[2];
    let h = [
        size[0] * scale_ratio[0] / 2.0,
        size[1] * scale_ratio[1] / 2.0,
        size[2] * scale_ratio[2] / 2.0,
    ];
    let mut corners = [[0.0; 3]; 8];
    for (i, c) in corners.iter_mut().enumerate() {
        let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
        *c = f.transform_point([s(1) * h[0], s(2) * h[1], s(4) * h[2]]);
    }
    PartBox { corners, centre }
}

/// Walks a robot's subtree: `parent` and `grand` are the world transforms of the nearest
/// transform above and the one above that, `local` the nearest one's own transform.
fn collect_parts(
    nodes: &[Node],
    (grand, parent, local): (Matrix4, Matrix4, Matrix4),
    out: &mut Vec<PartBox>,
) {
    for n in nodes {
        match &n.kind {
            NodeKind::Transform(m) => {
                collect_parts(&n.children, (parent, parent * *m, *m), out);
                continue;
            }
            NodeKind::StaticMesh(mesh) if mesh.mesh.visible => {
                let MeshLoad::Named { name, .. } = &mesh.mesh.load else {
                    continue;
                };
                if let Some(size) = part_size(name) {
                    let body_or_head = name.contains("naobody") || name.contains("naohead");
                    let frame = if body_or_head && is_rotated(&local) {
                        grand
                    } else {
                        parent
                    };
                    let s = mesh.mesh.scale;
                    let top = s.iter().copied().fold(f64::MIN, f64::max);
                    // The toe reuses the foot mesh, squeezed (§6.1): keep the squeeze.
                    let ratio = if name.contains("foot") && top > 0.0 {
                        [s[0] / top, s[1] / top, s[2] / top]
                    } else {
                        [1.0; 3]
                    };
                    out.push(part_box(size, ratio, &frame, parent.position()));
                }
            }
            _ => {}
        }
        collect_parts(&n.children, (grand, parent, local), out);
    }
}

fn find_ball(nodes: &[Node], parent: Matrix4) -> Option<[f64; 3]> {
    for n in nodes {
        let world = match &n.kind {
            NodeKind::Transform(m) => parent * *m,
            NodeKind::StaticMesh(mesh) if mesh.mesh.load.name().contains("soccerball") => {
                return Some(parent.position());
            }
            _ => parent,
        };
        if let Some(b) = find_ball(&n.children, world) {
            return Some(b);
        }
    }
    None
}

impl View {
    /// The view of a monitor's scene state.
    pub fn of(state: &SceneState) -> View {
        let scene = state.scene.as_deref().unwrap_or(&[]);
        let robots = find_robots(scene)
            .into_iter()
            .filter_map(|r| {
                let top = scene.get(r.index)?;
                let mut parts = Vec::new();
                let id = Matrix4::IDENTITY;
                collect_parts(std::slice::from_ref(top), (id, id, id), &mut parts);
                Some(RobotView {
                    team: r.team,
                    unum: r.unum,
                    parts,
                })
            })
            .collect();
        let game = &state.game;
        let param = |p, default| game.param(p).unwrap_or(default);
        let field = FieldSize {
            length: param(FieldParam::FieldLength, 30.0),
            width: param(FieldParam::FieldWidth, 20.0),
            goal_width: param(FieldParam::GoalWidth, 2.1),
            goal_depth: param(FieldParam::GoalDepth, 0.6),
            goal_height: param(FieldParam::GoalHeight, 0.8),
            circle: param(FieldParam::FreeKickDistance, 2.0),
            ball_radius: param(FieldParam::BallRadius, 0.042),
        };
        let play_mode = game
            .play_mode
            .map(|code| {
                usize::try_from(code)
                    .ok()
                    .and_then(|i| game.play_modes.get(i).cloned())
                    .or_else(|| PlayMode::from_code(code).map(|m| m.name().to_owned()))
                    .unwrap_or_else(|| format!("mode {code}"))
            })
            .unwrap_or_default();
        View {
            robots,
            ball: find_ball(scene, Matrix4::IDENTITY),
            field,
            time: game.time.unwrap_or(0.0),
            play_mode,
            teams: [
                (
                    game.team_left.clone().unwrap_or_default(),
                    game.score_left.unwrap_or(0),
                ),
                (
                    game.team_right.clone().unwrap_or_default(),
                    game.score_right.unwrap_or(0),
                ),
            ],
        }
    }
}
