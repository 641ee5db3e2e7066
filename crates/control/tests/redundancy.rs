//! [`control::redundancy`]: the generalised inverse and the posture term of (4.5) for arms of
//! more than six joints, checked on the Franka Panda (7 joints) and the xArm7, and on the
//! SMART-3 S (6) where the law must be the thesis' exactly. The expected values are identities
//! of the definitions and, independently, the constrained dynamics solved as one linear system.

mod common;

use common::{Lcg, models_dir};
use control::redundancy::Redundancy;
use nalgebra::{DMatrix, DVector, Matrix6xX, SMatrix, SVector};
use robot::{Model, Workspace, crba, forward_kinematics, frame_jacobian};

/// `J` (6×n) of frame `ee` and `M` of `model` at `q`.
fn jacobian_and_mass(model: &Model, ee: &str, q: &[f64]) -> (Matrix6xX<f64>, DMatrix<f64>) {
    let mut ws = Workspace::new(model);
    let m = crba(model, &mut ws, q).clone();
    forward_kinematics(model, &mut ws, q);
    let mut j = Matrix6xX::zeros(model.dof());
    frame_jacobian(model, &ws, model.frame_index(ee).unwrap(), &mut j);
    (j, m)
}

/// `κ(Λ⁻¹) ε`, `Λ⁻¹ = J M⁻¹ Jᵀ`: the scale of the round-off of every solve with it.
fn kappa_eps(j: &Matrix6xX<f64>, m: &DMatrix<f64>) -> f64 {
    let lambda_inv = j * m.clone().cholesky().unwrap().solve(&j.transpose());
    let ev = lambda_inv.symmetric_eigenvalues();
    ev.max() / ev.min() * f64::EPSILON
}

/// `count` configurations of `model` inside its joint limits (10 % in from each), with `J` (6×n)
/// of frame `ee` and `M` at each.
fn samples(model: &Model, ee: &str, count: usize) -> Vec<(Vec<f64>, Matrix6xX<f64>, DMatrix<f64>)> {
    let mut rng = Lcg(2026);
    (0..count)
        .map(|_| {
            let q: Vec<f64> = (model.joints.iter())
                .map(|j| {
                    let (lo, hi) = (j.limits.lower, j.limits.upper);
                    let (lo, hi) = if lo.is_finite() && hi.is_finite() {
                        (lo + 0.1 * (hi - lo), hi - 0.1 * (hi - lo))
                    } else {
                        (-2.5, 2.5)
                    };
                    lo + (hi - lo) * rng.next()
                })
                .collect();
            let (j, m) = jacobian_and_mass(model, ee, &q);
            (q, j, m)
        })
        .collect()
}

fn load(path: &str) -> Model {
    Model::load(&models_dir().join(path)).unwrap().model
}

/// [`Redundancy::at`] on the fixed sizes of an arm of `N` joints, its maps back in dynamic
/// matrices for the checks.
struct Maps {
    jbar_t: DMatrix<f64>,
    null_t: DMatrix<f64>,
}

impl Maps {
    fn at<const N: usize>(
        arm: usize,
        q: &[f64],
        j: &Matrix6xX<f64>,
        m: &DMatrix<f64>,
    ) -> Result<Self, control::ControlError> {
        let r = Redundancy::<6, N>::at(
            arm,
            &SVector::from_column_slice(q),
            &SMatrix::from_fn(|a, b| j[(a, b)]),
            &SMatrix::from_fn(|a, b| m[(a, b)]),
        )?;
        Ok(Self {
            jbar_t: DMatrix::from_fn(6, N, |a, b| r.jbar_t[(a, b)]),
            null_t: DMatrix::from_fn(N, N, |a, b| r.null_t[(a, b)]),
        })
    }

    fn wrench(&self, tau: &DVector<f64>) -> DVector<f64> {
        &self.jbar_t * tau
    }

    fn posture(&self, tau: &DVector<f64>) -> DVector<f64> {
        &self.null_t * tau
    }
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a: f64, x| a.max(x.abs()))
}

#[test]
fn for_six_joints_the_generalised_inverse_is_the_inverse_and_there_is_no_posture_term() {
    let model = load("smart3s_6ax.urdf");
    for (q, j, m) in samples(&model, "ee", 50) {
        let r = Maps::at::<6>(1, &q, &j, &m).unwrap();
        let j6 = nalgebra::Matrix6::from_fn(|a, b| j[(a, b)]);
        let inv_t = j6.transpose().try_inverse().unwrap();
        let scale = inv_t.abs().max();
        let diff = (DMatrix::from_fn(6, 6, |a, b| r.jbar_t[(a, b)] - inv_t[(a, b)]))
            .abs()
            .max();
        let ke = kappa_eps(&j, &m);
        // In units of κ(Λ⁻¹) ε (κ up to 1.2e6 here), measured over the 50 configurations:
        // J̄ᵀ − J⁻ᵀ ≤ 0.059 (relative; 5.0e-13), Nᵀ ≤ 0.072 (7.3e-13); asserted at 0.3.
        assert!(
            diff <= 0.3 * ke * scale,
            "J̄ᵀ − J⁻ᵀ = {diff:.3e} (scale {scale:.3e}) at {q:?}"
        );
        assert!(
            max_abs(&r.null_t) <= 0.3 * ke,
            "Nᵀ = {:.3e} at {q:?}",
            max_abs(&r.null_t)
        );
    }
}

#[test]
fn for_seven_joints_the_posture_term_neither_moves_the_end_effector_nor_loads_the_object() {
    for (path, ee) in [
        ("panda/arm.toml", "panda_hand_tcp"),
        ("xarm7/arm.toml", "link_eef"),
    ] {
        let model = load(path);
        assert_eq!(model.dof(), 7, "{path}");
        let n = model.dof();
        let mut rng = Lcg(7);
        for (q, j, m) in samples(&model, ee, 50) {
            let r = Maps::at::<7>(1, &q, &j, &m).unwrap();
            // Every error below grows with the conditioning of Λ⁻¹ = J M⁻¹ Jᵀ (Cholesky solves
            // with it): each is bounded by a multiple of κ(Λ⁻¹) ε. Measured over the 100
            // configurations (κ up to 4.7e6, near the Panda's stretched elbow): J J̄ − I 48 κε,
            // the posture term's load 4.8 κε, h − J̄ᵀτ 0.026 κε, J M⁻¹ Nᵀτ 0.17 κε; asserted
            // with a margin of 4–6.
            let ke = kappa_eps(&j, &m);
            // J J̄ = I (6×6), i.e. J̄ᵀ Jᵀ = I.
            let e = (&r.jbar_t * j.transpose() - DMatrix::identity(6, 6))
                .abs()
                .max();
            assert!(e <= 200.0 * ke, "{path}: J J̄ − I = {e:.3e} at {q:?}");
            // The constrained dynamics as one system, independently of J̄: with the end
            // effector held (J q̈ = 0, bias terms aside), [M Jᵀ; J 0] [q̈; h] = [τ; 0].
            let mut kkt = DMatrix::zeros(n + 6, n + 6);
            kkt.view_mut((0, 0), (n, n)).copy_from(&m);
            kkt.view_mut((0, n), (n, 6)).copy_from(&j.transpose());
            kkt.view_mut((n, 0), (6, n)).copy_from(&j);
            let lu = kkt.lu();
            let tau0 = DVector::from_fn(n, |_, _| 20.0 * (rng.next() - 0.5));
            let scale = tau0.amax();
            let solve = |tau: &DVector<f64>| {
                let mut rhs = DVector::zeros(n + 6);
                rhs.rows_mut(0, n).copy_from(tau);
                let x = lu.solve(&rhs).unwrap();
                (x.rows(0, n).into_owned(), x.rows(n, 6).into_owned())
            };
            // A torque τ gives the held end effector the wrench J̄ᵀ τ …
            let (_, h) = solve(&tau0);
            let e = (&h - r.wrench(&tau0)).amax();
            assert!(
                e <= 0.1 * ke * h.amax(),
                "{path}: h − J̄ᵀτ = {e:.3e} at {q:?}"
            );
            // … and its posture part Nᵀ τ none: it moves the arm in its self-motion only.
            let posture = r.posture(&tau0);
            assert!(
                posture.amax() > 1e-3 * scale,
                "{path}: a posture term to test"
            );
            let (qdd, h) = solve(&posture);
            assert!(
                h.amax() <= 20.0 * ke * scale,
                "{path}: the posture term loads the object by {:.3e} at {q:?}",
                h.amax()
            );
            assert!((&j * &qdd).amax() <= 20.0 * ke * qdd.amax());
            // Free (nothing held) it does not accelerate the end effector: J M⁻¹ Nᵀ = 0.
            let free = &j * m.clone().cholesky().unwrap().solve(&posture);
            assert!(
                free.amax() <= ke * scale,
                "{path}: J M⁻¹ Nᵀτ = {:.3e}",
                free.amax()
            );
            // And J̄ᵀ Nᵀ = 0: the two parts of (4.5) are apart.
            assert!(r.wrench(&posture).amax() <= 20.0 * ke * scale);
        }
    }
}

#[test]
fn a_singular_configuration_is_refused_naming_the_arm() {
    let model = load("panda/arm.toml");
    // Joints 2, 4, 6 at zero: the Panda stretched upright, J loses rank.
    let q = vec![0.0; 7];
    let (j, m) = jacobian_and_mass(&model, "panda_hand_tcp", &q);
    let e = Maps::at::<7>(2, &q, &j, &m).err().unwrap().to_string();
    assert!(e.contains("arm 2") && e.contains("singular"), "{e}");
}

#[test]
fn a_mass_matrix_that_is_not_positive_definite_is_refused_naming_the_arm() {
    let model = load("panda/arm.toml");
    let (q, j, m) = samples(&model, "panda_hand_tcp", 1).remove(0);
    let e = Maps::at::<7>(1, &q, &j, &(-m)).err().unwrap().to_string();
    assert!(e.contains("arm 1") && e.contains("mass matrix"), "{e}");
}
