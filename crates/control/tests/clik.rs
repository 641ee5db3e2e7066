//! Kinematic control of ch. 3 on the spatial cell (6 + 7 joints): CLIK convergence at the rate
//! K, redundancy resolution, damped least squares through a singularity, the on-line
//! singular-value estimates and the manipulability gradient.

#![allow(clippy::needless_range_loop)]

mod common;

use common::models_dir;
use control::clik::{Clik, ClikParams, ClikReference, SpatialArm};
use control::damped_least_squares::DampingSchedule;
use control::manipulability_gradient::{ManipulabilityWorkspace, absolute_position_manipulability};

use control::singular_values::two_smallest_exact;
use control::{ControlError, Controller};
use nalgebra::{DVector, Isometry3, Matrix6xX, Translation3, UnitQuaternion, Vector3};
use robot::{Model, Workspace, forward_kinematics, frame_jacobian};

fn arms() -> [SpatialArm; 2] {
    let load = |n: &str| Model::from_urdf_file(&models_dir().join(format!("{n}.urdf"))).unwrap();
    [
        SpatialArm::new(load("smart3s_6ax"), Isometry3::identity()).unwrap(),
        SpatialArm::new(load("smart3s_7ax"), common::thesis_cell().arms[1].base).unwrap(),
    ]
}

/// Test 1 start: p_a = [−0.2, 1.3, 0], p_r = [0, 0.4, 0], R_a = I, R_r¹ = I.
fn test1_reference() -> ClikReference {
    ClikReference::fixed(
        Isometry3::from_parts(
            Translation3::new(-0.2, 1.3, 0.0),
            UnitQuaternion::identity(),
        ),
        Isometry3::from_parts(Translation3::new(0.0, 0.4, 0.0), UnitQuaternion::identity()),
    )
}

fn guess() -> [DVector<f64>; 2] {
    use std::f64::consts::FRAC_PI_2;
    [
        DVector::from_vec(vec![FRAC_PI_2, -0.8, 0.1, 0.0, -0.8, 0.0]),
        DVector::from_vec(vec![0.4, FRAC_PI_2, -0.8, 0.1, 0.0, -0.8, 0.0]),
    ]
}

fn error_norm(c: &Clik) -> f64 {
    let [a, r] = c.task_error();
    a.norm().max(r.norm())
}

/// Joint positions at the test-1 start, solved by CLIK itself (DLS, gentle gain).
fn test1_start() -> [DVector<f64>; 2] {
    let params = ClikParams {
        k: 50.0,
        redundancy_gain: None,
        damping: Some(DampingSchedule::THESIS),
        period: 0.002,
    };
    let mut c = Clik::new(arms(), params, guess()).unwrap();
    c.set_reference(test1_reference());
    for _ in 0..5000 {
        c.step().unwrap();
    }
    assert!(
        error_norm(&c) < 1e-10,
        "CLIK did not reach the start: {}",
        error_norm(&c)
    );
    c.q().clone()
}

#[test]
fn clik_error_decays_at_the_rate_k() {
    let q_star = test1_start();
    let k = 20.0;
    let dt = 1e-4;
    let params = ClikParams {
        k,
        redundancy_gain: None,
        damping: None,
        period: dt,
    };
    let mut q0 = q_star.clone();
    for (i, q) in q0.iter_mut().enumerate() {
        for j in 0..q.len() {
            q[j] += 2e-3 * ((i * 7 + j) as f64 * 1.3).sin();
        }
    }
    let mut c = Clik::new(arms(), params, q0).unwrap();
    c.set_reference(test1_reference());
    // The absolute error (position and orientation) and the relative orientation error obey
    // ė = −K e (to first order in e for the orientations). The relative position error in
    // frame 1 also sees ω_1 × R_1 p_r,d¹ of (3.5), with the actual ω_1 ∝ K e, which the
    // decoupled J† T⁻¹ form does not cancel: it only has to converge.
    let parts = |c: &Clik| {
        let [a, r] = c.task_error();
        (
            a.norm(),
            r.fixed_rows::<3>(3).norm(),
            r.fixed_rows::<3>(0).norm(),
        )
    };
    let (a0, ro0, rp0) = parts(&c);
    assert!(a0 > 1e-4 && ro0 > 1e-4 && rp0 > 1e-4);
    for n in 1..=3000 {
        c.step().unwrap();
        if n % 500 == 0 {
            let t = n as f64 * dt;
            let (a, ro, rp) = parts(&c);
            let expected = (-k * t).exp();
            println!(
                "t = {t:.2} s: |e_a|/|e_a0| = {:.6e}, |e_r,o|/|e_r,o0| = {:.6e}, e^(-Kt) = {expected:.6e}, |e_r,p|/|e_r,p0| = {:.3e}",
                a / a0,
                ro / ro0,
                rp / rp0
            );
            assert!(
                (a / a0 / expected - 1.0).abs() < 1e-2,
                "t = {t}: {} vs {expected}",
                a / a0
            );
            assert!(
                (ro / ro0 / expected - 1.0).abs() < 1e-2,
                "t = {t}: {} vs {expected}",
                ro / ro0
            );
            assert!(rp / rp0 < 2.0 * expected);
        }
    }
}

#[test]
fn thesis_gain_converges_in_a_few_periods() {
    // K T = 500 · 2 ms = 1: Euler integration of ė = −K e is dead-beat.
    let q_star = test1_start();
    let mut q0 = q_star.clone();
    q0[0][2] += 1e-3;
    q0[1][3] -= 1e-3;
    let mut c = Clik::new(
        arms(),
        ClikParams {
            redundancy_gain: None,
            ..ClikParams::THESIS_TEST_1
        },
        q0,
    )
    .unwrap();
    c.set_reference(test1_reference());
    let e0 = error_norm(&c);
    for _ in 0..3 {
        c.step().unwrap();
    }
    assert!(error_norm(&c) < 1e-4 * e0, "{} from {e0}", error_norm(&c));
}

#[test]
fn redundancy_resolution_raises_manipulability_and_keeps_the_task() {
    let q_star = test1_start();
    let mut c = Clik::new(arms(), ClikParams::THESIS_TEST_1, q_star).unwrap();
    c.set_reference(test1_reference());
    c.step().unwrap();
    let m0 = c.telemetry().manipulability;
    for _ in 0..500 {
        c.step().unwrap();
        assert!(error_norm(&c) < 1e-6, "task disturbed: {}", error_norm(&c));
    }
    let m1 = c.telemetry().manipulability;
    println!("manipulability of the absolute position: {m0:.6} → {m1:.6}");
    assert!(m1 > m0 + 1e-6);
}

#[test]
fn manipulability_gradient_matches_finite_differences() {
    let arms = arms();
    let q = guess();
    let mut ws = [
        Workspace::new(&arms[0].model),
        Workspace::new(&arms[1].model),
    ];
    let jac = |ws: &mut [Workspace; 2], q: &[DVector<f64>; 2]| -> [Matrix6xX<f64>; 2] {
        [0, 1].map(|i| {
            let a = &arms[i];
            forward_kinematics(&a.model, &mut ws[i], q[i].as_slice());
            let mut j = Matrix6xX::zeros(a.model.dof());
            frame_jacobian(&a.model, &ws[i], a.ee, &mut j);
            let r = a.base.rotation.to_rotation_matrix();
            for k in 0..j.ncols() {
                let l: Vector3<f64> = r * Vector3::from(j.fixed_view::<3, 1>(0, k));
                let w: Vector3<f64> = r * Vector3::from(j.fixed_view::<3, 1>(3, k));
                j.fixed_view_mut::<3, 1>(0, k).copy_from(&l);
                j.fixed_view_mut::<3, 1>(3, k).copy_from(&w);
            }
            j
        })
    };
    let mut mws = ManipulabilityWorkspace::new([6, 7]);
    let mut grad = DVector::zeros(13);
    let j = jac(&mut ws, &q);
    absolute_position_manipulability([&j[0], &j[1]], &mut mws, &mut grad);
    let h = 1e-6;
    let mut scratch = DVector::zeros(13);
    for k in 0..13 {
        let (i, jj) = if k < 6 { (0, k) } else { (1, k - 6) };
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[i][jj] += h;
        qm[i][jj] -= h;
        let jp = jac(&mut ws, &qp);
        let jm = jac(&mut ws, &qm);
        let cp = absolute_position_manipulability([&jp[0], &jp[1]], &mut mws, &mut scratch);
        let cm = absolute_position_manipulability([&jm[0], &jm[1]], &mut mws, &mut scratch);
        let fd = (cp - cm) / (2.0 * h);
        assert!(
            (fd - grad[k]).abs() < 1e-7,
            "joint {k}: {fd} vs {}",
            grad[k]
        );
    }
}

/// Test 2: start with arm 1 at a wrist singularity (q5 = 0: axes 4 and 6 aligned) and move
/// the absolute position 0.05 m along x and −0.3 m along y in 5 s.
fn test2(damping: Option<DampingSchedule>, q5: f64) -> Result<(f64, f64, Clik), ControlError> {
    let mut q0 = test1_start();
    q0[0][4] = q5;
    let params = ClikParams {
        k: 500.0,
        redundancy_gain: None,
        damping,
        period: 0.002,
    };
    let mut c = Clik::new(arms(), params, q0)?;
    let (a0, r0) = c.cooperative_pose();
    let delta = Vector3::new(0.05, -0.3, 0.0);
    let (mut max_speed, mut worst_sigma_err) = (0.0f64, 0.0f64);
    for n in 0..2500 {
        let s = (n as f64 / 2500.0).min(1.0);
        let mut a = a0;
        a.translation.vector += delta * s;
        c.set_reference(ClikReference {
            absolute: a,
            absolute_twist: nalgebra::Vector6::new(
                delta.x / 5.0,
                delta.y / 5.0,
                0.0,
                0.0,
                0.0,
                0.0,
            ),
            relative: r0,
            relative_rate: nalgebra::Vector6::zeros(),
        });
        c.step()?;
        let speed = c.qd().iter().map(|v| v.amax()).fold(0.0, f64::max);
        max_speed = max_speed.max(speed);
        let t = c.telemetry();
        if n > 10 {
            for i in 0..2 {
                worst_sigma_err =
                    worst_sigma_err.max((t.sigma_estimate[i][0] - t.sigma_min[i]).abs());
            }
        }
    }
    Ok((max_speed, worst_sigma_err, c))
}

#[test]
fn damped_least_squares_keeps_joint_speeds_bounded_through_a_singularity() {
    let exact = {
        let a = arms();
        let mut ws = Workspace::new(&a[0].model);
        forward_kinematics(
            &a[0].model,
            &mut ws,
            q_slice(&test1_start(), 0.0).as_slice(),
        );
        let mut j = Matrix6xX::zeros(6);
        frame_jacobian(&a[0].model, &ws, a[0].ee, &mut j);
        two_smallest_exact(&(&j * j.transpose()))
    };
    println!("arm 1 at q5 = 0: σ_6, σ_5 = {exact:?}");
    // √ of a rounded eigenvalue of J Jᵀ: zero to ~1e-8.
    assert!(exact[0] < 1e-7, "q5 = 0 is a wrist singularity");
    let (speed, sigma_err, c) = test2(Some(DampingSchedule::THESIS), 0.0).unwrap();
    println!(
        "DLS: largest joint speed {speed:.3} rad/s, final task error {:.2e}, worst |σ̂ − σ| {sigma_err:.2e}",
        error_norm(&c)
    );
    assert!(speed < 3.0);
    assert!(error_norm(&c) < 1e-3);
    // The plain pseudo-inverse fails at the singularity, and near it asks for huge speeds.
    match test2(None, 0.0) {
        Err(ControlError::SingularJacobian {
            arm: 0, sigma_min, ..
        }) => assert!(sigma_min < 1e-6),
        other => panic!(
            "expected a singular-Jacobian error, got {:?}",
            other.map(|r| r.0)
        ),
    }
    let first_step_speed = |damping| {
        let mut q = test1_start();
        q[0][4] = 1e-5;
        let mut c = Clik::new(
            arms(),
            ClikParams {
                damping,
                redundancy_gain: None,
                ..ClikParams::THESIS_TEST_1
            },
            q,
        )
        .unwrap();
        let (mut a, r) = c.cooperative_pose();
        a.translation.vector += Vector3::new(0.05, -0.3, 0.0) / 2500.0;
        c.set_reference(ClikReference::fixed(a, r));
        c.step().unwrap();
        c.qd().iter().map(|v| v.amax()).fold(0.0, f64::max)
    };
    let speed_pinv = first_step_speed(None);
    let speed_dls = first_step_speed(Some(DampingSchedule::THESIS));
    println!(
        "first step from q5 = 1e-5: DLS {speed_dls:.3} rad/s, pseudo-inverse {speed_pinv:.1} rad/s"
    );
    assert!(speed_dls < 3.0);
    assert!(speed_pinv > 10.0 * speed);
}

fn q_slice(q: &[DVector<f64>; 2], q5: f64) -> DVector<f64> {
    let mut a = q[0].clone();
    a[4] = q5;
    a
}

#[test]
fn singular_value_estimates_track_the_exact_values() {
    let (_, sigma_err, c) = test2(Some(DampingSchedule::THESIS), 0.3).unwrap();
    let t = c.telemetry();
    println!(
        "final σ̂ = {:?}, exact σ_min = {:?}, worst |σ̂_m − σ_m| = {sigma_err:.2e}",
        t.sigma_estimate, t.sigma_min
    );
    assert!(sigma_err < 1e-3);
    for i in 0..2 {
        assert!(t.sigma_estimate[i][0] <= t.sigma_estimate[i][1]);
    }
}
