//! Pictures: curves of a run's log and paths through an arena, as PNG files.
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary (registered with plotters under
//! `sans-serif`), so no system font or font library is needed.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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

/// The backend every picture is drawn on (a PNG file, or a buffer in the tests).
type Area<'b> = DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>;

/// The pixel rectangle of a plot area, `(x range, y range)`.
type PixelRect = (std::ops::Range<i32>, std::ops::Range<i32>);

/// A chart with `f64` axes.
type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

const TITLE_FONT: u32 = 22;
const LABEL_FONT: u32 = 14;
const LEGEND_FONT: u32 = 14;
const LEGEND_ROW: u32 = 22;
/// Most tick labels on an axis of a chart.
const MAX_TICKS: usize = 10;
/// Most tick labels on an axis of a world (11 gives a label every metre in a 10 m maze).
const WORLD_TICKS: usize = 11;
/// Blank pixels above the title.
const TOP: u32 = 8;

/// The sample drawn before a legend label.
#[derive(Clone, Copy)]
enum Glyph {
    /// A line of this colour and width.
    Line(RGBColor, u32),
    /// A filled dot.
    Dot(RGBColor),
    /// A cross (the collision mark).
    Cross(RGBColor),
}

/// One legend entry.
struct Entry {
    label: String,
    glyph: Glyph,
}

/// Rows of legend entries `(entry index, x offset)` that fit in `width` pixels, and the width of
/// each row.
fn legend_layout(area: &Area<'_>, entries: &[Entry], width: u32) -> Vec<(Vec<(usize, u32)>, u32)> {
    let font = TextStyle::from(("sans-serif", LEGEND_FONT).into_font());
    let mut rows: Vec<(Vec<(usize, u32)>, u32)> = Vec::new();
    let mut row: Vec<(usize, u32)> = Vec::new();
    let mut x = 0u32;
    for (i, e) in entries.iter().enumerate() {
        let text = area
            .estimate_text_size(&e.label, &font)
            .map(|(w, _)| w)
            .unwrap_or(8 * e.label.len() as u32);
        let w = 30 + text;
        if !row.is_empty() && x + w > width {
            rows.push((std::mem::take(&mut row), x.saturating_sub(20)));
            x = 0;
        }
        row.push((i, x));
        x += w + 20;
    }
    if !row.is_empty() {
        rows.push((row, x.saturating_sub(20)));
    }
    rows
}

/// Draws the title and, below it, the legend in rows centred across the picture (outside the
/// plot, so it never covers data); returns the area left for the chart.
fn frame<'b>(root: &Area<'b>, title: &str, entries: &[Entry]) -> Result<Area<'b>, String> {
    let body = root
        .margin(TOP, 0, 0, 0)
        .titled(title, ("sans-serif", TITLE_FONT))
        .map_err(|e| e.to_string())?;
    if entries.is_empty() {
        return Ok(body);
    }
    let (width, _) = body.dim_in_pixel();
    let rows = legend_layout(&body, entries, width.saturating_sub(40));
    let (legend, body) = body.split_vertically(rows.len() as u32 * LEGEND_ROW + 6);
    let font = ("sans-serif", LEGEND_FONT)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (r, (row, row_width)) in rows.iter().enumerate() {
        let left = (width.saturating_sub(*row_width) / 2) as i32;
        let y = (r as u32 * LEGEND_ROW + LEGEND_ROW / 2) as i32;
        for &(i, dx) in row {
            let x = left + dx as i32;
            let e = &entries[i];
            let drawn = match e.glyph {
                Glyph::Line(c, w) => legend.draw(&PathElement::new(
                    vec![(x, y), (x + 24, y)],
                    c.stroke_width(w),
                )),
                Glyph::Dot(c) => legend.draw(&Circle::new((x + 12, y), 5, c.filled())),
                Glyph::Cross(c) => legend.draw(&Cross::new((x + 12, y), 6, c.stroke_width(2))),
            };
            drawn.map_err(|e| e.to_string())?;
            legend
                .draw_text(&e.label, &font, (x + 30, y))
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(body)
}

/// The label step plotters uses for at most `n` labels on `[lo, hi]`: the smallest of
/// 1, 2 and 5 times a power of ten that puts at most `n` multiples in the range.
fn tick_step(lo: f64, hi: f64, n: usize) -> f64 {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let mut k = (span / n as f64).log10().floor() as i32 - 1;
    loop {
        for m in [1.0, 2.0, 5.0] {
            let s = m * 10f64.powi(k);
            if (hi / s).floor() - (lo / s).ceil() + 1.0 <= n as f64 {
                return s;
            }
        }
        k += 1;
    }
}

/// Formats a tick label `v` with the decimals its `step` needs ("0.2", "600", never "-0.0");
/// one or two more if `v` is not a multiple of the step at that precision.
fn tick_label(v: f64, step: f64) -> String {
    let mut d = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
    while d < 12 {
        let scale = 10f64.powi(d as i32);
        if ((v * scale).round() - v * scale).abs() <= 1e-6 * scale.max(1.0) * step.max(1.0) {
            break;
        }
        d += 1;
    }
    let s = format!("{v:.d$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// Formats an integer axis (generations, trials, steps): whole numbers only, as integers.
fn integer_label(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{:.0}", v.round() + 0.0)
    } else {
        String::new()
    }
}

/// Axis ranges covering every finite point of `series`, the y range padded by 5 %.
fn bounds<'p>(series: impl IntoIterator<Item = &'p [(f64, f64)]>) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for points in series {
        for &(a, b) in points {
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
    let span = y.1 - y.0;
    let pad = if span > 1e-12 * y.0.abs().max(y.1.abs()).max(1.0) {
        span * 0.05
    } else {
        (y.0.abs() * 0.05).max(0.5)
    };
    ((x.0, x.1), (y.0 - pad, y.1 + pad))
}

/// The pixels of the straight line from `a` to `b`, both included (Bresenham).
fn line_pixels(a: (i32, i32), b: (i32, i32), mut put: impl FnMut(i32, i32)) {
    let (dx, dy) = ((b.0 - a.0).abs(), -(b.1 - a.1).abs());
    let (sx, sy) = ((b.0 - a.0).signum(), (b.1 - a.1).signum());
    let (mut x, mut y, mut e) = (a.0, a.1, dx + dy);
    loop {
        put(x, y);
        if (x, y) == b {
            return;
        }
        let e2 = 2 * e;
        if e2 >= dy {
            e += dy;
            x += sx;
        }
        if e2 <= dx {
            e += dx;
            y += sy;
        }
    }
}

/// Draws `points` as a solid line of `color`, `width` pixels wide, with a square pen: every
/// pixel of the line is within `width / 2` of the data, so a line never leaves its axes.
/// (plotters draws a wide line as a polygon whose mitred joins, where a dense, noisy series turns
/// back on itself, send spikes far outside the axes.) A non-finite point breaks the line.
/// `root` may be a part of the picture (a panel): the chart's pixels are the picture's.
fn polyline(
    root: &Area<'_>,
    chart: &Chart<'_, '_>,
    points: &[(f64, f64)],
    color: RGBColor,
    width: u32,
) -> Result<(), String> {
    let w = width.max(1) as i32;
    let lo = -(w - 1) / 2;
    let (bx, by) = root.get_base_pixel();
    let mut result = Ok(());
    let mut stamp = |x: i32, y: i32| {
        for dx in lo..lo + w {
            for dy in lo..lo + w {
                if result.is_ok() {
                    result = root
                        .draw_pixel((x + dx - bx, y + dy - by), &color)
                        .map_err(|e| e.to_string());
                }
            }
        }
    };
    let mut last: Option<(i32, i32)> = None;
    for &(x, y) in points {
        if !(x.is_finite() && y.is_finite()) {
            last = None;
            continue;
        }
        let p = chart.backend_coord(&(x, y));
        match last {
            Some(q) if q == p => {}
            Some(q) => line_pixels(q, p, &mut stamp),
            None => stamp(p.0, p.1),
        }
        last = Some(p);
    }
    result
}

/// Fills the area between `lower` and `upper` (the same x values), one pixel column at a time,
/// linearly interpolated between the points; a non-finite point leaves a gap.
fn fill_between(
    root: &Area<'_>,
    chart: &Chart<'_, '_>,
    lower: &[(f64, f64)],
    upper: &[(f64, f64)],
    color: RGBColor,
) -> Result<(), String> {
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let columns: Vec<Option<((i32, i32), i32)>> = lower
        .iter()
        .zip(upper)
        .map(|(a, b)| {
            (finite(a) && finite(b)).then(|| (chart.backend_coord(a), chart.backend_coord(b).1))
        })
        .collect();
    let (bx, by) = root.get_base_pixel();
    let column = |x: i32, y0: f64, y1: f64| {
        let (lo, hi) = (y0.min(y1).round() as i32, y0.max(y1).round() as i32);
        (lo..=hi).try_for_each(|y| root.draw_pixel((x - bx, y - by), &color))
    };
    for pair in columns.windows(2) {
        let (Some(((xa, la), ua)), Some(((xb, lb), ub))) = (pair[0], pair[1]) else {
            continue;
        };
        let span = (xb - xa).max(1);
        for x in xa..=xb {
            let t = f64::from(x - xa) / f64::from(span);
            let lerp = |a: i32, b: i32| f64::from(a) + t * f64::from(b - a);
            column(x, lerp(la, lb), lerp(ua, ub)).map_err(|e| e.to_string())?;
        }
    }
    if let [Some(((x, l), u))] = columns[..] {
        column(x, f64::from(l), f64::from(u)).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// One line of a chart.
pub struct Series<'a> {
    /// Legend label (an empty label has no legend entry).
    pub label: &'a str,
    /// Points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: RGBColor,
}

/// A line with its width, for [`draw_lines`] (which draws the first on top).
struct Styled<'a> {
    label: String,
    points: &'a [(f64, f64)],
    color: RGBColor,
    width: u32,
    /// Shown in the legend as a wide band (the series itself is drawn `width` wide).
    band: bool,
}

/// Draws `series` onto `root` (a 900 x 540 picture) and returns the pixel rectangle of the plot
/// area, `(x range, y range)`. The axes cover every finite point; an x axis whose points are all
/// whole numbers (generations, trials, steps) is labelled with integers.
fn draw_lines(
    root: &Area<'_>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Styled<'_>],
) -> Result<PixelRect, String> {
    draw_chart(root, title, x_label, y_label, series, |_, _| Ok(()))
}

/// [`draw_lines`], with `under` drawn after the axes and before the lines.
fn draw_chart(
    root: &Area<'_>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Styled<'_>],
    under: impl FnOnce(&Area<'_>, &Chart<'_, '_>) -> Result<(), String>,
) -> Result<PixelRect, String> {
    fonts();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let entries: Vec<Entry> = series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| Entry {
            label: s.label.clone(),
            glyph: Glyph::Line(s.color, if s.band { 10 } else { s.width }),
        })
        .collect();
    let body = frame(root, title, &entries)?;
    let ((x0, x1), (y0, y1)) = bounds(series.iter().map(|s| s.points));
    let integer_x = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .all(|p| p.0.fract() == 0.0);
    let mut chart = ChartBuilder::on(&body)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let x_ticks = if integer_x {
        MAX_TICKS.min((x1 - x0) as usize + 1).max(2)
    } else {
        MAX_TICKS
    };
    let (x_step, y_step) = (tick_step(x0, x1, x_ticks), tick_step(y0, y1, MAX_TICKS));
    let x_fmt = move |v: &f64| {
        if integer_x {
            integer_label(*v)
        } else {
            tick_label(*v, x_step)
        }
    };
    let y_fmt = move |v: &f64| tick_label(*v, y_step);
    chart
        .configure_mesh()
        .x_labels(x_ticks)
        .y_labels(MAX_TICKS)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", LABEL_FONT))
        .axis_desc_style(("sans-serif", LABEL_FONT))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(|e| e.to_string())?;
    under(root, &chart)?;
    // The first series is drawn last, on top of the others.
    for s in series.iter().rev() {
        polyline(root, &chart, s.points, s.color, s.width)?;
    }
    Ok(chart.plotting_area().get_pixel_range())
}

/// Draws `styled` into a PNG at `path`.
fn write_lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    styled: &[Styled<'_>],
) -> Result<()> {
    let root = BitMapBackend::new(path, (900, 540)).into_drawing_area();
    draw_lines(&root, title, x_label, y_label, styled).map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// Draws `series` as lines into a PNG at `path`, with the legend above the plot. The axes cover
/// every point; an x axis of whole numbers (generations, trials, steps) gets integer labels.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series<'_>],
) -> Result<()> {
    write_lines(path, title, x_label, y_label, &two_wide(series))
}

/// One chart of a [`panels`] picture.
pub struct Panel<'a> {
    /// The chart's title.
    pub title: String,
    /// The x axis's label.
    pub x_label: &'a str,
    /// The y axis's label.
    pub y_label: &'a str,
    /// Its lines.
    pub series: Vec<Series<'a>>,
}

/// Draws `panels` side by side, `columns` to a row (each 600 x 420, with its own title, legend
/// and axes), under one `title`, into a PNG at `path`.
pub fn panels(path: &Path, title: &str, columns: usize, panels: &[Panel<'_>]) -> Result<()> {
    grid(path, title, columns, panels.len(), |area, k| {
        let panel = &panels[k];
        draw_lines(
            area,
            &panel.title,
            panel.x_label,
            panel.y_label,
            &two_wide(&panel.series),
        )
        .map(|_| ())
    })
}

/// Draws `count` charts side by side, `columns` to a row (each 600 x 420, drawn by
/// `draw(area, k)`), under one `title`, into a PNG at `path`.
fn grid(
    path: &Path,
    title: &str,
    columns: usize,
    count: usize,
    draw_one: impl Fn(&Area<'_>, usize) -> Result<(), String>,
) -> Result<()> {
    let columns = columns.clamp(1, count.max(1));
    let rows = count.div_ceil(columns).max(1);
    let size = (600 * columns as u32, 420 * rows as u32 + 40);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    fonts();
    let draw = || -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let body = root
            .margin(TOP, 0, 0, 0)
            .titled(title, ("sans-serif", TITLE_FONT))
            .map_err(|e| e.to_string())?;
        for (k, area) in body
            .split_evenly((rows, columns))
            .iter()
            .enumerate()
            .take(count)
        {
            draw_one(area, k)?;
        }
        Ok(())
    };
    draw().map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// Points drawn as square dots of one colour, for [`scatter`].
pub struct Dots<'a> {
    /// Legend label (an empty label has no legend entry).
    pub label: &'a str,
    /// The points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Their colour.
    pub color: RGBColor,
    /// The dots' side, pixels.
    pub size: u32,
}

/// One chart of a [`scatter`] picture.
pub struct DotPanel<'a> {
    /// The chart's title.
    pub title: String,
    /// The x axis's label.
    pub x_label: &'a str,
    /// The y axis's label.
    pub y_label: &'a str,
    /// Its sets of points, the first drawn on top.
    pub dots: Vec<Dots<'a>>,
}

/// Draws `panels` of points side by side, `columns` to a row (each 600 x 420, with its own
/// title, legend and axes covering every point), under one `title`, into a PNG at `path`: fronts
/// of a multi-objective run, say.
pub fn scatter(path: &Path, title: &str, columns: usize, panels: &[DotPanel<'_>]) -> Result<()> {
    grid(path, title, columns, panels.len(), |area, k| {
        let panel = &panels[k];
        // Each point alone between non-finite ones: the line's pen stamps one square there.
        let apart: Vec<Vec<(f64, f64)>> = panel
            .dots
            .iter()
            .map(|d| {
                d.points
                    .iter()
                    .flat_map(|&p| [p, (f64::NAN, f64::NAN)])
                    .collect()
            })
            .collect();
        let styled: Vec<Styled<'_>> = panel
            .dots
            .iter()
            .zip(&apart)
            .map(|(d, points)| Styled {
                label: d.label.to_string(),
                points,
                color: d.color,
                width: d.size.max(1),
                band: false,
            })
            .collect();
        draw_lines(area, &panel.title, panel.x_label, panel.y_label, &styled).map(|_| ())
    })
}

/// `series` as lines two pixels wide.
fn two_wide<'a>(series: &'a [Series<'_>]) -> Vec<Styled<'a>> {
    series
        .iter()
        .map(|s| Styled {
            label: s.label.to_string(),
            points: &s.points,
            color: s.color,
            width: 2,
            band: false,
        })
        .collect()
}

/// Draws the median of many runs over a shaded band from the first to the third quartile into a
/// PNG at `path` (what `animat seeds` draws); `rows` are `(x, [first quartile, median, third
/// quartile])`. With `smooth`, each of the three curves is first replaced by its centred moving
/// median over [`median_window`] points, and the legend says so: for runs with one noisy score
/// per generation (Michigan, learners), where the raw quartiles are as unreadable as the raw
/// score.
pub fn quartiles(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    rows: &[(f64, [f64; 3])],
    smooth: bool,
) -> Result<()> {
    let curve = |k: usize| -> Vec<(f64, f64)> {
        let raw: Vec<(f64, f64)> = rows.iter().map(|(x, q)| (*x, q[k])).collect();
        if smooth {
            moving_median(&raw, median_window(raw.len()))
        } else {
            raw
        }
    };
    let (q1, median, q3) = (curve(0), curve(1), curve(2));
    let suffix = if smooth {
        format!(", moving median of {}", median_window(rows.len()))
    } else {
        String::new()
    };
    let band = RGBColor(190, 205, 235);
    let root = BitMapBackend::new(path, (900, 540)).into_drawing_area();
    let styled = [
        Styled {
            label: format!("median{suffix}"),
            points: &median,
            color: RGBColor(0, 90, 200),
            width: 2,
            band: false,
        },
        // The band between them is filled below; its edges are drawn one pixel wide.
        Styled {
            label: format!("first to third quartile{suffix}"),
            points: &q1,
            color: band,
            width: 1,
            band: true,
        },
        Styled {
            label: String::new(),
            points: &q3,
            color: band,
            width: 1,
            band: false,
        },
    ];
    draw_chart(&root, title, x_label, y_label, &styled, |root, chart| {
        fill_between(root, chart, &q1, &q3, band)
    })
    .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// A filled region between two curves, for [`lines_over_bands`].
pub(crate) struct Band<'a> {
    /// Legend label (an empty label has no legend entry).
    pub label: &'a str,
    /// The lower edge `(x, y)`.
    pub lower: Vec<(f64, f64)>,
    /// The upper edge, at the same x values as `lower`.
    pub upper: Vec<(f64, f64)>,
    /// Fill colour (a light one, so the lines drawn over it stay readable).
    pub color: RGBColor,
}

/// Draws `bands` filled (each from its lower to its upper edge, the later ones over the earlier)
/// and `series` as lines over them into a PNG at `path`, the legend above the plot (lines
/// first, then the bands as wide strokes). The axes cover every line and band.
pub(crate) fn lines_over_bands(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    bands: &[Band<'_>],
    series: &[Series<'_>],
) -> Result<()> {
    let root = BitMapBackend::new(path, (900, 540)).into_drawing_area();
    draw_bands(&root, title, x_label, y_label, bands, series).map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// [`lines_over_bands`] onto `root`; returns the plot area as [`draw_lines`].
fn draw_bands(
    root: &Area<'_>,
    title: &str,
    x_label: &str,
    y_label: &str,
    bands: &[Band<'_>],
    series: &[Series<'_>],
) -> Result<PixelRect, String> {
    let mut styled = two_wide(series);
    for b in bands {
        for (points, label) in [(&b.lower, b.label), (&b.upper, "")] {
            styled.push(Styled {
                label: label.to_string(),
                points,
                color: b.color,
                width: 1,
                band: !label.is_empty(),
            });
        }
    }
    draw_chart(root, title, x_label, y_label, &styled, |root, chart| {
        bands
            .iter()
            .try_for_each(|b| fill_between(root, chart, &b.lower, &b.upper, b.color))
    })
}

/// The colours of several series on one chart, in order (methods, settings, sweeps, walks):
/// take `PALETTE[k % PALETTE.len()]` for the k-th.
pub(crate) const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 90, 200),
    RGBColor(200, 40, 40),
    RGBColor(0, 150, 60),
    RGBColor(150, 100, 0),
    RGBColor(120, 0, 160),
    RGBColor(0, 0, 0),
];

/// One setting of a [`bands`] picture: its label, colour and `(x, [first quartile, median, third
/// quartile])` rows.
pub struct MedianBand<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Line colour.
    pub color: RGBColor,
    /// `(x, [q1, median, q3])`.
    pub rows: Vec<(f64, [f64; 3])>,
}

/// The rows of a [`MedianBand`] from many runs' `(x, y)` series (one per seed): for every x
/// that some run has, `[first quartile, median, third quartile]` of the runs' y at that x (the
/// runs without it do not count), in increasing x. Per-trial learning curves over seeds are
/// drawn from it (the hip's [`learning_curves`](crate::system::hip::learning_curves) does).
///
/// ```
/// let runs = vec![vec![(1.0, 1.0), (2.0, 4.0)], vec![(1.0, 3.0)], vec![(1.0, 2.0)]];
/// let rows = animat::plot::per_x_quartiles(&runs);
/// assert_eq!(rows, vec![(1.0, [1.5, 2.0, 2.5]), (2.0, [4.0, 4.0, 4.0])]);
/// ```
pub fn per_x_quartiles(runs: &[Vec<(f64, f64)>]) -> Vec<(f64, [f64; 3])> {
    let mut xs: Vec<f64> = runs.iter().flatten().map(|p| p.0).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs.into_iter()
        .map(|x| {
            let ys: Vec<f64> = runs
                .iter()
                .flat_map(|r| r.iter().filter(|p| p.0 == x).map(|p| p.1))
                .collect();
            (x, crate::stats::quartiles(ys))
        })
        .collect()
}

/// Draws several settings' medians (thick lines) and first and third quartiles (thin lines of
/// the same colour) into a PNG at `path`: many runs of several settings on one axis, where
/// filled bands would hide each other.
pub fn bands(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    bands: &[MedianBand<'_>],
) -> Result<()> {
    let curves: Vec<[Vec<(f64, f64)>; 3]> = bands
        .iter()
        .map(|b| std::array::from_fn(|k| b.rows.iter().map(|(x, q)| (*x, q[k])).collect()))
        .collect();
    let mut styled = Vec::new();
    for (b, [q1, median, q3]) in bands.iter().zip(&curves) {
        styled.push(Styled {
            label: b.label.to_string(),
            points: median,
            color: b.color,
            width: 3,
            band: false,
        });
        for q in [q1, q3] {
            styled.push(Styled {
                label: String::new(),
                points: q,
                color: b.color,
                width: 1,
                band: false,
            });
        }
    }
    write_lines(path, title, x_label, y_label, &styled)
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

/// Draws a world of `size` (width, height) in metres, to scale, with its obstacles and tracks into
/// a PNG at `path`. Each track is a line with a dot at its start (a one-point track is just the
/// dot) and a red cross at each of its marks; the legend above the picture names the tracks and,
/// when there are any, the start dots and the crosses.
pub fn world(
    path: &Path,
    title: &str,
    size: (f64, f64),
    shapes: &[Shape],
    tracks: &[Track<'_>],
) -> Result<()> {
    fonts();
    // Legend: the paths, their start dots, the one-point tracks (e.g. the goal), the crosses.
    let lines: Vec<&Track<'_>> = tracks.iter().filter(|t| t.points.len() >= 2).collect();
    let mut entries: Vec<Entry> = lines
        .iter()
        .filter(|t| !t.label.is_empty())
        .map(|t| Entry {
            label: t.label.to_string(),
            glyph: Glyph::Line(t.color, 2),
        })
        .collect();
    if let Some(first) = lines.first() {
        entries.push(Entry {
            label: if lines.len() > 1 {
                "start / restart".into()
            } else {
                "start".into()
            },
            glyph: Glyph::Dot(first.color),
        });
    }
    entries.extend(
        tracks
            .iter()
            .filter(|t| t.points.len() == 1 && !t.label.is_empty())
            .map(|t| Entry {
                label: t.label.to_string(),
                glyph: Glyph::Dot(t.color),
            }),
    );
    if tracks.iter().any(|t| !t.marks.is_empty()) {
        entries.push(Entry {
            label: "collision".into(),
            glyph: Glyph::Cross(RED),
        });
    }
    // The plot area keeps the world's aspect ratio: 900 px wide less the margins and the y labels,
    // and at most 1 200 px high (a tall world is drawn narrower); however large or oddly shaped
    // the world, the picture stays the size of a screen.
    let (margin, x_area, y_area) = (12u32, 45u32, 60u32);
    let aspect = size.1 / size.0;
    let aspect = if aspect.is_finite() && aspect > 0.0 {
        aspect
    } else {
        1.0
    };
    let (max_w, max_h) = (900.0 - f64::from(2 * margin + y_area), 1200.0);
    let (plot_w, plot_h) = if max_w * aspect <= max_h {
        (max_w, (max_w * aspect).max(60.0))
    } else {
        ((max_h / aspect).max(120.0), max_h)
    };
    let (plot_w, plot_h) = (plot_w.round() as u32, plot_h.round() as u32);
    let px = (plot_w + 2 * margin + y_area).max(400);
    let probe = BitMapBackend::new(path, (px, 100)).into_drawing_area();
    let title_h = probe
        .estimate_text_size(
            title,
            &TextStyle::from(("sans-serif", TITLE_FONT).into_font()),
        )
        .map(|(_, h)| h + 2 * (h / 2).min(5))
        .unwrap_or(34);
    let legend_h = if entries.is_empty() {
        0
    } else {
        legend_layout(&probe, &entries, px - 40).len() as u32 * LEGEND_ROW + 6
    };
    drop(probe);
    let py = TOP + plot_h + 2 * margin + x_area + title_h + legend_h;
    let root = BitMapBackend::new(path, (px, py)).into_drawing_area();
    draw_world(
        &root,
        title,
        size,
        shapes,
        tracks,
        &entries,
        (margin, x_area, y_area),
    )
    .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

fn draw_world(
    root: &Area<'_>,
    title: &str,
    size: (f64, f64),
    shapes: &[Shape],
    tracks: &[Track<'_>],
    entries: &[Entry],
    (margin, x_area, y_area): (u32, u32, u32),
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let body = frame(root, title, entries)?;
    let mut chart = ChartBuilder::on(&body)
        .margin(margin)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(0.0..size.0, 0.0..size.1)
        .map_err(|e| e.to_string())?;
    let (x_step, y_step) = (
        tick_step(0.0, size.0, WORLD_TICKS),
        tick_step(0.0, size.1, WORLD_TICKS),
    );
    let x_fmt = move |v: &f64| tick_label(*v, x_step);
    let y_fmt = move |v: &f64| tick_label(*v, y_step);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(WORLD_TICKS)
        .y_labels(WORLD_TICKS)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", LABEL_FONT))
        .axis_desc_style(("sans-serif", LABEL_FONT))
        .draw()
        .map_err(|e| e.to_string())?;
    let grey = RGBColor(150, 150, 150);
    for s in shapes {
        match *s {
            Shape::Rect(x0, y0, x1, y1) => {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, y0), (x1, y1)],
                        grey.filled(),
                    )))
                    .map_err(|e| e.to_string())?;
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
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    for t in tracks {
        polyline(root, &chart, t.points, t.color, 2)?;
        if let Some(&start) = t.points.first() {
            chart
                .draw_series(std::iter::once(Circle::new(start, 5, t.color.filled())))
                .map_err(|e| e.to_string())?;
        }
        chart
            .draw_series(
                t.marks
                    .iter()
                    .map(|&p| Cross::new(p, 6, RED.stroke_width(2))),
            )
            .map_err(|e| e.to_string())?;
    }
    Ok(())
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

/// The per-step series `field.1`, `field.2`, ... of every log line (see
/// `LearnerEvolver::with_step_log`), joined in order: `(step, value)` with the steps counted
/// from 1 across the lines (a learner's trials). A null value (not finite) keeps its step and
/// breaks the line.
pub fn step_column(log: &[serde_json::Value], field: &str) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for v in log {
        for k in 1.. {
            match v.get(format!("{field}.{k}")) {
                Some(x) => out.push(((out.len() + 1) as f64, x.as_f64().unwrap_or(f64::NAN))),
                None => break,
            }
        }
    }
    out
}

/// The `(generation, field)` points of a log.
pub fn column(log: &[serde_json::Value], field: &str) -> Vec<(f64, f64)> {
    log.iter()
        .filter_map(|v| Some((v.get("generation")?.as_f64()?, v.get(field)?.as_f64()?)))
        .collect()
}

/// Whether a log has one score per generation: `best`, `mean` and `worst` equal on every line,
/// or `std` zero on every line (a Michigan system or a learner, one episode per generation).
pub(crate) fn one_score_per_generation(log: &[serde_json::Value]) -> bool {
    let field = |v: &serde_json::Value, f: &str| v.get(f).and_then(|x| x.as_f64());
    let equal = log.iter().all(|v| {
        matches!(
            (field(v, "best"), field(v, "mean"), field(v, "worst")),
            (Some(b), Some(m), Some(w)) if b == m && m == w
        )
    });
    let no_spread = log.iter().all(|v| field(v, "std") == Some(0.0));
    !log.is_empty() && (equal || no_spread)
}

/// The window of the moving median over `n` points: `2 * max(2, n / 100) + 1` (5 up to 299
/// points, 41 for 2 000).
pub fn median_window(n: usize) -> usize {
    2 * (n / 100).max(2) + 1
}

/// The centred moving median of `points`' y values over `window` points (odd), truncated at the
/// ends (the first point is the median of the first `window / 2 + 1`).
pub(crate) fn moving_median(points: &[(f64, f64)], window: usize) -> Vec<(f64, f64)> {
    let half = window / 2;
    let mut buf = Vec::with_capacity(window);
    (0..points.len())
        .map(|i| {
            buf.clear();
            let hi = (i + half + 1).min(points.len());
            buf.extend(points[i.saturating_sub(half)..hi].iter().map(|p| p.1));
            buf.sort_by(f64::total_cmp);
            let m = buf.len();
            let median = if m % 2 == 1 {
                buf[m / 2]
            } else {
                0.5 * (buf[m / 2 - 1] + buf[m / 2])
            };
            (points[i].0, median)
        })
        .collect()
}

/// A line of `fitness.png`: label, points, colour, width.
type Owned = (String, Vec<(f64, f64)>, RGBColor, u32);

/// The lines of `fitness.png` for a log. With a population per generation: best, mean and worst,
/// over a wide grey band of the best so far (which the best of an elitist run covers). With one
/// score per generation ([`one_score_per_generation`]): the raw score, faint, its moving median
/// ([`median_window`]) and the best so far.
fn fitness_lines(log: &[serde_json::Value], unit: &str) -> Vec<Owned> {
    let best_so_far = column(log, "best_so_far");
    if one_score_per_generation(log) {
        let raw = column(log, "best");
        let w = median_window(raw.len());
        let median = moving_median(&raw, w);
        vec![
            ("best so far".into(), best_so_far, BLACK, 2),
            (
                format!("moving median ({w} {unit}s)"),
                median,
                RGBColor(0, 90, 200),
                2,
            ),
            ("score".into(), raw, RGBColor(160, 190, 235), 1),
        ]
    } else {
        vec![
            ("best".into(), column(log, "best"), RGBColor(0, 90, 200), 2),
            ("mean".into(), column(log, "mean"), RGBColor(0, 160, 60), 2),
            (
                "worst".into(),
                column(log, "worst"),
                RGBColor(200, 120, 0),
                2,
            ),
            (
                "best so far".into(),
                best_so_far,
                RGBColor(200, 200, 200),
                8,
            ),
        ]
    }
}

/// `DIR/fitness.png`, from the run's log: for a population, best, mean and worst score per
/// generation and the best so far; for one score per generation (Michigan, learners), the raw
/// score drawn faintly, its centred moving median over [`median_window`] generations and the
/// best so far.
pub fn fitness(dir: &Path) -> Result<std::path::PathBuf> {
    let log = read_log(dir)?;
    let out = dir.join("fitness.png");
    let trials = log.iter().all(|v| v.get("trial").is_some()) && !log.is_empty();
    let unit = if trials { "trial" } else { "generation" };
    let lines = fitness_lines(&log, unit);
    let styled: Vec<Styled<'_>> = lines
        .iter()
        .map(|(label, points, color, width)| Styled {
            label: label.clone(),
            points,
            color: *color,
            width: *width,
            band: false,
        })
        .collect();
    let title = match (one_score_per_generation(&log), trials) {
        (true, true) => "score per trial",
        (true, false) => "score per generation (one episode each)",
        (false, _) => "score per generation",
    };
    write_lines(&out, title, unit, "score", &styled)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    const PEN: RGBColor = RGBColor(255, 0, 255);

    /// Draws `series` (unlabelled, in the colour [`PEN`]) into a buffer; returns the plot area and
    /// every pixel of that colour.
    fn render(
        series: &[(&[(f64, f64)], u32)],
        fill: Option<[&[(f64, f64)]; 2]>,
    ) -> (PixelRect, Vec<(i32, i32)>) {
        let (w, h) = (900u32, 540u32);
        let mut buf = vec![0u8; (w * h * 3) as usize];
        let area = {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            let styled: Vec<Styled<'_>> = series
                .iter()
                .map(|&(points, width)| Styled {
                    label: String::new(),
                    points,
                    color: PEN,
                    width,
                    band: false,
                })
                .collect();
            let area = draw_chart(
                &root,
                "test",
                "generation",
                "score",
                &styled,
                |r, c| match fill {
                    Some([lo, hi]) => fill_between(r, c, lo, hi, PEN),
                    None => Ok(()),
                },
            )
            .unwrap();
            root.present().unwrap();
            area
        };
        let pen: Vec<(i32, i32)> = buf
            .chunks(3)
            .enumerate()
            .filter(|(_, p)| p == &[PEN.0, PEN.1, PEN.2])
            .map(|(i, _)| ((i as u32 % w) as i32, (i as u32 / w) as i32))
            .collect();
        (area, pen)
    }

    /// A Michigan-like score: 2 000 generations of noise in [0, 1.1] with sharp single spikes.
    fn noisy(n: usize) -> Vec<(f64, f64)> {
        let mut state = 12345u64;
        (0..n)
            .map(|i| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (state >> 11) as f64 / (1u64 << 53) as f64;
                (i as f64, if i % 97 == 0 { 1.1 } else { 0.7 * u })
            })
            .collect()
    }

    #[test]
    fn dense_noisy_lines_stay_inside_their_axes() {
        let raw = noisy(2000);
        for width in [1, 2, 8] {
            let ((xs, ys), pen) = render(&[(&raw, width)], None);
            assert!(pen.len() > 2000, "the line is drawn ({} pixels)", pen.len());
            let m = width as i32 / 2 + 1;
            let outside: Vec<_> = pen
                .iter()
                .filter(|&&(x, y)| {
                    x < xs.start - m || x > xs.end + m || y < ys.start - m || y > ys.end + m
                })
                .collect();
            assert!(
                outside.is_empty(),
                "width {width}: {} pixels outside {xs:?} x {ys:?}, e.g. {:?}",
                outside.len(),
                &outside[..outside.len().min(5)]
            );
            // The axes cover the data: the spikes reach the top tenth of the plot.
            let top = ys.start + (ys.end - ys.start) / 10;
            assert!(pen.iter().any(|&(_, y)| y <= top), "width {width}");
        }
    }

    #[test]
    fn a_band_is_filled_inside_the_axes() {
        let lo: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, 0.0)).collect();
        let hi: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, 1.0 + (i % 3) as f64)).collect();
        let ((xs, ys), pen) = render(&[(&lo, 1), (&hi, 1)], Some([&lo, &hi]));
        let inside = |&(x, y): &(i32, i32)| xs.contains(&x) && ys.contains(&y);
        assert!(pen.iter().all(inside));
        // Most of the area under 1.0 is filled.
        let plot_px = (xs.end - xs.start) * (ys.end - ys.start);
        assert!(pen.len() as i32 > plot_px / 4, "{} of {plot_px}", pen.len());
    }

    #[test]
    fn bands_are_filled_under_their_lines() {
        const FILL: RGBColor = RGBColor(1, 200, 3);
        const LINE: RGBColor = RGBColor(250, 1, 2);
        let (w, h) = (900u32, 540u32);
        let mut buf = vec![0u8; (w * h * 3) as usize];
        let lower: Vec<(f64, f64)> = (0..=20).map(|i| (i as f64, -1.0)).collect();
        let upper: Vec<(f64, f64)> = (0..=20).map(|i| (i as f64, 1.0)).collect();
        let line: Vec<(f64, f64)> = (0..=20).map(|i| (i as f64, 0.0)).collect();
        let (xs, ys) = {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            let area = draw_bands(
                &root,
                "test",
                "x",
                "y",
                &[Band {
                    label: "region",
                    lower,
                    upper,
                    color: FILL,
                }],
                &[Series {
                    label: "line",
                    points: line,
                    color: LINE,
                }],
            )
            .unwrap();
            root.present().unwrap();
            area
        };
        let at = |x: i32, y: i32| {
            let i = 3 * (y as usize * w as usize + x as usize);
            RGBColor(buf[i], buf[i + 1], buf[i + 2])
        };
        let count = |c: RGBColor| {
            (ys.start..ys.end)
                .flat_map(|y| (xs.start..xs.end).map(move |x| (x, y)))
                .filter(|&(x, y)| at(x, y) == c)
                .count() as i32
        };
        // The band spans the whole y range but its 5 % pads: most of the plot is filled.
        let plot_px = (xs.end - xs.start) * (ys.end - ys.start);
        assert!(
            count(FILL) > plot_px * 3 / 4,
            "{} of {plot_px}",
            count(FILL)
        );
        // The line is drawn over the band, across the plot's middle.
        let mid = (ys.start + ys.end) / 2;
        let cx = (xs.start + xs.end) / 2;
        assert!((mid - 2..=mid + 2).any(|y| at(cx, y) == LINE));
        assert!(count(LINE) > xs.end - xs.start);
        // Above and below the band the plot is not filled.
        assert_ne!(at(cx, ys.start + 2), FILL);
        assert_ne!(at(cx, ys.end - 2), FILL);
    }

    #[test]
    fn tick_labels_are_plain_numbers() {
        assert_eq!(tick_step(0.0, 2000.0, 10), 500.0);
        assert_eq!(tick_step(0.0, 40.0, 10), 5.0);
        assert_eq!(tick_step(-0.056, 1.18, 10), 0.2);
        assert_eq!(tick_step(0.0, 10.0, 11), 1.0);
        assert_eq!(tick_step(0.0, 0.5, 11), 0.05);
        assert_eq!(tick_label(0.2, 0.2), "0.2");
        assert_eq!(tick_label(0.30000000000000004, 0.1), "0.3");
        assert_eq!(tick_label(600.0, 100.0), "600");
        assert_eq!(tick_label(-0.0, 0.5), "0.0");
        assert_eq!(tick_label(-1e-17, 0.5), "0.0");
        assert_eq!(tick_label(-0.5, 0.5), "-0.5");
        assert_eq!(tick_label(0.25, 0.5), "0.25");
        assert_eq!(tick_label(0.15, 0.05), "0.15");
        assert_eq!(integer_label(20.0), "20");
        assert_eq!(integer_label(-0.0), "0");
        assert_eq!(integer_label(2.5), "");
    }

    #[test]
    fn axes_cover_every_series() {
        let a = [(1.0, 0.0), (100.0, 580.0)];
        let b = [(1.0, -3.0), (50.0, f64::NAN)];
        let ((x0, x1), (y0, y1)) = bounds([&a[..], &b[..]]);
        assert_eq!((x0, x1), (1.0, 100.0));
        assert!(y0 < -3.0 && y1 > 580.0, "{y0} {y1}");
        // A flat line gets a visible range.
        let ((_, _), (y0, y1)) = bounds([&[(0.0, 100.0), (5.0, 100.0)][..]]);
        assert!(y0 < 100.0 && y1 > 100.0 && y1 - y0 >= 1.0, "{y0} {y1}");
    }

    #[test]
    fn moving_median_drops_spikes_and_keeps_the_ends() {
        let p: Vec<(f64, f64)> = [1.0, 100.0, 2.0, 3.0, 4.0]
            .iter()
            .enumerate()
            .map(|(i, &y)| (i as f64, y))
            .collect();
        let m: Vec<f64> = moving_median(&p, 3).iter().map(|q| q.1).collect();
        assert_eq!(m, vec![50.5, 2.0, 3.0, 3.0, 3.5]);
        assert_eq!(moving_median(&p, 3)[4].0, 4.0);
        assert_eq!(median_window(2000), 41);
        assert_eq!(median_window(100), 5);
        assert_eq!(median_window(0), 5);
        assert!(moving_median(&[], 5).is_empty());
    }

    fn line(g: u64, best: f64, mean: f64, worst: f64, std: f64) -> serde_json::Value {
        json!({"generation": g, "best": best, "mean": mean, "worst": worst, "std": std,
               "best_so_far": best})
    }

    #[test]
    fn one_score_per_generation_is_read_from_the_log() {
        let single: Vec<_> = (0..5)
            .map(|g| line(g, g as f64, g as f64, g as f64, 0.0))
            .collect();
        assert!(one_score_per_generation(&single));
        let population: Vec<_> = (0..5).map(|g| line(g, 3.0, 2.0, 1.0, 0.8)).collect();
        assert!(!one_score_per_generation(&population));
        // A population that has converged on some generations is still a population.
        let mut converged = population.clone();
        converged[3] = line(3, 2.0, 2.0, 2.0, 0.0);
        assert!(!one_score_per_generation(&converged));
        assert!(!one_score_per_generation(&[]));

        let labels = |log: &[serde_json::Value]| -> Vec<String> {
            fitness_lines(log, "generation")
                .into_iter()
                .map(|l| l.0)
                .collect()
        };
        assert_eq!(
            labels(&single),
            ["best so far", "moving median (5 generations)", "score"]
        );
        assert_eq!(
            labels(&population),
            ["best", "mean", "worst", "best so far"]
        );
    }

    #[test]
    fn fitness_draws_a_picture_of_a_one_score_log() {
        let dir = tempfile::tempdir().unwrap();
        let log: String = noisy(300)
            .iter()
            .map(|&(g, y)| format!("{}\n", line(g as u64, y, y, y, 0.0)))
            .collect();
        std::fs::write(dir.path().join("log.jsonl"), log).unwrap();
        let png = fitness(dir.path()).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        std::fs::write(dir.path().join("log.jsonl"), "{\"generation\": 0,\n").unwrap();
        let e = fitness(dir.path()).unwrap_err().to_string();
        assert!(e.contains("log.jsonl") && e.contains("line 1"), "{e}");
    }
}
