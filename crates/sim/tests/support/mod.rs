//! Shared set-up of the plant tests: the cell of scenarios/cell.toml as plant configurations
//! (ideal F/T sensors), arm statics in W, and a PD + gravity-compensation loop at 2 ms.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use nalgebra::{DVector, Isometry3, Matrix3, Matrix6, Vector6};
use ports::{ArmMeasurement, Measurement};
use robot::{Workspace, gravity};
use scenario::Cell;
use sim::{ArmPlant, FtSensor, ObjectModel, Plant, PlantConfig};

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
        arms: (config.arms.iter())
            .map(|a| ArmMeasurement::zeros(a.model.dof()))
            .collect(),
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
        plant.advance_torques(&tau, PERIOD).expect("no divergence");
        each(plant, &m);
    }
    plant.sense(&mut m);
    m
}

/// Kinetic energy of both arms plus, for a compliant object, the spring's.
pub fn total_energy(
    config: &PlantConfig,
    truth: &sim::Truth,
    spring: Option<&dyn sim::object::HeldObject>,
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

/// The planar cell (joints 2, 3, 5 free on both arms) at the compress-5mm start, eq. (6.6),
/// with ideal F/T sensors; `collisions` loads the arms' URDF collision geometry.
pub fn planar(object: ObjectModel, collisions: bool) -> PlantConfig {
    cell_config(object, collisions, true)
}

/// The spatial cell (13 DOF, every joint free) at the same start.
pub fn spatial(object: ObjectModel, collisions: bool) -> PlantConfig {
    cell_config(object, collisions, false)
}

fn cell_config(object: ObjectModel, collisions: bool, planar: bool) -> PlantConfig {
    let cell = cell();
    let start = &cell.start_config;
    let arms = [0, 1].map(|k| {
        let a = &cell.arms[k];
        ArmPlant {
            name: a.name.clone(),
            model: if planar {
                cell.planar().unwrap().arms[k].model.clone()
            } else {
                a.model.clone()
            },
            base: a.base,
            ee_frame: a.ee_frame,
            q0: if planar {
                DVector::from_row_slice(&start.q_planar[k])
            } else {
                DVector::from_row_slice(&start.q_full[k])
            },
            urdf: collisions.then(|| a.urdf.clone()),
        }
    });
    let mut c = PlantConfig::new(arms.into(), object);
    c.ft_sensor = FtSensor::ideal();
    c
}

/// Robot-side statics of one arm in W: the plants' own [`sim::ArmKinematics`], with the
/// `DVector` calls the tests use.
pub struct ArmStatics(pub sim::ArmKinematics);

impl ArmStatics {
    pub fn new(c: &PlantConfig, k: usize) -> Self {
        Self(sim::ArmKinematics::new(&c.arms[k], &c.gravity))
    }

    pub fn gravity(&mut self, q: &DVector<f64>) -> DVector<f64> {
        self.0.gravity(q.as_slice())
    }

    /// End-effector pose (W); the W-aligned Jacobian is left in `self.0.jac`.
    pub fn kinematics(&mut self, q: &DVector<f64>) -> Isometry3<f64> {
        self.0.update(q.as_slice())
    }

    pub fn kinetic_energy(&mut self, q: &DVector<f64>, qd: &DVector<f64>) -> f64 {
        self.0.kinetic_energy(q.as_slice(), qd.as_slice())
    }
}

/// A sensor-frame wrench back in W axes (moment about the end-effector origin).
pub fn to_world(x: &Isometry3<f64>, w: &Vector6<f64>) -> Vector6<f64> {
    let f = x.rotation * w.fixed_rows::<3>(0).into_owned();
    let m = x.rotation * w.fixed_rows::<3>(3).into_owned();
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// Distance from arm 1's end effector to the centre of the three-arm cell, along its approach
/// axis, m.
pub const THREE_ARM_REACH: f64 = 0.1;

/// Three 6-axis SMART-3 S arms (the cell's arm 1 model, models/smart3s_6ax.toml) at 120° about
/// the vertical line through a centre `c`, their end effectors facing it: arm 1 as in the cell
/// (base W) at its start joints `q_full[0]`, end effector `x_1`; `c = p_1 + ρ z_1` with `z_1` the
/// approach axis of `x_1` and `ρ` = [`THREE_ARM_REACH`]; arm k's base is arm 1's rotated by
/// 120°·(k − 1) about that line, `T(c) Rot_z T(−c)`; every arm has the same joints, so end
/// effector k is `x_1` rotated the same way and its approach axis also points at `c`. Ideal
/// F/T sensors, no collision geometry. Returns the configuration and `c`.
pub fn three_arm(object: ObjectModel) -> (PlantConfig, nalgebra::Vector3<f64>) {
    k_arms(3, object)
}

/// [`three_arm`]'s construction for `arms` arms, 360°/`arms` apart (the cost benches' cell).
pub fn k_arms(arms: usize, object: ObjectModel) -> (PlantConfig, nalgebra::Vector3<f64>) {
    use nalgebra::{Translation3, UnitQuaternion, Vector3};
    let cell = cell();
    let a = &cell.arms[0];
    let q0 = DVector::from_row_slice(&cell.start_config.q_full[0]);
    let arm = |k: usize, base: Isometry3<f64>| ArmPlant {
        name: format!("arm{}", k + 1),
        model: a.model.clone(),
        base,
        ee_frame: a.ee_frame,
        q0: q0.clone(),
        urdf: None,
    };
    let arm1 = arm(0, a.base);
    let g = Vector3::new(0.0, 0.0, -robot::model::STANDARD_GRAVITY);
    let x1 = sim::ArmKinematics::new(&arm1, &g).pose(q0.as_slice());
    let c = x1.translation.vector + THREE_ARM_REACH * (x1.rotation * Vector3::z());
    let turned = (0..arms).map(|k| {
        let turn = UnitQuaternion::from_axis_angle(
            &Vector3::z_axis(),
            2.0 * std::f64::consts::PI * k as f64 / arms as f64,
        );
        let about_c = Translation3::from(c) * turn * Translation3::from(-c);
        arm(k, about_c * a.base)
    });
    let mut config = PlantConfig::new(turned.collect(), object);
    config.ft_sensor = FtSensor::ideal();
    (config, c)
}
