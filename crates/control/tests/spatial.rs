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
    SpatialCell, SpatialGrasp, SpatialKinematics, pose_error, regulation_inputs,
};
use control::{InternalForceLoop, KinetostaticFiltering, Pair, ThesisGains};
use nalgebra::{Isometry3, Matrix3, Matrix6, SVector, Translation3, UnitQuaternion, Vector3};
use robot::model::JointKind;

/// The joints of each arm the spatial model keeps (every revolute one) and, among them, the
/// positions of the planar model's free joints (2, 3, 5).
fn joint_maps(cell: &cell::Cell) -> [[usize; 3]; 2] {
    [0, 1].map(|k| {
        let full = &cell.arms[k].model;
        let kept: Vec<usize> = (0..full.dof())
            .filter(|&j| full.joints[j].kind != JointKind::Prismatic)
            .collect();
        let braked: Vec<usize> = cell.arms[k].braked.iter().map(|b| b.0).collect();
        let planar: Vec<usize> = (0..full.dof()).filter(|j| !braked.contains(j)).collect();
        let at: Vec<usize> = planar
            .iter()
            .map(|j| kept.iter().position(|x| x == j).unwrap())
            .collect();
        [at[0], at[1], at[2]]
    })
}

/// The spatial joint positions of the start with the planar joints at `q_planar`.
fn embed(cell: &cell::Cell, q_planar: &Pair<3>) -> Pair<6> {
    let start = cell.start_pose(&cell.start).unwrap();
    let maps = joint_maps(cell);
    [0, 1].map(|k| {
        let full = &cell.arms[k].model;
        let kept: Vec<f64> = (0..full.dof())
            .filter(|&j| full.joints[j].kind != JointKind::Prismatic)
            .map(|j| start.q_full[k][j])
            .collect();
        let mut q = SVector::<f64, 6>::from_column_slice(&kept);
        for (p, &s) in maps[k].iter().enumerate() {
            q[s] = q_planar[k][p];
        }
        q
    })
}

/// The spatial cell, the cell's start pose and its spatial joint positions.
fn at_start() -> (SpatialCell, cell::StartPose, Pair<6>) {
    let c = thesis_cell();
    let start = c.start_pose(&c.start).unwrap();
    let q0 = embed(&c, &start.q_planar.map(Vector3::from));
    (SpatialCell::from_cell(&c).unwrap(), start, q0)
}

#[test]
fn the_spatial_cell_starts_where_the_cell_does_and_its_jacobian_is_the_derivative_of_the_pose() {
    let (cell, start, q0) = at_start();
    let (mut ws, mut kin) = (cell.workspace(), SpatialKinematics::zeros());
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
    let (mut kp, mut km) = (SpatialKinematics::zeros(), SpatialKinematics::zeros());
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
    let q = cell.inverse_kinematics(&mut ws, &target, &q0).unwrap();
    let mut kin = SpatialKinematics::zeros();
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

#[test]
fn restricted_to_the_plane_the_spatial_joint_space_law_is_the_planar_one() {
    let c = thesis_cell();
    let (planar, spatial) = (cell(), SpatialCell::from_cell(&c).unwrap());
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
        grasp: PlanarGrasp::sticks_to_midpoint(&pk0).maps(&pk),
        object_gravity: planar.object_gravity(OBJECT_MASS),
        wrench: h,
    };
    // Spatial view of the same state; joints 1, 4, 6 get gains of their own (they carry no
    // error here, so any positive values do).
    let embed_gain = |k3: Matrix3<f64>, other: f64| {
        let mut k6 = Matrix6::identity() * other;
        for (a, &sa) in maps[0].iter().enumerate() {
            for (b, &sb) in maps[0].iter().enumerate() {
                k6[(sa, sb)] = k3[(a, b)];
            }
        }
        k6
    };
    assert_eq!(
        maps[0], maps[1],
        "both arms keep their joints in the same order"
    );
    let (mut sws, mut sk0, mut sk) = (
        spatial.workspace(),
        SpatialKinematics::zeros(),
        SpatialKinematics::zeros(),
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
    let wrench = h.map(|hi| spatial_wrench(&c.plane, &hi));
    let spatial_inputs = regulation_inputs(
        &sk,
        &qs,
        &qds,
        &SpatialGrasp::sticks_to_midpoint(&sk0),
        OBJECT_MASS,
        &spatial.gravity,
        &wrench,
    );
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
            let h_int_d = Vector3::new(-20.0, 0.0, 0.5);
            let mut law3 = KinetostaticFiltering::new(
                same_for_both(ThesisGains::joint_kp()),
                same_for_both(ThesisGains::joint_kd()),
                alpha,
            )
            .unwrap();
            let mut law6 = KinetostaticFiltering::new(
                same_for_both(embed_gain(ThesisGains::joint_kp(), 4000.0)),
                same_for_both(embed_gain(ThesisGains::joint_kd(), 40.0)),
                alpha,
            )
            .unwrap();
            if loop_on {
                law3.force_loop =
                    Some(InternalForceLoop::new(Matrix3::identity() * 3.5, h_int_d).unwrap());
                law6.force_loop = Some(
                    InternalForceLoop::new(
                        Matrix6::identity() * 3.5,
                        spatial_wrench(&c.plane, &h_int_d),
                    )
                    .unwrap(),
                );
            }
            let tau3 = law3.torque(&planar_inputs, &q_d).unwrap();
            let tau6 = law6.torque(&spatial_inputs, &qs_d).unwrap();
            for k in 0..2 {
                let scale = tau3[k].amax();
                for (p, &s) in maps[k].iter().enumerate() {
                    assert!(
                        (tau6[k][s] - tau3[k][p]).abs() < 1e-9 * scale,
                        "α {alpha} loop {loop_on} arm {k} planar joint {p}: {} vs {}",
                        tau6[k][s],
                        tau3[k][p]
                    );
                }
            }
        }
    }
}
