//! `run-scenario model`: a frame's pose, Jacobian, g(q) and M(q) at a configuration.

use nalgebra::Matrix6xX;
use robot::{Workspace, crba, forward_kinematics, frame_jacobian, gravity};
use serde::Serialize;

use runner::Error;
use runner::paths::load_model;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A model of models/ (`smart3s_6ax`, `smart3s_7ax`, `panda`, `ur5`, `xarm7`), or a path to a
    /// URDF or an arm file (`arm.toml`).
    pub robot: String,
    /// Joint positions, comma-separated, in chain order (rad; m for the slide), e.g. `0,0.5,0,0,0,0`.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_delimiter = ',',
        required = true
    )]
    pub q: Vec<f64>,
    /// Frame whose pose and Jacobian are printed (default: `ee`, or the arm file's tip).
    #[arg(long)]
    pub frame: Option<String>,
    /// Machine-readable output: {joint_names, frame, q, pose, jacobian, gravity, mass_matrix}.
    #[arg(long)]
    pub json: bool,
}

/// What the command prints. `pose` is the 4×4 homogeneous transform of the frame in the base
/// frame, row-major; `jacobian` the 6×n geometric Jacobian (world-aligned, linear rows first).
#[derive(Debug, Serialize)]
pub struct Report {
    pub robot: String,
    pub joint_names: Vec<String>,
    pub frame: String,
    pub q: Vec<f64>,
    pub pose: Vec<Vec<f64>>,
    pub jacobian: Vec<Vec<f64>>,
    pub gravity: Vec<f64>,
    pub mass_matrix: Vec<Vec<f64>>,
}

pub fn report(args: &Args) -> Result<Report, Error> {
    let (robot::LoadedModel { model, tip, .. }, _) = load_model(&args.robot)?;
    let frame_name = (args.frame.clone())
        .or_else(|| model.frame_index("ee").is_none().then_some(tip).flatten())
        .unwrap_or_else(|| "ee".into());
    let n = model.dof();
    if args.q.len() != n {
        return Err(Error::BadInput(format!(
            "--q: {} values given, `{}` has {n} joints ({})",
            args.q.len(),
            model.name,
            model.joint_names().join(", ")
        )));
    }
    if let Some(v) = args.q.iter().find(|v| !v.is_finite()) {
        return Err(Error::BadInput(format!("--q: {v} is not a finite number")));
    }
    let frame = model.frame_index(&frame_name).ok_or_else(|| {
        let names: Vec<&str> = model.frames.iter().map(|f| f.name.as_str()).collect();
        Error::BadInput(format!(
            "--frame: `{}` is not a frame of `{}` (frames: {})",
            frame_name,
            model.name,
            names.join(", ")
        ))
    })?;
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &args.q);
    let pose = ws.frame_placements[frame].to_homogeneous();
    let mut j = Matrix6xX::zeros(n);
    frame_jacobian(&model, &ws, frame, &mut j);
    let g = gravity(&model, &mut ws, &args.q).iter().copied().collect();
    let m = crba(&model, &mut ws, &args.q);
    let rows = |r: usize, c: usize, f: &dyn Fn(usize, usize) -> f64| {
        (0..r).map(|i| (0..c).map(|k| f(i, k)).collect()).collect()
    };
    Ok(Report {
        robot: model.name.clone(),
        joint_names: model.joint_names().iter().map(|s| s.to_string()).collect(),
        frame: frame_name,
        q: args.q.clone(),
        pose: rows(4, 4, &|i, k| pose[(i, k)]),
        jacobian: rows(6, n, &|i, k| j[(i, k)]),
        gravity: g,
        mass_matrix: rows(n, n, &|i, k| m[(i, k)]),
    })
}

pub fn run(args: &Args) -> Result<(), Error> {
    let r = report(args)?;
    if args.json {
        super::print_json(&r);
        return Ok(());
    }
    let line = |v: &[f64]| super::columns(v, 11);
    println!(
        "robot {}  frame {}  joints {}",
        r.robot,
        r.frame,
        r.joint_names.join(" ")
    );
    println!("q        {}", line(&r.q));
    println!("\npose (4×4, base frame):");
    r.pose.iter().for_each(|row| println!("  {}", line(row)));
    println!(
        "\njacobian (6×{}, world-aligned; rows vx vy vz wx wy wz):",
        r.q.len()
    );
    r.jacobian
        .iter()
        .for_each(|row| println!("  {}", line(row)));
    println!(
        "\ngravity g(q) (N·m; N for a slide):\n  {}",
        line(&r.gravity)
    );
    println!("\nmass matrix M(q) (reflected motor inertia included):");
    r.mass_matrix
        .iter()
        .for_each(|row| println!("  {}", line(row)));
    Ok(())
}
