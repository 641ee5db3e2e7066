//! Task-oriented formulation (Chiacchio et al.): absolute and relative twists and
//! wrenches, eqs. (2.37)–(2.48).
//!
//! `v_t = [v_a; v_r] = T v` with `v_a = ½ (v_1 + v_2)`, `v_r = v_2 − v_1`; by virtual work
//! `h = Tᵀ h_t`, i.e. `h_t = T⁻ᵀ h`: `h_a = h_1 + h_2`, `h_r = ½ (h_2 − h_1)`.

use nalgebra::{Matrix6, SMatrix};

use crate::kinetostatics::stack;
use crate::{Grasp, Matrix12, Vector12, skew};

/// `T = [[½I_6, ½I_6], [−I_6, I_6]]`, so that `v_t = T v`, eq. (2.37).
pub fn task_matrix() -> Matrix12 {
    blocks(0.5, 0.5, -1.0, 1.0)
}

/// `T⁻¹ = [[I_6, −½I_6], [I_6, ½I_6]]`, eq. (2.43) ⚠ with the sign the thesis drops.
pub fn task_matrix_inverse() -> Matrix12 {
    blocks(1.0, -0.5, 1.0, 0.5)
}

/// Task-space twist `v_t = T v = [½ (v_1 + v_2); v_2 − v_1]`, eq. (2.37).
pub fn task_twist(v: &Vector12) -> Vector12 {
    let (v1, v2) = (v.fixed_rows::<6>(0), v.fixed_rows::<6>(6));
    stack(&((v1 + v2) * 0.5), &(v2 - v1))
}

/// End-effector twists from the task-space twist, `v = T⁻¹ v_t`:
/// `v_1 = v_a − ½ v_r`, `v_2 = v_a + ½ v_r`.
pub fn ee_twists_from_task(v_t: &Vector12) -> Vector12 {
    let (va, vr) = (v_t.fixed_rows::<6>(0), v_t.fixed_rows::<6>(6));
    stack(&(va - vr * 0.5), &(va + vr * 0.5))
}

/// Task-space wrench `h_t = T⁻ᵀ h = [h_1 + h_2; ½ (h_2 − h_1)]`, inverse of eq. (2.38).
pub fn task_wrench(h: &Vector12) -> Vector12 {
    let (h1, h2) = (h.fixed_rows::<6>(0), h.fixed_rows::<6>(6));
    stack(&(h1 + h2), &((h2 - h1) * 0.5))
}

/// End-effector wrenches from the task-space wrench, `h = Tᵀ h_t`:
/// `h_1 = ½ h_a − h_r`, `h_2 = ½ h_a + h_r`, eq. (2.38).
pub fn ee_wrenches_from_task(h_t: &Vector12) -> Vector12 {
    let (ha, hr) = (h_t.fixed_rows::<6>(0), h_t.fixed_rows::<6>(6));
    stack(&(ha * 0.5 - hr), &(ha * 0.5 + hr))
}

/// Stacked geometric Jacobian `J = blockdiag(J_1, J_2)`, eq. (2.25).
///
/// `N` must equal `N1 + N2` (checked at compile time).
pub fn stacked_jacobian<const N1: usize, const N2: usize, const N: usize>(
    j1: &SMatrix<f64, 6, N1>,
    j2: &SMatrix<f64, 6, N2>,
) -> SMatrix<f64, 12, N> {
    const { assert!(N == N1 + N2, "N must equal N1 + N2") };
    let mut j = SMatrix::<f64, 12, N>::zeros();
    j.fixed_view_mut::<6, N1>(0, 0).copy_from(j1);
    j.fixed_view_mut::<6, N2>(6, N1).copy_from(j2);
    j
}

/// Cooperative task-space Jacobian `J_t = T J = [[½J_1, ½J_2], [−J_1, J_2]]`,
/// `v_t = J_t q̇`, eq. (2.39).
///
/// `N` must equal `N1 + N2` (checked at compile time).
pub fn task_jacobian<const N1: usize, const N2: usize, const N: usize>(
    j1: &SMatrix<f64, 6, N1>,
    j2: &SMatrix<f64, 6, N2>,
) -> SMatrix<f64, 12, N> {
    const { assert!(N == N1 + N2, "N must equal N1 + N2") };
    let mut j = SMatrix::<f64, 12, N>::zeros();
    j.fixed_view_mut::<6, N1>(0, 0).copy_from(&(j1 * 0.5));
    j.fixed_view_mut::<6, N2>(0, N1).copy_from(&(j2 * 0.5));
    j.fixed_view_mut::<6, N1>(6, 0).copy_from(&(-j1));
    j.fixed_view_mut::<6, N2>(6, N1).copy_from(j2);
    j
}

/// `Φ = U T⁻¹`, with `v_o = Φ v_t` (2.42) and `h_t = Φᵀ h_o` (2.41), in closed form:
///
/// ```text
/// Φ = [[I, ½S(r_1 + r_2), O, ¼S(r_2 − r_1)],
///      [O, I,             O, O            ],
///      [O, S(r_2 − r_1),  I, ½S(r_1 + r_2)],
///      [O, O,             O, I            ]]   (3×3 blocks)
/// ```
///
/// It reduces to `I_12` at the virtual sticks, eq. (2.48). The closed form is derived
/// from `U` and `T⁻¹` (the tests check it against the product), not copied from the
/// partly garbled expansions (2.44)–(2.47).
pub fn phi_matrix(grasp: &Grasp) -> Matrix12 {
    let s_sum = skew(&(grasp.r1 + grasp.r2));
    let s_diff = skew(&(grasp.r2 - grasp.r1));
    let mut phi = Matrix12::identity();
    phi.fixed_view_mut::<3, 3>(0, 3).copy_from(&(s_sum * 0.5));
    phi.fixed_view_mut::<3, 3>(0, 9).copy_from(&(s_diff * 0.25));
    phi.fixed_view_mut::<3, 3>(6, 3).copy_from(&s_diff);
    phi.fixed_view_mut::<3, 3>(6, 9).copy_from(&(s_sum * 0.5));
    phi
}

/// `[[a I_6, b I_6], [c I_6, d I_6]]`.
fn blocks(a: f64, b: f64, c: f64, d: f64) -> Matrix12 {
    let i = Matrix6::<f64>::identity();
    let mut m = Matrix12::zeros();
    m.fixed_view_mut::<6, 6>(0, 0).copy_from(&(i * a));
    m.fixed_view_mut::<6, 6>(0, 6).copy_from(&(i * b));
    m.fixed_view_mut::<6, 6>(6, 0).copy_from(&(i * c));
    m.fixed_view_mut::<6, 6>(6, 6).copy_from(&(i * d));
    m
}
