//! Closed-chain constraint (2.58) and its time derivative, for the thesis' 6 + 7 axes.

mod common;

use common::*;
use cooperative::Grasp;
use cooperative::closed_chain::*;
use cooperative::internal_wrench::internal_basis;
use cooperative::task_space::stacked_jacobian;
use cooperative::virtual_stick::ee_twist_from_stick;
use nalgebra::{SMatrix, SVector, UnitQuaternion, Vector3};
use proptest::prelude::*;

type A = SMatrix<f64, 6, 13>;

proptest! {
    /// `Vᵀ J` computed blockwise equals `Vᵀ · blockdiag(J_1, J_2)`, and `Vᵀ J q̇` is the
    /// internal twist of the end-effector twists.
    #[test]
    fn constraint_jacobian_is_v_transpose_j(
        g in grasp(), j1 in matrix::<6, 6>(), j2 in matrix::<6, 7>(), qd in matrix::<13, 1>(),
    ) {
        let a: A = constraint_jacobian(&g, &j1, &j2);
        let j: SMatrix<f64, 12, 13> = stacked_jacobian(&j1, &j2);
        prop_assert!(rel(&a, &(internal_basis(&g).transpose() * j)) < TOL);
        prop_assert!(rel(&(a * qd), &internal_twist(&g, &(j * qd))) < TOL);
    }

    /// End-effectors rigidly attached to one body satisfy the constraint, `Vᵀ v = 0`.
    #[test]
    fn rigid_motion_satisfies_the_constraint(g in grasp(), v_c in vec6(2.0)) {
        let v = stack6(&ee_twist_from_stick(&g.r1, &v_c), &ee_twist_from_stick(&g.r2, &v_c));
        prop_assert!(rel(&internal_twist(&g, &v), &SVector::<f64, 6>::zeros()) < TOL);
    }

    /// `d/dt (Vᵀ J)` against a central difference along `r_i(t) = r_i + t ṙ_i`,
    /// `J_i(t) = J_i + t J̇_i`. `Vᵀ J` is then quadratic in `t`, for which the central
    /// difference is exact: only rounding remains.
    #[test]
    fn constraint_jacobian_derivative_linear_paths(
        g in grasp(), gd in grasp(),
        j1 in matrix::<6, 6>(), j2 in matrix::<6, 7>(), j1d in matrix::<6, 6>(), j2d in matrix::<6, 7>(),
    ) {
        let at = |t: f64| -> A {
            let gt = Grasp::new(g.r1 + gd.r1 * t, g.r2 + gd.r2 * t);
            constraint_jacobian(&gt, &(j1 + j1d * t), &(j2 + j2d * t))
        };
        let h = 1e-3;
        let fd = (at(h) - at(-h)) / (2.0 * h);
        let d: A = constraint_jacobian_derivative(&g, &gd, &j1, &j2, &j1d, &j2d);
        prop_assert!(rel(&d, &fd) < 1e-11, "{}", rel(&d, &fd));
    }

    /// The same with sticks rotating rigidly with the end-effectors,
    /// `r_i(t) = exp(S(ω_i) t) r_i`, `ṙ_i = ω_i × r_i` ([`Grasp::rigid_rate`]).
    #[test]
    fn constraint_jacobian_derivative_rotating_sticks(
        g in grasp(), w1 in vec3(2.0), w2 in vec3(2.0),
        j1 in matrix::<6, 6>(), j2 in matrix::<6, 7>(), j1d in matrix::<6, 6>(), j2d in matrix::<6, 7>(),
    ) {
        let at = |t: f64| -> A {
            let gt = Grasp::new(
                UnitQuaternion::from_scaled_axis(w1 * t) * g.r1,
                UnitQuaternion::from_scaled_axis(w2 * t) * g.r2,
            );
            constraint_jacobian(&gt, &(j1 + j1d * t), &(j2 + j2d * t))
        };
        let h = 1e-5;
        let fd = (at(h) - at(-h)) / (2.0 * h);
        let rate = g.rigid_rate(&w1, &w2);
        let d: A = constraint_jacobian_derivative(&g, &rate, &j1, &j2, &j1d, &j2d);
        prop_assert!(rel(&d, &fd) < 1e-8, "{}", rel(&d, &fd));
    }
}

/// Stick vectors rotate with their end-effectors: `rigid_rate` is `ω_i × r_i`.
#[test]
fn rigid_rate_is_cross_product() {
    let g = Grasp::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(-0.3, 0.0, 0.1));
    let rate = g.rigid_rate(&Vector3::z(), &Vector3::x());
    assert_eq!(rate.r1, Vector3::new(-0.2, 0.1, 0.0));
    assert_eq!(rate.r2, Vector3::new(0.0, -0.1, 0.0));
}
