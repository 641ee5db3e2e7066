//! The contact grasp in the Rapier world ([`crate::contact`]): the object a free dynamic body at
//! its start pose, its collider the parry3d shape of [`ObjectShape::parry`] with the object's
//! density (the body's mass properties are parry's, [`ContactObject::mass_properties`]); each
//! pad a cuboid collider of density 0 on its end effector's body (at `ee_local · pad.pose`) or
//! parentless in the world. Rapier's own contact solver holds the object; nothing here applies a
//! force.
//!
//! What Rapier's contact is (0.36, as configured in [`super::setup::integration`]):
//! - **Normal**: a soft non-penetration constraint per manifold point (a face on a face: four
//!   points), solved by PGS on velocities with a spring-like regularisation of natural frequency
//!   300 Hz here (Rapier's default 30 Hz is too soft for a squeeze, `setup::CONTACT_FREQUENCY`),
//!   damping ratio 10 (`contact_softness`; Rapier's stiffer static softness against fixed
//!   bodies does not apply: the world pads' fixture is a multibody link, see [`fixture`]). The
//!   stiffness scales with the constraint's projected mass, `k ≈ m_eff (2π f)²`, so a 1 kg box
//!   on a world pad sinks by about `g / (2π·300)² ≈ 3 µm`, and a pad on a light link presses
//!   into the object until its constraint carries the load: the penetration is not a force law
//!   the user sets ([`crate::contact::ContactLaw`] is not used here). Restitution 0.
//! - **Friction**: Coulomb with a circular cone per point. Every pad contact involves a
//!   multibody link (an arm's, or the world pads' [`fixture`]), so Rapier solves it with its
//!   multibody ("generic") kernel: each point's two tangential rows are stepped with their own
//!   inverse effective masses, then the 2-D impulse is clamped to the disc `‖λ_t‖ ≤ μ λ_n` of
//!   that point's current normal impulse (`FrictionModel::Coulomb` is also set, for any
//!   rigid–rigid pair). There is no separate static coefficient: μ is both. Sticking is a
//!   velocity constraint (no stick spring), so a held object creeps by what one solver
//!   iteration leaves of its tangential velocity; sliding gets `μ Σ λ_n` when every point slides
//!   the same way. How a statically indeterminate load (a box squeezed between two pads) is
//!   shared is what Gauss–Seidel in Rapier's order gives: the first pad solved may take most of
//!   the weight (in the squeeze test 94 % of its cone against 6 % for the other). The effective
//!   μ of a pad–object pair is the pad's: the object collider has friction 0, both have the
//!   combine rule `Max`.
//! - **Readings**: after each Rapier step of length `h` the solver's impulses of that step
//!   (warm start included) are on the narrow phase's manifold points; force = impulse / `h`.
//!   The manifold normal `n` points from collider 1 to collider 2; the normal impulse `λ_n`
//!   pushes collider 1 along `−n` and collider 2 along `+n`; the tangential impulse
//!   `(λ_1, λ_2)` acts on collider 1 as `λ_1 t_1 + λ_2 t_2` (collider 2: the opposite) in
//!   Rapier's basis `t_1 = orthonormal_vector(−n)` (Pixar's branchless basis), `t_2 = −n × t_1`.
//!   Which collider of a pad–object pair is first is Rapier's choice; [`ContactRig::read`]
//!   turns both into [`ContactPoint`]s on the object. A point's position is the midpoint of its
//!   two witness points, found at the step's start and carried by the bodies to its end.
//!
//! Collision groups: pads are in group 31 (bit 30) and see only group 32 (bit 31), the object
//! the reverse; arm `k`'s URDF colliders are in group `k + 1` and see only it, so no arm link
//! touches a pad or the object, whatever the arm count (≤ 32).

use nalgebra::{Isometry3, Matrix3, Vector3, Vector6};
use rapier3d_f64::prelude::*;

use super::build::ArmRig;
use crate::contact::{
    self, ContactObject, ContactPoint, ContactTruth, MassProperties as ObjectMass, PadMount,
};
use crate::convert::{na_pose, na_rot, na_vec, pose};
use crate::object::stack;

/// Membership of the pads (they see only [`OBJECT_GROUP`]).
pub(super) const PAD_GROUP: Group = Group::GROUP_31;
/// Membership of the object (it sees only [`PAD_GROUP`]).
pub(super) const OBJECT_GROUP: Group = Group::GROUP_32;

/// The object's body and collider and the pads' colliders.
pub(super) struct ContactRig {
    pub object: ContactObject,
    pub body: RigidBodyHandle,
    pub collider: ColliderHandle,
    /// One collider per pad, in the object's pad order (its `user_data` is the pad index).
    pub pads: Vec<ColliderHandle>,
    /// Arm `k` carries a pad.
    pub padded: Vec<bool>,
    /// Scratch: twist and origin (W) of each padded end effector at the last Rapier step.
    pub ee_motion: Vec<(Vector6<f64>, Vector3<f64>)>,
}

/// Builds the object and the pads of `object` (after the arms: handles in insertion order).
pub(super) fn build(
    object: &ContactObject,
    arms: &[ArmRig],
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
    multibody_joints: &mut MultibodyJointSet,
) -> ContactRig {
    let fixture = object
        .pads
        .iter()
        .any(|p| p.mount == PadMount::World)
        .then(|| fixture(bodies, multibody_joints));
    let body = bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(pose(&object.pose))
            .can_sleep(false),
    );
    let shape = ColliderBuilder::new(object.shape.parry())
        .position(pose(&object.shape.local_pose()))
        .density(object.density);
    let shape = material(shape, 0.0, OBJECT_GROUP, PAD_GROUP).build();
    let collider = colliders.insert_with_parent(shape, body, bodies);
    let mut padded = vec![false; arms.len()];
    let pads = (object.pads.iter().enumerate())
        .map(|(i, pad)| {
            let h = pad.half_extents;
            let builder = ColliderBuilder::cuboid(h.x, h.y, h.z).density(0.0);
            let builder =
                material(builder, pad.friction, PAD_GROUP, OBJECT_GROUP).user_data(i as u128);
            match pad.mount {
                PadMount::Arm(k) => {
                    padded[k] = true;
                    let at = arms[k].ee_local * pad.pose;
                    let c = builder.position(pose(&at)).build();
                    colliders.insert_with_parent(c, arms[k].ee_body, bodies)
                }
                PadMount::World => {
                    let c = builder.position(pose(&pad.pose)).build();
                    let fixture = fixture.expect("a fixture for the world pads");
                    colliders.insert_with_parent(c, fixture, bodies)
                }
            }
        })
        .collect();
    ContactRig {
        object: object.clone(),
        body,
        collider,
        pads,
        ee_motion: vec![(Vector6::zeros(), Vector3::zeros()); arms.len()],
        padded,
    }
}

/// Friction `mu` combined by `Max` (the pair gets the pad's μ, the object's being 0), no
/// restitution, membership `of` seeing only `sees`.
fn material(builder: ColliderBuilder, mu: f64, of: Group, sees: Group) -> ColliderBuilder {
    builder
        .friction(mu)
        .friction_combine_rule(CoefficientCombineRule::Max)
        .restitution(0.0)
        .restitution_combine_rule(CoefficientCombineRule::Max)
        .collision_groups(InteractionGroups::new(of, sees, InteractionTestMode::And))
}

/// The world pads' body: a fixed body at W that is the root of a multibody (a massless-ish
/// link welded to it by a 0-DOF multibody joint), so that their contacts go through Rapier's
/// multibody ("generic") contact solver like the arm pads'. Rapier's rigid–rigid Coulomb
/// kernel solves each point's two tangential rows as a coupled 2 × 2 block and then clamps to
/// the cone: its sliding fixed point opposes `K⁻¹ v` instead of the slip velocity `v`, and a
/// box sliding on four points lost 10 % of its friction that way (μ = 0.3, θ = 24.7°: each
/// point on its cone, their tangential forces splayed ±26° across the slope).
fn fixture(bodies: &mut RigidBodySet, multibody_joints: &mut MultibodyJointSet) -> RigidBodyHandle {
    let root = bodies.insert(RigidBodyBuilder::fixed().can_sleep(false));
    let tiny = MassProperties::with_inertia_matrix(
        rapier3d_f64::math::Vector::ZERO,
        1e-3,
        rapier3d_f64::math::Matrix::IDENTITY * 1e-6,
    );
    let link = bodies.insert(
        RigidBodyBuilder::dynamic()
            .additional_mass_properties(tiny)
            .can_sleep(false),
    );
    let weld = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
        .contacts_enabled(false)
        .build();
    multibody_joints.insert(root, link, weld, true);
    root
}

/// Rapier's friction basis for a contact whose force on collider 1 is along `d = −n`:
/// `t_1 = orthonormal_vector(d)` (Pixar's branchless basis, `rapier::utils::OrthonormalBasis`),
/// `t_2 = d × t_1`.
fn tangents(d: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let sign = 1.0f64.copysign(d.z);
    let a = -1.0 / (sign + d.z);
    let b = d.x * d.y * a;
    let t1 = Vector3::new(b, sign + d.y * d.y * a, -d.y);
    (t1, d.cross(&t1))
}

impl ContactRig {
    /// The contact points of the last Rapier step of length `h` into `points` (pads in order,
    /// each pad's manifold points in Rapier's order; only points that pushed).
    pub fn read(
        &self,
        colliders: &ColliderSet,
        narrow_phase: &NarrowPhase,
        h: f64,
        points: &mut Vec<ContactPoint>,
    ) {
        points.clear();
        for (i, &pad) in self.pads.iter().enumerate() {
            let Some(pair) = narrow_phase.contact_pair(pad, self.collider) else {
                continue;
            };
            let object_first = pair.collider1 == self.collider;
            let x1 = na_pose(colliders[pair.collider1].position());
            let x2 = na_pose(colliders[pair.collider2].position());
            for m in pair.solver_manifolds() {
                let n = na_vec(m.data.normal);
                let (t1, t2) = tangents(&-n);
                for c in m.points.iter().filter(|c| c.data.impulse > 0.0) {
                    let ti = c.data.tangent_impulse;
                    // The tangential impulse on collider 1.
                    let t = (t1 * ti.x + t2 * ti.y) / h;
                    let p1 = x1.transform_point(&na_vec(c.local_p1).into());
                    let p2 = x2.transform_point(&na_vec(c.local_p2).into());
                    let (normal, tangential_force) = if object_first { (-n, t) } else { (n, -t) };
                    points.push(ContactPoint {
                        pad: i,
                        point: (p1.coords + p2.coords) * 0.5,
                        normal,
                        normal_force: c.data.impulse / h,
                        tangential_force,
                    });
                }
            }
        }
    }

    /// After a Rapier step of length `h`: the contact points, the pads' readings and their slip
    /// (the object's velocity relative to the pad at the pad's contact centre; the padded end
    /// effectors' motion in [`Self::ee_motion`]).
    pub fn step(
        &self,
        bodies: &RigidBodySet,
        colliders: &ColliderSet,
        narrow_phase: &NarrowPhase,
        h: f64,
        truth: &mut ContactTruth,
    ) {
        self.read(colliders, narrow_phase, h, &mut truth.points);
        let rb = &bodies[self.body];
        let com = na_vec(rb.center_of_mass());
        let twist = stack(&na_vec(rb.linvel()), &na_vec(rb.angvel()));
        truth.sum_pads(&self.object, &com);
        for (pad, r) in self.object.pads.iter().zip(truth.pads.iter_mut()) {
            let v = contact::point_velocity(&twist, &com, &r.centre);
            let v_pad = match pad.mount {
                PadMount::Arm(k) => {
                    let (t, origin) = &self.ee_motion[k];
                    contact::point_velocity(t, origin, &r.centre)
                }
                PadMount::World => Vector3::zeros(),
            };
            r.slide(&(v - v_pad), h);
        }
    }

    /// The object's pose and twist, and each arm's grasp wrench (end effectors at `ee`) into
    /// `h` (arms without a pad: zero).
    pub fn truth(
        &self,
        bodies: &RigidBodySet,
        ee: &[Isometry3<f64>],
        truth: &mut ContactTruth,
        h: &mut [Vector6<f64>],
    ) {
        let rb = &bodies[self.body];
        let com = na_vec(rb.center_of_mass());
        truth.pose = na_pose(rb.position());
        truth.twist = stack(&na_vec(rb.linvel()), &na_vec(rb.angvel()));
        truth.grasp_wrenches(&self.object, ee, &com, h);
    }

    /// The object body's mass properties as Rapier holds them (centre of mass in O, inertia
    /// about it in O's axes).
    pub fn body_mass(&self, bodies: &RigidBodySet) -> ObjectMass {
        let mp = &bodies[self.body].mass_properties().local_mprops;
        let r = na_rot(mp.principal_inertia_local_frame).to_rotation_matrix();
        let principal = Matrix3::from_diagonal(&na_vec(mp.principal_inertia()));
        let principal_inv = Matrix3::from_diagonal(&na_vec(mp.inv_principal_inertia));
        ObjectMass {
            mass: mp.mass(),
            com: na_vec(mp.local_com),
            inertia: r.matrix() * principal * r.matrix().transpose(),
            inertia_inv: r.matrix() * principal_inv * r.matrix().transpose(),
        }
    }
}
