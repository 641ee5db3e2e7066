//! Internal wrenches of the symmetric formulation: the null space of the grasp matrix,
//! eqs. (2.10), (2.12), (2.13), (2.15), (2.19)–(2.21).
//!
//! ⚠ `V†` here is **not** the Moore–Penrose pseudo-inverse of `V`: it is the lower six
//! rows of `U⁻ᵀ`, where `Uᵀ = [W† V]` (see [`crate::kinetostatics`]). It satisfies
//! `V† V = I_6`, `V† W† = O` and `W† W + V V† = I_12`, so `h_int = V† h = ½ (h_s,2 − h_s,1)`.

use nalgebra::{Matrix3, Vector6};

use crate::virtual_stick::stick_wrench;
use crate::{Grasp, Matrix6x12, Matrix12x6, Vector12, skew};

/// Null-space basis of the grasp matrix,
/// `V = [[−I, O], [S_1, −I], [I, O], [−S_2, I]]`, so that `W V = O`, eq. (2.15).
pub fn internal_basis(grasp: &Grasp) -> Matrix12x6 {
    let mut v = Matrix12x6::zeros();
    for (k, (r, sign)) in [(&grasp.r1, -1.0), (&grasp.r2, 1.0)]
        .into_iter()
        .enumerate()
    {
        let row = 6 * k;
        v.fixed_view_mut::<3, 3>(row, 0)
            .copy_from(&(Matrix3::identity() * sign));
        v.fixed_view_mut::<3, 3>(row + 3, 0)
            .copy_from(&(skew(r) * -sign));
        v.fixed_view_mut::<3, 3>(row + 3, 3)
            .copy_from(&(Matrix3::identity() * sign));
    }
    v
}

/// The left inverse of `V` that completes `W` to `U⁻ᵀ = [W; V†]` (⚠ not Moore–Penrose):
/// `V† = [[−½I, O, ½I, O], [−½S_1, −½I, ½S_2, ½I]]`.
pub fn internal_basis_left_inverse(grasp: &Grasp) -> Matrix6x12 {
    let mut v = Matrix6x12::zeros();
    for (k, (r, sign)) in [(&grasp.r1, -0.5), (&grasp.r2, 0.5)]
        .into_iter()
        .enumerate()
    {
        let c = 6 * k;
        v.fixed_view_mut::<3, 3>(0, c)
            .copy_from(&(Matrix3::identity() * sign));
        v.fixed_view_mut::<3, 3>(3, c).copy_from(&(skew(r) * sign));
        v.fixed_view_mut::<3, 3>(3, c + 3)
            .copy_from(&(Matrix3::identity() * sign));
    }
    v
}

/// Internal wrench `h_int = V† h = ½ (h_s,2 − h_s,1)`, from eq. (2.13).
///
/// `f_int = ½ (f_2 − f_1)`: compression is negative when end-effector 2 lies on the
/// positive side of end-effector 1 along the axis considered.
pub fn internal_wrench(grasp: &Grasp, h: &Vector12) -> Vector6<f64> {
    (stick_wrench(&grasp.r2, &h.fixed_rows::<6>(6).into_owned())
        - stick_wrench(&grasp.r1, &h.fixed_rows::<6>(0).into_owned()))
        * 0.5
}

/// Null-space basis of `W_s` used with stick-tip wrenches, `V_s = [I_6; −I_6]`, eq. (2.12).
///
/// Its sign is opposite to `V` at `r_i = 0`: an internal wrench built on `V_s` is the
/// negative of [`internal_wrench`]. The rest of the crate uses `V`.
pub fn stick_internal_basis() -> Matrix12x6 {
    let mut v = Matrix12x6::zeros();
    v.fixed_view_mut::<6, 6>(0, 0).fill_with_identity();
    v.fixed_view_mut::<6, 6>(6, 0)
        .copy_from(&(-nalgebra::Matrix6::<f64>::identity()));
    v
}

/// Left inverse of `V_s` that satisfies eq. (2.19), `V_s† = ½ [I_6 −I_6]`.
pub fn stick_internal_basis_pinv() -> Matrix6x12 {
    stick_internal_basis().transpose() * 0.5
}
