//! Where the robot models and the scenarios live, and how a name on the command line finds one.

use std::path::{Path, PathBuf};

use crate::Error;

/// A project folder (`models`, `scenarios`): the one in the current directory when run from a
/// checkout (recognised by `marker`), else the one this binary was built from.
fn project_dir(name: &str, marker: &str) -> PathBuf {
    let local = PathBuf::from(name);
    if local.join(marker).is_file() {
        local
    } else {
        // This crate sits at `crates/runner` of the checkout it was built from.
        let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
        crate_dir.ancestors().nth(2).unwrap_or(crate_dir).join(name)
    }
}

/// The `scenarios/` folder.
pub fn scenarios_dir() -> PathBuf {
    project_dir("scenarios", "cell.toml")
}

/// The `sweeps/` folder.
pub fn sweeps_dir() -> PathBuf {
    project_dir("sweeps", "alpha-kf.toml")
}

/// A sweep given as a name in `sweeps/` or as a path to a `.toml` file.
pub fn resolve_sweep(name: &str) -> Result<PathBuf, Error> {
    resolve(name, "toml", &sweeps_dir(), "sweep")
}

/// The `models/` folder.
pub fn models_dir() -> PathBuf {
    project_dir("models", "smart3s_6ax.toml")
}

/// `name` as a path when it looks like one (`ext` suffix or a folder part), else
/// `<dir>/<name>.<ext>` if that exists; `what` names the thing in the error.
fn resolve(name: &str, ext: &str, dir: &Path, what: &str) -> Result<PathBuf, Error> {
    let as_path = PathBuf::from(name);
    if name.ends_with(&format!(".{ext}")) || as_path.components().count() > 1 {
        return Ok(as_path);
    }
    let p = dir.join(format!("{name}.{ext}"));
    if p.is_file() {
        return Ok(p);
    }
    let known = model_names(dir).join(", ");
    Err(Error::BadInput(format!(
        "{what} `{name}`: no {}/{name}.{ext} (known: {known}; or give a path to a .{ext} file)",
        dir.display()
    )))
}

/// A scenario given as a name in `scenarios/` or as a path to a `.toml` file.
pub fn resolve_scenario(name: &str) -> Result<PathBuf, Error> {
    resolve(name, "toml", &scenarios_dir(), "scenario")
}

/// A robot given as a model name (`smart3s_6ax`) or as a path to a URDF file.
pub fn resolve_urdf(robot: &str) -> Result<PathBuf, Error> {
    resolve(robot, "urdf", &models_dir(), "robot")
}

/// A robot given as a model name — an arm file `models/<name>/arm.toml` (the shipped URDF arms:
/// `panda`, `ur5`, `xarm7`) or a URDF `models/<name>.urdf` (the SMART-3 S;
/// [`robot::model_file`]) — or as a path to an arm file (`.toml`) or a URDF; its model, the
/// file it was read from and what that file gave ([`robot::Model::load`]).
pub fn load_model(robot: &str) -> Result<(robot::LoadedModel, PathBuf), Error> {
    let named = robot::model_file(&models_dir(), robot);
    let path = if robot.ends_with(".toml") {
        PathBuf::from(robot)
    } else if !robot.contains('/') && named.extension().is_some_and(|x| x == "toml") {
        named
    } else {
        resolve_urdf(robot)?
    };
    let loaded = robot::Model::load(&path).map_err(Error::Input)?;
    Ok((loaded, path))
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
