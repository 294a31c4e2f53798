//! Figures written as PNG and SVG (plotters, with an embedded font so no system fonts are
//! needed): panels of curves in a grid, with vertical event markers, horizontal reference lines
//! and shaded time spans.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// How a curve is drawn.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line (plans, references).
    Dashed,
    /// Small dots (noisy readings).
    Dots,
}

/// One named curve: (x, y) points.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// Index into the palette.
    pub colour: usize,
}

impl Series {
    pub fn new(
        name: impl Into<String>,
        points: Vec<(f64, f64)>,
        style: Style,
        colour: usize,
    ) -> Self {
        Self {
            name: name.into(),
            points,
            style,
            colour,
        }
    }
}

/// A vertical (time) or horizontal (level) line with a label for the legend.
pub struct Marker {
    pub at: f64,
    pub label: String,
    pub colour: usize,
}

/// A panel of curves sharing axes.
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Vertical lines: events in time.
    pub vlines: Vec<Marker>,
    /// Horizontal lines: limits, targets.
    pub hlines: Vec<Marker>,
    /// Shaded x ranges with a label (e.g. a hover).
    pub spans: Vec<(f64, f64, String)>,
    /// The x range; `None`: the data's.
    pub x_range: Option<(f64, f64)>,
}

impl Panel {
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: vec![],
            vlines: vec![],
            hlines: vec![],
            spans: vec![],
            x_range: None,
        }
    }
}

/// A figure: a title and panels in a grid of `columns` columns.
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    pub columns: usize,
}

/// Palette: 0–5 the joints' and curves' colours, 6 grey (context), 7 black (alarms, limits),
/// 8 orange (hover), 9 purple (replans).
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(110, 110, 110),
    RGBColor(20, 20, 20),
    RGBColor(255, 150, 40),
    RGBColor(150, 60, 200),
];

/// Colour index of event markers.
pub const GREY: usize = 6;
/// Colour index of alarms and limits.
pub const ALARM: usize = 7;
/// Colour index of hovers.
const ORANGE: usize = 8;
/// Colour index of replans.
pub const REPLAN: usize = 9;

fn register_font() {
    use std::sync::Once;
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Registering twice is an error, and the font is static: ignore a failure that can only
        // mean it is already there.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

fn dashed(points: &[(f64, f64)], x_span: f64) -> Vec<Vec<(f64, f64)>> {
    // dashes of 1/120 of the x span, gaps as long
    let dash = x_span / 120.0;
    let mut out = Vec::new();
    let mut cur = Vec::new();
    let mut on = true;
    let mut next = points.first().map_or(0.0, |p| p.0) + dash;
    for &p in points {
        if p.0 >= next {
            on = !on;
            next += dash;
            if !on && !cur.is_empty() {
                cur.push(p);
                out.push(std::mem::take(&mut cur));
            }
        }
        if on {
            cur.push(p);
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// One legend entry.
enum Key {
    Line(usize),
    Dashed(usize),
    Dot(usize),
    Span,
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    // the legend goes in a strip of its own, right of the axes, so that it never hides the
    // data and the time axis can end where the data ends
    let mut keys: Vec<(String, Key)> = Vec::new();
    for (_, _, label) in &panel.spans {
        if !label.is_empty() {
            keys.push((label.clone(), Key::Span));
        }
    }
    for s in &panel.series {
        if !s.name.is_empty() {
            keys.push((
                s.name.clone(),
                match s.style {
                    Style::Line => Key::Line(s.colour),
                    Style::Dashed => Key::Dashed(s.colour),
                    Style::Dots => Key::Dot(s.colour),
                },
            ));
        }
    }
    for m in &panel.vlines {
        if !m.label.is_empty() {
            keys.push((m.label.clone(), Key::Line(m.colour)));
        }
    }
    for m in &panel.hlines {
        if !m.label.is_empty() {
            keys.push((m.label.clone(), Key::Dashed(m.colour)));
        }
    }
    let (w, _) = area.dim_in_pixel();
    let (plot_area, legend_area) = if keys.is_empty() {
        (area.clone(), None)
    } else {
        let (a, b) = area.split_horizontally((w as f64 * 0.74) as u32);
        (a, Some(b))
    };
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in &panel.series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    for h in &panel.hlines {
        y0 = y0.min(h.at);
        y1 = y1.max(h.at);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if let Some((a, b)) = panel.x_range {
        (x0, x1) = (a, b);
    }
    let pad = 0.08 * (y1 - y0).max(1e-9 * y1.abs().max(1.0));
    let (y0, y1) = (y0 - pad, y1 + pad);
    let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(&panel.title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(38)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    let span = y1 - y0;
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 12))
        .light_line_style(BLACK.mix(0.04))
        // no "-0.0" on the axis: a tick at zero reads 0
        .y_label_formatter(&|v| {
            let v = if v.abs() < 1e-9 * span { 0.0 } else { *v };
            if span < 0.05 {
                format!("{v:.4}")
            } else if span < 5.0 {
                format!("{v:.2}")
            } else {
                format!("{v:.1}")
            }
        })
        .x_label_formatter(&|v| format!("{v:.2}"))
        .draw()
        .map_err(e)?;
    for (a, b, _) in &panel.spans {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(*a, y0), (*b, y1)],
                COLOURS[ORANGE].mix(0.25).filled(),
            )))
            .map_err(e)?;
    }
    let xs = x1 - x0;
    for s in &panel.series {
        let c = COLOURS[s.colour % COLOURS.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0 >= x0 && p.0 <= x1 && p.1.is_finite())
            .collect();
        match s.style {
            Style::Line => {
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(e)?;
            }
            Style::Dashed => {
                for d in dashed(&pts, xs) {
                    chart
                        .draw_series(LineSeries::new(d, c.stroke_width(2)))
                        .map_err(e)?;
                }
            }
            Style::Dots => {
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 1, c.mix(0.5).filled())))
                    .map_err(e)?;
            }
        }
    }
    for m in &panel.vlines {
        let c = COLOURS[m.colour % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(
                vec![(m.at, y0), (m.at, y1)],
                c.stroke_width(1),
            ))
            .map_err(e)?;
    }
    for m in &panel.hlines {
        let c = COLOURS[m.colour % COLOURS.len()];
        let line: Vec<(f64, f64)> = (0..=240)
            .map(|k| (x0 + xs * k as f64 / 240.0, m.at))
            .collect();
        for d in dashed(&line, xs) {
            chart
                .draw_series(LineSeries::new(d, c.stroke_width(1)))
                .map_err(e)?;
        }
    }
    if let Some(la) = legend_area {
        let font = ("sans-serif", 12).into_font().color(&BLACK);
        for (k, (label, key)) in keys.iter().enumerate() {
            let y = 34 + 18 * k as i32;
            let (x, xe) = (4, 26);
            match *key {
                Key::Line(c) => la
                    .draw(&PathElement::new(
                        vec![(x, y), (xe, y)],
                        COLOURS[c % COLOURS.len()].stroke_width(2),
                    ))
                    .map_err(e)?,
                Key::Dashed(c) => {
                    for seg in [(x, x + 6), (x + 10, x + 16), (x + 20, xe)] {
                        la.draw(&PathElement::new(
                            vec![(seg.0, y), (seg.1, y)],
                            COLOURS[c % COLOURS.len()].stroke_width(2),
                        ))
                        .map_err(e)?;
                    }
                }
                Key::Dot(c) => la
                    .draw(&Circle::new(
                        ((x + xe) / 2, y),
                        3,
                        COLOURS[c % COLOURS.len()].filled(),
                    ))
                    .map_err(e)?,
                Key::Span => la
                    .draw(&Rectangle::new(
                        [(x, y - 5), (xe, y + 5)],
                        COLOURS[ORANGE].mix(0.35).filled(),
                    ))
                    .map_err(e)?,
            }
            la.draw(&Text::new(label.clone(), (xe + 6, y - 7), font.clone()))
                .map_err(e)?;
        }
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = if fig.title.is_empty() {
        root
    } else {
        root.titled(&fig.title, ("sans-serif", 22))
            .map_err(|e| e.to_string())?
    };
    let cols = fig.columns.max(1);
    let rows = fig.panels.len().div_ceil(cols);
    let areas = root.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        draw_panel(area, panel)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Write `fig` to `<stem>.png` and `<stem>.svg`, each panel 800 × 320 px (legend strip
/// included).
pub fn write(stem: &Path, fig: &Figure) -> Result<(), String> {
    register_font();
    let cols = fig.columns.max(1) as u32;
    let rows = fig.panels.len().div_ceil(cols as usize) as u32;
    let width = 800 * cols;
    let size = (
        width,
        320 * rows + if fig.title.is_empty() { 0 } else { 40 },
    );
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw(BitMapBackend::new(&png, size).into_drawing_area(), fig)
        .map_err(|e| format!("{}: {e}", png.display()))?;
    draw(SVGBackend::new(&svg, size).into_drawing_area(), fig)
        .map_err(|e| format!("{}: {e}", svg.display()))?;
    Ok(())
}
