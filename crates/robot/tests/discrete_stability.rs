//! The thesis' regulation gains (digest §10) are stable under the 2 ms zero-order hold with the
//! physical parameters of models/ — and would not be without the reflected motor inertia.
//!
//! Linearised about a configuration with gravity compensated and no object, each planar arm is
//! `M q̈ = τ`, `τ_k = −K q_k − D q̇_k` held for `T = 2 ms`. The exact discretisation of the
//! double integrator gives `x_{k+1} = (A − B [K D]) x_k`, `x = [q; q̇]`, with
//! `A = [[I, T I], [0, I]]`, `B = [[T²/2 M⁻¹], [T M⁻¹]]`: stable iff its spectral radius is < 1.
//! `D` is the derivative gain plus, as a worst case, the low-speed slope of the friction law
//! (6.4), `F_v + F_c / q̇_s`, as if an explicit plant held it over a whole period.

mod common;

use std::f64::consts::{FRAC_PI_2, PI};

use common::model;
use nalgebra::{DMatrix, Isometry3, Translation3, UnitQuaternion, Vector3};
use robot::planar::{Elbow, PlanarArm, wrap};
use robot::plane::{EeAxis, PlanarFrame, PlanarPose};
use robot::{Model, Workspace, crba, lock_joints};

const T: f64 = 0.002;
/// Joint-space gains of the thesis for joints 2, 3, 5 (digest §10).
const KP: [f64; 3] = [30e3, 20e3, 6e3];
const KD: [f64; 3] = [2000.0, 400.0, 80.0];

struct PlanarCell {
    models: [Model; 2],
    arms: [PlanarArm; 2],
    /// Start of compress-5mm, eq. (6.6), solved by the planar inverse kinematics.
    q0: [[f64; 3]; 2],
}

fn cell() -> PlanarCell {
    let plane = PlanarFrame::new(Vector3::zeros(), Vector3::y(), Vector3::z()).unwrap();
    let arm2_base = Isometry3::from_parts(
        Translation3::new(0.226, 2.2064, -0.85),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), PI),
    );
    let m1 = lock_joints(
        &model("smart3s_6ax"),
        &[(0, FRAC_PI_2), (3, 0.0), (5, FRAC_PI_2)],
    )
    .unwrap();
    let m2 = lock_joints(
        &model("smart3s_7ax"),
        &[(0, 0.4), (1, FRAC_PI_2), (4, 0.0), (6, -FRAC_PI_2)],
    )
    .unwrap();
    let a1 = PlanarArm::new(&m1, &Isometry3::identity(), "ee", EeAxis::Z, plane).unwrap();
    let a2 = PlanarArm::new(&m2, &arm2_base, "ee", EeAxis::Z, plane).unwrap();
    let q1 = a1
        .inverse(
            &PlanarPose {
                x: 1.254,
                y: 0.0717,
                theta: 0.0,
            },
            Elbow::Up,
        )
        .unwrap();
    let q2 = a2
        .inverse(
            &PlanarPose {
                x: 1.3524,
                y: 0.0717,
                theta: PI,
            },
            Elbow::Up,
        )
        .unwrap();
    PlanarCell {
        models: [m1, m2],
        arms: [a1, a2],
        q0: [q1, q2],
    }
}

fn diag(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(v))
}

fn mass_matrix(model: &Model, q: &[f64; 3]) -> DMatrix<f64> {
    crba(model, &mut Workspace::new(model), q).clone()
}

fn friction_slope(model: &Model) -> [f64; 3] {
    [0, 1, 2].map(|k| {
        let f = model.joints[k].friction;
        f.viscous + f.coulomb / f.velocity_threshold
    })
}

/// Spectral radius of the sampled closed loop of `M q̈ = −K q − D q̇` (any size).
fn spectral_radius(m: &DMatrix<f64>, k: &DMatrix<f64>, d: &DMatrix<f64>) -> f64 {
    let n = m.nrows();
    let minv = m.clone().try_inverse().unwrap();
    let mut a = DMatrix::<f64>::identity(2 * n, 2 * n);
    a.view_mut((0, n), (n, n))
        .copy_from(&(DMatrix::identity(n, n) * T));
    let b_top = &minv * (T * T / 2.0);
    let b_bot = &minv * T;
    let mut gain = DMatrix::<f64>::zeros(n, 2 * n);
    gain.view_mut((0, 0), (n, n)).copy_from(k);
    gain.view_mut((0, n), (n, n)).copy_from(d);
    let mut b = DMatrix::<f64>::zeros(2 * n, n);
    b.view_mut((0, 0), (n, n)).copy_from(&b_top);
    b.view_mut((n, 0), (n, n)).copy_from(&b_bot);
    let closed = a - b * gain;
    closed
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

#[test]
fn joint_space_gains_are_stable_at_2ms_and_meet_the_kd_t_rule() {
    let c = cell();
    for (i, model) in c.models.iter().enumerate() {
        let m = mass_matrix(model, &c.q0[i]);
        let slope = friction_slope(model);
        for k in 0..3 {
            let margin = 2.0 * m[(k, k)] / ((KD[k] + slope[k]) * T);
            println!(
                "{} {}: M_kk = {:.3} kg·m², 2·M_kk / ((K_d + friction slope)·T) = {margin:.2}",
                model.name,
                model.joints[k].name,
                m[(k, k)]
            );
            assert!(margin > 1.0);
        }
        let kp = diag(&KP);
        let kd = diag(&KD);
        let kd_friction = diag(&[KD[0] + slope[0], KD[1] + slope[1], KD[2] + slope[2]]);
        let (rho, rho_f) = (
            spectral_radius(&m, &kp, &kd),
            spectral_radius(&m, &kp, &kd_friction),
        );
        println!(
            "{}: spectral radius {rho:.5} (gains), {rho_f:.5} (gains + friction slope)",
            model.name
        );
        assert!(rho < 1.0 && rho_f < 1.0);
    }
}

#[test]
fn without_reflected_motor_inertia_the_same_gains_diverge() {
    let c = cell();
    for (i, model) in c.models.iter().enumerate() {
        let mut bare = model.clone();
        bare.joints.iter_mut().for_each(|j| j.armature = 0.0);
        let m = mass_matrix(&bare, &c.q0[i]);
        let rho = spectral_radius(&m, &diag(&KP), &diag(&KD));
        println!("{}: without armature, spectral radius {rho:.3}", model.name);
        assert!(rho > 1.0);
    }
}

#[test]
fn operational_space_gains_are_stable_at_2ms() {
    // The planar law (5.20)/(6.1)–(6.3) with joint damping, linearised: τ = −J_tᵀ K_p J_t δq − K_d q̇
    // for both arms together, J_t = T_planar · blockdiag(J1, J2) with the planar Jacobians
    // (rows x, y, ϑ). The orientation error sin(ϑ̃/2) contributes k_o/2 of stiffness.
    let c = cell();
    let (kpa, koa, kpr, kor) = (130e3, 130e3, 70e3, 7e3);
    let kp_task = diag(&[kpa, kpa, koa / 2.0, kpr, kpr, kor / 2.0]);
    let mut t = DMatrix::<f64>::zeros(6, 6);
    for r in 0..3 {
        t[(r, r)] = 0.5;
        t[(r, r + 3)] = 0.5;
        t[(r + 3, r)] = -1.0;
        t[(r + 3, r + 3)] = 1.0;
    }
    let mut j = DMatrix::<f64>::zeros(6, 6);
    let h = 1e-7;
    for (i, arm) in c.arms.iter().enumerate() {
        for k in 0..3 {
            let (mut qp, mut qm) = (c.q0[i], c.q0[i]);
            qp[k] += h;
            qm[k] -= h;
            let (p, m) = (arm.forward(&qp), arm.forward(&qm));
            let d = (p.position() - m.position()) / (2.0 * h);
            j[(3 * i, 3 * i + k)] = d.x;
            j[(3 * i + 1, 3 * i + k)] = d.y;
            j[(3 * i + 2, 3 * i + k)] = wrap(p.theta - m.theta) / (2.0 * h);
        }
    }
    let jt = &t * &j;
    let stiffness = jt.transpose() * &kp_task * &jt;
    let mut m = DMatrix::<f64>::zeros(6, 6);
    let mut d = DMatrix::<f64>::zeros(6, 6);
    for (i, model) in c.models.iter().enumerate() {
        m.view_mut((3 * i, 3 * i), (3, 3))
            .copy_from(&mass_matrix(model, &c.q0[i]));
        let slope = friction_slope(model);
        for k in 0..3 {
            d[(3 * i + k, 3 * i + k)] = KD[k] + slope[k];
        }
    }
    let rho = spectral_radius(&m, &stiffness, &d);
    println!("operational-space gains, both arms: spectral radius {rho:.5}");
    assert!(rho < 1.0);
}
