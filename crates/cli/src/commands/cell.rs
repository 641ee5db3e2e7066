//! `run-scenario cell`: the kinetostatic picture of a scenario's initial configuration.

use cooperative::Grasp;
use cooperative::absolute_pose::absolute_pose;
use cooperative::grasp_matrix::grasp_matrix;
use cooperative::internal_wrench::internal_basis_left_inverse;
use cooperative::planar::{PlanarCooperative, planar_cooperative, planar_pose, unwrap_angle};
use cooperative::relative_pose::{relative_pose, relative_position};
use cooperative::task_space::phi_matrix;
use nalgebra::{Dim, Matrix, RawStorage};
use std::path::{Path, PathBuf};

use scenario::{Cell, Scenario};
use serde::Serialize;

use runner::Error;
use runner::paths::{models_dir, resolve_scenario};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scenario (its variants' cell and start) or a cell file: a name in scenarios/ (`cell`
    /// for the bare layout) or a path to a .toml file.
    pub scenario: String,
    /// Machine-readable output.
    #[arg(long)]
    pub json: bool,
}

/// The planar cooperative variables (6.1), planar frame; angles in rad.
#[derive(Debug, Serialize)]
pub struct Planar {
    pub p_a: [f64; 2],
    pub theta_a: f64,
    pub p_r: [f64; 2],
    pub theta_r: f64,
}

/// What the command prints. Poses and matrices in W; `R_r1` = R1ᵀR2 and `p_r1` in frame 1;
/// `W`, `V_pinv`, `Phi` for the object point C at the midpoint of the two end-effector frames.
#[derive(Debug, Serialize)]
#[allow(non_snake_case)]
pub struct Report {
    pub scenario: String,
    pub arms: Vec<String>,
    pub q: Vec<Vec<f64>>,
    pub p_a: [f64; 3],
    pub R_a: Vec<Vec<f64>>,
    pub p_r: [f64; 3],
    pub R_r1: Vec<Vec<f64>>,
    pub p_r1: [f64; 3],
    pub planar: Planar,
    /// Largest difference between `planar` and the scenario's start pose.
    pub start_residual: f64,
    pub W: Vec<Vec<f64>>,
    pub V_pinv: Vec<Vec<f64>>,
    pub Phi: Vec<Vec<f64>>,
}

fn rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

/// The planar cooperative variables of the end-effector poses, angles unwrapped next to the
/// target's so that ϑ_r = π stays π (the two frames face each other).
pub fn planar_of(
    cell: &Cell,
    ee: &[nalgebra::Isometry3<f64>],
    target: &PlanarCooperative,
) -> PlanarCooperative {
    let reference = [
        target.theta_a - 0.5 * target.theta_r,
        target.theta_a + 0.5 * target.theta_r,
    ];
    let poses = [0, 1].map(|k| {
        let mut p = planar_pose(&ee[k], &cell.plane, cell.ee_axis);
        p.theta = unwrap_angle(p.theta, reference[k]);
        p
    });
    planar_cooperative(&poses[0], &poses[1])
}

/// The cell file `path` names: itself when it is a cell file, else (a scenario) the `cell` its
/// variants refer to, which must be one.
fn cell_file(path: &Path) -> Result<PathBuf, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::BadInput(format!("{}: cannot read: {e}", path.display())))?;
    let is_scenario = toml::from_str::<toml::Table>(&text)
        .is_ok_and(|t| t.contains_key("variants") || t.contains_key("cell"));
    if !is_scenario {
        return Ok(path.to_path_buf());
    }
    let scenario = Scenario::from_file(path, &[])?;
    let mut cells = scenario.runs.iter().map(|r| r.cell_file(path));
    let first = cells
        .next()
        .ok_or_else(|| Error::BadInput(format!("{}: variants: none", path.display())))?;
    if let Some(other) = cells.find(|c| c != &first) {
        return Err(Error::BadInput(format!(
            "{}: cell: the variants use different cells ({} and {}): give the cell file",
            path.display(),
            first.display(),
            other.display()
        )));
    }
    Ok(first)
}

pub fn report(args: &Args) -> Result<Report, Error> {
    let path = cell_file(&resolve_scenario(&args.scenario)?)?;
    let cell = Cell::from_file(&path, &models_dir())?;
    let start = &cell.start_config;
    let (x1, x2) = (start.ee[0], start.ee[1]);
    let xa = absolute_pose(&x1, &x2);
    let rel = relative_pose(&x1, &x2);
    let pr = relative_position(&x1, &x2);
    let c = xa.translation.vector;
    let grasp = Grasp::from_positions(&x1.translation.vector, &x2.translation.vector, &c);
    let planar = planar_of(&cell, &start.ee, &cell.start);
    let t = &cell.start;
    let start_residual = [
        (planar.p_a - t.p_a).amax(),
        (planar.theta_a - t.theta_a).abs(),
        (planar.p_r - t.p_r).amax(),
        (planar.theta_r - t.theta_r).abs(),
    ]
    .into_iter()
    .fold(0.0, f64::max);
    Ok(Report {
        scenario: args.scenario.clone(),
        arms: cell.arms.iter().map(|a| a.name.clone()).collect(),
        q: start.q_full.to_vec(),
        p_a: c.into(),
        R_a: rows(xa.rotation.to_rotation_matrix().matrix()),
        p_r: pr.into(),
        R_r1: rows(rel.rotation.to_rotation_matrix().matrix()),
        p_r1: rel.translation.vector.into(),
        planar: Planar {
            p_a: planar.p_a.into(),
            theta_a: planar.theta_a,
            p_r: planar.p_r.into(),
            theta_r: planar.theta_r,
        },
        start_residual,
        W: rows(&grasp_matrix(&grasp)),
        V_pinv: rows(&internal_basis_left_inverse(&grasp)),
        Phi: rows(&phi_matrix(&grasp)),
    })
}

pub fn run(args: &Args) -> Result<(), Error> {
    let r = report(args)?;
    if args.json {
        super::print_json(&r);
        return Ok(());
    }
    let line = |v: &[f64]| super::columns(v, 10);
    println!("scenario {}: initial configuration", r.scenario);
    for (name, q) in r.arms.iter().zip(&r.q) {
        println!("  q {name}: {}", line(q));
    }
    println!("\nabsolute  p_a = {}   R_a =", line(&r.p_a));
    r.R_a.iter().for_each(|row| println!("    {}", line(row)));
    println!(
        "relative  p_r = {} (W)   p_r¹ = {} (frame 1)   R_r¹ =",
        line(&r.p_r),
        line(&r.p_r1)
    );
    r.R_r1.iter().for_each(|row| println!("    {}", line(row)));
    let p = &r.planar;
    println!(
        "\nplanar (6.1): p_a = [{:.6}, {:.6}]  ϑ_a = {:.6}  p_r = [{:.6}, {:.6}]  ϑ_r = {:.6}   (residual vs start {:.1e})",
        p.p_a[0], p.p_a[1], p.theta_a, p.p_r[0], p.p_r[1], p.theta_r, r.start_residual
    );
    println!("\ngrasp matrix W (6×12):");
    r.W.iter().for_each(|row| println!("    {}", line(row)));
    println!("V† (6×12, internal wrench h_int = V† h):");
    r.V_pinv
        .iter()
        .for_each(|row| println!("    {}", line(row)));
    println!("Φ = U T⁻¹ (12×12): see --json");
    Ok(())
}
