//! The parts of [`RapierPlant::new`](super::RapierPlant::new): the arms, the object's
//! closure, the integration parameters and the truth at rest. Rapier hands out handles in
//! insertion order and the solver visits bodies and joints in that order, so every insertion
//! here happens in the order the logs were made with: arm 1, arm 2 (… arm N), then the object.

use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;
use robot::inertia::Inertia;

use super::build::{ArmRig, build_arm};
use super::{Closure, Network, Object, Payload};
use crate::config::{ArmPlant, ObjectModel, PlantConfig, Timing};
use crate::convert::{na_pose, pose, vec};
use crate::error::PlantError;
use crate::object::centre;
use cooperative::n_arms::DynSpringNetwork;

/// The arms in the cell's order, arm `k` in collision group `k`.
pub(super) fn arms(
    config: &PlantConfig,
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    multibody_joints: &mut MultibodyJointSet,
) -> Result<Vec<ArmRig>, PlantError> {
    (config.arms.iter().enumerate())
        .map(|(k, arm)| build_arm(arm, k, bodies, colliders, multibody_joints))
        .collect()
}

/// The object of `config` between the end effectors at their initial poses `x` (W).
pub(super) fn object(
    config: &PlantConfig,
    arms: &[ArmRig],
    x: &[Isometry3<f64>],
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    multibody_joints: &mut MultibodyJointSet,
    impulse_joints: &mut ImpulseJointSet,
) -> Result<Object, PlantError> {
    let (mass, inertia, spherical_grasps) = match &config.object {
        ObjectModel::None => return Ok(Object::None),
        ObjectModel::Contact(object) => {
            let rig = super::contact::build(object, arms, bodies, colliders, multibody_joints);
            return Ok(Object::Contact(Box::new(rig)));
        }
        ObjectModel::Beam {
            condensed: true, ..
        } => {
            let held = config.object.condensed_beam(&x[0], &x[1], config.gravity);
            return Ok(Object::Compliant(held.expect("a condensed beam")?));
        }
        ObjectModel::Beam { .. } => {
            let body = config.object.beam_body(&x[0], &x[1], config.gravity);
            let body = body.expect("a beam")?;
            let zero = nalgebra::Vector6::zeros();
            let wrench = body.grasp_wrenches(&x[0], &x[1], &zero, &zero);
            return Ok(Object::Beam {
                body: Box::new(body),
                wrench,
            });
        }
        ObjectModel::Compliant { stiffness, damping } if x.len() > 2 => {
            let springs = DynSpringNetwork::new(*stiffness, *damping, x);
            return Ok(Object::Network(Box::new(Network {
                springs: springs.expect("two arms or more"),
                x: x.to_vec(),
                v: vec![nalgebra::Vector6::zeros(); x.len()],
                h: vec![nalgebra::Vector6::zeros(); x.len()],
            })));
        }
        ObjectModel::Compliant { .. } | ObjectModel::Deformable(_) => {
            let held = config.object.held_object(&x[0], &x[1]);
            return Ok(Object::Compliant(held.expect("a deformable object")));
        }
        ObjectModel::Rigid {
            mass,
            inertia,
            spherical_grasps,
        } => (*mass, inertia, *spherical_grasps),
    };
    let centre = Isometry3::from_parts(centre(x).into(), x[0].rotation);
    let ee_pose: Vec<Isometry3<f64>> = arms
        .iter()
        .map(|a| na_pose(bodies[a.ee_body].position()))
        .collect();
    if spherical_grasps && mass <= 0.0 {
        return Err(PlantError::MasslessSphericalObject { mass });
    }
    let inertia_w = regularised_inertia(mass, inertia);
    let (closure, payload) = if spherical_grasps {
        let closure = ball_jointed_body(
            mass,
            &inertia_w,
            &centre,
            arms,
            &ee_pose,
            bodies,
            impulse_joints,
        );
        (closure, None)
    } else {
        // Rigid grasps: the object moves rigidly with end effector 1, so its mass joins that
        // body (exact for a rigid object) and one fixed joint anchored at C closes each loop. A
        // separate light object body between two fixed joints converges badly in Rapier's
        // solver: a standing closure error of 1e-4 rad under the object's weight at the default
        // settings.
        let payload = if mass > 0.0 {
            let body = &mut bodies[arms[0].ee_body];
            let payload = merge_payload(
                &config.arms[0],
                mass,
                inertia_w,
                &centre,
                &x[0],
                &ee_pose[0],
                body,
            )?;
            Some(Box::new(payload))
        } else {
            None
        };
        let closure = fixed_joints(&centre, arms, &ee_pose, impulse_joints);
        (closure, payload)
    };
    Ok(Object::Rigid {
        rest: x[1..].iter().map(|xk| x[0].inverse() * xk).collect(),
        closure,
        payload,
    })
}

/// The object's inertia about C in W axes. A point mass (zero inertia) gets a tiny
/// regularising inertia: Rapier reads a zero moment as an infinite one.
fn regularised_inertia(mass: f64, inertia: &Matrix3<f64>) -> Matrix3<f64> {
    let mut inertia_w = *inertia;
    let floor = mass * 1e-6;
    if mass > 0.0 && inertia_w.symmetric_eigenvalues().min() < floor {
        inertia_w += Matrix3::identity() * floor;
    }
    inertia_w
}

/// Spherical grasps: ball joints need the object as a body of its own (at C, W axes), each
/// grasp a spherical impulse joint anchored at the end-effector origin.
fn ball_jointed_body(
    mass: f64,
    inertia_w: &Matrix3<f64>,
    centre: &Isometry3<f64>,
    arms: &[ArmRig],
    ee_pose: &[Isometry3<f64>],
    bodies: &mut RigidBodySet,
    impulse_joints: &mut ImpulseJointSet,
) -> Closure {
    let cols = [0, 1, 2].map(|c| vec(&inertia_w.column(c).into_owned()));
    let mprops = MassProperties::with_inertia_matrix(
        rapier3d_f64::math::Vector::ZERO,
        mass,
        rapier3d_f64::math::Matrix::from_cols(cols[0], cols[1], cols[2]),
    );
    let at = Isometry3::from_parts(centre.translation, UnitQuaternion::identity());
    let body = bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(pose(&at))
            .additional_mass_properties(mprops)
            .can_sleep(false),
    );
    let joints = (0..arms.len()).map(|k| {
        let ee_body = arms[k].ee_body;
        let frame1 = arms[k].ee_local;
        let frame2 = at.inverse() * ee_pose[k] * frame1;
        let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_SPHERICAL_AXES)
            .local_frame1(pose(&frame1))
            .local_frame2(pose(&frame2))
            .contacts_enabled(false)
            .build();
        impulse_joints.insert(ee_body, body, joint, true)
    });
    Closure::Body {
        joints: joints.collect(),
    }
}

/// Merges the object (mass `mass`, inertia `inertia_w` about C in W axes) into the mass
/// properties of `body`, end effector 1's body at pose `ee_pose` (W), whose end-effector frame
/// is at `x1`; the payload remembers what end effector 1's share of the object's wrench needs.
fn merge_payload(
    arm: &ArmPlant,
    mass: f64,
    inertia_w: Matrix3<f64>,
    centre: &Isometry3<f64>,
    x1: &Isometry3<f64>,
    ee_pose: &Isometry3<f64>,
    body: &mut RigidBody,
) -> Result<Payload, PlantError> {
    let link = &arm.model.frames[arm.ee_frame];
    let Some(b) = link.body else {
        return Err(PlantError::FixedEndEffector {
            arm: arm.name.clone(),
        });
    };
    let in_body =
        ee_pose.inverse() * Isometry3::from_parts(centre.translation, UnitQuaternion::identity());
    let object = Inertia {
        mass,
        com: Vector3::zeros(),
        inertia: inertia_w,
    };
    let merged = arm.model.joints[b]
        .body
        .combined(&object.transformed(&in_body));
    let i3 = &merged.inertia;
    let cols = [0, 1, 2].map(|c| vec(&i3.column(c).into_owned()));
    let mprops = MassProperties::with_inertia_matrix(
        vec(&merged.com),
        merged.mass,
        rapier3d_f64::math::Matrix::from_cols(cols[0], cols[1], cols[2]),
    );
    body.set_additional_mass_properties(mprops, false);
    Ok(Payload {
        mass,
        inertia_in_ee: x1.rotation.inverse().to_rotation_matrix()
            * inertia_w
            * x1.rotation.to_rotation_matrix(),
        centre_in_ee: x1
            .inverse_transform_point(&centre.translation.vector.into())
            .coords,
        before: None,
        at_truth: None,
        acceleration: (Vector3::zeros(), Vector3::zeros()),
    })
}

/// Rigid grasps: a fixed joint from end effector 1's body to end effector k's (k = 2 … N, in
/// that order), anchored at C.
fn fixed_joints(
    centre: &Isometry3<f64>,
    arms: &[ArmRig],
    ee_pose: &[Isometry3<f64>],
    impulse_joints: &mut ImpulseJointSet,
) -> Closure {
    let frame1 = ee_pose[0].inverse() * centre;
    let joints = (1..arms.len()).map(|k| {
        let frame2 = ee_pose[k].inverse() * centre;
        let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
            .local_frame1(pose(&frame1))
            .local_frame2(pose(&frame2))
            .contacts_enabled(false)
            .build();
        impulse_joints.insert(arms[0].ee_body, arms[k].ee_body, joint, true)
    });
    Closure::Direct(joints.collect())
}

/// Rapier steps per physics step and the integration parameters. A rigid object runs one Rapier
/// step of `dt` with `substeps` solver substeps (the closure drift is set by `dt / substeps`);
/// a compliant object or none runs `substeps` Rapier steps of one solver substep each, the
/// spring–damper wrench re-evaluated before each.
///
/// A contact grasp runs the compliant object's `substeps` Rapier steps of `h = dt / substeps`,
/// one solver substep each: the narrow phase then finds the contacts again at every `h` (Rapier
/// detects them once per step; its substeps only track the separation along frozen lever
/// arms), the joint torques are re-applied at the same rate as for the other objects, and the
/// impulses read after the last step are that step's, so force = impulse / `h` exactly. On top
/// of that, for contact grasps only (the other objects' goldens stay as they are): Coulomb
/// friction per point (not the simplified per-manifold model), no contact recycling (a pair is
/// recomputed every step instead of keeping stale points and frozen lever arms while it moves
/// less than 5 cm: a sliding box would otherwise be pushed along anchors left behind), and no
/// clustering of manifolds (each pad–object pair has one manifold, whose points hold the
/// impulses), and stiffer contacts ([`CONTACT_FREQUENCY`]).
/// The natural frequency of Rapier's contact softness for contact grasps, Hz (Rapier's default
/// 30 Hz, its damping ratio kept). At 30 Hz the pads sink ≈ 0.5 mm into a box squeezed with
/// 40 N: a contact softer than the operational law's 70 kN/m relative stiffness, so lift-box's
/// squeeze came out 45 % below the rigid-contact value and every variant dropped its box; at
/// 300 Hz (`ω h` = 0.47 at 4 substeps of 1 ms) the steady squeeze is within 7e-4 of the
/// reference plant's stiff pads (16 MN/m).
const CONTACT_FREQUENCY: f64 = 300.0;

pub(super) fn integration(t: Timing, rigid: bool, contact: bool) -> (usize, IntegrationParameters) {
    let rapier_steps = if rigid { 1 } else { t.substeps };
    let defaults = IntegrationParameters::default();
    let params = IntegrationParameters {
        dt: if rigid {
            t.dt
        } else {
            t.dt / t.substeps as f64
        },
        num_solver_iterations: if rigid { t.substeps } else { 1 },
        max_ccd_substeps: 0,
        friction_model: if contact {
            FrictionModel::Coulomb
        } else {
            defaults.friction_model
        },
        contact_recycling: defaults.contact_recycling && !contact,
        contact_clustering: defaults.contact_clustering && !contact,
        contact_softness: if contact {
            SpringCoefficients::new(CONTACT_FREQUENCY, defaults.contact_softness.damping_ratio)
        } else {
            defaults.contact_softness
        },
        ..defaults
    };
    (rapier_steps, params)
}
