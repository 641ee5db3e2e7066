//! The reference plant's contact grasp: the object a free rigid body, its contacts with the pads
//! found by parry3d's contact manifolds, and a compliant contact law at every manifold point.
//!
//! Exact: the geometry (parry's manifolds: a face on a face gives the corners of their overlap,
//! with the penetration of each), the object's rigid-body dynamics (Newton–Euler about its
//! centre of mass with its inertia from the shape), and Coulomb's law as a bound: no contact
//! point's friction force ever exceeds `μ f_n`.
//! A model: the non-penetration, a spring–damper on each point's penetration
//! `f_n = max(0, k_n δ + d_n δ̇)` (so a face contact's stiffness is `k_n` times its number of
//! points); and the stick, a tangential spring–damper from the point where the contact stuck
//! (elasto-plastic: `f_t = −k_t z − d_t ż`, `ż` the tangential slip velocity; when
//! `k_t ‖z‖` would exceed `μ f_n` the stick point is dragged along, `‖k_t z‖ = μ f_n`, and the
//! point slides at the cone). Under a constant load inside the cone the spring holds a constant
//! `z`: the object does not creep (a velocity-regularised law would). The stick state `z` rides
//! in parry's tracked contact data (pad frame), matched from step to step by feature ids.
//!
//! Integration, multirate: within each physics step of `dt` the object takes `law.substeps`
//! substeps of its own (semi-implicit Euler, rotation by the exponential map) against pads that
//! move with the end effectors' twists of the step's start; the arms then take the step
//! (`M q̈ = τ − b − Jᵀ h`) under the pads' wrench `h` averaged over the substeps. The object is
//! light and its contact modes stiff (a 1 kg, 0.1 m cube tips and twists on its four corner
//! points at ≈ 950 rad/s with the default law: `ω dt` = 0.95 at 1 ms, where the explicit step
//! rings into a limit cycle; 0.24 at four substeps); the arms are heavy beside it. Explicit in
//! the contact stiffness: keep `ω dt / substeps` well below 1. The pads' extrapolated motion
//! differs from the arms' by `O(dt² q̈)`; at rest it is exact, so a held object does not drift.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3, Vector6};
use parry3d_f64::query::{
    ContactManifold, ContactManifoldsWorkspace, DefaultQueryDispatcher, PersistentQueryDispatcher,
};
use parry3d_f64::shape::{Cuboid, SharedShape};

use crate::contact::{ContactObject, ContactPoint, ContactTruth, PadMount, point_velocity};
use crate::convert::{na_vec, pose, vec};

/// A point's stick state: the tangential spring's stretch `z`, in the pad's frame.
#[derive(Debug, Clone, Copy, Default)]
struct Stick {
    z: [f64; 3],
}

type Manifold = ContactManifold<(), Stick>;

/// Contacts closer than this are kept in the manifolds (they push only once they touch).
const PREDICTION: f64 = 1e-3;

struct PadContacts {
    shape: Cuboid,
    manifolds: Vec<Manifold>,
    workspace: Option<ContactManifoldsWorkspace>,
}

/// The object's rigid-body state: its frame O and the velocity of its centre of mass.
struct Body {
    pose: Isometry3<f64>,
    v: Vector3<f64>,
    omega: Vector3<f64>,
    mass: f64,
    /// Centre of mass in O; inertia about it in O's axes, and its inverse.
    com: Vector3<f64>,
    inertia: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
}

impl Body {
    fn com_w(&self) -> Vector3<f64> {
        self.pose.transform_point(&self.com.into()).coords
    }

    fn twist(&self) -> Vector6<f64> {
        let (v, w) = (self.v, self.omega);
        Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
    }
}

/// The contact grasp of the reference plant. A step allocates (parry's manifold updates):
/// the counting-allocator test covers the other objects only.
pub(super) struct ContactGrasp {
    object: ContactObject,
    shape: SharedShape,
    /// The parry shape's pose in O.
    shape_pose: Isometry3<f64>,
    pads: Vec<PadContacts>,
    body: Body,
    pub(super) truth: ContactTruth,
    /// Scratch: pad poses and twists (W; twist at the pad origin) of the current substep, the
    /// end effectors' poses there and one substep's grasp wrenches.
    pad_pose: Vec<Isometry3<f64>>,
    pad_twist: Vec<Vector6<f64>>,
    ee: Vec<Isometry3<f64>>,
    h: Vec<Vector6<f64>>,
}

impl ContactGrasp {
    pub(super) fn new(object: &ContactObject) -> Self {
        let mp = object.mass_properties();
        let pads = (object.pads.iter())
            .map(|p| PadContacts {
                shape: Cuboid::new(vec(&p.half_extents)),
                manifolds: Vec::new(),
                workspace: None,
            })
            .collect();
        Self {
            shape: object.shape.parry(),
            shape_pose: object.shape.local_pose(),
            pads,
            body: Body {
                pose: object.pose,
                v: Vector3::zeros(),
                omega: Vector3::zeros(),
                mass: mp.mass,
                com: mp.com,
                inertia: mp.inertia,
                inertia_inv: mp.inertia_inv,
            },
            truth: ContactTruth::at_rest(object),
            pad_pose: vec![Isometry3::identity(); object.pads.len()],
            pad_twist: vec![Vector6::zeros(); object.pads.len()],
            ee: Vec::new(),
            h: Vec::new(),
            object: object.clone(),
        }
    }

    /// One physics step of `dt` in `substeps` object substeps (module doc), the end effectors
    /// at `ee` moving with twists `ee_twist` (W, linear velocity at the end-effector origin);
    /// `h` gets each arm's grasp wrench averaged over the step (moment about its end-effector
    /// origin at the step's start).
    pub(super) fn step(
        &mut self,
        ee: &[Isometry3<f64>],
        ee_twist: &[Vector6<f64>],
        gravity: &Vector3<f64>,
        dt: f64,
        h: &mut [Vector6<f64>],
    ) {
        let n = self.object.law.substeps.max(1);
        let sub = dt / n as f64;
        let mut ee_now = std::mem::take(&mut self.ee);
        let mut h_sub = std::mem::take(&mut self.h);
        ee_now.clear();
        ee_now.extend_from_slice(ee);
        h_sub.resize(h.len(), Vector6::zeros());
        h.fill(Vector6::zeros());
        for j in 0..n {
            let tau = sub * j as f64;
            for ((x, x0), v) in ee_now.iter_mut().zip(ee).zip(ee_twist) {
                let lin = v.fixed_rows::<3>(0).into_owned();
                let ang = v.fixed_rows::<3>(3).into_owned();
                *x = Isometry3::from_parts(
                    Translation3::from(x0.translation.vector + lin * tau),
                    UnitQuaternion::from_scaled_axis(ang * tau) * x0.rotation,
                );
            }
            self.forces(&ee_now, ee_twist, sub, &mut h_sub);
            for ((h, hs), (x, x0)) in h.iter_mut().zip(&h_sub).zip(ee_now.iter().zip(ee)) {
                // The moment moved back to the end-effector origin of the step's start.
                let f = hs.fixed_rows::<3>(0).into_owned();
                let lever = x.translation.vector - x0.translation.vector;
                let m = hs.fixed_rows::<3>(3) + lever.cross(&f);
                *h += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z) / n as f64;
            }
            self.integrate(gravity, sub);
        }
        self.ee = ee_now;
        self.h = h_sub;
    }

    /// The contact forces at the current state (end effectors at `ee` with twists `ee_twist`),
    /// into the truth's points and pads; the stick states advance by `dt`. Then `h` holds each
    /// arm's grasp wrench (moment about its end-effector origin).
    fn forces(
        &mut self,
        ee: &[Isometry3<f64>],
        ee_twist: &[Vector6<f64>],
        dt: f64,
        h: &mut [Vector6<f64>],
    ) {
        let law = self.object.law;
        let com = self.body.com_w();
        let body_twist = self.body.twist();
        let shape_w = self.body.pose * self.shape_pose;
        self.truth.points.clear();
        for (i, pad) in self.pads.iter_mut().enumerate() {
            let spec = &self.object.pads[i];
            let (x, v) = match spec.mount {
                PadMount::Arm(k) => {
                    let x = ee[k] * spec.pose;
                    // The end-effector twist moved to the pad origin.
                    let t = ee_twist[k];
                    let v = point_velocity(&t, &ee[k].translation.vector, &x.translation.vector);
                    (x, Vector6::new(v.x, v.y, v.z, t[3], t[4], t[5]))
                }
                PadMount::World => (spec.pose, Vector6::zeros()),
            };
            self.pad_pose[i] = x;
            self.pad_twist[i] = v;
            let pos12 = pose(&(x.inverse() * shape_w));
            DefaultQueryDispatcher
                .contact_manifolds(
                    &pos12,
                    &pad.shape,
                    self.shape.as_ref(),
                    PREDICTION,
                    &mut pad.manifolds,
                    &mut pad.workspace,
                )
                .expect("parry has contact manifolds for cuboids against convex shapes");
            let rot = x.rotation;
            for m in &mut pad.manifolds {
                let normal = rot * na_vec(m.local_n1);
                for c in &mut m.points {
                    let delta = -c.dist;
                    if delta <= 0.0 {
                        c.data = Stick::default();
                        continue;
                    }
                    let p1 = x.transform_point(&na_vec(c.local_p1).into()).coords;
                    let p2 = shape_w.transform_point(&na_vec(c.local_p2).into()).coords;
                    let point = (p1 + p2) * 0.5;
                    let v_rel = point_velocity(&body_twist, &com, &point)
                        - point_velocity(&v, &x.translation.vector, &point);
                    let v_n = normal.dot(&v_rel);
                    let f_n = (law.normal_stiffness * delta - law.normal_damping * v_n).max(0.0);
                    let v_t = v_rel - normal * v_n;
                    let z_w = rot * Vector3::from(c.data.z);
                    let mut z = z_w - normal * normal.dot(&z_w) + v_t * dt;
                    let limit = spec.friction * f_n;
                    let spring = z * law.tangential_stiffness;
                    let f_t = if spring.norm() > limit {
                        // Sliding: the stick point follows, the spring at the cone.
                        z *= limit / spring.norm();
                        -z * law.tangential_stiffness
                    } else {
                        let f = -spring - v_t * law.tangential_damping;
                        let n = f.norm();
                        if n > limit { f * (limit / n) } else { f }
                    };
                    c.data.z = (rot.inverse() * z).into();
                    self.truth.points.push(ContactPoint {
                        pad: i,
                        point,
                        normal,
                        normal_force: f_n,
                        tangential_force: f_t,
                    });
                }
            }
        }
        self.truth.sum_pads(&self.object, &com);
        for (i, r) in self.truth.pads.iter_mut().enumerate() {
            let c = r.centre;
            let v_rel = point_velocity(&body_twist, &com, &c)
                - point_velocity(&self.pad_twist[i], &self.pad_pose[i].translation.vector, &c);
            r.slide(&v_rel, dt);
        }
        self.truth.grasp_wrenches(&self.object, ee, &com, h);
    }

    /// Advances the object by `dt` under the pads' wrenches of [`Self::forces`] and gravity.
    fn integrate(&mut self, gravity: &Vector3<f64>, dt: f64) {
        let b = &mut self.body;
        let (mut f, mut m) = (b.mass * gravity, Vector3::zeros());
        for r in &self.truth.pads {
            f += r.wrench.fixed_rows::<3>(0);
            m += r.wrench.fixed_rows::<3>(3);
        }
        let r = b.pose.rotation.to_rotation_matrix();
        let inertia_w = r * b.inertia * r.transpose();
        let inertia_inv_w = r * b.inertia_inv * r.transpose();
        b.v += f * (dt / b.mass);
        b.omega += inertia_inv_w * (m - b.omega.cross(&(inertia_w * b.omega))) * dt;
        let com = b.com_w() + b.v * dt;
        let rotation = UnitQuaternion::from_scaled_axis(b.omega * dt) * b.pose.rotation;
        let origin = com - rotation * b.com;
        b.pose = Isometry3::from_parts(Translation3::from(origin), rotation);
        self.truth.pose = b.pose;
        self.truth.twist = b.twist();
    }

    pub(super) fn is_finite(&self) -> bool {
        let b = &self.body;
        b.v.iter().chain(b.omega.iter()).all(|x| x.is_finite())
            && b.pose.translation.vector.iter().all(|x| x.is_finite())
    }
}
