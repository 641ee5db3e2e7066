//! Joint friction of eq. (6.4), applied as an explicit joint torque −τ_f(q̇) evaluated from the
//! joint velocity before every Rapier step: on a single free joint (each arm's joint 6, the
//! rest braked, no object) a torque below the Coulomb level holds the joint to the creep speed
//! of the law's linear region, `q̇ = τ / (F_v + F_c/q̇_s) < q̇_s`, and a larger one makes it
//! slide at `q̇ = (τ − F_c) / F_v`, i.e. `F_v q̇ + F_c = τ`.

mod support;

use nalgebra::DVector;
use robot::lock_joints;
use sim::rapier::RapierPlant;
use sim::{ArmPlant, FtSensor, ObjectModel, Plant, PlantConfig};
use support::{ArmStatics, cell, root};

const PERIOD: f64 = 0.002;

/// Both arms with only joint 6 free, at 0, the others braked at the compress-5mm start.
fn wrist_only() -> PlantConfig {
    let cell = cell();
    let start = &cell.start_config;
    let arms = [0, 1].map(|k| {
        let a = &cell.arms[k];
        let free = a.model.joint_index("joint6").expect("joint6");
        let locked: Vec<(usize, f64)> = (0..a.model.dof())
            .filter(|&i| i != free)
            .map(|i| (i, start.q_full[k][i]))
            .collect();
        ArmPlant {
            name: a.name.clone(),
            model: lock_joints(&a.model, &locked).expect("the braked model"),
            base: a.base,
            ee_frame: a.ee_frame,
            q0: DVector::from_element(1, 0.0),
            urdf: Some(root().join("models").join(format!("{}.urdf", a.model.name))),
        }
    });
    let mut c = PlantConfig::new(arms.into(), ObjectModel::None);
    c.ft_sensor = FtSensor::ideal();
    c.friction = true;
    c
}

#[test]
fn coulomb_friction_holds_a_small_torque_and_slides_under_a_large_one() {
    let c = wrist_only();
    let f = [
        c.arms[0].model.joints[0].friction,
        c.arms[1].model.joints[0].friction,
    ];
    // Arm 1: half the Coulomb level; arm 2: twice it.
    let applied = [0.5 * f[0].coulomb, 2.0 * f[1].coulomb];
    let mut st = [ArmStatics::new(&c, 0), ArmStatics::new(&c, 1)];
    let mut plant = RapierPlant::new(&c).expect("the plant builds");
    for _ in 0..(1.0 / PERIOD) as usize {
        let t = plant.truth().clone();
        let tau: Vec<DVector<f64>> = (0..2)
            .map(|k| st[k].gravity(&t.q[k]) + DVector::from_element(1, applied[k]))
            .collect();
        plant.advance_torques(&tau, PERIOD).expect("no divergence");
    }
    let t = plant.truth();
    let creep = applied[0] / (f[0].viscous + f[0].coulomb / f[0].velocity_threshold);
    let slide = (applied[1] - f[1].coulomb) / f[1].viscous;
    let (v1, v2) = (t.qd[0][0], t.qd[1][0]);
    println!(
        "arm 1: τ = {:.2} N·m < F_c = {:.2}: q̇ = {v1:.9} rad/s, (6.4) creep {creep:.9} (q̇_s = {})",
        applied[0], f[0].coulomb, f[0].velocity_threshold
    );
    println!(
        "arm 2: τ = {:.2} N·m > F_c = {:.2}: q̇ = {v2:.9} rad/s, (τ − F_c)/F_v = {slide:.9}",
        applied[1], f[1].coulomb
    );
    assert!(creep < f[0].velocity_threshold);
    assert!(((v1 - creep) / creep).abs() < 1e-6, "{v1} vs {creep}");
    assert!(((v2 - slide) / slide).abs() < 1e-6, "{v2} vs {slide}");
    let balance = f[1].viscous * v2 + f[1].coulomb;
    assert!(((balance - applied[1]) / applied[1]).abs() < 1e-6);
}
