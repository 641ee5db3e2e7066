//! `run-scenario plot <log.mcap> <topic.field>…`: any numeric field of the JSON messages of a
//! log against simulated time.

use std::path::Path;

use crate::figure::{Dash, Figure, Panel, Series};

/// `(t, value)` points of `topic.field.path` in the log `bytes` (JSON-encoded channels only).
/// A path is the topic, then the keys into the message, joined by dots: e.g.
/// `/object/wrench.internal_planar.f_x`.
pub fn field_points(bytes: &[u8], spec: &str) -> Result<Vec<(f64, f64)>, String> {
    let stream = mcap::MessageStream::new(bytes).map_err(|e| e.to_string())?;
    let mut topics = std::collections::BTreeSet::new();
    let mut out = Vec::new();
    for m in stream {
        let m = m.map_err(|e| e.to_string())?;
        let topic = &m.channel.topic;
        topics.insert(topic.clone());
        let Some(rest) = spec
            .strip_prefix(topic.as_str())
            .and_then(|r| r.strip_prefix('.'))
        else {
            continue;
        };
        if m.channel.message_encoding != "json" {
            return Err(format!(
                "topic `{topic}` is not JSON-encoded; plot reads JSON topics"
            ));
        }
        let v: serde_json::Value =
            serde_json::from_slice(&m.data).map_err(|e| format!("{topic}: {e}"))?;
        let mut x = &v;
        for key in rest.split('.') {
            x = match x {
                serde_json::Value::Array(a) => key
                    .parse::<usize>()
                    .ok()
                    .and_then(|i| a.get(i))
                    .unwrap_or(&serde_json::Value::Null),
                _ => &x[key],
            };
        }
        let value = x
            .as_f64()
            .ok_or_else(|| format!("`{spec}`: `{rest}` is not a number in {topic} ({x})"))?;
        out.push((m.log_time as f64 * 1e-9, value));
    }
    if out.is_empty() {
        let known: Vec<&str> = topics.iter().map(String::as_str).collect();
        return Err(format!(
            "`{spec}`: no such topic.field in the log (topics: {})",
            known.join(", ")
        ));
    }
    Ok(out)
}

/// A figure of the given fields, one panel each.
pub fn plot_fields(log: &Path, fields: &[String]) -> Result<Figure, String> {
    let bytes = std::fs::read(log).map_err(|e| format!("{}: cannot read: {e}", log.display()))?;
    let panels = fields
        .iter()
        .map(|f| {
            let points = field_points(&bytes, f).map_err(|e| format!("{}: {e}", log.display()))?;
            Ok(Panel {
                title: f.clone(),
                y_label: f.rsplit('.').next().unwrap_or(f).to_string(),
                series: vec![Series {
                    label: String::new(),
                    dash: Dash::Solid,
                    color: 0,
                    points,
                }],
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let caption = log.file_name().map_or_else(
        || log.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    Ok(Figure {
        caption,
        x_label: "t (s, simulated)".into(),
        panels,
    })
}
