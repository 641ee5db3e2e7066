//! The reference integrator on the real models: statics, closure, weight, compliance, energy,
//! friction, saturation and divergence, each against theory.

mod support;

use nalgebra::{DVector, Vector3, Vector6};
use robot::{Workspace, gravity, kinetic_energy, lock_joints};
use sim::object::HeldObject;
use sim::object::Spring;
use sim::reference::ReferencePlant;
use sim::{DivergenceCause, FtSensor, ObjectModel, Plant};
use support::{PERIOD, compliant, measurement, planar, rigid, run_pd};

fn start(config: &sim::PlantConfig) -> [DVector<f64>; 2] {
    [config.arms[0].q0.clone(), config.arms[1].q0.clone()]
}

#[test]
fn gravity_compensation_holds_a_configuration() {
    let config = planar(ObjectModel::None, true);
    let mut plant = ReferencePlant::new(&config).unwrap();
    let tau = [0, 1].map(|k| {
        gravity(
            &config.arms[k].model,
            &mut Workspace::new(&config.arms[k].model),
            config.arms[k].q0.as_slice(),
        )
        .clone()
    });
    for _ in 0..2500 {
        plant.advance_torques(&tau, PERIOD).unwrap();
    }
    let drift = (0..2)
        .map(|k| (&plant.truth().q[k] - &config.arms[k].q0).amax())
        .fold(0.0, f64::max);
    println!("drift over 5 s under gravity compensation: {drift:.2e} rad");
    assert!(drift < 1e-9);
}

#[test]
fn rigid_loop_keeps_its_closure_carries_the_weight_and_balances_the_statics() {
    let mass = 3.0;
    let mut config = planar(rigid(mass), true);
    config.ft_sensor = FtSensor::ideal();
    let mut plant = ReferencePlant::new(&config).unwrap();
    let mut worst = (0.0f64, 0.0f64);
    let m = run_pd(&mut plant, &config, start(&config), 5.0, |p, _| {
        let (a, b) = p.truth().closure_residual;
        worst = (worst.0.max(a), worst.1.max(b));
    });
    println!(
        "closure residual over 5 s: {:.2e} m, {:.2e} rad",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-6 && worst.1 < 1e-5);
    // External wrench at C from the sensed wrenches (sensor frames → W): it holds the weight up.
    let t = plant.truth();
    let h = [0, 1].map(|k| {
        let r = t.ee[k].rotation;
        let w = &m.arms[k].wrench;
        Vector6::from_iterator(
            (r * w.fixed_rows::<3>(0).into_owned())
                .iter()
                .chain((r * w.fixed_rows::<3>(3).into_owned()).iter())
                .copied(),
        )
    });
    let c = 0.5 * (t.ee[0].translation.vector + t.ee[1].translation.vector);
    let grasp = cooperative::Grasp::from_positions(
        &t.ee[0].translation.vector,
        &t.ee[1].translation.vector,
        &c,
    );
    let mut stacked = cooperative::Vector12::zeros();
    stacked.fixed_rows_mut::<6>(0).copy_from(&h[0]);
    stacked.fixed_rows_mut::<6>(6).copy_from(&h[1]);
    let ext = cooperative::grasp_matrix::external_wrench(&grasp, &stacked);
    let weight = Vector3::new(0.0, 0.0, mass * robot::model::STANDARD_GRAVITY);
    let err = (ext.fixed_rows::<3>(0) - weight).norm() / weight.norm();
    println!(
        "external force {} vs weight {}: relative error {err:.2e}",
        ext.fixed_rows::<3>(0).transpose(),
        weight.transpose()
    );
    assert!(err < 1e-3);
    // Statics of each arm: J_iᵀ h_i = τ_i − g_i (eq. (2.50) at rest).
    let mut plant_ws = [
        Workspace::new(&config.arms[0].model),
        Workspace::new(&config.arms[1].model),
    ];
    for k in 0..2 {
        let model = &config.arms[k].model;
        let q = t.q[k].as_slice();
        robot::forward_kinematics(model, &mut plant_ws[k], q);
        let mut j = nalgebra::Matrix6xX::zeros(3);
        robot::frame_jacobian(model, &plant_ws[k], config.arms[k].ee_frame, &mut j);
        let r = config.arms[k].base.rotation;
        let hb = Vector6::from_iterator(
            (r.inverse() * h[k].fixed_rows::<3>(0).into_owned())
                .iter()
                .chain((r.inverse() * h[k].fixed_rows::<3>(3).into_owned()).iter())
                .copied(),
        );
        let jt_h = j.transpose() * hb;
        let g = gravity(model, &mut plant_ws[k], q).clone();
        let rhs = &t.torque[k] - g;
        let rel = (&jt_h - &rhs).norm() / rhs.norm();
        println!("arm {k}: |Jᵀh − (τ − g)| / |τ − g| = {rel:.2e}");
        assert!(rel < 1e-6);
    }
}

#[test]
fn compliant_object_deflects_by_wrench_over_stiffness() {
    let (k_lin, k_rot) = (3e4, 3e3);
    let mut config = planar(compliant(k_lin, k_rot, 0.0, 0.0), true);
    config.ft_sensor = FtSensor::ideal();
    let mut plant = ReferencePlant::new(&config).unwrap();
    let x0 = plant.truth().ee.clone();
    // Squeeze: move each arm's reference by the joint step that brings its end effector 2.5 mm
    // toward the other (planar IK of the shifted pose).
    let cell = support::cell();
    let mut target = cell.planar().unwrap().start;
    target.p_r.x -= 0.005;
    let q1 = cell.start_pose(&target).unwrap().q_planar;
    let q_ref = [0, 1].map(|k| DVector::from_column_slice(&q1[k]));
    let m = run_pd(&mut plant, &config, q_ref, 4.0, |_, _| {});
    let t = plant.truth();
    let spring = Spring::new(
        nalgebra::Matrix6::identity(),
        nalgebra::Matrix6::zeros(),
        &x0[0],
        &x0[1],
    );
    let deflection = spring.deflection(&t.ee[0], &t.ee[1]);
    // Sensed wrench of end effector 2 in W, then in the spring's absolute axes (those of δ).
    let r2 = t.ee[1].rotation;
    let f2 = r2 * m.arms[1].wrench.fixed_rows::<3>(0).into_owned();
    let ra = (t.ee[0].rotation
        * x0[0].rotation.inverse()
        * cooperative::absolute_pose::absolute_pose(&x0[0], &x0[1]).rotation)
        .inverse();
    let predicted = (ra * f2) / k_lin;
    let err = (deflection.fixed_rows::<3>(0) - predicted).norm() / predicted.norm();
    println!(
        "squeeze: deflection {} m, f/k {} m, relative error {err:.2e}",
        deflection.fixed_rows::<3>(0).transpose(),
        predicted.transpose()
    );
    assert!(
        deflection.fixed_rows::<3>(0).norm() > 1e-3,
        "the object is squeezed"
    );
    assert!(err < 1e-6);
}

#[test]
fn passive_oscillation_of_the_compliant_object_keeps_its_energy() {
    let (k_lin, k_rot) = (3e4, 3e3);
    let mut config = planar(compliant(k_lin, k_rot, 0.0, 0.0), true);
    config.gravity = Vector3::zeros();
    config.friction = false;
    config.timing.dt = 2.5e-4;
    let mut plant = ReferencePlant::new(&config).unwrap();
    let spring = Spring::new(
        nalgebra::Matrix6::from_diagonal(&Vector6::new(k_lin, k_lin, k_lin, k_rot, k_rot, k_rot)),
        nalgebra::Matrix6::zeros(),
        &plant.truth().ee[0],
        &plant.truth().ee[1],
    );
    // Excite: a short torque pulse on joint 3 of arm 1, then let it ring.
    let pulse = [
        DVector::from_column_slice(&[0.0, 200.0, 0.0]),
        DVector::zeros(3),
    ];
    plant.advance_torques(&pulse, 0.01).unwrap();
    let zero = DVector::zeros(3);
    let energy = |p: &ReferencePlant| {
        let t = p.truth();
        let kin: f64 = (0..2)
            .map(|k| {
                kinetic_energy(
                    &config.arms[k].model,
                    &mut Workspace::new(&config.arms[k].model),
                    t.q[k].as_slice(),
                    t.qd[k].as_slice(),
                )
            })
            .sum();
        kin + spring.energy(&t.ee[0], &t.ee[1])
    };
    let e0 = energy(&plant);
    let (mut lo, mut hi, mut crossings, mut last) = (e0, e0, 0, 0.0f64);
    let mut time = 0.0;
    while crossings < 20 && time < 20.0 {
        plant
            .advance_torques(&[zero.clone(), zero.clone()], 5e-4)
            .unwrap();
        time += 5e-4;
        let e = energy(&plant);
        lo = lo.min(e);
        hi = hi.max(e);
        let d = spring.deflection(&plant.truth().ee[0], &plant.truth().ee[1])[1];
        if last != 0.0 && d.signum() != last.signum() {
            crossings += 1;
        }
        last = d;
    }
    println!(
        "energy {e0:.4} J over {} half-periods ({time:.2} s): range [{lo:.4}, {hi:.4}] J",
        crossings
    );
    assert!(crossings >= 20, "ten full periods observed");
    assert!((hi - lo) / e0 < 0.01);
}

#[test]
fn coulomb_friction_creeps_below_and_slides_above_its_level() {
    // One free joint per arm (joint 5), no gravity: eq. (6.4) gives the steady speed
    // τ / (F_v + F_c/q̇_s) below the threshold and (τ − F_c)/F_v above it.
    let mut config = planar(ObjectModel::None, true);
    for arm in &mut config.arms {
        arm.model = lock_joints(&arm.model, &[(0, arm.q0[0]), (1, arm.q0[1])]).unwrap();
        arm.q0 = DVector::from_element(1, arm.q0[2]);
    }
    config.gravity = Vector3::zeros();
    let f = config.arms[0].model.joints[0].friction;
    for (tau, expected) in [
        (
            0.5 * f.coulomb,
            0.5 * f.coulomb / (f.viscous + f.coulomb / f.velocity_threshold),
        ),
        (f.coulomb + 1.5, 1.5 / f.viscous),
    ] {
        let mut plant = ReferencePlant::new(&config).unwrap();
        let t = [DVector::from_element(1, tau), DVector::from_element(1, 0.0)];
        plant.advance_torques(&t, 3.0).unwrap();
        let speed = plant.truth().qd[0][0];
        println!("τ = {tau} N·m: speed {speed:.6} rad/s, expected {expected:.6}");
        assert!(
            (speed - expected).abs() < 1e-4 * expected.max(1e-2),
            "{speed} vs {expected}"
        );
        assert!(
            plant.truth().qd[1][0].abs() < 1e-12,
            "the unpushed arm stays at rest"
        );
    }
}

#[test]
fn torques_beyond_the_effort_limit_are_saturated_and_counted() {
    let config = planar(ObjectModel::None, true);
    let mut plant = ReferencePlant::new(&config).unwrap();
    let effort = config.arms[0].model.joints[2].limits.effort;
    let tau = [
        DVector::from_column_slice(&[0.0, 0.0, 10.0 * effort]),
        DVector::zeros(3),
    ];
    let _ = plant.advance_torques(&tau, PERIOD);
    assert_eq!(plant.truth().torque[0][2], effort);
    assert_eq!(plant.truth().torque_saturations, [1, 0]);
}

#[test]
fn divergence_is_detected_and_reported_with_time_and_cause() {
    let config = planar(ObjectModel::None, true);
    let mut plant = ReferencePlant::new(&config).unwrap();
    let tau = [
        DVector::from_column_slice(&[0.0, 0.0, 70.0]),
        DVector::zeros(3),
    ];
    let mut m = measurement(&config);
    let err = loop {
        match plant.advance_torques(&tau, PERIOD) {
            Ok(()) => plant.sense(&mut m),
            Err(e) => break e,
        }
        assert!(
            plant.truth().time < 10.0,
            "the wrist must run into its limit"
        );
    };
    println!("{err}");
    assert!(
        matches!(err.cause, DivergenceCause::JointLimit { ref joint, .. } if joint == "joint5")
    );
    assert!(err.time > 0.0 && err.to_string().contains("joint5"));
    assert!(
        m.arms[0].q.iter().all(|v| v.is_finite()),
        "nothing non-finite was reported before"
    );
}

/// Free motion of the 13-DOF cell after a torque pulse on every joint, no gravity, no friction.
fn ring_spatial(object: ObjectModel, spring: bool) -> (f64, f64, (f64, f64)) {
    let mut config = support::spatial(object, true);
    config.gravity = Vector3::zeros();
    config.friction = false;
    config.timing.dt = 2.5e-4;
    let mut plant = ReferencePlant::new(&config).unwrap();
    let s = match &config.object {
        ObjectModel::Compliant { stiffness, damping } => Some(Spring::new(
            *stiffness,
            *damping,
            &plant.truth().ee[0],
            &plant.truth().ee[1],
        )),
        _ => None,
    };
    assert_eq!(s.is_some(), spring);
    let pulse = [
        DVector::from_column_slice(&[20.0, -30.0, 15.0, 2.0, -2.0, 1.0]),
        DVector::from_column_slice(&[50.0, 10.0, 20.0, -10.0, 1.5, 2.0, -1.0]),
    ];
    plant
        .advance_torques(&[&pulse[0] * 5.0, &pulse[1] * 5.0], 0.02)
        .unwrap();
    let zero = [DVector::zeros(6), DVector::zeros(7)];
    let e0 = support::total_energy(
        &config,
        plant.truth(),
        s.as_ref().map(|s| s as &dyn HeldObject),
    );
    let (mut worst_e, mut worst_c) = (0.0f64, (0.0f64, 0.0f64));
    for _ in 0..2000 {
        plant.advance_torques(&zero, 1e-3).unwrap();
        let e = support::total_energy(
            &config,
            plant.truth(),
            s.as_ref().map(|s| s as &dyn HeldObject),
        );
        worst_e = worst_e.max((e - e0).abs() / e0);
        let c = plant.truth().closure_residual;
        worst_c = (worst_c.0.max(c.0), worst_c.1.max(c.1));
    }
    (e0, worst_e, worst_c)
}

#[test]
fn spatial_rigid_loop_keeps_its_closure_and_energy_in_free_motion() {
    let (e0, drift, closure) = ring_spatial(rigid(0.0), false);
    println!(
        "13-DOF rigid loop, 2 s free motion from {e0:.3} J: energy drift {drift:.2e}, closure {:.2e} m, {:.2e} rad",
        closure.0, closure.1
    );
    assert!(e0 > 1e-3);
    assert!(closure.0 < 1e-6 && closure.1 < 1e-5);
    assert!(drift < 0.01);
}

#[test]
fn spatial_compliant_object_keeps_its_energy_in_free_motion() {
    let (e0, drift, _) = ring_spatial(compliant(3e4, 3e3, 0.0, 0.0), true);
    println!("13-DOF compliant object, 2 s free motion from {e0:.3} J: energy drift {drift:.2e}");
    assert!(e0 > 1e-3);
    assert!(drift < 0.01);
}
