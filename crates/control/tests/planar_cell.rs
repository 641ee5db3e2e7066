//! The planar reductions of the cell and the regulator behind the `Controller` interface.

#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use control::planar::planar_task_error;
use control::{Controller, PlanarLaw};
use nalgebra::{DVector, Vector3, Vector6};
use ports::{ArmCommand, ArmMeasurement, Measurement};

#[test]
fn planar_jacobian_is_the_derivative_of_the_planar_pose() {
    let cell = cell();
    let q0 = start(&cell);
    let (mut ws, mut kin, mut kp, mut km) = (
        cell.workspace(),
        cell.kinematics_buffer(),
        cell.kinematics_buffer(),
        cell.kinematics_buffer(),
    );
    let q = [
        q0[0] + Vector3::new(0.1, -0.2, 0.3),
        q0[1] + Vector3::new(-0.1, 0.05, 0.2),
    ];
    cell.kinematics(&mut ws, &q, &mut kin);
    let h = 1e-6;
    for i in 0..2 {
        for k in 0..3 {
            let (mut qp, mut qm) = (q, q);
            qp[i][k] += h;
            qm[i][k] -= h;
            cell.kinematics(&mut ws, &qp, &mut kp);
            cell.kinematics(&mut ws, &qm, &mut km);
            let d = Vector3::new(
                kp.pose[i].x - km.pose[i].x,
                kp.pose[i].y - km.pose[i].y,
                kp.pose[i].theta - km.pose[i].theta,
            ) / (2.0 * h);
            assert!(
                (d - kin.jacobian[i].column(k)).amax() < 1e-8,
                "arm {i} joint {k}"
            );
        }
    }
}

#[test]
fn start_configuration_reproduces_eq_6_6() {
    let cell = cell();
    let q0 = start(&cell);
    let mut ws = cell.workspace();
    let mut kin = cell.kinematics_buffer();
    cell.kinematics(&mut ws, &q0, &mut kin);
    let c = kin.cooperative();
    let s = common::compress_5mm_start();
    let e = planar_task_error(&c, &s);
    assert!(e[0].amax() < 1e-9 && e[1].amax() < 1e-9, "{e:?}");
    let expected = [-0.832052, 0.098132, -0.836876];
    for q in q0 {
        for k in 0..3 {
            assert!((q[k] - expected[k]).abs() < 5e-7);
        }
    }
}

#[test]
fn sensor_wrenches_become_planar_wrenches() {
    let cell = cell();
    let q0 = start(&cell);
    let mut ws = cell.workspace();
    let mut kin = cell.kinematics_buffer();
    cell.kinematics(&mut ws, &q0, &mut kin);
    for arm in 0..2 {
        // A world wrench: in-plane force (y, z of W) and a moment about the normal x_W.
        let (f_w, mu_w) = (Vector3::new(0.0, 12.0, -7.0), Vector3::new(1.5, 0.0, 0.0));
        let r = kin.rotation[arm];
        let (f_s, mu_s) = (r.inverse() * f_w, r.inverse() * mu_w);
        let w = Vector6::new(f_s.x, f_s.y, f_s.z, mu_s.x, mu_s.y, mu_s.z);
        let p = cell.planar_wrench(&kin, arm, &w);
        assert!((p - Vector3::new(12.0, -7.0, 1.5)).amax() < 1e-12);
    }
}

#[test]
fn regulator_update_is_the_law_on_the_measured_state() {
    let cell = cell();
    let q0 = start(&cell);
    for law in [
        joint_law(
            0.5,
            Some(force_loop(control::ThesisGains::kf(), Vector3::zeros())),
        ),
        task_law(0.5, None),
    ] {
        let mut reg = compress_regulator(&cell, law, &q0, OBJECT_MASS);
        let q = [
            q0[0] + Vector3::new(0.01, -0.02, 0.03),
            q0[1] + Vector3::new(0.0, 0.01, -0.01),
        ];
        let qd = [Vector3::new(0.1, 0.0, -0.1), Vector3::new(0.0, 0.2, 0.0)];
        let wrench = [
            Vector6::new(10.0, -5.0, 3.0, 0.5, 0.2, -0.1),
            Vector6::new(-8.0, 4.0, 1.0, 0.1, 0.0, 0.3),
        ];
        let m = Measurement {
            time: 1.234,
            arms: [0, 1]
                .map(|i| ArmMeasurement {
                    q: DVector::from_column_slice(q[i].as_slice()),
                    qd: DVector::from_column_slice(qd[i].as_slice()),
                    wrench: wrench[i],
                    wrench_saturated: false,
                })
                .into(),
        };
        let mut cmd = reg.new_command();
        reg.update(&m, &mut cmd).unwrap();
        let kin = *reg.kinematics();
        let h = [
            reg.cell().planar_wrench(&kin, 0, &wrench[0]),
            reg.cell().planar_wrench(&kin, 1, &wrench[1]),
        ];
        let tau = reg.torque_at(&q, &qd, &h).unwrap();
        for i in 0..2 {
            let ArmCommand::Torque(t) = &cmd.arms[i] else {
                panic!("torque expected")
            };
            assert!((t - DVector::from_column_slice(tau[i].as_slice())).amax() < 1e-12);
        }
        let tel = reg.telemetry();
        assert_eq!(tel.time, 1.234);
        let h_int = reg.grasp().maps(&kin).internal(&h);
        assert!((Vector3::from_column_slice(&tel.internal_wrench[..3]) - h_int).amax() < 1e-12);
        if let PlanarLaw::JointSpace(_) = reg.law() {
            let e = reg.joint_references()[0] - q[0];
            assert!((Vector3::from_column_slice(&tel.joint_error[0][..3]) - e).amax() < 1e-15);
        }
    }
}
