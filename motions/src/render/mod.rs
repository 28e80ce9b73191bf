//! Pictures of a clip (plotters bitmap backend, no fonts needed):
//! a contact sheet of stick figures at evenly spaced frames (rows: Nao front, Nao side, and the source
//! skeleton front and side when given) and a plot of the joint angle curves.
//!
//! Colours: right side red, left side blue, centre black, ground grey; in the curve plot each panel
//! (head, right arm, left arm, right leg, left leg) draws its joints in distinct colours between its
//! joint limits (thin grey lines).

use std::path::Path;

use nalgebra::Point3;
use plotters::prelude::*;

use crate::clip::Clip;
use crate::error::MotionError;
use crate::nao::NaoModel;
use crate::retarget::SourceTrack;

type Seg = (Point3<f64>, Point3<f64>, u8);

fn side_colour(name: &str) -> u8 {
    let (s, _) = crate::retarget::side_of(name);
    match s {
        Some('r') => 1,
        Some('l') => 2,
        _ => 0,
    }
}

/// Nao names start with their side letter (`raj1`, `lfoot`); `hj*`, `head`, `neck` are central.
fn nao_colour(name: &str) -> u8 {
    match name.as_bytes().first() {
        Some(b'r') => 1,
        Some(b'l') => 2,
        _ => 0,
    }
}

/// Stick segments of the Nao in one frame.
pub fn nao_segments(model: &NaoModel, clip: &Clip, frame: usize) -> Vec<Seg> {
    let angles = clip.model_angles(model);
    let f = &clip.frames[frame];
    let d = model.deltas(&f.torso_iso(model), &angles[frame]);
    let mut attach = vec![Point3::from(d[0].translation.vector); model.bodies.len()];
    let mut segs = Vec::new();
    for j in &model.joints {
        let a = d[j.parent] * j.anchor;
        segs.push((attach[j.parent], a, nao_colour(&j.name)));
        attach[j.child] = a;
    }
    for (b, body) in model.bodies.iter().enumerate() {
        if b != 0 && !model.joints.iter().any(|j| j.parent == b) {
            let c = d[b] * Point3::from(body.rest.translation.vector);
            segs.push((attach[b], c, nao_colour(&body.name)));
        }
    }
    segs
}

/// Stick segments of the source skeleton at an output frame.
pub fn source_segments(
    src: &SourceTrack,
    names: &[String],
    parents: &[Option<usize>],
    frame: usize,
) -> Vec<Seg> {
    let p = &src.pos[frame.min(src.len().saturating_sub(1))];
    parents
        .iter()
        .enumerate()
        .filter_map(|(i, par)| par.map(|q| (p[q], p[i], side_colour(&names[i]))))
        .collect()
}

fn colour(c: u8) -> RGBColor {
    match c {
        1 => RGBColor(210, 40, 40),
        2 => RGBColor(40, 80, 210),
        _ => BLACK,
    }
}

fn draw_cell<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    segs: &[Seg],
    side: bool,
    height: f64,
) -> Result<(), MotionError> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as f64, h as f64);
    let n = segs.len().max(1) as f64;
    let cx = segs
        .iter()
        .map(|s| if side { s.0.y } else { s.0.x })
        .sum::<f64>()
        / n;
    let scale = 0.85 * h / height.max(1e-6);
    let to_px = |p: &Point3<f64>| -> (i32, i32) {
        let u = if side { p.y - cx } else { -(p.x - cx) };
        ((w / 2.0 + u * scale) as i32, (h - 8.0 - p.z * scale) as i32)
    };
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| MotionError::Render(e.to_string());
    area.draw(&PathElement::new(
        vec![(0, (h - 8.0) as i32), (w as i32, (h - 8.0) as i32)],
        RGBColor(160, 160, 160).stroke_width(1),
    ))
    .map_err(e)?;
    for s in segs {
        area.draw(&PathElement::new(
            vec![to_px(&s.0), to_px(&s.1)],
            colour(s.2).stroke_width(2),
        ))
        .map_err(e)?;
    }
    Ok(())
}

/// Source skeleton for the sheet: the track and its point names and parents.
pub struct SourceView<'a> {
    /// Resampled source track.
    pub track: &'a SourceTrack,
    /// Point names.
    pub names: &'a [String],
    /// Point parents.
    pub parents: &'a [Option<usize>],
}

/// Writes a contact sheet PNG of `columns` evenly spaced frames.
pub fn contact_sheet(
    path: impl AsRef<Path>,
    clip: &Clip,
    model: &NaoModel,
    source: Option<&SourceView>,
    columns: usize,
) -> Result<(), MotionError> {
    if clip.frames.is_empty() {
        return Err(MotionError::Invalid("clip has no frames".into()));
    }
    let cols = columns.clamp(1, 24);
    let cell = 180u32;
    let rows = if source.is_some() { 4 } else { 2 };
    let root =
        BitMapBackend::new(path.as_ref(), (cols as u32 * cell, rows * cell)).into_drawing_area();
    let e = |x: DrawingAreaErrorKind<_>| MotionError::Render(x.to_string());
    root.fill(&WHITE).map_err(e)?;
    let cells = root.split_evenly((rows as usize, cols));
    let nf = clip.frames.len();
    let src_h = source.map(|s| {
        s.track
            .pos
            .iter()
            .flat_map(|p| p.iter().map(|q| q.z))
            .fold(0.0, f64::max)
    });
    for c in 0..cols {
        let k = if cols == 1 {
            0
        } else {
            c * (nf - 1) / (cols - 1)
        };
        let segs = nao_segments(model, clip, k);
        draw_cell(&cells[c], &segs, false, 0.6)?;
        draw_cell(&cells[cols + c], &segs, true, 0.6)?;
        if let (Some(s), Some(h)) = (source, src_h) {
            let ss = source_segments(s.track, s.names, s.parents, k);
            draw_cell(&cells[2 * cols + c], &ss, false, h * 1.05)?;
            draw_cell(&cells[3 * cols + c], &ss, true, h * 1.05)?;
        }
    }
    root.present()
        .map_err(|x| MotionError::Render(x.to_string()))?;
    Ok(())
}

/// Writes a PNG of the joint angle curves, one panel per limb.
pub fn joint_curves(
    path: impl AsRef<Path>,
    clip: &Clip,
    model: &NaoModel,
) -> Result<(), MotionError> {
    let angles = clip.model_angles(model);
    let groups = ["hj", "raj", "laj", "rlj", "llj"];
    let (w, ph) = (900u32, 160u32);
    let root = BitMapBackend::new(path.as_ref(), (w, ph * groups.len() as u32)).into_drawing_area();
    let e = |x: DrawingAreaErrorKind<_>| MotionError::Render(x.to_string());
    root.fill(&WHITE).map_err(e)?;
    let panels = root.split_evenly((groups.len(), 1));
    let palette = [
        RGBColor(200, 30, 30),
        RGBColor(30, 120, 30),
        RGBColor(30, 60, 200),
        RGBColor(200, 130, 0),
        RGBColor(140, 0, 160),
        RGBColor(0, 150, 160),
        BLACK,
    ];
    let n = angles.len().max(2);
    for (g, panel) in groups.iter().zip(&panels) {
        let js: Vec<usize> = (0..model.joints.len())
            .filter(|&j| model.joints[j].name.starts_with(g))
            .collect();
        let lo = js.iter().map(|&j| model.joints[j].min).fold(0.0, f64::min);
        let hi = js.iter().map(|&j| model.joints[j].max).fold(0.0, f64::max);
        let (pw, phh) = panel.dim_in_pixel();
        let y = |v: f64| (6.0 + (hi - v) / (hi - lo).max(1e-6) * (phh as f64 - 12.0)) as i32;
        let x = |k: usize| (10.0 + k as f64 / (n - 1) as f64 * (pw as f64 - 20.0)) as i32;
        panel
            .draw(&Rectangle::new(
                [(2, 2), (pw as i32 - 2, phh as i32 - 2)],
                RGBColor(200, 200, 200).stroke_width(1),
            ))
            .map_err(e)?;
        panel
            .draw(&PathElement::new(
                vec![(x(0), y(0.0)), (x(n - 1), y(0.0))],
                RGBColor(170, 170, 170).stroke_width(1),
            ))
            .map_err(e)?;
        for (c, &j) in js.iter().enumerate() {
            let col = palette[c % palette.len()];
            for lim in [model.joints[j].min, model.joints[j].max] {
                panel
                    .draw(&PathElement::new(
                        vec![(x(0), y(lim)), (x(n - 1), y(lim))],
                        col.mix(0.25).stroke_width(1),
                    ))
                    .map_err(e)?;
            }
            let pts: Vec<(i32, i32)> = angles
                .iter()
                .enumerate()
                .map(|(k, a)| (x(k), y(a[j])))
                .collect();
            panel
                .draw(&PathElement::new(pts, col.stroke_width(2)))
                .map_err(e)?;
        }
    }
    root.present()
        .map_err(|x| MotionError::Render(x.to_string()))?;
    Ok(())
}
