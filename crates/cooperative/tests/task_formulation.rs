//! Task-oriented formulation, thesis §2.1.4–2.1.5: `T`, `T⁻¹`, `J_t`, `Φ`, and the
//! consistency of the three descriptions of the same motion and wrenches.

mod common;

use common::*;
use cooperative::kinetostatics::*;
use cooperative::task_space::*;
use cooperative::{Grasp, Matrix12};
use nalgebra::{SMatrix, SVector};
use proptest::prelude::*;

proptest! {
    /// `T T⁻¹ = I` with ⚠ the corrected sign of (2.43), and the matrix-free maps.
    #[test]
    fn task_matrix_and_inverse(v in vec12(2.0), h in vec12(50.0)) {
        let t = task_matrix();
        let t_inv = task_matrix_inverse();
        prop_assert!(rel(&(t * t_inv), &Matrix12::identity()) < TOL);
        prop_assert!(rel(&(t_inv * t), &Matrix12::identity()) < TOL);
        let v_t = task_twist(&v);
        prop_assert!(rel(&v_t, &(t * v)) < TOL);
        prop_assert!(rel(&ee_twists_from_task(&v_t), &v) < TOL);
        let h_t = task_wrench(&h);
        prop_assert!(rel(&h_t, &(t_inv.transpose() * h)) < TOL);
        prop_assert!(rel(&ee_wrenches_from_task(&h_t), &(t.transpose() * h_t)) < TOL);
        prop_assert!(rel(&ee_wrenches_from_task(&h_t), &h) < TOL);
    }

    /// The closed form of `Φ` equals the product `U T⁻¹` (2.42), and `h_t = Φᵀ h_o`,
    /// `v_o = Φ v_t` (2.41)–(2.42).
    #[test]
    fn phi_is_u_times_t_inverse(g in grasp(), v in vec12(2.0), h in vec12(50.0)) {
        let phi = phi_matrix(&g);
        prop_assert!(rel(&phi, &(u_matrix(&g) * task_matrix_inverse())) < TOL);
        prop_assert!(rel(&object_twist(&g, &v), &(phi * task_twist(&v))) < TOL);
        prop_assert!(rel(&task_wrench(&h), &(phi.transpose() * decompose(&g, &h))) < TOL);
    }

    /// Forces coincide in the two formulations, `f_a = f_ext`, `f_r = f_int`; only the
    /// moments carry transport terms (§2.1.5).
    #[test]
    fn forces_coincide_across_formulations(g in grasp(), h in vec12(50.0)) {
        let h_o = decompose(&g, &h);
        let h_t = task_wrench(&h);
        let f = |x: &cooperative::Vector12, at: usize| x.fixed_rows::<3>(at).into_owned();
        prop_assert!(rel(&f(&h_t, 0), &f(&h_o, 0)) < TOL);
        prop_assert!(rel(&f(&h_t, 6), &f(&h_o, 6)) < TOL);
    }

    /// `Φ = I_12` and `U = T` when kinematics is referred to the stick tips (2.48).
    #[test]
    fn phi_is_identity_at_the_sticks(v in vec12(2.0), h in vec12(50.0)) {
        let g = Grasp::at_sticks();
        prop_assert_eq!(phi_matrix(&g), Matrix12::identity());
        prop_assert!(rel(&(u_matrix(&g) * task_matrix_inverse()), &Matrix12::identity()) < TOL);
        prop_assert!(rel(&u_matrix(&g), &task_matrix()) < TOL);
        prop_assert!(rel(&decompose(&g, &h), &task_wrench(&h)) < TOL);
        prop_assert!(rel(&object_twist(&g, &v), &task_twist(&v)) < TOL);
    }

    /// Virtual work is the same in all three formulations: `vᵀh = v_oᵀh_o = v_tᵀh_t`.
    #[test]
    fn virtual_work_preserved_across_formulations(
        g in grasp(), v in vec12(2.0), h in vec12(50.0),
    ) {
        let p = v.dot(&h);
        let p_o = object_twist(&g, &v).dot(&decompose(&g, &h));
        let p_t = task_twist(&v).dot(&task_wrench(&h));
        let tol = TOL * (v.norm() * h.norm()).max(1.0);
        prop_assert!((p - p_o).abs() <= tol, "{p} vs {p_o}");
        prop_assert!((p - p_t).abs() <= tol, "{p} vs {p_t}");
    }

    /// `J = blockdiag(J_1, J_2)` (2.25) and `J_t = T J` (2.39), for the thesis' 6 + 7
    /// axes; `τ = J_tᵀ h_t = Jᵀ h` (2.40).
    #[test]
    fn task_jacobian_is_t_times_j(
        j1 in matrix::<6, 6>(), j2 in matrix::<6, 7>(), qd in matrix::<13, 1>(), h in vec12(50.0),
    ) {
        let j: SMatrix<f64, 12, 13> = stacked_jacobian(&j1, &j2);
        let jt: SMatrix<f64, 12, 13> = task_jacobian(&j1, &j2);
        prop_assert!(rel(&jt, &(task_matrix() * j)) < TOL);
        let qd1: SVector<f64, 6> = qd.fixed_rows::<6>(0).into_owned();
        let qd2: SVector<f64, 7> = qd.fixed_rows::<7>(6).into_owned();
        let v = stack6(&(j1 * qd1), &(j2 * qd2));
        prop_assert!(rel(&(j * qd), &v) < TOL);
        prop_assert!(rel(&(jt * qd), &task_twist(&v)) < TOL);
        prop_assert!(rel(&(jt.transpose() * task_wrench(&h)), &(j.transpose() * h)) < TOL);
    }
}
