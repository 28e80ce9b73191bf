//! `spark-server snapshot FILE --at T --out frame.png`: the scene at log time T of a game log
//! drawn for people without a monitor. On top the caption (play mode, game time, teams and
//! score, log time), then the field from above (lines, goals, ball, every robot's body parts
//! as boxes in its team's colour: left blue, right red), then the same from the side
//! (looking along +y), at the same scale.
//!
//! The picture's geometry is linear and printed on stdout, so a script (or a test) can find
//! a world point in it: top view `px = ox + s·x, py = oy − s·y`, side view `px = ox + s·x,
//! py = oz − s·z`.

mod closeup;
mod font;
pub mod scene;

use std::path::{Path, PathBuf};

use clap::Args;
use plotters::prelude::*;

use crate::replay::{Timeline, TimelineError};
use scene::{PartBox, View};
use spark_protocol::trainer::Team;

/// `spark-server snapshot` arguments.
#[derive(Debug, Clone, Args)]
pub struct SnapshotArgs {
    /// The game log.
    pub file: PathBuf,
    /// Log time in seconds (line T / step).
    #[arg(long, default_value_t = 0.0, value_name = "SECONDS")]
    pub at: f64,
    /// Game time instead: the first line whose `(time T)` has reached it.
    #[arg(long, value_name = "SECONDS", conflicts_with = "at")]
    pub game_time: Option<f64>,
    /// The PNG to write.
    #[arg(long, value_name = "PNG")]
    pub out: PathBuf,
    /// Seconds of log time per line.
    #[arg(long, default_value_t = crate::record::DEFAULT_STEP, value_name = "SECONDS")]
    pub step: f64,
    /// Picture width in pixels.
    #[arg(long, default_value_t = 2400, value_name = "PIXELS")]
    pub width: u32,
}

/// Why no picture was made.
#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    /// Arguments out of range.
    #[error("invalid {0}")]
    Invalid(&'static str),
    /// The log cannot be used.
    #[error(transparent)]
    Timeline(#[from] TimelineError),
    /// Drawing or writing the PNG failed.
    #[error("cannot write {path}: {message}")]
    Draw {
        /// The PNG.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

/// Where world points land in the picture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// Pixels per metre.
    pub scale: f64,
    /// Top view: pixel x of world x = 0.
    pub ox: f64,
    /// Top view: pixel y of world y = 0.
    pub oy: f64,
    /// Side view: pixel y of world z = 0.
    pub oz: f64,
    /// Picture size.
    pub size: (u32, u32),
    /// Caption scale (image pixels per font pixel) and band height.
    caption: (i32, i32),
    /// Side view band, pixel rows.
    side: (i32, i32),
    /// Close-ups: first pixel row, panel size, panels (pairs) per row.
    closeups: (i32, i32, usize),
}

/// Metres of apron drawn around the field, and the side view's height range.
const APRON: f64 = 1.0;
const SIDE_Z: (f64, f64) = (-0.1, 1.2);
pub(crate) const MARGIN: f64 = 20.0;

impl Layout {
    /// The layout for a field of `length` × `width` in a picture `pixels` wide, with a
    /// close-up of each of `robots` robots at the bottom.
    pub fn new(length: f64, width: f64, pixels: u32, robots: usize) -> Layout {
        let w = f64::from(pixels);
        let scale = (w - 2.0 * MARGIN) / (length + 2.0 * APRON);
        let font = (pixels / 400).max(2) as i32;
        let band = font * 7 + 2 * MARGIN as i32;
        let top_h = scale * (width + 2.0 * APRON);
        let oy = f64::from(band) + top_h / 2.0;
        let side_top = f64::from(band) + top_h + MARGIN;
        let side_h = scale * (SIDE_Z.1 - SIDE_Z.0);
        let oz = side_top + scale * SIDE_Z.1;
        let closeup_top = side_top + side_h + MARGIN;
        let panel = (pixels / 10).max(60) as i32;
        let per_row = ((w - MARGIN) / (2.0 * f64::from(panel) + MARGIN)).max(1.0) as usize;
        let rows = robots.div_ceil(per_row) as i32;
        let label = font * 7 + font * 2;
        let closeups_h = f64::from(rows * (panel + label + MARGIN as i32));
        let height = (closeup_top + closeups_h + MARGIN).ceil() as u32;
        Layout {
            scale,
            ox: w / 2.0,
            oy,
            oz,
            size: (pixels, height),
            caption: (font, band),
            side: (side_top as i32, (side_top + side_h) as i32),
            closeups: (closeup_top as i32, panel, per_row),
        }
    }

    /// Top-view pixel of world (x, y).
    pub fn top(&self, x: f64, y: f64) -> (i32, i32) {
        (
            (self.ox + self.scale * x).round() as i32,
            (self.oy - self.scale * y).round() as i32,
        )
    }

    /// Side-view pixel of world (x, z).
    pub fn side(&self, x: f64, z: f64) -> (i32, i32) {
        (
            (self.ox + self.scale * x).round() as i32,
            (self.oz - self.scale * z).round() as i32,
        )
    }

    /// The geometry line printed on stdout.
    pub fn describe(&self) -> String {
        format!(
            "top view: px = {:.3} + {:.4}*x, py = {:.3} - {:.4}*y; side view: px = {:.3} + {:.4}*x, py = {:.3} - {:.4}*z",
            self.ox, self.scale, self.oy, self.scale, self.ox, self.scale, self.oz, self.scale
        )
    }
}

/// Team colours (left blue, right red, anyone else grey), the ball's and the field's.
pub const LEFT: RGBColor = RGBColor(40, 80, 255);
/// Right team.
pub const RIGHT: RGBColor = RGBColor(230, 40, 40);
/// The ball.
pub const BALL: RGBColor = RGBColor(255, 140, 0);
/// The grass.
pub const GRASS: RGBColor = RGBColor(30, 120, 40);
const APRON_GRASS: RGBColor = RGBColor(25, 95, 35);
pub(crate) const SKY: RGBColor = RGBColor(200, 220, 240);
const LEFT_GOAL: RGBColor = RGBColor(230, 210, 0);
const RIGHT_GOAL: RGBColor = RGBColor(90, 180, 255);
const BACKGROUND: RGBColor = RGBColor(40, 40, 40);
const OTHER: RGBColor = RGBColor(150, 150, 150);

/// What a snapshot drew.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawn {
    /// The log line drawn.
    pub line: usize,
    /// Where world points are in the picture.
    pub layout: Layout,
    /// The caption at the top.
    pub caption: String,
}

/// Draws the log's moment at `args.at` (or `args.game_time`) into `args.out`.
pub fn run(args: &SnapshotArgs) -> Result<Drawn, SnapshotError> {
    let time_ok = |t: f64| t.is_finite() && t >= 0.0;
    if !time_ok(args.at) || !args.game_time.is_none_or(time_ok) {
        return Err(SnapshotError::Invalid(
            "--at/--game-time: must be a time >= 0",
        ));
    }
    if !(args.step.is_finite() && args.step > 0.0) {
        return Err(SnapshotError::Invalid("--step: must be positive"));
    }
    if !(200..=20_000).contains(&args.width) {
        return Err(SnapshotError::Invalid("--width: must be 200 to 20000"));
    }
    let timeline = Timeline::load(&args.file, args.step)?;
    let k = match args.game_time {
        Some(t) => timeline.index_at_game_time(t),
        None => timeline.index_at(args.at),
    };
    let state = timeline.state_at(k)?;
    let view = View::of(&state);
    let layout = Layout::new(
        view.field.length,
        view.field.width,
        args.width,
        view.robots.len(),
    );
    let caption = format!(
        "{}   TIME {:.2}   {} {} : {} {}   LOG {:.2} S",
        view.play_mode,
        view.time,
        or_dash(&view.teams[0].0),
        view.teams[0].1,
        view.teams[1].1,
        or_dash(&view.teams[1].0),
        timeline.time_of(k)
    );
    draw(&args.out, &view, &layout, &caption).map_err(|message| SnapshotError::Draw {
        path: args.out.clone(),
        message,
    })?;
    Ok(Drawn {
        line: k,
        layout,
        caption,
    })
}

fn or_dash(s: &str) -> &str {
    if s.is_empty() { "-" } else { s }
}

pub(crate) fn team_colour(team: Team) -> RGBColor {
    match team {
        Team::Left => LEFT,
        Team::Right => RIGHT,
        Team::None => OTHER,
    }
}

/// Convex hull of points (Andrew's monotone chain), counter-clockwise.
fn hull(mut pts: Vec<(i32, i32)>) -> Vec<(i32, i32)> {
    pts.sort_unstable();
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: (i32, i32), a: (i32, i32), b: (i32, i32)| {
        i64::from(a.0 - o.0) * i64::from(b.1 - o.1) - i64::from(a.1 - o.1) * i64::from(b.0 - o.0)
    };
    let mut out: Vec<(i32, i32)> = Vec::with_capacity(pts.len() * 2);
    for pass in 0..2 {
        let start = out.len();
        let iter: Box<dyn Iterator<Item = &(i32, i32)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while out.len() >= start + 2 && cross(out[out.len() - 2], out[out.len() - 1], p) <= 0 {
                out.pop();
            }
            out.push(p);
        }
        out.pop();
    }
    out
}

pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;
pub(crate) type DrawError<'a> =
    DrawingAreaErrorKind<<BitMapBackend<'a> as DrawingBackend>::ErrorType>;

fn draw(path: &Path, view: &View, l: &Layout, caption: &str) -> Result<(), String> {
    let area = BitMapBackend::new(path, l.size).into_drawing_area();
    paint(&area, view, l, caption).map_err(|e| e.to_string())?;
    area.present().map_err(|e| e.to_string())
}

fn paint<'a>(area: &Area<'a>, view: &View, l: &Layout, caption: &str) -> Result<(), DrawError<'a>> {
    let rect = |a: (i32, i32), b: (i32, i32), c: RGBColor| Rectangle::new([a, b], c.filled());
    area.fill(&BACKGROUND)?;
    let (font, _) = l.caption;
    font::draw(area, caption, (MARGIN as i32, MARGIN as i32), font, WHITE)?;
    let f = view.field;
    let (hl, hw) = (f.length / 2.0, f.width / 2.0);
    // Top view: apron, grass, goals, lines.
    area.draw(&rect(
        l.top(-hl - APRON, hw + APRON),
        l.top(hl + APRON, -hw - APRON),
        APRON_GRASS,
    ))?;
    area.draw(&rect(l.top(-hl, hw), l.top(hl, -hw), GRASS))?;
    let gw = f.goal_width / 2.0;
    area.draw(&rect(
        l.top(-hl - f.goal_depth, gw),
        l.top(-hl, -gw),
        LEFT_GOAL,
    ))?;
    area.draw(&rect(
        l.top(hl, gw),
        l.top(hl + f.goal_depth, -gw),
        RIGHT_GOAL,
    ))?;
    let line = ShapeStyle::from(WHITE).stroke_width(((l.scale * 0.05) as u32).max(1));
    let outline = |pts: Vec<(i32, i32)>| PathElement::new(pts, line);
    area.draw(&outline(vec![
        l.top(-hl, hw),
        l.top(hl, hw),
        l.top(hl, -hw),
        l.top(-hl, -hw),
        l.top(-hl, hw),
    ]))?;
    area.draw(&outline(vec![l.top(0.0, hw), l.top(0.0, -hw)]))?;
    let circle: Vec<(i32, i32)> = (0..=64)
        .map(|i| {
            let a = f64::from(i) / 64.0 * std::f64::consts::TAU;
            l.top(f.circle * a.cos(), f.circle * a.sin())
        })
        .collect();
    area.draw(&outline(circle))?;
    // Penalty areas (1.8 m deep, 3.9 m wider than the goal: §5.1).
    let pw = gw + 3.9 / 2.0;
    for sign in [-1.0, 1.0] {
        let x0 = sign * hl;
        let x1 = sign * (hl - 1.8);
        area.draw(&outline(vec![
            l.top(x0, pw),
            l.top(x1, pw),
            l.top(x1, -pw),
            l.top(x0, -pw),
        ]))?;
    }
    // Side view: sky, ground, goals.
    let (s0, s1) = l.side;
    area.draw(&rect(
        (MARGIN as i32, s0),
        (l.size.0 as i32 - MARGIN as i32, s1),
        SKY,
    ))?;
    area.draw(&rect(
        l.side(-hl - APRON, 0.0),
        l.side(hl + APRON, SIDE_Z.0),
        GRASS,
    ))?;
    let post = |x0: f64, x1: f64, c: RGBColor| {
        Rectangle::new(
            [l.side(x0, f.goal_height), l.side(x1, 0.0)],
            ShapeStyle::from(c).stroke_width(((l.scale * 0.05) as u32).max(1)),
        )
    };
    area.draw(&post(-hl - f.goal_depth, -hl, LEFT_GOAL))?;
    area.draw(&post(hl, hl + f.goal_depth, RIGHT_GOAL))?;
    // Robots: parts far from the viewer first (top view: low z first; side view: high y).
    let mut top: Vec<(&PartBox, RGBColor)> = Vec::new();
    for r in &view.robots {
        let c = team_colour(r.team);
        top.extend(r.parts.iter().map(|p| (p, c)));
    }
    let mut side = top.clone();
    top.sort_by(|a, b| a.0.centre[2].total_cmp(&b.0.centre[2]));
    side.sort_by(|a, b| b.0.centre[1].total_cmp(&a.0.centre[1]));
    for (p, c) in &top {
        part(area, p.corners.iter().map(|q| l.top(q[0], q[1])), *c)?;
    }
    for (p, c) in &side {
        part(area, p.corners.iter().map(|q| l.side(q[0], q[2])), *c)?;
    }
    if let Some(b) = view.ball {
        let r = ((f.ball_radius * l.scale).round() as i32).max(3);
        area.draw(&Circle::new(l.top(b[0], b[1]), r, BALL.filled()))?;
        area.draw(&Circle::new(l.side(b[0], b[2]), r, BALL.filled()))?;
    }
    let (top_row, panel, per_row) = l.closeups;
    for (i, r) in view.robots.iter().enumerate() {
        let row = (i / per_row) as i32;
        let col = (i % per_row) as i32;
        let label_h = font * 9;
        let x = MARGIN as i32 + col * (2 * panel + MARGIN as i32);
        let y = top_row + row * (panel + label_h + MARGIN as i32);
        closeup::draw(area, r, (x, y), panel, font)?;
    }
    Ok(())
}

/// One part: the hull of its projected corners, filled, with a dark edge.
pub(crate) fn part<'a>(
    area: &Area<'a>,
    corners: impl Iterator<Item = (i32, i32)>,
    colour: RGBColor,
) -> Result<(), DrawError<'a>> {
    let h = hull(corners.collect());
    if h.is_empty() {
        return Ok(());
    }
    area.draw(&Polygon::new(h.clone(), colour.filled()))?;
    let mut edge = h;
    edge.push(edge[0]);
    area.draw(&PathElement::new(edge, ShapeStyle::from(BLACK.mix(0.6))))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_box_and_layout_maps_linearly() {
        let h = hull(vec![(0, 0), (4, 0), (4, 4), (0, 4), (2, 2), (0, 0)]);
        assert_eq!(h.len(), 4);
        let l = Layout::new(30.0, 20.0, 1000, 3);
        let (x0, y0) = l.top(0.0, 0.0);
        let (x1, y1) = l.top(10.0, 5.0);
        assert!(x1 > x0 && y1 < y0);
        assert!(((f64::from(x1 - x0)) - 10.0 * l.scale).abs() <= 1.0);
        let (_, z0) = l.side(0.0, 0.0);
        let (_, z1) = l.side(0.0, 1.0);
        assert!(z1 < z0 && z0 < l.size.1 as i32);
    }
}
