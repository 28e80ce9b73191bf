//! A close-up of one robot under the field views: a label (`L 7`, `R 2`), then the robot from
//! above and from the side, 0.8 m across, so its body parts read as boxes.

use plotters::prelude::*;

use super::scene::RobotView;
use super::{Area, DrawError, GRASS, SKY, font, part, team_colour};
use spark_protocol::trainer::Team;

/// Metres across a panel.
const SPAN: f64 = 0.8;
/// Lowest height shown in the side panel, m.
const FLOOR: f64 = -0.05;

/// Draws `robot`'s close-up with its top-left corner at `at`, each panel `size` pixels square.
pub(super) fn draw<'a>(
    area: &Area<'a>,
    robot: &RobotView,
    at: (i32, i32),
    size: i32,
    font_scale: i32,
) -> Result<(), DrawError<'a>> {
    let side = match robot.team {
        Team::Left => "L",
        Team::Right => "R",
        Team::None => "?",
    };
    font::draw(
        area,
        &format!("{side} {}", robot.unum),
        at,
        font_scale,
        WHITE,
    )?;
    let top = at.1 + font_scale * 9;
    let zoom = f64::from(size) / SPAN;
    // Centre on the robot: the mean of its parts' centres (x, y), its feet at the bottom.
    let n = robot.parts.len().max(1) as f64;
    let cx = robot.parts.iter().map(|p| p.centre[0]).sum::<f64>() / n;
    let cy = robot.parts.iter().map(|p| p.centre[1]).sum::<f64>() / n;
    let above = (at.0, top);
    let beside = (at.0 + size + 4, top);
    area.draw(&Rectangle::new(
        [above, (above.0 + size, above.1 + size)],
        GRASS.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [beside, (beside.0 + size, beside.1 + size)],
        SKY.filled(),
    ))?;
    let ground = beside.1 + size - (-FLOOR * zoom).round() as i32;
    area.draw(&Rectangle::new(
        [(beside.0, ground), (beside.0 + size, beside.1 + size)],
        GRASS.filled(),
    ))?;
    let half = f64::from(size) / 2.0;
    let to_top = |q: &[f64; 3]| {
        (
            (f64::from(above.0) + half + zoom * (q[0] - cx)).round() as i32,
            (f64::from(above.1) + half - zoom * (q[1] - cy)).round() as i32,
        )
    };
    let to_side = |q: &[f64; 3]| {
        (
            (f64::from(beside.0) + half + zoom * (q[0] - cx)).round() as i32,
            (f64::from(ground) - zoom * q[2]).round() as i32,
        )
    };
    let colour = team_colour(robot.team);
    let mut parts: Vec<_> = robot.parts.iter().collect();
    parts.sort_by(|a, b| a.centre[2].total_cmp(&b.centre[2]));
    for p in &parts {
        part(area, p.corners.iter().map(to_top), colour)?;
    }
    parts.sort_by(|a, b| b.centre[1].total_cmp(&a.centre[1]));
    for p in &parts {
        part(area, p.corners.iter().map(to_side), colour)?;
    }
    Ok(())
}
