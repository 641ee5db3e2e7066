//! Object dynamics (2.52)–(2.57), checked by identities and against an independent
//! Newton–Euler formulation about an arbitrary body point.

mod common;

use common::*;
use cooperative::object_dynamics::*;
use nalgebra::{Matrix3, Vector3, Vector6};
use proptest::prelude::*;

/// A physically valid inertia: `R diag(a, b, c) Rᵀ` with the triangle inequality.
fn object() -> impl Strategy<Value = RigidObject> {
    (
        0.1..10.0f64,
        rotation(),
        prop::array::uniform3(0.05..1.0f64),
    )
        .prop_map(|(m, q, p)| {
            let (a, b, c) = (p[1] + p[2], p[0] + p[2], p[0] + p[1]);
            let r = q.to_rotation_matrix();
            RigidObject {
                mass: m,
                inertia: r.matrix()
                    * Matrix3::from_diagonal(&Vector3::new(a, b, c))
                    * r.matrix().transpose()
                    * 0.1,
            }
        })
}

fn lin(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(0).into_owned()
}

fn ang(v: &Vector6<f64>) -> Vector3<f64> {
    v.fixed_rows::<3>(3).into_owned()
}

/// At rest `h_ext = g_e` holds the weight up: `+m g₀ ẑ` for gravity `−g₀ ẑ`.
#[test]
fn at_rest_the_arms_hold_the_weight() {
    let o = RigidObject {
        mass: 3.0,
        inertia: Matrix3::identity() * 0.02,
    };
    let g = Vector3::new(0.0, 0.0, -9.81);
    let h = inverse_dynamics(&o, &Vector6::zeros(), &Vector6::zeros(), &g);
    assert!(
        rel(
            &h,
            &six(&Vector3::new(0.0, 0.0, 3.0 * 9.81), &Vector3::zeros())
        ) < TOL
    );
    // From a point C' with C = C' + r_e the same weight needs the moment r_e × m g₀ ẑ.
    let r_e = Vector3::new(0.2, 0.0, 0.0);
    let h = shifted_inverse_dynamics(&o, &r_e, &Vector6::zeros(), &Vector6::zeros(), &g);
    let f = Vector3::new(0.0, 0.0, 3.0 * 9.81);
    assert!(rel(&h, &six(&f, &r_e.cross(&f))) < TOL);
}

proptest! {
    /// `M_e` is symmetric positive definite and the gyroscopic term does no work,
    /// `v_extᵀ C_e v_ext = ω · (ω × Γ ω) = 0`.
    #[test]
    fn mass_matrix_and_velocity_terms(o in object(), v in vec6(3.0)) {
        let m = mass_matrix(&o);
        prop_assert!(rel(&m, &m.transpose()) < TOL);
        prop_assert!(m.cholesky().is_some());
        prop_assert!(v.dot(&velocity_terms(&o, &v)).abs() < TOL * v.norm_squared().max(1.0));
        prop_assert!(lin(&velocity_terms(&o, &v)).norm() == 0.0);
    }

    /// (2.56)–(2.57) are (2.52) moved to `C'`: `h_ext' = W_e h_ext` with
    /// `v_ext = W_eᵀ v_ext'` and the rigid-body acceleration
    /// `p̈_C = p̈_C' + ω̇ × r_e + ω × (ω × r_e)`.
    #[test]
    fn shifted_model_is_the_original_moved(
        o in object(), r_e in vec3(1.0), v_p in vec6(3.0), vd_p in vec6(3.0), g in vec3(10.0),
    ) {
        let (w, wd) = (ang(&v_p), ang(&vd_p));
        let v = six(&(lin(&v_p) + w.cross(&r_e)), &w);
        let vd = six(&(lin(&vd_p) + wd.cross(&r_e) + w.cross(&w.cross(&r_e))), &wd);
        let h = inverse_dynamics(&o, &v, &vd, &g);
        let expected = reference_point_transform(&r_e) * h;
        let h_p = shifted_inverse_dynamics(&o, &r_e, &v_p, &vd_p, &g);
        prop_assert!(rel(&h_p, &expected) < TOL, "{h_p} vs {expected}");
    }

    /// Against textbook Newton–Euler about a body point `O` with `c` from `O` to the
    /// centre of mass (`c = r_e`) and `Γ_O = Γ + m S(c) S(c)ᵀ`:
    /// `f = m (a_O + ω̇ × c + ω × (ω × c)) − m g`,
    /// `μ_O = Γ_O ω̇ + ω × Γ_O ω + m c × (a_O − g)`.
    #[test]
    fn shifted_model_matches_newton_euler_about_a_point(
        o in object(), c in vec3(1.0), v_p in vec6(3.0), vd_p in vec6(3.0), g in vec3(10.0),
    ) {
        let (w, wd, a_o) = (ang(&v_p), ang(&vd_p), lin(&vd_p));
        let m = o.mass;
        let s = c.cross_matrix();
        let gamma_o = o.inertia + s * s.transpose() * m;
        let f = (a_o + wd.cross(&c) + w.cross(&w.cross(&c)) - g) * m;
        let mu = gamma_o * wd + w.cross(&(gamma_o * w)) + c.cross(&(a_o - g)) * m;
        let h_p = shifted_inverse_dynamics(&o, &c, &v_p, &vd_p, &g);
        prop_assert!(rel(&h_p, &six(&f, &mu)) < TOL, "{h_p} vs {f} {mu}");
        // The angular block of M_e' is the parallel-axis inertia.
        let mp = shifted_mass_matrix(&o, &c);
        prop_assert!(rel(&mp.fixed_view::<3, 3>(3, 3).into_owned(), &gamma_o) < TOL);
        prop_assert!(rel(&mp, &mp.transpose()) < TOL);
    }

    /// Kinetic energy does not depend on the reference point:
    /// `v'ᵀ M_e' v' = vᵀ M_e v` with `v = W_eᵀ v'`.
    #[test]
    fn kinetic_energy_is_invariant(o in object(), r_e in vec3(1.0), v_p in vec6(3.0)) {
        let v = reference_point_transform(&r_e).transpose() * v_p;
        let t = v.dot(&(mass_matrix(&o) * v));
        let t_p = v_p.dot(&(shifted_mass_matrix(&o, &r_e) * v_p));
        prop_assert!((t - t_p).abs() <= TOL * t.max(1.0));
        prop_assert!(rel(&shifted_gravity_wrench(&o, &r_e, &Vector3::new(0.0, 0.0, -9.81)),
            &(reference_point_transform(&r_e) * gravity_wrench(&o, &Vector3::new(0.0, 0.0, -9.81)))) < TOL);
    }
}
