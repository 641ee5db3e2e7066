//! Sweep files (`sweeps/<name>.toml`): a base scenario, the variants to run, and axes over any
//! scenario key, expanded into numbered points. A point is a variant and one `--set` override
//! per axis; its index alone decides it (the same numbers whatever the sharding or job count).
//!
//! ```toml
//! name = "alpha-kf"
//! description = "…"
//! scenario = "compress-5mm"            # scenarios/<name>.toml, or a path relative to this file
//! variants = ["joint-a05-loop"]        # all of the scenario's when omitted
//! combine = "product"                  # or "zip" (axes of one length, taken together)
//! [[axes]]
//! key = "controller.alpha"
//! linspace = { start = 0.0, stop = 1.0, num = 5 }   # or values = [...], logspace = {...}
//! [design]                             # instead of a grid: a seeded random or Latin-hypercube
//! kind = "latin_hypercube"             # design of `points` points over uniform ranges
//! points = 16
//! seed = 1
//! ranges = [{ key = "controller.alpha", min = 0.0, max = 1.0 }]
//! stability = false                    # true: also each point's spectral radius
//! ```
//!
//! Points are numbered variant by variant, then along the grid with the last axis fastest (or
//! in the design's order).

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use crate::InputError;

/// How axes combine.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    /// Every combination of the axes' values.
    #[default]
    Product,
    /// The axes' values taken together, index by index (the axes have one length).
    Zip,
}

/// `num` values from `start` to `stop`, both included.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Range {
    pub start: f64,
    pub stop: f64,
    pub num: usize,
}

/// One axis: a scenario key and its values (exactly one of `values`, `linspace`, `logspace`).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    pub key: String,
    #[serde(default)]
    pub values: Option<Vec<toml::Value>>,
    /// Evenly spaced.
    #[serde(default)]
    pub linspace: Option<Range>,
    /// Evenly spaced in the logarithm (`start`, `stop` > 0).
    #[serde(default)]
    pub logspace: Option<Range>,
}

/// A seeded design instead of a grid.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DesignKind {
    /// Independent uniform draws.
    Random,
    /// One draw in each of `points` equal strata of every range, strata paired at random.
    LatinHypercube,
}

/// A uniform range of a design.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DesignRange {
    pub key: String,
    pub min: f64,
    pub max: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    pub kind: DesignKind,
    pub points: usize,
    pub seed: u64,
    pub ranges: Vec<DesignRange>,
}

/// A sweep file as written.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    pub name: String,
    pub description: String,
    /// A scenario name (`scenarios/<name>.toml`) or a path ending in `.toml`, relative to the
    /// sweep file.
    pub scenario: String,
    #[serde(default)]
    pub variants: Vec<String>,
    #[serde(default)]
    pub combine: Combine,
    #[serde(default)]
    pub axes: Vec<AxisSpec>,
    #[serde(default)]
    pub design: Option<DesignSpec>,
    /// Also linearise each point's sampled loop (`run-scenario stability`) and record its
    /// spectral radius (planar filtering laws, compliant object or none).
    #[serde(default)]
    pub stability: bool,
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub index: usize,
    pub variant: String,
    /// `(key, value)` per axis, in the file's order; the value in TOML syntax.
    pub values: Vec<(String, toml::Value)>,
}

impl Point {
    /// The point's `key=value` overrides.
    pub fn overrides(&self) -> Vec<String> {
        self.values
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect()
    }
}

/// A sweep read and expanded.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub spec: SweepSpec,
    pub file: PathBuf,
    /// The sweep file's bytes (hashed into the manifest).
    pub text: String,
    /// The axis keys, in column order.
    pub keys: Vec<String>,
    pub points: Vec<Point>,
}

fn grid(range: &Range, log: bool) -> Vec<f64> {
    let (a, b) = if log {
        (range.start.log10(), range.stop.log10())
    } else {
        (range.start, range.stop)
    };
    (0..range.num)
        .map(|i| {
            let t = if range.num == 1 {
                0.0
            } else {
                i as f64 / (range.num - 1) as f64
            };
            let x = a + (b - a) * t;
            if log { 10f64.powf(x) } else { x }
        })
        .collect()
}

impl SweepSpec {
    /// Reads `path` strictly; returns the spec and the file's text.
    pub fn from_file(path: &Path) -> Result<(Self, String), InputError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(path, "(file)", format!("cannot read: {e}")))?;
        let err = |field: &str, why: String| InputError::new(path, field, why);
        let table: toml::Table =
            toml::from_str(&text).map_err(|e| err("(document)", e.message().to_string()))?;
        let spec = serde_path_to_error::deserialize(toml::Value::Table(table))
            .map_err(|e| err(&e.path().to_string(), e.inner().message().to_string()))?;
        Ok((spec, text))
    }
}

impl Sweep {
    /// The points of `spec` (read from `path`, whose text is `text`) over the variants `all`
    /// of the scenario it names (resolved by the caller).
    pub fn new(
        spec: SweepSpec,
        text: String,
        path: &Path,
        all: &[String],
    ) -> Result<Self, InputError> {
        let err = |field: &str, why: String| InputError::new(path, field, why);
        let variants = if spec.variants.is_empty() {
            all.to_vec()
        } else {
            spec.variants.clone()
        };
        for (k, v) in variants.iter().enumerate() {
            if !all.contains(v) {
                return Err(err(
                    &format!("variants[{k}]"),
                    format!(
                        "`{v}` is not a variant of {} ({})",
                        spec.scenario,
                        all.join(", ")
                    ),
                ));
            }
        }
        let (keys, combos) = match (&spec.design, spec.axes.is_empty()) {
            (Some(_), false) => {
                return Err(err(
                    "design",
                    "give either axes or a design, not both".into(),
                ));
            }
            (None, true) => return Err(err("axes", "no axis and no design".into())),
            (Some(d), true) => design(d).map_err(|(f, why)| err(&f, why))?,
            (None, false) => axes(&spec.axes, spec.combine).map_err(|(f, why)| err(&f, why))?,
        };
        let n = variants.len().checked_mul(combos.len());
        if n.is_none_or(|n| n > MAX_POINTS) {
            let (f, why) = too_many("variants".into(), n);
            return Err(err(&f, why));
        }
        let mut points = Vec::with_capacity(variants.len() * combos.len());
        for v in &variants {
            for c in &combos {
                points.push(Point {
                    index: points.len(),
                    variant: v.clone(),
                    values: keys.iter().cloned().zip(c.iter().cloned()).collect(),
                });
            }
        }
        Ok(Self {
            spec,
            file: path.to_path_buf(),
            text,
            keys,
            points,
        })
    }
}

type Field = (String, String);

/// Most points a sweep may have (a hundred thousand runs is days on a workstation; a typo like
/// `num = 1e9` must be refused, not allocated).
pub const MAX_POINTS: usize = 100_000;

fn too_many(field: String, n: Option<usize>) -> Field {
    let n = n.map_or("more than 2^64".to_string(), |n| n.to_string());
    (
        field,
        format!("{n} points: a sweep may have at most {MAX_POINTS}"),
    )
}

fn axes(
    axes: &[AxisSpec],
    combine: Combine,
) -> Result<(Vec<String>, Vec<Vec<toml::Value>>), Field> {
    let mut keys = Vec::new();
    let mut columns = Vec::new();
    for (k, a) in axes.iter().enumerate() {
        let at = |f: &str| format!("axes[{k}]{f}");
        if a.key.trim().is_empty() {
            return Err((at(".key"), "empty".into()));
        }
        if keys.contains(&a.key) {
            return Err((at(".key"), format!("`{}` is swept twice", a.key)));
        }
        let given = [
            a.values.is_some(),
            a.linspace.is_some(),
            a.logspace.is_some(),
        ];
        if given.iter().filter(|g| **g).count() != 1 {
            return Err((
                at(""),
                "give exactly one of `values`, `linspace`, `logspace`".into(),
            ));
        }
        let values: Vec<toml::Value> = if let Some(v) = &a.values {
            v.clone()
        } else {
            let (range, log, name) = match (&a.linspace, &a.logspace) {
                (Some(r), _) => (r, false, ".linspace"),
                (_, Some(r)) => (r, true, ".logspace"),
                _ => unreachable!("one of them, checked above"),
            };
            if range.num == 0 {
                return Err((at(&format!("{name}.num")), "at least one value".into()));
            }
            if range.num > MAX_POINTS {
                return Err(too_many(at(&format!("{name}.num")), Some(range.num)));
            }
            if !(range.start.is_finite() && range.stop.is_finite()) {
                return Err((at(name), "bounds must be finite".into()));
            }
            if log && !(range.start > 0.0 && range.stop > 0.0) {
                return Err((
                    at(name),
                    format!("bounds must be > 0, got {} and {}", range.start, range.stop),
                ));
            }
            grid(range, log)
                .into_iter()
                .map(toml::Value::Float)
                .collect()
        };
        if values.is_empty() {
            return Err((at(".values"), "empty axis".into()));
        }
        keys.push(a.key.clone());
        columns.push(values);
    }
    let combos = match combine {
        Combine::Zip => {
            let n = columns[0].len();
            if let Some(k) = columns.iter().position(|c| c.len() != n) {
                return Err((
                    format!("axes[{k}]"),
                    format!(
                        "zipped axes need one length: {} values here, {n} on axes[0]",
                        columns[k].len()
                    ),
                ));
            }
            (0..n)
                .map(|i| columns.iter().map(|c| c[i].clone()).collect())
                .collect()
        }
        Combine::Product => {
            let n = columns
                .iter()
                .try_fold(1usize, |n, c| n.checked_mul(c.len()));
            if n.is_none_or(|n| n > MAX_POINTS) {
                return Err(too_many("axes".into(), n));
            }
            let mut out: Vec<Vec<toml::Value>> = vec![Vec::new()];
            for c in &columns {
                out = out
                    .into_iter()
                    .flat_map(|prefix| {
                        c.iter().map(move |v| {
                            let mut p = prefix.clone();
                            p.push(v.clone());
                            p
                        })
                    })
                    .collect();
            }
            out
        }
    };
    Ok((keys, combos))
}

fn design(d: &DesignSpec) -> Result<(Vec<String>, Vec<Vec<toml::Value>>), Field> {
    if d.points == 0 {
        return Err(("design.points".into(), "at least one point".into()));
    }
    if d.points > MAX_POINTS {
        return Err(too_many("design.points".into(), Some(d.points)));
    }
    if d.ranges.is_empty() {
        return Err(("design.ranges".into(), "at least one range".into()));
    }
    for (k, r) in d.ranges.iter().enumerate() {
        if !(r.min.is_finite() && r.max.is_finite() && r.min < r.max) {
            return Err((
                format!("design.ranges[{k}]"),
                format!("needs finite min < max, got {} and {}", r.min, r.max),
            ));
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(d.seed);
    let n = d.points;
    // Unit coordinates per range: uniform draws, or one per stratum in a random order.
    let unit: Vec<Vec<f64>> = d
        .ranges
        .iter()
        .map(|_| match d.kind {
            DesignKind::Random => (0..n).map(|_| rng.random::<f64>()).collect(),
            DesignKind::LatinHypercube => {
                let mut strata: Vec<usize> = (0..n).collect();
                for i in (1..n).rev() {
                    strata.swap(i, rng.random_range(0..=i));
                }
                strata
                    .into_iter()
                    .map(|s| (s as f64 + rng.random::<f64>()) / n as f64)
                    .collect()
            }
        })
        .collect();
    let keys = d.ranges.iter().map(|r| r.key.clone()).collect();
    let combos = (0..n)
        .map(|i| {
            d.ranges
                .iter()
                .zip(&unit)
                .map(|(r, u)| toml::Value::Float(r.min + (r.max - r.min) * u[i]))
                .collect()
        })
        .collect();
    Ok((keys, combos))
}
