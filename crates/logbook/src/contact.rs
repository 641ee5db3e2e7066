//! A contact grasp's part of the log (issue 29): the object drawn as itself, the pads, the
//! contact points with their forces and the friction cones on `/scene`, and every pad's figures
//! on `/grasp/pads`. Runs of the other objects make none of it (their logs keep their bytes).

use std::path::Path;
use std::sync::Arc;

use foxglove::schemas::{
    ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, KeyValuePair, SceneEntity,
    SpherePrimitive, Timestamp, Vector3 as FgVector3,
};
use foxglove::{Context, RawChannel};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use scenario::Variant;
use sim::contact::{ContactObject, ContactTruth, ObjectShape, PadMount};

use crate::messages::{ContactObjectState, GraspPads, PadSample, PerPad, Quat, grasp_pads_schema};
use crate::{ARROW_COLOURS, LogError, fg_pose, fg_vec, log_json};

/// The topic of the pads' figures.
pub const GRASP_TOPIC: &str = "/grasp/pads";

/// Length of a contact force arrow per newton, m: 1 cm per 10 N, so that the few newtons of a
/// contact point (a pad's squeeze shared by its four corners) draw beside the 10 cm box.
pub const CONTACT_FORCE_SCALE: f64 = 0.001;
/// The contact forces' entity in `/scene`; its name says the scale.
pub const CONTACT_FORCES: &str = "contact forces (1 cm per 10 N)";
/// The other entities of a contact grasp in `/scene`.
pub const PADS: &str = "pads";
pub const CONTACT_POINTS: &str = "contact points";
pub const FRICTION_CONES: &str = "friction cones";
/// Height of a drawn friction cone, m (its half-angle is atan μ; its size says nothing).
pub const CONE_HEIGHT: f64 = 0.03;
/// The most contact points drawn per pad: parry's face–face manifold clips two quadrilaterals,
/// at most eight points, and Rapier keeps at most four. The bound of [`crate::log_size`] counts
/// this many, so a pad with more would have only its first ones drawn.
pub const MAX_DRAWN_POINTS: usize = 8;
/// Diameter of a contact point's sphere, m.
const POINT_DIAMETER: f64 = 0.006;

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

/// The contact box: more transparent than the welded objects' bar, for the cones and the
/// arrows inside it to show.
const OBJECT_COLOUR: Option<Color> = rgba(0.2, 0.5, 0.9, 0.25);
const PAD_COLOUR: Option<Color> = rgba(0.25, 0.25, 0.28, 1.0);
const TABLE_COLOUR: Option<Color> = rgba(0.55, 0.45, 0.35, 1.0);
const POINT_COLOUR: Option<Color> = rgba(1.0, 0.85, 0.1, 1.0);
const CONE_COLOUR: Option<Color> = rgba(1.0, 0.55, 0.0, 0.55);
/// The force arrows of a world pad (an end effector's pad takes its arm's arrow colour).
const WORLD_FORCE_COLOUR: (f64, f64, f64) = (0.1, 0.8, 0.9);

/// What a log of a contact grasp adds.
pub(crate) struct ContactLog {
    pub object: ContactObject,
    channel: Arc<RawChannel>,
}

impl ContactLog {
    /// The contact object of `variant` (as the plants build it between the end effectors at the
    /// start) and its `/grasp/pads` channel; `None` for the other objects, and no channel made.
    pub fn new(
        context: &Arc<Context>,
        variant: &Variant,
        path: &Path,
    ) -> Result<Option<Self>, LogError> {
        let object = (variant.spec.object)
            .contact_object(&variant.cell.start_config.ee)
            .map_err(|(field, reason)| variant.input_error(&field, reason))?;
        let Some(object) = object else {
            return Ok(None);
        };
        let mounts: Vec<String> = (object.pads.iter())
            .map(|p| match p.mount {
                PadMount::Arm(k) => format!("on arm {}'s end effector, μ = {}", k + 1, p.friction),
                PadMount::World => format!("fixed to the world (a table), μ = {}", p.friction),
            })
            .collect();
        let channel = crate::setup::json_channel(
            context,
            GRASP_TOPIC,
            "testbed.GraspPads",
            &grasp_pads_schema(&mounts),
            path,
        )?;
        Ok(Some(Self { object, channel }))
    }

    /// The object as itself at its pose, into `entity` (the `object` entity of `/scene`).
    pub fn draw_object(&self, truth: &ContactTruth, entity: &mut SceneEntity) {
        match self.object.shape {
            ObjectShape::Box { half_extents: h } => entity.cubes.push(CubePrimitive {
                pose: Some(fg_pose(&truth.pose)),
                size: Some(fg_vec(&(h * 2.0))),
                color: OBJECT_COLOUR,
            }),
            // Along O's `z`, as Foxglove's cylinder is along its own.
            ObjectShape::Cylinder {
                radius,
                half_height,
            } => entity.cylinders.push(CylinderPrimitive {
                pose: Some(fg_pose(&truth.pose)),
                size: Some(FgVector3 {
                    x: 2.0 * radius,
                    y: 2.0 * radius,
                    z: 2.0 * half_height,
                }),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: OBJECT_COLOUR,
            }),
        }
    }

    /// The pads, the contact points, their forces and the cones, as entities of `/scene`.
    pub fn entities(
        &self,
        truth: &ContactTruth,
        ee: &[Isometry3<f64>],
        ts: Timestamp,
        out: &mut Vec<SceneEntity>,
    ) {
        let entity = |id: &str| SceneEntity {
            timestamp: Some(ts),
            frame_id: "world".into(),
            id: id.into(),
            ..SceneEntity::default()
        };
        let mut pads = entity(PADS);
        for (i, pad) in self.object.pads.iter().enumerate() {
            pads.cubes.push(CubePrimitive {
                pose: Some(fg_pose(&self.object.pad_pose(i, ee))),
                size: Some(fg_vec(&(pad.half_extents * 2.0))),
                color: match pad.mount {
                    PadMount::Arm(_) => PAD_COLOUR,
                    PadMount::World => TABLE_COLOUR,
                },
            });
        }
        let mut points = entity(CONTACT_POINTS);
        let mut forces = entity(CONTACT_FORCES);
        forces.metadata.push(KeyValuePair {
            key: "scale".into(),
            value: format!("{} mm per N", 1000.0 * CONTACT_FORCE_SCALE),
        });
        let mut drawn = vec![0; self.object.pads.len()];
        for c in &truth.points {
            let Some(n) = drawn.get_mut(c.pad).filter(|n| **n < MAX_DRAWN_POINTS) else {
                continue;
            };
            *n += 1;
            points.spheres.push(SpherePrimitive {
                pose: Some(fg_pose(&Isometry3::translation(
                    c.point.x, c.point.y, c.point.z,
                ))),
                size: Some(fg_vec(&Vector3::repeat(POINT_DIAMETER))),
                color: POINT_COLOUR,
            });
            // From the point, along the force on the object (into it).
            let f = c.normal * c.normal_force + c.tangential_force;
            let len = CONTACT_FORCE_SCALE * f.norm();
            let dir = UnitQuaternion::rotation_between(&Vector3::x(), &f)
                .unwrap_or_else(UnitQuaternion::identity);
            let (r, g, b) = match self.object.pads[c.pad].mount {
                PadMount::Arm(k) => ARROW_COLOURS[k.min(ARROW_COLOURS.len() - 1)],
                PadMount::World => WORLD_FORCE_COLOUR,
            };
            forces.arrows.push(ArrowPrimitive {
                pose: Some(fg_pose(&Isometry3::from_parts(c.point.into(), dir))),
                shaft_length: 0.75 * len,
                shaft_diameter: 0.003,
                head_length: 0.25 * len,
                head_diameter: 0.007,
                color: rgba(r, g, b, 1.0),
            });
        }
        // Apex at the pad's contact centre, opening along its normal into the object: a force
        // on the object inside it sticks. Foxglove's cone is a cylinder of bottom scale 0.
        let mut cones = entity(FRICTION_CONES);
        for (pad, r) in self.object.pads.iter().zip(&truth.pads) {
            if !r.in_contact {
                continue;
            }
            let along = UnitQuaternion::rotation_between(&Vector3::z(), &r.normal)
                .unwrap_or_else(UnitQuaternion::identity);
            let mid = r.centre + r.normal * (0.5 * CONE_HEIGHT);
            let diameter = 2.0 * CONE_HEIGHT * pad.friction;
            cones.cylinders.push(CylinderPrimitive {
                pose: Some(fg_pose(&Isometry3::from_parts(mid.into(), along))),
                size: Some(FgVector3 {
                    x: diameter,
                    y: diameter,
                    z: CONE_HEIGHT,
                }),
                bottom_scale: 0.0,
                top_scale: 1.0,
                color: CONE_COLOUR,
            });
        }
        out.extend([pads, points, forces, cones]);
    }

    /// `/grasp/pads` of one tick.
    pub fn log(&self, truth: &ContactTruth, buf: &mut Vec<u8>, ns: u64) {
        let (p, q) = (truth.pose.translation.vector, truth.pose.rotation);
        let msg = GraspPads {
            frame_id: "world".into(),
            object: ContactObjectState {
                position: p.into(),
                orientation: Quat {
                    x: q.i,
                    y: q.j,
                    z: q.k,
                    w: q.w,
                },
                velocity: truth.twist.fixed_rows::<3>(0).into_owned().into(),
                angular_velocity: truth.twist.fixed_rows::<3>(3).into_owned().into(),
            },
            pads: PerPad(
                (truth.pads.iter())
                    .map(|r| PadSample {
                        in_contact: r.in_contact,
                        normal_force: r.normal_force,
                        tangential_force: r.tangential_force,
                        friction_use: r.friction_use.min(f64::MAX),
                        slip: r.slip,
                        centre: r.centre.into(),
                        normal: r.normal.into(),
                    })
                    .collect(),
            ),
        };
        log_json(&self.channel, buf, &msg, ns);
    }
}
