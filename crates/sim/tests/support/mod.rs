//! Shared set-up of the plant tests: the cell of scenarios/cell.toml as plant configurations,
//! and a PD + gravity-compensation loop run at the 2 ms control period.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use nalgebra::{DVector, Matrix3, Matrix6};
use ports::{ArmMeasurement, Measurement};
use robot::{Workspace, gravity};
use scenario::Cell;
use sim::{ArmPlant, ObjectModel, Plant, PlantConfig};

pub const PERIOD: f64 = ports::CONTROL_PERIOD;
/// The thesis' joint-space gains on joints 2, 3, 5 (digest §10).
pub const KP: [f64; 3] = [30e3, 20e3, 6e3];
pub const KD: [f64; 3] = [2000.0, 400.0, 80.0];

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn cell() -> Cell {
    Cell::from_file(&root().join("scenarios/cell.toml"), &root().join("models"))
        .expect("committed cell")
}

/// The planar cell at the compress-5mm start with the given object.
pub fn planar_config(object: ObjectModel) -> PlantConfig {
    let cell = cell();
    let start = cell.start_pose(&cell.start).unwrap();
    let models = ["smart3s_6ax", "smart3s_7ax"];
    let arms = [0, 1].map(|k| {
        let a = &cell.arms[k];
        ArmPlant {
            name: a.name.clone(),
            model: a.planar_model.clone(),
            base: a.base,
            ee_frame: a.ee_frame,
            q0: DVector::from_column_slice(&start.q_planar[k]),
            urdf: Some(root().join(format!("models/{}.urdf", models[k]))),
        }
    });
    PlantConfig::new(arms, object)
}

/// A compliant object with isotropic translational and rotational stiffness.
pub fn compliant(k_lin: f64, k_rot: f64, d_lin: f64, d_rot: f64) -> ObjectModel {
    let diag = |a: f64, b: f64| Matrix6::from_diagonal(&nalgebra::Vector6::new(a, a, a, b, b, b));
    ObjectModel::Compliant {
        stiffness: diag(k_lin, k_rot),
        damping: diag(d_lin, d_rot),
    }
}

/// A rigid object (bronze bars + clamp of the thesis: a few kg), inertia of a 0.1 m bar.
pub fn rigid(mass: f64) -> ObjectModel {
    ObjectModel::Rigid {
        mass,
        inertia: Matrix3::from_diagonal(&nalgebra::Vector3::new(1e-3, 1e-3, 1e-3)) * mass,
        spherical_grasps: false,
    }
}

pub fn measurement(config: &PlantConfig) -> Measurement {
    Measurement {
        time: 0.0,
        arms: [0, 1].map(|k| ArmMeasurement::zeros(config.arms[k].model.dof())),
    }
}

/// Runs `plant` for `duration` under `τ = g(q) + K_p (q_ref − q) − K_d q̇` (planar gains), calling
/// `each` after every period. Returns the last measurement.
pub fn run_pd(
    plant: &mut dyn Plant,
    config: &PlantConfig,
    q_ref: [DVector<f64>; 2],
    duration: f64,
    mut each: impl FnMut(&dyn Plant, &Measurement),
) -> Measurement {
    let mut m = measurement(config);
    let mut ws = [
        Workspace::new(&config.arms[0].model),
        Workspace::new(&config.arms[1].model),
    ];
    let mut tau = [DVector::zeros(3), DVector::zeros(3)];
    let periods = (duration / PERIOD).round() as usize;
    for _ in 0..periods {
        plant.sense(&mut m);
        for k in 0..2 {
            let model = &config.arms[k].model;
            let g = gravity(model, &mut ws[k], m.arms[k].q.as_slice());
            for i in 0..3 {
                tau[k][i] = g[i] + KP[i] * (q_ref[k][i] - m.arms[k].q[i]) - KD[i] * m.arms[k].qd[i];
            }
        }
        plant
            .advance([&tau[0], &tau[1]], PERIOD)
            .expect("no divergence");
        each(plant, &m);
    }
    plant.sense(&mut m);
    m
}

/// The spatial cell (6 + 7 free joints) at the compress-5mm start with the given object.
pub fn spatial_config(object: ObjectModel) -> PlantConfig {
    let cell = cell();
    let start = cell.start_pose(&cell.start).unwrap();
    let models = ["smart3s_6ax", "smart3s_7ax"];
    let arms = [0, 1].map(|k| {
        let a = &cell.arms[k];
        ArmPlant {
            name: a.name.clone(),
            model: a.model.clone(),
            base: a.base,
            ee_frame: a.ee_frame,
            q0: DVector::from_column_slice(&start.q_full[k]),
            urdf: Some(root().join(format!("models/{}.urdf", models[k]))),
        }
    });
    PlantConfig::new(arms, object)
}

/// Kinetic energy of both arms plus, for a compliant object, the spring's.
pub fn total_energy(
    config: &PlantConfig,
    truth: &sim::Truth,
    spring: Option<&sim::object::Spring>,
) -> f64 {
    let kinetic: f64 = (0..2)
        .map(|k| {
            let model = &config.arms[k].model;
            robot::kinetic_energy(
                model,
                &mut Workspace::new(model),
                truth.q[k].as_slice(),
                truth.qd[k].as_slice(),
            )
        })
        .sum();
    kinetic + spring.map_or(0.0, |s| s.energy(&truth.ee[0], &truth.ee[1]))
}
