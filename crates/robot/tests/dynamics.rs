//! Dynamics identities: g(q) is the gradient of the potential energy; M(q) is symmetric positive
//! definite and consistent with RNEA (τ = M q̈ + b); C q̇ = b − g; Ṁ − 2C is skew-symmetric.

mod common;

use common::{ROBOTS, Rng, model};
use nalgebra::DMatrix;
use robot::{
    Frame, Workspace, bias, coriolis_matrix, crba, forward_kinematics, frame_jacobian, gravity,
    kinetic_energy, potential_energy, rnea,
};

#[test]
fn gravity_is_the_gradient_of_the_potential_energy() {
    let h = 1e-6;
    for name in ROBOTS {
        let model = model(name);
        let mut ws = Workspace::new(&model);
        let mut rng = Rng::new(11);
        let mut worst = 0.0f64;
        for _ in 0..50 {
            let q = rng.config(&model);
            let g = gravity(&model, &mut ws, &q).clone();
            for k in 0..q.len() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += h;
                qm[k] -= h;
                let d = (potential_energy(&model, &mut ws, &qp)
                    - potential_energy(&model, &mut ws, &qm))
                    / (2.0 * h);
                worst = worst.max((d - g[k]).abs() / g.norm().max(1.0));
            }
        }
        println!("{name}: worst |∂U/∂q − g| / |g| = {worst:.3e}");
        assert!(worst < 1e-7, "{name}: {worst:e}");
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_agrees_with_rnea() {
    for name in ROBOTS {
        let model = model(name);
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut rng = Rng::new(12);
        let mut worst = 0.0f64;
        for _ in 0..50 {
            let q = rng.config(&model);
            let (qd, qdd) = (rng.vector(n, 2.0), rng.vector(n, 5.0));
            let m = crba(&model, &mut ws, &q).clone();
            assert!((&m - m.transpose()).abs().max() < 1e-12 * m.abs().max());
            let eig = m.clone().symmetric_eigen().eigenvalues;
            assert!(
                eig.min() > 0.0,
                "{name}: M not positive definite, eigenvalues {eig}"
            );
            let b = bias(&model, &mut ws, &q, &qd).clone();
            let tau = rnea(&model, &mut ws, &q, &qd, &qdd).clone();
            let qdd_v = nalgebra::DVector::from_column_slice(&qdd);
            let diff = (&tau - (&m * qdd_v + &b)).norm() / tau.norm();
            worst = worst.max(diff);
            // Column k of M is the RNEA torque for a unit acceleration of joint k, minus the bias.
            let zero = vec![0.0; n];
            let g = gravity(&model, &mut ws, &q).clone();
            for k in 0..n {
                let mut e = zero.clone();
                e[k] = 1.0;
                let col = rnea(&model, &mut ws, &q, &zero, &e) - &g;
                assert!((col - m.column(k)).norm() < 1e-10 * m.abs().max());
            }
        }
        println!("{name}: worst |τ − (M q̈ + b)| / |τ| = {worst:.3e}");
        assert!(worst < 1e-12, "{name}: {worst:e}");
    }
}

#[test]
fn reflected_motor_inertia_sits_on_the_mass_matrix_diagonal() {
    let mut model = model("smart3s_7ax");
    let mut ws = Workspace::new(&model);
    let q = Rng::new(13).config(&model);
    let with = crba(&model, &mut ws, &q).clone();
    let armature: Vec<f64> = model.joints.iter().map(|j| j.armature).collect();
    // Table of models/README.md: rotor inertia × gear ratio² (slide: 1e-3 × 500² = 250 kg).
    assert!((armature[0] - 1.0e-3 * 500.0 * 500.0).abs() < 1e-9);
    assert!((armature[2] - 8.0e-4 * 150.0 * 150.0).abs() < 1e-9);
    model.joints.iter_mut().for_each(|j| j.armature = 0.0);
    let without = crba(&model, &mut ws, &q).clone();
    assert!(
        (with - without - DMatrix::from_diagonal(&armature.into()))
            .abs()
            .max()
            < 1e-12
    );
}

#[test]
fn coriolis_matrix_reproduces_the_bias_and_makes_mdot_minus_2c_skew() {
    let h = 1e-6;
    for name in ROBOTS {
        let model = model(name);
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut rng = Rng::new(14);
        let (mut worst_bias, mut worst_skew, mut worst_energy) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..30 {
            let q = rng.config(&model);
            let qd = rng.vector(n, 2.0);
            let c = coriolis_matrix(&model, &mut ws, &q, &qd).clone();
            let qd_v = nalgebra::DVector::from_column_slice(&qd);
            let b = bias(&model, &mut ws, &q, &qd).clone();
            let g = gravity(&model, &mut ws, &q).clone();
            worst_bias = worst_bias.max((&c * &qd_v - (&b - &g)).norm() / (&b - &g).norm());
            // Ṁ along the motion: central difference of M(q ± h q̇).
            let shifted = |s: f64| {
                q.iter()
                    .zip(&qd)
                    .map(|(a, v)| a + s * h * v)
                    .collect::<Vec<_>>()
            };
            let mp = crba(&model, &mut ws, &shifted(1.0)).clone();
            let mm = crba(&model, &mut ws, &shifted(-1.0)).clone();
            let mdot = (mp - mm) / (2.0 * h);
            let s = &mdot - 2.0 * &c;
            worst_skew = worst_skew.max((&s + s.transpose()).abs().max() / mdot.abs().max());
            worst_energy = worst_energy.max(
                (qd_v.transpose() * &s * &qd_v)[0].abs() / (qd_v.norm_squared() * mdot.abs().max()),
            );
        }
        println!(
            "{name}: |Cq̇ − (b − g)| {worst_bias:.2e}, |S + Sᵀ| {worst_skew:.2e}, |q̇ᵀSq̇| {worst_energy:.2e} (S = Ṁ − 2C)"
        );
        assert!(worst_bias < 1e-12, "{worst_bias:e}");
        assert!(worst_skew < 1e-7, "{worst_skew:e}");
        assert!(worst_energy < 1e-7, "{worst_energy:e}");
    }
}

#[test]
fn power_balance_without_gravity_kinetic_energy_rate_equals_qd_dot_tau() {
    // d/dt (½ q̇ᵀ M q̇) = q̇ᵀ (τ − g) along any motion: checked with a central difference in time.
    let h = 1e-6;
    let model = model("smart3s_6ax");
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng::new(15);
    for _ in 0..20 {
        let (q, qd, qdd) = (rng.config(&model), rng.vector(n, 1.5), rng.vector(n, 3.0));
        let tau = rnea(&model, &mut ws, &q, &qd, &qdd).clone();
        let g = gravity(&model, &mut ws, &q).clone();
        let at = |s: f64| {
            let qs: Vec<f64> = (0..n)
                .map(|k| q[k] + s * qd[k] + 0.5 * s * s * qdd[k])
                .collect();
            let qds: Vec<f64> = (0..n).map(|k| qd[k] + s * qdd[k]).collect();
            (qs, qds)
        };
        let ((qp, qdp), (qm, qdm)) = (at(h), at(-h));
        let rate = (kinetic_energy(&model, &mut ws, &qp, &qdp)
            - kinetic_energy(&model, &mut ws, &qm, &qdm))
            / (2.0 * h);
        let power: f64 = (0..n).map(|k| qd[k] * (tau[k] - g[k])).sum();
        assert!(
            (rate - power).abs() < 1e-6 * power.abs().max(1.0),
            "{rate} vs {power}"
        );
    }
}

#[test]
fn mass_matrix_equals_the_lagrangian_sum_over_bodies() {
    // Independent of CRBA and RNEA: M = Σ_i (m_i J_v,iᵀ J_v,i + J_ω,iᵀ R_i I_i R_iᵀ J_ω,i) + diag(armature),
    // with J_i the geometric Jacobian of a frame at body i's centre of mass.
    for name in ROBOTS {
        let mut model = model(name);
        let n = model.dof();
        let first_com_frame = model.frames.len();
        for i in 0..n {
            let placement = nalgebra::Isometry3::translation(
                model.joints[i].body.com.x,
                model.joints[i].body.com.y,
                model.joints[i].body.com.z,
            );
            model.frames.push(Frame {
                name: format!("com{i}"),
                body: Some(i),
                placement,
            });
        }
        let mut ws = Workspace::new(&model);
        let mut rng = Rng::new(16);
        for _ in 0..20 {
            let q = rng.config(&model);
            forward_kinematics(&model, &mut ws, &q);
            let mut m = DMatrix::<f64>::zeros(n, n);
            let mut j = nalgebra::Matrix6xX::zeros(n);
            for i in 0..n {
                frame_jacobian(&model, &ws, first_com_frame + i, &mut j);
                let (jv, jw) = (j.fixed_rows::<3>(0), j.fixed_rows::<3>(3));
                let r = ws.body_placements[i].rotation.to_rotation_matrix();
                let inertia = r.matrix() * model.joints[i].body.inertia * r.matrix().transpose();
                m +=
                    jv.transpose() * jv * model.joints[i].body.mass + jw.transpose() * inertia * jw;
            }
            for i in 0..n {
                m[(i, i)] += model.joints[i].armature;
            }
            let crba_m = crba(&model, &mut ws, &q);
            assert!((&m - crba_m).abs().max() < 1e-11 * m.abs().max(), "{name}");
        }
    }
}

#[test]
fn all_terms_equals_each_algorithm() {
    let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-12 * scale.max(1.0);
    for name in ROBOTS {
        let model = model(name);
        let (mut ws, mut each) = (Workspace::new(&model), Workspace::new(&model));
        let mut rng = Rng::new(23);
        let mut worst = 0.0f64;
        for _ in 0..50 {
            let q = rng.config(&model);
            let qd: Vec<f64> = (0..q.len()).map(|_| rng.uniform(-2.0, 2.0)).collect();
            robot::all_terms(&model, &mut ws, &q, &qd);
            let mut again = Workspace::new(&model);
            robot::forward_kinematics_bodies(&model, &mut again, &q);
            robot::all_terms_at_placements(&model, &mut again, &qd);
            assert_eq!(again.mass_matrix, ws.mass_matrix, "{name}: M at placements");
            assert_eq!(again.tau, ws.tau, "{name}: b at placements");
            let m = crba(&model, &mut each, &q).clone();
            let scale = m.amax();
            for (a, b) in ws.mass_matrix.iter().zip(m.iter()) {
                assert!(close(*a, *b, scale), "{name}: M {a} vs {b}");
                worst = worst.max((a - b).abs() / scale);
            }
            let b = bias(&model, &mut each, &q, &qd).clone();
            for (x, y) in ws.tau.iter().zip(b.iter()) {
                assert!(close(*x, *y, b.amax()), "{name}: b {x} vs {y}");
            }
            forward_kinematics(&model, &mut each, &q);
            assert_eq!(ws.body_placements, each.body_placements, "{name}: bodies");
            let zero = vec![0.0; q.len()];
            for frame in 0..model.frames.len() {
                let x = robot::update_frame_placement(&model, &mut ws, frame);
                assert_eq!(x, each.frame_placements[frame], "{name}: frame {frame}");
                let want = robot::frame_acceleration(&model, &mut each, &q, &qd, &zero, frame);
                let got = robot::frame_drift(&model, &ws, frame);
                for (a, b) in [(got.0, want.0), (got.1, want.1)] {
                    assert!(
                        (a - b).amax() <= 1e-12 * b.amax().max(1.0),
                        "{name}: J̇q̇ {a} vs {b}"
                    );
                }
            }
        }
        println!("{name}: largest |M_all_terms − M_crba| / max|M| = {worst:.1e}");
    }
}

#[test]
fn kinetic_energy_equals_half_qd_m_qd() {
    for name in ROBOTS {
        let model = model(name);
        let mut ws = Workspace::new(&model);
        let mut rng = Rng::new(5);
        for _ in 0..50 {
            let q = rng.config(&model);
            let qd: Vec<f64> = (0..q.len()).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let m = crba(&model, &mut ws, &q).clone();
            let v = nalgebra::DVector::from_column_slice(&qd);
            let want = 0.5 * (v.transpose() * &m * &v)[0];
            let got = kinetic_energy(&model, &mut ws, &q, &qd);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{name}: {got} vs {want}"
            );
        }
    }
}
