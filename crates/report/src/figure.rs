//! Line figures of one or more stacked panels sharing the time axis, drawn with plotters to PNG
//! and SVG. Three dash styles stand for the three schemes of each space, as in the thesis.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::element::{DashedPathElement, IntoDynElement};
use plotters::prelude::*;

/// Line style of a series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
}

/// One curve: `(x, y)` points.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub dash: Dash,
    /// Index into the palette.
    pub color: usize,
    pub points: Vec<(f64, f64)>,
}

/// One panel: a y axis with its label (units in it) and its curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// A figure: a caption, the x-axis label, and stacked panels.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub caption: String,
    pub x_label: String,
    pub panels: Vec<Panel>,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

pub(crate) fn register_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans is a valid font"));
    });
}

/// Draws `figure` to `<stem>.png` and `<stem>.svg`.
pub fn draw(figure: &Figure, stem: &Path) -> Result<(), String> {
    register_font();
    let height = 60 + 260 * figure.panels.len() as u32;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let root = BitMapBackend::new(&png, (900, height)).into_drawing_area();
        render(figure, &root).map_err(|e| format!("{}: {e}", png.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", png.display()))?;
    }
    let root = SVGBackend::new(&svg, (900, height)).into_drawing_area();
    render(figure, &root).map_err(|e| format!("{}: {e}", svg.display()))?;
    root.present()
        .map_err(|e| format!("{}: {e}", svg.display()))?;
    Ok(())
}

fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let pts = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (-1.0, 1.0));
    }
    let pad = ((y1 - y0) * 0.08)
        .max(1e-9 * y0.abs().max(y1.abs()))
        .max(1e-12);
    ((x0, x1.max(x0 + 1e-9)), (y0 - pad, y1 + pad))
}

fn render<DB: DrawingBackend>(
    figure: &Figure,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root
        .titled(&figure.caption, ("sans-serif", 22))
        .map_err(e)?;
    let areas = root.split_evenly((figure.panels.len(), 1));
    for (panel, area) in figure.panels.iter().zip(areas) {
        let ((x0, x1), (y0, y1)) = bounds(panel);
        let mut chart = ChartBuilder::on(&area)
            .caption(&panel.title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(38)
            .y_label_area_size(78)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(figure.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(e)?;
        for s in &panel.series {
            let color = PALETTE[s.color % PALETTE.len()];
            let style = ShapeStyle::from(&color).stroke_width(2);
            let points = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite());
            let anno = match s.dash {
                Dash::Solid => chart
                    .draw_series(LineSeries::new(points, style))
                    .map_err(e)?,
                Dash::Dashed => chart
                    .draw_series(DashedLineSeries::new(points, 10, 6, style))
                    .map_err(e)?,
                Dash::Dotted => chart
                    .draw_series(DashedLineSeries::new(points, 2, 5, style))
                    .map_err(e)?,
            };
            let dash = s.dash;
            // An unlabelled series stays out of the legend.
            if s.label.is_empty() {
                continue;
            }
            anno.label(s.label.as_str()).legend(move |(x, y)| {
                let line = vec![(x, y), (x + 24, y)];
                match dash {
                    Dash::Solid => PathElement::new(line, style).into_dyn(),
                    Dash::Dashed => DashedPathElement::new(line, 6, 4, style).into_dyn(),
                    Dash::Dotted => DashedPathElement::new(line, 2, 4, style).into_dyn(),
                }
            });
        }
        if panel.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.4))
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(e)?;
        }
    }
    Ok(())
}
