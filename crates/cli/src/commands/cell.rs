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

use scenario::{Cell, PlanarSetup, Scenario};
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

/// An arm's frames at the start, W: its base (`xyz`, m; `rpy`, rad, URDF convention) and its
/// end-effector pose (`p`, m; `R`).
#[derive(Debug, Serialize)]
#[allow(non_snake_case)]
pub struct ArmFrames {
    pub base_xyz: [f64; 3],
    pub base_rpy: [f64; 3],
    pub ee_p: [f64; 3],
    pub ee_R: Vec<Vec<f64>>,
}

/// The kinetostatics of a two-arm cell. Poses and matrices in W; `R_r1` = R1ᵀR2 and `p_r1` in
/// frame 1; `W`, `V_pinv`, `Phi` for the object point C at the midpoint of the two end-effector
/// frames.
#[derive(Debug, Serialize)]
#[allow(non_snake_case)]
pub struct TwoArms {
    pub p_a: [f64; 3],
    pub R_a: Vec<Vec<f64>>,
    pub p_r: [f64; 3],
    pub R_r1: Vec<Vec<f64>>,
    pub p_r1: [f64; 3],
    pub W: Vec<Vec<f64>>,
    pub V_pinv: Vec<Vec<f64>>,
    pub Phi: Vec<Vec<f64>>,
}

/// What the command prints: every cell's arms at the start; a two-arm cell's kinetostatics
/// (flattened into the report, as before N-arm cells); a planar cell's planar variables.
#[derive(Debug, Serialize)]
pub struct Report {
    pub scenario: String,
    pub arms: Vec<String>,
    pub q: Vec<Vec<f64>>,
    pub frames: Vec<ArmFrames>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub two_arms: Option<TwoArms>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planar: Option<Planar>,
    /// Largest difference between `planar` and the scenario's start pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_residual: Option<f64>,
}

fn rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

/// The planar cooperative variables of the end-effector poses, angles unwrapped next to the
/// target's so that ϑ_r = π stays π (the two frames face each other).
pub fn planar_of(
    planar: &PlanarSetup,
    ee: &[nalgebra::Isometry3<f64>],
    target: &PlanarCooperative,
) -> PlanarCooperative {
    let reference = [
        target.theta_a - 0.5 * target.theta_r,
        target.theta_a + 0.5 * target.theta_r,
    ];
    let poses = [0, 1].map(|k| {
        let mut p = planar_pose(&ee[k], &planar.plane, planar.ee_axis);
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
    let frames = (cell.arms.iter().zip(&start.ee))
        .map(|(a, x)| {
            let (r, p, y) = a.base.rotation.euler_angles();
            ArmFrames {
                base_xyz: a.base.translation.vector.into(),
                base_rpy: [r, p, y],
                ee_p: x.translation.vector.into(),
                ee_R: rows(x.rotation.to_rotation_matrix().matrix()),
            }
        })
        .collect();
    let two_arms = match &start.ee[..] {
        [x1, x2] => {
            let xa = absolute_pose(x1, x2);
            let rel = relative_pose(x1, x2);
            let c = xa.translation.vector;
            let grasp = Grasp::from_positions(&x1.translation.vector, &x2.translation.vector, &c);
            Some(TwoArms {
                p_a: c.into(),
                R_a: rows(xa.rotation.to_rotation_matrix().matrix()),
                p_r: relative_position(x1, x2).into(),
                R_r1: rows(rel.rotation.to_rotation_matrix().matrix()),
                p_r1: rel.translation.vector.into(),
                W: rows(&grasp_matrix(&grasp)),
                V_pinv: rows(&internal_basis_left_inverse(&grasp)),
                Phi: rows(&phi_matrix(&grasp)),
            })
        }
        _ => None,
    };
    let (planar, start_residual) = match &cell.planar {
        Some(setup) => {
            let planar = planar_of(setup, &start.ee, &setup.start);
            let t = &setup.start;
            let residual = [
                (planar.p_a - t.p_a).amax(),
                (planar.theta_a - t.theta_a).abs(),
                (planar.p_r - t.p_r).amax(),
                (planar.theta_r - t.theta_r).abs(),
            ]
            .into_iter()
            .fold(0.0, f64::max);
            let planar = Planar {
                p_a: planar.p_a.into(),
                theta_a: planar.theta_a,
                p_r: planar.p_r.into(),
                theta_r: planar.theta_r,
            };
            (Some(planar), Some(residual))
        }
        None => (None, None),
    };
    Ok(Report {
        scenario: args.scenario.clone(),
        arms: cell.arms.iter().map(|a| a.name.clone()).collect(),
        q: start.q_full.to_vec(),
        frames,
        two_arms,
        planar,
        start_residual,
    })
}

pub fn run(args: &Args) -> Result<(), Error> {
    let r = report(args)?;
    if args.json {
        super::print_json(&r);
        return Ok(());
    }
    let line = |v: &[f64]| super::columns(v, 10);
    println!(
        "scenario {}: initial configuration ({} arms)",
        r.scenario,
        r.arms.len()
    );
    for ((name, q), f) in r.arms.iter().zip(&r.q).zip(&r.frames) {
        println!("  q {name}: {}", line(q));
        println!(
            "    base xyz = {}  rpy = {}",
            line(&f.base_xyz),
            line(&f.base_rpy)
        );
        let z: Vec<f64> = f.ee_R.iter().map(|row| row[2]).collect();
        println!("    ee   p   = {}  z axis = {}", line(&f.ee_p), line(&z));
    }
    if let Some(t) = &r.two_arms {
        println!("\nabsolute  p_a = {}   R_a =", line(&t.p_a));
        t.R_a.iter().for_each(|row| println!("    {}", line(row)));
        println!(
            "relative  p_r = {} (W)   p_r¹ = {} (frame 1)   R_r¹ =",
            line(&t.p_r),
            line(&t.p_r1)
        );
        t.R_r1.iter().for_each(|row| println!("    {}", line(row)));
    }
    if let (Some(p), Some(residual)) = (&r.planar, r.start_residual) {
        println!(
            "\nplanar (6.1): p_a = [{:.6}, {:.6}]  ϑ_a = {:.6}  p_r = [{:.6}, {:.6}]  ϑ_r = {:.6}   (residual vs start {:.1e})",
            p.p_a[0], p.p_a[1], p.theta_a, p.p_r[0], p.p_r[1], p.theta_r, residual
        );
    }
    if let Some(t) = &r.two_arms {
        println!("\ngrasp matrix W (6×12):");
        t.W.iter().for_each(|row| println!("    {}", line(row)));
        println!("V† (6×12, internal wrench h_int = V† h):");
        t.V_pinv
            .iter()
            .for_each(|row| println!("    {}", line(row)));
        println!("Φ = U T⁻¹ (12×12): see --json");
    }
    Ok(())
}
