//! Grasp matrices of the symmetric formulation, eqs. (2.8)–(2.11) and (2.14).

use nalgebra::{Matrix3, Vector6};

use crate::virtual_stick::stick_wrench;
use crate::{Grasp, Matrix6x12, Matrix12x6, Vector12, skew};

/// Grasp matrix `W = [W_1 W_2]`, `W_i = [[I, O], [S(r_i), I]]`: `h_ext = W h`, eq. (2.9).
pub fn grasp_matrix(grasp: &Grasp) -> Matrix6x12 {
    let mut w = Matrix6x12::zeros();
    for (k, r) in [&grasp.r1, &grasp.r2].into_iter().enumerate() {
        let c = 6 * k;
        w.fixed_view_mut::<3, 3>(0, c).fill_with_identity();
        w.fixed_view_mut::<3, 3>(3, c).copy_from(&skew(r));
        w.fixed_view_mut::<3, 3>(3, c + 3).fill_with_identity();
    }
    w
}

/// Pseudo-inverse of the grasp matrix chosen by Walker et al.,
/// `W† = [[½I, O], [−½S_1, ½I], [½I, O], [−½S_2, ½I]]`, eq. (2.14).
///
/// `W W† = I_6`; `W† h_ext` splits the external wrench between the arms without
/// producing internal wrenches (`V† W† = O`).
pub fn grasp_matrix_pinv(grasp: &Grasp) -> Matrix12x6 {
    let half = Matrix3::identity() * 0.5;
    let mut w = Matrix12x6::zeros();
    for (k, r) in [&grasp.r1, &grasp.r2].into_iter().enumerate() {
        let row = 6 * k;
        w.fixed_view_mut::<3, 3>(row, 0).copy_from(&half);
        w.fixed_view_mut::<3, 3>(row + 3, 0)
            .copy_from(&(skew(r) * -0.5));
        w.fixed_view_mut::<3, 3>(row + 3, 3).copy_from(&half);
    }
    w
}

/// Grasp matrix at the stick tips, `W_s = [I_6 I_6]`: `h_ext = W_s h_s`, eq. (2.8).
pub fn stick_grasp_matrix() -> Matrix6x12 {
    let mut w = Matrix6x12::zeros();
    w.fixed_view_mut::<6, 6>(0, 0).fill_with_identity();
    w.fixed_view_mut::<6, 6>(0, 6).fill_with_identity();
    w
}

/// Right pseudo-inverse of `W_s`, `W_s† = ½ [I_6; I_6]`, eq. (2.11).
pub fn stick_grasp_matrix_pinv() -> Matrix12x6 {
    stick_grasp_matrix().transpose() * 0.5
}

/// External wrench `h_ext = W h = h_s,1 + h_s,2`: the resultant on the object at `C` of
/// the end-effector wrenches `h = [h_1; h_2]`, eq. (2.9).
pub fn external_wrench(grasp: &Grasp, h: &Vector12) -> Vector6<f64> {
    stick_wrench(&grasp.r1, &h.fixed_rows::<6>(0).into_owned())
        + stick_wrench(&grasp.r2, &h.fixed_rows::<6>(6).into_owned())
}
