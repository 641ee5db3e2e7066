//! Newton–Euler dynamics of the held object, eqs. (2.52)–(2.57).
//!
//! `M_e v̇_ext + C_e v_ext + g_e = h_ext` (2.52): `h_ext` is the resultant wrench the arms
//! exert on the object at its centre of mass `C`, `v_ext` its twist there. At rest
//! `h_ext = g_e = [−m_e g; 0]` holds the weight up (`g` is the gravity acceleration,
//! e.g. `[0, 0, −9.81]`).
//!
//! Reference point change (2.54)–(2.57): `r_e` goes from the new point `C'` to `C`, both
//! fixed in the object, so `ṙ_e = ω × r_e`; `h_ext' = W_e h_ext`, `v_ext = W_eᵀ v_ext'`.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::virtual_stick::{ee_twist_from_stick, stick_transform, stick_wrench};

/// Mass and inertia of the object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidObject {
    /// Mass `m_e` (kg).
    pub mass: f64,
    /// Inertia tensor `Γ_e` about the centre of mass, **in the base frame**
    /// (`R Γ_body Rᵀ` for an object at orientation `R`).
    pub inertia: Matrix3<f64>,
}

/// Object inertia matrix `M_e = blockdiag(m_e I_3, Γ_e)`, eq. (2.53).
pub fn mass_matrix(object: &RigidObject) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * object.mass));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&object.inertia);
    m
}

/// Velocity terms `C_e v_ext = [0; ω × Γ_e ω]`, eq. (2.53).
pub fn velocity_terms(object: &RigidObject, v_ext: &Vector6<f64>) -> Vector6<f64> {
    let w = v_ext.fixed_rows::<3>(3).into_owned();
    let gyro = w.cross(&(object.inertia * w));
    Vector6::new(0.0, 0.0, 0.0, gyro[0], gyro[1], gyro[2])
}

/// Gravity term `g_e = [−m_e g; 0]`, eq. (2.53), `gravity` the acceleration vector.
pub fn gravity_wrench(object: &RigidObject, gravity: &Vector3<f64>) -> Vector6<f64> {
    let f = -gravity * object.mass;
    Vector6::new(f[0], f[1], f[2], 0.0, 0.0, 0.0)
}

/// The external wrench a motion requires, the left side of eq. (2.52):
/// `h_ext = M_e v̇_ext + C_e v_ext + g_e`.
pub fn inverse_dynamics(
    object: &RigidObject,
    v_ext: &Vector6<f64>,
    v_ext_dot: &Vector6<f64>,
    gravity: &Vector3<f64>,
) -> Vector6<f64> {
    mass_matrix(object) * v_ext_dot
        + velocity_terms(object, v_ext)
        + gravity_wrench(object, gravity)
}

/// `W_e = [[I, O], [S(r_e), I]]`, eq. (2.55).
pub fn reference_point_transform(r_e: &Vector3<f64>) -> Matrix6<f64> {
    stick_transform(r_e)
}

/// `M_e' = W_e M_e W_eᵀ`, eq. (2.57): the spatial inertia about `C'` (its angular block
/// is `Γ_e + m_e S(r_e) S(r_e)ᵀ`, the parallel-axis theorem).
pub fn shifted_mass_matrix(object: &RigidObject, r_e: &Vector3<f64>) -> Matrix6<f64> {
    let w = reference_point_transform(r_e);
    w * mass_matrix(object) * w.transpose()
}

/// `C_e' v_ext' = W_e C_e v_ext + W_e M_e Ẇ_eᵀ v_ext'`, eq. (2.57), with
/// `v_ext = W_eᵀ v_ext'` and `Ẇ_eᵀ v_ext' = [ω × (ω × r_e); 0]` (the centripetal
/// acceleration of `C` about `C'`).
pub fn shifted_velocity_terms(
    object: &RigidObject,
    r_e: &Vector3<f64>,
    v_ext_prime: &Vector6<f64>,
) -> Vector6<f64> {
    let w = v_ext_prime.fixed_rows::<3>(3).into_owned();
    let v_ext = ee_twist_from_stick(r_e, v_ext_prime);
    let a = w.cross(&w.cross(r_e)) * object.mass;
    let centripetal = Vector6::new(a[0], a[1], a[2], 0.0, 0.0, 0.0);
    stick_wrench(r_e, &(velocity_terms(object, &v_ext) + centripetal))
}

/// `g_e' = W_e g_e`, eq. (2.57).
pub fn shifted_gravity_wrench(
    object: &RigidObject,
    r_e: &Vector3<f64>,
    gravity: &Vector3<f64>,
) -> Vector6<f64> {
    stick_wrench(r_e, &gravity_wrench(object, gravity))
}

/// The external wrench at `C'` a motion requires, eq. (2.56):
/// `h_ext' = M_e' v̇_ext' + C_e' v_ext' + g_e'`.
pub fn shifted_inverse_dynamics(
    object: &RigidObject,
    r_e: &Vector3<f64>,
    v_ext_prime: &Vector6<f64>,
    v_ext_prime_dot: &Vector6<f64>,
    gravity: &Vector3<f64>,
) -> Vector6<f64> {
    shifted_mass_matrix(object, r_e) * v_ext_prime_dot
        + shifted_velocity_terms(object, r_e, v_ext_prime)
        + shifted_gravity_wrench(object, r_e, gravity)
}
