//! `run-scenario sweep plot`: a sweep's table drawn — a metric against one axis (a curve per
//! variant and value of the other axes, the predictor's dashed beside it) or, over two axes, a
//! heat map per variant.

use std::path::{Path, PathBuf};

use runner::Error;
use runner::sweep::{METRIC_COLUMNS, Manifest, csv_rows, read_manifest};

/// `sweep plot <dir> --x KEY --metric M`: the metric against one axis, a curve per variant and
/// value of the other axes, the predictor's dashed beside it; `<dir>/<metric>_vs_<key>.png/.svg`.
pub fn plot(
    dirs: &[PathBuf],
    x: Option<&String>,
    y: Option<&String>,
    metric: Option<&String>,
) -> Result<String, Error> {
    let [dir] = dirs else {
        return Err(Error::BadInput(
            "sweep plot: give one sweep output folder".into(),
        ));
    };
    let (Some(x), Some(metric)) = (x, metric) else {
        return Err(Error::BadInput(
            "sweep plot: give --x KEY and --metric COLUMN".into(),
        ));
    };
    let file = dir.join("table.csv");
    let text = std::fs::read_to_string(&file)
        .map_err(|e| Error::BadInput(format!("{}: cannot read: {e}", file.display())))?;
    let mut rows = csv_rows(&text);
    if rows.is_empty() {
        return Err(Error::BadInput(format!("{}: empty", file.display())));
    }
    let header = rows.remove(0);
    let col = |name: &str| header.iter().position(|h| h == name);
    let manifest = read_manifest(dir)?.ok_or_else(|| {
        Error::BadInput(format!(
            "{}: no sweep.json: not a sweep's output",
            dir.display()
        ))
    })?;
    let xi = col(x)
        .filter(|_| manifest.keys.contains(x))
        .ok_or_else(|| {
            Error::BadInput(format!(
                "--x: `{x}` is not an axis of the sweep ({})",
                manifest.keys.join(", ")
            ))
        })?;
    let mi = col(metric)
        .filter(|_| METRIC_COLUMNS.contains(&metric.as_str()))
        .ok_or_else(|| {
            Error::BadInput(format!(
                "--metric: `{metric}` is not a column ({})",
                METRIC_COLUMNS.join(", ")
            ))
        })?;
    let pi = col(&format!("predicted_{metric}"));
    let vi = col("variant").expect("a variant column");
    if let Some(y) = y {
        let yi = col(y)
            .filter(|_| manifest.keys.contains(y) && y != x)
            .ok_or_else(|| {
                Error::BadInput(format!(
                    "--y: `{y}` is not another axis of the sweep ({})",
                    manifest.keys.join(", ")
                ))
            })?;
        return heat_map(
            dir,
            &manifest,
            &header,
            &rows,
            [xi, yi, mi, vi],
            pi,
            [x, y, metric],
        );
    }
    let others: Vec<usize> = manifest
        .keys
        .iter()
        .filter(|k| *k != x)
        .filter_map(|k| col(k))
        .collect();
    // One panel per variant, one curve per value of the other axes.
    let mut panels: Vec<crate::Panel> = Vec::new();
    for r in &rows {
        let (Ok(xv), Ok(yv)) = (r[xi].parse::<f64>(), r[mi].parse::<f64>()) else {
            continue;
        };
        let p = match panels.iter().position(|p| p.title == r[vi]) {
            Some(p) => p,
            None => {
                panels.push(crate::Panel {
                    title: r[vi].clone(),
                    y_label: metric.clone(),
                    series: Vec::new(),
                });
                panels.len() - 1
            }
        };
        let label = others
            .iter()
            .map(|&i| format!("{} = {}", header[i], r[i]))
            .collect::<Vec<_>>()
            .join(", ");
        let label = if label.is_empty() {
            metric.clone()
        } else {
            label
        };
        let series = &mut panels[p].series;
        let s = match series.iter().position(|s| s.label == label) {
            Some(s) => s,
            None => {
                let color = series.len() / 2;
                series.push(crate::Series {
                    label: label.clone(),
                    dash: crate::Dash::Solid,
                    color,
                    points: Vec::new(),
                });
                series.push(crate::Series {
                    label: String::new(),
                    dash: crate::Dash::Dashed,
                    color,
                    points: Vec::new(),
                });
                series.len() - 2
            }
        };
        series[s].points.push((xv, yv));
        if let Some(pv) = pi.and_then(|pi| r[pi].parse::<f64>().ok()) {
            series[s + 1].points.push((xv, pv));
        }
    }
    for p in &mut panels {
        p.series.retain(|s| !s.points.is_empty());
    }
    if panels.is_empty() {
        return Err(Error::BadInput(format!(
            "{}: no numeric `{metric}` against `{x}`",
            file.display()
        )));
    }
    let figure = crate::Figure {
        caption: format!(
            "{}: {metric} against {x}{}",
            manifest.name,
            if pi.is_some() {
                " (dashed: the predictor)"
            } else {
                ""
            }
        ),
        x_label: x.clone(),
        panels,
    };
    let stem = dir.join(format!("{metric}_vs_{}", x.replace(['.', '/'], "_")));
    crate::draw(&figure, &stem).map_err(Error::Figure)?;
    Ok(format!("wrote {}.png and .svg", stem.display()))
}

/// An axis value short enough for a tick: an array by its first entry.
fn tick(v: &str) -> String {
    match v.strip_prefix('[') {
        Some(rest) => format!(
            "[{}, …]",
            rest.split(',')
                .next()
                .unwrap_or("")
                .trim_end_matches(']')
                .trim()
        ),
        None => v.to_string(),
    }
}

/// `sweep plot … --y KEY`: a heat map per variant over the two axes.
#[allow(clippy::too_many_arguments)]
fn heat_map(
    dir: &Path,
    manifest: &Manifest,
    header: &[String],
    rows: &[Vec<String>],
    [xi, yi, mi, vi]: [usize; 4],
    pi: Option<usize>,
    [x, y, metric]: [&String; 3],
) -> Result<String, Error> {
    let distinct = |i: usize| {
        let mut v: Vec<String> = Vec::new();
        for r in rows {
            if !v.contains(&r[i]) {
                v.push(r[i].clone());
            }
        }
        v
    };
    for k in manifest.keys.iter().filter(|k| *k != x && *k != y) {
        let i = header.iter().position(|h| h == k).expect("an axis column");
        if distinct(i).len() > 1 {
            return Err(Error::BadInput(format!(
                "--y: the sweep has a third axis, `{k}`, with several values: a map needs it fixed"
            )));
        }
    }
    let (xs, ys) = (distinct(xi), distinct(yi));
    let mut panels: Vec<crate::HeatPanel> = Vec::new();
    for variant in distinct(vi) {
        let grid = |c: usize| -> Vec<Vec<Option<f64>>> {
            ys.iter()
                .map(|yv| {
                    xs.iter()
                        .map(|xv| {
                            rows.iter()
                                .find(|r| r[vi] == variant && &r[xi] == xv && &r[yi] == yv)
                                .and_then(|r| r[c].parse::<f64>().ok())
                        })
                        .collect()
                })
                .collect()
        };
        panels.push(crate::HeatPanel {
            title: variant.clone(),
            values: grid(mi),
            predicted: pi.map(grid),
        });
    }
    let map = crate::HeatMap {
        caption: format!(
            "{}: {metric}{}",
            manifest.name,
            if pi.is_some() {
                " (the predictor's in brackets)"
            } else {
                ""
            }
        ),
        x_label: x.clone(),
        y_label: y.clone(),
        x_ticks: xs.iter().map(|t| tick(t)).collect(),
        y_ticks: ys.iter().map(|t| tick(t)).collect(),
        panels,
    };
    let stem = dir.join(format!(
        "{metric}_over_{}_and_{}",
        x.replace(['.', '/'], "_"),
        y.replace(['.', '/'], "_")
    ));
    crate::draw_heatmap(&map, &stem).map_err(Error::Figure)?;
    Ok(format!("wrote {}.png and .svg", stem.display()))
}
