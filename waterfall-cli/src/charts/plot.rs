//! A small chart description and its drawing with plotters (bitmap backend, bundled font).
//!
//! Logarithmic axes are drawn by plotting log₁₀ of the values on a linear axis and labelling
//! the ticks with the values themselves, so every chart goes through one code path.

use std::path::Path;

use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::*;

use super::font;
use crate::error::{CliError, Result};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Markers joined by a line.
    LineMarkers,
    /// Markers only.
    Markers,
    /// A line only.
    Line,
    /// A thick line (bounds, Pareto fronts).
    Bold,
}

/// Marker shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    Circle,
    /// Filled triangle.
    Triangle,
    /// Cross.
    Cross,
    /// Hollow square.
    Square,
    /// Large hollow circle (Pareto-optimal points, references).
    Ring,
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Points `(x, y)`; non-finite points and, on log axes, non-positive ones are skipped.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub colour: RGBColor,
    /// Line/marker style.
    pub style: Style,
    /// Marker shape.
    pub marker: Marker,
}

impl Series {
    /// A series with markers joined by a line.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, colour: RGBColor) -> Series {
        Series {
            label: label.into(),
            points,
            colour,
            style: Style::LineMarkers,
            marker: Marker::Circle,
        }
    }

    /// Sets the style.
    pub fn style(mut self, style: Style) -> Series {
        self.style = style;
        self
    }

    /// Sets the marker.
    pub fn marker(mut self, marker: Marker) -> Series {
        self.marker = marker;
        self
    }
}

/// One chart (a panel).
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title above the panel.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The series.
    pub series: Vec<Series>,
    /// Fixed y range (data units), else fitted to the data.
    pub y_range: Option<(f64, f64)>,
    /// Fixed x range (data units), else fitted to the data.
    pub x_range: Option<(f64, f64)>,
    /// Where the legend goes.
    pub legend: Legend,
}

/// Legend corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Upper right.
    #[default]
    UpperRight,
    /// Upper left.
    UpperLeft,
    /// Lower left.
    LowerLeft,
    /// Lower right.
    LowerRight,
}

/// A qualitative palette (Okabe–Ito, colour-blind safe) plus black.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(240, 228, 66),
];

/// The i-th palette colour (cycling).
pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Indices of the Pareto-optimal points of `(cost, error)` pairs (lower is better in both),
/// sorted by cost.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].0.is_finite() && points[i].1.is_finite())
        .collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[a].1.total_cmp(&points[b].1))
    });
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in idx {
        if points[i].1 < best {
            best = points[i].1;
            front.push(i);
        }
    }
    front
}

/// The Pareto front of `series` (all points together): a bold black staircase through the
/// Pareto-optimal points, and rings on those points. Append both to the chart.
pub fn pareto_series(series: &[Series]) -> Vec<Series> {
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.points.clone()).collect();
    let front = pareto_front(&all);
    let mut pts = Vec::new();
    for (n, &i) in front.iter().enumerate() {
        if n > 0 {
            pts.push((all[i].0, all[front[n - 1]].1));
        }
        pts.push(all[i]);
    }
    vec![
        Series::new("Pareto front", pts, BLACK).style(Style::Line),
        Series::new("", front.iter().map(|&i| all[i]).collect(), BLACK)
            .style(Style::Markers)
            .marker(Marker::Ring),
    ]
}

fn tf(v: f64, log: bool) -> f64 {
    if log { v.log10() } else { v }
}

fn fmt_tick(v: f64, log: bool, span: f64) -> String {
    if log && span >= 1.5 && (v - v.round()).abs() > 1e-6 {
        return String::new();
    }
    if !log && v.abs() < 1e-9 * span.abs() {
        return "0".into();
    }
    let x = if log { 10f64.powf(v) } else { v };
    let x = if log { round_sig(x, 2) } else { x };
    let a = x.abs();
    if x == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&a) {
        let e = a.log10().floor();
        let m = x / 10f64.powf(e);
        if (m.abs() - 1.0).abs() < 0.05 {
            format!("1e{e}")
        } else {
            format!("{m:.1}e{e}")
        }
    } else if a >= 100.0 {
        format!("{x:.0}")
    } else if a >= 1.0 {
        format!("{x:.3}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{x:.4}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}

fn round_sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let e = x.abs().log10().floor() as i32 - digits + 1;
    let f = 10f64.powi(e);
    (x / f).round() * f
}

fn range(vals: impl Iterator<Item = f64>, fixed: Option<(f64, f64)>, log: bool) -> (f64, f64) {
    if let Some((a, b)) = fixed {
        return (tf(a, log), tf(b, log));
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.06 * (hi - lo) } else { 0.5 };
    (lo - pad, hi + pad)
}

fn usable(s: &Series, c: &Chart) -> Vec<(f64, f64)> {
    s.points
        .iter()
        .filter(|(x, y)| {
            x.is_finite() && y.is_finite() && (!c.log_x || *x > 0.0) && (!c.log_y || *y > 0.0)
        })
        .map(|&(x, y)| (tf(x, c.log_x), tf(y, c.log_y)))
        .collect()
}

fn draw_one<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    c: &Chart,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB::ErrorType: 'static,
{
    let pts: Vec<Vec<(f64, f64)>> = c.series.iter().map(|s| usable(s, c)).collect();
    let xr = range(pts.iter().flatten().map(|p| p.0), c.x_range, c.log_x);
    let yr = range(pts.iter().flatten().map(|p| p.1), c.y_range, c.log_y);
    let mut chart = ChartBuilder::on(area)
        .caption(&c.title, (font::FAMILY, 19))
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    let (lx, ly) = (c.log_x, c.log_y);
    let (sx, sy) = (xr.1 - xr.0, yr.1 - yr.0);
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style((font::FAMILY, 13))
        .axis_desc_style((font::FAMILY, 15))
        .x_labels(if lx && sx >= 1.5 {
            sx.ceil() as usize + 1
        } else {
            8
        })
        .y_labels(if ly && sy >= 1.5 {
            sy.ceil() as usize + 1
        } else {
            8
        })
        .x_label_formatter(&|v| fmt_tick(*v, lx, sx))
        .y_label_formatter(&|v| fmt_tick(*v, ly, sy))
        .light_line_style(WHITE)
        .draw()?;
    for (s, p) in c.series.iter().zip(&pts) {
        let col = s.colour;
        let width = if s.style == Style::Bold { 3 } else { 2 };
        let line_style = ShapeStyle::from(&col).stroke_width(width);
        let has_line = matches!(s.style, Style::LineMarkers | Style::Line | Style::Bold);
        let has_markers = matches!(s.style, Style::LineMarkers | Style::Markers | Style::Bold);
        let label = (!s.label.is_empty()).then(|| s.label.clone());
        if has_line && p.len() > 1 {
            let a = chart.draw_series(LineSeries::new(p.clone(), line_style))?;
            if !has_markers && let Some(l) = &label {
                a.label(l.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], line_style));
            }
        }
        if !has_markers {
            continue;
        }
        let seg = if has_line { 9 } else { 0 };
        macro_rules! markers {
            ($shape:expr) => {{
                let a = chart.draw_series(p.iter().map(|&q| EmptyElement::at(q) + $shape))?;
                if let Some(l) = &label {
                    a.label(l.clone()).legend(move |(x, y)| {
                        EmptyElement::at((x + 9, y))
                            + PathElement::new(vec![(-seg, 0), (seg, 0)], line_style)
                            + $shape
                    });
                }
            }};
        }
        match s.marker {
            Marker::Circle => markers!(Circle::new((0, 0), 4, col.filled())),
            Marker::Triangle => markers!(TriangleMarker::new((0, 0), 5, col.filled())),
            Marker::Cross => markers!(Cross::new((0, 0), 4, col.stroke_width(2))),
            Marker::Square => markers!(Rectangle::new([(-4, -4), (4, 4)], col.stroke_width(2))),
            Marker::Ring => markers!(Circle::new((0, 0), 7, col.stroke_width(2))),
        }
    }
    if c.series.iter().all(|s| s.label.is_empty()) {
        return Ok(());
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font((font::FAMILY, 13))
        .position(match c.legend {
            Legend::UpperRight => SeriesLabelPosition::UpperRight,
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
        })
        .draw()?;
    Ok(())
}

/// Draws `charts` in a grid of `cols` columns into a PNG of `size` pixels at `path`.
///
/// # Errors
/// The plotting library's error, or the PNG cannot be re-encoded ([`recompress_png`]).
pub fn draw(path: &Path, size: (u32, u32), charts: &[Chart], cols: usize) -> Result<()> {
    font::register();
    let plot_err = |e: DrawingAreaErrorKind<_>| CliError::Plot {
        path: path.to_path_buf(),
        source: Box::new(e),
    };
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let rows = charts.len().div_ceil(cols.max(1));
    let areas = root.split_evenly((rows, cols.max(1)));
    for (c, a) in charts.iter().zip(areas.iter()) {
        draw_one(a, c).map_err(plot_err)?;
    }
    root.present().map_err(plot_err)?;
    drop(root);
    recompress_png(path)
}

/// Re-encodes a PNG with the best compression (charts are committed; keep them small).
///
/// # Errors
/// The PNG cannot be read or written.
pub fn recompress_png(path: &Path) -> Result<()> {
    use image::ImageEncoder;
    let err = |source: image::ImageError| CliError::Image {
        path: path.to_path_buf(),
        source,
    };
    let img = image::open(path).map_err(err)?.to_rgb8();
    let file = std::fs::File::create(path).map_err(CliError::write(path))?;
    image::codecs::png::PngEncoder::new_with_quality(
        std::io::BufWriter::new(file),
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    )
    .write_image(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::Rgb8,
    )
    .map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let pts = [(1.0, 5.0), (2.0, 3.0), (3.0, 4.0), (4.0, 1.0), (0.5, 9.0)];
        assert_eq!(pareto_front(&pts), vec![4, 0, 1, 3]);
    }
}
