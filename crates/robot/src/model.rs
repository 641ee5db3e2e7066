//! The model: constant data of a serial arm, loaded once (see `urdf_load`), shared read-only by
//! every algorithm. Scratch buffers live apart in [`crate::Workspace`].
//!
//! Conventions. Bodies are numbered like their joints: body `i` is the link moved by joint `i`,
//! and its frame is the joint frame (origin on the axis). Poses are `Isometry3` of a child frame in
//! its parent. The base frame is the URDF root link; `gravity` is expressed in it.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::inertia::Inertia;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    Revolute,
    Prismatic,
}

/// Joint limits: position (rad or m), speed (rad/s or m/s), effort (N·m or N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

/// Joint friction of eq. (6.4): `F_v q̇ + F_c sgn(q̇)` for `|q̇| ≥ q̇_s`, else `(F_v + F_c/q̇_s) q̇`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    pub viscous: f64,
    pub coulomb: f64,
    pub velocity_threshold: f64,
}

impl Friction {
    pub const NONE: Friction = Friction {
        viscous: 0.0,
        coulomb: 0.0,
        velocity_threshold: 1.0,
    };

    /// Friction torque opposing the motion at speed `qd`, eq. (6.4). It is continuous at the
    /// threshold and zero at rest.
    #[inline]
    pub fn torque(&self, qd: f64) -> f64 {
        if qd.abs() >= self.velocity_threshold {
            self.viscous * qd + self.coulomb * qd.signum()
        } else {
            (self.viscous + self.coulomb / self.velocity_threshold) * qd
        }
    }
}

/// One actuated joint and the body it moves.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Pose of the joint frame (at `q = 0`) in the parent body frame.
    pub placement: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Mass properties of the moved body (all fixed links merged), in the joint frame.
    pub body: Inertia,
    /// Reflected motor inertia `J_rotor n²`, joint side (kg·m², or kg for a slide).
    pub armature: f64,
    pub friction: Friction,
    pub limits: Limits,
}

impl Joint {
    /// Pose of the body frame in the parent body frame at position `q`.
    /// `placement · motion(q)`, composed without the products by the motion's zero translation
    /// or identity rotation (the same numbers: those products are exact).
    #[inline]
    pub fn local_placement(&self, q: f64) -> Isometry3<f64> {
        let p = &self.placement;
        match self.kind {
            JointKind::Revolute => Isometry3::from_parts(
                p.translation,
                p.rotation * UnitQuaternion::from_axis_angle(&self.axis, q),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(
                    p.translation.vector + p.rotation * (self.axis.into_inner() * q),
                ),
                p.rotation,
            ),
        }
    }

    /// The joint's own motion at position `q`, in the joint frame.
    #[inline]
    pub fn motion(&self, q: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Revolute => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axis, q),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(self.axis.into_inner() * q),
                UnitQuaternion::identity(),
            ),
        }
    }
}

/// A named frame rigidly attached to a body (every URDF link is one, plus any fixed child).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub name: String,
    /// Body index, or `None` for the fixed base.
    pub body: Option<usize>,
    /// Pose in the body frame.
    pub placement: Isometry3<f64>,
}

/// A serial arm: joints from base to tip (joint `i`'s parent body is `i − 1`, or the base).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub name: String,
    pub joints: Vec<Joint>,
    pub frames: Vec<Frame>,
    /// Gravity acceleration in the base frame, m/s² (default `(0, 0, −9.81)`: the base `z` is up).
    pub gravity: Vector3<f64>,
    /// Mass properties of the fixed base (reported, never moved).
    pub base_body: Inertia,
}

/// Standard gravity used unless a scenario says otherwise, m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

impl Model {
    /// Number of degrees of freedom.
    #[inline]
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    pub fn joint_names(&self) -> Vec<&str> {
        self.joints.iter().map(|j| j.name.as_str()).collect()
    }

    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// Joint-side inertia added to the mass matrix diagonal.
    pub fn armature(&self, i: usize) -> f64 {
        self.joints[i].armature
    }

    /// Total mass of the moving bodies, kg.
    pub fn moving_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.body.mass).sum()
    }
}
