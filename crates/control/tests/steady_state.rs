//! The steady-state predictor against the theory of ch. 4–5: the scaling of the internal wrench
//! with α and K_f on a rigid object, its absence for α = 0, its presence with an imperfect arm
//! gravity model, and agreement with the closed forms (4.8)…(5.50) wherever they apply.

#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use control::closed_forms::{
    GravityErrors, joint_space_steady_state, task_space_steady_state, virtual_stick_internal_wrench,
};
use control::grasp::Pair;
use control::steady_state::{PlanarObject, SteadyState, predict_planar};
use control::{PlanarCell, PlanarLaw, PlanarRegulator};
use nalgebra::{Matrix3, Vector3};

const TOL: f64 = 1e-9;

const RIGID: PlanarObject = PlanarObject::Rigid { mass: OBJECT_MASS };

fn compliant() -> PlanarObject {
    // Stiffer along the object than across it, torsion softer (an aluminium clamp).
    PlanarObject::Compliant {
        mass: OBJECT_MASS,
        stiffness: Matrix3::from_diagonal(&Vector3::new(2.0e5, 5.0e5, 2.0e3)),
        weight: None,
    }
}

fn predict(
    plant: &PlanarCell,
    controller_cell: &PlanarCell,
    law: PlanarLaw,
    object: &PlanarObject,
    mass_estimate: f64,
) -> (SteadyState, PlanarRegulator) {
    let q0 = start(plant);
    let mut reg = compress_regulator(controller_cell, law, &q0, mass_estimate);
    let ss = predict_planar(plant, object, &q0, &mut reg, None).unwrap();
    assert!(ss.residual < 1e-9, "residual {:.2e}", ss.residual);
    (ss, reg)
}

/// `g − ĝ` and `g_e − ĝ_e` at `q_ss`.
fn gravity_errors(
    plant: &PlanarCell,
    reg: &PlanarRegulator,
    q: &Pair<3>,
    mass: f64,
    mass_estimate: f64,
) -> GravityErrors<3> {
    let mut ws = plant.workspace();
    let mut kin = plant.kinematics_buffer();
    plant.kinematics(&mut ws, q, &mut kin);
    let est = reg.kinematics();
    GravityErrors {
        object: plant.object_gravity(mass) - reg.cell().object_gravity(mass_estimate),
        arms: [
            kin.gravity[0] - est.gravity[0],
            kin.gravity[1] - est.gravity[1],
        ],
    }
}

fn diag(a: f64, b: f64, c: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(a, b, c))
}

fn scaling_with_alpha_and_force_gain(
    law: fn(f64, Option<control::InternalForceLoop<3>>) -> PlanarLaw,
) {
    let plant = cell();
    let (reference, _) = predict(&plant, &plant, law(1.0, None), &RIGID, OBJECT_MASS);
    let h1 = reference.internal_wrench;
    println!("h_int,ss(α = 1, no loop) = {h1:?} (compression negative)");
    assert!(
        h1.x < -10.0,
        "the 5 mm squeeze compresses the object: {h1:?}"
    );
    for alpha in [0.0, 0.25, 0.5, 1.0] {
        for kf in [
            None,
            Some(Matrix3::identity() * 3.5),
            Some(diag(1.0, 2.0, 5.0)),
        ] {
            let fl = kf.map(|k| force_loop(k, Vector3::zeros()));
            let (ss, _) = predict(&plant, &plant, law(alpha, fl), &RIGID, OBJECT_MASS);
            let k = kf.unwrap_or_else(Matrix3::zeros);
            for c in 0..3 {
                let expected = alpha * h1[c] / (1.0 + k[(c, c)]);
                assert!(
                    (ss.internal_wrench[c] - expected).abs() < TOL,
                    "α = {alpha}, K_f = {kf:?}, component {c}: {} vs {expected}",
                    ss.internal_wrench[c]
                );
            }
            // The configuration does not depend on α or K_f for a rigid object.
            for i in 0..2 {
                assert!((ss.q[i] - reference.q[i]).amax() < 1e-12);
            }
        }
    }
}

#[test]
fn rigid_joint_space_internal_wrench_is_alpha_times_force_loop_reduction() {
    scaling_with_alpha_and_force_gain(joint_law);
}

#[test]
fn rigid_task_space_internal_wrench_is_alpha_times_force_loop_reduction() {
    scaling_with_alpha_and_force_gain(task_law);
}

#[test]
fn full_filtering_without_loop_gives_zero_internal_wrench() {
    let plant = cell();
    for law in [joint_law(0.0, None), task_law(0.0, None)] {
        for object in [RIGID, compliant()] {
            let (ss, _) = predict(&plant, &plant, law, &object, OBJECT_MASS);
            assert!(
                max_abs(&ss.internal_wrench) < TOL,
                "{:?}",
                ss.internal_wrench
            );
        }
    }
}

#[test]
fn imperfect_arm_gravity_leaves_internal_wrench_at_alpha_zero() {
    let plant = cell();
    let estimate = plant.with_scaled_dynamics(&[0.9, 1.1]);
    for law in [joint_law(0.0, None), task_law(0.0, None)] {
        let (ss, reg) = predict(&plant, &estimate, law, &RIGID, OBJECT_MASS);
        println!(
            "α = 0, ĝ = (0.9 g₁, 1.1 g₂): h_int,ss = {:?}",
            ss.internal_wrench
        );
        assert!(max_abs(&ss.internal_wrench) > 1.0);
        let errors = gravity_errors(&plant, &reg, &ss.q, OBJECT_MASS, OBJECT_MASS);
        let kin = reg.kinematics();
        let grasp = reg.grasp().maps(kin);
        let cf = match reg.law() {
            PlanarLaw::JointSpace(l) => joint_space_steady_state(
                l,
                &grasp,
                &kin.jacobian,
                &ss.q,
                reg.joint_references(),
                &errors,
            ),
            PlanarLaw::TaskSpace(l) => {
                task_space_steady_state(l, &grasp, &kin.jacobian, &ss.q, &ss.task_error, &errors)
            }
        }
        .unwrap();
        assert!(max_abs(&cf.external_residual) < TOL);
        assert!(max_abs(&(cf.internal_wrench - ss.internal_wrench)) < TOL);
        // (4.24)/(5.44) as printed, V† J⁻ᵀ (g − ĝ) at α = 0, has the opposite sign.
        let printed = -cf.internal_wrench;
        assert!(max_abs(&(printed - ss.internal_wrench)) > 1.0);
    }
}

/// Checks the predictor against the closed forms for one law / object / gravity estimate.
fn check_closed_form(
    law: PlanarLaw,
    object: &PlanarObject,
    arm_scale: [f64; 2],
    mass_estimate: f64,
) {
    let plant = cell();
    let estimate = plant.with_scaled_dynamics(&arm_scale);
    let (ss, reg) = predict(&plant, &estimate, law, object, mass_estimate);
    let mass = match object {
        PlanarObject::Rigid { mass } | PlanarObject::Compliant { mass, .. } => *mass,
    };
    let errors = gravity_errors(&plant, &reg, &ss.q, mass, mass_estimate);
    let kin = reg.kinematics();
    let grasp = reg.grasp().maps(kin);
    let cf = match reg.law() {
        PlanarLaw::JointSpace(l) => joint_space_steady_state(
            l,
            &grasp,
            &kin.jacobian,
            &ss.q,
            reg.joint_references(),
            &errors,
        ),
        PlanarLaw::TaskSpace(l) => {
            task_space_steady_state(l, &grasp, &kin.jacobian, &ss.q, &ss.task_error, &errors)
        }
    }
    .unwrap();
    println!(
        "{:?}: h_int,ss = {:?}, closed form {:?}, first-line residual {:.1e}",
        object,
        ss.internal_wrench,
        cf.internal_wrench,
        cf.external_residual.amax()
    );
    assert!(
        cf.external_residual.amax() < TOL,
        "{:?}",
        cf.external_residual
    );
    assert!(
        (cf.internal_wrench - ss.internal_wrench).amax() < TOL,
        "{:?} vs {:?}",
        cf.internal_wrench,
        ss.internal_wrench
    );
}

#[test]
fn predictor_agrees_with_joint_space_closed_forms() {
    let h_d = Vector3::new(-20.0, 5.0, 1.0);
    for object in [RIGID, compliant()] {
        // (4.8)
        check_closed_form(joint_law(0.5, None), &object, [1.0, 1.0], OBJECT_MASS);
        // (4.18): object mass under-estimated by half
        check_closed_form(joint_law(0.5, None), &object, [1.0, 1.0], 0.5 * OBJECT_MASS);
        // (4.24) ⚠: arm dynamics mis-estimated
        check_closed_form(joint_law(0.5, None), &object, [0.95, 1.05], OBJECT_MASS);
        // (4.28): loop with a non-zero internal-force reference
        check_closed_form(
            joint_law(0.5, Some(force_loop(control::ThesisGains::kf(), h_d))),
            &object,
            [1.0, 1.0],
            OBJECT_MASS,
        );
    }
}

#[test]
fn predictor_agrees_with_task_space_closed_forms() {
    let h_d = Vector3::new(-20.0, 5.0, 1.0);
    for object in [RIGID, compliant()] {
        // (5.24)
        check_closed_form(task_law(0.5, None), &object, [1.0, 1.0], OBJECT_MASS);
        // (5.40)
        check_closed_form(task_law(0.5, None), &object, [1.0, 1.0], 0.5 * OBJECT_MASS);
        // (5.44) ⚠
        check_closed_form(task_law(0.5, None), &object, [0.95, 1.05], OBJECT_MASS);
        // (5.49)
        check_closed_form(
            task_law(0.5, Some(force_loop(control::ThesisGains::kf(), h_d))),
            &object,
            [1.0, 1.0],
            OBJECT_MASS,
        );
    }
}

#[test]
fn symmetric_grasp_meets_the_virtual_stick_forms_on_a_rigid_object() {
    // (5.25) / (5.50): with C at the midpoint (r₁ = −r₂) and a rigid object, the absolute
    // position error vanishes and h_int,ss = h_int,d + α (I + K_f)⁻¹ K_p,r e_r,ss.
    let plant = cell();
    let h_d = Vector3::new(-10.0, 0.0, 0.0);
    for law in [
        task_law(1.0, None),
        task_law(0.5, None),
        task_law(0.5, Some(force_loop(control::ThesisGains::kf(), h_d))),
    ] {
        let (ss, reg) = predict(&plant, &plant, law, &RIGID, OBJECT_MASS);
        let PlanarLaw::TaskSpace(l) = reg.law() else {
            unreachable!()
        };
        let e_a = ss.task_error[0];
        assert!(
            e_a.x.abs() < 1e-12 && e_a.y.abs() < 1e-12,
            "e_a,p = {e_a:?}"
        );
        let h = virtual_stick_internal_wrench(l, &ss.task_error[1]);
        assert!((h - ss.internal_wrench).amax() < TOL);
        // The absolute orientation error balances the moment of the relative force:
        // k_o,a sin(ϑ̃_a/2) = −(p_r × f_r), f_r = K_p,r e_r,p.
        let p_r = ss.cooperative.p_r;
        let f_r = l.kp[1] * ss.task_error[1];
        let moment = p_r.x * f_r.y - p_r.y * f_r.x;
        assert!((l.kp[0][(2, 2)] * e_a.z + moment).abs() < 1e-6);
        println!(
            "α = {}: e_r,ss = {:?}, h_int,ss = {:?}",
            l.alpha, ss.task_error[1], ss.internal_wrench
        );
    }
}
