//! Plain-SVG charts for the reports: line charts (error over time, error vs occlusion, PCK
//! curves) and horizontal bar charts (runtime). No fonts, scripts or external references, so
//! the same text renders inline in HTML, as a file beside report.md, and in a headless browser.

use std::fmt::Write as _;

/// Series colours (colour-blind-safe Okabe-Ito order, then greys).
const PALETTE: [&str; 10] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000",
    "#777777", "#AAAAAA",
];

/// Escapes text for XML.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One line of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Points (x, y); non-finite points are skipped (the line breaks there).
    pub points: Vec<(f64, f64)>,
    /// Drawn dashed (reference baselines, floors).
    pub dashed: bool,
    /// A confidence band: `(lo, hi)` per point, drawn shaded (empty: no band).
    pub band: Vec<(f64, f64)>,
}

/// A line chart.
#[derive(Clone, Debug, PartialEq)]
pub struct LineChart {
    /// Title above the plot.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Start the y axis at zero.
    pub y_from_zero: bool,
    /// Draw point markers.
    pub markers: bool,
}

/// "Nice" tick positions covering [lo, hi] (about 5 of them).
pub fn nice_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).abs().max(1e-12);
    let raw = span / 5.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step).floor() * step;
    (0..=12)
        .map(|i| first + i as f64 * step)
        .take_while(|t| *t <= hi + step * 0.5)
        .collect()
}

/// A tick label with as few decimals as the step needs.
fn tick_label(value: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    format!("{value:.decimals$}")
}

const WIDTH: f64 = 780.0;
const HEIGHT: f64 = 320.0;
const LEFT: f64 = 64.0;
const RIGHT: f64 = 260.0;
const TOP: f64 = 30.0;
const BOTTOM: f64 = 44.0;

impl LineChart {
    /// The chart as an `<svg>` element.
    pub fn to_svg(&self) -> String {
        let finite: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| {
                let band = s
                    .points
                    .iter()
                    .zip(&s.band)
                    .flat_map(|((x, _), (lo, hi))| [(*x, *lo), (*x, *hi)]);
                s.points.iter().copied().chain(band)
            })
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        let mut svg = open_svg(&self.title);
        if finite.is_empty() {
            let _ = write!(
                svg,
                r#"<text x="{}" y="{}" text-anchor="middle">no data</text>"#,
                WIDTH / 2.0,
                HEIGHT / 2.0
            );
            svg.push_str("</svg>");
            return svg;
        }
        let (mut x0, mut x1) = min_max(finite.iter().map(|p| p.0));
        let (mut y0, mut y1) = min_max(finite.iter().map(|p| p.1));
        if self.y_from_zero {
            y0 = y0.min(0.0);
        }
        widen(&mut x0, &mut x1);
        widen(&mut y0, &mut y1);
        let x_ticks = nice_ticks(x0, x1);
        let y_ticks = nice_ticks(y0, y1);
        let (x0, x1) = (
            x_ticks[0].min(x0),
            x_ticks.last().copied().unwrap_or(x1).max(x1),
        );
        let (y0, y1) = (
            y_ticks[0].min(y0),
            y_ticks.last().copied().unwrap_or(y1).max(y1),
        );
        let plot_w = WIDTH - LEFT - RIGHT;
        let plot_h = HEIGHT - TOP - BOTTOM;
        let sx = |x: f64| LEFT + (x - x0) / (x1 - x0) * plot_w;
        let sy = |y: f64| TOP + plot_h - (y - y0) / (y1 - y0) * plot_h;
        axes(&mut svg, &x_ticks, &y_ticks, &sx, &sy, x0, x1, y0, y1);
        axis_labels(&mut svg, &self.x_label, &self.y_label);
        for (i, s) in self.series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let dash = if s.dashed {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            };
            draw_band(&mut svg, s, colour, &sx, &sy);
            for run in finite_runs(&s.points) {
                let path: Vec<String> = run
                    .iter()
                    .map(|(x, y)| format!("{:.1},{:.1}", sx(*x), sy(*y)))
                    .collect();
                let _ = write!(
                    svg,
                    r#"<polyline fill="none" stroke="{colour}" stroke-width="1.8"{dash} points="{}"/>"#,
                    path.join(" ")
                );
                if self.markers {
                    for (x, y) in run {
                        let _ = write!(
                            svg,
                            r#"<circle cx="{:.1}" cy="{:.1}" r="2.5" fill="{colour}"/>"#,
                            sx(*x),
                            sy(*y)
                        );
                    }
                }
            }
            legend_entry(&mut svg, i, &s.name, colour, s.dashed);
        }
        svg.push_str("</svg>");
        svg
    }
}

impl LineChart {
    /// Distinct finite x values over all series: a chart with fewer than 2 carries no curve.
    pub fn distinct_x(&self) -> usize {
        let mut xs: Vec<f64> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|p| p.0)
            .collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        xs.len()
    }

    /// The plotted data as CSV: `series,x,y,lo,hi` (lo and hi empty without a band).
    pub fn to_csv(&self) -> String {
        let mut csv = String::from("series,x,y,lo,hi\n");
        for s in &self.series {
            for (i, (x, y)) in s.points.iter().enumerate() {
                let (lo, hi) = s
                    .band
                    .get(i)
                    .map_or((String::new(), String::new()), |(l, h)| (num(*l), num(*h)));
                let _ = writeln!(
                    csv,
                    "{},{},{},{lo},{hi}",
                    csv_field(&s.name),
                    num(*x),
                    num(*y)
                );
            }
        }
        csv
    }
}

/// A number for CSV: empty when not finite.
pub fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

/// A CSV field, quoted when it holds a comma, quote or newline.
pub fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The shaded band of a series (one polygon per run of finite points).
fn draw_band(
    svg: &mut String,
    s: &Series,
    colour: &str,
    sx: &dyn Fn(f64) -> f64,
    sy: &dyn Fn(f64) -> f64,
) {
    let points: Vec<(f64, f64, f64)> = s
        .points
        .iter()
        .zip(&s.band)
        .map(|((x, _), (lo, hi))| (*x, *lo, *hi))
        .collect();
    for run in points
        .split(|(x, lo, hi)| !(x.is_finite() && lo.is_finite() && hi.is_finite()))
        .filter(|r| r.len() > 1)
    {
        let upper = run.iter().map(|(x, _, hi)| (*x, *hi));
        let lower = run.iter().rev().map(|(x, lo, _)| (*x, *lo));
        let path: Vec<String> = upper
            .chain(lower)
            .map(|(x, y)| format!("{:.1},{:.1}", sx(x), sy(y)))
            .collect();
        let _ = write!(
            svg,
            r#"<polygon fill="{colour}" fill-opacity="0.18" stroke="none" points="{}"/>"#,
            path.join(" ")
        );
    }
}

/// One bar of a bar chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Bar {
    /// Label left of the bar.
    pub label: String,
    /// Bar length.
    pub value: f64,
    /// An upper whisker (e.g. the 95th percentile).
    pub whisker: Option<f64>,
    /// Drawn hatched-light (reference baselines).
    pub reference: bool,
}

/// A horizontal bar chart.
#[derive(Clone, Debug, PartialEq)]
pub struct BarChart {
    /// Title.
    pub title: String,
    /// Axis label (with unit).
    pub value_label: String,
    /// Bars, top to bottom.
    pub bars: Vec<Bar>,
}

impl BarChart {
    /// The chart as an `<svg>` element.
    pub fn to_svg(&self) -> String {
        let row = 22.0;
        let label_w = 230.0;
        let height = TOP + BOTTOM + row * self.bars.len().max(1) as f64;
        let mut svg = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif" font-size="11"><title>{t}</title><text x="{cx}" y="18" text-anchor="middle" font-size="13">{t}</text>"#,
            t = escape(&self.title),
            cx = WIDTH / 2.0
        );
        let max = self
            .bars
            .iter()
            .map(|b| b.whisker.unwrap_or(b.value).max(b.value))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let ticks = nice_ticks(0.0, if max > 0.0 { max } else { 1.0 });
        let top = ticks.last().copied().unwrap_or(1.0).max(max);
        let plot_w = WIDTH - label_w - 30.0;
        let sx = |v: f64| label_w + v / top * plot_w;
        let step = if ticks.len() > 1 {
            ticks[1] - ticks[0]
        } else {
            1.0
        };
        let bottom = TOP + row * self.bars.len().max(1) as f64;
        for t in &ticks {
            let _ = write!(
                svg,
                r##"<line x1="{x:.1}" y1="{TOP}" x2="{x:.1}" y2="{bottom}" stroke="#ddd"/><text x="{x:.1}" y="{ty}" text-anchor="middle">{l}</text>"##,
                x = sx(*t),
                ty = bottom + 14.0,
                l = tick_label(*t, step)
            );
        }
        let _ = write!(
            svg,
            r#"<text x="{x}" y="{y}" text-anchor="middle">{l}</text>"#,
            x = label_w + plot_w / 2.0,
            y = bottom + 32.0,
            l = escape(&self.value_label)
        );
        for (i, b) in self.bars.iter().enumerate() {
            let y = TOP + row * i as f64;
            let colour = if b.reference { "#AAAAAA" } else { PALETTE[0] };
            let value = if b.value.is_finite() {
                b.value.max(0.0)
            } else {
                0.0
            };
            let _ = write!(
                svg,
                r#"<text x="{lx}" y="{ty:.1}" text-anchor="end">{label}</text><rect x="{label_w}" y="{ry:.1}" width="{w:.1}" height="{h:.1}" fill="{colour}"/>"#,
                lx = label_w - 6.0,
                ty = y + row * 0.65,
                label = escape(&b.label),
                ry = y + 3.0,
                w = sx(value) - label_w,
                h = row - 6.0
            );
            if let Some(w) = b.whisker.filter(|w| w.is_finite()) {
                let _ = write!(
                    svg,
                    r##"<line x1="{x1:.1}" y1="{yy:.1}" x2="{x2:.1}" y2="{yy:.1}" stroke="#333"/><line x1="{x2:.1}" y1="{ya:.1}" x2="{x2:.1}" y2="{yb:.1}" stroke="#333"/>"##,
                    x1 = sx(value),
                    x2 = sx(w),
                    yy = y + row / 2.0,
                    ya = y + 6.0,
                    yb = y + row - 6.0
                );
            }
        }
        svg.push_str("</svg>");
        svg
    }
}

impl BarChart {
    /// The plotted data as CSV: `label,value,whisker`.
    pub fn to_csv(&self) -> String {
        let mut csv = String::from("label,value,whisker\n");
        for b in &self.bars {
            let _ = writeln!(
                csv,
                "{},{},{}",
                csv_field(&b.label),
                num(b.value),
                b.whisker.map_or_else(String::new, num)
            );
        }
        csv
    }
}

/// One estimate with its interval on a row of an [`IntervalChart`] panel.
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalPoint {
    /// Row (index into the panel's rows).
    pub row: usize,
    /// Series (index into the chart's series).
    pub series: usize,
    /// Estimate.
    pub estimate: f64,
    /// Lower end of the interval.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// A panel of an [`IntervalChart`]: rows that share one axis (one unit).
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalPanel {
    /// Heading of the panel.
    pub title: String,
    /// Axis label (with unit).
    pub value_label: String,
    /// Row labels, top to bottom.
    pub rows: Vec<String>,
    /// The estimates.
    pub points: Vec<IntervalPoint>,
}

/// A dot-and-whisker chart in stacked panels: every series a colour, reference series drawn
/// as shaded bands across the row (lo to hi, a line at the estimate); an axis spanning more
/// than a factor 20 is logarithmic.
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalChart {
    /// Title.
    pub title: String,
    /// Series names and whether each is a reference (drawn as a band).
    pub series: Vec<(String, bool)>,
    /// Panels, top to bottom.
    pub panels: Vec<IntervalPanel>,
}

const LABEL_W: f64 = 210.0;
const LEGEND_W: f64 = 200.0;

impl IntervalChart {
    fn row_height(&self) -> f64 {
        let dots = self.series.iter().filter(|s| !s.1).count().max(1);
        (8.0 + 4.0 * dots as f64).max(18.0)
    }

    /// The chart as an `<svg>` element.
    pub fn to_svg(&self) -> String {
        let row_h = self.row_height();
        let panel_heights: Vec<f64> = self
            .panels
            .iter()
            .map(|p| 28.0 + row_h * p.rows.len().max(1) as f64 + 36.0)
            .collect();
        let legend_h = 16.0 * self.series.len() as f64 + 16.0;
        let height = (TOP + panel_heights.iter().sum::<f64>()).max(TOP + legend_h);
        let mut svg = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif" font-size="11"><title>{t}</title><text x="{cx}" y="18" text-anchor="middle" font-size="13">{t}</text>"#,
            t = escape(&self.title),
            cx = WIDTH / 2.0
        );
        let mut top = TOP;
        for (panel, h) in self.panels.iter().zip(&panel_heights) {
            self.panel(&mut svg, panel, top, row_h);
            top += h;
        }
        let x = WIDTH - LEGEND_W + 10.0;
        for (i, (name, reference)) in self.series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let y = TOP + 12.0 + 16.0 * i as f64;
            let mark = if *reference {
                format!(
                    r#"<rect x="{x}" y="{:.1}" width="18" height="10" fill="{colour}" fill-opacity="0.25"/>"#,
                    y - 5.0
                )
            } else {
                format!(
                    r#"<circle cx="{:.1}" cy="{y:.1}" r="3" fill="{colour}"/>"#,
                    x + 9.0
                )
            };
            let _ = write!(
                svg,
                r#"{mark}<text x="{:.1}" y="{:.1}">{}</text>"#,
                x + 24.0,
                y + 4.0,
                escape(name)
            );
        }
        svg.push_str("</svg>");
        svg
    }

    fn panel(&self, svg: &mut String, panel: &IntervalPanel, top: f64, row_h: f64) {
        let left = LABEL_W;
        let right = WIDTH - LEGEND_W - 10.0;
        let plot_top = top + 24.0;
        let plot_bottom = plot_top + row_h * panel.rows.len().max(1) as f64;
        let _ = write!(
            svg,
            r#"<text x="8" y="{:.1}" font-size="12" font-weight="bold">{}</text>"#,
            top + 16.0,
            escape(&panel.title)
        );
        let values = panel
            .points
            .iter()
            .flat_map(|p| [p.lo, p.hi, p.estimate])
            .filter(|v| v.is_finite());
        let (lo, hi) = min_max(values);
        let scale = Scale::new(lo, hi);
        let sx = |v: f64| left + scale.fraction(v) * (right - left);
        for (t, label) in scale.ticks() {
            let _ = write!(
                svg,
                r##"<line x1="{x:.1}" y1="{plot_top:.1}" x2="{x:.1}" y2="{plot_bottom:.1}" stroke="#e4e4e4"/><text x="{x:.1}" y="{ty:.1}" text-anchor="middle">{label}</text>"##,
                x = sx(t),
                ty = plot_bottom + 14.0
            );
        }
        let _ = write!(
            svg,
            r##"<rect x="{left}" y="{plot_top:.1}" width="{w:.1}" height="{h:.1}" fill="none" stroke="#444"/><text x="{cx:.1}" y="{ly:.1}" text-anchor="middle">{l}</text>"##,
            w = right - left,
            h = plot_bottom - plot_top,
            cx = (left + right) / 2.0,
            ly = plot_bottom + 30.0,
            l = escape(&format!("{}{}", panel.value_label, scale.note()))
        );
        for (r, label) in panel.rows.iter().enumerate() {
            let _ = write!(
                svg,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
                left - 6.0,
                plot_top + row_h * (r as f64 + 0.5) + 4.0,
                escape(label)
            );
        }
        let dots: Vec<usize> = (0..self.series.len())
            .filter(|i| !self.series[*i].1)
            .collect();
        for p in panel.points.iter().filter(|p| p.estimate.is_finite()) {
            let colour = PALETTE[p.series % PALETTE.len()];
            let row_top = plot_top + row_h * p.row as f64;
            let (lo, hi) = (sx(p.lo.min(p.estimate)), sx(p.hi.max(p.estimate)));
            if self.series.get(p.series).is_some_and(|s| s.1) {
                let _ = write!(
                    svg,
                    r#"<rect x="{lo:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}" fill="{colour}" fill-opacity="0.2"/><line x1="{e:.1}" y1="{y:.1}" x2="{e:.1}" y2="{y2:.1}" stroke="{colour}" stroke-dasharray="3 2"/>"#,
                    y = row_top + 1.0,
                    w = (hi - lo).max(1.0),
                    h = row_h - 2.0,
                    e = sx(p.estimate),
                    y2 = row_top + row_h - 1.0
                );
                continue;
            }
            let slot = dots.iter().position(|d| *d == p.series).unwrap_or(0);
            let y = row_top + 6.0 + 4.0 * slot as f64;
            let _ = write!(
                svg,
                r#"<line x1="{lo:.1}" y1="{y:.1}" x2="{hi:.1}" y2="{y:.1}" stroke="{colour}" stroke-width="1.5"/><circle cx="{e:.1}" cy="{y:.1}" r="2.5" fill="{colour}"/>"#,
                e = sx(p.estimate)
            );
        }
    }

    /// The plotted data as CSV: `panel,row,series,reference,estimate,lo,hi`.
    pub fn to_csv(&self) -> String {
        let mut csv = String::from("panel,row,series,reference,estimate,lo,hi\n");
        for panel in &self.panels {
            for p in &panel.points {
                let (name, reference) = self
                    .series
                    .get(p.series)
                    .map_or(("", false), |(n, r)| (n.as_str(), *r));
                let _ = writeln!(
                    csv,
                    "{},{},{},{},{},{},{}",
                    csv_field(&panel.title),
                    csv_field(panel.rows.get(p.row).map_or("", String::as_str)),
                    csv_field(name),
                    u8::from(reference),
                    num(p.estimate),
                    num(p.lo),
                    num(p.hi)
                );
            }
        }
        csv
    }
}

/// A value axis from zero (linear) or, when the values span more than a factor 20 and are
/// positive, logarithmic.
#[derive(Clone, Copy, Debug)]
struct Scale {
    lo: f64,
    hi: f64,
    log: bool,
}

impl Scale {
    fn new(lo: f64, hi: f64) -> Self {
        if !(lo.is_finite() && hi.is_finite()) {
            return Scale {
                lo: 0.0,
                hi: 1.0,
                log: false,
            };
        }
        if lo > 0.0 && hi / lo > 20.0 {
            return Scale {
                lo: 10f64.powf(lo.log10().floor()),
                hi: 10f64.powf(hi.log10().ceil()),
                log: true,
            };
        }
        let (mut a, mut b) = (lo.min(0.0), hi);
        widen(&mut a, &mut b);
        let ticks = nice_ticks(a, b);
        Scale {
            lo: ticks[0].min(a),
            hi: ticks.last().copied().unwrap_or(b).max(b),
            log: false,
        }
    }

    fn fraction(&self, v: f64) -> f64 {
        let f = if self.log {
            (v.max(self.lo).log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        f.clamp(0.0, 1.0)
    }

    fn ticks(&self) -> Vec<(f64, String)> {
        if !self.log {
            let ticks = nice_ticks(self.lo, self.hi);
            let step = if ticks.len() > 1 {
                ticks[1] - ticks[0]
            } else {
                1.0
            };
            return ticks
                .into_iter()
                .filter(|t| *t <= self.hi + 1e-9)
                .map(|t| (t, tick_label(t, step)))
                .collect();
        }
        let (first, last) = (
            self.lo.log10().round() as i32,
            self.hi.log10().round() as i32,
        );
        (first..=last)
            .map(|e| {
                let v = 10f64.powi(e);
                (v, tick_label(v, v))
            })
            .collect()
    }

    fn note(&self) -> &'static str {
        if self.log { ", log scale" } else { "" }
    }
}

fn open_svg(title: &str) -> String {
    format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" font-family="sans-serif" font-size="11"><title>{t}</title><text x="{cx}" y="18" text-anchor="middle" font-size="13">{t}</text>"#,
        t = escape(title),
        cx = (WIDTH - RIGHT + LEFT) / 2.0
    )
}

fn min_max(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    })
}

/// Gives a degenerate range some width.
fn widen(lo: &mut f64, hi: &mut f64) {
    if *hi - *lo < 1e-12 {
        let pad = if lo.abs() > 0.0 { lo.abs() * 0.1 } else { 1.0 };
        *lo -= pad;
        *hi += pad;
    }
}

/// Maximal runs of consecutive finite points.
fn finite_runs(points: &[(f64, f64)]) -> Vec<&[(f64, f64)]> {
    points
        .split(|(x, y)| !(x.is_finite() && y.is_finite()))
        .filter(|r| !r.is_empty())
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn axes(
    svg: &mut String,
    x_ticks: &[f64],
    y_ticks: &[f64],
    sx: &dyn Fn(f64) -> f64,
    sy: &dyn Fn(f64) -> f64,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
) {
    let x_step = if x_ticks.len() > 1 {
        x_ticks[1] - x_ticks[0]
    } else {
        1.0
    };
    let y_step = if y_ticks.len() > 1 {
        y_ticks[1] - y_ticks[0]
    } else {
        1.0
    };
    for t in x_ticks
        .iter()
        .filter(|t| **t >= x0 - 1e-9 && **t <= x1 + 1e-9)
    {
        let _ = write!(
            svg,
            r##"<line x1="{x:.1}" y1="{a:.1}" x2="{x:.1}" y2="{b:.1}" stroke="#e4e4e4"/><text x="{x:.1}" y="{ty:.1}" text-anchor="middle">{l}</text>"##,
            x = sx(*t),
            a = sy(y0),
            b = sy(y1),
            ty = sy(y0) + 14.0,
            l = tick_label(*t, x_step)
        );
    }
    for t in y_ticks
        .iter()
        .filter(|t| **t >= y0 - 1e-9 && **t <= y1 + 1e-9)
    {
        let _ = write!(
            svg,
            r##"<line x1="{a:.1}" y1="{y:.1}" x2="{b:.1}" y2="{y:.1}" stroke="#e4e4e4"/><text x="{tx:.1}" y="{ty:.1}" text-anchor="end">{l}</text>"##,
            a = sx(x0),
            b = sx(x1),
            y = sy(*t),
            tx = sx(x0) - 5.0,
            ty = sy(*t) + 4.0,
            l = tick_label(*t, y_step)
        );
    }
    let _ = write!(
        svg,
        r##"<rect x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{h:.1}" fill="none" stroke="#444"/>"##,
        x = sx(x0),
        y = sy(y1),
        w = sx(x1) - sx(x0),
        h = sy(y0) - sy(y1)
    );
}

fn axis_labels(svg: &mut String, x_label: &str, y_label: &str) {
    let plot_w = WIDTH - LEFT - RIGHT;
    let _ = write!(
        svg,
        r#"<text x="{x:.1}" y="{y:.1}" text-anchor="middle">{l}</text><text x="14" y="{cy:.1}" text-anchor="middle" transform="rotate(-90 14 {cy:.1})">{yl}</text>"#,
        x = LEFT + plot_w / 2.0,
        y = HEIGHT - 8.0,
        l = escape(x_label),
        cy = TOP + (HEIGHT - TOP - BOTTOM) / 2.0,
        yl = escape(y_label)
    );
}

fn legend_entry(svg: &mut String, index: usize, name: &str, colour: &str, dashed: bool) {
    let x = WIDTH - RIGHT + 12.0;
    let y = TOP + 8.0 + 16.0 * index as f64;
    let dash = if dashed {
        r#" stroke-dasharray="6 4""#
    } else {
        ""
    };
    let _ = write!(
        svg,
        r#"<line x1="{x}" y1="{y}" x2="{x2}" y2="{y}" stroke="{colour}" stroke-width="2"{dash}/><text x="{tx}" y="{ty}">{n}</text>"#,
        x2 = x + 22.0,
        tx = x + 28.0,
        ty = y + 4.0,
        n = escape(name)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let t = nice_ticks(0.0, 9.3);
        assert_eq!(t.first(), Some(&0.0));
        assert!(t.last().copied().unwrap_or(0.0) >= 9.3);
        assert!(t.windows(2).all(|w| ((w[1] - w[0]) - 2.0).abs() < 1e-9));
    }

    #[test]
    fn charts_are_well_formed_and_escape_text() {
        let chart = LineChart {
            title: "a < b & c".into(),
            x_label: "t (s)".into(),
            y_label: "err (cm)".into(),
            series: vec![Series {
                name: "x".into(),
                points: vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0), (3.0, 2.0)],
                dashed: true,
                band: Vec::new(),
            }],
            y_from_zero: true,
            markers: true,
        };
        let svg = chart.to_svg();
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        assert!(svg.contains("a &lt; b &amp; c"));
        // the NaN splits the line in two
        assert_eq!(svg.matches("<polyline").count(), 2);
        let bars = BarChart {
            title: "runtime".into(),
            value_label: "ms".into(),
            bars: vec![Bar {
                label: "oracle".into(),
                value: 2.0,
                whisker: Some(3.0),
                reference: true,
            }],
        };
        assert!(bars.to_svg().contains("<rect"));
    }
}
