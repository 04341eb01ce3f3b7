//! Minimal SVG line plots (text is SVG `<text>`, laid out by the viewer: no font files needed).

use std::fmt::Write as _;

/// One polyline.
#[derive(Clone, Debug)]
pub struct Series<'a> {
    /// Legend text.
    pub label: &'a str,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// CSS colour.
    pub color: &'a str,
    /// Dotted (the paper's "model trajectory") rather than solid.
    pub dotted: bool,
}

/// Axes settings.
#[derive(Clone, Copy, Debug)]
pub struct Plot<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// x-axis label.
    pub x_label: &'a str,
    /// y-axis label.
    pub y_label: &'a str,
    /// Logarithmic y axis (non-positive values are dropped).
    pub log_y: bool,
}

const W: f64 = 720.0;
const H: f64 = 420.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 50.0;

/// Text with the XML special characters escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A tick label with as many decimals as the tick spacing needs (no 0.30000000000000004).
fn tick_label(t: f64, ticks: &[f64]) -> String {
    let step = match ticks {
        [a, b, ..] => (b - a).abs(),
        _ => 1.0,
    };
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{t:.decimals$}")
}

fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 7.0)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * span {
        out.push(if t.abs() < 1e-12 * span { 0.0 } else { t });
        t += step;
    }
    out
}

/// Renders the series as an SVG document.
pub fn render(plot: &Plot<'_>, series: &[Series<'_>]) -> String {
    let tf = |y: f64| if plot.log_y { y.log10() } else { y };
    let pts: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite() && (!plot.log_y || p.1 > 0.0))
                .map(|&(x, y)| (x, tf(y)))
                .collect()
        })
        .collect();
    let all = pts.iter().flatten();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if plot.log_y {
        y0 = y0.floor();
        y1 = y1.ceil().max(y0 + 1.0);
    } else {
        let pad = 0.05 * (y1 - y0).max(1e-9);
        y0 -= pad;
        y1 += pad;
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let sx = |x: f64| LEFT + (x - x0) / (x1 - x0) * (W - LEFT - RIGHT);
    let sy = |y: f64| H - BOTTOM - (y - y0) / (y1 - y0) * (H - TOP - BOTTOM);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="22" text-anchor="middle" font-size="14">{}</text>"#,
        W / 2.0,
        escape(plot.title)
    );
    let _ = writeln!(
        s,
        r#"<rect x="{LEFT}" y="{TOP}" width="{}" height="{}" fill="none" stroke="black"/>"#,
        W - LEFT - RIGHT,
        H - TOP - BOTTOM
    );
    let x_ticks = nice_ticks(x0, x1);
    for &t in &x_ticks {
        let x = sx(t);
        let t = tick_label(t, &x_ticks);
        let _ = writeln!(
            s,
            r##"<line x1="{x:.2}" y1="{}" x2="{x:.2}" y2="{TOP}" stroke="#ddd"/><text x="{x:.2}" y="{}" text-anchor="middle">{t}</text>"##,
            H - BOTTOM,
            H - BOTTOM + 16.0
        );
    }
    let y_ticks: Vec<f64> = if plot.log_y {
        (y0 as i64..=y1 as i64).map(|e| e as f64).collect()
    } else {
        nice_ticks(y0, y1)
    };
    for &t in &y_ticks {
        let y = sy(t);
        let label = if plot.log_y {
            format!("1e{t}")
        } else {
            tick_label(t, &y_ticks)
        };
        let _ = writeln!(
            s,
            r##"<line x1="{LEFT}" y1="{y:.2}" x2="{}" y2="{y:.2}" stroke="#ddd"/><text x="{}" y="{:.2}" text-anchor="end">{label}</text>"##,
            W - RIGHT,
            LEFT - 6.0,
            y + 4.0
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        W / 2.0,
        H - 12.0,
        escape(plot.x_label)
    );
    let _ = writeln!(
        s,
        r#"<text x="16" y="{}" text-anchor="middle" transform="rotate(-90 16 {})">{}</text>"#,
        H / 2.0,
        H / 2.0,
        escape(plot.y_label)
    );
    // Sans-serif at 12 px averages about 6.8 px per character.
    let longest = series
        .iter()
        .map(|ser| ser.label.chars().count())
        .max()
        .unwrap_or(0);
    let legend_width = 42.0 + 6.8 * longest as f64;
    let lx = W - RIGHT - legend_width;
    let mut legend = String::new();
    for (i, (ser, p)) in series.iter().zip(&pts).enumerate() {
        let mut d = String::new();
        for (k, &(x, y)) in p.iter().enumerate() {
            let _ = write!(
                d,
                "{}{:.2},{:.2} ",
                if k == 0 { "M" } else { "L" },
                sx(x),
                sy(y)
            );
        }
        let dash = if ser.dotted {
            r#" stroke-dasharray="2,3""#
        } else {
            ""
        };
        let _ = writeln!(
            s,
            r#"<path d="{d}" fill="none" stroke="{}" stroke-width="1.5"{dash}/>"#,
            ser.color
        );
        let ly = TOP + 16.0 + 16.0 * i as f64;
        let _ = writeln!(
            legend,
            r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{}" stroke-width="1.5"{dash}/><text x="{}" y="{}">{}</text>"#,
            lx + 24.0,
            ser.color,
            lx + 30.0,
            ly + 4.0,
            escape(ser.label)
        );
    }
    // The legend goes last, on a white box, so no curve hides it.
    let _ = writeln!(
        s,
        r##"<rect x="{}" y="{}" width="{legend_width:.1}" height="{}" fill="white" fill-opacity="0.85" stroke="#bbb"/>"##,
        lx - 6.0,
        TOP + 4.0,
        16.0 * series.len() as f64 + 8.0
    );
    s.push_str(&legend);
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_path_per_series_escaped_text_and_clean_tick_labels() {
        let doc = render(
            &Plot {
                title: "a < b & c",
                x_label: "t (s)",
                y_label: "y",
                log_y: false,
            },
            &[
                Series {
                    label: "solid",
                    points: (0..=10).map(|k| (k as f64 * 0.1, k as f64 * 0.3)).collect(),
                    color: "black",
                    dotted: false,
                },
                Series {
                    label: "dotted",
                    points: vec![(0.0, 1.0), (1.0, 2.0)],
                    color: "red",
                    dotted: true,
                },
            ],
        );
        assert!(doc.starts_with("<svg") && doc.trim_end().ends_with("</svg>"));
        assert_eq!(doc.matches("<path ").count(), 2);
        assert!(doc.contains("a &lt; b &amp; c"));
        assert!(!doc.contains("0000000"), "tick labels carry rounding noise");
        let log = render(
            &Plot {
                title: "log",
                x_label: "t",
                y_label: "e",
                log_y: true,
            },
            &[Series {
                label: "decay",
                points: vec![(0.0, 1.0), (1.0, 1e-3), (2.0, 0.0)],
                color: "blue",
                dotted: false,
            }],
        );
        // Non-positive values are dropped on a log axis; decades are labelled.
        assert!(log.contains(">1e-3<") && log.contains(">1e0<"));
    }
}
