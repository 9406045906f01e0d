//! Figures as SVG (for the HTML report) and PNG (for slides), drawn with plotters.
//!
//! PNG text is rendered with the bundled DejaVu Sans (assets/, free licence), so no system
//! font is needed.

use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// One line of a chart.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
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
}

/// A scatter of points coloured by a value (the pole map).
#[derive(Clone, Debug)]
pub struct ScatterChart {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Points `(x, y, c)`; `c` in [0, 1] picks the colour.
    pub points: Vec<(f64, f64, f64)>,
    /// Highlighted groups of points `(label, points)`, drawn as crosses, one legend entry
    /// and colour per group.
    pub marked: Vec<(String, Vec<(f64, f64)>)>,
    /// What the colour means, for the caption.
    pub colour_note: String,
}

const W: u32 = 900;
const H: u32 = 520;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

fn colour(i: usize) -> RGBColor {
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

fn ramp(c: f64) -> RGBColor {
    // viridis-like ramp from dark blue to yellow
    let c = c.clamp(0.0, 1.0);
    let stops = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let s = c * (stops.len() - 1) as f64;
    let i = (s.floor() as usize).min(stops.len() - 2);
    let f = s - i as f64;
    let l = |a: f64, b: f64| (a + (b - a) * f) as u8;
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

/// At most `max` evenly strided points of a series (plots need no more).
fn thin(s: &Series, max: usize) -> Vec<(f64, f64)> {
    let n = s.x.len().min(s.y.len());
    let stride = n.div_ceil(max).max(1);
    let mut v: Vec<(f64, f64)> = (0..n).step_by(stride).map(|k| (s.x[k], s.y[k])).collect();
    if n > 0 && (n - 1) % stride != 0 {
        v.push((s.x[n - 1], s.y[n - 1]));
    }
    v
}

fn draw_line<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>, c: &LineChart) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    // Log axes: plot log10 of the values, label the ticks with the values.
    let tx = |v: f64| {
        if c.log_x {
            if v > 0.0 { v.log10() } else { f64::NAN }
        } else {
            v
        }
    };
    let ty = |v: f64| {
        if c.log_y {
            if v > 0.0 { v.log10() } else { f64::NAN }
        } else {
            v
        }
    };
    let series: Vec<Series> = c
        .series
        .iter()
        .map(|s| {
            let (x, y): (Vec<f64>, Vec<f64>) =
                s.x.iter()
                    .zip(&s.y)
                    .map(|(&x, &y)| (tx(x), ty(y)))
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .unzip();
            Series {
                label: s.label.clone(),
                x,
                y,
            }
        })
        .collect();
    let (x0, x1) = bounds(series.iter().flat_map(|s| s.x.iter().copied()));
    let (y0, y1) = bounds(series.iter().flat_map(|s| s.y.iter().copied()));
    let mut chart = ChartBuilder::on(&root)
        .caption(&c.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let fx = |v: &f64| format_tick(if c.log_x { 10f64.powf(*v) } else { *v });
    let fy = |v: &f64| format_tick(if c.log_y { 10f64.powf(*v) } else { *v });
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style(("sans-serif", 14))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, s) in series.iter().enumerate() {
        let col = colour(i);
        chart
            .draw_series(LineSeries::new(thin(s, 2500), col.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(&s.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

fn format_tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.3}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}

fn draw_scatter<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    c: &ScatterChart,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (x0, x1) = bounds(
        c.points
            .iter()
            .map(|p| p.0)
            .chain(c.marked.iter().flat_map(|g| g.1.iter().map(|p| p.0))),
    );
    let (y0, y1) = bounds(
        c.points
            .iter()
            .map(|p| p.1)
            .chain(c.marked.iter().flat_map(|g| g.1.iter().map(|p| p.1))),
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(&c.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(
            c.points
                .iter()
                .map(|&(x, y, v)| Circle::new((x, y), 2, ramp(v).filled())),
        )
        .map_err(|e| e.to_string())?;
    for (i, (label, pts)) in c.marked.iter().enumerate() {
        let col = colour(i);
        chart
            .draw_series(pts.iter().map(|&(x, y)| Cross::new((x, y), 6, col.stroke_width(2))))
            .map_err(|e| e.to_string())?
            .label(label.clone())
            .legend(move |(px, py)| Cross::new((px + 10, py), 6, col.stroke_width(2)));
    }
    if !c.marked.is_empty() {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperMiddle)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// The figure as an SVG document.
pub fn line_svg(c: &LineChart) -> Result<String, String> {
    register_font();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (W, H)).into_drawing_area();
        draw_line(root, c)?;
    }
    Ok(s)
}

/// Writes the figure as PNG.
pub fn line_png(c: &LineChart, path: &Path) -> Result<(), String> {
    register_font();
    let root = BitMapBackend::new(path, (W, H)).into_drawing_area();
    draw_line(root, c)
}

/// The scatter as an SVG document.
pub fn scatter_svg(c: &ScatterChart) -> Result<String, String> {
    register_font();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (W, H)).into_drawing_area();
        draw_scatter(root, c)?;
    }
    Ok(s)
}

/// Writes the scatter as PNG.
pub fn scatter_png(c: &ScatterChart, path: &Path) -> Result<(), String> {
    register_font();
    let root = BitMapBackend::new(path, (W, H)).into_drawing_area();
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
