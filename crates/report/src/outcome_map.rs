//! Maps of a categorical outcome over two swept axes — a contact grasp's held / slipped /
//! dropped — with the predictor's boundary drawn over them: every cell coloured by what the
//! plant did, a thick line on each cell edge across which the predictor's outcome changes, so
//! that a simulated boundary off the predicted one shows as a colour change away from the line.
//! One panel per value of the other axes (a facet), side by side, and a legend beneath.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::heatmap::{CellAxes, CellStyle, cell_chart, draw_both};

/// One map: `outcome[j][i]` at `(x_i, y_j)`, `None` where no point ran (diverged, missing).
#[derive(Debug, Clone, PartialEq)]
pub struct OutcomePanel {
    pub title: String,
    pub outcome: Vec<Vec<Option<String>>>,
    /// The predictor's outcome on the same grid: its boundary is drawn where it changes.
    pub predicted: Vec<Vec<Option<String>>>,
    /// The lines written in each cell.
    pub text: Vec<Vec<Vec<String>>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct OutcomeMap {
    pub caption: String,
    pub x_label: String,
    pub y_label: String,
    /// The axis values as the table writes them (equally spaced cells).
    pub x_ticks: Vec<String>,
    pub y_ticks: Vec<String>,
    pub panels: Vec<OutcomePanel>,
    /// What the cells' lines say, beneath the legend.
    pub note: String,
}

impl CellAxes for OutcomeMap {
    fn labels(&self) -> [&str; 2] {
        [&self.x_label, &self.y_label]
    }
    fn ticks(&self) -> [&[String]; 2] {
        [&self.x_ticks, &self.y_ticks]
    }
}

/// The legend's outcomes and their fills; any other outcome is grey.
const OUTCOMES: [(&str, RGBColor); 3] = [
    ("held", RGBColor(120, 198, 121)),
    ("slipped", RGBColor(253, 174, 97)),
    ("dropped", RGBColor(215, 48, 39)),
];
const MISSING: RGBColor = RGBColor(220, 220, 220);
/// The legend's height: a row of swatches, a row saying what the cells say.
const LEGEND: u32 = 64;

fn fill(outcome: Option<&str>) -> RGBColor {
    OUTCOMES
        .iter()
        .find(|(name, _)| Some(*name) == outcome)
        .map_or(MISSING, |(_, c)| *c)
}

/// The segments `[(x, y), (x, y)]` of the cell edges across which `predicted` changes (both
/// sides known), in cell coordinates.
pub fn boundary(predicted: &[Vec<Option<String>>]) -> Vec<[(f64, f64); 2]> {
    let mut edges = Vec::new();
    let differ = |a: &Option<String>, b: &Option<String>| a.is_some() && b.is_some() && a != b;
    for (j, row) in predicted.iter().enumerate() {
        for (i, p) in row.iter().enumerate() {
            let (x, y) = (i as f64, j as f64);
            if row.get(i + 1).is_some_and(|q| differ(p, q)) {
                edges.push([(x + 1.0, y), (x + 1.0, y + 1.0)]);
            }
            if (predicted.get(j + 1).and_then(|r| r.get(i))).is_some_and(|q| differ(p, q)) {
                edges.push([(x, y + 1.0), (x + 1.0, y + 1.0)]);
            }
        }
    }
    edges
}

fn render<DB: DrawingBackend>(
    map: &OutcomeMap,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(&map.caption, ("sans-serif", 20)).map_err(e)?;
    let (w, h) = root.dim_in_pixel();
    let (maps, legend) = root.split_vertically(h - LEGEND);
    for (panel, area) in map
        .panels
        .iter()
        .zip(maps.split_evenly((1, map.panels.len())))
    {
        let style = CellStyle {
            x_label_area: 44,
            y_label_area: 64,
            label_size: 13,
        };
        let mut chart = cell_chart(&area, (panel.title.clone(), 16), style, map)?;
        for (j, row) in panel.outcome.iter().enumerate() {
            for (i, o) in row.iter().enumerate() {
                let (x, y) = (i as f64, j as f64);
                let cell = [(x, y), (x + 1.0, y + 1.0)];
                chart
                    .draw_series([Rectangle::new(cell, fill(o.as_deref()).filled())])
                    .map_err(e)?;
                chart
                    .draw_series([Rectangle::new(cell, WHITE.stroke_width(1))])
                    .map_err(e)?;
                let lines = panel.text.get(j).and_then(|r| r.get(i));
                let ink = if o.as_deref() == Some("dropped") {
                    WHITE
                } else {
                    BLACK
                };
                for (k, line) in lines.into_iter().flatten().enumerate() {
                    chart
                        .draw_series([Text::new(
                            line.clone(),
                            (x + 0.06, y + 0.86 - 0.36 * k as f64),
                            ("sans-serif", 12).into_font().color(&ink),
                        )])
                        .map_err(e)?;
                }
            }
        }
        chart
            .draw_series(
                boundary(&panel.predicted)
                    .into_iter()
                    .map(|s| PathElement::new(s.to_vec(), BLACK.stroke_width(4))),
            )
            .map_err(e)?;
    }
    // The legend, centred: the fills, then the boundary's line.
    let font: TextStyle = ("sans-serif", 15).into();
    let items: Vec<(Option<RGBColor>, String)> = (OUTCOMES.iter())
        .map(|(name, c)| (Some(*c), format!("simulated {name}")))
        .chain([(None, "predicted boundary (held | slipped)".to_string())])
        .collect();
    let widths: Vec<i32> = (items.iter())
        .map(|(_, t)| {
            legend
                .estimate_text_size(t, &font)
                .map_or(150, |(w, _)| w as i32)
                + 44
                + 28
        })
        .collect();
    let mut x = ((w as i32 - widths.iter().sum::<i32>()) / 2).max(4);
    let y = 8;
    for ((colour, text), width) in items.iter().zip(&widths) {
        match colour {
            Some(c) => legend.draw(&Rectangle::new([(x + 18, y), (x + 36, y + 18)], c.filled())),
            None => legend.draw(&PathElement::new(
                vec![(x, y + 9), (x + 36, y + 9)],
                BLACK.stroke_width(4),
            )),
        }
        .map_err(e)?;
        legend
            .draw(&Text::new(text.clone(), (x + 44, y + 1), font.clone()))
            .map_err(e)?;
        x += width;
    }
    let note: TextStyle = ("sans-serif", 13).into();
    let (nw, _) = legend
        .estimate_text_size(&map.note, &note)
        .unwrap_or((600, 13));
    legend
        .draw(&Text::new(
            map.note.clone(),
            (((w as i32 - nw as i32) / 2).max(4), y + 30),
            note,
        ))
        .map_err(e)?;
    Ok(())
}

/// Draws `map` to `<stem>.png` and `<stem>.svg`.
pub fn draw_outcome_map(map: &OutcomeMap, stem: &Path) -> Result<(), String> {
    crate::figure::register_font();
    let panels = map.panels.len().max(1) as u32;
    // At least the legend's width.
    let size = (
        ((100 + 118 * map.x_ticks.len().max(3) as u32) * panels).max(820),
        60 + LEGEND + 110 + 54 * map.y_ticks.len().max(2) as u32,
    );
    draw_both(
        stem,
        size,
        |root| render(map, root),
        |root| render(map, root),
    )
}

#[cfg(test)]
mod tests {
    use super::boundary;

    #[test]
    fn the_boundary_runs_between_cells_predicted_otherwise() {
        let s = |v: &str| Some(v.to_string());
        // y = 0: held slipped; y = 1: held held.
        let p = vec![vec![s("held"), s("slipped")], vec![s("held"), s("held")]];
        let b = boundary(&p);
        assert_eq!(b, vec![[(1.0, 0.0), (1.0, 1.0)], [(1.0, 1.0), (2.0, 1.0)]]);
        assert!(boundary(&[vec![s("held"), None]]).is_empty());
    }
}
