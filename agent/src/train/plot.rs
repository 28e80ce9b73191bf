//! The learning curve PNG: mean return (top) and tracking error and fall rate (bottom)
//! against environment steps, with the DejaVu font embedded (no system fonts needed).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

use super::stats::Row;

/// One line of a panel: its label, colour and points.
type Series = (&'static str, RGBColor, Vec<(f64, f64)>);

/// Why the curve could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {path}: {reason}")]
pub struct PlotError {
    path: String,
    reason: String,
}

/// Registers the embedded font as plotters' `sans-serif` once per process.
fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .is_err()
        {
            tracing::warn!("the embedded font does not load: plots have no text");
        }
    });
}

/// Draws `rows` into a PNG at `path`.
pub fn learning_curve(path: &Path, title: &str, rows: &[Row]) -> Result<(), PlotError> {
    register_fonts();
    let err = |e: &dyn std::fmt::Display| PlotError {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let root = BitMapBackend::new(path, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (top, bottom) = root.split_vertically(350);
    let max_steps = rows.iter().map(|r| r.steps).max().unwrap_or(1).max(1) as f64;
    let panel = |area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
                 caption: String,
                 y_desc: &str,
                 series: &[Series]|
     -> Result<(), PlotError> {
        let (lo, hi) = series
            .iter()
            .flat_map(|(_, _, pts)| pts.iter().map(|p| p.1))
            .fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let (lo, hi) = if lo > hi { (0.0, 1.0) } else { (lo, hi) };
        let pad = ((hi - lo) * 0.05).max(1e-3);
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..max_steps, (lo - pad)..(hi + pad))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("environment steps")
            .y_desc(y_desc)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .draw()
            .map_err(|e| err(&e))?;
        for (name, color, pts) in series {
            let color = *color;
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(*name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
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
        format!("{title}: mean return of the last 20 episodes"),
        "return",
        &[("return", BLUE, pts(|r| r.mean_return))],
    )?;
    panel(
        &bottom,
        "tracking error and falls".into(),
        "degrees / percent",
        &[
            ("tracking error (deg)", RED, pts(|r| r.tracking_deg)),
            (
                "falls (%)",
                RGBColor(0, 140, 0),
                pts(|r| 100.0 * r.fall_rate),
            ),
        ],
    )?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
