//! Braked joints and the planar 3R arms of the regulation experiments: the locked sub-model
//! equals the full model with those joints held; planar inverse kinematics inverts the planar
//! forward kinematics, which itself equals the 3-D forward kinematics projected on the plane.

mod common;

use std::f64::consts::FRAC_PI_2;

use common::{Rng, model};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use robot::planar::{Elbow, PlanarArm, wrap};
use robot::plane::{EeAxis, PlanarFrame, PlanarPose};
use robot::{Model, Workspace, crba, forward_kinematics, gravity, lock_joints, rnea};

/// One arm of the cell of design notes §4, braked for the planar experiments.
struct Arm {
    full: Model,
    locked: Vec<(usize, f64)>,
    free: [usize; 3],
    base: Isometry3<f64>,
}

fn arms() -> [Arm; 2] {
    let arm2_base = Isometry3::from_parts(
        Translation3::new(0.226, 2.2064, -0.85),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
    );
    [
        Arm {
            full: model("smart3s_6ax"),
            locked: vec![(0, FRAC_PI_2), (3, 0.0), (5, FRAC_PI_2)],
            free: [1, 2, 4],
            base: Isometry3::identity(),
        },
        Arm {
            full: model("smart3s_7ax"),
            locked: vec![(0, 0.4), (1, FRAC_PI_2), (4, 0.0), (6, -FRAC_PI_2)],
            free: [2, 3, 5],
            base: arm2_base,
        },
    ]
}

/// The thesis' planar frame: planar x = +y_W, planar y = +z_W.
fn thesis_plane() -> PlanarFrame {
    PlanarFrame::new(Vector3::zeros(), Vector3::y(), Vector3::z()).unwrap()
}

fn full_config(arm: &Arm, free_q: &[f64; 3]) -> Vec<f64> {
    let mut q = vec![0.0; arm.full.dof()];
    arm.locked.iter().for_each(|&(i, v)| q[i] = v);
    arm.free.iter().zip(free_q).for_each(|(&i, &v)| q[i] = v);
    q
}

fn random_free(rng: &mut Rng, arm: &Arm) -> [f64; 3] {
    arm.free.map(|i| {
        let l = arm.full.joints[i].limits;
        rng.uniform(l.lower.max(-3.0), l.upper.min(3.0))
    })
}

#[test]
fn locked_sub_model_equals_full_model_with_joints_held() {
    for arm in arms() {
        let sub = lock_joints(&arm.full, &arm.locked).unwrap();
        assert_eq!(sub.dof(), 3);
        let names: Vec<&str> = arm
            .free
            .iter()
            .map(|&i| arm.full.joints[i].name.as_str())
            .collect();
        assert_eq!(sub.joint_names(), names);
        let (mut wf, mut ws) = (Workspace::new(&arm.full), Workspace::new(&sub));
        let mut rng = Rng::new(21);
        let ee = arm.full.frame_index("ee").unwrap();
        assert_eq!(sub.frame_index("ee"), Some(ee));
        for _ in 0..50 {
            let qs = random_free(&mut rng, &arm);
            let (qd, qdd) = (rng.vector(3, 1.0), rng.vector(3, 2.0));
            let q = full_config(&arm, &qs);
            let (mut qd_full, mut qdd_full) = (vec![0.0; q.len()], vec![0.0; q.len()]);
            for (k, &i) in arm.free.iter().enumerate() {
                qd_full[i] = qd[k];
                qdd_full[i] = qdd[k];
            }
            forward_kinematics(&arm.full, &mut wf, &q);
            forward_kinematics(&sub, &mut ws, &qs);
            for f in 0..sub.frames.len() {
                let d = wf.frame_placements[f].inverse() * ws.frame_placements[f];
                assert!(
                    d.translation.vector.norm() < 1e-12 && d.rotation.angle() < 1e-12,
                    "frame {}",
                    sub.frames[f].name
                );
            }
            let g = gravity(&arm.full, &mut wf, &q).clone();
            let gs = gravity(&sub, &mut ws, &qs).clone();
            let m = crba(&arm.full, &mut wf, &q).clone();
            let ms = crba(&sub, &mut ws, &qs).clone();
            let tau = rnea(&arm.full, &mut wf, &q, &qd_full, &qdd_full).clone();
            let taus = rnea(&sub, &mut ws, &qs, &qd, &qdd).clone();
            for (a, &i) in arm.free.iter().enumerate() {
                assert!((g[i] - gs[a]).abs() < 1e-9 * g.norm());
                assert!((tau[i] - taus[a]).abs() < 1e-9 * tau.norm());
                for (b, &k) in arm.free.iter().enumerate() {
                    assert!((m[(i, k)] - ms[(a, b)]).abs() < 1e-10 * m.abs().max());
                }
            }
        }
    }
}

#[test]
fn planar_forward_kinematics_is_the_projection_of_the_spatial_one() {
    for arm in arms() {
        let sub = lock_joints(&arm.full, &arm.locked).unwrap();
        let planar = PlanarArm::new(&sub, &arm.base, "ee", EeAxis::Z, thesis_plane()).unwrap();
        let mut ws = Workspace::new(&sub);
        let ee = sub.frame_index("ee").unwrap();
        let mut rng = Rng::new(22);
        for _ in 0..100 {
            let q = random_free(&mut rng, &arm);
            forward_kinematics(&sub, &mut ws, &q);
            let t = arm.base * ws.frame_placements[ee];
            let pose = planar.forward(&q);
            let plane = thesis_plane();
            assert!((pose.position() - plane.project(&t.translation.vector)).norm() < 1e-12);
            let z = t.rotation * Vector3::z();
            assert!(
                z.dot(&plane.normal()).abs() < 1e-12,
                "the approach axis stays in the plane"
            );
            assert!(wrap(pose.theta - plane.angle_of(&z)).abs() < 1e-12);
        }
    }
}

#[test]
fn planar_inverse_kinematics_inverts_forward_kinematics_on_both_branches() {
    for arm in arms() {
        let sub = lock_joints(&arm.full, &arm.locked).unwrap();
        let planar = PlanarArm::new(&sub, &arm.base, "ee", EeAxis::Z, thesis_plane()).unwrap();
        let mut rng = Rng::new(23);
        for _ in 0..200 {
            let q = random_free(&mut rng, &arm);
            let pose = planar.forward(&q);
            let mut matched = 0;
            for elbow in [Elbow::Up, Elbow::Down] {
                let sol = planar.inverse(&pose, elbow).unwrap();
                let back = planar.forward(&sol);
                assert!(
                    (back.position() - pose.position()).norm() < 1e-10
                        && wrap(back.theta - pose.theta).abs() < 1e-10
                );
                // The branch is what it says: elbow above (Up) or below the shoulder–wrist line.
                let (s, w, e) = (
                    planar.shoulder_position(),
                    planar.wrist_position(&sol),
                    planar.elbow_position(&sol),
                );
                let line = w - s;
                let side = (line.x * (e - s).y - line.y * (e - s).x) * line.x.signum();
                match elbow {
                    Elbow::Up => assert!(side >= -1e-9),
                    Elbow::Down => assert!(side <= 1e-9),
                }
                if sol.iter().zip(&q).all(|(a, b)| wrap(a - b).abs() < 1e-8) {
                    matched += 1;
                }
            }
            assert!(
                matched >= 1,
                "no branch returned the original configuration {q:?}"
            );
        }
        let far = PlanarPose {
            x: 10.0,
            y: 0.0,
            theta: 0.0,
        };
        assert!(planar.inverse(&far, Elbow::Up).is_err());
    }
}

#[test]
fn compress_5mm_start_configuration_of_the_design_notes() {
    // Eq. (6.6): p_a0 = [1.3032, 0.0717], ϑ_a0 = π/2, p_r0 = [0.0984, 0], ϑ_r0 = π, so
    // arm 1 sits at p_a0 − p_r0/2 with ϑ1 = 0 and arm 2 at p_a0 + p_r0/2 with ϑ2 = π. The design
    // notes give q2, q3, q5 = −0.832052, 0.098132, −0.836876 rad (6 decimals) for both arms.
    let expected = [-0.832052, 0.098132, -0.836876];
    let targets = [
        (Vector2::new(1.3032 - 0.0492, 0.0717), 0.0),
        (Vector2::new(1.3032 + 0.0492, 0.0717), std::f64::consts::PI),
    ];
    for (arm, (p, angle)) in arms().iter().zip(targets) {
        let sub = lock_joints(&arm.full, &arm.locked).unwrap();
        let planar = PlanarArm::new(&sub, &arm.base, "ee", EeAxis::Z, thesis_plane()).unwrap();
        let q = planar
            .inverse(
                &PlanarPose {
                    x: p.x,
                    y: p.y,
                    theta: angle,
                },
                Elbow::Up,
            )
            .unwrap();
        let err = q
            .iter()
            .zip(&expected)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "{}: q = {q:?}, largest difference from the design notes {err:.2e} rad",
            arm.full.name
        );
        assert!(err < 5e-7, "{q:?}");
    }
}
