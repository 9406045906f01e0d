//! What the HTML pages share: numbers formatted for people, signals with their names and
//! units, matrices, mode lists, figures and links to the files beside a page.
//!
//! The pages themselves are [askama](https://docs.rs/askama) templates in
//! `crates/study/templates/` (`base.html` for the page frame and style, `macros.html` for the
//! pieces below, one file per page), compiled into the crate and HTML-escaped by it: the
//! modules that write a page build a plain view of its contents from these pieces and render
//! the template. Every page is self-contained (figures inline as SVG, no script, no fetched
//! resource), written as XHTML-compatible HTML (every element closed) so that a test can read
//! it with an XML parser.

use rideheight_control::{Mat, Signal};
use rideheight_equations::Mode;

/// A formatted number without a sign on zero: `-0.000e0` and `-0.00` (a negative number
/// that rounds to zero, or −0 itself) lose their minus.
pub(crate) fn tidy(s: String) -> String {
    match s.strip_prefix('-') {
        Some(rest)
            if rest
                .split(['e', 'E'])
                .next()
                .is_some_and(|m| m.chars().all(|c| c == '0' || c == '.')) =>
        {
            rest.to_string()
        }
        _ => s,
    }
}

/// `v` in scientific notation with `digits` decimals (`1.234e-3`); never a negative zero;
/// infinities as `∞`, NaN as `—`.
pub(crate) fn sci(v: f64, digits: usize) -> String {
    special(v).unwrap_or_else(|| tidy(format!("{v:.digits$e}")))
}

/// `v` with `digits` decimals; never a negative zero; infinities as `∞`, NaN as `—`.
pub(crate) fn fixed(v: f64, digits: usize) -> String {
    special(v).unwrap_or_else(|| tidy(format!("{v:.digits$}")))
}

fn special(v: f64) -> Option<String> {
    if v.is_nan() {
        Some("—".into())
    } else if v.is_infinite() {
        Some(if v > 0.0 { "∞" } else { "−∞" }.into())
    } else {
        None
    }
}

/// A number as a person writes it: a power of ten as `1e6`, a number of ordinary size in its
/// shortest decimal form (`0.25`, `1500`), others as `1.5e-7`.
pub(crate) fn human(v: f64) -> String {
    if let Some(s) = special(v) {
        return s;
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    let e = a.log10().round();
    if (a / 10f64.powf(e) - 1.0).abs() < 1e-12 && (e >= 3.0 || e <= -3.0) {
        return format!("{}1e{}", if v < 0.0 { "-" } else { "" }, e as i32);
    }
    if (1e-3..1e6).contains(&a) {
        return format!("{}", (v * 1e12).round() / 1e12);
    }
    tidy(format!("{v:e}"))
}

/// A weight as the paper writes it: a power of ten as `1e0`, `1e6`, others as [`human`].
pub(crate) fn power(v: f64) -> String {
    let e = v.abs().log10().round();
    if v > 0.0 && v.is_finite() && (v / 10f64.powf(e) - 1.0).abs() < 1e-12 {
        format!("1e{}", e as i32)
    } else {
        human(v)
    }
}

/// A list of weights for people: `1e0, 1e3, 1e6, 1e9`.
pub(crate) fn power_list(v: &[f64]) -> String {
    v.iter().map(|&x| power(x)).collect::<Vec<_>>().join(", ")
}

/// A duration in the unit a person would read it in: `1 ms`, `0.5 ms`, `2 s`, `250 µs`.
pub(crate) fn duration(s: f64) -> String {
    if !s.is_finite() {
        return fixed(s, 0);
    }
    let (v, unit) = if s == 0.0 || s.abs() >= 1.0 {
        (s, "s")
    } else if s.abs() >= 1e-3 {
        (s * 1e3, "ms")
    } else {
        (s * 1e6, "µs")
    };
    format!("{} {unit}", human(v))
}

/// A signal as a page shows it: its symbol, what it is and its unit.
#[derive(Clone, Debug)]
pub(crate) struct Label {
    /// The symbol (`x1`, `F_f`).
    pub name: String,
    /// What it is (`front unsprung mass displacement`).
    pub description: String,
    /// Its unit (`m`).
    pub unit: String,
}

impl Label {
    /// The label of a signal.
    pub fn of(s: &Signal) -> Self {
        Self {
            name: s.name.clone(),
            description: s.description.clone(),
            unit: s.unit.clone(),
        }
    }

    /// `x1 front unsprung mass displacement (m)`.
    pub fn text(&self) -> String {
        format!("{} {} ({})", self.name, self.description, self.unit)
    }
}

/// The labels of signals.
pub(crate) fn labels(s: &[Signal]) -> Vec<Label> {
    s.iter().map(Label::of).collect()
}

/// A CSV header cell for a signal: `x1 front unsprung mass displacement (m)` and a suffix,
/// quoted where it holds a comma or a quote.
pub(crate) fn csv_column(s: &Signal, suffix: &str) -> String {
    csv_cell(&format!("{}{suffix}", Label::of(s).text()))
}

/// A CSV cell, quoted where it needs to be.
pub(crate) fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A matrix with labelled rows and columns.
pub(crate) struct Matrix {
    /// Column signals.
    pub cols: Vec<Label>,
    /// The rows.
    pub rows: Vec<MatrixRow>,
}

/// One row of a [`Matrix`].
pub(crate) struct MatrixRow {
    /// The row's signal.
    pub label: Label,
    /// Its cells, formatted.
    pub cells: Vec<String>,
}

/// `m` with its rows and columns labelled; zeros as `0`, others to seven digits.
pub(crate) fn matrix(m: &Mat, rows: &[Signal], cols: &[Signal]) -> Matrix {
    Matrix {
        cols: labels(cols),
        rows: (0..m.nrows())
            .map(|i| MatrixRow {
                label: Label::of(&rows[i]),
                cells: (0..m.ncols())
                    .map(|j| {
                        let v = m[(i, j)];
                        if v == 0.0 { "0".into() } else { sci(v, 6) }
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// One line of a list of modes: modes with the same eigenvalue (as printed) once, a complex
/// pair once as `±`, with how many there are and the states they live in.
#[derive(Clone, Debug)]
pub(crate) struct ModeLine {
    /// The eigenvalue, frequency and damping.
    pub what: String,
    /// How many modes (or conjugate pairs) have it.
    pub multiplicity: usize,
    /// That in words where it is more than one (`2 pairs (4 modes)`, `twice`), else empty.
    pub count: String,
    /// The states the modes live in, labelled.
    pub states: Vec<String>,
}

/// Groups `(key, text, is_lower_half, states)` items: equal keys once, a key's conjugate
/// (`lower` half) folded into it, states merged in order.
fn group(items: Vec<(String, String, Option<bool>, Vec<usize>)>, states: &[Signal]) -> Vec<ModeLine> {
    let mut out: Vec<(String, ModeLine, usize, usize, Vec<usize>)> = Vec::new();
    for (key, what, half, st) in items {
        let i = match out.iter().position(|o| o.0 == key) {
            Some(i) => i,
            None => {
                out.push((
                    key,
                    ModeLine {
                        what,
                        multiplicity: 0,
                        count: String::new(),
                        states: Vec::new(),
                    },
                    0,
                    0,
                    Vec::new(),
                ));
                out.len() - 1
            }
        };
        let o = &mut out[i];
        match half {
            Some(true) => o.3 += 1,
            _ => o.2 += 1,
        }
        for s in st {
            if !o.4.contains(&s) {
                o.4.push(s);
            }
        }
    }
    out.into_iter()
        .map(|(_, mut line, upper, lower, mut st)| {
            line.multiplicity = upper.max(lower);
            line.count = match (line.multiplicity, lower > 0) {
                (0 | 1, _) => String::new(),
                (n, true) => format!("{n} pairs ({} modes)", 2 * n),
                (2, false) => "twice".into(),
                (n, false) => format!("{n} times"),
            };
            st.sort_unstable();
            line.states = st
                .iter()
                .map(|&i| {
                    states
                        .get(i)
                        .map_or_else(|| format!("state {}", i + 1), |s| Label::of(s).text())
                })
                .collect();
            line
        })
        .collect()
}

/// The continuous-time modes `modes` of a system with states `states`, each eigenvalue once
/// (`λ = ±1.645611e2i (26.1907 Hz, damping ratio 0.000e0)`).
pub(crate) fn continuous_modes(modes: &[Mode], states: &[Signal]) -> Vec<ModeLine> {
    let items = modes
        .iter()
        .map(|m| {
            let re = sci(m.re, 6);
            let im = sci(m.im.abs(), 6);
            let value = if m.im == 0.0 {
                format!("λ = {re}")
            } else if re == sci(0.0, 6) {
                format!("λ = ±{im}i")
            } else {
                format!("λ = {re} ± {im}i")
            };
            let what = format!(
                "{value} ({} Hz, damping ratio {})",
                fixed(m.frequency_hz, 4),
                sci(m.damping_ratio, 3)
            );
            let half = (m.im != 0.0).then_some(m.im < 0.0);
            (what.clone(), what, half, m.states.iter().map(|s| s.0).collect())
        })
        .collect();
    group(items, states)
}

/// A mode of a sampled loop: `z` and `s` as `[re, im]`, its frequency (Hz) and the indices
/// of the states it lives in.
pub(crate) type SampledMode = ([f64; 2], [f64; 2], f64, Vec<usize>);

/// The modes of a sampled loop in continuous terms (`|z| = 0.990050 at 1.59 Hz (s = −10.000
/// rad/s)`), each once; `z`, `s` as `[re, im]`, `frequency_hz`, and the state indices of each.
pub(crate) fn sampled_modes(modes: &[SampledMode], states: &[Signal]) -> Vec<ModeLine> {
    let items = modes
        .iter()
        .map(|(z, s, hz, st)| {
            let mag = z[0].hypot(z[1]);
            let what = if !s[0].is_finite() {
                "z = 0 (gone after one sample)".to_string()
            } else if s[1] == 0.0 {
                format!(
                    "|z| = {} at {} Hz (s = {} rad/s)",
                    fixed(mag, 6),
                    fixed(*hz, 2),
                    fixed(s[0], 3)
                )
            } else {
                format!(
                    "|z| = {} at {} Hz (s = {} ± {}i rad/s)",
                    fixed(mag, 6),
                    fixed(*hz, 2),
                    fixed(s[0], 3),
                    fixed(s[1].abs(), 2)
                )
            };
            let half = (s[1] != 0.0 && s[0].is_finite()).then_some(s[1] < 0.0);
            (what.clone(), what, half, st.clone())
        })
        .collect();
    group(items, states)
}

/// A figure: its inline SVG, caption and the files it was also written to.
pub(crate) struct Figure {
    /// Anchor.
    pub id: String,
    /// The `<svg>` element.
    pub svg: String,
    /// Caption text.
    pub caption: String,
    /// Files beside the page (`stem.svg`, `stem.png`).
    pub files: Vec<FileLink>,
}

impl Figure {
    /// A figure from the SVG document `figures` wrote as `stem.svg` and `stem.png`.
    pub fn new(stem: &str, svg: &str, caption: impl Into<String>) -> Self {
        Self {
            id: stem.into(),
            svg: inline_svg(svg),
            caption: caption.into(),
            files: vec![
                FileLink::new(format!("{stem}.svg"), "SVG"),
                FileLink::new(format!("{stem}.png"), "PNG"),
            ],
        }
    }
}

/// The `<svg>` element of an SVG document (without an XML declaration before it).
pub(crate) fn inline_svg(svg: &str) -> String {
    svg.find("<svg").map_or(svg, |i| &svg[i..]).trim_end().to_string()
}

/// A file beside a page, and what it holds.
pub(crate) struct FileLink {
    /// File name (relative to the page).
    pub name: String,
    /// What it holds.
    pub what: String,
}

impl FileLink {
    /// A link.
    pub fn new(name: impl Into<String>, what: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            what: what.into(),
        }
    }
}

/// Renders a page's template; a template that cannot render is a programming error.
pub(crate) fn render(t: &impl askama::Template) -> String {
    t.render().expect("the page's template renders")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_negative_zero() {
        assert_eq!(sci(-0.0, 3), "0.000e0");
        assert_eq!(fixed(-1e-9, 3), "0.000");
        assert_eq!(fixed(-0.0004, 3), "0.000");
        assert_eq!(fixed(-0.0006, 3), "-0.001");
        assert_eq!(sci(-1e-20, 3), "-1.000e-20");
        assert_eq!(sci(f64::INFINITY, 3), "∞");
        assert_eq!(fixed(f64::NAN, 3), "—");
    }

    #[test]
    fn numbers_for_people() {
        assert_eq!(power_list(&[1e0, 1e3, 1e6, 1e9]), "1e0, 1e3, 1e6, 1e9");
        assert_eq!(human(1.0), "1");
        assert_eq!(human(0.25), "0.25");
        assert_eq!(human(1500.0), "1500");
        assert_eq!(human(1e-3), "1e-3");
        assert_eq!(human(1.5e-7), "1.5e-7");
        assert_eq!(duration(1e-3), "1 ms");
        assert_eq!(duration(5e-4), "500 µs");
        assert_eq!(duration(2.0), "2 s");
    }

    #[test]
    fn each_mode_once() {
        let states: Vec<Signal> = (1..=8).map(|i| Signal::new(&format!("x{i}"), "m", "s")).collect();
        let tyre = |im: f64, st: &[usize]| {
            let mut m = Mode::from_eigenvalue(0.0, im);
            m.states = st.iter().map(|&i| (i, 1.0)).collect();
            m
        };
        let modes = [
            tyre(164.5611, &[0, 1]),
            tyre(-164.5611, &[0, 1]),
            tyre(164.5611, &[4, 5]),
            tyre(-164.5611, &[4, 5]),
            Mode::from_eigenvalue(-2.0, 0.0),
        ];
        let lines = continuous_modes(&modes, &states);
        assert_eq!(lines.len(), 2);
        assert!(lines[0].what.starts_with("λ = ±1.645611e2i"), "{}", lines[0].what);
        assert_eq!(lines[0].multiplicity, 2);
        assert_eq!(lines[0].count, "2 pairs (4 modes)");
        assert_eq!(lines[0].states.len(), 4);
        assert!(lines[0].states[0].starts_with("x1 s (m)"));
        assert_eq!(lines[1].multiplicity, 1);
        assert!(!lines.iter().any(|l| l.what.contains("-0.")));
    }
}
