//! Plots with plotters and an embedded DejaVu font (no system libraries): line/scatter charts,
//! histograms, bar charts (each as PNG and SVG), and heat maps of per-pixel values (PNG).
//! Invariant: every plot is written atomically, and non-finite data points are skipped, not drawn.

use crate::images::write_png_rgb8 as write_png_rgb8_atomic;
use crate::output::write_atomic;
use anyhow::{Result, anyhow};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// Register the embedded font once per process; plotters panics on text without it.
pub fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped by the dejavu crate; failure is impossible
        // short of a corrupted build, and then text is simply not drawn.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A solid line.
    Line,
    /// Dots.
    Points,
    /// A line with dots at the data points.
    LinePoints,
}

/// One named series of (x, y) points.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// Data.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub mark: Mark,
    /// Palette index of its colour (`None`: the series' position in the chart); series that
    /// show one quantity two ways (measured and closed form) share one.
    pub color: Option<usize>,
}

impl Series {
    /// A series from points.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, mark: Mark) -> Self {
        Self {
            name: name.into(),
            points,
            mark,
            color: None,
        }
    }

    /// The same series drawn in palette colour `i`.
    pub fn with_color(mut self, i: usize) -> Self {
        self.color = Some(i);
        self
    }
}

/// Where the legend goes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LegendAt {
    /// Inside the plot, upper right.
    #[default]
    UpperRight,
    /// Inside the plot, lower left.
    LowerLeft,
    /// Inside the plot, upper left.
    UpperLeft,
    /// Inside the plot, lower right.
    LowerRight,
}

/// A chart of one or more series.
#[derive(Clone, Debug, Default)]
pub struct LineChart {
    /// Title above the plot.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Vertical marker lines (e.g. mesh edges on a scanline profile).
    pub vlines: Vec<f64>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Ticks on a logarithmic x axis (with a logarithmic y axis) at these values; empty: the
    /// plotting library's own.
    pub x_ticks: Vec<f64>,
    /// Where the legend goes.
    pub legend: LegendAt,
    /// The y range shown (`None`: the data's, padded by 5 %); room for the legend above the data.
    pub y_range: Option<(f64, f64)>,
}

/// Ten distinguishable colours (Tableau 10): a chart with more series reuses them, so charts
/// give series of one quantity one colour ([`Series::with_color`]).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// A tick label: the value with no trailing zeros (`8`, `0.5`, `1e-3`).
pub fn tick_label(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        return format!("{v:e}");
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Size of every chart, in pixels.
pub const CHART_SIZE: (u32, u32) = (800, 500);

fn range_of(vals: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (1e-3, 1.0) } else { (0.0, 1.0) };
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else {
        let pad = ((hi - lo) * 0.05).max(1e-9 + hi.abs() * 1e-6);
        (lo - pad, hi + pad)
    }
}

fn draw_line_chart<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    c: &LineChart,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err =
        |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing chart '{}': {e:?}", c.title);
    root.fill(&WHITE).map_err(err)?;
    let xs = c
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .chain(c.vlines.iter().copied());
    let ys = c.series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let (x0, x1) = range_of(xs, c.log_x);
    let (y0, y1) = c.y_range.unwrap_or_else(|| range_of(ys, c.log_y));
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(&c.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70);
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(c.x_label.as_str())
                .y_desc(c.y_label.as_str())
                .label_style(("sans-serif", 13))
                .x_label_formatter(&|v| tick_label(*v))
                .y_label_formatter(&|v| tick_label(*v))
                .draw()
                .map_err(err)?;
            for &x in &c.vlines {
                chart
                    .draw_series(LineSeries::new(
                        [(x, y0), (x, y1)],
                        RGBColor(200, 200, 200).stroke_width(1),
                    ))
                    .map_err(err)?;
            }
            for (i, s) in c.series.iter().enumerate() {
                let color = PALETTE[s.color.unwrap_or(i) % PALETTE.len()];
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .filter(|p| (!c.log_x || p.0 > 0.0) && (!c.log_y || p.1 > 0.0))
                    .collect();
                let legend_color = color;
                let drawn = match s.mark {
                    Mark::Line => chart
                        .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                        .map_err(err)?,
                    Mark::Points => chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                        .map_err(err)?,
                    Mark::LinePoints => {
                        chart
                            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                            .map_err(err)?;
                        chart
                            .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                            .map_err(err)?
                    }
                };
                if !s.name.is_empty() {
                    drawn.label(s.name.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], legend_color.stroke_width(3))
                    });
                }
            }
            if c.series.iter().any(|s| !s.name.is_empty()) {
                chart
                    .configure_series_labels()
                    .position(match c.legend {
                        LegendAt::UpperRight => SeriesLabelPosition::UpperRight,
                        LegendAt::LowerLeft => SeriesLabelPosition::LowerLeft,
                        LegendAt::UpperLeft => SeriesLabelPosition::UpperLeft,
                        LegendAt::LowerRight => SeriesLabelPosition::LowerRight,
                    })
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 13))
                    .draw()
                    .map_err(err)?;
            }
        }};
    }
    let ticks = c.x_ticks.clone();
    match (c.log_x, c.log_y) {
        (true, true) if !ticks.is_empty() => body!(
            builder
                .build_cartesian_2d(
                    (x0..x1).log_scale().with_key_points(ticks),
                    (y0..y1).log_scale()
                )
                .map_err(err)?
        ),
        (false, false) => body!(builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?),
        (true, false) => body!(
            builder
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(err)?
        ),
        (false, true) => body!(
            builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(err)?
        ),
        (true, true) => {
            body!(
                builder
                    .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                    .map_err(err)?
            )
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Render a chart with a backend-specific closure into PNG and SVG at `stem`.png / `stem`.svg.
fn both_formats(
    stem: &Path,
    draw_png: impl FnOnce(DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<()>,
    draw_svg: impl FnOnce(DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<()>,
) -> Result<Vec<PathBuf>> {
    register_fonts();
    let (w, h) = CHART_SIZE;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw_png(root)?;
    }
    let png = stem.with_extension("png");
    write_png_rgb8_atomic(&png, w, h, &buf)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        draw_svg(root)?;
    }
    let svg_path = stem.with_extension("svg");
    write_atomic(&svg_path, svg.as_bytes())?;
    Ok(vec![png, svg_path])
}

/// Write a line/scatter chart as `stem.png` and `stem.svg`; returns the paths written.
pub fn line_chart(stem: &Path, chart: &LineChart) -> Result<Vec<PathBuf>> {
    both_formats(
        stem,
        |r| draw_line_chart(r, chart),
        |r| draw_line_chart(r, chart),
    )
}

/// A histogram of `values` with `bins` equal bins over their range.
#[derive(Clone, Debug, Default)]
pub struct Histogram {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// The samples (non-finite ones are skipped).
    pub values: Vec<f64>,
    /// Number of bins (at least 1).
    pub bins: usize,
}

/// Bin counts and edges of a histogram: `(lo, width, counts)`.
pub fn bin(values: &[f64], bins: usize) -> (f64, f64, Vec<u64>) {
    let bins = bins.max(1);
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return (0.0, 1.0, vec![0; bins]);
    }
    let width = ((hi - lo) / bins as f64).max(1e-12);
    let mut counts = vec![0u64; bins];
    for v in finite {
        let k = (((v - lo) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    (lo, width, counts)
}

fn draw_bars<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    bars: &[(f64, f64, f64)],
    labels: Option<&[String]>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing chart '{title}': {e:?}");
    root.fill(&WHITE).map_err(err)?;
    let x0 = bars.iter().map(|b| b.0).fold(f64::INFINITY, f64::min);
    let x1 = bars.iter().map(|b| b.1).fold(f64::NEG_INFINITY, f64::max);
    let (x0, x1) = if x0.is_finite() { (x0, x1) } else { (0.0, 1.0) };
    // Categorical bars sit in unit slots [i, i + 1): show whole slots.
    let (x0, x1) = if labels.is_some() {
        (x0.floor(), x1.ceil())
    } else {
        (x0, x1)
    };
    let ymax = bars
        .iter()
        .map(|b| b.2)
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-12)
        * 1.12;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, 0.0..ymax)
        .map_err(err)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 13));
    if labels.is_some() {
        mesh.x_labels(0).disable_x_mesh();
    }
    mesh.draw().map_err(err)?;
    chart
        .draw_series(bars.iter().enumerate().map(|(i, &(a, b, v))| {
            let color = if labels.is_some() {
                PALETTE[i % PALETTE.len()]
            } else {
                PALETTE[0]
            };
            Rectangle::new(
                [(a, 0.0), (b, if v.is_finite() { v } else { 0.0 })],
                color.filled(),
            )
        }))
        .map_err(err)?;
    if let Some(labels) = labels {
        // Name and value above each bar: categorical axes read better labelled in place.
        chart
            .draw_series(bars.iter().zip(labels).map(|(&(a, _, v), name)| {
                let v = if v.is_finite() { v } else { 0.0 };
                Text::new(
                    format!("{name}: {v:.3e}"),
                    (a, v + ymax * 0.05),
                    ("sans-serif", 13),
                )
            }))
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Write a histogram as `stem.png` and `stem.svg`.
pub fn histogram(stem: &Path, h: &Histogram) -> Result<Vec<PathBuf>> {
    let (lo, width, counts) = bin(&h.values, h.bins);
    let bars: Vec<(f64, f64, f64)> = counts
        .iter()
        .enumerate()
        .map(|(i, &c)| (lo + i as f64 * width, lo + (i + 1) as f64 * width, c as f64))
        .collect();
    both_formats(
        stem,
        |r| draw_bars(r, &h.title, &h.x_label, "count", &bars, None),
        |r| draw_bars(r, &h.title, &h.x_label, "count", &bars, None),
    )
}

/// Write a bar chart of named values as `stem.png` and `stem.svg`.
pub fn bar_chart(
    stem: &Path,
    title: &str,
    y_label: &str,
    items: &[(String, f64)],
) -> Result<Vec<PathBuf>> {
    let bars: Vec<(f64, f64, f64)> = items
        .iter()
        .enumerate()
        .map(|(i, (_, v))| (i as f64 + 0.15, i as f64 + 0.85, *v))
        .collect();
    let labels: Vec<String> = items.iter().map(|(n, _)| n.clone()).collect();
    both_formats(
        stem,
        |r| draw_bars(r, title, "", y_label, &bars, Some(&labels)),
        |r| draw_bars(r, title, "", y_label, &bars, Some(&labels)),
    )
}

/// Map t in [0, 1] to a perceptually ordered colour (a piecewise-linear viridis approximation).
pub fn viridis(t: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f32;
    let a = STOPS[i];
    let b = STOPS[i + 1];
    [0, 1, 2].map(|k| (a[k] + f * (b[k] - a[k])).round() as u8)
}

/// Write a heat map of `values` (row 0 at the top; NaN = no data, drawn dark grey) scaled to
/// [lo, hi] (the data's range when `None`) as a PNG, upscaled by an integer factor so that the
/// short side is at least 256 px. Returns `(lo, hi)` as used, for a legend.
pub fn heatmap_png(
    path: &Path,
    width: u32,
    height: u32,
    values: &[f32],
    range: Option<(f32, f32)>,
) -> Result<(f32, f32)> {
    let (lo, hi) = range.unwrap_or_else(|| {
        let f = values.iter().copied().filter(|v| v.is_finite());
        let lo = f.clone().fold(f32::INFINITY, f32::min);
        let hi = f.fold(f32::NEG_INFINITY, f32::max);
        if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) }
    });
    let span = (hi - lo).max(1e-12);
    let scale = (256 / width.min(height).max(1)).clamp(1, 8);
    let (w, h) = (width * scale, height * scale);
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    for y in 0..h {
        for x in 0..w {
            let v = values[((y / scale) * width + x / scale) as usize];
            let c = if v.is_finite() {
                viridis((v - lo) / span)
            } else {
                [40, 40, 40]
            };
            let i = ((y * w + x) * 3) as usize;
            rgb[i..i + 3].copy_from_slice(&c);
        }
    }
    write_png_rgb8_atomic(path, w, h, &rgb)?;
    Ok((lo, hi))
}

/// Map t in [−1, 1] to a diverging colour: blue (−1) through white (0) to red (+1), the
/// ColorBrewer RdBu end points, linear in between.
pub fn diverging(t: f32) -> [u8; 3] {
    const NEG: [f32; 3] = [33.0, 102.0, 172.0];
    const POS: [f32; 3] = [178.0, 24.0, 43.0];
    let t = if t.is_finite() {
        t.clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let end = if t < 0.0 { NEG } else { POS };
    let a = t.abs();
    [0, 1, 2].map(|k| (255.0 + a * (end[k] - 255.0)).round() as u8)
}

/// A map of a signed per-pixel quantity for a reader without help.
#[derive(Clone, Debug)]
pub struct SignedMap<'a> {
    /// Title above the map.
    pub title: String,
    /// What the colour means, with its unit (the colour bar's label).
    pub quantity: String,
    /// Image width and height, pixels.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Row-major values, row 0 at the top (NaN = no data, grey).
    pub values: &'a [f32],
}

/// Write `m` as a PNG chart: the map on pixel axes (x right, y down, in image pixels) in a
/// diverging colour map symmetric about 0 (±the largest |value|), with a colour bar. Returns the
/// half-range used.
pub fn signed_map_png(path: &Path, m: &SignedMap<'_>) -> Result<f32> {
    register_fonts();
    let span = m
        .values
        .iter()
        .filter(|v| v.is_finite())
        .fold(0.0f32, |a, v| a.max(v.abs()))
        .max(1e-12);
    let (cw, ch) = (760u32, 640u32);
    let mut buf = vec![0u8; (cw * ch * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (cw, ch)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| anyhow!("drawing {}: {e:?}", m.title);
        root.fill(&WHITE).map_err(err)?;
        let (left, right) = root.split_horizontally(640);
        let (w, h) = (m.width as f64, m.height as f64);
        let mut chart = ChartBuilder::on(&left)
            .caption(&m.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..w, h..0.0)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (pixels)")
            .y_desc("y (pixels, row 0 at the top)")
            .label_style(("sans-serif", 13))
            .x_label_formatter(&|v| tick_label(*v))
            .y_label_formatter(&|v| tick_label(*v))
            .draw()
            .map_err(err)?;
        chart
            .draw_series((0..m.height).flat_map(|y| {
                (0..m.width).map(move |x| {
                    let v = m.values[(y * m.width + x) as usize];
                    let c = if v.is_finite() {
                        let [r, g, b] = diverging(v / span);
                        RGBColor(r, g, b)
                    } else {
                        RGBColor(160, 160, 160)
                    };
                    Rectangle::new(
                        [(x as f64, y as f64), (x as f64 + 1.0, y as f64 + 1.0)],
                        c.filled(),
                    )
                })
            }))
            .map_err(err)?;
        let span64 = span as f64;
        let mut bar = ChartBuilder::on(&right)
            .margin_top(40)
            .margin_bottom(52)
            .margin_right(10)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, -span64..span64)
            .map_err(err)?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(m.quantity.as_str())
            .label_style(("sans-serif", 12))
            .y_label_formatter(&|v| {
                let t = format!("{v:.3}");
                if t == "-0.000" { "0.000".into() } else { t }
            })
            .draw()
            .map_err(err)?;
        const STEPS: usize = 200;
        bar.draw_series((0..STEPS).map(|i| {
            let a = -span64 + 2.0 * span64 * i as f64 / STEPS as f64;
            let b = -span64 + 2.0 * span64 * (i + 1) as f64 / STEPS as f64;
            let [r, g, bl] = diverging((0.5 * (a + b) / span64) as f32);
            Rectangle::new([(0.0, a), (1.0, b)], RGBColor(r, g, bl).filled())
        }))
        .map_err(err)?;
        root.present().map_err(err)?;
    }
    write_png_rgb8_atomic(path, cw, ch, &buf)?;
    Ok(span)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_a_decimal_point_and_no_trailing_zeros() {
        assert_eq!(tick_label(8.0), "8");
        assert_eq!(tick_label(0.5), "0.5");
        assert_eq!(tick_label(128.0), "128");
        assert_eq!(tick_label(-0.0), "0");
        assert_eq!(tick_label(2.5e-4), "2.5e-4");
    }

    #[test]
    fn diverging_map_is_white_at_zero_and_tells_the_signs_apart() {
        assert_eq!(diverging(0.0), [255, 255, 255]);
        let (neg, pos) = (diverging(-1.0), diverging(1.0));
        assert!(neg[2] > neg[0] && pos[0] > pos[2], "{neg:?} {pos:?}");
        // Equal magnitudes are equally far from white.
        let dist = |c: [u8; 3]| c.iter().map(|&v| 255 - v as i32).sum::<i32>();
        assert!((dist(diverging(-0.5)) - dist(diverging(-1.0)) / 2).abs() <= 2);
        assert!((dist(diverging(0.5)) - dist(diverging(1.0)) / 2).abs() <= 2);
    }

    #[test]
    fn palette_colours_are_distinct() {
        for (i, a) in PALETTE.iter().enumerate() {
            for b in &PALETTE[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }
}
