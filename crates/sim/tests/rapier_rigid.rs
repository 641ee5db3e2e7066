//! The rigid closed chain at default settings: 5 s under gravity with the thesis' joint PD
//! (eq. K_p = (30e3, 20e3, 6e3), K_d = (2000, 400, 80) on joints 2, 3, 5) keeps the closure
//! (< 1e-6 m, < 1e-5 rad) and the sensed wrenches carry exactly the object's weight.

mod support;

use cooperative::grasp_matrix::external_wrench;
use cooperative::virtual_stick::Grasp;
use nalgebra::{DVector, Matrix3, SVector, Vector3, Vector6};
use sim::rapier::RapierPlant;
use sim::{ObjectModel, Plant, PlantConfig, Timing};
use support::{ArmStatics, measurement, planar, to_world};

const PERIOD: f64 = 0.002;

/// A bronze-like bar of 3 kg between the grasps (axis along y_W, radius 2 cm, the grasp
/// distance long), inertia about its centre in W axes.
fn bar() -> (f64, Matrix3<f64>) {
    let (m, r, l) = (3.0, 0.02, 0.0984);
    let perp = m * (3.0 * r * r + l * l) / 12.0;
    (
        m,
        Matrix3::from_diagonal(&Vector3::new(perp, 0.5 * m * r * r, perp)),
    )
}

struct Run {
    worst_closure: (f64, f64),
    h_ext: Vector6<f64>,
    moments: [f64; 2],
}

/// 5 s of τ = g(q) + K_p (q0 − q) − K_d q̇ every 2 ms.
fn run(c: &PlantConfig, offset: f64) -> Run {
    let kp = DVector::from_row_slice(&[30e3, 20e3, 6e3]);
    let kd = DVector::from_row_slice(&[2000.0, 400.0, 80.0]);
    let mut st = [ArmStatics::new(c, 0), ArmStatics::new(c, 1)];
    let mut plant = RapierPlant::new(c).expect("the plant builds");
    let mut meas = measurement(c);
    let mut worst: (f64, f64) = (0.0, 0.0);
    for _ in 0..(5.0 / PERIOD) as usize {
        plant.sense(&mut meas);
        let tau: Vec<DVector<f64>> = (0..2)
            .map(|k| {
                let m = &meas.arms[k];
                let mut target = c.arms[k].q0.clone();
                if k == 0 {
                    target[0] += offset;
                }
                st[k].gravity(&m.q) + kp.component_mul(&(&target - &m.q)) - kd.component_mul(&m.qd)
            })
            .collect();
        plant.advance_torques(&tau, PERIOD).expect("no divergence");
        let r = plant.truth().closure_residual;
        worst = (worst.0.max(r.0), worst.1.max(r.1));
    }
    plant.sense(&mut meas);
    let x = [
        st[0].kinematics(&meas.arms[0].q),
        st[1].kinematics(&meas.arms[1].q),
    ];
    let h = [
        to_world(&x[0], &meas.arms[0].wrench),
        to_world(&x[1], &meas.arms[1].wrench),
    ];
    let centre = 0.5 * (x[0].translation.vector + x[1].translation.vector);
    let grasp = Grasp::new(
        x[0].translation.vector - centre,
        x[1].translation.vector - centre,
    );
    let mut h12 = SVector::<f64, 12>::zeros();
    h12.fixed_rows_mut::<6>(0).copy_from(&h[0]);
    h12.fixed_rows_mut::<6>(6).copy_from(&h[1]);
    let moments = [
        h[0].fixed_rows::<3>(3).norm(),
        h[1].fixed_rows::<3>(3).norm(),
    ];
    Run {
        worst_closure: worst,
        h_ext: external_wrench(&grasp, &h12),
        moments,
    }
}

/// At rest the object's Newton–Euler equations (2.52) leave `h_ext = [−m g; 0]` about C.
fn weight_error(c: &PlantConfig, mass: f64, h_ext: &Vector6<f64>) -> f64 {
    let g = c.gravity;
    let expected = Vector6::new(-mass * g.x, -mass * g.y, -mass * g.z, 0.0, 0.0, 0.0);
    (h_ext - expected).norm() / (mass * g.norm())
}

#[test]
fn rigid_object_with_mass_at_default_settings() {
    let (mass, inertia) = bar();
    let c = planar(
        ObjectModel::Rigid {
            mass,
            inertia,
            spherical_grasps: false,
        },
        true,
    );
    assert_eq!(c.timing, Timing::default());
    let r = run(&c, 0.0);
    let e = weight_error(&c, mass, &r.h_ext);
    println!(
        "timing {:?}: worst closure residual {:.3e} m, {:.3e} rad; h_ext = {:?}; weight error {e:.3e}",
        c.timing,
        r.worst_closure.0,
        r.worst_closure.1,
        r.h_ext.as_slice()
    );
    assert!(
        r.worst_closure.0 < 1e-6 && r.worst_closure.1 < 1e-5,
        "{:?}",
        r.worst_closure
    );
    assert!(e < 1e-3, "{e:.3e}");
}

#[test]
fn massless_rigid_object_carries_no_external_wrench() {
    let c = planar(
        ObjectModel::Rigid {
            mass: 0.0,
            inertia: Matrix3::zeros(),
            spherical_grasps: false,
        },
        true,
    );
    let r = run(&c, 0.0);
    println!(
        "massless: worst closure {:.3e} m, {:.3e} rad; |h_ext| = {:.3e}",
        r.worst_closure.0,
        r.worst_closure.1,
        r.h_ext.norm()
    );
    assert!(
        r.worst_closure.0 < 1e-6 && r.worst_closure.1 < 1e-5,
        "{:?}",
        r.worst_closure
    );
    // W h = 0 for a massless object: the sensed wrenches are purely internal.
    assert!(r.h_ext.norm() < 1e-6, "{:.3e}", r.h_ext.norm());
}

#[test]
fn spherical_grasps_transmit_no_moment() {
    let (mass, inertia) = bar();
    let c = planar(
        ObjectModel::Rigid {
            mass,
            inertia,
            spherical_grasps: true,
        },
        true,
    );
    let r = run(&c, 0.0);
    let e = weight_error(&c, mass, &r.h_ext);
    println!(
        "spherical grasps: worst grasp-distance residual {:.3e} m; |μ1|, |μ2| = {:.3e}, {:.3e} N·m; weight error {e:.3e}",
        r.worst_closure.0, r.moments[0], r.moments[1]
    );
    assert!(r.worst_closure.0 < 1e-6);
    assert!(r.moments[0] < 1e-9 && r.moments[1] < 1e-9);
    assert!(e < 1e-3, "{e:.3e}");
}

/// Arm 1 aims 0.02 rad beyond the start on joint 2: the chain moves, then rests squeezing the
/// object (internal forces of several hundred N), still closed and still carrying its weight.
#[test]
fn rigid_object_under_a_squeezing_pd() {
    let (mass, inertia) = bar();
    let c = planar(
        ObjectModel::Rigid {
            mass,
            inertia,
            spherical_grasps: false,
        },
        true,
    );
    let r = run(&c, 0.02);
    let e = weight_error(&c, mass, &r.h_ext);
    println!(
        "squeezing PD: worst closure {:.3e} m, {:.3e} rad; weight error {e:.3e}; |μ1| = {:.1} N·m",
        r.worst_closure.0, r.worst_closure.1, r.moments[0]
    );
    assert!(
        r.worst_closure.0 < 1e-6 && r.worst_closure.1 < 1e-5,
        "{:?}",
        r.worst_closure
    );
    assert!(e < 1e-3, "{e:.3e}");
}
