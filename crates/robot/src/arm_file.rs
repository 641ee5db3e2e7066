//! An arm given by a URDF and the part of it that moves: an *arm file*
//! (`models/<name>/arm.toml`), so that a URDF as its maker ships it — a gripper's fingers, a
//! `world` link — is used as it is.
//!
//! ```toml
//! urdf = "panda.urdf"          # relative to the arm file
//! tip = "panda_hand_tcp"       # the chain runs from the root link to this link
//! [held]                       # joints off the chain, held at these positions (rad, m)
//! panda_finger_joint1 = 0.02
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::ModelError;
use crate::model::Model;
use crate::urdf_load::Chain;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmFileSpec {
    urdf: String,
    #[serde(default)]
    tip: Option<String>,
    #[serde(default)]
    held: BTreeMap<String, f64>,
}

/// A read arm file: its URDF and the chain of it that is the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmFile {
    pub urdf: PathBuf,
    pub chain: Chain,
}

impl ArmFile {
    pub fn read(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::new(path, "(file)", format!("cannot read: {e}")))?;
        let spec: ArmFileSpec = toml::from_str(&text).map_err(|e| {
            let field = e.span().map_or("(document)".to_string(), |s| {
                format!(
                    "line {}",
                    text[..s.start.min(text.len())].matches('\n').count() + 1
                )
            });
            ModelError::new(path, field, e.message().to_string())
        })?;
        let urdf = path.parent().unwrap_or(Path::new(".")).join(&spec.urdf);
        if !urdf.is_file() {
            return Err(ModelError::new(
                path,
                "urdf",
                format!(
                    "`{}`: no such file (relative to the arm file)",
                    urdf.display()
                ),
            ));
        }
        Ok(Self {
            urdf,
            chain: Chain {
                tip: spec.tip,
                held: spec.held,
            },
        })
    }

    /// The arm's model; errors in the URDF name the URDF, errors of the chain (`tip`,
    /// `held.<joint>`) the arm file.
    pub fn model(&self, path: &Path) -> Result<Model, ModelError> {
        Model::from_urdf_file_chain(&self.urdf, &self.chain).map_err(|e| {
            if e.file == self.urdf && (e.field == "tip" || e.field.starts_with("held.")) {
                ModelError {
                    file: path.to_path_buf(),
                    ..e
                }
            } else {
                e
            }
        })
    }
}

/// A model and where it came from ([`Model::load`]).
#[derive(Debug, Clone)]
pub struct LoadedModel {
    pub model: Model,
    /// The URDF it was read from (an arm file's `urdf`): the whole tree, for the viewers and
    /// the collision geometry.
    pub urdf: PathBuf,
    /// The arm file's tip, if any.
    pub tip: Option<String>,
}

impl Model {
    /// A model from an arm file (`.toml`) or a URDF (any other name: the whole tree, which must
    /// be one serial chain).
    pub fn load(path: &Path) -> Result<LoadedModel, ModelError> {
        if path.extension().is_some_and(|x| x == "toml") {
            let arm = ArmFile::read(path)?;
            Ok(LoadedModel {
                model: arm.model(path)?,
                tip: arm.chain.tip.clone(),
                urdf: arm.urdf,
            })
        } else {
            Ok(LoadedModel {
                model: Model::from_urdf_file(path)?,
                urdf: path.to_path_buf(),
                tip: None,
            })
        }
    }
}

/// The file of the model named `name` in `models_dir`: its arm file `<name>/arm.toml` when it
/// has one (the URDF arms), else its URDF `<name>.urdf` (the SMART-3 S; it may not exist: the
/// caller says so).
pub fn model_file(models_dir: &Path, name: &str) -> PathBuf {
    let arm = models_dir.join(name).join("arm.toml");
    if arm.is_file() {
        arm
    } else {
        models_dir.join(format!("{name}.urdf"))
    }
}
