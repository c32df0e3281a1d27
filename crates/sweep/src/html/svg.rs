//! Inline SVG charts for the study report: a map of cells, a line, points. Each takes its data
//! in axis units and returns a self-contained `<svg>` element (no script, no external file).

use std::fmt::Write;

/// The plot area of every chart, px.
const W: f64 = 640.0;
const H: f64 = 360.0;
/// Margins: left, right, top, bottom.
const ML: f64 = 70.0;
const MR: f64 = 20.0;
const MT: f64 = 16.0;
const MB: f64 = 46.0;

/// Escapes `s` for HTML text and attribute values.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A linear axis from `lo` to `hi` (widened when they are equal).
#[derive(Clone, Copy)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
}

impl Axis {
    /// The axis spanning `values` (finite ones), padded by `pad` of the span each side.
    pub fn over(values: impl IntoIterator<Item = f64>, pad: f64) -> Axis {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.into_iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !lo.is_finite() {
            return Axis { lo: 0.0, hi: 1.0 };
        }
        let d = if hi > lo { (hi - lo) * pad } else { lo.abs().max(1.0) * 0.05 };
        Axis { lo: lo - d, hi: hi + d }
    }
    fn frac(&self, v: f64) -> f64 {
        (v - self.lo) / (self.hi - self.lo)
    }
}

/// A chart: two axes and the shapes drawn in it so far.
pub struct Chart {
    x: Axis,
    y: Axis,
    body: String,
    label: String,
    /// Whether the y axis has tick labels (not for a map of one row).
    pub y_ticks: bool,
}

impl Chart {
    /// A chart titled (for screen readers) `label`.
    pub fn new(x: Axis, y: Axis, label: &str) -> Chart {
        Chart { x, y, body: String::new(), label: label.to_string(), y_ticks: true }
    }
    fn px(&self, x: f64) -> f64 {
        ML + self.x.frac(x) * (W - ML - MR)
    }
    fn py(&self, y: f64) -> f64 {
        H - MB - self.y.frac(y) * (H - MT - MB)
    }
    /// A rectangle from (x0, y0) to (x1, y1) in axis units, filled, with a tooltip.
    pub fn rect(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), fill: &str, tip: &str) {
        let (a, b) = (self.px(x0.min(x1)), self.px(x0.max(x1)));
        let (c, d) = (self.py(y0.max(y1)), self.py(y0.min(y1)));
        let _ = write!(
            self.body,
            r#"<rect x="{a:.2}" y="{c:.2}" width="{:.2}" height="{:.2}" fill="{fill}"><title>{}</title></rect>"#,
            (b - a).max(0.5),
            (d - c).max(0.5),
            esc(tip)
        );
    }
    /// A polyline through `pts`, in axis units.
    pub fn line(&mut self, pts: &[(f64, f64)], stroke: &str, width: f64) {
        if pts.is_empty() {
            return;
        }
        let p: Vec<String> = pts.iter().map(|&(x, y)| format!("{:.2},{:.2}", self.px(x), self.py(y))).collect();
        let _ = write!(
            self.body,
            r#"<polyline points="{}" fill="none" stroke="{stroke}" stroke-width="{width}"/>"#,
            p.join(" ")
        );
    }
    /// Points (circles of radius `r` px), in axis units.
    pub fn points(&mut self, pts: &[(f64, f64)], fill: &str, r: f64) {
        for &(x, y) in pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
            let _ =
                write!(self.body, r#"<circle cx="{:.2}" cy="{:.2}" r="{r}" fill="{fill}"/>"#, self.px(x), self.py(y));
        }
    }
    /// One point with a tooltip.
    pub fn point(&mut self, (x, y): (f64, f64), fill: &str, r: f64, tip: &str) {
        if x.is_finite() && y.is_finite() {
            let _ = write!(
                self.body,
                r#"<circle cx="{:.2}" cy="{:.2}" r="{r}" fill="{fill}"><title>{}</title></circle>"#,
                self.px(x),
                self.py(y),
                esc(tip)
            );
        }
    }
    /// The finished `<svg>`, with ticks and the axis titles `xt`, `yt`.
    pub fn finish(self, xt: &str, yt: &str) -> String {
        let mut s = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {H}" width="{W}" height="{H}" role="img" aria-label="{}">"#,
            esc(&self.label)
        );
        let _ = write!(
            s,
            r##"<rect x="{ML}" y="{MT}" width="{}" height="{}" fill="#fafafa" stroke="#888"/>"##,
            W - ML - MR,
            H - MT - MB
        );
        // The shapes clipped to the plot area, whatever their extent.
        let id = format!("c{:016x}", crate::id::fnv1a(self.body.as_bytes()) ^ crate::id::fnv1a(self.label.as_bytes()));
        let _ = write!(
            s,
            r#"<clipPath id="{id}"><rect x="{ML}" y="{MT}" width="{}" height="{}"/></clipPath><g clip-path="url(#{id})">{}</g>"#,
            W - ML - MR,
            H - MT - MB,
            self.body
        );
        let (sx, sy) = ((self.x.hi - self.x.lo) / 4.0, (self.y.hi - self.y.lo) / 4.0);
        for i in 0..=4 {
            let f = f64::from(i) / 4.0;
            let (xv, yv) = (self.x.lo + f * (self.x.hi - self.x.lo), self.y.lo + f * (self.y.hi - self.y.lo));
            let (px, py) = (self.px(xv), self.py(yv));
            let _ = write!(
                s,
                r##"<line x1="{px:.1}" y1="{}" x2="{px:.1}" y2="{}" stroke="#888"/><text x="{px:.1}" y="{}" font-size="11" text-anchor="middle">{}</text>"##,
                H - MB,
                H - MB + 4.0,
                H - MB + 16.0,
                tick(xv, sx)
            );
            if !self.y_ticks {
                continue;
            }
            let _ = write!(
                s,
                r##"<line x1="{}" y1="{py:.1}" x2="{ML}" y2="{py:.1}" stroke="#888"/><text x="{}" y="{:.1}" font-size="11" text-anchor="end">{}</text>"##,
                ML - 4.0,
                ML - 6.0,
                py + 4.0,
                tick(yv, sy)
            );
        }
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" font-size="13" text-anchor="middle">{}</text><text transform="translate(14 {}) rotate(-90)" font-size="13" text-anchor="middle">{}</text></svg>"#,
            (ML + W - MR) / 2.0,
            H - 8.0,
            esc(xt),
            (MT + H - MB) / 2.0,
            esc(yt)
        );
        s
    }
}

/// A tick label of `v` on ticks `step` apart: the digits that tell neighbouring ticks apart,
/// exponent form for very large or small values.
fn tick(v: f64, step: f64) -> String {
    let (a, step) = (v.abs(), step.abs().max(f64::MIN_POSITIVE));
    // Decimal places that resolve a tenth of a step.
    let places = (-(step / 10.0).log10().floor()).max(0.0) as usize;
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        let sig = ((a / step).log10().ceil().max(0.0) as usize).min(12);
        format!("{v:.sig$e}")
    } else if a < step * 1e-9 {
        "0".into()
    } else {
        let t = format!("{v:.places$}");
        if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.').to_string() } else { t }
    }
}

/// A value as a person reads it: shortest round-trip digits, exponent form below 1e-4 or from
/// 1e6.
pub fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e6).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

/// A colour for `f` in [0, 1] on a blue-to-yellow ramp (viridis' end points and middle).
pub fn ramp(f: f64) -> String {
    const STOPS: [(f64, f64, f64); 3] = [(68.0, 1.0, 84.0), (33.0, 145.0, 140.0), (253.0, 231.0, 37.0)];
    let f = f.clamp(0.0, 1.0) * 2.0;
    let (i, t) = if f >= 2.0 { (1, 1.0) } else { (f.floor() as usize, f - f.floor()) };
    let (a, b) = (STOPS[i], STOPS[(i + 1).min(2)]);
    let c = |x: f64, y: f64| (x + (y - x) * t).round() as u8;
    format!("#{:02x}{:02x}{:02x}", c(a.0, b.0), c(a.1, b.1), c(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chart_is_one_svg_element_with_its_shapes() {
        let mut c = Chart::new(Axis::over([0.0, 1.0], 0.0), Axis::over([5.0, 5.0], 0.0), "t<1>");
        c.rect((0.0, 4.9), (0.5, 5.1), "#fff", "a & b");
        c.line(&[(0.0, 5.0), (1.0, 5.0)], "red", 2.0);
        let s = c.finish("x", "y");
        assert!(s.starts_with("<svg") && s.ends_with("</svg>"));
        assert!(s.contains("<title>a &amp; b</title>") && s.contains("aria-label=\"t&lt;1&gt;\""));
        assert_eq!(s.matches("<polyline").count(), 1);
        assert_eq!((ramp(0.0), ramp(1.0)), ("#440154".to_string(), "#fde725".to_string()));
        assert_eq!((tick(0.25, 0.25), tick(2e-5, 1e-5), tick(0.0, 1.0)), ("0.25".into(), "2.0e-5".into(), "0".into()));
        // Ticks 0.0004 apart on h_d keep the digits that place them.
        assert_eq!((tick(0.00504, 0.0004), tick(0.005, 0.0004)), ("0.00504".into(), "0.005".into()));
        assert_eq!(tick(3.5e-6, 1e-6), "3.5e-6");
        assert_eq!((num(1e-300), num(0.25), num(2e6)), ("1e-300".into(), "0.25".into(), "2e6".into()));
        assert!(s.contains("<clipPath"), "the shapes are clipped to the plot");
    }
}
