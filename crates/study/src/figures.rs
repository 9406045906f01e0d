//! Figures as SVG (for the HTML report) and PNG (for slides), drawn with plotters.
//!
//! PNG text is rendered with the bundled DejaVu Sans (assets/, free licence), so no system
//! font is needed.
//!
//! Every figure keeps its legend, colour bars and zoomed panels outside the data: the legend
//! and colour bars in a column to the right of the plot, a zoomed panel ([`Zoom`]) beside the
//! whole range, zoomed windows of a scatter ([`Inset`]) in the same column. Ticks sit at
//! round numbers (1, 2 or 5 times a power of ten; decades on logarithmic axes) and are
//! printed with the digits the spacing needs and no more.

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// How a line is drawn.
#[derive(Clone, Debug, Default)]
pub struct LineStyle {
    /// Palette index of the colour (`None`: the series' position in the chart).
    pub colour: Option<usize>,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// A cross at the line's last point (e.g. where a curve ends because the loop goes
    /// unstable beyond it); [`LineChart::end_marker_note`] says what it means in the legend.
    pub end_marker: bool,
    /// In the whole-range panel of a chart with a [`Zoom`]: draw the range the line covers
    /// over consecutive windows of this many x units as a band instead of the line (a fast
    /// oscillation would fill the panel as a solid block); the zoomed panel draws the line.
    pub band: Option<f64>,
}

/// One line of a chart.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// How it is drawn.
    pub style: LineStyle,
}

impl Series {
    /// A solid line in the colour of its position.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            style: LineStyle::default(),
        }
    }

    /// The same line drawn with `style`.
    pub fn styled(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// A horizontal or vertical reference line across the plot, with a label beside it.
#[derive(Clone, Debug, Default)]
pub struct RefLine {
    /// Where it crosses its axis (data units; on a logarithmic axis the value itself).
    pub at: f64,
    /// Text written beside the line (empty: none).
    pub label: String,
    /// Palette index (`None`: dark grey).
    pub colour: Option<usize>,
}

/// A second panel beside the whole range, showing `from..to` of the x axis.
#[derive(Clone, Debug)]
pub struct Zoom {
    /// First abscissa shown.
    pub from: f64,
    /// Last abscissa shown.
    pub to: f64,
    /// Title of the zoomed panel.
    pub title: String,
    /// Title of the whole-range panel.
    pub overview_title: String,
}

/// A line chart.
#[derive(Clone, Debug)]
pub struct LineChart {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Logarithmic x axis (non-positive abscissae are left out).
    pub log_x: bool,
    /// Logarithmic y axis (non-positive ordinates are left out).
    pub log_y: bool,
    /// A zoomed panel beside the whole range.
    pub zoom: Option<Zoom>,
    /// Horizontal reference lines.
    pub h_lines: Vec<RefLine>,
    /// Vertical reference lines.
    pub v_lines: Vec<RefLine>,
    /// Legend text for the crosses of [`LineStyle::end_marker`].
    pub end_marker_note: Option<String>,
    /// A note written in the top left corner of the plot.
    pub note: Option<String>,
    /// Size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for LineChart {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            log_x: false,
            log_y: false,
            zoom: None,
            h_lines: Vec::new(),
            v_lines: Vec::new(),
            end_marker_note: None,
            note: None,
            size: (W, H),
        }
    }
}

/// A sequential colour map for values in [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Ramp {
    /// Dark blue to yellow (viridis-like).
    #[default]
    Viridis,
    /// Light to dark blue.
    Blues,
    /// Light to dark orange.
    Oranges,
    /// Light to dark green.
    Greens,
}

/// The marker of a group of points.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Marker {
    /// A filled circle.
    #[default]
    Circle,
    /// A filled triangle.
    Triangle,
    /// A filled square.
    Square,
}

/// A group of points of a scatter, coloured by a value through a [`Ramp`].
#[derive(Clone, Debug, Default)]
pub struct PointGroup {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// Points `(x, y, c)`; `c` in [0, 1] picks the colour.
    pub points: Vec<(f64, f64, f64)>,
    /// The colour map.
    pub ramp: Ramp,
    /// The marker.
    pub marker: Marker,
    /// Text written beside some points: `(index into points, text)`; a text that would
    /// overlap one already written is left out.
    pub labels: Vec<(usize, String)>,
}

/// A colour bar: what the colour of a [`PointGroup`] means.
#[derive(Clone, Debug, Default)]
pub struct ColourBar {
    /// What the colour stands for.
    pub label: String,
    /// The colour map.
    pub ramp: Ramp,
    /// Ticks `(position in [0, 1], text)`.
    pub ticks: Vec<(f64, String)>,
}

/// A zoomed window of a scatter, drawn in the column beside it and outlined on it.
#[derive(Clone, Debug)]
pub struct Inset {
    /// Title (the outline on the main plot carries its first word).
    pub title: String,
    /// x range.
    pub x: (f64, f64),
    /// y range.
    pub y: (f64, f64),
}

/// A scatter of points coloured by a value (the pole map, the Pareto plots).
#[derive(Clone, Debug)]
pub struct ScatterChart {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The points, in groups.
    pub groups: Vec<PointGroup>,
    /// Highlighted groups of points `(label, points)`, drawn as crosses, one legend entry
    /// and colour per group.
    pub marked: Vec<(String, Vec<(f64, f64)>)>,
    /// Colour bars, one per colour map in use.
    pub colour_bars: Vec<ColourBar>,
    /// Zoomed windows.
    pub insets: Vec<Inset>,
    /// A note written in the top left corner of the plot.
    pub note: Option<String>,
    /// What the colour means, for the caption.
    pub colour_note: String,
    /// Size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for ScatterChart {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            groups: Vec::new(),
            marked: Vec::new(),
            colour_bars: Vec::new(),
            insets: Vec::new(),
            note: None,
            colour_note: String::new(),
            size: (W, H),
        }
    }
}

/// Default width (px).
pub const W: u32 = 900;
/// Default height (px).
pub const H: u32 = 520;

static FONT: Once = Once::new();

pub(crate) fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// The palette (Tableau 10).
pub fn colour(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
    ];
    C[i % C.len()]
}

const GREY: RGBColor = RGBColor(90, 90, 90);

pub(crate) fn ramp(r: Ramp, c: f64) -> RGBColor {
    let c = if c.is_finite() { c.clamp(0.0, 1.0) } else { 0.5 };
    let stops: &[(f64, f64, f64)] = match r {
        Ramp::Viridis => &[
            (68.0, 1.0, 84.0),
            (59.0, 82.0, 139.0),
            (33.0, 145.0, 140.0),
            (94.0, 201.0, 98.0),
            (253.0, 231.0, 37.0),
        ],
        Ramp::Blues => &[(158.0, 202.0, 225.0), (49.0, 130.0, 189.0), (8.0, 48.0, 107.0)],
        Ramp::Oranges => &[(253.0, 190.0, 133.0), (230.0, 85.0, 13.0), (127.0, 39.0, 4.0)],
        Ramp::Greens => &[(161.0, 217.0, 155.0), (49.0, 163.0, 84.0), (0.0, 68.0, 27.0)],
    };
    let s = c * (stops.len() - 1) as f64;
    let i = (s.floor() as usize).min(stops.len() - 2);
    let f = s - i as f64;
    let l = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    RGBColor(
        l(stops[i].0, stops[i + 1].0),
        l(stops[i].1, stops[i + 1].1),
        l(stops[i].2, stops[i + 1].2),
    )
}

fn bounds(it: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in it {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    if hi - lo <= 1e-300_f64.max(1e-12 * hi.abs().max(lo.abs())) {
        let pad = if hi.abs() > 0.0 { 0.1 * hi.abs() } else { 1.0 };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// At most `max` evenly strided points (plots need no more), the last one always kept.
fn thin(p: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    let n = p.len();
    let stride = n.div_ceil(max.max(1)).max(1);
    let mut v: Vec<(f64, f64)> = p.iter().step_by(stride).copied().collect();
    if n > 0 && !(n - 1).is_multiple_of(stride) {
        v.push(p[n - 1]);
    }
    v
}

/// Ticks of an axis: bold positions with their labels, light positions (all in plot units:
/// log10 of the value on a logarithmic axis).
struct Ticks {
    bold: Vec<f64>,
    light: Vec<f64>,
    labels: Vec<String>,
}

impl Ticks {
    fn label(&self, v: f64) -> String {
        self.bold
            .iter()
            .position(|b| (b - v).abs() <= 1e-9 * (1.0 + b.abs()))
            .map(|i| self.labels[i].clone())
            .unwrap_or_default()
    }
}

/// A round step (1, 2 or 5 times a power of ten) giving at most about `n` intervals.
fn nice_step(span: f64, n: usize) -> f64 {
    let raw = span / n.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * p >= raw * (1.0 - 1e-9) {
            return m * p;
        }
    }
    10.0 * p
}

/// `v` printed with the digits a tick spacing of `step` needs on an axis whose largest
/// |tick| has the decimal exponent `e_max`: "0.9988", "25", "1.5e-6".
fn format_value(v: f64, step: f64, e_max: i32) -> String {
    if v == 0.0 || v.abs() < 1e-9 * step {
        return "0".into();
    }
    let step_exp = step.log10().floor() as i32;
    if !(-4..6).contains(&e_max) {
        let e = v.abs().log10().floor() as i32;
        let digits = (e_max - step_exp).max(0) as usize;
        let m = v / 10f64.powi(e);
        let s = format!("{m:.digits$}");
        // Rounding may give "10.0".
        if s.trim_start_matches('-').starts_with("10") {
            let one = format!("{:.digits$}", 1.0);
            return format!("{}{one}e{}", if v < 0.0 { "-" } else { "" }, e + 1);
        }
        return format!("{s}e{e}");
    }
    let decimals = (-step_exp).max(0) as usize;
    format!("{v:.decimals$}")
}

fn linear_ticks(lo: f64, hi: f64, n: usize) -> Ticks {
    let mut step = nice_step(hi - lo, n);
    // At least three labelled ticks: the next smaller round step if the range holds fewer.
    while ((hi / step).floor() - (lo / step).ceil()) < 2.0 {
        let p = 10f64.powf(step.log10().floor());
        let m = (step / p).round();
        step = if m >= 5.0 {
            2.0 * p
        } else if m >= 2.0 {
            p
        } else {
            0.5 * p
        };
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let bold: Vec<f64> = (first..=last).map(|k| k as f64 * step).collect();
    let top = bold.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let e_max = if top > 0.0 { top.log10().floor() as i32 } else { 0 };
    let labels = bold.iter().map(|&v| format_value(v, step, e_max)).collect();
    let mantissa = step / 10f64.powf(step.log10().floor());
    let sub = if (mantissa - 2.0).abs() < 1e-6 { 4.0 } else { 5.0 };
    let ls = step / sub;
    let light = ((lo / ls).ceil() as i64..=(hi / ls).floor() as i64)
        .map(|k| k as f64 * ls)
        .collect();
    Ticks { bold, light, labels }
}

/// A power of ten or a multiple of one, printed plainly between 0.001 and 10⁵.
fn format_log(m: f64, e: i32) -> String {
    let v = m * 10f64.powi(e);
    if (-3..=4).contains(&e) {
        let decimals = (-e).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{}e{e}", m as i64)
    }
}

fn log_ticks(lo: f64, hi: f64) -> Ticks {
    let (d0, d1) = (lo.floor() as i32, hi.ceil() as i32);
    let span = hi - lo;
    let mut bold = Vec::new();
    let mut labels = Vec::new();
    let mut light = Vec::new();
    let every = ((span / 10.0).ceil() as i32).max(1);
    for e in d0..=d1 {
        for m in 1..10 {
            let p = (m as f64).log10() + e as f64;
            if p < lo - 1e-12 || p > hi + 1e-12 {
                continue;
            }
            let labelled = if m == 1 {
                e.rem_euclid(every) == 0
            } else {
                span <= 2.0 && (m == 2 || m == 5)
            };
            if labelled {
                bold.push(p);
                labels.push(format_log(m as f64, e));
            } else if span <= 8.0 {
                light.push(p);
            }
        }
    }
    if bold.len() < 2 {
        // Less than a decade between two labels: round numbers in between.
        let t = linear_ticks(10f64.powf(lo), 10f64.powf(hi), 4);
        return Ticks {
            bold: t.bold.iter().filter(|v| **v > 0.0).map(|v| v.log10()).collect(),
            labels: t
                .bold
                .iter()
                .zip(&t.labels)
                .filter(|(v, _)| **v > 0.0)
                .map(|(_, l)| l.clone())
                .collect(),
            light,
        };
    }
    Ticks { bold, light, labels }
}

fn ticks(lo: f64, hi: f64, log: bool, n: usize) -> Ticks {
    if log {
        log_ticks(lo, hi)
    } else {
        linear_ticks(lo, hi, n)
    }
}

/// A linear axis over `lo..hi` (plot units) with the ticks computed here.
#[derive(Clone, Debug)]
struct Coord {
    lo: f64,
    hi: f64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for Coord {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        if self.hi == self.lo {
            return (limit.1 - limit.0) / 2;
        }
        let f = (v - self.lo) / (self.hi - self.lo);
        let len = limit.1 - limit.0;
        if !f.is_finite() {
            return if f > 0.0 { limit.1 } else { limit.0 };
        }
        limit.0 + (len as f64 * f + 1e-3).floor() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

type Area<DB> = DrawingArea<DB, Shift>;

fn keyed(lo: f64, hi: f64, t: &Ticks) -> Coord {
    Coord {
        lo,
        hi,
        bold: t.bold.clone(),
        light: t.light.clone(),
    }
}

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// One entry of a legend.
enum Sample {
    Line { colour: RGBColor, dashed: bool },
    Cross(RGBColor),
    Dot(RGBColor, Marker),
}

fn text_width<DB: DrawingBackend>(area: &Area<DB>, s: &str, size: u32) -> u32 {
    area.estimate_text_size(s, &("sans-serif", size).into_text_style(area))
        .map_or(8 * s.chars().count() as u32, |d| d.0)
}

/// Words of `s` in lines no wider than `width` pixels.
fn wrap<DB: DrawingBackend>(area: &Area<DB>, s: &str, size: u32, width: u32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for w in s.split(' ') {
        let cand = if cur.is_empty() {
            w.to_string()
        } else {
            format!("{cur} {w}")
        };
        if !cur.is_empty() && text_width(area, &cand, size) > width {
            lines.push(std::mem::take(&mut cur));
            cur = w.to_string();
        } else {
            cur = cand;
        }
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
}

/// Draws the legend entries top-down from `y0` in `area`; returns the y below the last.
fn draw_legend<DB: DrawingBackend>(area: &Area<DB>, entries: &[(String, Sample)], y0: i32) -> Result<i32, String> {
    let width = area.dim_in_pixel().0;
    let font = ("sans-serif", 13).into_font();
    let mut y = y0;
    for (label, sample) in entries {
        let lines = wrap(area, label, 13, width.saturating_sub(44));
        let mid = y + 8;
        match sample {
            Sample::Line { colour, dashed } => {
                let st = colour.stroke_width(2);
                if *dashed {
                    area.draw(&DashedPathElement::new(vec![(6, mid), (34, mid)], 6, 4, st))
                        .map_err(err)?;
                } else {
                    area.draw(&PathElement::new(vec![(6, mid), (34, mid)], st))
                        .map_err(err)?;
                }
            }
            Sample::Cross(c) => area.draw(&Cross::new((20, mid), 6, c.stroke_width(2))).map_err(err)?,
            Sample::Dot(c, m) => draw_marker(area, (20, mid), *m, 4, *c)?,
        }
        for (i, l) in lines.iter().enumerate() {
            area.draw(&Text::new(l.clone(), (42, y + 1 + 16 * i as i32), font.clone()))
                .map_err(err)?;
        }
        y += 16 * lines.len().max(1) as i32 + 6;
    }
    Ok(y)
}

fn draw_marker<DB: DrawingBackend>(
    area: &Area<DB>,
    (x, y): (i32, i32),
    m: Marker,
    r: i32,
    c: RGBColor,
) -> Result<(), String> {
    match m {
        Marker::Circle => area.draw(&Circle::new((x, y), r, c.filled())),
        Marker::Triangle => area.draw(&Polygon::new(
            vec![(x, y - r - 1), (x - r - 1, y + r), (x + r + 1, y + r)],
            c.filled(),
        )),
        Marker::Square => area.draw(&Rectangle::new([(x - r, y - r), (x + r, y + r)], c.filled())),
    }
    .map_err(err)
}

/// The width of the legend column for `labels` (px), within [120, 300].
fn legend_width<DB: DrawingBackend>(area: &Area<DB>, labels: &[&str]) -> u32 {
    let w = labels.iter().map(|l| text_width(area, l, 13)).max().unwrap_or(0) + 56;
    w.clamp(120, 300)
}

fn to_plot(v: f64, log: bool) -> f64 {
    if log {
        if v > 0.0 { v.log10() } else { f64::NAN }
    } else {
        v
    }
}

/// A polyline: (x, y) points in plot units.
type Polyline = Vec<(f64, f64)>;

/// The band a line covers over consecutive windows of `w` x units, as its upper and lower
/// edges through the windows' centres.
fn band(p: &[(f64, f64)], w: f64) -> (Polyline, Polyline) {
    let mut upper = Vec::new();
    let mut lower = Vec::new();
    let mut i = 0;
    while i < p.len() {
        let start = p[i].0;
        let (mut lo, mut hi, mut j) = (p[i].1, p[i].1, i);
        // A short last window joins this one.
        let end = if p.last().is_some_and(|l| l.0 < start + 1.5 * w) {
            f64::INFINITY
        } else {
            start + w
        };
        while j < p.len() && p[j].0 < end {
            lo = lo.min(p[j].1);
            hi = hi.max(p[j].1);
            j += 1;
        }
        let mid = 0.5 * (start + p[j - 1].0);
        upper.push((mid, hi));
        lower.push((mid, lo));
        i = j;
    }
    (upper, lower)
}

/// One panel of a line chart over `x0..x1` (plot units).
fn draw_line_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    c: &LineChart,
    series: &[Vec<(f64, f64)>],
    (x0, x1): (f64, f64),
    subtitle: Option<&str>,
    overview: bool,
) -> Result<(), String> {
    let inside = |p: &&(f64, f64)| p.0 >= x0 - 1e-12 * x0.abs().max(1.0) && p.0 <= x1 + 1e-12 * x1.abs().max(1.0);
    let visible: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| s.iter().filter(inside).copied().collect())
        .collect();
    let hl: Vec<f64> = c.h_lines.iter().map(|l| to_plot(l.at, c.log_y)).collect();
    let (y0, y1) = bounds(
        visible
            .iter()
            .flat_map(|s| s.iter().map(|p| p.1))
            .chain(hl.iter().copied()),
    );
    let (xr0, xr1) = if x1 > x0 {
        (x0, x1)
    } else {
        bounds([x0, x1].into_iter())
    };
    let tx = ticks(xr0, xr1, c.log_x, if c.zoom.is_some() { 6 } else { 10 });
    let ty = ticks(y0, y1, c.log_y, 8);
    let mut b = ChartBuilder::on(area);
    b.margin(8).x_label_area_size(42).y_label_area_size(78);
    if let Some(s) = subtitle {
        b.caption(s, ("sans-serif", 15));
    }
    let mut chart = b
        .build_cartesian_2d(keyed(xr0, xr1, &tx), keyed(y0, y1, &ty))
        .map_err(err)?;
    let fx = |v: &f64| tx.label(*v);
    let fy = |v: &f64| ty.label(*v);
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .bold_line_style(RGBColor(200, 200, 200))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(err)?;
    for (l, &at) in c.h_lines.iter().zip(&hl) {
        if at.is_finite() && at >= y0 && at <= y1 {
            let col = l.colour.map_or(GREY, colour);
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(xr0, at), (xr1, at)],
                    5,
                    4,
                    col.stroke_width(1),
                ))
                .map_err(err)?;
            if !l.label.is_empty() {
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((xr0, at))
                            + Text::new(l.label.clone(), (6, -16), ("sans-serif", 12).into_font().color(&col)),
                    ))
                    .map_err(err)?;
            }
        }
    }
    for (k, l) in c.v_lines.iter().enumerate() {
        let at = to_plot(l.at, c.log_x);
        if at.is_finite() && at >= xr0 && at <= xr1 {
            let col = l.colour.map_or(GREY, colour);
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(at, y0), (at, y1)],
                    5,
                    4,
                    col.stroke_width(1),
                ))
                .map_err(err)?;
            if !l.label.is_empty() {
                let style = ("sans-serif", 12).into_font().color(&col);
                let w = text_width(area, &l.label, 12) as i32;
                // Right of the line, or left of it near the right edge; one row per line.
                let px = chart.backend_coord(&(at, y1)).0;
                let right_edge = chart.plotting_area().get_pixel_range().0.end;
                let dx = if px + w + 8 > right_edge { -w - 4 } else { 4 };
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((at, y1)) + Text::new(l.label.clone(), (dx, 4 + 15 * k as i32), style),
                    ))
                    .map_err(err)?;
            }
        }
    }
    // Bands first, lines over them.
    let banded = |s: &Series| overview && c.zoom.is_some() && s.style.band.is_some();
    for (i, (s, pts)) in c.series.iter().zip(&visible).enumerate() {
        if let (true, Some(w)) = (banded(s), s.style.band) {
            let col = s.style.colour.map_or(colour(i), colour);
            let (up, low) = band(pts, w);
            let mut poly = up.clone();
            poly.extend(low.iter().rev().copied());
            chart
                .draw_series(std::iter::once(Polygon::new(poly, col.mix(0.25).filled())))
                .map_err(err)?;
            for edge in [up, low] {
                chart
                    .draw_series(LineSeries::new(edge, col.stroke_width(2)))
                    .map_err(err)?;
            }
        }
    }
    for (i, (s, pts)) in c.series.iter().zip(&visible).enumerate() {
        let col = s.style.colour.map_or(colour(i), colour);
        let st = col.stroke_width(2);
        if !banded(s) {
            let p = thin(pts, 2500);
            if s.style.dashed {
                chart.draw_series(DashedLineSeries::new(p, 7, 5, st)).map_err(err)?;
            } else {
                chart.draw_series(LineSeries::new(p, st)).map_err(err)?;
            }
        }
        if s.style.end_marker
            && let (Some(last), Some(all_last)) = (pts.last(), series[i].last())
            && last == all_last
        {
            chart
                .draw_series(std::iter::once(Cross::new(*last, 7, col.stroke_width(3))))
                .map_err(err)?;
        }
    }
    if let Some(n) = &c.note
        && (overview || c.zoom.is_none())
    {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let lines = wrap(area, n, 12, ((xr.end - xr.start) as u32).saturating_sub(20));
        for (k, l) in lines.iter().enumerate() {
            area.strip_coord_spec()
                .use_screen_coord()
                .draw(&Text::new(
                    l.clone(),
                    (xr.start + 8, yr.start + 6 + 15 * k as i32),
                    ("sans-serif", 12).into_font().color(&GREY),
                ))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// The area below the title, the title in 19 px or smaller until it fits the width.
fn titled<DB: DrawingBackend>(root: &Area<DB>, title: &str) -> Result<Area<DB>, String> {
    let w = root.dim_in_pixel().0;
    let size = (13..=19)
        .rev()
        .find(|&s| text_width(root, title, s) + 24 <= w)
        .unwrap_or(13);
    root.titled(title, ("sans-serif", size)).map_err(err)
}

fn draw_line<DB: DrawingBackend>(root: Area<DB>, c: &LineChart) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let body = titled(&root, &c.title)?;
    let series: Vec<Vec<(f64, f64)>> = c
        .series
        .iter()
        .map(|s| {
            s.x.iter()
                .zip(&s.y)
                .map(|(&x, &y)| (to_plot(x, c.log_x), to_plot(y, c.log_y)))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect()
        })
        .collect();
    let mut entries: Vec<(String, Sample)> = c
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .map(|(i, s)| {
            (
                s.label.clone(),
                Sample::Line {
                    colour: s.style.colour.map_or(colour(i), colour),
                    dashed: s.style.dashed,
                },
            )
        })
        .collect();
    if let Some(n) = &c.end_marker_note {
        entries.push((n.clone(), Sample::Cross(GREY)));
    }
    let (w, _) = body.dim_in_pixel();
    let labels: Vec<&str> = entries.iter().map(|e| e.0.as_str()).collect();
    let lw = if entries.is_empty() {
        0
    } else {
        legend_width(&body, &labels)
    };
    let (plots, legend) = body.split_horizontally(w - lw);
    let (x0, x1) = bounds(series.iter().flat_map(|s| s.iter().map(|p| p.0)));
    let (x0, x1) = {
        // The data's own range, without the padding `bounds` adds.
        let lo = series
            .iter()
            .flat_map(|s| s.iter().map(|p| p.0))
            .fold(f64::INFINITY, f64::min);
        let hi = series
            .iter()
            .flat_map(|s| s.iter().map(|p| p.0))
            .fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi > lo { (lo, hi) } else { (x0, x1) }
    };
    match &c.zoom {
        Some(z) => {
            let (pw, _) = plots.dim_in_pixel();
            let (a, b) = plots.split_horizontally((pw as f64 * 0.55) as u32);
            draw_line_panel(&a, c, &series, (x0, x1), Some(&z.overview_title), true)?;
            let (z0, z1) = (to_plot(z.from, c.log_x), to_plot(z.to, c.log_x));
            draw_line_panel(&b, c, &series, (z0, z1), Some(&z.title), false)?;
        }
        None => draw_line_panel(&plots, c, &series, (x0, x1), None, true)?,
    }
    if !entries.is_empty() {
        draw_legend(&legend, &entries, 30)?;
    }
    root.present().map_err(err)
}

fn draw_points<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<Coord, Coord>>,
    c: &ScatterChart,
    window: Option<((f64, f64), (f64, f64))>,
    small: bool,
) -> Result<(), String> {
    let inside = |x: f64, y: f64| match window {
        Some(((a, b), (lo, hi))) => x >= a && x <= b && y >= lo && y <= hi,
        None => true,
    };
    let r = if small { 4 } else { 3 };
    for g in &c.groups {
        let pts: Vec<(f64, f64, f64)> = g.points.iter().copied().filter(|p| inside(p.0, p.1)).collect();
        match g.marker {
            Marker::Circle => chart
                .draw_series(
                    pts.iter()
                        .map(|&(x, y, v)| Circle::new((x, y), r, ramp(g.ramp, v).filled())),
                )
                .map(|_| ()),
            Marker::Triangle => chart
                .draw_series(
                    pts.iter()
                        .map(|&(x, y, v)| TriangleMarker::new((x, y), r + 1, ramp(g.ramp, v).filled())),
                )
                .map(|_| ()),
            Marker::Square => chart
                .draw_series(pts.iter().map(|&(x, y, v)| {
                    EmptyElement::at((x, y)) + Rectangle::new([(-r, -r), (r, r)], ramp(g.ramp, v).filled())
                }))
                .map(|_| ()),
        }
        .map_err(err)?;
    }
    for (i, (_, pts)) in c.marked.iter().enumerate() {
        let col = colour(i);
        chart
            .draw_series(
                pts.iter()
                    .filter(|p| inside(p.0, p.1))
                    .map(|&(x, y)| Cross::new((x, y), if small { 6 } else { 7 }, col.stroke_width(2))),
            )
            .map_err(err)?;
    }
    Ok(())
}

fn scatter_mesh<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<Coord, Coord>>,
    tx: &Ticks,
    ty: &Ticks,
    xl: &str,
    yl: &str,
    size: u32,
) -> Result<(), String> {
    let fx = |v: &f64| tx.label(*v);
    let fy = |v: &f64| ty.label(*v);
    chart
        .configure_mesh()
        .x_desc(xl)
        .y_desc(yl)
        .label_style(("sans-serif", size))
        .axis_desc_style(("sans-serif", size + 1))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .bold_line_style(RGBColor(200, 200, 200))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(err)
}

fn draw_colour_bar<DB: DrawingBackend>(area: &Area<DB>, bar: &ColourBar, y: i32) -> Result<i32, String> {
    let (w, _) = area.dim_in_pixel();
    let font = ("sans-serif", 13).into_font();
    let mut y = y;
    for l in wrap(area, &bar.label, 13, w.saturating_sub(16)) {
        area.draw(&Text::new(l, (8, y), font.clone())).map_err(err)?;
        y += 16;
    }
    y += 2;
    let (x0, x1) = (14, w as i32 - 22);
    let n = (x1 - x0).max(1);
    for k in 0..n {
        let c = ramp(bar.ramp, k as f64 / (n - 1).max(1) as f64);
        area.draw(&Rectangle::new([(x0 + k, y), (x0 + k + 1, y + 14)], c.filled()))
            .map_err(err)?;
    }
    area.draw(&Rectangle::new([(x0, y), (x1, y + 14)], BLACK.stroke_width(1)))
        .map_err(err)?;
    let small = ("sans-serif", 12).into_font();
    for (pos, text) in &bar.ticks {
        let px = x0 + (pos.clamp(0.0, 1.0) * (n - 1) as f64).round() as i32;
        area.draw(&PathElement::new(
            vec![(px, y + 14), (px, y + 19)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
        let tw = text_width(area, text, 12) as i32;
        area.draw(&Text::new(text.clone(), (px - tw / 2, y + 21), small.clone()))
            .map_err(err)?;
    }
    Ok(y + 44)
}

fn draw_scatter<DB: DrawingBackend>(root: Area<DB>, c: &ScatterChart) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let body = titled(&root, &c.title)?;
    let all_x = || {
        c.groups
            .iter()
            .flat_map(|g| g.points.iter().map(|p| p.0))
            .chain(c.marked.iter().flat_map(|g| g.1.iter().map(|p| p.0)))
    };
    let all_y = || {
        c.groups
            .iter()
            .flat_map(|g| g.points.iter().map(|p| p.1))
            .chain(c.marked.iter().flat_map(|g| g.1.iter().map(|p| p.1)))
    };
    let (x0, x1) = bounds(all_x());
    let (y0, y1) = bounds(all_y());
    let mut entries: Vec<(String, Sample)> = c
        .groups
        .iter()
        .filter(|g| !g.label.is_empty())
        .map(|g| (g.label.clone(), Sample::Dot(ramp(g.ramp, 0.6), g.marker)))
        .collect();
    entries.extend(
        c.marked
            .iter()
            .enumerate()
            .map(|(i, (l, _))| (l.clone(), Sample::Cross(colour(i)))),
    );
    let side = !(entries.is_empty() && c.colour_bars.is_empty() && c.insets.is_empty());
    let (w, _) = body.dim_in_pixel();
    let sw = if !side {
        0
    } else if c.insets.is_empty() {
        let labels: Vec<&str> = entries.iter().map(|e| e.0.as_str()).collect();
        legend_width(&body, &labels).max(250)
    } else {
        330
    };
    let (main, col) = body.split_horizontally(w - sw);
    let tx = ticks(x0, x1, false, 10);
    let ty = ticks(y0, y1, false, 8);
    let mut chart = ChartBuilder::on(&main)
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(78)
        .build_cartesian_2d(keyed(x0, x1, &tx), keyed(y0, y1, &ty))
        .map_err(err)?;
    scatter_mesh(&mut chart, &tx, &ty, &c.x_label, &c.y_label, 13)?;
    // Where the insets are: an outline with the inset's letter.
    for ins in &c.insets {
        let tag = ins.title.split([' ', ':']).next().unwrap_or("").to_string();
        let col = RGBColor(60, 60, 60);
        let (a, b) = ((ins.x.0, ins.y.0), (ins.x.1, ins.y.1));
        chart
            .draw_series(DashedLineSeries::new(
                vec![a, (b.0, a.1), b, (a.0, b.1), a],
                4,
                3,
                col.stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((ins.x.0, ins.y.1)) + Text::new(tag, (-12, -18), ("sans-serif", 15).into_font()),
            ))
            .map_err(err)?;
    }
    draw_points(&mut chart, c, None, false)?;
    // Point labels, skipping any that would overlap one already written.
    let mut placed: Vec<(i32, i32, i32)> = Vec::new();
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    for g in &c.groups {
        for (i, text) in &g.labels {
            let Some(&(x, y, _)) = g.points.get(*i) else { continue };
            let (px, py) = chart.backend_coord(&(x, y));
            let tw = text_width(&root, text, 12) as i32;
            let (lx, ly) = (px + 6, py - 16);
            let clash = placed
                .iter()
                .any(|&(qx, qy, qw)| lx < qx + qw + 4 && qx < lx + tw + 4 && (ly - qy).abs() < 14);
            if clash || lx + tw > xr.end || ly < yr.start || ly + 12 > yr.end {
                continue;
            }
            placed.push((lx, ly, tw));
            root.draw(&Text::new(text.clone(), (lx, ly), ("sans-serif", 12).into_font()))
                .map_err(err)?;
        }
    }
    if let Some(n) = &c.note {
        let lines = wrap(&root, n, 13, ((xr.end - xr.start) as u32).saturating_sub(20));
        for (k, l) in lines.iter().enumerate() {
            root.draw(&Text::new(
                l.clone(),
                (xr.start + 10, yr.start + 8 + 16 * k as i32),
                ("sans-serif", 13).into_font().color(&GREY),
            ))
            .map_err(err)?;
        }
    }
    if side {
        let mut y = 0i32;
        for ins in &c.insets {
            let (top, _) = col.split_vertically(y + 180);
            let (_, area) = top.split_vertically(y);
            let tx = ticks(ins.x.0, ins.x.1, false, 4);
            let ty = ticks(ins.y.0, ins.y.1, false, 4);
            let mut ch = ChartBuilder::on(&area)
                .margin(6)
                .caption(&ins.title, ("sans-serif", 13))
                .x_label_area_size(22)
                .y_label_area_size(52)
                .build_cartesian_2d(keyed(ins.x.0, ins.x.1, &tx), keyed(ins.y.0, ins.y.1, &ty))
                .map_err(err)?;
            scatter_mesh(&mut ch, &tx, &ty, "", "", 11)?;
            draw_points(&mut ch, c, Some((ins.x, ins.y)), true)?;
            y += 184;
        }
        y = draw_legend(&col, &entries, y + 8)?;
        for bar in &c.colour_bars {
            y = draw_colour_bar(&col, bar, y + 6)?;
        }
    }
    root.present().map_err(err)
}

fn size(s: (u32, u32)) -> (u32, u32) {
    if s.0 == 0 || s.1 == 0 { (W, H) } else { s }
}

/// The figure as an SVG document.
pub fn line_svg(c: &LineChart) -> Result<String, String> {
    register_font();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size(c.size)).into_drawing_area();
        draw_line(root, c)?;
    }
    Ok(s)
}

/// Writes the figure as PNG.
pub fn line_png(c: &LineChart, path: &Path) -> Result<(), String> {
    register_font();
    let root = BitMapBackend::new(path, size(c.size)).into_drawing_area();
    draw_line(root, c)
}

/// The scatter as an SVG document.
pub fn scatter_svg(c: &ScatterChart) -> Result<String, String> {
    register_font();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size(c.size)).into_drawing_area();
        draw_scatter(root, c)?;
    }
    Ok(s)
}

/// Writes the scatter as PNG.
pub fn scatter_png(c: &ScatterChart, path: &Path) -> Result<(), String> {
    register_font();
    let root = BitMapBackend::new(path, size(c.size)).into_drawing_area();
    draw_scatter(root, c)
}

/// Writes `stem.svg` and `stem.png` of a line chart into `out`; returns the SVG text (for
/// inlining into an HTML page).
pub fn write_line(out: &crate::output::OutputDir, stem: &str, chart: &LineChart) -> Result<String, crate::StudyError> {
    write_both(out, stem, line_svg(chart), |p| line_png(chart, p))
}

/// Writes `stem.svg` and `stem.png` of a scatter chart into `out`; returns the SVG text.
pub fn write_scatter(
    out: &crate::output::OutputDir,
    stem: &str,
    chart: &ScatterChart,
) -> Result<String, crate::StudyError> {
    write_both(out, stem, scatter_svg(chart), |p| scatter_png(chart, p))
}

fn write_both(
    out: &crate::output::OutputDir,
    stem: &str,
    svg: Result<String, String>,
    png: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<String, crate::StudyError> {
    let fig = |reason: String| crate::StudyError::Figure {
        figure: stem.into(),
        reason,
    };
    let svg = svg.map_err(fig)?;
    let name = format!("{stem}.svg");
    out.write(&name, &svg)
        .map_err(|e| crate::io_error(&out.path(&name), e))?;
    png(&out.path(&format!("{stem}.png"))).map_err(fig)?;
    Ok(svg)
}

/// Ticks of a colour bar over `lo..hi` on a log10 scale: one per decade (every `every`th),
/// labelled `1eN`, at their position in [0, 1].
pub fn decade_ticks(lo: f64, hi: f64, every: i32) -> Vec<(f64, String)> {
    let (l0, l1) = (lo.log10(), hi.log10());
    let span = (l1 - l0).max(1e-12);
    (l0.ceil() as i32..=l1.floor() as i32)
        .filter(|e| e.rem_euclid(every.max(1)) == 0)
        .map(|e| ((e as f64 - l0) / span, format!("1e{e}")))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_print_the_digits_their_spacing_needs() {
        let t = linear_ticks(0.99875, 0.99895, 6);
        assert!(t.labels.iter().all(|l| l.len() == 7), "{:?}", t.labels);
        assert!(t.labels.windows(2).all(|w| w[0] != w[1]), "{:?}", t.labels);
        let t = linear_ticks(-130.0, 130.0, 8);
        assert_eq!(t.labels, ["-100", "-50", "0", "50", "100"]);
        let t = linear_ticks(0.0, 0.0052, 8);
        assert_eq!(t.labels[1], "0.001");
        let t = linear_ticks(0.0, 2e-6, 4);
        assert_eq!(t.labels, ["0", "5.0e-7", "1.0e-6", "1.5e-6", "2.0e-6"]);
    }

    #[test]
    fn log_ticks_are_decades_or_round_multiples() {
        // 0.5 ms to 100 ms: the decades (with light 2…9 between); under two decades 1-2-5; never 3.162.
        let t = log_ticks(0.5f64.log10(), 100f64.log10());
        assert_eq!(t.labels, ["1", "10", "100"]);
        let t = log_ticks(0.5f64.log10(), 20f64.log10());
        assert_eq!(t.labels, ["0.5", "1", "2", "5", "10", "20"]);
        let t = log_ticks(-4.2, 3.1);
        assert_eq!(t.labels, ["1e-4", "0.001", "0.01", "0.1", "1", "10", "100", "1000"]);
        assert_eq!(
            decade_ticks(1.0, 1e9, 3)
                .iter()
                .map(|t| t.1.as_str())
                .collect::<Vec<_>>(),
            ["1e0", "1e3", "1e6", "1e9"]
        );
    }
}
