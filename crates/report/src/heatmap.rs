//! Heat maps of a quantity over two swept axes (a sweep's table), drawn with plotters to PNG and
//! SVG: one map per panel, every cell coloured by its value and labelled with it (and with the
//! predictor's value beneath when there is one).

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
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

/// The tick of the cell whose centre is at `v` (cell `k` spans `[k, k + 1]`), none elsewhere:
/// the axes label the cells, not the coordinates.
pub(crate) fn cell_tick(ticks: &[String], v: f64) -> String {
    let k = v - 0.5;
    if (k - k.round()).abs() < 1e-6 && k >= 0.0 {
        ticks.get(k.round() as usize).cloned().unwrap_or_default()
    } else {
        String::new()
    }
}

/// The sizes of a map's axes, px.
pub(crate) struct CellStyle {
    pub x_label_area: u32,
    pub y_label_area: u32,
    pub label_size: u32,
}

/// The axes a map's panel draws its unit cells on (cell `(i, j)` spans `[i, i + 1] × [j, j + 1]`),
/// the captioned chart on `area` with the axes labelled by `map`'s names and ticks.
pub(crate) fn cell_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    (caption, caption_size): (String, u32),
    style: CellStyle,
    map: &impl CellAxes,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let [xt, yt] = map.ticks();
    let [xl, yl] = map.labels();
    let (nx, ny) = (xt.len(), yt.len());
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", caption_size))
        .margin(12)
        .x_label_area_size(style.x_label_area)
        .y_label_area_size(style.y_label_area)
        .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(xl)
        .y_desc(yl)
        .x_labels(nx * 2 + 1)
        .y_labels(ny * 2 + 1)
        .x_label_formatter(&|x| cell_tick(xt, *x))
        .y_label_formatter(&|y| cell_tick(yt, *y))
        .label_style(("sans-serif", style.label_size))
        .draw()
        .map_err(e)?;
    Ok(chart)
}

/// A map's axes: their names and the ticks of their cells.
pub(crate) trait CellAxes {
    fn labels(&self) -> [&str; 2];
    fn ticks(&self) -> [&[String]; 2];
}

impl CellAxes for HeatMap {
    fn labels(&self) -> [&str; 2] {
        [&self.x_label, &self.y_label]
    }
    fn ticks(&self) -> [&[String]; 2] {
        [&self.x_ticks, &self.y_ticks]
    }
}

fn render<DB: DrawingBackend>(map: &HeatMap, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(&map.caption, ("sans-serif", 20)).map_err(e)?;
    let areas = root.split_evenly((map.panels.len(), 1));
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
        let mut chart = cell_chart(
            &area,
            (
                format!("{} (from {} to {})", panel.title, short(lo), short(hi)),
                15,
            ),
            CellStyle {
                x_label_area: 40,
                y_label_area: 110,
                label_size: 12,
            },
            map,
        )?;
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
    draw_both(
        stem,
        size,
        |root| render(map, root),
        |root| render(map, root),
    )
}

/// `<stem>.png` and `<stem>.svg` of `size` px, drawn by `png` and `svg` (one renderer, generic
/// over the backend, given twice: a closure cannot be generic).
pub(crate) fn draw_both(
    stem: &Path,
    size: (u32, u32),
    png: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
    svg: impl Fn(&DrawingArea<SVGBackend, Shift>) -> Result<(), String>,
) -> Result<(), String> {
    let (png_file, svg_file) = (stem.with_extension("png"), stem.with_extension("svg"));
    {
        let root = BitMapBackend::new(&png_file, size).into_drawing_area();
        png(&root).map_err(|e| format!("{}: {e}", png_file.display()))?;
        root.present()
            .map_err(|e| format!("{}: {e}", png_file.display()))?;
    }
    let root = SVGBackend::new(&svg_file, size).into_drawing_area();
    svg(&root).map_err(|e| format!("{}: {e}", svg_file.display()))?;
    root.present()
        .map_err(|e| format!("{}: {e}", svg_file.display()))
}
