//! Kinematic constraint of the closed chain, eq. (2.58): `v_int = Vᵀ v = Vᵀ J q̇ = 0`
//! for a rigid object rigidly grasped, and its time derivative (needed to write the
//! constraint at acceleration level, `Vᵀ J q̈ + d/dt(Vᵀ J) q̇ = 0`).
//!
//! With `V = [V_1; V_2]`, `V_1ᵀ = [[−I, −S_1], [O, −I]]` and `V_2ᵀ = [[I, S_2], [O, I]]`,
//! so `Vᵀ v = v_s,2 − v_s,1`: the relative twist of the stick tips.

use nalgebra::{Matrix3, SMatrix, Vector6};

use crate::kinetostatics::object_twist;
use crate::{Grasp, Vector12, skew};

/// Internal (stick-tip relative) twist `v_int = Vᵀ v`, the residual of eq. (2.58).
pub fn internal_twist(grasp: &Grasp, v: &Vector12) -> Vector6<f64> {
    object_twist(grasp, v).fixed_rows::<6>(6).into_owned()
}

/// Closed-chain constraint Jacobian `Vᵀ J = [V_1ᵀ J_1, V_2ᵀ J_2]` (6 × (n_1 + n_2)),
/// eq. (2.58), from the geometric Jacobians `J_i` (6 × n_i, linear rows first).
///
/// `N` must equal `N1 + N2` (checked at compile time).
pub fn constraint_jacobian<const N1: usize, const N2: usize, const N: usize>(
    grasp: &Grasp,
    j1: &SMatrix<f64, 6, N1>,
    j2: &SMatrix<f64, 6, N2>,
) -> SMatrix<f64, 6, N> {
    const { assert!(N == N1 + N2, "N must equal N1 + N2") };
    let mut a = SMatrix::<f64, 6, N>::zeros();
    put_block(&mut a, 0, j1, &skew(&grasp.r1), -1.0);
    put_block(&mut a, N1, j2, &skew(&grasp.r2), 1.0);
    a
}

/// Time derivative of the constraint Jacobian,
/// `d/dt (Vᵀ J) = V̇ᵀ J + Vᵀ J̇`, where `V̇` has blocks `±S(ṙ_i)` (`grasp_rate` holds
/// `ṙ_1`, `ṙ_2`; for sticks rigidly attached to the end-effectors use
/// [`Grasp::rigid_rate`]) and `J̇_i` are the time derivatives of the geometric Jacobians.
///
/// `N` must equal `N1 + N2` (checked at compile time).
pub fn constraint_jacobian_derivative<const N1: usize, const N2: usize, const N: usize>(
    grasp: &Grasp,
    grasp_rate: &Grasp,
    j1: &SMatrix<f64, 6, N1>,
    j2: &SMatrix<f64, 6, N2>,
    j1_dot: &SMatrix<f64, 6, N1>,
    j2_dot: &SMatrix<f64, 6, N2>,
) -> SMatrix<f64, 6, N> {
    const { assert!(N == N1 + N2, "N must equal N1 + N2") };
    let mut a = SMatrix::<f64, 6, N>::zeros();
    put_block(&mut a, 0, j1_dot, &skew(&grasp.r1), -1.0);
    put_block(&mut a, N1, j2_dot, &skew(&grasp.r2), 1.0);
    // V̇ᵀ J: only the linear rows see ṙ_i, through S(ṙ_i) J_i,angular.
    add_rate_block(&mut a, 0, j1, &skew(&grasp_rate.r1), -1.0);
    add_rate_block(&mut a, N1, j2, &skew(&grasp_rate.r2), 1.0);
    a
}

/// Writes `sign · [J_lin + S J_ang; J_ang]` into the columns starting at `col`.
fn put_block<const NI: usize, const N: usize>(
    a: &mut SMatrix<f64, 6, N>,
    col: usize,
    j: &SMatrix<f64, 6, NI>,
    s: &Matrix3<f64>,
    sign: f64,
) {
    let lin = j.fixed_rows::<3>(0) + s * j.fixed_rows::<3>(3);
    a.fixed_view_mut::<3, NI>(0, col).copy_from(&(lin * sign));
    a.fixed_view_mut::<3, NI>(3, col)
        .copy_from(&(j.fixed_rows::<3>(3) * sign));
}

/// Adds `sign · S J_ang` to the linear rows of the columns starting at `col`.
fn add_rate_block<const NI: usize, const N: usize>(
    a: &mut SMatrix<f64, 6, N>,
    col: usize,
    j: &SMatrix<f64, 6, NI>,
    s_rate: &Matrix3<f64>,
    sign: f64,
) {
    let extra = s_rate * j.fixed_rows::<3>(3) * sign;
    let mut view = a.fixed_view_mut::<3, NI>(0, col);
    view += extra;
}
