//! Scenario files (`scenarios/<name>.toml`): one experiment of the thesis with its variants.
//!
//! A file is a base run (every key of [`RunSpec`]) plus `[[variants]]`, each a partial table
//! merged over the base (a variant may change a few fields: space, α, force loop, object,
//! plant). `--set key.path=value` overrides apply to every variant. The merged table is then
//! read strictly: unknown fields, wrong types and out-of-range values are errors naming the
//! file, the variant and the field.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::InputError;

/// One run: a variant of a scenario, fully specified.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Variant name (unique in the file).
    pub name: String,
    /// One line on what the run shows.
    pub description: String,
    /// The cell file, relative to the scenario file.
    pub cell: String,
    /// Simulated time, s.
    pub duration: f64,
    /// Window at the end of the run over which steady state is averaged, s.
    #[serde(default = "default_window")]
    pub steady_state_window: f64,
    pub plant: PlantSpec,
    pub object: ObjectSpec,
    pub controller: ControllerSpec,
    /// The task: displacements of the planar cooperative variables from the start.
    pub phases: Vec<PhaseSpec>,
    #[serde(default = "SensorSpec::ati")]
    pub sensor: SensorSpec,
}

fn default_window() -> f64 {
    0.5
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PlantKind {
    Rapier,
    Reference,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    pub kind: PlantKind,
    /// Physics step, s (a divisor of the 2 ms control period).
    pub dt: f64,
    /// Solver substeps per physics step (Rapier).
    #[serde(default = "one")]
    pub substeps: usize,
    /// Joint friction of eq. (6.4).
    #[serde(default = "yes")]
    pub friction: bool,
}

fn one() -> usize {
    1
}

fn yes() -> bool {
    true
}

/// The object: `kind = "none" | "rigid" | "compliant"`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectSpec {
    None,
    Rigid {
        /// kg.
        #[serde(default)]
        mass: f64,
        /// Principal moments about C, absolute-frame axes at the start, kg·m².
        #[serde(default)]
        inertia: [f64; 3],
    },
    Compliant {
        /// Diagonal stiffness in the absolute frame `[x, y, z, rx, ry, rz]`, N/m and N·m/rad.
        stiffness: [f64; 6],
        /// Diagonal damping, N·s/m and N·m·s/rad.
        damping: [f64; 6],
    },
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Space {
    Joint,
    Operational,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    pub space: Space,
    /// Kinetostatic filtering weight, eq. (4.5)/(5.20), in [0, 1].
    pub alpha: f64,
    /// Internal-force loop (4.26)/(5.46).
    pub force_loop: bool,
    /// Gain of the internal-force loop (diagonal, planar), `K_f = k_f I3`.
    #[serde(default = "thesis_kf")]
    pub k_f: f64,
}

fn thesis_kf() -> f64 {
    3.5
}

/// One phase: displacements of the planar cooperative variables over `duration`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PhaseSpec {
    pub duration: f64,
    #[serde(default)]
    pub p_a: [f64; 2],
    #[serde(default)]
    pub theta_a: f64,
    #[serde(default)]
    pub p_r: [f64; 2],
    #[serde(default)]
    pub theta_r: f64,
}

/// F/T sensor options (the ATI F/T 130/10 characteristics are the plant's).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Standard deviation of additive noise per component `[fx, fy, fz, μx, μy, μz]`.
    #[serde(default)]
    pub noise: [f64; 6],
    /// Seed of the noise streams.
    #[serde(default)]
    pub seed: u64,
    /// Range `[force N, moment N·m]` beyond which the readings saturate (the ATI F/T 130/10's
    /// ±130 N, ±10 N·m when omitted).
    #[serde(default = "ati_range")]
    pub range: [f64; 2],
}

fn ati_range() -> [f64; 2] {
    [130.0, 10.0]
}

impl SensorSpec {
    /// The thesis' sensor, noise-free.
    pub fn ati() -> Self {
        Self {
            noise: [0.0; 6],
            seed: 0,
            range: ati_range(),
        }
    }
}

/// A scenario file: its name, its description and the runs of its variants.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub file: PathBuf,
    pub runs: Vec<RunSpec>,
}

impl Scenario {
    /// Reads `path`, merges each variant over the base and applies `overrides` (`key.path=value`,
    /// the value in TOML syntax; a bare word is a string).
    pub fn from_file(path: &Path, overrides: &[String]) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(path, "(file)", format!("cannot read: {e}")))?;
        let err = |field: String, reason: String| InputError::new(path, field, reason);
        let mut base: toml::Table = toml::from_str(&text).map_err(|e| {
            let field = e.span().map_or_else(
                || "(document)".into(),
                |s| {
                    format!(
                        "line {}",
                        text[..s.start.min(text.len())].matches('\n').count() + 1
                    )
                },
            );
            err(field, e.message().to_string())
        })?;
        let take_string = |base: &mut toml::Table, key: &str| -> Result<String, InputError> {
            match base.remove(key) {
                Some(toml::Value::String(s)) => Ok(s),
                Some(other) => Err(err(
                    key.into(),
                    format!("expected a string, got {}", other.type_str()),
                )),
                None => Err(err(key.into(), "missing".into())),
            }
        };
        let name = take_string(&mut base, "name")?;
        let description = take_string(&mut base, "description")?;
        let variants = match base.remove("variants") {
            None => vec![toml::Table::new()],
            Some(toml::Value::Array(items)) if !items.is_empty() => items
                .into_iter()
                .enumerate()
                .map(|(k, v)| match v {
                    toml::Value::Table(t) => Ok(t),
                    other => Err(err(
                        format!("variants[{k}]"),
                        format!("expected a table, got {}", other.type_str()),
                    )),
                })
                .collect::<Result<_, _>>()?,
            Some(_) => {
                return Err(err(
                    "variants".into(),
                    "expected a non-empty array of tables".into(),
                ));
            }
        };
        let mut runs = Vec::new();
        for (k, variant) in variants.into_iter().enumerate() {
            let mut table = base.clone();
            if !variant.contains_key("name") && k == 0 && !base.contains_key("name") {
                table.insert("name".into(), toml::Value::String(name.clone()));
            }
            merge(&mut table, variant);
            for o in overrides {
                apply_override(&mut table, o).map_err(|why| err(format!("--set {o}"), why))?;
            }
            let at = table
                .get("name")
                .and_then(|v| v.as_str())
                .map_or(format!("variants[{k}]"), |n| {
                    format!("variants[{k}] (`{n}`)")
                });
            let run: RunSpec = serde_path_to_error::deserialize(toml::Value::Table(table))
                .map_err(|e| {
                    err(
                        format!("{at}.{}", e.path()),
                        e.inner().message().to_string(),
                    )
                })?;
            validate(&run).map_err(|(field, why)| err(format!("{at}.{field}"), why))?;
            if runs.iter().any(|r: &RunSpec| r.name == run.name) {
                return Err(err(
                    format!("{at}.name"),
                    "two variants with this name".into(),
                ));
            }
            runs.push(run);
        }
        Ok(Self {
            name,
            description,
            file: path.to_path_buf(),
            runs,
        })
    }
}

/// Deep merge: tables merge key by key, anything else is replaced; a table that names another
/// `kind` (another object type) replaces the old one whole.
fn merge(into: &mut toml::Table, from: toml::Table) {
    for (k, v) in from {
        match (into.get_mut(&k), v) {
            (Some(toml::Value::Table(a)), toml::Value::Table(b))
                if b.get("kind").is_none_or(|kind| a.get("kind") == Some(kind)) =>
            {
                merge(a, b)
            }
            (_, v) => {
                into.insert(k, v);
            }
        }
    }
}

fn apply_override(table: &mut toml::Table, text: &str) -> Result<(), String> {
    let (key, raw) = text.split_once('=').ok_or("expected key.path=value")?;
    let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t.remove("v").expect("parsed"),
        Err(_) => toml::Value::String(raw.trim().to_string()),
    };
    let parts: Vec<&str> = key.trim().split('.').collect();
    let mut at = table;
    for p in &parts[..parts.len() - 1] {
        at = at
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| format!("`{p}` is not a table"))?;
    }
    at.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

fn positive(field: &str, v: f64) -> Result<(), (String, String)> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((field.into(), format!("must be finite and > 0, got {v}")))
    }
}

fn validate(run: &RunSpec) -> Result<(), (String, String)> {
    positive("duration", run.duration)?;
    positive("steady_state_window", run.steady_state_window)?;
    if run.steady_state_window > run.duration {
        return Err((
            "steady_state_window".into(),
            format!(
                "{} s is longer than the run ({} s)",
                run.steady_state_window, run.duration
            ),
        ));
    }
    positive("plant.dt", run.plant.dt)?;
    let per_period = ports::CONTROL_PERIOD / run.plant.dt;
    if (per_period - per_period.round()).abs() > 1e-9 {
        return Err((
            "plant.dt".into(),
            format!("{} s does not divide the 2 ms control period", run.plant.dt),
        ));
    }
    if run.plant.substeps == 0 {
        return Err(("plant.substeps".into(), "must be ≥ 1".into()));
    }
    let c = &run.controller;
    if !(0.0..=1.0).contains(&c.alpha) {
        return Err((
            "controller.alpha".into(),
            format!("{} is outside [0, 1]", c.alpha),
        ));
    }
    if !(c.k_f.is_finite() && c.k_f >= 0.0) {
        return Err((
            "controller.k_f".into(),
            format!("must be finite and ≥ 0, got {}", c.k_f),
        ));
    }
    match &run.object {
        ObjectSpec::None => {}
        ObjectSpec::Rigid { mass, inertia } => {
            if !(mass.is_finite() && *mass >= 0.0) {
                return Err((
                    "object.mass".into(),
                    format!("must be finite and ≥ 0, got {mass}"),
                ));
            }
            if inertia.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err((
                    "object.inertia".into(),
                    "principal moments must be finite and ≥ 0".into(),
                ));
            }
        }
        ObjectSpec::Compliant { stiffness, damping } => {
            if let Some(v) = stiffness.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err((
                    "object.stiffness".into(),
                    format!("every entry must be finite and > 0, got {v}"),
                ));
            }
            if let Some(v) = damping.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return Err((
                    "object.damping".into(),
                    format!("every entry must be finite and ≥ 0, got {v}"),
                ));
            }
        }
    }
    for (k, p) in run.phases.iter().enumerate() {
        positive(&format!("phases[{k}].duration"), p.duration)?;
        let all = p.p_a.iter().chain(&p.p_r).chain([&p.theta_a, &p.theta_r]);
        if all.into_iter().any(|v| !v.is_finite()) {
            return Err((format!("phases[{k}]"), "non-finite displacement".into()));
        }
    }
    if run.sensor.range.iter().any(|v| v.is_nan() || *v <= 0.0) {
        return Err((
            "sensor.range".into(),
            format!(
                "force and moment ranges must be > 0, got {:?}",
                run.sensor.range
            ),
        ));
    }
    if run
        .sensor
        .noise
        .iter()
        .any(|v| !(v.is_finite() && *v >= 0.0))
    {
        return Err((
            "sensor.noise".into(),
            "standard deviations must be finite and ≥ 0".into(),
        ));
    }
    Ok(())
}
