//! The test cell for the Rapier plant tests: `scenarios/cell.toml` with the models of `models/`.
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::{DVector, Isometry3, Matrix6xX, Vector6};
use robot::{Model, Workspace, forward_kinematics, frame_jacobian};
use scenario::cell::Cell;
use sim::{ArmPlant, FtSensor, ObjectModel, PlantConfig};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn cell() -> Cell {
    let r = root();
    Cell::from_file(&r.join("scenarios/cell.toml"), &r.join("models")).expect("the cell loads")
}

fn urdf_of(model: &Model) -> PathBuf {
    let p = root().join("models").join(format!("{}.urdf", model.name));
    assert!(p.exists(), "{} exists", p.display());
    p
}

/// The planar cell (joints 2, 3, 5 free on both arms) at the compress-5mm start, eq. (6.6).
pub fn planar(object: ObjectModel, collisions: bool) -> PlantConfig {
    let cell = cell();
    let start = cell.start_pose(&cell.start).expect("the start pose");
    let arms = [0, 1].map(|k| {
        let a = &cell.arms[k];
        ArmPlant {
            name: a.name.clone(),
            model: a.planar_model.clone(),
            base: a.base,
            ee_frame: a.ee_frame,
            q0: DVector::from_row_slice(&start.q_planar[k]),
            urdf: collisions.then(|| urdf_of(&a.model)),
        }
    });
    let mut c = PlantConfig::new(arms, object);
    c.ft_sensor = FtSensor::ideal();
    c
}

/// The spatial cell (13 DOF, every joint free) at the same start.
pub fn spatial(object: ObjectModel, collisions: bool) -> PlantConfig {
    let cell = cell();
    let start = cell.start_pose(&cell.start).expect("the start pose");
    let arms = [0, 1].map(|k| {
        let a = &cell.arms[k];
        ArmPlant {
            name: a.name.clone(),
            model: a.model.clone(),
            base: a.base,
            ee_frame: a.ee_frame,
            q0: DVector::from_row_slice(&start.q_full[k]),
            urdf: collisions.then(|| urdf_of(&a.model)),
        }
    });
    let mut c = PlantConfig::new(arms, object);
    c.ft_sensor = FtSensor::ideal();
    c
}

/// Robot-side statics of one arm in W: gravity torques, end-effector pose and W-aligned Jacobian.
pub struct ArmStatics {
    pub model: Model,
    pub ws: Workspace,
    pub base: Isometry3<f64>,
    pub ee: usize,
    pub jac: Matrix6xX<f64>,
}

impl ArmStatics {
    pub fn new(c: &PlantConfig, k: usize) -> Self {
        let a = &c.arms[k];
        let mut model = a.model.clone();
        model.gravity = a.base.rotation.inverse() * c.gravity;
        Self {
            ws: Workspace::new(&model),
            jac: Matrix6xX::zeros(model.dof()),
            base: a.base,
            ee: a.ee_frame,
            model,
        }
    }

    pub fn gravity(&mut self, q: &DVector<f64>) -> DVector<f64> {
        robot::gravity(&self.model, &mut self.ws, q.as_slice()).clone()
    }

    /// End-effector pose (W); fills `self.jac` (W-aligned).
    pub fn kinematics(&mut self, q: &DVector<f64>) -> Isometry3<f64> {
        forward_kinematics(&self.model, &mut self.ws, q.as_slice());
        frame_jacobian(&self.model, &self.ws, self.ee, &mut self.jac);
        let r = self.base.rotation.to_rotation_matrix();
        for c in 0..self.jac.ncols() {
            let lin = r * self.jac.fixed_view::<3, 1>(0, c).into_owned();
            let ang = r * self.jac.fixed_view::<3, 1>(3, c).into_owned();
            self.jac.fixed_view_mut::<3, 1>(0, c).copy_from(&lin);
            self.jac.fixed_view_mut::<3, 1>(3, c).copy_from(&ang);
        }
        self.base * self.ws.frame_placements[self.ee]
    }

    pub fn kinetic_energy(&mut self, q: &DVector<f64>, qd: &DVector<f64>) -> f64 {
        robot::kinetic_energy(&self.model, &mut self.ws, q.as_slice(), qd.as_slice())
    }
}

/// A sensor-frame wrench back in W axes (moment about the end-effector origin).
pub fn to_world(x: &Isometry3<f64>, w: &Vector6<f64>) -> Vector6<f64> {
    let f = x.rotation * w.fixed_rows::<3>(0).into_owned();
    let m = x.rotation * w.fixed_rows::<3>(3).into_owned();
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

pub fn measurement(c: &PlantConfig) -> ports::Measurement {
    ports::Measurement {
        time: 0.0,
        arms: [0, 1].map(|k| ports::ArmMeasurement::zeros(c.arms[k].model.dof())),
    }
}
