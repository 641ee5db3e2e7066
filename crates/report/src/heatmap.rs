//! Heat maps of a quantity over two swept axes (a sweep's table), drawn with plotters to PNG and
//! SVG: one map per panel, every cell coloured by its value and labelled with it (and with the
//! predictor's value beneath when there is one).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

/// One map: the values on the grid `x_ticks × y_ticks`, `values[j][i]` at `(x_i, y_j)`.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatPanel {
    pub title: String,
    pub values: Vec<Vec<Option<f64>>>,
    /// The predictor's values on the same grid, when there are any.
    pub predicted: Option<Vec<Vec<Option<f64>>>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    pub caption: String,
    pub x_label: String,
    pub y_label: String,
    /// The axis values as the table writes them (the cells are equally spaced whatever they are:
    /// a logarithmic axis stays readable).
    pub x_ticks: Vec<String>,
    pub y_ticks: Vec<String>,
    pub panels: Vec<HeatPanel>,
}

/// Blue (low) to yellow (high) through teal and green.
fn colour(t: f64) -> RGBColor {
    let stops = [
        (68.0, 1.0, 84.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let k = (t.floor() as usize).min(stops.len() - 2);
    let f = t - k as f64;
    let (a, b) = (stops[k], stops[k + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn short(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-2) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

fn render<DB: DrawingBackend>(map: &HeatMap, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(&map.caption, ("sans-serif", 20)).map_err(e)?;
    let areas = root.split_evenly((map.panels.len(), 1));
    let (nx, ny) = (map.x_ticks.len(), map.y_ticks.len());
    for (panel, area) in map.panels.iter().zip(areas) {
        let finite = panel
            .values
            .iter()
            .flatten()
            .flatten()
            .copied()
            .filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        let span = if hi > lo { hi - lo } else { 1.0 };
        let mut chart = ChartBuilder::on(&area)
            .caption(
                format!("{} (from {} to {})", panel.title, short(lo), short(hi)),
                ("sans-serif", 15),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(110)
            .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
            .map_err(e)?;
        let (xt, yt) = (map.x_ticks.clone(), map.y_ticks.clone());
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(map.x_label.as_str())
            .y_desc(map.y_label.as_str())
            .x_labels(nx * 2 + 1)
            .y_labels(ny * 2 + 1)
            .x_label_formatter(&|x| {
                let i = x - 0.5;
                if (i - i.round()).abs() < 1e-6 && i >= 0.0 {
                    xt.get(i.round() as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&|y| {
                let j = y - 0.5;
                if (j - j.round()).abs() < 1e-6 && j >= 0.0 {
                    yt.get(j.round() as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
        for (j, row) in panel.values.iter().enumerate() {
            for (i, v) in row.iter().enumerate() {
                let (x, y) = (i as f64, j as f64);
                let fill = match v {
                    Some(v) if v.is_finite() => colour((v - lo) / span),
                    _ => RGBColor(220, 220, 220),
                };
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x, y), (x + 1.0, y + 1.0)],
                        fill.filled(),
                    )))
                    .map_err(e)?;
                let mut text = v.map_or("—".to_string(), short);
                if let Some(p) = panel
                    .predicted
                    .as_ref()
                    .and_then(|p| p.get(j)?.get(i).copied().flatten())
                {
                    text = format!("{text} ({})", short(p));
                }
                let ink = if v.is_some_and(|v| (v - lo) / span > 0.6) {
                    BLACK
                } else {
                    WHITE
                };
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (x + 0.08, y + 0.55),
                        ("sans-serif", 12).into_font().color(&ink),
                    )))
                    .map_err(e)?;
            }
        }
    }
    Ok(())
}

/// Draws `map` to `<stem>.png` and `<stem>.svg`.
pub fn draw_heatmap(map: &HeatMap, stem: &Path) -> Result<(), String> {
    crate::figure::register_font();
    let size = (
        140 + 130 * map.x_ticks.len().max(3) as u32,
        60 + (80 + 45 * map.y_ticks.len().max(2) as u32) * map.panels.len() as u32,
    );
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        render(map, &root).map_err(|e| format!("{}: {e}", png.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", png.display()))?;
    }
    let root = SVGBackend::new(&svg, size).into_drawing_area();
    render(map, &root).map_err(|e| format!("{}: {e}", svg.display()))?;
    root.present()
        .map_err(|e| format!("{}: {e}", svg.display()))
}
