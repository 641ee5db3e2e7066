//! Forward kinematics and Jacobians: the URDF chain against the DH table, the Jacobian against
//! finite differences of the forward kinematics.

mod common;

use common::{ROBOTS, Rng, model, spec};
use nalgebra::{Isometry3, Matrix6xX, Vector3};
use robot::dh::{dh_fixed_part, dh_frames};
use robot::{Workspace, forward_kinematics, frame_jacobian, manipulability};

fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        a.rotation.angle_to(&b.rotation),
    )
}

#[test]
fn urdf_chain_equals_dh_table() {
    for name in ROBOTS {
        let (spec, model) = (spec(name), model(name));
        let mut ws = Workspace::new(&model);
        let mut rng = Rng::new(0x5EED);
        let (ee, flange) = (
            model.frame_index("ee").unwrap(),
            model.frame_index("flange").unwrap(),
        );
        let mut worst = 0.0f64;
        for _ in 0..200 {
            let q = rng.config(&model);
            forward_kinematics(&model, &mut ws, &q);
            let dh = dh_frames(&spec, &q);
            let n = q.len();
            // DH frame F_i = link frame L_i · Tz(d_i) Tx(a_i) Rx(α_i).
            for i in 0..n {
                let f_i = ws.body_placements[i] * dh_fixed_part(&spec.joints[i].dh);
                let (dp, dr) = pose_error(&f_i, &dh[i + 1]);
                worst = worst.max(dp).max(dr);
            }
            for (frame, reference) in [(flange, &dh[n]), (ee, &dh[n + 1])] {
                let (dp, dr) = pose_error(&ws.frame_placements[frame], reference);
                worst = worst.max(dp).max(dr);
            }
        }
        println!("{name}: worst URDF-vs-DH pose difference over 200 configurations: {worst:.3e}");
        assert!(worst < 1e-12, "{name}: {worst:e}");
    }
}

#[test]
fn ee_frame_is_the_virtual_stick_offset_beyond_the_flange() {
    for name in ROBOTS {
        let model = model(name);
        let mut ws = Workspace::new(&model);
        let q = Rng::new(7).config(&model);
        forward_kinematics(&model, &mut ws, &q);
        let flange = ws.frame_placements[model.frame_index("flange").unwrap()];
        let ee = ws.frame_placements[model.frame_index("ee").unwrap()];
        let offset = flange.inverse() * ee;
        assert!((offset.translation.vector - Vector3::new(0.0, 0.0, 0.10)).norm() < 1e-14);
        assert!(offset.rotation.angle() < 1e-14);
    }
}

#[test]
fn jacobian_matches_central_differences_of_forward_kinematics() {
    let h = 1e-6;
    for name in ROBOTS {
        let model = model(name);
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut rng = Rng::new(42);
        let mut worst = 0.0f64;
        for frame in ["ee", "flange", "link4"] {
            let f = model.frame_index(frame).unwrap();
            for _ in 0..20 {
                let q = rng.config(&model);
                forward_kinematics(&model, &mut ws, &q);
                let mut j = Matrix6xX::zeros(n);
                frame_jacobian(&model, &ws, f, &mut j);
                for k in 0..n {
                    let mut qp = q.clone();
                    let mut qm = q.clone();
                    qp[k] += h;
                    qm[k] -= h;
                    forward_kinematics(&model, &mut ws, &qp);
                    let tp = ws.frame_placements[f];
                    forward_kinematics(&model, &mut ws, &qm);
                    let tm = ws.frame_placements[f];
                    let lin = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
                    // ω dt = log(R(q + h) R(q − h)ᵀ) / 2h, in the base frame.
                    let ang = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
                    let col = j.column(k);
                    worst = worst
                        .max((lin - col.fixed_rows::<3>(0)).norm())
                        .max((ang - col.fixed_rows::<3>(3)).norm());
                }
            }
        }
        println!("{name}: worst Jacobian-vs-finite-difference error {worst:.3e}");
        assert!(worst < 1e-7, "{name}: {worst:e}");
    }
}

#[test]
fn manipulability_is_the_product_of_singular_values() {
    let model = model("smart3s_6ax");
    let mut ws = Workspace::new(&model);
    let f = model.frame_index("ee").unwrap();
    let mut rng = Rng::new(3);
    for _ in 0..20 {
        let q = rng.config(&model);
        forward_kinematics(&model, &mut ws, &q);
        let mut j = Matrix6xX::zeros(6);
        frame_jacobian(&model, &ws, f, &mut j);
        let product: f64 = j.clone().svd(false, false).singular_values.iter().product();
        let w = manipulability(&j, &[0, 1, 2, 3, 4, 5]);
        assert!(
            (w - product).abs() <= 1e-10 * product.max(1e-3),
            "{w} vs {product}"
        );
        let lin = j.fixed_rows::<3>(0).into_owned();
        let product3: f64 = lin.svd(false, false).singular_values.iter().product();
        assert!((manipulability(&j, &[0, 1, 2]) - product3).abs() <= 1e-10 * product3.max(1e-3));
    }
}

#[test]
fn frame_acceleration_is_the_time_derivative_of_the_frame_twist() {
    // Along q(t) = q + t q̇ + ½ t² q̈: d/dt (J(q(t)) q̇(t)) at t = 0, by central differences.
    let h = 1e-6;
    for name in ROBOTS {
        let model = model(name);
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let f = model.frame_index("ee").unwrap();
        let mut rng = Rng::new(99);
        for _ in 0..20 {
            let (q, qd, qdd) = (rng.config(&model), rng.vector(n, 1.5), rng.vector(n, 3.0));
            let (lin, ang) = robot::frame_acceleration(&model, &mut ws, &q, &qd, &qdd, f);
            let twist = |s: f64, ws: &mut Workspace| {
                let qs: Vec<f64> = (0..n)
                    .map(|k| q[k] + s * qd[k] + 0.5 * s * s * qdd[k])
                    .collect();
                let qds = nalgebra::DVector::from_iterator(n, (0..n).map(|k| qd[k] + s * qdd[k]));
                forward_kinematics(&model, ws, &qs);
                let mut j = Matrix6xX::zeros(n);
                frame_jacobian(&model, ws, f, &mut j);
                j * qds
            };
            let d = (twist(h, &mut ws) - twist(-h, &mut ws)) / (2.0 * h);
            let err = (d.fixed_rows::<3>(0) - lin)
                .norm()
                .max((d.fixed_rows::<3>(3) - ang).norm());
            assert!(err < 1e-6 * d.norm().max(1.0), "{name}: {err:e}");
        }
    }
}
