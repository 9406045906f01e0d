//! A tabulated aero map: downforce at the front and rear axle on a rectilinear grid of front
//! and rear ride heights (non-uniform spacing allowed), at a reference speed and air density.
//!
//! # Interpolation
//!
//! Piecewise bicubic Hermite: on each cell the surface is the tensor product of cubic Hermite
//! polynomials through the four corners' values `f`, slopes `f_x`, `f_y` and cross slopes
//! `f_xy` (W. H. Press et al., *Numerical Recipes*, 3rd ed., 2007, §3.6.1, "bicubic
//! interpolation"). The slopes at the nodes are the monotone PCHIP slopes ([`super::pchip`])
//! along each grid line, and the cross slope is the PCHIP slope along `y` of the `x`-slopes.
//! Values and first derivatives agree across every cell edge (the surface is C¹), so the
//! aero stiffness, its first derivative, is continuous; the surface is monotone along each
//! grid line where the data are, and a linear map is reproduced exactly.
//!
//! # Edges
//!
//! Outside the grid the map is continued linearly from its edge: at a point outside, the
//! value, slopes and cross slope at the nearest point of the grid's rectangle give
//! `f + f_x·Δx + f_y·Δy + f_xy·Δx·Δy` (Δ the distance beyond the edge along each axis), which
//! keeps value and stiffness continuous across the edge and the stiffness constant beyond it.
//! Every evaluation says whether it left the grid ([`Surface::eval`]); a trim outside the grid
//! is an error of the trim, not a silent extrapolation.
//!
//! # The CSV file
//!
//! ```text
//! # rideheight aero map            (comment lines start with #)
//! # reference_speed = 200 mph
//! # air_density = 1.225 kg/m^3     (optional; default 1.225 kg/m³, ISA sea level)
//! ride_height_front (mm),ride_height_rear (mm),downforce_front (N),downforce_rear (N)
//! 10,20,5123.5,7012.0
//! …
//! ```
//!
//! One row per grid point, in any order; every combination of the front and the rear ride
//! heights that occur must be present exactly once (a missing one is a gap, named). The units
//! in brackets are any of rideheight's length and force units (`mm`, `m`, `in`; `N`, `kN`,
//! `lbf`). Heights must be zero or more, values finite, at least two heights per axis.
//!
//! # The TOML file
//!
//! ```toml
//! reference_speed = "200 mph"
//! air_density = "1.225 kg/m^3"      # optional
//! ride_height_front = ["10 mm", "20 mm", "35 mm"]   # strictly increasing; numbers are m
//! ride_height_rear = ["20 mm", "40 mm"]
//! # one row per front ride height, one column per rear ride height; numbers are N
//! downforce_front = [[5000, 4200], [4000, 3500], [3000, 2700]]
//! downforce_rear = [[7000, 6100], [6000, 5400], [5000, 4600]]
//! ```

use super::map::AeroReference;
use super::pchip::{hermite, slopes};
use super::{AeroError, map_err};
use crate::units::{Dimension, parse_quantity};

/// A smooth surface `f(x, y)` through values on a rectilinear grid (module docs).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Surface {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Values, `f[i·ny + j] = f(x_i, y_j)`.
    f: Vec<f64>,
    fx: Vec<f64>,
    fy: Vec<f64>,
    fxy: Vec<f64>,
}

/// A value of a [`Surface`] with its gradient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceValue {
    /// `f(x, y)`.
    pub f: f64,
    /// `∂f/∂x`.
    pub fx: f64,
    /// `∂f/∂y`.
    pub fy: f64,
    /// Whether `(x, y)` lies outside the grid (the value is the linear continuation).
    pub outside: bool,
}

impl Surface {
    /// The surface through `f` (row-major, one row per `x`) on the axes `x`, `y` (strictly
    /// increasing, two or more each; checked by the readers).
    pub fn new(x: Vec<f64>, y: Vec<f64>, f: Vec<f64>) -> Self {
        let (nx, ny) = (x.len(), y.len());
        assert_eq!(f.len(), nx * ny);
        let mut fx = vec![0.0; nx * ny];
        let mut fy = vec![0.0; nx * ny];
        let mut fxy = vec![0.0; nx * ny];
        for j in 0..ny {
            let col: Vec<f64> = (0..nx).map(|i| f[i * ny + j]).collect();
            for (i, d) in slopes(&x, &col).into_iter().enumerate() {
                fx[i * ny + j] = d;
            }
        }
        for i in 0..nx {
            let row = &f[i * ny..(i + 1) * ny];
            for (j, d) in slopes(&y, row).into_iter().enumerate() {
                fy[i * ny + j] = d;
            }
            let row_x = &fx[i * ny..(i + 1) * ny];
            for (j, d) in slopes(&y, row_x).into_iter().enumerate() {
                fxy[i * ny + j] = d;
            }
        }
        Self { x, y, f, fx, fy, fxy }
    }

    /// The x axis.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The y axis.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// The tabulated value at node `(i, j)`.
    pub fn node(&self, i: usize, j: usize) -> f64 {
        self.f[i * self.y.len() + j]
    }

    /// The value and gradient at `(x, y)`: the bicubic Hermite patch of the cell holding the
    /// point, or the linear continuation beyond the edges (module docs).
    pub fn eval(&self, x: f64, y: f64) -> SurfaceValue {
        let (xc, dx) = clamp(&self.x, x);
        let (yc, dy) = clamp(&self.y, y);
        let (i, t, hx) = cell(&self.x, xc);
        let (j, u, hy) = cell(&self.y, yc);
        let ny = self.y.len();
        let (ht, dht) = hermite(t);
        let (hu, dhu) = hermite(u);
        // Corner data in the order of the Hermite basis: (value, slope) at left, right.
        let mut f = 0.0;
        let mut fx = 0.0;
        let mut fy = 0.0;
        let mut fxy = 0.0;
        for (a, ia) in [(0usize, i), (1, i + 1)] {
            for (b, jb) in [(0usize, j), (1, j + 1)] {
                let k = ia * ny + jb;
                // Basis in t: value h[2a], slope h[2a+1]; same in u.
                let (vt, st, dvt, dst) = (ht[2 * a], ht[2 * a + 1] * hx, dht[2 * a] / hx, dht[2 * a + 1]);
                let (vu, su, dvu, dsu) = (hu[2 * b], hu[2 * b + 1] * hy, dhu[2 * b] / hy, dhu[2 * b + 1]);
                let terms = [
                    (self.f[k], vt, vu, dvt, dvu),
                    (self.fx[k], st, vu, dst, dvu),
                    (self.fy[k], vt, su, dvt, dsu),
                    (self.fxy[k], st, su, dst, dsu),
                ];
                for (c, bt, bu, dbt, dbu) in terms {
                    f += c * bt * bu;
                    fx += c * dbt * bu;
                    fy += c * bt * dbu;
                }
                // The cross derivative at the edge point, for the corner continuation.
                let terms_xy = [
                    (self.f[k], dvt, dvu),
                    (self.fx[k], dst, dvu),
                    (self.fy[k], dvt, dsu),
                    (self.fxy[k], dst, dsu),
                ];
                for (c, dbt, dbu) in terms_xy {
                    fxy += c * dbt * dbu;
                }
            }
        }
        SurfaceValue {
            f: f + fx * dx + fy * dy + fxy * dx * dy,
            fx: fx + fxy * dy,
            fy: fy + fxy * dx,
            outside: dx != 0.0 || dy != 0.0,
        }
    }
}

/// `v` clamped to the axis, and how far beyond it `v` lies (signed).
fn clamp(axis: &[f64], v: f64) -> (f64, f64) {
    let (lo, hi) = (axis[0], axis[axis.len() - 1]);
    if v < lo {
        (lo, v - lo)
    } else if v > hi {
        (hi, v - hi)
    } else {
        (v, 0.0)
    }
}

/// The cell `[a_i, a_{i+1}]` holding `v` (inside the axis), the local coordinate and width.
fn cell(axis: &[f64], v: f64) -> (usize, f64, f64) {
    let n = axis.len();
    let i = match axis.partition_point(|&a| a <= v) {
        0 => 0,
        k => (k - 1).min(n - 2),
    };
    let h = axis[i + 1] - axis[i];
    (i, (v - axis[i]) / h, h)
}

/// A tabulated aero map (module docs): front and rear downforce on one grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct GridMap {
    /// Front downforce (N at the reference) over `(h_f, h_r)`.
    pub front: Surface,
    /// Rear downforce (N at the reference) over `(h_f, h_r)`.
    pub rear: Surface,
    /// The speed and density the values hold at.
    pub reference: AeroReference,
}

impl GridMap {
    /// A map from its axes (m, strictly increasing, ≥ 0, two or more each) and values (N,
    /// row-major, one row per front ride height), checked.
    pub fn new(
        h_f: Vec<f64>,
        h_r: Vec<f64>,
        front: Vec<f64>,
        rear: Vec<f64>,
        reference: AeroReference,
    ) -> Result<Self, AeroError> {
        check_axis("ride_height_front", &h_f)?;
        check_axis("ride_height_rear", &h_r)?;
        for (name, v) in [("downforce_front", &front), ("downforce_rear", &rear)] {
            if v.len() != h_f.len() * h_r.len() {
                return Err(map_err(
                    name,
                    format!("{} values", v.len()),
                    format!(
                        "one value per grid point: {} front × {} rear ride heights = {}",
                        h_f.len(),
                        h_r.len(),
                        h_f.len() * h_r.len()
                    ),
                ));
            }
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(map_err(
                    format!(
                        "{name} at ride_height_front = {} m, ride_height_rear = {} m",
                        h_f[k / h_r.len()],
                        h_r[k % h_r.len()]
                    ),
                    v[k].to_string(),
                    "a finite number",
                ));
            }
        }
        reference.check()?;
        Ok(Self {
            front: Surface::new(h_f.clone(), h_r.clone(), front),
            rear: Surface::new(h_f, h_r, rear),
            reference,
        })
    }

    /// Reads the CSV format of the module docs.
    pub fn from_csv(text: &str) -> Result<Self, AeroError> {
        let mut reference = AeroReference {
            speed: f64::NAN,
            density: super::map::ISA_DENSITY,
        };
        let mut header: Option<[f64; 4]> = None;
        let mut rows: Vec<[f64; 4]> = Vec::new();
        for (ln, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            if let Some(c) = line.strip_prefix('#') {
                if let Some((k, v)) = c.split_once('=') {
                    match k.trim() {
                        "reference_speed" => reference.speed = quantity("reference_speed", v.trim(), Dimension::Speed)?,
                        "air_density" => reference.density = super::map::parse_density("air_density", v.trim())?,
                        _ => {}
                    }
                }
                continue;
            }
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            match header {
                None => header = Some(parse_header(&cells)?),
                Some(scale) => {
                    if cells.len() != 4 {
                        return Err(map_err(
                            format!("line {}", ln + 1),
                            format!("{line:?}"),
                            "four comma-separated numbers: ride_height_front, ride_height_rear, downforce_front, downforce_rear",
                        ));
                    }
                    let mut r = [0.0; 4];
                    for (c, (cell, s)) in cells.iter().zip(scale).enumerate() {
                        let v: f64 = cell.parse().map_err(|_| {
                            map_err(
                                format!("line {}, column {}", ln + 1, COLUMNS[c]),
                                format!("{cell:?}"),
                                "a number",
                            )
                        })?;
                        if !v.is_finite() {
                            return Err(map_err(
                                format!("line {}, column {}", ln + 1, COLUMNS[c]),
                                cell.to_string(),
                                "a finite number (no NaN or infinity)",
                            ));
                        }
                        if c < 2 && v < 0.0 {
                            return Err(map_err(
                                format!("line {}, column {}", ln + 1, COLUMNS[c]),
                                cell.to_string(),
                                "a ride height of zero or more (the floor cannot be below the track)",
                            ));
                        }
                        r[c] = v * s;
                    }
                    rows.push(r);
                }
            }
        }
        if header.is_none() {
            return Err(map_err(
                "header",
                "none",
                "a header line `ride_height_front (mm),ride_height_rear (mm),downforce_front (N),downforce_rear (N)`",
            ));
        }
        if !reference.speed.is_finite() {
            return Err(map_err(
                "reference_speed",
                "missing",
                "a comment line `# reference_speed = 200 mph` (the speed the downforce values hold at)",
            ));
        }
        let axis = |c: usize| {
            let mut a: Vec<f64> = rows.iter().map(|r| r[c]).collect();
            a.sort_by(f64::total_cmp);
            a.dedup();
            a
        };
        let (h_f, h_r) = (axis(0), axis(1));
        let n = h_r.len();
        let mut front = vec![f64::NAN; h_f.len() * n];
        let mut rear = vec![f64::NAN; h_f.len() * n];
        for r in &rows {
            let i = h_f.partition_point(|&v| v < r[0]);
            let j = h_r.partition_point(|&v| v < r[1]);
            if !front[i * n + j].is_nan() {
                return Err(map_err(
                    "rows",
                    format!("ride_height_front = {} m, ride_height_rear = {} m", r[0], r[1]),
                    "each grid point once (this one appears twice)",
                ));
            }
            front[i * n + j] = r[2];
            rear[i * n + j] = r[3];
        }
        if let Some(k) = front.iter().position(|v| v.is_nan()) {
            return Err(map_err(
                "rows",
                format!(
                    "no row for ride_height_front = {} m, ride_height_rear = {} m",
                    h_f[k / n],
                    h_r[k % n]
                ),
                "every combination of the front and rear ride heights of the grid (a gap)",
            ));
        }
        Self::new(h_f, h_r, front, rear, reference)
    }

    /// Reads the TOML format of the module docs.
    pub fn from_toml(text: &str) -> Result<Self, AeroError> {
        let t: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| map_err("file", "not valid TOML", e.to_string().trim().replace('\n', " ")))?;
        const KEYS: [&str; 6] = [
            "reference_speed",
            "air_density",
            "ride_height_front",
            "ride_height_rear",
            "downforce_front",
            "downforce_rear",
        ];
        if let Some(k) = t.keys().find(|k| !KEYS.contains(&k.as_str())) {
            return Err(map_err(k.clone(), "unknown key", format!("one of {}", KEYS.join(", "))));
        }
        let get = |k: &str| t.get(k).ok_or_else(|| map_err(k, "missing", "required"));
        let speed = value(get("reference_speed")?, "reference_speed", Dimension::Speed)?;
        let density = match t.get("air_density") {
            Some(toml::Value::String(s)) => super::map::parse_density("air_density", s)?,
            Some(v) => value(v, "air_density", Dimension::Mass)?,
            None => super::map::ISA_DENSITY,
        };
        let axis = |k: &str| -> Result<Vec<f64>, AeroError> {
            let a = get(k)?
                .as_array()
                .ok_or_else(|| map_err(k, "not an array", "an array of ride heights"))?;
            a.iter()
                .enumerate()
                .map(|(i, v)| value(v, &format!("{k}[{i}]"), Dimension::Length))
                .collect()
        };
        let h_f = axis("ride_height_front")?;
        let h_r = axis("ride_height_rear")?;
        check_axis("ride_height_front", &h_f)?;
        check_axis("ride_height_rear", &h_r)?;
        let table = |k: &str| -> Result<Vec<f64>, AeroError> {
            let rows = get(k)?
                .as_array()
                .ok_or_else(|| map_err(k, "not an array", "an array of rows"))?;
            if rows.len() != h_f.len() {
                return Err(map_err(
                    k,
                    format!("{} rows", rows.len()),
                    format!("one row per front ride height ({})", h_f.len()),
                ));
            }
            let mut out = Vec::with_capacity(h_f.len() * h_r.len());
            for (i, row) in rows.iter().enumerate() {
                let row = row
                    .as_array()
                    .ok_or_else(|| map_err(format!("{k}[{i}]"), "not an array", "a row of values"))?;
                if row.len() != h_r.len() {
                    return Err(map_err(
                        format!("{k}[{i}]"),
                        format!("{} values", row.len()),
                        format!("one value per rear ride height ({})", h_r.len()),
                    ));
                }
                for (j, v) in row.iter().enumerate() {
                    out.push(value(v, &format!("{k}[{i}][{j}]"), Dimension::Force)?);
                }
            }
            Ok(out)
        };
        let front = table("downforce_front")?;
        let rear = table("downforce_rear")?;
        Self::new(h_f, h_r, front, rear, AeroReference { speed, density })
    }

    /// The map as CSV in the format of the module docs (mm and N).
    pub fn to_csv(&self) -> String {
        let mut s = format!(
            "# rideheight aero map\n# reference_speed = {} m/s\n# air_density = {} kg/m^3\nride_height_front (mm),ride_height_rear (mm),downforce_front (N),downforce_rear (N)\n",
            self.reference.speed, self.reference.density
        );
        for (i, hf) in self.front.x().iter().enumerate() {
            for (j, hr) in self.front.y().iter().enumerate() {
                s.push_str(&format!(
                    "{},{},{},{}\n",
                    hf * 1e3,
                    hr * 1e3,
                    self.front.node(i, j),
                    self.rear.node(i, j)
                ));
            }
        }
        s
    }
}

const COLUMNS: [&str; 4] = [
    "ride_height_front",
    "ride_height_rear",
    "downforce_front",
    "downforce_rear",
];

/// The SI factors of the four columns from the header `name (unit), …`.
fn parse_header(cells: &[&str]) -> Result<[f64; 4], AeroError> {
    if cells.len() != 4 {
        return Err(map_err(
            "header",
            cells.join(","),
            "four columns: ride_height_front (unit), ride_height_rear (unit), downforce_front (unit), downforce_rear (unit)",
        ));
    }
    let mut s = [0.0; 4];
    for (c, cell) in cells.iter().enumerate() {
        let (name, unit) = match cell.split_once('(') {
            Some((n, u)) => (n.trim(), u.trim_end_matches(')').trim()),
            None => (cell.trim(), ""),
        };
        if name != COLUMNS[c] {
            return Err(map_err(
                format!("header column {}", c + 1),
                format!("{cell:?}"),
                format!("{} (unit)", COLUMNS[c]),
            ));
        }
        let dim = if c < 2 { Dimension::Length } else { Dimension::Force };
        if unit.is_empty() {
            return Err(map_err(
                format!("header column {}", COLUMNS[c]),
                format!("{cell:?}"),
                format!(
                    "the unit in brackets, e.g. {} ({})",
                    COLUMNS[c],
                    if c < 2 { "mm" } else { "N" }
                ),
            ));
        }
        s[c] = quantity(&format!("header column {}", COLUMNS[c]), &format!("1 {unit}"), dim)?;
    }
    Ok(s)
}

fn quantity(field: &str, text: &str, dim: Dimension) -> Result<f64, AeroError> {
    parse_quantity(text, dim).map_err(|e| {
        map_err(
            field,
            format!("{text:?}"),
            format!("{dim} ({e}; units: {})", crate::units::allowed_units(dim)),
        )
    })
}

fn value(v: &toml::Value, field: &str, dim: Dimension) -> Result<f64, AeroError> {
    let x = match v {
        toml::Value::Integer(i) => *i as f64,
        toml::Value::Float(f) => *f,
        toml::Value::String(s) => quantity(field, s, dim)?,
        other => {
            return Err(map_err(
                field,
                other.to_string(),
                format!("a number or a string with a unit ({dim})"),
            ));
        }
    };
    if !x.is_finite() {
        return Err(map_err(field, x.to_string(), "a finite number (no NaN or infinity)"));
    }
    Ok(x)
}

/// Checks an axis: two or more ride heights, zero or more, strictly increasing.
fn check_axis(name: &str, a: &[f64]) -> Result<(), AeroError> {
    if a.len() < 2 {
        return Err(map_err(
            name,
            format!("{} value(s)", a.len()),
            "two or more ride heights",
        ));
    }
    for (i, &v) in a.iter().enumerate() {
        if !v.is_finite() {
            return Err(map_err(format!("{name}[{i}]"), v.to_string(), "a finite ride height"));
        }
        if v < 0.0 {
            return Err(map_err(
                format!("{name}[{i}]"),
                format!("{v} m"),
                "a ride height of zero or more (the floor cannot be below the track)",
            ));
        }
        if i > 0 && !(v > a[i - 1]) {
            return Err(map_err(
                format!("{name}[{i}]"),
                format!("{v} m after {} m", a[i - 1]),
                "strictly increasing ride heights",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_a_bilinear_free_linear_function_and_continues_it() {
        let x = vec![0.0, 0.01, 0.025, 0.03, 0.06];
        let y = vec![0.005, 0.02, 0.07];
        let g = |a: f64, b: f64| 100.0 - 3000.0 * a + 700.0 * b;
        let f: Vec<f64> = x.iter().flat_map(|&a| y.iter().map(move |&b| g(a, b))).collect();
        let s = Surface::new(x, y, f);
        for (a, b) in [(0.003, 0.011), (0.0299, 0.05), (0.07, 0.09), (-0.01, 0.0)] {
            let v = s.eval(a, b);
            assert!((v.f - g(a, b)).abs() < 1e-12 * 100.0, "{a} {b} {v:?}");
            assert!((v.fx + 3000.0).abs() < 1e-10 && (v.fy - 700.0).abs() < 1e-10, "{v:?}");
        }
    }
}
