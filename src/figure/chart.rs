//! Charts of numbers rather than maps: rates with interval bars against a level, and
//! distributions as box plots. SVG, rendered to PNG the same way as the maps.

use super::png::render_png;
use std::fmt::Write;

const FONT: &str = "DejaVu Sans, Verdana, sans-serif";
/// Series colours (Okabe & Ito's palette for colour-blind readers, then darker kin).
const COLOURS: [&str; 12] = [
    "#0072b2", "#e69f00", "#009e73", "#cc79a7", "#56b4e9", "#d55e00", "#000000", "#f0e442", "#7f3c8d",
    "#8c564b", "#3969ac", "#e73f74",
];

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The document's start: its size, a white ground and the title.
fn open(s: &mut String, width: f64, height: f64, title: &str) {
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="{FONT}"><rect width="100%" height="100%" fill="#ffffff"/>"##
    );
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="28" font-size="18" font-weight="bold" text-anchor="middle">{}</text>"#,
        width / 2.0,
        esc(title)
    );
}

/// The caption under the chart, and the document's end.
fn close(s: &mut String, height: f64, caption: &str) {
    let _ = write!(
        s,
        r##"<text x="10" y="{:.1}" font-size="12" fill="#444">{}</text></svg>"##,
        height - 10.0,
        esc(caption)
    );
    s.push('\n');
}

/// One series of a [`RateChart`]: at each level, a rate and its interval.
#[derive(Debug, Clone, PartialEq)]
pub struct RateSeries {
    pub label: String,
    /// (level, rate, low, high)
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// Rates in [0, 1] against a level (noise, say), each with interval bars.
#[derive(Debug, Clone, PartialEq)]
pub struct RateChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<RateSeries>,
    pub caption: String,
}

/// A box: whiskers at p5 and p95, the box from p25 to p75, a line at the median.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxRow {
    pub label: String,
    /// p5, p25, p50, p75, p95
    pub q: [f64; 5],
    pub n: usize,
}

/// Distributions as horizontal box plots, one row each.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxChart {
    pub title: String,
    pub x_label: String,
    pub rows: Vec<BoxRow>,
    pub caption: String,
}

fn nice_step(span: f64, ticks: f64) -> f64 {
    let raw = (span / ticks).max(1e-12);
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag)
}

fn fmt(v: f64, step: f64) -> String {
    let digits = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    let s = format!("{v:.digits$}");
    if s.starts_with('-') && s.trim_start_matches(['-', '0', '.']).is_empty() {
        s[1..].to_string()
    } else {
        s
    }
}

impl RateChart {
    pub fn to_svg(&self) -> String {
        let (left, top, w, h): (f64, f64, f64, f64) = (70.0, 50.0, 720.0, 420.0);
        let legend_w = 260.0;
        let width = left + w + 30.0 + legend_w;
        let height = (top + h + 60.0).max(top + 20.0 * self.series.len() as f64 + 40.0) + 24.0;
        let xs: Vec<f64> = self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)).collect();
        let (xmin, xmax) = (
            xs.iter().cloned().fold(f64::INFINITY, f64::min),
            xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        );
        let (xmin, xmax) = if xmin.is_finite() && xmax > xmin {
            (xmin, xmax)
        } else if xmin.is_finite() && xmin > 0.0 {
            // One level: in the middle, from 0.
            (0.0, 2.0 * xmin)
        } else {
            (0.0, 1.0)
        };
        let pad = (xmax - xmin) * 0.06;
        let (x0, x1) = (xmin - pad, xmax + pad);
        let px = |x: f64| left + (x - x0) / (x1 - x0) * w;
        let py = |y: f64| top + (1.0 - y) * h;
        let mut s = String::new();
        open(&mut s, width, height, &self.title);
        for k in 0..=10 {
            let y = k as f64 / 10.0;
            let _ = write!(
                s,
                r##"<path d="M{left} {:.1}h{w}" stroke="#e0e0e0"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{}</text>"##,
                py(y),
                left - 6.0,
                py(y) + 4.0,
                fmt(y, 0.1)
            );
        }
        let step = nice_step(xmax - xmin, 6.0);
        let mut v = (x0 / step).ceil() * step;
        while v <= x1 + 1e-9 {
            let _ = write!(
                s,
                r##"<path d="M{:.1} {}v5" stroke="#222"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle">{}</text>"##,
                px(v),
                top + h,
                px(v),
                top + h + 18.0,
                fmt(v, step)
            );
            v += step;
        }
        let _ =
            write!(s, r##"<rect x="{left}" y="{top}" width="{w}" height="{h}" fill="none" stroke="#222"/>"##);
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
            left + w / 2.0,
            top + h + 40.0,
            esc(&self.x_label)
        );
        let _ = write!(
            s,
            r#"<text x="20" y="{:.1}" font-size="12" text-anchor="middle" transform="rotate(-90 20 {:.1})">{}</text>"#,
            top + h / 2.0,
            top + h / 2.0,
            esc(&self.y_label)
        );
        let n = self.series.len().max(1) as f64;
        // Series side by side at each level, so that their bars do not hide each other: 6 px
        // apart at most, the outermost within the padding beside the levels (inside the plot),
        // and each level's within two thirds of the gap to the next.
        let mut levels: Vec<f64> = xs.clone();
        levels.sort_by(f64::total_cmp);
        levels.dedup();
        let gap = levels.windows(2).map(|p| px(p[1]) - px(p[0])).fold(f64::INFINITY, f64::min);
        let spread = (2.0 * (px(xmin) - left)).min(gap * 2.0 / 3.0);
        let apart = if n > 1.0 { (w / 200.0).min(6.0).min(spread / (n - 1.0)) } else { 0.0 };
        for (i, series) in self.series.iter().enumerate() {
            let c = COLOURS[i % COLOURS.len()];
            let dodge = (i as f64 - (n - 1.0) / 2.0) * apart;
            let pts: Vec<String> =
                series.points.iter().map(|p| format!("{:.1},{:.1}", px(p.0) + dodge, py(p.1))).collect();
            let _ = write!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="1.6"/>"#,
                pts.join(" ")
            );
            for &(x, y, lo, hi) in &series.points {
                let xx = px(x) + dodge;
                let _ = write!(
                    s,
                    r#"<path d="M{xx:.1} {:.1}V{:.1}M{:.1} {:.1}h6M{:.1} {:.1}h6" stroke="{c}" stroke-width="1.2"/><circle cx="{xx:.1}" cy="{:.1}" r="3" fill="{c}"/>"#,
                    py(lo),
                    py(hi),
                    xx - 3.0,
                    py(lo),
                    xx - 3.0,
                    py(hi),
                    py(y)
                );
            }
            let ly = top + 10.0 + 20.0 * i as f64;
            let lx = left + w + 30.0;
            let _ = write!(
                s,
                r#"<path d="M{lx} {ly:.1}h22" stroke="{c}" stroke-width="2"/><circle cx="{:.1}" cy="{ly:.1}" r="3" fill="{c}"/><text x="{:.1}" y="{:.1}" font-size="12">{}</text>"#,
                lx + 11.0,
                lx + 30.0,
                ly + 4.0,
                esc(&series.label)
            );
        }
        close(&mut s, height, &self.caption);
        s
    }

    pub fn to_png(&self) -> crate::error::Result<Vec<u8>> {
        render_png(&self.to_svg())
    }
}

impl BoxChart {
    pub fn to_svg(&self) -> String {
        let label_w =
            self.rows.iter().map(|r| r.label.chars().count()).max().unwrap_or(4) as f64 * 7.2 + 20.0;
        let (left, top, w, row_h) = (label_w, 50.0, 640.0, 18.0);
        let h = row_h * self.rows.len().max(1) as f64;
        let width = left + w + 40.0;
        let height = top + h + 70.0;
        let hi = self.rows.iter().map(|r| r.q[4]).fold(0.0, f64::max).max(1e-9);
        let step = nice_step(hi, 8.0);
        let x1 = (hi / step).ceil() * step;
        let px = |x: f64| left + x / x1 * w;
        let mut s = String::new();
        open(&mut s, width, height, &self.title);
        let mut v = 0.0;
        while v <= x1 + 1e-9 {
            let _ = write!(
                s,
                r##"<path d="M{:.1} {top}v{h}" stroke="#e8e8e8"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle">{}</text>"##,
                px(v),
                px(v),
                top + h + 16.0,
                fmt(v, step)
            );
            v += step;
        }
        for (i, r) in self.rows.iter().enumerate() {
            let y = top + row_h * i as f64 + row_h / 2.0;
            let [p5, p25, p50, p75, p95] = r.q;
            let _ = write!(
                s,
                r##"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{}</text>"##,
                left - 8.0,
                y + 4.0,
                esc(&r.label)
            );
            if r.n == 0 {
                continue;
            }
            let _ = write!(
                s,
                r##"<path d="M{:.1} {y:.1}H{:.1}M{:.1} {y:.1}H{:.1}M{:.1} {:.1}v8M{:.1} {:.1}v8" stroke="#555"/><rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#9ecae1" stroke="#08519c"/><path d="M{:.1} {:.1}v{:.1}" stroke="#08306b" stroke-width="2"/>"##,
                px(p5),
                px(p25),
                px(p75),
                px(p95),
                px(p5),
                y - 4.0,
                px(p95),
                y - 4.0,
                px(p25),
                y - 6.0,
                (px(p75) - px(p25)).max(0.5),
                12.0,
                px(p50),
                y - 6.0,
                12.0
            );
        }
        let _ =
            write!(s, r##"<rect x="{left}" y="{top}" width="{w}" height="{h}" fill="none" stroke="#222"/>"##);
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
            left + w / 2.0,
            top + h + 36.0,
            esc(&self.x_label)
        );
        close(&mut s, height, &self.caption);
        s
    }

    pub fn to_png(&self) -> crate::error::Result<Vec<u8>> {
        render_png(&self.to_svg())
    }
}
