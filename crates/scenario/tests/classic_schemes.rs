//! The classic schemes the thesis compares kinetostatic filtering with (§1), added to
//! compress-5mm and abs-move: master/slave and leader/follower, on both plants. Their steady
//! states are checked against what the force-controlled (or following) arm must hold, derived
//! here from the statics, not taken from the predictor.
//!
//! In every variant arm 1 is position-controlled through the plant's axis loops, whose integral
//! action leaves no error at rest: `q_1 = q_1,d`, the IK of the goal.

use std::path::{Path, PathBuf};

use control::{GraspMaps, Pair, PlanarCell, PlanarGrasp};
use cooperative::planar::{PlanarCooperative, PlanarPose};
use nalgebra::{Rotation2, Vector2, Vector3};
use robot::planar::Elbow;
use scenario::controllers::ResolvedController;
use scenario::run::{Outcome, run};
use scenario::{Cell, RunSpec, Scenario};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Case {
    spec: RunSpec,
    file: PathBuf,
    cell: Cell,
}

fn case(scenario: &str, variant: &str, plant: &str) -> Case {
    let file = root().join(format!("scenarios/{scenario}.toml"));
    let s = Scenario::from_file(&file, &[format!("plant.kind=\"{plant}\"")]).unwrap();
    let spec = s.runs.into_iter().find(|r| r.name == variant).unwrap();
    let cell =
        Cell::from_file(&root().join("scenarios/cell.toml"), &root().join("models")).unwrap();
    Case { spec, file, cell }
}

fn outcome(c: &Case) -> Outcome {
    let o = run(&c.spec, &c.file, &root().join("models"), &mut |_| {}).unwrap();
    assert!(o.settled, "{} on {} settles", o.name, o.plant);
    o
}

/// The cell's true planar model and the goal of the task.
fn model_and_goal(c: &Case) -> (PlanarCell, PlanarCooperative) {
    let compiled = scenario::Variant::compile(&c.spec, &c.file, &root().join("models")).unwrap();
    let (model, _) = scenario::planar::regulator(&compiled).unwrap();
    let task = scenario::planar::task(&c.spec, &c.cell).unwrap();
    (model, task.goal())
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The settled criterion's resolution on the internal force (the same 0.5 N).
const FORCE_RESOLUTION: f64 = 0.5;
/// How close a settled run's positions come to their rest values (m, rad): the axis loops'
/// integral is still taking up the last of the motion (abs-move, after the master's motors
/// saturated on the way) — well inside the settled criterion's 1e-4.
const POSITION_RESOLUTION: f64 = 2e-5;

#[test]
fn master_slave_holds_the_desired_internal_force_and_leaves_the_relative_variables_alone() {
    // The slave at rest with exact gravity: J₂ᵀ (1 + K_f)(h₂,d − h₂) = 0, so h₂ = h₂,d = 0 for a
    // massless object and h_int,d = 0; with no force on it the object keeps its rest shape (or
    // its closure), so p_r = p_r,0: e_r = p_r,d − p_r,0 = Δp_r, and with arm 1 on its reference
    // e_a = p_a,d − p_a = ½ (p_r,d − p_r,0) = ½ Δp_r.
    for (scenario, delta) in [("compress-5mm", -0.005), ("abs-move", 0.0)] {
        for variant in ["master-slave", "master-slave-rigid"] {
            for plant in ["rapier", "reference"] {
                let c = case(scenario, variant, plant);
                let o = outcome(&c);
                let s = &o.regulation().unwrap().steady_state;
                let what = format!("{scenario} {variant} on {plant}");
                assert!(
                    norm(&s.internal_force_planar[..2]) < FORCE_RESOLUTION
                        && s.internal_force_planar[2].abs() < 0.1 * FORCE_RESOLUTION,
                    "{what}: h_int = {:?} ≠ 0",
                    s.internal_force_planar
                );
                // Relative error Δp_r along planar x (the task's p_r is along x at the goal).
                assert!(
                    (s.relative_error[0] - delta).abs() < POSITION_RESOLUTION
                        && s.relative_error[1].abs() < POSITION_RESOLUTION,
                    "{what}: e_r = {:?}, expected [{delta}, 0]",
                    s.relative_error
                );
                assert!(
                    (s.absolute_error[0] - 0.5 * delta).abs() < POSITION_RESOLUTION,
                    "{what}: e_a = {:?}, expected [{}, 0]",
                    s.absolute_error,
                    0.5 * delta
                );
                // The master sits on its joint references.
                assert!(
                    norm(&s.joint_error[..3]) < POSITION_RESOLUTION,
                    "{what}: q̃₁ = {:?}",
                    s.joint_error
                );
                // The predictor, which solves the same statics by Newton, agrees.
                assert!(norm(&o.regulation().unwrap().predicted.internal_force_planar) < 1e-6);
            }
        }
    }
}

#[test]
fn master_slave_holds_a_nonzero_desired_internal_force() {
    // The same statics with h_int,d ≠ 0: at rest (exact gravity, massless object) the slave
    // holds h₂ = h₂,d = [V h_int,d]₂, and arm 1 carries the opposite, so the object carries
    // h_int = h_int,d exactly, whatever its stiffness (here 80 N of compression and 2 N·m of
    // torsion, soft and rigid object). The compliant object then deflects by its compliance:
    // the relative variables are no longer the rest ones, which the predictor (Newton on the
    // same statics) gives.
    let h_int_d = [-80.0, 0.0, 2.0];
    for variant in ["master-slave", "master-slave-rigid"] {
        for plant in ["rapier", "reference"] {
            let mut c = case("compress-5mm", variant, plant);
            c.spec.controller.h_int_d = Some(h_int_d);
            let o = outcome(&c);
            let h = &o.regulation().unwrap().steady_state.internal_force_planar;
            let what = format!("{variant} on {plant}");
            for (k, (got, want)) in h.iter().zip(h_int_d).enumerate() {
                // The settled criterion's resolution (0.5 N; 0.05 N·m on the moment).
                let tol = if k == 2 { 0.1 } else { 1.0 } * FORCE_RESOLUTION;
                assert!(
                    (got - want).abs() < tol,
                    "{what}: h_int[{k}] = {got}, desired {want}"
                );
            }
            for (got, want) in o
                .regulation()
                .unwrap()
                .predicted
                .internal_force_planar
                .iter()
                .zip(h_int_d)
            {
                assert!(
                    (got - want).abs() < 1e-6,
                    "{what}: predicted {got} vs {want}"
                );
            }
        }
    }
}

/// The planar pose of EE 2 that the rigid closure allows when EE 1 is at `x1`: the relative
/// pose of the start carried by EE 1.
fn closure_pose(start: &[PlanarPose; 2], x1: &PlanarPose) -> PlanarPose {
    let turn = Rotation2::new(x1.theta - start[0].theta);
    let p = x1.position() + turn * (start[1].position() - start[0].position());
    PlanarPose {
        x: p.x,
        y: p.y,
        theta: x1.theta + (start[1].theta - start[0].theta),
    }
}

#[test]
fn rigid_leader_follower_squeezes_with_the_follower_stiffness_alone() {
    // Leader on q₁,d (IK of the goal). The rigid object puts EE 2 at the start's relative pose
    // carried by EE 1, q₂ = IK₂(closure pose), while the follower's reference is the desired
    // pose of EE 2, q₂,d = IK₂ of the goal. At rest with exact gravity the follower holds
    //   J₂ᵀ h₂ = K_p (q₂,d − q₂),
    // the massless object balances it, h₁ = [−f₂; −μ₂ − (p₂ − p₁) × f₂], and
    // h_int = V† [h₁; h₂] with C at the midpoint.
    let mut forces = Vec::new();
    for plant in ["rapier", "reference"] {
        let c = case("compress-5mm", "leader-follower-rigid", plant);
        let ResolvedController::LeaderFollower { k_p_follower, .. } = c.spec.controller(2) else {
            panic!("a leader/follower variant");
        };
        let (model, goal) = model_and_goal(&c);
        let q_d = model.inverse_kinematics(&goal, Elbow::Up).unwrap();
        let start_q = &c.cell.start_config.q_planar;
        let (mut ws, mut kin) = (model.workspace(), model.kinematics_buffer());
        let q0: Pair<3> = [0, 1].map(|k| Vector3::from(start_q[k]));
        model.kinematics(&mut ws, &q0, &mut kin);
        let start = kin.pose;
        model.kinematics(&mut ws, &q_d, &mut kin);
        let x2 = closure_pose(&start, &kin.pose[0]);
        let q2 = Vector3::from(model.arms[1].ik.inverse(&x2, Elbow::Up).unwrap());
        let q = [q_d[0], q2];
        model.kinematics(&mut ws, &q, &mut kin);
        let kp = nalgebra::Matrix3::from_diagonal(&Vector3::from(k_p_follower));
        let h2 = kin.jacobian[1].transpose().try_inverse().unwrap() * (kp * (q_d[1] - q2));
        let d: Vector2<f64> = kin.pose[1].position() - kin.pose[0].position();
        let h1 = Vector3::new(-h2.x, -h2.y, -h2.z - (d.x * h2.y - d.y * h2.x));
        let maps: GraspMaps<3> = PlanarGrasp::Midpoint.maps(&kin);
        let expected = maps.internal(&[h1, h2]);
        let o = outcome(&c);
        let got = Vector3::from(o.regulation().unwrap().steady_state.internal_force_planar);
        assert!(
            (got - expected).norm() < 0.005 * expected.norm(),
            "{plant}: h_int = {got:?}, derived {expected:?}"
        );
        assert!(
            norm(&o.regulation().unwrap().steady_state.joint_error[..3]) < POSITION_RESOLUTION,
            "the leader on q₁,d"
        );
        forces.push(got);
    }
    assert!(
        (forces[0] - forces[1]).norm() < 0.005 * forces[0].norm(),
        "the plants agree"
    );
}

#[test]
fn compliant_leader_follower_settles_where_the_statics_say() {
    // With a compliant object EE 2 rests where the follower's stiffness and the object's balance:
    // the predictor's Newton solve of the statics (leader on q₁,d, follower τ-balance). Moving the
    // object without changing its shape (abs-move) makes no internal force at all.
    for (scenario, loaded) in [("compress-5mm", true), ("abs-move", false)] {
        let mut forces = Vec::new();
        for plant in ["rapier", "reference"] {
            let c = case(scenario, "leader-follower", plant);
            let o = outcome(&c);
            let (got, predicted) = (
                Vector3::from(o.regulation().unwrap().steady_state.internal_force_planar),
                Vector3::from(o.regulation().unwrap().predicted.internal_force_planar),
            );
            let tol = if loaded {
                0.005 * predicted.norm()
            } else {
                FORCE_RESOLUTION
            };
            assert!(
                (got - predicted).norm() < tol,
                "{scenario} on {plant}: {got:?} vs predicted {predicted:?}"
            );
            assert_eq!(loaded, predicted.norm() > 10.0, "{scenario}: {predicted:?}");
            assert!(
                norm(&o.regulation().unwrap().steady_state.joint_error[..3]) < POSITION_RESOLUTION,
                "the leader on q₁,d"
            );
            forces.push(got);
        }
        assert!((forces[0] - forces[1]).norm() < 0.005 * forces[0].norm().max(FORCE_RESOLUTION));
    }
}

#[test]
fn a_position_controlled_arm_needs_a_plant_step_dividing_the_axis_loop_period() {
    // The axis loops hold position references at 1 kHz: a 2 ms physics step cannot run them.
    let file = root().join("scenarios/compress-5mm.toml");
    for variant in ["master-slave", "leader-follower"] {
        let e = Scenario::from_file_for(&file, &["plant.dt=0.002".into()], &[variant.into()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(variant) && e.contains("plant.dt") && e.contains("1 ms"),
            "{e}"
        );
    }
    // The torque-controlled laws run with it.
    Scenario::from_file_for(&file, &["plant.dt=0.002".into()], &["joint-a1".into()]).unwrap();
}
