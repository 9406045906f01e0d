//! A heat map with contour lines over a rectilinear grid, and lines drawn over it: the aero
//! map over front and rear ride height with the trim path, the porpoising map over speed and
//! ride height. Drawn with plotters like [`crate::figures`]; SVG for the page, PNG beside it.
//!
//! Cells are coloured by the value at their node (cell edges half-way between nodes); the
//! contour lines are found by marching squares on the nodes, linear interpolation along each
//! cell edge (W. E. Lorensen and H. E. Cline, "Marching cubes", *SIGGRAPH '87*, the 2-D case),
//! an ambiguous saddle cell resolved by the mean of its corners.

use crate::figures::{Ramp, colour, ramp, register_font};
use plotters::prelude::*;
use std::path::Path;

/// A heat map with contours.
#[derive(Clone, Debug, Default)]
pub struct ContourChart {
    /// Title.
    pub title: String,
    /// x-axis label (with unit).
    pub x_label: String,
    /// y-axis label (with unit).
    pub y_label: String,
    /// What the colour shows (with unit).
    pub z_label: String,
    /// x nodes (increasing).
    pub x: Vec<f64>,
    /// y nodes (increasing).
    pub y: Vec<f64>,
    /// Values `z[i·ny + j]` at `(x_i, y_j)`; NaN cells are drawn grey (no value).
    pub z: Vec<f64>,
    /// Number of contour levels (0: no contour lines).
    pub levels: usize,
    /// Lines over the map `(label, points)`, each in its palette colour, with a dot per point.
    pub overlay: Vec<(String, Vec<(f64, f64)>)>,
    /// A note under the title.
    pub note: Option<String>,
}

const W: u32 = 900;
const H: u32 = 620;

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>, c: &ContourChart) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let (nx, ny) = (c.x.len(), c.y.len());
    if nx < 2 || ny < 2 || c.z.len() != nx * ny {
        return Err(format!(
            "a contour chart needs ≥ 2 × 2 nodes and one value per node (got {nx} × {ny}, {} values)",
            c.z.len()
        ));
    }
    let finite: Vec<f64> = c.z.iter().copied().filter(|v| v.is_finite()).collect();
    let (zlo, zhi) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| (a.0.min(v), a.1.max(v)));
    let (zlo, zhi) = if finite.is_empty() {
        (0.0, 1.0)
    } else if zhi > zlo {
        (zlo, zhi)
    } else {
        (zlo - 0.5, zhi + 0.5)
    };
    let (plot, side) = root.split_horizontally(W - 190);
    let edges = |a: &[f64]| -> Vec<f64> {
        let n = a.len();
        let mut e = Vec::with_capacity(n + 1);
        e.push(a[0] - 0.5 * (a[1] - a[0]));
        for i in 1..n {
            e.push(0.5 * (a[i - 1] + a[i]));
        }
        e.push(a[n - 1] + 0.5 * (a[n - 1] - a[n - 2]));
        e
    };
    let (ex, ey) = (edges(&c.x), edges(&c.y));
    let mut chart = ChartBuilder::on(&plot)
        .margin(12)
        .caption(&c.title, ("sans-serif", 18))
        .x_label_area_size(46)
        .y_label_area_size(64)
        .build_cartesian_2d(ex[0]..ex[nx], ey[0]..ey[ny])
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let norm = |v: f64| (v - zlo) / (zhi - zlo);
    chart
        .draw_series((0..nx).flat_map(|i| {
            let (ex, ey) = (&ex, &ey);
            (0..ny).map(move |j| {
                let v = c.z[i * ny + j];
                let col = if v.is_finite() {
                    ramp(Ramp::Viridis, norm(v))
                } else {
                    RGBColor(200, 200, 200)
                };
                Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], col.filled())
            })
        }))
        .map_err(err)?;
    if c.levels > 0 {
        for k in 1..=c.levels {
            let level = zlo + (zhi - zlo) * k as f64 / (c.levels + 1) as f64;
            for seg in march(&c.x, &c.y, &c.z, level) {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![seg.0, seg.1],
                        WHITE.mix(0.85).stroke_width(1),
                    )))
                    .map_err(err)?;
            }
        }
    }
    for (k, (label, pts)) in c.overlay.iter().enumerate() {
        let col = colour(k + 1);
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), col.stroke_width(3)))
            .map_err(err)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(3)));
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, col.filled())))
            .map_err(err)?;
    }
    if !c.overlay.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(err)?;
    }
    if let Some(n) = &c.note {
        plot.draw(&Text::new(n.clone(), (80, 34), ("sans-serif", 12).into_font()))
            .map_err(err)?;
    }
    // Colour bar: vertical, with five labelled ticks.
    let font = ("sans-serif", 13).into_font();
    let mut y = 40;
    for line in wrap_words(&c.z_label, 22) {
        side.draw(&Text::new(line, (10, y), font.clone())).map_err(err)?;
        y += 16;
    }
    let (top, bottom) = (y + 10, H as i32 - 70);
    for py in top..bottom {
        let f = 1.0 - (py - top) as f64 / (bottom - top - 1).max(1) as f64;
        side.draw(&Rectangle::new(
            [(14, py), (40, py + 1)],
            ramp(Ramp::Viridis, f).filled(),
        ))
        .map_err(err)?;
    }
    side.draw(&Rectangle::new([(14, top), (40, bottom)], BLACK.stroke_width(1)))
        .map_err(err)?;
    for k in 0..=4 {
        let f = k as f64 / 4.0;
        let py = bottom - ((bottom - top) as f64 * f).round() as i32;
        let v = zlo + (zhi - zlo) * f;
        side.draw(&PathElement::new(vec![(40, py), (46, py)], BLACK.stroke_width(1)))
            .map_err(err)?;
        side.draw(&Text::new(
            format_tick(v, zhi - zlo),
            (50, py - 7),
            ("sans-serif", 12).into_font(),
        ))
        .map_err(err)?;
    }
    if c.z.iter().any(|v| !v.is_finite()) {
        side.draw(&Rectangle::new(
            [(14, bottom + 16), (40, bottom + 30)],
            RGBColor(200, 200, 200).filled(),
        ))
        .map_err(err)?;
        side.draw(&Text::new(
            "no value",
            (50, bottom + 16),
            ("sans-serif", 12).into_font(),
        ))
        .map_err(err)?;
    }
    root.present().map_err(err)
}

fn wrap_words(s: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for w in s.split_whitespace() {
        let last = lines.last_mut().expect("one line");
        if !last.is_empty() && last.len() + 1 + w.len() > width {
            lines.push(w.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(w);
        }
    }
    lines
}

fn format_tick(v: f64, span: f64) -> String {
    let d = if span >= 100.0 {
        0
    } else if span >= 10.0 {
        1
    } else if span >= 1.0 {
        2
    } else {
        3
    };
    crate::html::fixed(v, d)
}

/// Contour segments of `z` at `level` by marching squares (module docs).
pub fn march(x: &[f64], y: &[f64], z: &[f64], level: f64) -> Vec<((f64, f64), (f64, f64))> {
    let ny = y.len();
    let mut out = Vec::new();
    for i in 0..x.len() - 1 {
        for j in 0..ny - 1 {
            // Corners counter-clockwise: (i,j), (i+1,j), (i+1,j+1), (i,j+1).
            let p = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let v = p.map(|(a, b)| z[a * ny + b]);
            if v.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let mut pts = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                if (v[a] < level) != (v[b] < level) {
                    let t = (level - v[a]) / (v[b] - v[a]);
                    let (pa, pb) = ((x[p[a].0], y[p[a].1]), (x[p[b].0], y[p[b].1]));
                    pts.push((pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1)));
                }
            }
            match pts.len() {
                2 => out.push((pts[0], pts[1])),
                4 => {
                    let mean = v.iter().sum::<f64>() / 4.0;
                    if (mean < level) == (v[0] < level) {
                        out.push((pts[0], pts[3]));
                        out.push((pts[1], pts[2]));
                    } else {
                        out.push((pts[0], pts[1]));
                        out.push((pts[2], pts[3]));
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// The chart as an SVG document.
pub fn contour_svg(c: &ContourChart) -> Result<String, String> {
    register_font();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (W, H)).into_drawing_area();
        draw(root, c)?;
    }
    Ok(s)
}

/// Writes the chart as PNG.
pub fn contour_png(c: &ContourChart, path: &Path) -> Result<(), String> {
    register_font();
    let root = BitMapBackend::new(path, (W, H)).into_drawing_area();
    draw(root, c)
}

/// Writes `stem.svg` and `stem.png` into `out`; returns the SVG text.
pub fn write_contour(
    out: &crate::output::OutputDir,
    stem: &str,
    c: &ContourChart,
) -> Result<String, crate::StudyError> {
    let fig = |reason: String| crate::StudyError::Figure {
        figure: stem.into(),
        reason,
    };
    let svg = contour_svg(c).map_err(fig)?;
    let name = format!("{stem}.svg");
    out.write(&name, &svg)
        .map_err(|e| crate::io_error(&out.path(&name), e))?;
    contour_png(c, &out.path(&format!("{stem}.png"))).map_err(fig)?;
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marching_squares_finds_a_straight_contour() {
        // z = x: the level 0.5 is the line x = 0.5.
        let x = [0.0, 1.0, 2.0];
        let y = [0.0, 1.0];
        let z: Vec<f64> = x.iter().flat_map(|&a| y.iter().map(move |_| a)).collect();
        let s = march(&x, &y, &z, 0.5);
        assert_eq!(s.len(), 1);
        assert!((s[0].0.0 - 0.5).abs() < 1e-15 && (s[0].1.0 - 0.5).abs() < 1e-15);
    }
}
