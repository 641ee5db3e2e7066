//! Symmetric formulation (Uchiyama–Dauchez), thesis §2.1.3: grasp matrix, its null
//! space, the decomposition into external and internal wrenches.

mod common;

use common::*;
use cooperative::grasp_matrix::*;
use cooperative::internal_wrench::*;
use cooperative::kinetostatics::*;
use cooperative::object_dynamics::{RigidObject, gravity_wrench};
use cooperative::virtual_stick::*;
use cooperative::{Grasp, Matrix12, Vector12};
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};
use proptest::prelude::*;

proptest! {
    /// (2.20), (2.21), `W W† = I`, `V† V = I`, `V† W† = O`, and `U⁻ᵀ Uᵀ = I`.
    #[test]
    fn grasp_and_null_space_identities(g in grasp()) {
        let w = grasp_matrix(&g);
        let wp = grasp_matrix_pinv(&g);
        let v = internal_basis(&g);
        let vp = internal_basis_left_inverse(&g);
        prop_assert!(rel(&(w * v), &Matrix6::zeros()) < TOL);
        prop_assert!(rel(&(w * wp), &Matrix6::identity()) < TOL);
        prop_assert!(rel(&(wp * w + v * vp), &Matrix12::identity()) < TOL);
        prop_assert!(rel(&(vp * v), &Matrix6::identity()) < TOL);
        prop_assert!(rel(&(vp * wp), &Matrix6::zeros()) < TOL);
        let u = u_matrix(&g);
        let u_inv_t = u_inverse_transpose(&g);
        prop_assert!(rel(&(u_inv_t * u.transpose()), &Matrix12::identity()) < TOL);
        prop_assert!(rel(&(u.transpose() * u_inv_t), &Matrix12::identity()) < TOL);
        // Uᵀ = [W† V] and U⁻ᵀ = [W; V†], block by block.
        prop_assert_eq!(u.transpose().fixed_columns::<6>(0).into_owned(), wp);
        prop_assert_eq!(u.transpose().fixed_columns::<6>(6).into_owned(), v);
        prop_assert_eq!(u_inv_t.fixed_rows::<6>(0).into_owned(), w);
        prop_assert_eq!(u_inv_t.fixed_rows::<6>(6).into_owned(), vp);
    }

    /// The matrix-free functions agree with the matrices, and compose/decompose and
    /// object_twist/ee_twists_from_object are mutual inverses.
    #[test]
    fn decomposition_matches_matrices(g in grasp(), h in vec12(50.0), v in vec12(2.0)) {
        let h_o = decompose(&g, &h);
        prop_assert!(rel(&h_o, &(u_inverse_transpose(&g) * h)) < TOL);
        prop_assert!(rel(&external_wrench(&g, &h), &(grasp_matrix(&g) * h)) < TOL);
        prop_assert!(rel(&internal_wrench(&g, &h), &(internal_basis_left_inverse(&g) * h)) < TOL);
        prop_assert!(rel(&compose(&g, &h_o), &h) < TOL);
        prop_assert!(rel(&compose(&g, &h_o), &(u_matrix(&g).transpose() * h_o)) < TOL);
        let v_o = object_twist(&g, &v);
        prop_assert!(rel(&v_o, &(u_matrix(&g) * v)) < TOL);
        prop_assert!(rel(&ee_twists_from_object(&g, &v_o), &v) < TOL);
    }

    /// Virtual work is the same in end-effector and object space: `vᵀh = v_oᵀh_o`.
    #[test]
    fn virtual_work_in_object_space(g in grasp(), h in vec12(50.0), v in vec12(2.0)) {
        let p = v.dot(&h);
        let p_o = object_twist(&g, &v).dot(&decompose(&g, &h));
        prop_assert!((p - p_o).abs() <= TOL * (v.norm() * h.norm()).max(1.0));
    }

    /// `h_int = ½ (h_s,2 − h_s,1)` and `h_ext = h_s,1 + h_s,2`, (2.6), (2.9).
    #[test]
    fn wrenches_are_sums_and_half_differences_at_the_stick_tips(g in grasp(), h in vec12(50.0)) {
        let hs1 = stick_wrench(&g.r1, &arm(&h, 0));
        let hs2 = stick_wrench(&g.r2, &arm(&h, 1));
        prop_assert!(rel(&external_wrench(&g, &h), &(hs1 + hs2)) < TOL);
        prop_assert!(rel(&internal_wrench(&g, &h), &((hs2 - hs1) * 0.5)) < TOL);
    }

    /// (2.6)–(2.7): `W_i` moves wrenches to the stick tip, `W_iᵀ` twists back, and power
    /// is preserved.
    #[test]
    fn virtual_stick_transforms(r in vec3(1.0), h in vec6(50.0), v_s in vec6(2.0)) {
        let w = stick_transform(&r);
        let h_s = stick_wrench(&r, &h);
        prop_assert!(rel(&h_s, &(w * h)) < TOL);
        let v = ee_twist_from_stick(&r, &v_s);
        prop_assert!(rel(&v, &(w.transpose() * v_s)) < TOL);
        prop_assert!(rel(&stick_twist(&r, &v), &v_s) < TOL);
        prop_assert!((v.dot(&h) - v_s.dot(&h_s)).abs() <= TOL * (v.norm() * h.norm()).max(1.0));
    }
}

/// The stick-tip form (2.8)–(2.12), (2.18)–(2.19), and its sign relative to `V`.
#[test]
fn stick_formulation_identities() {
    let ws = stick_grasp_matrix();
    let wsp = stick_grasp_matrix_pinv();
    let vs = stick_internal_basis();
    let vsp = stick_internal_basis_pinv();
    assert!(rel(&(ws * vs), &Matrix6::zeros()) < TOL);
    assert!(rel(&(ws * wsp), &Matrix6::identity()) < TOL);
    assert!(rel(&(wsp * ws + vs * vsp), &Matrix12::identity()) < TOL);
    assert!(rel(&(vsp * vs), &Matrix6::identity()) < TOL);
    // At the sticks W reduces to W_s and W† to W_s†, while V_s = −V.
    let g = Grasp::at_sticks();
    assert_eq!(grasp_matrix(&g), ws);
    assert_eq!(grasp_matrix_pinv(&g), wsp);
    assert_eq!(internal_basis(&g), -vs);
}

/// ⚠ `V†` is not the Moore–Penrose pseudo-inverse of `V` once `r_i ≠ 0`; only the
/// closed form completes `W` to an inverse of `Uᵀ`.
#[test]
fn v_pinv_is_not_moore_penrose() {
    let g = Grasp::new(Vector3::new(-0.4, 0.1, 0.0), Vector3::new(0.3, 0.0, 0.2));
    let v = internal_basis(&g);
    let vp = internal_basis_left_inverse(&g);
    let mp: SMatrix<f64, 6, 12> = (v.transpose() * v).try_inverse().unwrap() * v.transpose();
    assert!(
        rel(&(mp * v), &Matrix6::identity()) < TOL,
        "still a left inverse"
    );
    assert!((mp - vp).amax() > 1e-2, "but a different one");
    let wp = grasp_matrix_pinv(&g);
    assert!(
        (mp * wp).amax() > 1e-2,
        "Moore–Penrose leaks external wrench into h_int"
    );
    assert!(rel(&(vp * wp), &Matrix6::zeros()) < TOL);
}

/// Pure squeeze. EE 1 at `−d x̂`, EE 2 at `+d x̂` from `C`; each pushes toward `C` with
/// `F` and no moment: `f_1 = +F x̂`, `f_2 = −F x̂`.
/// * `f_ext = f_1 + f_2 = 0`; `μ_ext = r_1 × f_1 + r_2 × f_2 = 0` (forces along `r_i`).
/// * `f_int = ½ (f_2 − f_1) = −F x̂`: compression is negative; `μ_int = ½ (0 − 0) = 0`.
///
/// Pulling instead (`f_1 = −F x̂`, `f_2 = +F x̂`) gives the tension `f_int = +F x̂`.
#[test]
fn pure_squeeze_is_negative_internal_force() {
    let (d, f) = (0.25, 40.0);
    let g = Grasp::new(-d * Vector3::x(), d * Vector3::x());
    let push = |s: f64| {
        stack6(
            &six(&(s * f * Vector3::x()), &Vector3::zeros()),
            &six(&(-s * f * Vector3::x()), &Vector3::zeros()),
        )
    };
    let expected = |s: f64| {
        let mut h_o = Vector12::zeros();
        h_o.fixed_rows_mut::<3>(6)
            .copy_from(&(-s * f * Vector3::x()));
        h_o
    };
    for s in [1.0, -1.0] {
        let h_o = decompose(&g, &push(s));
        assert!(rel(&h_o, &expected(s)) < TOL, "{s}: {h_o}");
        assert!(rel(&compose(&g, &h_o), &push(s)) < TOL);
    }
}

/// Weight hold. Same grasp (`r_{1,2} = ∓d x̂`), object of mass `m`, gravity `−g₀ ẑ`, so
/// (2.52) at rest asks `h_ext = g_e = [m g₀ ẑ; 0]`.
///
/// (a) Each arm pushes up `½ m g₀ ẑ` with no moment. `f_ext = m g₀ ẑ`;
/// `μ_ext = (r_1 + r_2) × ½ m g₀ ẑ = 0`, so `h_ext = g_e`. `f_int = ½ (f_2 − f_1) = 0`;
/// `μ_int = ½ (r_2 × f_2 − r_1 × f_1) = ½ d m g₀ (x̂ × ẑ) = −½ d m g₀ ŷ`: the mid-span
/// bending moment `m g₀ (2d)/4` of a simply supported beam of span `2d`.
///
/// (b) `h = W† g_e` adds the moments that cancel that bending:
/// `μ_i = −½ r_i × m g₀ ẑ`, i.e. `μ_1 = −½ d m g₀ ŷ`, `μ_2 = +½ d m g₀ ŷ`, and `h_int = 0`.
#[test]
fn weight_hold_splits_into_external_and_bending() {
    let (d, m, g0) = (0.3, 2.5, 9.81);
    let g = Grasp::new(-d * Vector3::x(), d * Vector3::x());
    let object = RigidObject {
        mass: m,
        inertia: Matrix3::identity() * 0.01,
    };
    let g_e = gravity_wrench(&object, &Vector3::new(0.0, 0.0, -g0));
    assert!(rel(&g_e, &six(&(m * g0 * Vector3::z()), &Vector3::zeros())) < TOL);

    let up = six(&(0.5 * m * g0 * Vector3::z()), &Vector3::zeros());
    let h_o = decompose(&g, &stack6(&up, &up));
    let bending = -0.5 * d * m * g0 * Vector3::y();
    let expected = stack6(&g_e, &six(&Vector3::zeros(), &bending));
    assert!(rel(&h_o, &expected) < TOL, "{h_o}");

    let h = compose(&g, &stack6(&g_e, &Vector6::zeros()));
    let f = 0.5 * m * g0 * Vector3::z();
    let hand = stack6(
        &six(&f, &(-0.5 * d * m * g0 * Vector3::y())),
        &six(&f, &(0.5 * d * m * g0 * Vector3::y())),
    );
    assert!(rel(&h, &hand) < TOL, "{h}");
    assert!(rel(&(grasp_matrix_pinv(&g) * g_e), &hand) < TOL);
    assert!(rel(&internal_wrench(&g, &h), &Vector6::zeros()) < TOL);
}

/// Pure torsion about the bar axis: `μ_1 = −M x̂`, `μ_2 = +M x̂`, no forces.
/// `h_ext = 0` (moments cancel, no forces to transport); `μ_int = ½ (μ_2 − μ_1) = M x̂`.
#[test]
fn pure_torsion() {
    let (d, m) = (0.2, 3.0);
    let g = Grasp::new(-d * Vector3::x(), d * Vector3::x());
    let h = stack6(
        &six(&Vector3::zeros(), &(-m * Vector3::x())),
        &six(&Vector3::zeros(), &(m * Vector3::x())),
    );
    let expected = stack6(
        &Vector6::zeros(),
        &six(&Vector3::zeros(), &(m * Vector3::x())),
    );
    assert!(rel(&decompose(&g, &h), &expected) < TOL);
}

/// `v_int = 0` for end-effectors rigidly attached to one rigid body, and `v_ext` is
/// that body's twist at `C`, (2.23).
#[test]
fn rigid_motion_has_zero_internal_twist() {
    let g = Grasp::new(
        Vector3::new(-0.3, 0.1, 0.05),
        Vector3::new(0.35, -0.05, 0.1),
    );
    let v_c = Vector6::new(0.1, -0.2, 0.3, 0.7, -0.4, 0.9);
    let v = stack6(
        &ee_twist_from_stick(&g.r1, &v_c),
        &ee_twist_from_stick(&g.r2, &v_c),
    );
    let v_o = object_twist(&g, &v);
    assert!(rel(&v_o, &stack6(&v_c, &Vector6::zeros())) < TOL, "{v_o}");
}
