//! Contact grasps: a free rigid object held between flat pads by friction (issue 29), the same
//! description for both plants.
//!
//! The object is a convex shape given by its dimensions ([`ObjectShape`]); its mass, centre of
//! mass and inertia come from the geometry and a density (parry3d's mass properties). Each
//! [`Pad`] is a cuboid fixed to an end effector (its pose in the end-effector frame) or to the
//! world (a fixture: a table, a tilted plane), with a friction coefficient μ against the object.
//! Only pads touch the object: the arms' own links do not collide with it.
//!
//! The two plants resolve the contacts differently, on purpose:
//! - the reference plant finds them with parry3d's contact manifolds and applies the compliant
//!   law of [`ContactLaw`] at every manifold point (`crate::reference`, where what is exact and
//!   what is a model is stated);
//! - the Rapier plant gives the same shapes to Rapier as colliders and lets its contact solver
//!   (Coulomb friction, soft non-penetration) hold the object; [`ContactLaw`] is not used there.
//!
//! Frames and signs: everything in W; a pad's [`PadReading::wrench`] and every
//! [`ContactPoint`] force is what the pad exerts **on the object** (the sign of the grasp
//! wrenches of [`crate::Truth::wrench`], which sums the pads of each arm with the moment moved
//! to that end-effector origin). A contact normal points from the pad into the object.

use cooperative::held_object::{HeldObject, Spring};
use nalgebra::{Isometry3, Matrix3, Matrix6, Vector3, Vector6};
use parry3d_f64::shape::{Cuboid, Cylinder, SharedShape};

use crate::convert::{na_rot, na_vec, vec};

/// The object's geometry in its own frame O (centred at O).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObjectShape {
    /// A box of the given half extents along O's axes, m.
    Box { half_extents: Vector3<f64> },
    /// A cylinder along O's `z` axis, m.
    Cylinder { radius: f64, half_height: f64 },
}

impl ObjectShape {
    /// The parry3d shape in O. parry's cylinder runs along its `y` axis: it is turned onto `z`
    /// by [`Self::local_pose`].
    pub fn parry(&self) -> SharedShape {
        match *self {
            ObjectShape::Box { half_extents } => SharedShape::new(Cuboid::new(vec(&half_extents))),
            ObjectShape::Cylinder {
                radius,
                half_height,
            } => SharedShape::new(Cylinder::new(half_height, radius)),
        }
    }

    /// Pose of the parry shape in O.
    pub fn local_pose(&self) -> Isometry3<f64> {
        match self {
            ObjectShape::Box { .. } => Isometry3::identity(),
            ObjectShape::Cylinder { .. } => {
                Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2)
            }
        }
    }

    /// Positive, finite dimensions.
    fn dimensions(&self) -> Vec<(&'static str, f64)> {
        match *self {
            ObjectShape::Box { half_extents: h } => {
                vec![
                    ("half_extents.x", h.x),
                    ("half_extents.y", h.y),
                    ("half_extents.z", h.z),
                ]
            }
            ObjectShape::Cylinder {
                radius,
                half_height,
            } => vec![("radius", radius), ("half_height", half_height)],
        }
    }
}

/// Where a pad is fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PadMount {
    /// On end effector `k` (the cell's arm order), posed in its end-effector frame.
    Arm(usize),
    /// On the world, posed in W.
    World,
}

/// A flat pad: a cuboid of `half_extents` centred at `pose` (in the mount's frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pad {
    pub mount: PadMount,
    pub pose: Isometry3<f64>,
    pub half_extents: Vector3<f64>,
    /// Coulomb friction coefficient μ between this pad and the object.
    pub friction: f64,
}

/// The reference plant's compliant contact, per manifold point (a face-on-face contact of two
/// cuboids has four): normal spring–damper on the penetration, tangential spring–damper at the
/// stick point saturated on the Coulomb cone; and the substeps the reference plant takes the
/// object in, per physics step (its stiffness sets them: `ω dt / substeps` well below 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    /// Object substeps per physics step (reference plant), ≥ 1.
    pub substeps: usize,
    /// N/m per contact point.
    pub normal_stiffness: f64,
    /// N·s/m per contact point.
    pub normal_damping: f64,
    /// N/m per contact point.
    pub tangential_stiffness: f64,
    /// N·s/m per contact point.
    pub tangential_damping: f64,
}

impl Default for ContactLaw {
    /// Stiff enough that a few kilograms sag by tens of micrometres, soft enough for the
    /// reference plant's explicit 1 ms step on a 1 kg object between two pads of four points
    /// each (`ω dt = √(8 k / m) dt ≈ 0.6` tangentially, damped near ζ = 0.5).
    fn default() -> Self {
        Self {
            substeps: 4,
            normal_stiffness: 1e5,
            normal_damping: 150.0,
            tangential_stiffness: 5e4,
            tangential_damping: 100.0,
        }
    }
}

/// A free rigid object held by friction between pads.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactObject {
    pub shape: ObjectShape,
    /// kg/m³.
    pub density: f64,
    /// The object frame O in W at the start (the object starts at rest).
    pub pose: Isometry3<f64>,
    pub pads: Vec<Pad>,
    pub law: ContactLaw,
}

/// Mass, centre of mass (in O) and inertia about it (O's axes) of the object, and the
/// inertia's inverse (from the principal moments' inverses: no determinant to underflow).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: Matrix3<f64>,
    pub inertia_inv: Matrix3<f64>,
}

/// A contact object that cannot be built: the field and the reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactError {
    #[error("contact object: {field} = {value} must be positive and finite")]
    NotPositive { field: String, value: f64 },
    #[error("contact object: pad {pad} friction = {value} must be finite and ≥ 0")]
    Friction { pad: usize, value: f64 },
    #[error("contact object: pad {pad} is on arm {arm} but the cell has {arms} arms")]
    PadArm { pad: usize, arm: usize, arms: usize },
    #[error("contact object: {field} = {value} must be finite and ≥ 0 (substeps ≥ 1)")]
    Negative { field: &'static str, value: f64 },
    #[error(
        "contact object: the predictor's linearised grasp takes two arms with one pad each, got pads on arms {arms:?}"
    )]
    NotTwoPads { arms: Vec<usize> },
    #[error("contact object: no pads")]
    NoPads,
    #[error(
        "contact object: density = {density:e} kg/m³ gives a mass of {mass:e} kg whose inverse (or its inertia's) is not a finite number"
    )]
    Degenerate { density: f64, mass: f64 },
}

impl ContactObject {
    /// Refuses what no plant can build, naming the field.
    pub fn check(&self, arms: usize) -> Result<(), ContactError> {
        let positive = |field: String, value: f64| {
            if value > 0.0 && value.is_finite() {
                Ok(())
            } else {
                Err(ContactError::NotPositive { field, value })
            }
        };
        for (field, value) in self.shape.dimensions() {
            positive(format!("shape.{field}"), value)?;
        }
        positive("density".into(), self.density)?;
        // A mass or principal moment so small that its inverse overflows (or parry reads it as
        // zero: an immovable body) is no free object.
        let mp = self.shape.parry().mass_properties(self.density);
        let moments = na_vec(mp.principal_inertia());
        let inverses = na_vec(mp.inv_principal_inertia);
        let normal = |x: f64, inv: f64| x > 0.0 && inv > 0.0 && x.is_finite() && inv.is_finite();
        if !(normal(mp.mass(), mp.inv_mass) && (0..3).all(|i| normal(moments[i], inverses[i]))) {
            return Err(ContactError::Degenerate {
                density: self.density,
                mass: mp.mass(),
            });
        }
        if self.pads.is_empty() {
            return Err(ContactError::NoPads);
        }
        for (i, pad) in self.pads.iter().enumerate() {
            for (axis, v) in ["x", "y", "z"].iter().zip(pad.half_extents.iter()) {
                positive(format!("pads[{i}].half_extents.{axis}"), *v)?;
            }
            if !(pad.friction >= 0.0 && pad.friction.is_finite()) {
                return Err(ContactError::Friction {
                    pad: i,
                    value: pad.friction,
                });
            }
            if let PadMount::Arm(arm) = pad.mount
                && arm >= arms
            {
                return Err(ContactError::PadArm { pad: i, arm, arms });
            }
        }
        let l = &self.law;
        if l.substeps == 0 {
            return Err(ContactError::Negative {
                field: "law.substeps",
                value: 0.0,
            });
        }
        for (field, value) in [
            ("law.normal_stiffness", l.normal_stiffness),
            ("law.normal_damping", l.normal_damping),
            ("law.tangential_stiffness", l.tangential_stiffness),
            ("law.tangential_damping", l.tangential_damping),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(ContactError::Negative { field, value });
            }
        }
        Ok(())
    }

    /// Mass properties from the shape and the density (parry3d).
    pub fn mass_properties(&self) -> MassProperties {
        let mp = self.shape.parry().mass_properties(self.density);
        let local = self.shape.local_pose();
        let frame = na_rot(mp.principal_inertia_local_frame);
        let principal = Matrix3::from_diagonal(&na_vec(mp.principal_inertia()));
        let principal_inv = Matrix3::from_diagonal(&na_vec(mp.inv_principal_inertia));
        let r = (local.rotation * frame).to_rotation_matrix();
        MassProperties {
            mass: mp.mass(),
            com: local.transform_point(&na_vec(mp.local_com).into()).coords,
            inertia: r.matrix() * principal * r.matrix().transpose(),
            inertia_inv: r.matrix() * principal_inv * r.matrix().transpose(),
        }
    }

    /// The height of the object's lowest point at its start pose, m (W's `z`).
    pub fn lowest_point(&self) -> f64 {
        let (c, r) = (self.pose.translation.vector, self.pose.rotation);
        match self.shape {
            ObjectShape::Box { half_extents: h } => {
                let down = r.inverse() * Vector3::z();
                c.z - h.x * down.x.abs() - h.y * down.y.abs() - h.z * down.z.abs()
            }
            ObjectShape::Cylinder {
                radius,
                half_height,
            } => {
                let a_z = (r * Vector3::z()).z;
                c.z - half_height * a_z.abs() - radius * (1.0 - a_z * a_z).max(0.0).sqrt()
            }
        }
    }

    /// A pad's pose in W, given the end-effector poses `ee` (the cell's arm order).
    pub fn pad_pose(&self, pad: usize, ee: &[Isometry3<f64>]) -> Isometry3<f64> {
        let p = &self.pads[pad];
        match p.mount {
            PadMount::Arm(k) => ee[k] * p.pose,
            PadMount::World => p.pose,
        }
    }
}

impl ContactObject {
    /// The grasp as the predictor sees it (two arms, one pad on each, the end effectors at
    /// `x1`, `x2` where the pads just touch the object): the pads' contacts linearised about
    /// that rest, in series through the rigid object, as one 6-DOF spring between the end
    /// effectors ([`ContactEquivalent`]), carrying the object's weight.
    ///
    /// Each pad's face lies within the object's and touches it at its four corners (the points
    /// of parry's face–face manifold), so pad `k` is, at its face centre `c_k` and in its axes
    /// (`x`, `y` across, `z` its normal), the stiffness `diag(4k_t, 4k_t, 4k_n, 4k_n b², 4k_n a²,
    /// 4k_t (a² + b²))` for half sides `a`, `b`: exact for the reference plant's law while every
    /// point is compressed and stuck. In series, the compliance at end effector 2's origin is
    /// `Σ_k T(p_2 − c_k)ᵀ C_k T(p_2 − c_k)`, `T(r)` moving a wrench's moment from `p_2` to `c_k`.
    pub fn equivalent(
        &self,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        gravity: &Vector3<f64>,
    ) -> Result<ContactEquivalent, ContactError> {
        let on_arms: Vec<(usize, &Pad)> = (self.pads.iter())
            .filter_map(|p| match p.mount {
                PadMount::Arm(k) => Some((k, p)),
                PadMount::World => None,
            })
            .collect();
        let arms: Vec<usize> = on_arms.iter().map(|(k, _)| *k).collect();
        if arms != [0, 1] {
            return Err(ContactError::NotTwoPads { arms });
        }
        let l = &self.law;
        let p2 = x2.translation.vector;
        let mut compliance = Matrix6::zeros();
        for ((_, pad), x) in on_arms.iter().zip([x1, x2]) {
            let (a, b) = (pad.half_extents.x, pad.half_extents.y);
            let (kn, kt) = (4.0 * l.normal_stiffness, 4.0 * l.tangential_stiffness);
            let local = Vector6::new(kt, kt, kn, kn * b * b, kn * a * a, kt * (a * a + b * b));
            let frame = x * pad.pose;
            let face = frame * nalgebra::Point3::new(0.0, 0.0, pad.half_extents.z);
            let rot6 = blockdiag(&frame.rotation);
            let c_local = Matrix6::from_diagonal(&local.map(|k| 1.0 / k));
            let c_w = rot6 * c_local * rot6.transpose();
            let mut t = Matrix6::identity();
            t.fixed_view_mut::<3, 3>(3, 0)
                .copy_from(&(p2 - face.coords).cross_matrix());
            compliance += t.transpose() * c_w * t;
        }
        let stiffness_w = compliance
            .try_inverse()
            .expect("a sum of positive-definite compliances");
        let absolute = cooperative::absolute_pose::absolute_pose(x1, x2).rotation;
        let rot6 = blockdiag(&absolute);
        let stiffness = rot6.transpose() * stiffness_w * rot6;
        Ok(ContactEquivalent {
            spring: Spring::new(stiffness, Matrix6::zeros(), x1, x2),
            weight: gravity * self.mass_properties().mass,
        })
    }
}

/// `blockdiag(R, R)`: a rotation acting on a wrench's or a twist's two halves.
fn blockdiag(r: &nalgebra::UnitQuaternion<f64>) -> Matrix6<f64> {
    let r = r.to_rotation_matrix();
    let mut b = Matrix6::zeros();
    b.fixed_view_mut::<3, 3>(0, 0).copy_from(r.matrix());
    b.fixed_view_mut::<3, 3>(3, 3).copy_from(r.matrix());
    b
}

/// The predictor's model of a two-arm contact grasp ([`ContactObject::equivalent`]): the
/// linearised pads as a massless [`Spring`], plus the object's weight shared by the end
/// effectors as `W†` shares it (each lifts half at the object centre, the midpoint of the end
/// effectors: `h_k += [−m g / 2; (C − p_k) × (−m g / 2)]`).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactEquivalent {
    pub spring: Spring,
    /// `m g`, W.
    pub weight: Vector3<f64>,
}

impl HeldObject for ContactEquivalent {
    fn wrenches(
        &self,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        v1: &Vector6<f64>,
        v2: &Vector6<f64>,
    ) -> [Vector6<f64>; 2] {
        let mut h = self.spring.wrenches(x1, x2, v1, v2);
        let p = [x1.translation.vector, x2.translation.vector];
        let grasp = cooperative::n_arms::Grasps::from_positions(&p, &((p[0] + p[1]) * 0.5));
        let lift = -self.weight;
        let h_ext = Vector6::new(lift.x, lift.y, lift.z, 0.0, 0.0, 0.0);
        for (h, share) in h.iter_mut().zip(grasp.share_external(&h_ext)) {
            *h += share;
        }
        h
    }

    fn energy(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> f64 {
        self.spring.energy(x1, x2)
    }

    fn deflection(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Vector6<f64> {
        self.spring.deflection(x1, x2)
    }

    fn stiffness(&self) -> Matrix6<f64> {
        self.spring.stiffness
    }

    fn planar_stiffness(&self, plane: &cooperative::planar::PlanarFrame) -> Matrix3<f64> {
        self.spring.planar_stiffness(plane)
    }
}

/// One contact point of the last step (W).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    pub pad: usize,
    pub point: Vector3<f64>,
    /// Unit normal from the pad into the object.
    pub normal: Vector3<f64>,
    /// Normal force on the object, N (≥ 0).
    pub normal_force: f64,
    /// Tangential (friction) force on the object, N.
    pub tangential_force: Vector3<f64>,
}

/// What one pad does to the object (W).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PadReading {
    /// Touching the object in the last step.
    pub in_contact: bool,
    /// Contact centre: the mean of the pad's contact points (W; zero without contact).
    pub centre: Vector3<f64>,
    /// Mean contact normal, pad into object (unit; zero without contact).
    pub normal: Vector3<f64>,
    /// Wrench the pad exerts on the object, moment about the object's centre of mass.
    pub wrench: Vector6<f64>,
    /// Sum of the normal forces, N.
    pub normal_force: f64,
    /// Norm of the summed tangential force, N.
    pub tangential_force: f64,
    /// Friction use `‖f_t‖ / (μ f_n)` of the pad's summed force (0 without contact; 1 on the
    /// cone, i.e. sliding).
    pub friction_use: f64,
    /// Distance the object has slid on the pad since the start, m: the path length of the
    /// tangential relative velocity at the pad's contact centre, while in contact.
    pub slip: f64,
}

/// The contact object's state and contacts, in the truth.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactTruth {
    /// The object frame O in W.
    pub pose: Isometry3<f64>,
    /// Velocity of the centre of mass and angular velocity, W.
    pub twist: Vector6<f64>,
    pub points: Vec<ContactPoint>,
    pub pads: Vec<PadReading>,
}

impl ContactTruth {
    /// At rest at the object's start pose, no contact yet.
    pub fn at_rest(object: &ContactObject) -> Self {
        Self {
            pose: object.pose,
            twist: Vector6::zeros(),
            points: Vec::new(),
            pads: vec![PadReading::default(); object.pads.len()],
        }
    }

    /// Sums the points of each pad into its reading (contact, forces, use); `com` is the
    /// object's centre of mass (W). Slip is left to [`PadReading::slide`].
    pub(crate) fn sum_pads(&mut self, object: &ContactObject, com: &Vector3<f64>) {
        for (i, r) in self.pads.iter_mut().enumerate() {
            let mut f_n = 0.0;
            let mut f = Vector3::zeros();
            let mut m = Vector3::zeros();
            let mut f_t = Vector3::zeros();
            let (mut centre, mut normal, mut n) = (Vector3::zeros(), Vector3::zeros(), 0.0);
            for c in self
                .points
                .iter()
                .filter(|c| c.pad == i && c.normal_force > 0.0)
            {
                centre += c.point;
                normal += c.normal;
                n += 1.0;
                let force = c.normal * c.normal_force + c.tangential_force;
                f += force;
                m += (c.point - com).cross(&force);
                f_n += c.normal_force;
                f_t += c.tangential_force;
            }
            r.in_contact = f_n > 0.0;
            r.centre = if n > 0.0 { centre / n } else { centre };
            r.normal = normal.try_normalize(1e-12).unwrap_or_default();
            r.wrench = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
            r.normal_force = f_n;
            r.tangential_force = f_t.norm();
            let mu = object.pads[i].friction;
            r.friction_use = if f_n > 0.0 && mu > 0.0 {
                f_t.norm() / (mu * f_n)
            } else if f_n > 0.0 && f_t.norm() > 0.0 {
                f64::INFINITY
            } else {
                0.0
            };
        }
    }

    /// Each arm's grasp wrench (moment about its end-effector origin `ee[k]`) from its pads'
    /// readings, into `h`; `com` the object's centre of mass (W).
    pub(crate) fn grasp_wrenches(
        &self,
        object: &ContactObject,
        ee: &[Isometry3<f64>],
        com: &Vector3<f64>,
        h: &mut [Vector6<f64>],
    ) {
        h.fill(Vector6::zeros());
        for (pad, r) in object.pads.iter().zip(&self.pads) {
            if let PadMount::Arm(k) = pad.mount {
                let f = r.wrench.fixed_rows::<3>(0).into_owned();
                let lever = com - ee[k].translation.vector;
                let m = r.wrench.fixed_rows::<3>(3) + lever.cross(&f);
                h[k] += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
            }
        }
    }
}

impl PadReading {
    /// Adds `dt` of sliding: the tangential part of the object's velocity relative to the pad
    /// at the pad's contact centre, while in contact.
    pub(crate) fn slide(&mut self, relative_velocity: &Vector3<f64>, dt: f64) {
        if self.in_contact {
            let n = self.normal;
            let v_t = relative_velocity - n * n.dot(relative_velocity);
            self.slip += v_t.norm() * dt;
        }
    }
}

/// Velocity (W) at point `p` of a body with twist `v` (linear velocity at `origin`, angular).
pub(crate) fn point_velocity(
    v: &Vector6<f64>,
    origin: &Vector3<f64>,
    p: &Vector3<f64>,
) -> Vector3<f64> {
    v.fixed_rows::<3>(0) + v.fixed_rows::<3>(3).cross(&(p - origin))
}
