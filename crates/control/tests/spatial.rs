//! The spatial cell of the laws on the whole arms: its kinematics against the cell's start and
//! finite differences, its inverse kinematics, and one law, two views — the joint-space law
//! (4.5)/(4.26) of dimension 6, restricted to a planar configuration, planar references and
//! in-plane wrenches, gives the planar law's torques on joints 2, 3, 5 (what the planar cell
//! runs, its joints 1, 4, 6 braked).

#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use control::kinetostatic_filtering::same_for_both;
use control::planar::PlanarGrasp;
use control::regulation::RegulationInputs;
use control::spatial::{
    SpatialCell, SpatialCooperative, SpatialGrasp, SpatialKinematics, pose_error,
    regulation_inputs, spatial_task_error,
};
use control::steady_state::compress_5mm_reference;
use control::{
    Damping, InternalForceLoop, KinetostaticFiltering, Pair, TaskSpaceFiltering, ThesisGains,
};
use nalgebra::{Isometry3, Matrix3, Matrix6, SVector, Translation3, UnitQuaternion, Vector3};

/// Where joints 2, 3, 5 sit among each arm's six.
fn joint_maps(cell: &cell::Cell) -> [[usize; 3]; 2] {
    SpatialCell::<6>::from_cell(cell)
        .unwrap()
        .planar_joints()
        .unwrap()
}

/// The spatial joint positions of the start with the planar joints at `q_planar`.
fn embed(cell: &cell::Cell, q_planar: &Pair<3>) -> Pair<6> {
    let spatial = SpatialCell::<6>::from_cell(cell).unwrap();
    let start = &cell.start_config;
    spatial
        .with_planar(&spatial.from_full(&start.q_full), q_planar)
        .unwrap()
}

/// The spatial cell, the cell's start pose and its spatial joint positions.
fn at_start() -> (SpatialCell, cell::StartPose, Pair<6>) {
    let c = thesis_cell();
    let start = &c.start_config;
    let q0 = embed(&c, &[0, 1].map(|k| Vector3::from(start.q_planar[k])));
    (SpatialCell::<6>::from_cell(&c).unwrap(), start.clone(), q0)
}

#[test]
fn the_spatial_cell_starts_where_the_cell_does_and_its_jacobian_is_the_derivative_of_the_pose() {
    let (cell, start, q0) = at_start();
    let (mut ws, mut kin) = (cell.workspace(), SpatialKinematics::<6>::zeros());
    cell.kinematics(&mut ws, &q0, &mut kin);
    for i in 0..2 {
        let e = pose_error(&kin.pose[i], &start.ee[i]);
        assert!(e.amax() < 1e-12, "arm {i}: {e:?}");
    }
    let q = [
        q0[0] + SVector::<f64, 6>::new(0.1, -0.2, 0.3, 0.2, -0.1, 0.4),
        q0[1] + SVector::<f64, 6>::new(-0.1, 0.05, 0.2, -0.3, 0.1, -0.2),
    ];
    cell.kinematics(&mut ws, &q, &mut kin);
    let (mut kp, mut km) = (
        SpatialKinematics::<6>::zeros(),
        SpatialKinematics::<6>::zeros(),
    );
    let h = 1e-6;
    for i in 0..2 {
        for k in 0..6 {
            let (mut qp, mut qm) = (q, q);
            qp[i][k] += h;
            qm[i][k] -= h;
            cell.kinematics(&mut ws, &qp, &mut kp);
            cell.kinematics(&mut ws, &qm, &mut km);
            // The twist from the pose at −h to the pose at +h, over 2h.
            let d = pose_error(&km.pose[i], &kp.pose[i]) / (2.0 * h);
            let col = kin.jacobian[i].column(k);
            assert!(
                (d - col).amax() < 1e-8,
                "arm {i} joint {k}: {d:?} vs {col:?}"
            );
        }
    }
}

#[test]
fn inverse_kinematics_reaches_an_out_of_plane_goal_on_the_start_branch() {
    let (cell, start, q0) = at_start();
    // spatial-squeeze's goal: the object centre 0.10 m out of the plane (+x_W) and tilted by
    // 0.2 rad about the line of the grasps (y_W); each EE carried rigidly with it.
    let centre = (start.ee[0].translation.vector + start.ee[1].translation.vector) * 0.5;
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.2);
    let motion = Translation3::from(centre + Vector3::new(0.10, 0.0, 0.0))
        * tilt
        * Translation3::from(-centre);
    let target: [Isometry3<f64>; 2] = [0, 1].map(|i| motion * start.ee[i]);
    let mut ws = cell.workspace();
    let q = cell.inverse_kinematics(&mut ws, &target, &q0, &q0).unwrap();
    let mut kin = SpatialKinematics::<6>::zeros();
    cell.kinematics(&mut ws, &q, &mut kin);
    for i in 0..2 {
        let e = pose_error(&kin.pose[i], &target[i]);
        assert!(e.amax() < 1e-12, "arm {i}: {e:?}");
        // The start's branch: no joint moved by more than the motion asks (well under π).
        let moved = (q[i] - q0[i]).amax();
        assert!(moved < 0.6, "arm {i} moved {moved} rad: {:?}", q[i] - q0[i]);
    }
}

/// The planar wrench `[f_x, f_y, μ_z]` (planar frame) as a spatial one in W.
fn spatial_wrench(plane: &cooperative::planar::PlanarFrame, h: &Vector3<f64>) -> SVector<f64, 6> {
    let f = plane.x_axis() * h.x + plane.y_axis() * h.y;
    let mu = plane.normal() * h.z;
    SVector::<f64, 6>::new(f.x, f.y, f.z, mu.x, mu.y, mu.z)
}

/// One planar state seen by both cells: off its references, moving, with in-plane wrenches.
struct Views {
    c: cell::Cell,
    maps: [[usize; 3]; 2],
    /// Planar view: the planar cell's kinematics of `q` and of the start, and the law's inputs.
    pk: control::planar::PlanarKinematics,
    pk0: control::planar::PlanarKinematics,
    q_d: Pair<3>,
    planar_inputs: RegulationInputs<3>,
    /// Spatial view of the same.
    sk: SpatialKinematics,
    sk0: SpatialKinematics,
    qs_d: Pair<6>,
    spatial_inputs: RegulationInputs<6>,
}

/// `K` of joints 2, 3, 5 embedded in the six joints; joints 1, 4, 6 get `other` (they carry no
/// error in these states, so any positive value does).
fn embed_gain(maps: &[[usize; 3]; 2], k3: Matrix3<f64>, other: f64) -> Matrix6<f64> {
    let mut k6 = Matrix6::identity() * other;
    for (a, &sa) in maps[0].iter().enumerate() {
        for (b, &sb) in maps[0].iter().enumerate() {
            k6[(sa, sb)] = k3[(a, b)];
        }
    }
    k6
}

fn views() -> Views {
    let c = thesis_cell();
    let (planar, spatial) = (cell(), SpatialCell::<6>::from_cell(&c).unwrap());
    let maps = joint_maps(&c);
    let q_start = start(&planar);
    // A planar state off the references, moving, with in-plane wrenches.
    let q = [
        q_start[0] + Vector3::new(0.01, -0.02, 0.015),
        q_start[1] + Vector3::new(-0.012, 0.018, -0.01),
    ];
    let q_d = [
        q_start[0] + Vector3::new(0.002, 0.001, -0.003),
        q_start[1] + Vector3::new(-0.001, 0.002, 0.004),
    ];
    let qd = [
        Vector3::new(0.1, -0.05, 0.2),
        Vector3::new(-0.08, 0.12, 0.03),
    ];
    let h = [Vector3::new(-30.0, 4.0, 1.5), Vector3::new(28.0, -3.0, 2.5)];
    // Planar view: the planar cell's kinematics, grasp at the start, the thesis' gains.
    let (mut pws, mut pk0, mut pk) = (
        planar.workspace(),
        planar.kinematics_buffer(),
        planar.kinematics_buffer(),
    );
    planar.kinematics(&mut pws, &q_start, &mut pk0);
    planar.kinematics(&mut pws, &q, &mut pk);
    let planar_inputs = RegulationInputs {
        q,
        qd,
        jacobian: pk.jacobian,
        gravity: pk.gravity,
        mass: None,
        grasp: PlanarGrasp::sticks_to_midpoint(&pk0).maps(&pk),
        object_gravity: planar.object_gravity(OBJECT_MASS),
        wrench: h,
    };
    // Spatial view of the same state.
    assert_eq!(
        maps[0], maps[1],
        "both arms keep their joints in the same order"
    );
    let (mut sws, mut sk0, mut sk) = (
        spatial.workspace(),
        SpatialKinematics::<6>::zeros(),
        SpatialKinematics::<6>::zeros(),
    );
    let (qs, qs_d) = (embed(&c, &q), embed(&c, &q_d));
    let mut qds: Pair<6> = [SVector::zeros(); 2];
    for k in 0..2 {
        for (p, &s) in maps[k].iter().enumerate() {
            qds[k][s] = qd[k][p];
        }
    }
    spatial.kinematics(&mut sws, &embed(&c, &q_start), &mut sk0);
    spatial.kinematics(&mut sws, &qs, &mut sk);
    let wrench = h.map(|hi| spatial_wrench(&c.planar().unwrap().plane, &hi));
    let spatial_inputs = regulation_inputs(
        &sk,
        &qs,
        &qds,
        &SpatialGrasp::sticks_to_midpoint(&sk0),
        OBJECT_MASS,
        &spatial.gravity,
        &wrench,
    );
    Views {
        c,
        maps,
        pk,
        pk0,
        q_d,
        planar_inputs,
        sk,
        sk0,
        qs_d,
        spatial_inputs,
    }
}

/// The internal-force loop (4.26)/(5.46), `K_f = 3.5 I`, `h_int,d` of 20 N of squeeze and
/// 0.5 N·m, in both views.
fn force_loops(
    plane: &cooperative::planar::PlanarFrame,
) -> (Option<InternalForceLoop<3>>, Option<InternalForceLoop<6>>) {
    let h_int_d = Vector3::new(-20.0, 0.0, 0.5);
    (
        Some(InternalForceLoop::new(Matrix3::identity() * 3.5, h_int_d).unwrap()),
        Some(
            InternalForceLoop::new(Matrix6::identity() * 3.5, spatial_wrench(plane, &h_int_d))
                .unwrap(),
        ),
    )
}

/// The spatial torques on joints 2, 3, 5 are the planar ones (1e-9 of the largest).
fn same_on_the_planar_joints(maps: &[[usize; 3]; 2], tau3: &Pair<3>, tau6: &Pair<6>, what: &str) {
    for k in 0..2 {
        let scale = tau3[k].amax();
        for (p, &s) in maps[k].iter().enumerate() {
            assert!(
                (tau6[k][s] - tau3[k][p]).abs() < 1e-9 * scale,
                "{what} arm {k} planar joint {p}: {} vs {}",
                tau6[k][s],
                tau3[k][p]
            );
        }
    }
}

#[test]
fn restricted_to_the_plane_the_spatial_joint_space_law_is_the_planar_one() {
    let Views {
        c,
        maps,
        q_d,
        planar_inputs,
        sk,
        qs_d,
        spatial_inputs,
        ..
    } = views();
    // Why: J is block-triangular. The planar joints (axes along the normal) move the end
    // effector only in its plane — no out-of-plane rows (v_x, ω_y, ω_z in W) in their columns.
    // Not block-diagonal: the plane of motion is 0.113 m off joint 1's axis, so joint 1 moves
    // the end effector along y_W too, and in-plane forces load it (its brake, in the planar
    // cell; its own servo, on the whole arm).
    for k in 0..2 {
        for &s in &maps[k] {
            for row in [0, 4, 5] {
                assert!(
                    sk.jacobian[k][(row, s)].abs() < 1e-12,
                    "arm {k} joint {s} row {row}"
                );
            }
        }
    }
    assert!(
        sk.jacobian[0][(1, 0)].abs() > 0.1,
        "{}",
        sk.jacobian[0][(1, 0)]
    );
    for alpha in [1.0, 0.5, 0.0] {
        for loop_on in [false, true] {
            let mut law3 = KinetostaticFiltering::new(
                same_for_both(ThesisGains::joint_kp()),
                same_for_both(ThesisGains::joint_kd()),
                alpha,
            )
            .unwrap();
            let mut law6 = KinetostaticFiltering::new(
                same_for_both(embed_gain(&maps, ThesisGains::joint_kp(), 4000.0)),
                same_for_both(embed_gain(&maps, ThesisGains::joint_kd(), 40.0)),
                alpha,
            )
            .unwrap();
            if loop_on {
                (law3.force_loop, law6.force_loop) = force_loops(&c.planar().unwrap().plane);
            }
            let tau3 = law3.torque(&planar_inputs, &q_d).unwrap();
            let tau6 = law6.torque(&spatial_inputs, &qs_d).unwrap();
            same_on_the_planar_joints(&maps, &tau3, &tau6, &format!("α {alpha} loop {loop_on}"));
        }
    }
}

/// A planar task gain `diag(k_x, k_y, k_ϑ)` as a spatial one in W: `k_x`, `k_y` along the
/// plane's axes, `k_ϑ` about its normal, `other` for the out-of-plane components.
fn spatial_task_gain(
    plane: &cooperative::planar::PlanarFrame,
    k3: &Matrix3<f64>,
    other: f64,
) -> Matrix6<f64> {
    assert_eq!(
        *k3,
        Matrix3::from_diagonal(&k3.diagonal()),
        "a diagonal gain"
    );
    let (a, b, n) = (plane.x_axis(), plane.y_axis(), plane.normal());
    let lin =
        a * a.transpose() * k3[(0, 0)] + b * b.transpose() * k3[(1, 1)] + n * n.transpose() * other;
    let ang = n * n.transpose() * k3[(2, 2)] + (a * a.transpose() + b * b.transpose()) * other;
    let mut k = Matrix6::zeros();
    k.fixed_view_mut::<3, 3>(0, 0).copy_from(&lin);
    k.fixed_view_mut::<3, 3>(3, 3).copy_from(&ang);
    k
}

#[test]
fn restricted_to_the_plane_the_spatial_operational_space_law_is_the_planar_one() {
    let Views {
        c,
        maps,
        pk,
        pk0,
        planar_inputs,
        sk,
        sk0,
        spatial_inputs,
        ..
    } = views();
    // The compress-5mm goal, planar and as the end-effector poses it asks for (each start pose
    // moved in its plane and turned about the normal).
    let goal = compress_5mm_reference(&compress_5mm_start());
    let (g1, g2) = cooperative::planar::planar_poses_from_cooperative(&goal);
    let n = c.planar().unwrap().plane.normal();
    let target: [Isometry3<f64>; 2] = [0, 1].map(|i| {
        let (g, p0) = ([g1, g2][i], pk0.pose[i]);
        let shift = c.planar().unwrap().plane.x_axis() * (g.x - p0.x)
            + c.planar().unwrap().plane.y_axis() * (g.y - p0.y);
        let turn =
            UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(n), g.theta - p0.theta);
        Isometry3::from_parts(
            Translation3::from(sk0.pose[i].translation.vector + shift),
            turn * sk0.pose[i].rotation,
        )
    });
    let e3 = control::planar::planar_task_error(&pk.cooperative(), &goal);
    let grasp = SpatialGrasp::sticks_to_midpoint(&sk0);
    let e6 = spatial_task_error(
        &SpatialCooperative::of(&sk.pose, &grasp),
        &SpatialCooperative::of(&target, &grasp),
    );
    // ⚠ Without the grasp frames, (2.27) meets its singularity at the start's ϑ_r = π: the
    // half rotation's axis flips between the state and the goal, an absolute error of ≈ π.
    let bare = SpatialGrasp {
        frames: [UnitQuaternion::identity(); 2],
        ..grasp
    };
    let e_bare = spatial_task_error(
        &SpatialCooperative::of(&sk.pose, &bare),
        &SpatialCooperative::of(&target, &bare),
    );
    assert!(e_bare[0].fixed_rows::<3>(3).norm() > 0.9, "{:?}", e_bare[0]);
    // The errors: (6.1)–(6.3) are the in-plane components of (5.12)–(5.15).
    for k in 0..2 {
        let (p, o) = (e6[k].fixed_rows::<3>(0), e6[k].fixed_rows::<3>(3));
        let planar = Vector3::new(
            p.dot(c.planar().unwrap().plane.x_axis()),
            p.dot(c.planar().unwrap().plane.y_axis()),
            o.dot(&n),
        );
        assert!(
            (planar - e3[k]).amax() < 1e-12,
            "e[{k}]: {planar:?} vs {:?}",
            e3[k]
        );
        assert!(
            p.dot(&n).abs() < 1e-12 && (o - n * o.dot(&n)).amax() < 1e-12,
            "e[{k}] out of plane: {:?}",
            e6[k]
        );
    }
    let kp3 = ThesisGains::task_kp();
    let kp6 = [0, 1].map(|k| spatial_task_gain(&c.planar().unwrap().plane, &kp3[k], 1e4));
    let kd6 = embed_gain(&maps, ThesisGains::joint_kd(), 40.0);
    for alpha in [1.0, 0.5, 0.0] {
        for loop_on in [false, true] {
            let mut law3 = TaskSpaceFiltering::new(
                kp3,
                Damping::Joint(same_for_both(ThesisGains::joint_kd())),
                alpha,
            )
            .unwrap();
            let mut law6 =
                TaskSpaceFiltering::new(kp6, Damping::Joint(same_for_both(kd6)), alpha).unwrap();
            if loop_on {
                (law3.force_loop, law6.force_loop) = force_loops(&c.planar().unwrap().plane);
            }
            let tau3 = law3.torque(&planar_inputs, &e3).unwrap();
            let tau6 = law6.torque(&spatial_inputs, &e6).unwrap();
            same_on_the_planar_joints(&maps, &tau3, &tau6, &format!("α {alpha} loop {loop_on}"));
        }
    }
}
