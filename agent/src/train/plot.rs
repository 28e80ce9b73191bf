//! The learning curve PNG: mean return (top, blue) and tracking error in degrees (bottom,
//! red) with the fall rate in percent (bottom, green) against environment steps. The figure
//! carries no text (the plotting backend here has no fonts); the numbers are in
//! `progress.csv` beside it.

use std::path::Path;

use plotters::prelude::*;

use super::stats::Row;

/// One line of a panel: its colour and points.
type Series = (RGBColor, Vec<(f64, f64)>);

/// Why the curve could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {path}: {reason}")]
pub struct PlotError {
    path: String,
    reason: String,
}

/// Draws `rows` into a PNG at `path` (two panels: return, tracking error and fall rate).
pub fn learning_curve(path: &Path, title: &str, rows: &[Row]) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let root = BitMapBackend::new(path, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (top, bottom) = root.split_vertically(350);
    let max_steps = rows.iter().map(|r| r.steps).max().unwrap_or(1).max(1) as f64;
    let panel = |area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
                 _caption: String,
                 series: &[Series]|
     -> Result<(), PlotError> {
        let (lo, hi) = series
            .iter()
            .flat_map(|(_, pts)| pts.iter().map(|p| p.1))
            .fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let (lo, hi) = if lo > hi { (0.0, 1.0) } else { (lo, hi) };
        let pad = ((hi - lo) * 0.05).max(1e-3);
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .build_cartesian_2d(0.0..max_steps, (lo - pad)..(hi + pad))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_labels(10)
            .y_labels(8)
            .disable_x_axis()
            .disable_y_axis()
            .draw()
            .map_err(|e| err(&e))?;
        for (color, pts) in series {
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
                .map_err(|e| err(&e))?;
        }
        Ok(())
    };
    let pts = |f: fn(&Row) -> f64| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.episodes > 0)
            .map(|r| (r.steps as f64, f(r)))
            .collect()
    };
    panel(
        &top,
        format!("{title}: mean episode return (last 20 episodes)"),
        &[(BLUE, pts(|r| r.mean_return))],
    )?;
    panel(
        &bottom,
        "tracking error (degrees) and falls (% of episodes)".into(),
        &[
            (RED, pts(|r| r.tracking_deg)),
            (RGBColor(0, 140, 0), pts(|r| 100.0 * r.fall_rate)),
        ],
    )?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
