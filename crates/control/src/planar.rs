//! The planar cell of the regulation experiments (thesis §6.4, design notes §4): two braked
//! 3R arms moving in the plane of the cell, and the planar reductions the laws use. The
//! geometry comes from `scenarios/cell.toml` only ([`PlanarCell::from_cell`]).
//!
//! Planar frame: the cell's (the thesis': origin 0, planar `x = +y_W`, planar `y = +z_W`,
//! normal `+x_W`); angles are counter-clockwise about the normal; the planar angle `ϑ_i` of an
//! end effector is that of the cell's end-effector axis ([`EeAxis`], the approach axis `z`),
//! kept continuous within ±π of a per-arm reference (the start's `ϑ_a ∓ ½ ϑ_r`: 0 for arm 1,
//! π for arm 2 at the compress-5mm start). Planar vectors and wrenches `[f_x, f_y, μ_z]` are
//! world-aligned (planar frame), moments about the EE origin.

use cooperative::planar::{
    EeAxis, PlanarCooperative, PlanarFrame, PlanarPose, planar_cooperative,
    planar_orientation_error, planar_poses_from_cooperative, unwrap_angle,
};
use nalgebra::{Isometry3, Matrix2, Matrix6xX, SMatrix, UnitQuaternion, Vector2, Vector3, Vector6};
use robot::planar::{Elbow, PlanarArm};
use robot::{
    Model, Workspace, all_terms, forward_kinematics, frame_drift, frame_jacobian, gravity,
    lock_joints,
};

use crate::error::ControlError;
use crate::grasp::{BlockPair, GraspMaps, Pair};

/// Standard gravity in W, m/s².
pub const GRAVITY_W: Vector3<f64> = Vector3::new(0.0, 0.0, -robot::model::STANDARD_GRAVITY);

/// One braked arm of the planar cell.
#[derive(Debug, Clone)]
pub struct PlanarArmModel {
    /// The 3-DOF braked model; its `gravity` is W's gravity in the arm's base frame.
    pub model: Model,
    /// Pose of the model's base in W.
    pub base: Isometry3<f64>,
    /// Index of the `ee` frame.
    pub ee: usize,
    /// Analytic inverse kinematics.
    pub ik: PlanarArm,
    /// Planar angles are reported within ±π of this.
    pub angle_reference: f64,
    /// Planar `x`, `y` and the normal, in the arm's base frame.
    axes: [Vector3<f64>; 3],
}

/// The two planar arms and the plane.
#[derive(Debug, Clone)]
pub struct PlanarCell {
    pub arms: [PlanarArmModel; 2],
    pub plane: PlanarFrame,
    /// The end-effector axis whose planar angle is `ϑ`.
    pub ee_axis: EeAxis,
    /// Gravity acceleration in W.
    pub gravity: Vector3<f64>,
}

/// Scratch buffers of [`PlanarCell::kinematics`].
#[derive(Debug, Clone)]
pub struct PlanarWorkspace {
    ws: [Workspace; 2],
    j: [Matrix6xX<f64>; 2],
}

/// Planar kinematics and gravity of both arms at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarKinematics {
    /// End-effector planar poses (continuous angles).
    pub pose: [PlanarPose; 2],
    /// End-effector orientations in W (to rotate sensor wrenches).
    pub rotation: [UnitQuaternion<f64>; 2],
    /// Planar Jacobians: rows `ẋ, ẏ, ϑ̇`.
    pub jacobian: BlockPair<3, 3>,
    /// Gravity torques `g_i(q_i)` of the cell's models.
    pub gravity: Pair<3>,
}

/// The arms' joint-space dynamics (2.50) at one state, from the controller's model: what the
/// model-based laws ([`crate::trajectory_tracking`]) need beside [`PlanarKinematics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarDynamics {
    /// `M̂_i(q_i)`, reflected motor inertias included.
    pub mass: BlockPair<3, 3>,
    /// `Ĉ_i(q_i, q̇_i) q̇_i` (the bias `b̂ = Ĉ q̇ + ĝ` less the gravity torques).
    pub coriolis: Pair<3>,
    /// Planar drift `J̇_i q̇_i`: rows `ẍ, ÿ, ϑ̈` of the end effector at `q̈_i = 0`.
    pub drift: Pair<3>,
}

impl PlanarDynamics {
    pub fn zeros() -> Self {
        Self {
            mass: [SMatrix::zeros(); 2],
            coriolis: [Vector3::zeros(); 2],
            drift: [Vector3::zeros(); 2],
        }
    }
}

/// Rates and accelerations of the desired cooperative variables (planar frame; both
/// [`PlanarCooperative`]s hold `d/dt` and `d²/dt²` of `p_a, ϑ_a, p_r, ϑ_r`). All zero for a
/// set point. A task follower gives the acceleration at the middle of the control period the
/// torques are held for (`crate`'s users: `scenario::planar::PlanarTasked`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceMotion {
    pub rate: PlanarCooperative,
    pub acceleration: PlanarCooperative,
}

impl ReferenceMotion {
    pub const AT_REST: Self = Self {
        rate: cooperative_zero(),
        acceleration: cooperative_zero(),
    };

    /// End-effector rates `[ẋ_i, ẏ_i, ϑ̇_i]`, `T⁻¹` of (2.37): `v_{1,2} = v_a ∓ ½ v_r`.
    pub fn ee_rates(&self) -> Pair<3> {
        ee_of(&self.rate)
    }

    /// End-effector accelerations, the same map (`T` is constant in the plane).
    pub fn ee_accelerations(&self) -> Pair<3> {
        ee_of(&self.acceleration)
    }
}

const fn cooperative_zero() -> PlanarCooperative {
    PlanarCooperative {
        p_a: Vector2::new(0.0, 0.0),
        theta_a: 0.0,
        p_r: Vector2::new(0.0, 0.0),
        theta_r: 0.0,
    }
}

fn ee_of(c: &PlanarCooperative) -> Pair<3> {
    crate::grasp::task_to_ee_twist(&[
        Vector3::new(c.p_a.x, c.p_a.y, c.theta_a),
        Vector3::new(c.p_r.x, c.p_r.y, c.theta_r),
    ])
}

/// Joint positions, velocities and accelerations of a desired motion (on-line inverse
/// kinematics and its first two derivatives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointMotion {
    pub q: Pair<3>,
    pub qd: Pair<3>,
    pub qdd: Pair<3>,
}

impl JointMotion {
    pub fn zeros() -> Self {
        Self {
            q: [Vector3::zeros(); 2],
            qd: [Vector3::zeros(); 2],
            qdd: [Vector3::zeros(); 2],
        }
    }
}

impl PlanarKinematics {
    fn zeros() -> Self {
        let pose = PlanarPose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        };
        Self {
            pose: [pose; 2],
            rotation: [UnitQuaternion::identity(); 2],
            jacobian: [SMatrix::identity(); 2],
            gravity: [Vector3::zeros(); 2],
        }
    }

    /// Planar cooperative variables (6.1).
    pub fn cooperative(&self) -> PlanarCooperative {
        planar_cooperative(&self.pose[0], &self.pose[1])
    }
}

impl PlanarCell {
    /// The planar cell of `cell` (`scenarios/cell.toml`): its full models and base poses, its
    /// braked joints, plane and end-effector axis; planar angles kept next to the start's. A
    /// cell without a planar set-up is an error naming its file.
    pub fn from_cell(cell: &cell::Cell) -> Result<Self, ControlError> {
        let [a1, a2] = crate::error::two_arms(&cell.arms)?;
        let planar = cell.planar().map_err(robot::RobotError::from)?;
        let t = &planar.start;
        Self::new(
            [&a1.model, &a2.model],
            [a1.base, a2.base],
            [a1.braked.as_slice(), a2.braked.as_slice()],
            [t.theta_a - 0.5 * t.theta_r, t.theta_a + 0.5 * t.theta_r],
            planar.plane,
            planar.ee_axis,
            [a1.ee_frame, a2.ee_frame],
        )
    }

    /// A planar cell from two full models, their base poses in W, the braked joints, the
    /// reference angles of the planar angles, the plane, the end-effector axis of `ϑ` and the
    /// end-effector frames (indices in the full models).
    pub fn new(
        full: [&Model; 2],
        bases: [Isometry3<f64>; 2],
        brakes: [&[(usize, f64)]; 2],
        angle_reference: [f64; 2],
        plane: PlanarFrame,
        ee_axis: EeAxis,
        ee_frames: [usize; 2],
    ) -> Result<Self, ControlError> {
        let mut arms = Vec::with_capacity(2);
        for i in 0..2 {
            let mut model = lock_joints(full[i], brakes[i])?;
            model.gravity = bases[i].rotation.inverse() * GRAVITY_W;
            let name = &full[i].frames[ee_frames[i]].name;
            let ee = model
                .frame_index(name)
                .ok_or_else(|| robot::RobotError::UnknownFrame(name.clone()))?;
            let ik = PlanarArm::new(&model, &bases[i], name, ee_axis, plane)?;
            let inv = bases[i].rotation.inverse();
            let axes = [
                inv * plane.x_axis(),
                inv * plane.y_axis(),
                inv * plane.normal(),
            ];
            arms.push(PlanarArmModel {
                model,
                base: bases[i],
                ee,
                ik,
                angle_reference: angle_reference[i],
                axes,
            });
        }
        let arms: [PlanarArmModel; 2] = arms.try_into().expect("two arms");
        Ok(Self {
            arms,
            plane,
            ee_axis,
            gravity: GRAVITY_W,
        })
    }

    /// The same cell with every link's mass and inertia (and the reflected motor inertias)
    /// scaled by `factor[i]`: an estimate of the dynamic parameters, for the imperfect
    /// arm-gravity compensation of (4.24) and the model-based laws' `M̂`, `Ĉ`.
    pub fn with_scaled_dynamics(&self, factor: &[f64]) -> Self {
        let mut out = self.clone();
        for (arm, f) in out.arms.iter_mut().zip(factor) {
            scale_dynamics(&mut arm.model, *f);
        }
        out
    }

    /// The same cell without joint friction (the model of a frictionless plant).
    pub fn without_friction(&self) -> Self {
        let mut out = self.clone();
        for arm in &mut out.arms {
            for j in &mut arm.model.joints {
                j.friction = robot::model::Friction::NONE;
            }
        }
        out
    }

    /// Scratch buffers for this cell.
    pub fn workspace(&self) -> PlanarWorkspace {
        PlanarWorkspace {
            ws: [
                Workspace::new(&self.arms[0].model),
                Workspace::new(&self.arms[1].model),
            ],
            j: [Matrix6xX::zeros(3), Matrix6xX::zeros(3)],
        }
    }

    /// A zeroed result buffer.
    pub fn kinematics_buffer(&self) -> PlanarKinematics {
        PlanarKinematics::zeros()
    }

    /// Poses, Jacobians and gravity torques at `q` (allocation-free).
    pub fn kinematics(&self, ws: &mut PlanarWorkspace, q: &Pair<3>, out: &mut PlanarKinematics) {
        for i in 0..2 {
            let arm = &self.arms[i];
            let qi = q[i].as_slice();
            forward_kinematics(&arm.model, &mut ws.ws[i], qi);
            frame_jacobian(&arm.model, &ws.ws[i], arm.ee, &mut ws.j[i]);
            let x = arm.base * ws.ws[i].frame_placements[arm.ee];
            let p = self.plane.project(&x.translation.vector);
            let theta = unwrap_angle(
                self.plane.angle_of(&(x.rotation * self.ee_axis.local())),
                arm.angle_reference,
            );
            out.pose[i] = PlanarPose {
                x: p.x,
                y: p.y,
                theta,
            };
            out.rotation[i] = x.rotation;
            let j = &ws.j[i];
            let [ax, ay, an] = &arm.axes;
            for k in 0..3 {
                let lin = j.fixed_view::<3, 1>(0, k);
                let ang = j.fixed_view::<3, 1>(3, k);
                out.jacobian[i][(0, k)] = ax.dot(&lin);
                out.jacobian[i][(1, k)] = ay.dot(&lin);
                out.jacobian[i][(2, k)] = an.dot(&ang);
            }
            let g = gravity(&arm.model, &mut ws.ws[i], qi);
            out.gravity[i] = Vector3::new(g[0], g[1], g[2]);
        }
    }

    /// The dynamics of both arms at `(q, q̇)` (allocation-free); `kin` is the
    /// [`Self::kinematics`] of the same `q` (its gravity torques are taken off the bias).
    pub fn dynamics(
        &self,
        ws: &mut PlanarWorkspace,
        q: &Pair<3>,
        qd: &Pair<3>,
        kin: &PlanarKinematics,
        out: &mut PlanarDynamics,
    ) {
        for i in 0..2 {
            let arm = &self.arms[i];
            let w = &mut ws.ws[i];
            all_terms(&arm.model, w, q[i].as_slice(), qd[i].as_slice());
            out.mass[i] = SMatrix::from_fn(|r, c| w.mass_matrix[(r, c)]);
            out.coriolis[i] = Vector3::new(w.tau[0], w.tau[1], w.tau[2]) - kin.gravity[i];
            let (lin, ang) = frame_drift(&arm.model, w, arm.ee);
            let [ax, ay, an] = &arm.axes;
            out.drift[i] = Vector3::new(ax.dot(&lin), ay.dot(&lin), an.dot(&ang));
        }
    }

    /// Joint friction of the model, eq. (6.4), at the joint velocities `qd` of each arm.
    pub fn friction(&self, qd: &Pair<3>) -> Pair<3> {
        [0, 1].map(|i| {
            let joints = &self.arms[i].model.joints;
            Vector3::from_fn(|k, _| joints[k].friction.torque(qd[i][k]))
        })
    }

    /// The joint motion of a desired motion of the cooperative variables: `q_d` by the
    /// analytic inverse kinematics of `x`, `q̇_d = J(q_d)⁻¹ ẋ_d`,
    /// `q̈_d = J(q_d)⁻¹ (ẍ_d − J̇(q_d) q̇_d)` per arm. `ws`, `kin` and `dynamics` are scratch.
    #[allow(clippy::too_many_arguments)]
    pub fn joint_motion(
        &self,
        x: &PlanarCooperative,
        motion: &ReferenceMotion,
        elbow: Elbow,
        ws: &mut PlanarWorkspace,
        kin: &mut PlanarKinematics,
        dynamics: &mut PlanarDynamics,
        out: &mut JointMotion,
    ) -> Result<(), ControlError> {
        out.q = self.inverse_kinematics(x, elbow)?;
        self.kinematics(ws, &out.q, kin);
        let (v, a) = (motion.ee_rates(), motion.ee_accelerations());
        for i in 0..2 {
            out.qd[i] = crate::regulation::solve_jacobian(i, &kin.jacobian[i], &out.q[i], &v[i])?;
        }
        self.dynamics(ws, &out.q, &out.qd, kin, dynamics);
        for i in 0..2 {
            let rhs = a[i] - dynamics.drift[i];
            out.qdd[i] = crate::regulation::solve_jacobian(i, &kin.jacobian[i], &out.q[i], &rhs)?;
        }
        Ok(())
    }

    /// A sensor wrench `[f; μ]` in the EE frame of `arm` as a planar wrench `[f_x, f_y, μ_z]`.
    pub fn planar_wrench(
        &self,
        kin: &PlanarKinematics,
        arm: usize,
        w: &Vector6<f64>,
    ) -> Vector3<f64> {
        let f = kin.rotation[arm] * w.fixed_rows::<3>(0).into_owned();
        let mu = kin.rotation[arm] * w.fixed_rows::<3>(3).into_owned();
        self.plane.wrench(&f, &mu)
    }

    /// The planar object-gravity wrench `g_e = [−m_e g; 0]` at `C` (it holds the weight up).
    pub fn object_gravity(&self, mass: f64) -> Vector3<f64> {
        let f = -self.gravity * mass;
        Vector3::new(f.dot(self.plane.x_axis()), f.dot(self.plane.y_axis()), 0.0)
    }

    /// Joint positions reaching the cooperative variables `c` (on-line analytic inverse
    /// kinematics of both arms, branch `elbow`).
    pub fn inverse_kinematics(
        &self,
        c: &PlanarCooperative,
        elbow: Elbow,
    ) -> Result<Pair<3>, ControlError> {
        let (p1, p2) = planar_poses_from_cooperative(c);
        let mut q = [Vector3::zeros(); 2];
        for (i, pose) in [p1, p2].iter().enumerate() {
            let s =
                self.arms[i]
                    .ik
                    .inverse(pose, elbow)
                    .map_err(|e| ControlError::Unreachable {
                        arm: i,
                        reason: e.to_string(),
                    })?;
            q[i] = Vector3::from(s);
        }
        Ok(q)
    }
}

fn rot(a: f64) -> Matrix2<f64> {
    let (s, c) = a.sin_cos();
    Matrix2::new(c, -s, s, c)
}

/// Where the object point `C` is, hence the grasp vectors `r_i` (from `C` to EE `i`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanarGrasp {
    /// `C` at the midpoint of the two EE frames, on line: `r_1 = −½ p_r`, `r_2 = ½ p_r`
    /// (design notes §4). Then `r_2 − r_1 = p_2 − p_1` at every instant, so `W h` is the exact
    /// resultant about `C` of any wrenches that balance a deformed object too.
    Midpoint,
    /// Virtual sticks fixed in the EE frames (thesis §2.1.2): `stick[i]` goes from EE `i` to
    /// `C` in the frame turned by the EE's planar angle, `r_i = −Rot(ϑ_i) stick_i`. On a
    /// deformed object the two tips part, and `W h` sums moments about two points.
    Sticks([Vector2<f64>; 2]),
}

impl PlanarGrasp {
    /// Sticks fixed in the EE frames with their tips at the midpoint of the EE frames of `kin`.
    pub fn sticks_to_midpoint(kin: &PlanarKinematics) -> Self {
        let c = (kin.pose[0].position() + kin.pose[1].position()) * 0.5;
        Self::Sticks([0, 1].map(|i| rot(-kin.pose[i].theta) * (c - kin.pose[i].position())))
    }

    /// Kinematics at the virtual sticks: `r_i = 0`.
    pub fn at_sticks() -> Self {
        Self::Sticks([Vector2::zeros(); 2])
    }

    /// `r_i` (from `C` to EE `i`, planar frame) at `kin`.
    pub fn vectors(&self, kin: &PlanarKinematics) -> [Vector2<f64>; 2] {
        match self {
            Self::Midpoint => {
                let half = (kin.pose[1].position() - kin.pose[0].position()) * 0.5;
                [-half, half]
            }
            Self::Sticks(stick) => [0, 1].map(|i| -(rot(kin.pose[i].theta) * stick[i])),
        }
    }

    /// Grasp maps at `kin`.
    pub fn maps(&self, kin: &PlanarKinematics) -> GraspMaps<3> {
        let [r1, r2] = self.vectors(kin);
        GraspMaps::planar(&r1, &r2)
    }
}

/// Planar task error (6.1)–(6.3): `e_a = [p_a,d − p_a; sin(ϑ̃_a/2)]`,
/// `e_r = [p_r,d − p_r; sin(ϑ̃_r/2)]`, `ϑ̃ = ϑ_d − ϑ`, `p_r` in the planar frame.
pub fn planar_task_error(actual: &PlanarCooperative, desired: &PlanarCooperative) -> Pair<3> {
    let e = |p_d: &Vector2<f64>, p: &Vector2<f64>, th_d: f64, th: f64| {
        let d = p_d - p;
        Vector3::new(d.x, d.y, planar_orientation_error(th, th_d))
    };
    [
        e(&desired.p_a, &actual.p_a, desired.theta_a, actual.theta_a),
        e(&desired.p_r, &actual.p_r, desired.theta_r, actual.theta_r),
    ]
}

/// Relative pose of EE 2 in the planar frame of EE 1: `[Rot(−ϑ_1)(p_2 − p_1); ϑ_2 − ϑ_1]`
/// (the closure constraint of a rigid object keeps it constant).
pub fn relative_in_frame1(kin: &PlanarKinematics) -> Vector3<f64> {
    let d = rot(-kin.pose[0].theta) * (kin.pose[1].position() - kin.pose[0].position());
    Vector3::new(d.x, d.y, kin.pose[1].theta - kin.pose[0].theta)
}

/// Scales a model's link masses, inertias and rotor inertias by `factor`: a controller's
/// estimate of the arm dynamics, (4.24) (the gravity and the inertia scale alike).
pub(crate) fn scale_dynamics(model: &mut robot::Model, factor: f64) {
    for j in &mut model.joints {
        j.body.mass *= factor;
        j.body.inertia *= factor;
        j.armature *= factor;
    }
}
