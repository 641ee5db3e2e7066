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
    if metric == "grasp_outcome" {
        let Some(yi) = y.and_then(|y| col(y).filter(|_| manifest.keys.contains(y) && y != x))
        else {
            return Err(Error::BadInput(format!(
                "--metric grasp_outcome: a map over two axes: give --y, another axis of the sweep ({})",
                manifest.keys.join(", ")
            )));
        };
        let y = y.expect("checked");
        return outcome_map(dir, &manifest, &header, &rows, [xi, yi], [x, y]);
    }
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

/// A number of a cell, `None` when empty or not a number.
fn number(r: &[String], i: Option<usize>) -> Option<f64> {
    r.get(i?)?.parse().ok()
}

/// `sweep plot … --y KEY --metric grasp_outcome`: the contact grasp's held / slipped / dropped
/// over the two axes with the predictor's boundary drawn over it, a panel per variant and value
/// of the other axes (the slip map's masses side by side); each cell says the outcome (and
/// when), the predictor's, and the pads' mean normal force beside the least that holds.
fn outcome_map(
    dir: &Path,
    manifest: &Manifest,
    header: &[String],
    rows: &[Vec<String>],
    [xi, yi]: [usize; 2],
    [x, y]: [&String; 2],
) -> Result<String, Error> {
    let col = |name: &str| header.iter().position(|h| h == name);
    let (Some(oi), Some(pi)) = (col("grasp_outcome"), col("predicted_grasp_outcome")) else {
        return Err(Error::BadInput(format!(
            "--metric grasp_outcome: {}: no grasp columns (a sweep of a contact object writes them)",
            dir.join("table.csv").display()
        )));
    };
    let (ti, mi) = (col("grasp_time"), col("min_normal_force"));
    let forces: Vec<usize> = (1..)
        .map_while(|k| col(&format!("normal_force_{k}")))
        .collect();
    let vi = col("variant").expect("a variant column");
    let distinct = |key: &dyn Fn(&Vec<String>) -> String| {
        let mut v: Vec<String> = Vec::new();
        for r in rows {
            let k = key(r);
            if !v.contains(&k) {
                v.push(k);
            }
        }
        v
    };
    let others: Vec<usize> = (manifest.keys.iter())
        .filter(|k| *k != x && *k != y)
        .filter_map(|k| col(k))
        .collect();
    let variants = distinct(&|r| r[vi].clone());
    // A facet per variant (when there are several) and value of the other axes.
    let facet = |r: &Vec<String>| {
        let mut parts: Vec<String> = Vec::new();
        if variants.len() > 1 {
            parts.push(r[vi].clone());
        }
        parts.extend(others.iter().map(|&i| format!("{} = {}", header[i], r[i])));
        parts.join(", ")
    };
    let (xs, ys) = (distinct(&|r| r[xi].clone()), distinct(&|r| r[yi].clone()));
    let panels = distinct(&facet)
        .into_iter()
        .map(|f| {
            let at = |xv: &String, yv: &String| {
                rows.iter()
                    .find(|r| facet(r) == f && &r[xi] == xv && &r[yi] == yv)
            };
            let grid = |c: usize| -> Vec<Vec<Option<String>>> {
                (ys.iter())
                    .map(|yv| {
                        (xs.iter())
                            .map(|xv| at(xv, yv).map(|r| r[c].clone()).filter(|s| !s.is_empty()))
                            .collect()
                    })
                    .collect()
            };
            let text = (ys.iter())
                .map(|yv| {
                    (xs.iter())
                        .map(|xv| {
                            at(xv, yv)
                                .map_or_else(Vec::new, |r| cell_text(r, [oi, pi], ti, mi, &forces))
                        })
                        .collect()
                })
                .collect();
            crate::OutcomePanel {
                title: f.clone(),
                outcome: grid(oi),
                predicted: grid(pi),
                text,
            }
        })
        .collect();
    let map = crate::OutcomeMap {
        caption: format!(
            "{}{}: the grasp over {x} × {y}",
            manifest.name,
            match variants.as_slice() {
                [v] => format!(" ({v})"),
                _ => String::new(),
            }
        ),
        x_label: x.clone(),
        y_label: y.clone(),
        x_ticks: xs.iter().map(|t| tick(t)).collect(),
        y_ticks: ys.iter().map(|t| tick(t)).collect(),
        panels,
        note: "each cell: the plant's outcome (when), the predictor's (≠: not the plant's), the pads' mean normal force against the least that holds".into(),
    };
    let stem = dir.join(format!(
        "grasp_outcome_over_{}_and_{}",
        x.replace(['.', '/'], "_"),
        y.replace(['.', '/'], "_")
    ));
    crate::draw_outcome_map(&map, &stem).map_err(Error::Figure)?;
    Ok(format!("wrote {}.png and .svg", stem.display()))
}

/// A cell's lines: the outcome (and when), the predictor's, the pads' mean normal force and the
/// least that holds.
fn cell_text(
    r: &[String],
    [oi, pi]: [usize; 2],
    ti: Option<usize>,
    mi: Option<usize>,
    forces: &[usize],
) -> Vec<String> {
    if r[oi].is_empty() {
        return vec!["did not run".into()];
    }
    let mut lines = vec![match number(r, ti) {
        Some(t) => format!("{} {t:.2} s", r[oi]),
        None => r[oi].clone(),
    }];
    // `≠`: the plant and the predictor disagree (slipped and dropped are both not held).
    let held = |o: &str| o == "held";
    let mark = if held(&r[oi]) == held(&r[pi]) {
        ""
    } else {
        "≠ "
    };
    lines.push(format!("{mark}pred. {}", r[pi]));
    let f: Vec<f64> = forces.iter().filter_map(|&i| number(r, Some(i))).collect();
    if !f.is_empty() {
        let mean = f.iter().sum::<f64>() / f.len() as f64;
        lines.push(match number(r, mi) {
            Some(m) if mean >= m => format!("f_n {mean:.1} ≥ {m:.1} N"),
            Some(m) => format!("f_n {mean:.1} < {m:.1} N"),
            None => format!("f_n {mean:.1} N"),
        });
    }
    lines
}
