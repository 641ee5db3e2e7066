//! `run-scenario gen-urdf`: models/<name>.toml → models/<name>.urdf.

use std::path::PathBuf;

use robot::spec::RobotSpec;

use runner::paths::{model_names, models_dir};
use runner::{Error, FileAction};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder holding the model specifications (default: the checkout's models/).
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// Do not write: fail (exit 2) if a committed URDF differs from a fresh generation.
    #[arg(long)]
    pub check: bool,
}

pub fn run(args: &Args) -> Result<(), Error> {
    let dir = args.models.clone().unwrap_or_else(models_dir);
    let names = model_names(&dir);
    if names.is_empty() {
        return Err(Error::BadInput(format!(
            "{}: no <name>.toml model specifications",
            dir.display()
        )));
    }
    for name in names {
        let spec_path = dir.join(format!("{name}.toml"));
        let spec = RobotSpec::from_file(&spec_path)?;
        if spec.name != name {
            return Err(Error::BadInput(format!(
                "{}: name: `{}` differs from the file name `{name}`",
                spec_path.display(),
                spec.name
            )));
        }
        let urdf = robot::generate_urdf(&spec);
        let out = dir.join(format!("{name}.urdf"));
        if args.check {
            let current = std::fs::read_to_string(&out).unwrap_or_default();
            if current != urdf {
                return Err(Error::BadInput(format!(
                    "{}: out of date with {}: run `run-scenario gen-urdf`",
                    out.display(),
                    spec_path.display()
                )));
            }
            println!("{}: up to date", out.display());
        } else {
            std::fs::write(&out, urdf).map_err(Error::file(&out, FileAction::Write))?;
            println!("wrote {}", out.display());
        }
    }
    Ok(())
}
