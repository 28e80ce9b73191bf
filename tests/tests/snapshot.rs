//! `spark-server snapshot` through the real binary: a recorded scene drawn into a PNG has
//! each robot, in its team's colour, and the ball where the log puts them, at the pixels the
//! printed geometry gives; the field lines anchor that geometry.

mod monitor_support;

use std::process::Command;

use monitor_support::{log_lines, record_game_after, state_at, temp_path, torsos};
use spark_e2e::server_binary;
use spark_protocol::monitor::{Matrix4, NodeKind, visit_world};
use spark_protocol::trainer::Team;

/// The colours the server README documents.
const LEFT: [u8; 3] = [40, 80, 255];
const RIGHT: [u8; 3] = [230, 40, 40];
const BALL: [u8; 3] = [255, 140, 0];
const GRASS: [u8; 3] = [30, 120, 40];
const WHITE: [u8; 3] = [255, 255, 255];

struct Picture {
    width: usize,
    rgb: Vec<u8>,
}

impl Picture {
    fn load(path: &std::path::Path) -> Picture {
        let decoder = png::Decoder::new(std::fs::File::open(path).expect("the PNG exists"));
        let mut reader = decoder.read_info().expect("a PNG");
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).expect("one frame");
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        buf.truncate(info.buffer_size());
        Picture {
            width: info.width as usize,
            rgb: buf,
        }
    }

    fn at(&self, (x, y): (i64, i64)) -> [u8; 3] {
        let i = (y as usize * self.width + x as usize) * 3;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
}

/// The geometry printed on stdout: `px = OX + S*x, py = OY - S*y` (top), `py = OZ - S*z`.
struct Geometry {
    ox: f64,
    oy: f64,
    oz: f64,
    s: f64,
}

impl Geometry {
    fn parse(line: &str) -> Geometry {
        let geometry = &line[line.find("top view:").expect("geometry in the output")..];
        let n: Vec<f64> = geometry
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
            .filter_map(|s| s.parse().ok())
            .collect();
        // ox, s, oy, s (top); ox, s, oz, s (side).
        assert_eq!(n.len(), 8, "{geometry}");
        assert!(n[1] == n[3] && n[1] == n[5] && n[0] == n[4], "{geometry}");
        Geometry {
            ox: n[0],
            s: n[1],
            oy: n[2],
            oz: n[6],
        }
    }

    fn top(&self, x: f64, y: f64) -> (i64, i64) {
        (
            (self.ox + self.s * x).round() as i64,
            (self.oy - self.s * y).round() as i64,
        )
    }

    fn side(&self, x: f64, z: f64) -> (i64, i64) {
        (
            (self.ox + self.s * x).round() as i64,
            (self.oz - self.s * z).round() as i64,
        )
    }
}

#[test]
fn the_snapshot_shows_robots_and_ball_where_the_log_has_them() {
    let log = temp_path("snapshot.log");
    let truth = record_game_after(
        &log,
        "(playMode PlayOn)(score (left 2) (right 1))",
        &[(-6.0, 4.0)],
        200,
    );
    let lines = log_lines(&log);
    let out = temp_path("snapshot.png");
    let at = 0.2 * (lines.len() - 1) as f64;
    let run = Command::new(server_binary())
        .arg("snapshot")
        .arg(&log)
        .args(["--at", &at.to_string(), "--out"])
        .arg(&out)
        .output()
        .expect("run spark-server snapshot");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(
        stdout.contains(&format!("line {}", lines.len() - 1)),
        "{stdout}"
    );
    // The caption names the play mode, the teams and the score the log has.
    let caption = stdout
        .split("caption: ")
        .nth(1)
        .and_then(|c| c.split(';').next())
        .expect("a caption");
    assert!(
        caption.starts_with("PlayOn") && caption.contains("Home 2 : 1 Away"),
        "{caption}"
    );
    let g = Geometry::parse(&stdout);
    let pic = Picture::load(&out);

    // The field lines anchor the geometry: the halfway line and the touch lines are white.
    for y in [-8.0, -4.0, 4.0, 8.0] {
        assert_eq!(pic.at(g.top(0.0, y)), WHITE, "halfway line at y = {y}");
    }
    assert_eq!(pic.at(g.top(-7.5, 10.0)), WHITE, "touch line");
    assert_eq!(pic.at(g.top(-10.0, -7.0)), GRASS, "empty grass");

    let state = state_at(&lines, lines.len() - 1);
    let robots = torsos(&state);
    assert_eq!(robots.len(), 2, "{robots:?}");
    for (team, unum, p) in &robots {
        let colour = if *team == Team::Left { LEFT } else { RIGHT };
        assert_eq!(
            pic.at(g.top(p[0], p[1])),
            colour,
            "{team:?} {unum} from above at {p:?}"
        );
        assert_eq!(
            pic.at(g.side(p[0], p[2])),
            colour,
            "{team:?} {unum} from the side at {p:?}"
        );
        // Nothing of it 0.5 m away.
        assert_eq!(pic.at(g.top(p[0], p[1] - 0.5)), GRASS);
    }
    // The left robot is where the trainer put it (the log and the world agree).
    let left = robots.iter().find(|r| r.0 == Team::Left).unwrap().2;
    assert!((left[0] - truth[0][0]).abs() < 0.05 && (left[1] - truth[0][1]).abs() < 0.05);
    assert!((left[0] + 6.0).abs() < 0.1 && (left[1] - 4.0).abs() < 0.1);

    let mut ball: Option<[f64; 3]> = None;
    visit_world(
        state.scene.as_deref().unwrap(),
        |_, node, world: &Matrix4| {
            if let NodeKind::StaticMesh(m) = &node.kind
                && m.mesh.load.name().contains("soccerball")
            {
                ball = Some(world.position());
            }
        },
    );
    let b = ball.expect("a ball in the scene");
    assert_eq!(pic.at(g.top(b[0], b[1])), BALL, "ball from above at {b:?}");
    assert_eq!(
        pic.at(g.side(b[0], b[2])),
        BALL,
        "ball from the side at {b:?}"
    );
}
