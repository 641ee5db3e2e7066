//! Joint torques are exact on the real models: a configuration held by τ = g(q) stays put, and
//! in the closed chain the sensed constraint wrench satisfies the statics `Jᵀ h = τ − g(q)`.

mod support;

use nalgebra::{DVector, Vector3, Vector6};
use sim::rapier::RapierPlant;
use sim::{ObjectModel, Plant, PlantConfig};
use support::{ArmStatics, measurement, planar, spatial, to_world};

const PERIOD: f64 = 0.002;
const SETTLE: f64 = 4.0;

/// Holds the start configuration for 5 s with τ = g(q0); returns the largest joint excursion.
fn hold(mut c: PlantConfig) -> f64 {
    c.friction = false;
    let tau: Vec<DVector<f64>> = (0..2)
        .map(|k| ArmStatics::new(&c, k).gravity(&c.arms[k].q0))
        .collect();
    let mut plant = RapierPlant::new(&c).expect("the plant builds");
    // The URDF collision geometry is there, and no two links of one arm touch at the start.
    let colliders = plant.collider_counts();
    assert!(colliders[0] > 0 && colliders[1] > 0, "{colliders:?}");
    // Planar: no two links of one arm touch. Spatial: the full models' non-adjacent wrist
    // links sit within Rapier's contact prediction distance (speculative pairs, no impulse
    // at rest: the hold below is exact regardless).
    let contacts = plant.active_contacts();
    println!("collider pairs in (speculative) contact at the start: {contacts}");
    if c.arms[0].model.dof() == 3 {
        assert_eq!(contacts, 0);
    }
    let mut worst: f64 = 0.0;
    for _ in 0..(5.0 / PERIOD) as usize {
        plant.advance_torques(&tau, PERIOD).expect("no divergence");
        for k in 0..2 {
            worst = worst.max((&plant.truth().q[k] - &c.arms[k].q0).amax());
        }
    }
    worst
}

#[test]
fn gravity_compensation_holds_the_planar_arms() {
    let worst = hold(planar(ObjectModel::None, true));
    println!("planar hold: worst joint excursion over 5 s = {worst:.3e} rad");
    assert!(worst < 1e-9, "{worst:.3e} rad");
}

#[test]
fn gravity_compensation_holds_the_spatial_arms() {
    let worst = hold(spatial(ObjectModel::None, true));
    println!("spatial (13 DOF) hold: worst joint excursion over 5 s = {worst:.3e} rad (or m)");
    assert!(worst < 1e-9, "{worst:.3e}");
}

/// Arms held by τ = g(q0) + Jᵀ h* with an internal squeeze h* (W h* = 0): the plant stays at
/// rest and the sensed wrenches satisfy `Jᵀ h = τ − g` per arm.
fn closed_chain_statics(mut c: PlantConfig) -> f64 {
    c.friction = false;
    let mut st = [ArmStatics::new(&c, 0), ArmStatics::new(&c, 1)];
    let x = [
        st[0].kinematics(&c.arms[0].q0),
        st[1].kinematics(&c.arms[1].q0),
    ];
    let d = x[1].translation.vector - x[0].translation.vector;
    let u = d.normalize();
    // 80 N of compression along the line of the end effectors, plus a couple about the plane
    // normal (x_W) that the two grasps share: EE 1 pushes towards 2, EE 2 towards 1.
    let f = 80.0 * u;
    let m = Vector3::new(3.0, 0.0, 0.0);
    let h1 = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
    let m2 = -m - d.cross(&-f);
    let h2 = Vector6::new(-f.x, -f.y, -f.z, m2.x, m2.y, m2.z);
    let tau: Vec<DVector<f64>> = (0..2)
        .map(|k| {
            let h = if k == 0 { h1 } else { h2 };
            let q0 = c.arms[k].q0.clone();
            st[k].kinematics(&q0);
            st[k].gravity(&q0) + st[k].0.jac.transpose() * h
        })
        .collect();
    // Constant torques need not hold a closed chain stably (gravity can make q0 a saddle on
    // the constraint manifold), so a joint PD on top settles it: K_p = 1000 s⁻² and
    // K_d = 60 s⁻¹ times each joint's reflected inertia. At rest the statics holds whatever
    // the settled configuration; the check uses the torques actually applied and g at the
    // measured q.
    let gains = |k: usize, s: f64| {
        DVector::from_iterator(
            c.arms[k].model.dof(),
            c.arms[k].model.joints.iter().map(|j| s * j.armature),
        )
    };
    let (kp, kd) = (
        [gains(0, 1000.0), gains(1, 1000.0)],
        [gains(0, 60.0), gains(1, 60.0)],
    );
    let mut plant = RapierPlant::new(&c).expect("the plant builds");
    let mut meas = measurement(&c);
    for _ in 0..(SETTLE / PERIOD) as usize {
        plant.sense(&mut meas);
        let t: Vec<DVector<f64>> = (0..2)
            .map(|k| {
                let m = &meas.arms[k];
                &tau[k] + kp[k].component_mul(&(&c.arms[k].q0 - &m.q)) - kd[k].component_mul(&m.qd)
            })
            .collect();
        plant.advance_torques(&t, PERIOD).expect("no divergence");
    }
    let tau = plant.truth().torque.clone();
    plant.sense(&mut meas);
    let mut worst: f64 = 0.0;
    for k in 0..2 {
        let q = meas.arms[k].q.clone();
        let x = st[k].kinematics(&q);
        let h = to_world(&x, &meas.arms[k].wrench);
        let rhs = &tau[k] - st[k].gravity(&q);
        let lhs = st[k].0.jac.transpose() * h;
        let rel = (&lhs - &rhs).norm() / rhs.norm();
        println!(
            "arm {}: |Jᵀh − (τ − g)| / |τ − g| = {rel:.3e}, |q − q0| = {:.3e}, |q̇| = {:.3e}, closure {:.3e} m",
            k + 1,
            (&q - &c.arms[k].q0).amax(),
            meas.arms[k].qd.amax(),
            plant.truth().closure_residual.0
        );
        worst = worst.max(rel);
    }
    worst
}

#[test]
fn closed_chain_statics_planar_massless_object() {
    let c = planar(
        ObjectModel::Rigid {
            mass: 0.0,
            inertia: nalgebra::Matrix3::zeros(),
            spherical_grasps: false,
        },
        true,
    );
    let rel = closed_chain_statics(c);
    assert!(rel < 1e-6, "{rel:.3e}");
}

#[test]
fn closed_chain_statics_spatial_massless_object() {
    let c = spatial(
        ObjectModel::Rigid {
            mass: 0.0,
            inertia: nalgebra::Matrix3::zeros(),
            spherical_grasps: false,
        },
        true,
    );
    let rel = closed_chain_statics(c);
    assert!(rel < 1e-6, "{rel:.3e}");
}

/// Two plants built from one configuration and driven alike stay bit-identical.
#[test]
fn runs_are_deterministic() {
    let (mass, inertia) = (2.0, nalgebra::Matrix3::identity() * 1e-3);
    let c = planar(
        ObjectModel::Rigid {
            mass,
            inertia,
            spherical_grasps: false,
        },
        true,
    );
    let mut plants = [
        RapierPlant::new(&c).expect("builds"),
        RapierPlant::new(&c).expect("builds"),
    ];
    let tau = [
        DVector::from_row_slice(&[10.0, -300.0, 20.0]),
        DVector::from_row_slice(&[-5.0, 250.0, 3.0]),
    ];
    for _ in 0..200 {
        for p in plants.iter_mut() {
            let _ = p.advance_torques(&tau, PERIOD);
        }
    }
    let (a, b) = (plants[0].truth(), plants[1].truth());
    assert_eq!(a.q, b.q);
    assert_eq!(a.qd, b.qd);
    assert_eq!(a.wrench, b.wrench);
}
