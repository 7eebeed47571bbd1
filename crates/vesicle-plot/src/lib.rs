//! Figures: multi-panel line and scatter plots written as PNG and SVG (`plotters`), with the
//! data behind every panel as JSON beside them, so a figure can be looked at and checked.
//!
//! Text is drawn with the bundled DejaVu Sans (assets/fonts, free licence), so figures render
//! the same on every machine without a system font lookup.

use serde::Serialize;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Style {
    /// Solid line.
    Line,
    /// Dashed line.
    Dashed,
    /// Markers only.
    Points,
}

/// The marker drawn at every point of a series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Marker {
    /// Filled circle.
    Circle,
    /// Filled square.
    Square,
    /// Filled upward triangle.
    Triangle,
    /// Filled diamond.
    Diamond,
    /// Cross (two strokes).
    Cross,
}

/// One curve of a panel.
#[derive(Debug, Clone, Serialize)]
pub struct Series {
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Drawing style.
    pub style: Style,
    /// Palette index (`None`: the series' position in the panel).
    pub color: Option<usize>,
    /// Explicit colour `(r, g, b)`, overriding the palette (colour families per group).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rgb: Option<(u8, u8, u8)>,
    /// Marker at every point (`None`: lines plain, points as circles).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub marker: Option<Marker>,
    /// A horizontal band `(lo, hi)` through every point (e.g. the min-max of repeated
    /// timings), drawn as a whisker with end caps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x_band: Option<Vec<(f64, f64)>>,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            style: Style::Line,
            color: None,
            rgb: None,
            marker: None,
            x_band: None,
        }
    }
    /// Markers.
    pub fn points(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            style: Style::Points,
            color: None,
            rgb: None,
            marker: None,
            x_band: None,
        }
    }
    /// A dashed line.
    pub fn dashed(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            style: Style::Dashed,
            color: None,
            rgb: None,
            marker: None,
            x_band: None,
        }
    }
    /// Sets the palette index.
    pub fn color(mut self, index: usize) -> Self {
        self.color = Some(index);
        self
    }
    /// Sets an explicit colour.
    pub fn rgb(mut self, r: u8, g: u8, b: u8) -> Self {
        self.rgb = Some((r, g, b));
        self
    }
    /// Sets the marker.
    pub fn marker(mut self, m: Marker) -> Self {
        self.marker = Some(m);
        self
    }
    /// Sets a horizontal band per point (same length as `x`).
    pub fn x_band(mut self, band: Vec<(f64, f64)>) -> Self {
        self.x_band = Some(band);
        self
    }
}

/// One panel: axes, labels and curves.
#[derive(Debug, Clone, Serialize, Default)]
pub struct Panel {
    /// Panel title, e.g. `(a) theta vs t`.
    pub title: String,
    /// x-axis label with the paper's symbol and unit.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
    /// Fixed x range (`None`: from the data).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (`None`: from the data).
    pub y_range: Option<(f64, f64)>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Notes on the panel (why a point or curve is missing, what a colour means): always in
    /// the JSON; drawn in the plotting area only when the panel has no data to cover, so an
    /// empty panel says why it is empty.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

impl Panel {
    /// A panel with title and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }
    /// Adds a curve.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }
    /// Fixes the x range.
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }
    /// Fixes the y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }
    /// Adds a note (see [`Panel::notes`]).
    pub fn note(mut self, text: impl Into<String>) -> Self {
        self.notes.push(text.into());
        self
    }
    /// Whether any series has a point that can be drawn on the panel's axes.
    fn has_data(&self) -> bool {
        self.series.iter().any(|s| {
            s.x.iter().zip(&s.y).any(|(&x, &y)| {
                transform(x, self.log_x).is_some() && transform(y, self.log_y).is_some()
            })
        })
    }
    /// Logarithmic axes.
    pub fn log_log(mut self) -> Self {
        self.log_x = true;
        self.log_y = true;
        self
    }
}

/// A figure: panels on a grid.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// File stem, e.g. `fig5`.
    pub name: String,
    /// Caption (goes into the JSON and reports).
    pub caption: String,
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    /// Notes on the figure as a whole (JSON only): what a reader of the PNG is not told
    /// there, e.g. why some points are unconverged.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// A figure could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write figure {name}: {message}")]
pub struct FigureError {
    /// Figure name.
    pub name: String,
    /// What failed.
    pub message: String,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Registration only fails on a malformed font, which the bundled file is not.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

impl Figure {
    /// A figure with the given name and caption.
    pub fn new(name: impl Into<String>, caption: impl Into<String>, columns: usize) -> Self {
        Self {
            name: name.into(),
            caption: caption.into(),
            panels: Vec::new(),
            columns: columns.max(1),
            notes: Vec::new(),
        }
    }

    /// Adds a note (see [`Figure::notes`]).
    pub fn note(mut self, text: impl Into<String>) -> Self {
        self.notes.push(text.into());
        self
    }

    /// Adds a panel.
    pub fn with(mut self, p: Panel) -> Self {
        self.panels.push(p);
        self
    }

    /// Writes `NAME.png`, `NAME.svg` and `NAME.json` into `dir`; returns the paths.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, FigureError> {
        let err = |message: String| FigureError {
            name: self.name.clone(),
            message,
        };
        std::fs::create_dir_all(dir).map_err(|e| err(e.to_string()))?;
        register_font();
        let rows = self.panels.len().div_ceil(self.columns).max(1);
        let size = (520 * self.columns as u32, 400 * rows as u32);
        let png = dir.join(format!("{}.png", self.name));
        let svg = dir.join(format!("{}.svg", self.name));
        let json = dir.join(format!("{}.json", self.name));
        {
            let root = BitMapBackend::new(&png, size).into_drawing_area();
            self.draw(&root, rows).map_err(err)?;
            root.present().map_err(|e| err(e.to_string()))?;
        }
        {
            let root = SVGBackend::new(&svg, size).into_drawing_area();
            self.draw(&root, rows).map_err(err)?;
            root.present().map_err(|e| err(e.to_string()))?;
        }
        let text = serde_json::to_string_pretty(self).map_err(|e| err(e.to_string()))?;
        std::fs::write(&json, text).map_err(|e| err(e.to_string()))?;
        Ok(vec![png, svg, json])
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        rows: usize,
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let areas = root.split_evenly((rows, self.columns));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel(panel, area)?;
        }
        Ok(())
    }
}

fn transform(v: f64, log: bool) -> Option<f64> {
    let out = if log {
        (v > 0.0).then(|| v.log10())?
    } else {
        v
    };
    out.is_finite().then_some(out)
}

fn range(
    panel: &Panel,
    fixed: Option<(f64, f64)>,
    log: bool,
    pick: impl Fn(&Series) -> Vec<f64>,
) -> (f64, f64) {
    if let Some((lo, hi)) = fixed {
        let lo = transform(lo, log).unwrap_or(0.0);
        let hi = transform(hi, log).unwrap_or(1.0);
        return (lo, hi);
    }
    let vals = panel
        .series
        .iter()
        .flat_map(|s| pick(s).into_iter().filter_map(|v| transform(v, log)));
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-3)
    };
    (lo - pad, hi + pad)
}

fn tick_label(v: f64, log: bool) -> String {
    // A tick at zero computed as a sum of steps can come out as ~1e-17: print it as 0.
    let v = if !log && v.abs() < 1e-12 { 0.0 } else { v };
    if log {
        // a tick between decades is labelled with its value (one significant digit), so
        // that two ticks never read the same power of ten
        if (v - v.round()).abs() < 1e-6 {
            format!("1e{}", v.round() as i64)
        } else {
            format!("{:.0e}", 10f64.powf(v))
        }
    } else if v.abs() < 1e-12 {
        "0".to_string()
    } else if v.abs() >= 1e-3 && v.abs() < 1e4 {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.1e}")
    }
}

/// Pixels the chart takes from a panel's area outside its plotting area (see
/// [`draw_panel`]): margins 2 x 12, y labels 62, x labels 42, caption about 26.
const CHART_FRAME: (f64, f64) = (2.0 * 12.0 + 62.0, 2.0 * 12.0 + 42.0 + 26.0);

/// Where the legend goes so that it covers no data: the first corner (upper right, upper left,
/// lower right, lower left) whose legend box, estimated from the labels (13 px DejaVu Sans:
/// about 7.5 px a character plus the 18 px sample and margins, 20 px a row) plus a 6 px
/// clearance, holds no sample of any series (points as drawn, lines sampled along every
/// segment at 1/200 of the axes). With no free corner the y range is raised until the top
/// band the box needs is empty, and the legend goes upper right; where that would leave the
/// data less than [`MIN_DATA_SHARE`] of the height (a legend of many entries) and a column
/// right of the plotting area would leave them a larger share of the width, the legend goes
/// into that column instead.
fn legend_corner(
    panel: &Panel,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (w, h): (f64, f64),
) -> LegendPlace {
    let labels: Vec<usize> = panel
        .series
        .iter()
        .filter(|s| !s.label.is_empty() && !s.x.is_empty())
        .map(|s| s.label.chars().count())
        .collect();
    if labels.is_empty() {
        return LegendPlace::Corner(SeriesLabelPosition::UpperRight, y1);
    }
    let (pw, ph) = ((w - CHART_FRAME.0).max(50.0), (h - CHART_FRAME.1).max(50.0));
    let max_chars = *labels.iter().max().expect("non-empty") as f64;
    let clear = 6.0;
    let box_px = 40.0 + 7.5 * max_chars + 2.0 * clear;
    let bw = (box_px / pw).min(1.0);
    let bh = ((10.0 + 20.0 * labels.len() as f64 + 2.0 * clear) / ph).min(1.0);
    // Every sample in normalised plot coordinates ([0, 1] on both axes).
    let (lx, ly) = (panel.log_x, panel.log_y);
    let (sx, sy) = (
        (x1 - x0).max(f64::MIN_POSITIVE),
        (y1 - y0).max(f64::MIN_POSITIVE),
    );
    let mut pts: Vec<(f64, f64)> = Vec::new();
    for s in &panel.series {
        let mut prev: Option<(f64, f64)> = None;
        for (&x, &y) in s.x.iter().zip(&s.y) {
            let p = match (transform(x, lx), transform(y, ly)) {
                (Some(x), Some(y)) => ((x - x0) / sx, (y - y0) / sy),
                _ => {
                    prev = None;
                    continue;
                }
            };
            if let (Some(q), false) = (prev, s.style == Style::Points) {
                let n = ((p.0 - q.0).abs().max((p.1 - q.1).abs()) * 200.0).ceil() as usize;
                for i in 1..n.min(10_000) {
                    let t = i as f64 / n as f64;
                    pts.push((q.0 + t * (p.0 - q.0), q.1 + t * (p.1 - q.1)));
                }
            }
            pts.push(p);
            prev = Some(p);
        }
        // Whiskers of an x band are data too: sample each along its length.
        for (&(lo, hi), &y) in s.x_band.iter().flatten().zip(&s.y) {
            if let (Some(a), Some(b), Some(y)) =
                (transform(lo, lx), transform(hi, lx), transform(y, ly))
            {
                let (a, b, y) = ((a - x0) / sx, (b - x0) / sx, (y - y0) / sy);
                let n = ((b - a).abs() * 200.0).ceil().min(10_000.0) as usize;
                pts.extend((0..=n).map(|i| (a + (b - a) * i as f64 / n.max(1) as f64, y)));
            }
        }
    }
    let free = |left: bool, top: bool, pts: &[(f64, f64)]| {
        !pts.iter().any(|&(x, y)| {
            let in_x = if left { x <= bw } else { x >= 1.0 - bw };
            let in_y = if top { y >= 1.0 - bh } else { y <= bh };
            in_x && in_y && (-0.01..=1.01).contains(&x) && (-0.01..=1.01).contains(&y)
        })
    };
    for (left, top, corner) in [
        (false, true, SeriesLabelPosition::UpperRight),
        (true, true, SeriesLabelPosition::UpperLeft),
        (false, false, SeriesLabelPosition::LowerRight),
        (true, false, SeriesLabelPosition::LowerLeft),
    ] {
        if free(left, top, &pts) {
            return LegendPlace::Corner(corner, y1);
        }
    }
    // Raise the top so that the data (below normalised 1) end under the band 1 - bh.
    let top = pts
        .iter()
        .filter(|p| (-0.01..=1.01).contains(&p.0))
        .map(|p| p.1)
        .fold(0.0f64, f64::max)
        .min(1.0);
    let scale = top / (1.0 - bh).max(0.2);
    let (height_kept, width) = (1.0 / scale.max(1.0), box_px + 8.0);
    let width_kept = 1.0 - width / pw;
    if height_kept < MIN_DATA_SHARE && width_kept > height_kept {
        return LegendPlace::Outside {
            width: width.ceil() as u32,
        };
    }
    LegendPlace::Corner(SeriesLabelPosition::UpperRight, y0 + sy * scale.max(1.0))
}

/// The least share of a panel's height the data keep when the y range is raised to make room
/// for the legend; below it the legend goes beside the plotting area ([`legend_corner`]).
const MIN_DATA_SHARE: f64 = 2.0 / 3.0;

/// Where a panel's legend goes ([`legend_corner`]).
#[derive(Debug, Clone)]
enum LegendPlace {
    /// In a corner of the plotting area, with the (possibly raised) top of the y range in the
    /// axis' (transformed) coordinates.
    Corner(SeriesLabelPosition, f64),
    /// In a column `width` pixels wide right of the plotting area.
    Outside {
        /// The column's width in pixels.
        width: u32,
    },
}

fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    // The x range holds every whisker of an `x_band` too, so no band is clipped.
    let (x0, x1) = range(panel, panel.x_range, panel.log_x, |s| {
        let band = s.x_band.iter().flatten().flat_map(|&(lo, hi)| [lo, hi]);
        s.x.iter().copied().chain(band).collect()
    });
    let (y0, y1) = range(panel, panel.y_range, panel.log_y, |s| s.y.clone());
    let (w, h) = area.dim_in_pixel();
    let place = legend_corner(panel, (x0, x1), (y0, y1), (w as f64, h as f64));
    let (corner, y1, side_width) = match place {
        LegendPlace::Corner(c, top) => (c, top, None),
        LegendPlace::Outside { width } => (SeriesLabelPosition::UpperRight, y1, Some(width)),
    };
    let (area, side) = match side_width {
        Some(width) => {
            let (a, b) = area.split_horizontally(w.saturating_sub(width));
            (a, Some(b))
        }
        None => (area.clone(), None),
    };
    let mut chart = ChartBuilder::on(&area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(62)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    let (lx, ly) = (panel.log_x, panel.log_y);
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .x_label_formatter(&|v| tick_label(*v, lx))
        .y_label_formatter(&|v| tick_label(*v, ly))
        .x_labels(if lx {
            ((x1 - x0).ceil() as usize + 1).clamp(2, 12)
        } else {
            6
        })
        .y_labels(if ly {
            ((y1 - y0).ceil() as usize + 1).clamp(2, 12)
        } else {
            6
        })
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| e.to_string())?;
    // The legend's rows, in series order: the labelled series that drew anything.
    let mut entries: Vec<LegendEntry> = Vec::new();
    for (i, s) in panel.series.iter().enumerate() {
        let color = match s.rgb {
            Some((r, g, b)) => RGBColor(r, g, b),
            None => PALETTE[s.color.unwrap_or(i) % PALETTE.len()],
        };
        if let Some(band) = &s.x_band {
            for ((&(lo, hi), &y), &x) in band.iter().zip(&s.y).zip(&s.x) {
                let (Some(a), Some(b), Some(y), Some(_)) = (
                    transform(lo, lx),
                    transform(hi, lx),
                    transform(y, ly),
                    transform(x, lx),
                ) else {
                    continue;
                };
                let cap = 0.012 * (y1 - y0);
                let style = color.mix(0.8).stroke_width(1);
                let lines = [
                    vec![(a, y), (b, y)],
                    vec![(a, y - cap), (a, y + cap)],
                    vec![(b, y - cap), (b, y + cap)],
                ];
                chart
                    .draw_series(lines.into_iter().map(|l| PathElement::new(l, style)))
                    .map_err(|e| e.to_string())?;
            }
        }
        // A NaN or non-positive value on a log axis breaks a line into segments.
        let mut segments: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for (&x, &y) in s.x.iter().zip(&s.y) {
            match (transform(x, lx), transform(y, ly)) {
                (Some(x), Some(y)) => segments.last_mut().expect("non-empty").push((x, y)),
                _ => segments.push(Vec::new()),
            }
        }
        let mut first = true;
        for seg in segments.into_iter().filter(|s| !s.is_empty()) {
            let anno = match s.style {
                Style::Line => {
                    chart.draw_series(LineSeries::new(seg.clone(), color.stroke_width(2)))
                }
                Style::Dashed => chart.draw_series(DashedLineSeries::new(
                    seg.clone(),
                    6,
                    4,
                    color.stroke_width(2),
                )),
                Style::Points => chart.draw_series(seg.iter().map(|&p| {
                    EmptyElement::at(p)
                        + marker_shape(Some(s.marker.unwrap_or(Marker::Circle)), (0, 0), color)
                })),
            }
            .map_err(|e| e.to_string())?;
            if first && !s.label.is_empty() {
                entries.push((s.label.as_str(), s.style, s.marker, color));
                let (style, marker) = (s.style, s.marker);
                anno.label(s.label.as_str()).legend(move |(x, y)| {
                    let (line, mark) = legend_sample(style, marker, color);
                    EmptyElement::at((x, y)) + line + mark
                });
            }
            if let (Some(m), false) = (s.marker, s.style == Style::Points) {
                chart
                    .draw_series(
                        seg.iter()
                            .map(|&p| EmptyElement::at(p) + marker_shape(Some(m), (0, 0), color)),
                    )
                    .map_err(|e| e.to_string())?;
            }
            first = false;
        }
    }
    if !panel.has_data() {
        // An empty panel says why: its notes, one line each, from the top left.
        let style = TextStyle::from(("sans-serif", 14).into_font()).color(&BLACK);
        for (k, line) in panel.notes.iter().enumerate() {
            let at = (
                x0 + 0.02 * (x1 - x0),
                y1 - (y1 - y0) * (0.05 + 0.07 * k as f64),
            );
            chart
                .plotting_area()
                .draw(&Text::new(line.as_str(), at, style.clone()))
                .map_err(|e| e.to_string())?;
        }
    }
    match (entries.is_empty(), side) {
        (false, Some(side)) => draw_side_legend(&entries, &side)?,
        (false, None) => chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 13))
            .position(corner)
            .draw()
            .map_err(|e| e.to_string())?,
        (true, _) => {}
    }
    Ok(())
}

/// The legend as a column of its own right of the plotting area (where no corner is free, see
/// [`legend_corner`]): one row of 20 px per [`LegendEntry`], its sample
/// as in the plot's own legend, from the top of the plotting area down.
fn draw_side_legend<DB: DrawingBackend>(
    entries: &[LegendEntry],
    side: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let text = TextStyle::from(("sans-serif", 13).into_font()).color(&BLACK);
    // The caption (about 26 px) and the margin (12 px) are above the plotting area.
    for (k, &(label, style, marker, color)) in entries.iter().enumerate() {
        let y = 12 + 26 + 10 + 20 * k as i32;
        let (line, mark) = legend_sample(style, marker, color);
        side.draw(&(EmptyElement::at((6, y)) + line + mark))
            .map_err(|e| e.to_string())?;
        side.draw(&Text::new(label, (30, y - 7), text.clone()))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A pixel offset from an element's anchor.
type Px = (i32, i32);

/// One row of a legend: label, style, marker and colour of its series.
type LegendEntry<'a> = (&'a str, Style, Option<Marker>, RGBColor);

/// A legend row's sample of a series of `style` with `marker`, relative to the row's anchor:
/// an 18 px line (none for points) and the marker at its middle (a circle for points without
/// one).
fn legend_sample(
    style: Style,
    marker: Option<Marker>,
    color: RGBColor,
) -> (PathElement<Px>, Polygon<Px>) {
    let points = style == Style::Points;
    let line = if points {
        Vec::new()
    } else {
        vec![(0, 0), (18, 0)]
    };
    (
        PathElement::new(line, color.stroke_width(2)),
        marker_shape(marker.or(points.then_some(Marker::Circle)), (9, 0), color),
    )
}

/// The marker `m` (none: nothing) as a filled polygon at pixel offset `(x, y)` of its
/// anchor point (one element type for every marker, so legends and series share it; the
/// circle is a 12-gon of radius 4 px, the cross two bars 2 px wide).
fn marker_shape(m: Option<Marker>, (x, y): (i32, i32), color: RGBColor) -> Polygon<(i32, i32)> {
    let at = |v: &[(f64, f64)]| -> Vec<(i32, i32)> {
        v.iter()
            .map(|&(u, w)| (x + u.round() as i32, y + w.round() as i32))
            .collect()
    };
    let pts = match m {
        None => Vec::new(),
        Some(Marker::Circle) => at(&(0..12)
            .map(|k| {
                let a = k as f64 * std::f64::consts::PI / 6.0;
                (4.0 * a.cos(), 4.0 * a.sin())
            })
            .collect::<Vec<_>>()),
        Some(Marker::Square) => at(&[(-4.0, -4.0), (4.0, -4.0), (4.0, 4.0), (-4.0, 4.0)]),
        Some(Marker::Triangle) => at(&[(0.0, -5.0), (5.0, 4.0), (-5.0, 4.0)]),
        Some(Marker::Diamond) => at(&[(0.0, -5.0), (5.0, 0.0), (0.0, 5.0), (-5.0, 0.0)]),
        Some(Marker::Cross) => at(&[
            (-5.0, -4.0),
            (-4.0, -5.0),
            (0.0, -1.0),
            (4.0, -5.0),
            (5.0, -4.0),
            (1.0, 0.0),
            (5.0, 4.0),
            (4.0, 5.0),
            (0.0, 1.0),
            (-4.0, 5.0),
            (-5.0, 4.0),
            (-1.0, 0.0),
        ]),
    };
    Polygon::new(pts, color.filled())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legend_avoids_the_data() {
        // A rising line fills the upper right and lower left: the legend goes upper left.
        let x: Vec<f64> = (0..=100).map(|i| i as f64 / 100.0).collect();
        let p = Panel::new("p", "x", "y").with(Series::line("rising", x.clone(), x.clone()));
        let LegendPlace::Corner(c, top) = legend_corner(&p, (0.0, 1.0), (0.0, 1.0), (520.0, 400.0))
        else {
            panic!("a free corner exists");
        };
        assert!(matches!(c, SeriesLabelPosition::UpperLeft));
        assert_eq!(top, 1.0);
        // Points on a dense grid leave no corner free: the top is raised so that the data end
        // below the legend's band, the legend box estimate of `legend_corner` being
        // (10 + 20 + 12) px of the (400 - 92) px plotting height.
        let (gx, gy): (Vec<f64>, Vec<f64>) = (0..=20)
            .flat_map(|i| (0..=20).map(move |j| (i as f64 / 20.0, j as f64 / 20.0)))
            .unzip();
        let p = Panel::new("p", "x", "y").with(Series::points("grid", gx.clone(), gy.clone()));
        let LegendPlace::Corner(c, top) = legend_corner(&p, (0.0, 1.0), (0.0, 1.0), (520.0, 400.0))
        else {
            panic!("one entry fits above the data");
        };
        assert!(matches!(c, SeriesLabelPosition::UpperRight));
        let band = 42.0 / 308.0;
        assert!((top - 1.0 / (1.0 - band)).abs() < 1e-12, "top {top}");
        // Eight entries need (10 + 160 + 12) / 308 = 59 % of the height: raising the top would
        // leave the data 41 % (< 2/3), so the legend goes beside the plot, as wide as its box
        // (40 + 7.5 x 5 characters + 12) plus 8 px.
        let p = (0..8).fold(Panel::new("p", "x", "y"), |p, k| {
            p.with(Series::points(format!("grid{k}"), gx.clone(), gy.clone()))
        });
        let place = legend_corner(&p, (0.0, 1.0), (0.0, 1.0), (520.0, 400.0));
        assert!(
            matches!(place, LegendPlace::Outside { width: 98 }),
            "{place:?}"
        );
        // With 41-character labels the column (40 + 7.5 x 41 + 12 + 8 = 368 px) would leave the
        // data 15 % of the (520 - 86) px plotting width, less than the 41 % of the height that
        // raising keeps:
        // the legend stays upper right and the top is raised.
        let long = "x".repeat(40);
        let p = (0..8).fold(Panel::new("p", "x", "y"), |p, k| {
            p.with(Series::points(format!("{long}{k}"), gx.clone(), gy.clone()))
        });
        let place = legend_corner(&p, (0.0, 1.0), (0.0, 1.0), (520.0, 400.0));
        let LegendPlace::Corner(c, top) = place else {
            panic!("the column is too wide: {place:?}");
        };
        assert!(matches!(c, SeriesLabelPosition::UpperRight));
        let band = 182.0 / 308.0;
        assert!((top - 1.0 / (1.0 - band)).abs() < 1e-12, "top {top}");
    }

    #[test]
    fn log_ticks_between_decades_read_their_value() {
        assert_eq!(tick_label(2.0, true), "1e2");
        assert_eq!(tick_label(-3.0, true), "1e-3");
        // 10^1.5 = 31.6: one significant digit, not a second "1e2"
        assert_eq!(tick_label(1.5, true), "3e1");
    }

    #[test]
    fn empty_panel_notes_are_kept() {
        let p = Panel::new("e", "x", "y").note("no cycle here");
        assert!(!p.has_data());
        assert_eq!(p.notes, vec!["no cycle here".to_string()]);
        let q = p.with(Series::line("a", vec![0.0, 1.0], vec![0.0, 1.0]));
        assert!(q.has_data());
    }

    #[test]
    fn writes_png_svg_and_json() {
        let dir = std::env::temp_dir().join(format!("vesicle-fig-test-{}", std::process::id()));
        let x: Vec<f64> = (0..50).map(|i| i as f64 / 10.0).collect();
        let fig = Figure::new("demo", "a sine and its square", 2)
            .with(Panel::new("(a) sin", "t", "θ/π").with(Series::line(
                "sin t",
                x.clone(),
                x.iter().map(|v| v.sin()).collect(),
            )))
            .with(
                Panel::new("(b) log", "t", "error")
                    .log_log()
                    .with(Series::points(
                        "t^2",
                        x.clone(),
                        x.iter().map(|v| v * v).collect(),
                    )),
            );
        let paths = fig.write(&dir).unwrap();
        for p in &paths {
            assert!(
                std::fs::metadata(p).unwrap().len() > 100,
                "{} too small",
                p.display()
            );
        }
        let png = std::fs::read(&paths[0]).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}
