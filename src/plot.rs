//! Pictures: curves of a run's log and paths through an arena, as PNG files.
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary (registered with plotters under
//! `sans-serif`), so no system font or font library is needed.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

use crate::{Error, Result};

static FONTS: Once = Once::new();

fn fonts() {
    FONTS.call_once(|| {
        // The embedded font is valid TrueType; failing here would be a build defect.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Other(format!("{}: cannot draw: {e}", path.display()))
}

/// Draws the legend and writes the picture (shared by every chart).
type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn finish<'a, 'b>(
    path: &Path,
    root: &DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    mut chart: Chart<'a, 'b>,
) -> Result<()>
where
    'b: 'a,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// One line of a chart.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: RGBColor,
}

fn bounds(series: &[Series<'_>]) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(a, b) in &s.points {
            if a.is_finite() && b.is_finite() {
                x = (x.0.min(a), x.1.max(a));
                y = (y.0.min(b), y.1.max(b));
            }
        }
    }
    if !x.0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    if x.1 <= x.0 {
        x.1 = x.0 + 1.0;
    }
    let pad = ((y.1 - y.0) * 0.05).max(1e-9);
    ((x.0, x.1), (y.0 - pad, y.1 + pad))
}

/// Draws `series` as lines into a PNG at `path`.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
) -> Result<()> {
    fonts();
    let root = BitMapBackend::new(path, (900, 540)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let ((x0, x1), (y0, y1)) = bounds(series);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(path, e))?;
    for s in series {
        let color = s.color;
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(|e| err(path, e))?
            .label(s.label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    finish(path, &root, chart)
}

/// A shape in a 2-D world, for [`world`].
pub enum Shape {
    /// Axis-aligned rectangle `(x0, y0, x1, y1)`.
    Rect(f64, f64, f64, f64),
    /// Circle `(cx, cy, r)`.
    Circle(f64, f64, f64),
}

/// A path through a world, for [`world`].
pub struct Track<'a> {
    /// Legend label.
    pub label: &'a str,
    /// The positions visited.
    pub points: &'a [(f64, f64)],
    /// Where collisions happened.
    pub marks: &'a [(f64, f64)],
    /// Line colour.
    pub color: RGBColor,
}

/// Draws a world of `size` (width, height) with its obstacles and tracks into a PNG at `path`.
pub fn world(
    path: &Path,
    title: &str,
    size: (f64, f64),
    shapes: &[Shape],
    tracks: &[Track<'_>],
) -> Result<()> {
    fonts();
    let px = 900u32;
    let py = ((px as f64 - 100.0) * size.1 / size.0 + 100.0) as u32;
    let root = BitMapBackend::new(path, (px, py)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..size.0, 0.0..size.1)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| err(path, e))?;
    let grey = RGBColor(150, 150, 150);
    for s in shapes {
        match *s {
            Shape::Rect(x0, y0, x1, y1) => {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, y0), (x1, y1)],
                        grey.filled(),
                    )))
                    .map_err(|e| err(path, e))?;
            }
            Shape::Circle(cx, cy, r) => {
                let pts: Vec<(f64, f64)> = (0..=64)
                    .map(|k| {
                        let t = k as f64 / 64.0 * std::f64::consts::TAU;
                        (cx + r * t.cos(), cy + r * t.sin())
                    })
                    .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(pts, grey.filled())))
                    .map_err(|e| err(path, e))?;
            }
        }
    }
    for t in tracks {
        let color = t.color;
        let drawn = chart
            .draw_series(LineSeries::new(
                t.points.iter().copied(),
                color.stroke_width(2),
            ))
            .map_err(|e| err(path, e))?;
        if !t.label.is_empty() {
            drawn.label(t.label).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        }
        if let Some(&start) = t.points.first() {
            chart
                .draw_series(std::iter::once(Circle::new(start, 5, color.filled())))
                .map_err(|e| err(path, e))?;
        }
        chart
            .draw_series(
                t.marks
                    .iter()
                    .map(|&p| Cross::new(p, 6, RED.stroke_width(2))),
            )
            .map_err(|e| err(path, e))?;
    }
    finish(path, &root, chart)
}

/// Reads a run's `log.jsonl` into its JSON objects.
pub fn read_log(dir: &Path) -> Result<Vec<serde_json::Value>> {
    let path = dir.join("log.jsonl");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l)
                .map_err(|e| Error::Other(format!("{}: line {}: {e}", path.display(), i + 1)))
        })
        .collect()
}

/// The `(generation, field)` points of a log.
pub fn column(log: &[serde_json::Value], field: &str) -> Vec<(f64, f64)> {
    log.iter()
        .filter_map(|v| Some((v.get("generation")?.as_f64()?, v.get(field)?.as_f64()?)))
        .collect()
}

/// `DIR/fitness.png`: best, mean and worst score per generation, from the run's log.
pub fn fitness(dir: &Path) -> Result<std::path::PathBuf> {
    let log = read_log(dir)?;
    let out = dir.join("fitness.png");
    lines(
        &out,
        "score per generation",
        "generation",
        "score",
        &[
            Series {
                label: "best",
                points: column(&log, "best"),
                color: RGBColor(0, 90, 200),
            },
            Series {
                label: "mean",
                points: column(&log, "mean"),
                color: RGBColor(0, 160, 60),
            },
            Series {
                label: "worst",
                points: column(&log, "worst"),
                color: RGBColor(200, 120, 0),
            },
            Series {
                label: "best so far",
                points: column(&log, "best_so_far"),
                color: BLACK,
            },
        ],
    )?;
    Ok(out)
}
