//! Kinetostatic decomposition of the symmetric formulation: object-space wrenches and
//! twists, eqs. (2.13), (2.21), (2.23).
//!
//! `h = W† h_ext + V h_int = Uᵀ h_o` with `Uᵀ = [W† V]`. Because `W W† = I`, `W V = O`,
//! `V† W† = O` and `V† V = I`, the inverse is `U⁻ᵀ = [W; V†]`, i.e. `h_o = [W h; V† h]`.
//! By virtual work the dual map is `v_o = U v` with `U = [W†ᵀ; Vᵀ]`, and
//! `v = U⁻¹ v_o` with `U⁻¹ = [Wᵀ V†ᵀ]`. Every function here preserves power:
//! `vᵀ h = v_oᵀ h_o`.

use nalgebra::{Vector3, Vector6};

use crate::grasp_matrix::{external_wrench, grasp_matrix, grasp_matrix_pinv};
use crate::internal_wrench::{internal_basis, internal_basis_left_inverse, internal_wrench};
use crate::{Grasp, Matrix12, Vector12};

/// `U = [W†ᵀ; Vᵀ]`, the map `v_o = U v` from end-effector twists to object-space twists,
/// eq. (2.23).
pub fn u_matrix(grasp: &Grasp) -> Matrix12 {
    let mut u = Matrix12::zeros();
    u.fixed_view_mut::<6, 12>(0, 0)
        .copy_from(&grasp_matrix_pinv(grasp).transpose());
    u.fixed_view_mut::<6, 12>(6, 0)
        .copy_from(&internal_basis(grasp).transpose());
    u
}

/// `U⁻ᵀ = [W; V†]`, the map `h_o = U⁻ᵀ h` from end-effector wrenches to object-space
/// wrenches, inverse of eq. (2.13).
pub fn u_inverse_transpose(grasp: &Grasp) -> Matrix12 {
    let mut u = Matrix12::zeros();
    u.fixed_view_mut::<6, 12>(0, 0)
        .copy_from(&grasp_matrix(grasp));
    u.fixed_view_mut::<6, 12>(6, 0)
        .copy_from(&internal_basis_left_inverse(grasp));
    u
}

/// Kinetostatic decomposition, eq. (2.13): `h_o = [h_ext; h_int] = U⁻ᵀ h`, the external
/// and internal wrenches on the object from the end-effector wrenches `h = [h_1; h_2]`.
pub fn decompose(grasp: &Grasp, h: &Vector12) -> Vector12 {
    stack(&external_wrench(grasp, h), &internal_wrench(grasp, h))
}

/// Kinetostatic composition, eq. (2.13): `h = Uᵀ h_o = W† h_ext + V h_int`, the
/// end-effector wrenches that produce the given external and internal wrenches.
pub fn compose(grasp: &Grasp, h_o: &Vector12) -> Vector12 {
    let (f_e, mu_e) = split(h_o, 0);
    let (f_i, mu_i) = split(h_o, 6);
    let arm = |r: &Vector3<f64>, sign: f64| {
        let f = f_e * 0.5 + f_i * sign;
        let mu = (mu_e - r.cross(&f_e)) * 0.5 + (r.cross(&f_i) - mu_i) * -sign;
        Vector6::new(f[0], f[1], f[2], mu[0], mu[1], mu[2])
    };
    stack(&arm(&grasp.r1, -1.0), &arm(&grasp.r2, 1.0))
}

/// Object-space twist, eq. (2.23): `v_o = [v_ext; v_int] = U v`.
///
/// `v_ext = ½ (v_s,1 + v_s,2)` is the twist of the object at `C`; `v_int = v_s,2 − v_s,1`
/// is the relative twist of the stick tips, zero for a rigid object rigidly grasped.
pub fn object_twist(grasp: &Grasp, v: &Vector12) -> Vector12 {
    let (pd1, w1) = split(v, 0);
    let (pd2, w2) = split(v, 6);
    let pd_s1 = pd1 + grasp.r1.cross(&w1);
    let pd_s2 = pd2 + grasp.r2.cross(&w2);
    let ext_lin = (pd_s1 + pd_s2) * 0.5;
    let ext_ang = (w1 + w2) * 0.5;
    let int_lin = pd_s2 - pd_s1;
    let int_ang = w2 - w1;
    let mut v_o = Vector12::zeros();
    v_o.fixed_rows_mut::<3>(0).copy_from(&ext_lin);
    v_o.fixed_rows_mut::<3>(3).copy_from(&ext_ang);
    v_o.fixed_rows_mut::<3>(6).copy_from(&int_lin);
    v_o.fixed_rows_mut::<3>(9).copy_from(&int_ang);
    v_o
}

/// End-effector twists from the object-space twist, `v = U⁻¹ v_o = [Wᵀ V†ᵀ] v_o`, the
/// inverse of eq. (2.23): the stick tips move with `v_ext ∓ ½ v_int`.
pub fn ee_twists_from_object(grasp: &Grasp, v_o: &Vector12) -> Vector12 {
    let (pd_e, w_e) = split(v_o, 0);
    let (pd_i, w_i) = split(v_o, 6);
    let arm = |r: &Vector3<f64>, sign: f64| {
        let w = w_e + w_i * (0.5 * sign);
        let pd = pd_e + pd_i * (0.5 * sign) + w.cross(r);
        Vector6::new(pd[0], pd[1], pd[2], w[0], w[1], w[2])
    };
    stack(&arm(&grasp.r1, -1.0), &arm(&grasp.r2, 1.0))
}

fn split(x: &Vector12, at: usize) -> (Vector3<f64>, Vector3<f64>) {
    (
        x.fixed_rows::<3>(at).into_owned(),
        x.fixed_rows::<3>(at + 3).into_owned(),
    )
}

pub(crate) fn stack(a: &Vector6<f64>, b: &Vector6<f64>) -> Vector12 {
    let mut x = Vector12::zeros();
    x.fixed_rows_mut::<6>(0).copy_from(a);
    x.fixed_rows_mut::<6>(6).copy_from(b);
    x
}
