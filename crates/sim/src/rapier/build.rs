//! `robot::Model` → one Rapier multibody per arm (root fixed at the arm's base pose), plus the
//! collision geometry of the URDF `<collision>` elements.
//!
//! Rapier's revolute / prismatic multibody joints move about / along the `x` axis of their joint
//! frames, so each joint gets `local_frame1 = placement · R_a` (parent body) and
//! `local_frame2 = R_a` (child body) with `R_a` taking `x` onto the model's joint axis: then the
//! child-in-parent pose is `placement · R_a · motion_x(q) · R_aᵀ = placement · motion_axis(q)`,
//! the model's `local_placement(q)`, with the same sign of `q`. Rigid-body frames are the model's
//! body (joint) frames; mass properties go in as `additional_mass_properties` (colliders carry
//! no density), so the centre of mass and inertia tensor are the model's, diagonalised by Rapier.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Matrix, Pose};
use rapier3d_f64::prelude::*;
use robot::{JointKind, Workspace, forward_kinematics};

use crate::config::ArmPlant;
use crate::convert::{na_pose, pose, vec, x_onto};
use crate::error::PlantError;

/// One arm in the Rapier world.
pub(crate) struct ArmRig {
    pub root: RigidBodyHandle,
    /// The body moved by each free joint, in chain order.
    pub links: Vec<RigidBodyHandle>,
    pub multibody: MultibodyIndex,
    /// Multibody link id of each joint's body.
    pub link_ids: Vec<usize>,
    /// Index of each joint's DOF in the multibody's generalized vectors (`assembly_id`).
    pub dofs: Vec<usize>,
    pub kinds: Vec<JointKind>,
    /// Joint axis in its own body frame (invariant under the joint's motion).
    pub axes: Vec<Vector3<f64>>,
    /// The body carrying the end-effector frame and the frame's pose in it.
    pub ee_body: RigidBodyHandle,
    pub ee_local: Isometry3<f64>,
    /// `link/part` names of the parts of each collider built from the URDF (one collider per
    /// body); a collider's `user_data` is its index here.
    pub colliders: Vec<Vec<String>>,
}

/// Builds arm `k` (collision group `k`) at its initial configuration `arm.q0`, at rest.
pub(crate) fn build_arm(
    arm: &ArmPlant,
    k: usize,
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    multibodies: &mut MultibodyJointSet,
) -> Result<ArmRig, PlantError> {
    let model = &arm.model;
    let n = model.dof();
    let name = &arm.name;
    if n == 0 {
        return Err(PlantError::NoFreeJoint { arm: name.clone() });
    }
    if arm.q0.len() != n {
        return Err(PlantError::InitialPositions {
            arm: name.clone(),
            values: arm.q0.len(),
            joints: n,
        });
    }
    if arm.ee_frame >= model.frames.len() {
        return Err(PlantError::NoEndEffectorFrame {
            arm: name.clone(),
            frame: arm.ee_frame,
        });
    }
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, arm.q0.as_slice());

    let root = bodies.insert(
        RigidBodyBuilder::fixed()
            .pose(pose(&arm.base))
            .can_sleep(false),
    );
    let mut links = Vec::with_capacity(n);
    let mut axes = Vec::with_capacity(n);
    let mut kinds = Vec::with_capacity(n);
    for (i, joint) in model.joints.iter().enumerate() {
        let b = &joint.body;
        let eig = b.inertia.symmetric_eigenvalues();
        if !(b.mass > 0.0 && eig.min() > 0.0) {
            return Err(PlantError::BodyInertia {
                arm: name.clone(),
                joint: joint.name.clone(),
                mass: b.mass,
                principal_moments: eig.into(),
            });
        }
        let i3 = &b.inertia;
        let inertia = Matrix::from_cols(
            vec(&i3.column(0).into_owned()),
            vec(&i3.column(1).into_owned()),
            vec(&i3.column(2).into_owned()),
        );
        let mprops = MassProperties::with_inertia_matrix(vec(&b.com), b.mass, inertia);
        let x = arm.base * ws.body_placements[i];
        let body = bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(pose(&x))
                .additional_mass_properties(mprops)
                .can_sleep(false),
        );
        let ra = Isometry3::from_parts(Translation3::identity(), x_onto(&joint.axis));
        let (locked, axis) = match joint.kind {
            JointKind::Revolute => (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX),
            JointKind::Prismatic => (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX),
        };
        let mut builder = GenericJointBuilder::new(locked)
            .local_frame1(pose(&(joint.placement * ra)))
            .local_frame2(pose(&ra))
            .contacts_enabled(false);
        let l = joint.limits;
        if l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper {
            builder = builder.limits(axis, [l.lower, l.upper]);
        }
        let parent = if i == 0 { root } else { links[i - 1] };
        multibodies
            .insert(parent, body, builder.build(), true)
            .ok_or_else(|| PlantError::JointRefused {
                arm: name.clone(),
                joint: joint.name.clone(),
            })?;
        links.push(body);
        axes.push(joint.axis.into_inner());
        kinds.push(joint.kind);
    }

    let link_of = |h: RigidBodyHandle, m: &MultibodyJointSet| {
        *m.rigid_body_link(h).expect("a multibody link")
    };
    let index = link_of(links[0], multibodies).multibody;
    let link_ids: Vec<usize> = links.iter().map(|h| link_of(*h, multibodies).id).collect();
    let mb = multibodies
        .get_multibody_mut(index)
        .expect("the arm's multibody");
    // Pitfall (design §3): until the root's type is resolved the multibody carries a 6-DOF free
    // root in front of the joints, so per-DOF settings made now would land on the wrong DOFs.
    // Forward kinematics resolves it (the fixed root collapses to 0 DOFs); only then are the
    // assembly ids final.
    mb.forward_kinematics(bodies, true);
    if mb.ndofs() != n {
        return Err(PlantError::MultibodyDofs {
            arm: name.clone(),
            dofs: mb.ndofs(),
            joints: n,
        });
    }
    let dofs: Vec<usize> = link_ids
        .iter()
        .map(|&id| mb.link(id).expect("a link").assembly_id())
        .collect();
    mb.damping_mut().fill(0.0);
    mb.frictions_mut().fill(0.0);
    let mut disp = vec![0.0; n];
    for (i, joint) in model.joints.iter().enumerate() {
        mb.armature_mut()[dofs[i]] = joint.armature;
        disp[dofs[i]] = arm.q0[i];
    }
    // No joint-position setter: displace from q = 0, then forward kinematics, then the bodies.
    mb.apply_displacements(&disp);
    mb.forward_kinematics(bodies, true);
    mb.update_rigid_bodies(bodies, true);
    for (i, h) in links.iter().enumerate() {
        let got = na_pose(bodies[*h].position());
        let want = arm.base * ws.body_placements[i];
        let e = want.inverse() * got;
        if e.translation.vector.norm() > 1e-9 || e.rotation.angle() > 1e-9 {
            return Err(PlantError::BodyPlacement {
                arm: name.clone(),
                body: i,
            });
        }
    }

    let ee = &model.frames[arm.ee_frame];
    let ee_body = ee.body.map_or(root, |b| links[b]);
    let mut rig = ArmRig {
        root,
        links,
        multibody: index,
        link_ids,
        dofs,
        kinds,
        axes,
        ee_body,
        ee_local: ee.placement,
        colliders: Vec::new(),
    };
    if let Some(path) = &arm.urdf {
        rig.colliders = add_collision_geometry(arm, &rig, k, path, colliders, bodies)?;
    }
    Ok(rig)
}

/// The collision parts of one body: shapes placed in the body frame, and their names.
struct BodyParts {
    body: RigidBodyHandle,
    shapes: Vec<(Pose, SharedShape)>,
    names: Vec<String>,
}

/// Colliders from the URDF `<collision>` elements (cylinders, boxes, spheres; meshes are left
/// out): link name = model
/// frame name → body + placement; one collider per body (a compound of its parts when it has
/// several: fewer broad-phase entries, the same contacts). Group `k` only interacts with group
/// `k`, so the two arms never touch each other; contacts between adjacent links are off through
/// the joints. Returns the `link/part` names of each collider's parts (its `user_data` indexes
/// them; a contact's sub-shape index picks the part).
fn add_collision_geometry(
    arm: &ArmPlant,
    rig: &ArmRig,
    k: usize,
    path: &std::path::Path,
    colliders: &mut ColliderSet,
    bodies: &mut RigidBodySet,
) -> Result<Vec<Vec<String>>, PlantError> {
    let robot = urdf_rs::read_file(path).map_err(|error| PlantError::Urdf {
        path: path.to_path_buf(),
        error,
    })?;
    let group = Group::from_bits_truncate(1 << k);
    let groups = InteractionGroups::new(group, group, InteractionTestMode::And);
    // Parts per body, in the order the URDF lists them.
    let mut per_body: Vec<BodyParts> = Vec::new();
    for link in &robot.links {
        if link.collision.is_empty() {
            continue;
        }
        let Some(f) = arm.model.frame_index(&link.name) else {
            return Err(PlantError::CollisionLink {
                path: path.to_path_buf(),
                link: link.name.clone(),
            });
        };
        let frame = &arm.model.frames[f];
        let body = frame.body.map_or(rig.root, |b| rig.links[b]);
        for c in &link.collision {
            let o = &c.origin;
            let origin = Isometry3::from_parts(
                Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
                UnitQuaternion::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]),
            );
            let (shape, shape_rot) = match &c.geometry {
                urdf_rs::Geometry::Box { size } => (
                    SharedShape::cuboid(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
                    UnitQuaternion::identity(),
                ),
                // URDF cylinders stand along z, parry's along y.
                urdf_rs::Geometry::Cylinder { radius, length } => (
                    SharedShape::cylinder(length / 2.0, *radius),
                    UnitQuaternion::from_axis_angle(
                        &Vector3::x_axis(),
                        std::f64::consts::FRAC_PI_2,
                    ),
                ),
                urdf_rs::Geometry::Sphere { radius } => {
                    (SharedShape::ball(*radius), UnitQuaternion::identity())
                }
                // A maker's mesh is not collided: contact between the links of one arm is not
                // part of these experiments (the reference plant has none), and a mesh's hull
                // would touch its neighbours' at rest. The SMART-3 S models' primitives are.
                urdf_rs::Geometry::Mesh { .. } => continue,
                other => {
                    return Err(PlantError::CollisionGeometry {
                        path: path.to_path_buf(),
                        link: link.name.clone(),
                        geometry: other.clone(),
                    });
                }
            };
            let at = frame.placement
                * origin
                * Isometry3::from_parts(Translation3::identity(), shape_rot);
            let name = format!("{}/{}", link.name, c.name.as_deref().unwrap_or("?"));
            match per_body.iter_mut().find(|p| p.body == body) {
                Some(p) => {
                    p.shapes.push((pose(&at), shape));
                    p.names.push(name);
                }
                None => per_body.push(BodyParts {
                    body,
                    shapes: vec![(pose(&at), shape)],
                    names: vec![name],
                }),
            }
        }
    }
    let mut names = Vec::with_capacity(per_body.len());
    for BodyParts {
        body,
        shapes: mut parts,
        names: part_names,
    } in per_body
    {
        let builder = if parts.len() == 1 {
            let (at, shape) = parts.pop().expect("one part");
            ColliderBuilder::new(shape).position(at)
        } else {
            ColliderBuilder::compound(parts)
        };
        let collider = builder
            .density(0.0)
            .collision_groups(groups)
            .user_data(names.len() as u128)
            .build();
        colliders.insert_with_parent(collider, body, bodies);
        names.push(part_names);
    }
    Ok(names)
}
