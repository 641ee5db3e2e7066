//! Where the robot models live, and how a name on the command line finds one.

use std::path::{Path, PathBuf};

use crate::CliError;

/// The `scenarios/` folder, found like [`models_dir`].
pub fn scenarios_dir() -> PathBuf {
    let local = PathBuf::from("scenarios");
    if local.join("cell.toml").is_file() {
        local
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
    }
}

/// A scenario given as a name in `scenarios/` or as a path to a `.toml` file.
pub fn resolve_scenario(name: &str) -> Result<PathBuf, CliError> {
    let as_path = PathBuf::from(name);
    if name.ends_with(".toml") || as_path.components().count() > 1 {
        return Ok(as_path);
    }
    let p = scenarios_dir().join(format!("{name}.toml"));
    if p.is_file() {
        Ok(p)
    } else {
        let known = model_names(&scenarios_dir()).join(", ");
        Err(CliError::BadInput(format!(
            "scenario `{name}`: no scenarios/{name}.toml (known: {known})"
        )))
    }
}

/// The `models/` folder: `./models` when run from a checkout, else the one this binary was
/// built from.
pub fn models_dir() -> PathBuf {
    let local = PathBuf::from("models");
    if local.join("smart3s_6ax.toml").is_file() {
        local
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models")
    }
}

/// A robot given as a model name (`smart3s_6ax`) or as a path to a URDF file.
pub fn resolve_urdf(robot: &str) -> Result<PathBuf, CliError> {
    let as_path = PathBuf::from(robot);
    if robot.ends_with(".urdf") || as_path.components().count() > 1 {
        return Ok(as_path);
    }
    let p = models_dir().join(format!("{robot}.urdf"));
    if p.is_file() {
        Ok(p)
    } else {
        let known = model_names(&models_dir()).join(", ");
        Err(CliError::BadInput(format!(
            "robot `{robot}`: no model of that name (known: {known}; or give a path to a .urdf file)"
        )))
    }
}

/// Names of the model specifications (`models/<name>.toml`), sorted.
pub fn model_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            if p.extension()? != "toml" {
                return None;
            }
            Some(p.file_stem()?.to_string_lossy().into_owned())
        })
        .collect();
    names.sort();
    names
}
