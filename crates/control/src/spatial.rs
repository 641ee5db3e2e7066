//! The spatial cell of the regulation laws on the whole arms (chapter 7's first open question:
//! the laws of ch. 4–5 beyond the plane): both arms with all their `N` revolute joints — six
//! for the SMART-3 S, the 7-axis arm's slide held by its brake at the cell's value; seven for a
//! Panda or an xArm7, redundant ([`crate::redundancy`]) — and what the laws of dimension
//! `M = 6` read at one configuration: end-effector poses, geometric Jacobians, gravity torques
//! (and for `N > 6` the mass matrices), the grasp maps of the virtual sticks. The geometry comes
//! from the cell file only ([`SpatialCell::from_cell`]).
//!
//! Frames and signs: everything is in W, world-aligned; twists and wrenches `[linear; angular]`,
//! moments about the end-effector origin; wrenches are those the end effectors exert on the
//! object (compression negative along the line from EE 1 to EE 2, as in [`crate::grasp`]).
//! In a planar configuration (joints 1, 4, 6 at the cell's braked values) the grasp maps and
//! the filter are block-diagonal between the planar components `[f_x, f_y, μ_z]` of
//! [`crate::planar`] and the out-of-plane ones, and the Jacobians block-triangular: the planar
//! joints move the end effector only in its plane, but the plane of motion lies 0.113 m off
//! joint 1's axis, so joint 1 moves it in the plane too. Hence the spatial laws restricted to
//! the plane give the planar laws' torques on joints 2, 3, 5 — which is the planar cell, its
//! joints 1, 4, 6 braked — while on the whole arms joints 1, 4, 6 get torques of their own
//! (`crates/control/tests/spatial.rs`).

use cooperative::absolute_pose::absolute_orientation;
use cooperative::orientation_error::quaternion_error_shortest;
use nalgebra::{Isometry3, SMatrix, SVector, UnitQuaternion, Vector3, Vector6};
use robot::model::JointKind;
use robot::{
    Model, Workspace, all_terms_at_placements, forward_kinematics_bodies, frame_jacobian, gravity,
    lock_joints, update_frame_placement,
};

use crate::error::ControlError;
use crate::grasp::{Arms, BlockArms, GraspMaps};
use crate::planar::GRAVITY_W;
use crate::regulation::{RegulationInputs, full_rank, resize, singular, solve_jacobian, square};

/// Newton's iterations of [`SpatialCell::inverse_kinematics`] at most.
pub const IK_ITERATIONS: usize = 50;
/// The pose error (m, rad) at which [`SpatialCell::inverse_kinematics`] has converged.
pub const IK_TOLERANCE: f64 = 1e-13;

/// One arm of the spatial cell: its revolute joints.
#[derive(Debug, Clone)]
pub struct SpatialArmModel {
    /// The model of the revolute joints (a slide locked); its `gravity` is W's gravity in the
    /// arm's base frame.
    pub model: Model,
    /// Pose of the model's base in W.
    pub base: Isometry3<f64>,
    /// Index of the `ee` frame.
    pub ee: usize,
}

/// The `K` arms of the cell (two by default) on all their revolute joints, `N` each (6 for the
/// thesis' cell).
#[derive(Debug, Clone)]
pub struct SpatialCell<const N: usize = 6, const K: usize = 2> {
    pub arms: [SpatialArmModel; K],
    /// Gravity acceleration in W.
    pub gravity: Vector3<f64>,
    /// The full models' indices of each arm's `N` joints.
    pub joints: [[usize; N]; K],
    /// Where the joints of the planar gains sit among the `N` ([`Self::planar_joints`]).
    gain_joints: [Option<[usize; 3]>; K],
}

/// The joints of `model` a spatial cell keeps, in chain order: every joint but the prismatic
/// ones (the 7-axis arm's slide, held by its brake).
pub fn revolute_joints(model: &Model) -> impl Iterator<Item = usize> + '_ {
    (0..model.dof()).filter(|&j| model.joints[j].kind != JointKind::Prismatic)
}

/// Scratch buffers of [`SpatialCell::kinematics`].
#[derive(Debug, Clone)]
pub struct SpatialWorkspace {
    ws: Vec<Workspace>,
}

/// Kinematics and gravity of the `K` arms at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialKinematics<const N: usize = 6, const K: usize = 2> {
    /// End-effector poses in W.
    pub pose: [Isometry3<f64>; K],
    /// Geometric Jacobians (6×N) of the end-effector frames, world-aligned, linear rows first.
    pub jacobian: BlockArms<6, N, K>,
    /// Gravity torques `g_i(q_i)` of the cell's models.
    pub gravity: Arms<N, K>,
    /// Joint-space mass matrices `M_i(q_i)` (rotor inertias included) for redundant arms
    /// (`N > 6`), which their laws need; `None` for six joints.
    pub mass: Option<BlockArms<N, N, K>>,
}

impl<const N: usize, const K: usize> SpatialKinematics<N, K> {
    pub fn zeros() -> Self {
        Self {
            pose: [Isometry3::identity(); K],
            jacobian: [SMatrix::identity(); K],
            gravity: [SVector::zeros(); K],
            mass: None,
        }
    }
}

impl<const N: usize, const K: usize> SpatialCell<N, K> {
    /// The spatial cell of `cell`: its full models and base poses, with the braked prismatic
    /// joints (the 7-axis arm's slide) held at their braked values and every revolute joint
    /// free. The cell must have `K` arms.
    pub fn from_cell(cell: &cell::Cell) -> Result<Self, ControlError> {
        let arms: &[cell::ArmSetup; K] =
            cell.arms
                .as_slice()
                .try_into()
                .map_err(|_| ControlError::ArmCount {
                    arms: cell.arms.len(),
                })?;
        Self::new(
            arms.each_ref().map(|a| &a.model),
            arms.each_ref().map(|a| a.base),
            arms.each_ref().map(|a| a.braked.as_slice()),
            arms.each_ref().map(|a| a.ee_frame),
        )?
        .with_gain_joints(arms.each_ref().map(|a| a.gain_joints))
    }

    /// The cell with the joints of the planar gains of each arm that names them (`gain`:
    /// indices in the full models, three revolute joints each) in place of those its brakes
    /// leave free.
    pub fn with_gain_joints(mut self, gain: [Option<[usize; 3]>; K]) -> Result<Self, ControlError> {
        for (k, g) in gain.iter().enumerate() {
            if let Some(g) = g {
                let at = |j: usize| self.joints[k].iter().position(|&s| s == j);
                self.gain_joints[k] = match g.map(at) {
                    [Some(a), Some(b), Some(c)] => Some([a, b, c]),
                    _ => return Err(ControlError::NoGainJoints { arm: k + 1 }),
                };
            }
        }
        Ok(self)
    }

    /// A spatial cell from `K` full models, their base poses in W, the braked joints (of which
    /// the prismatic ones are held) and the end-effector frames (indices in the full models).
    /// Each arm must be left with `N` joints, six or more.
    pub fn new(
        full: [&Model; K],
        bases: [Isometry3<f64>; K],
        brakes: [&[(usize, f64)]; K],
        ee_frames: [usize; K],
    ) -> Result<Self, ControlError> {
        let mut arms = Vec::with_capacity(K);
        let mut joints = [[0; N]; K];
        let mut gain_joints = [None; K];
        for i in 0..K {
            let kept: Vec<usize> = revolute_joints(full[i]).collect();
            let free: Vec<usize> = (0..kept.len())
                .filter(|&s| brakes[i].iter().all(|b| b.0 != kept[s]))
                .collect();
            let dofs = |got: usize| ControlError::DimensionMismatch {
                arm: i,
                expected: N,
                got,
            };
            joints[i] = kept.clone().try_into().map_err(|_| dofs(kept.len()))?;
            gain_joints[i] = free.try_into().ok();
            let slides: Vec<(usize, f64)> = brakes[i]
                .iter()
                .copied()
                .filter(|&(j, _)| {
                    full[i]
                        .joints
                        .get(j)
                        .is_some_and(|joint| joint.kind == JointKind::Prismatic)
                })
                .collect();
            let mut model = lock_joints(full[i], &slides)?;
            if model.dof() != N || N < 6 {
                return Err(dofs(model.dof()));
            }
            model.gravity = bases[i].rotation.inverse() * GRAVITY_W;
            let name = &full[i].frames[ee_frames[i]].name;
            let ee = model
                .frame_index(name)
                .ok_or_else(|| robot::RobotError::UnknownFrame(name.clone()))?;
            arms.push(SpatialArmModel {
                model,
                base: bases[i],
                ee,
            });
        }
        Ok(Self {
            arms: arms.try_into().expect("K arms"),
            gravity: GRAVITY_W,
            joints,
            gain_joints,
        })
    }

    /// The same cell with each arm's link masses, inertias and rotor inertias scaled by
    /// `factor` (a controller's model of the dynamics, (4.24); as
    /// [`crate::PlanarCell::with_scaled_dynamics`]).
    pub fn with_scaled_dynamics(&self, factor: &[f64]) -> Self {
        let mut out = self.clone();
        for (arm, f) in out.arms.iter_mut().zip(factor) {
            crate::planar::scale_dynamics(&mut arm.model, *f);
        }
        out
    }

    /// The `N` joints of each arm out of the full models' joint positions `q_full`.
    pub fn from_full(&self, q_full: &[Vec<f64>]) -> Arms<N, K> {
        std::array::from_fn(|i| SVector::<f64, N>::from_fn(|s, _| q_full[i][self.joints[i][s]]))
    }

    /// Where each arm's joints of the planar gains sit among its `N`: the planar cell's free
    /// joints (the SMART-3 S' 2, 3, 5: not braked in the planar set-up), or the cell's
    /// `gain_joints` ([`Self::with_gain_joints`]); an error for an arm with neither.
    pub fn planar_joints(&self) -> Result<[[usize; 3]; K], ControlError> {
        let mut out = [[0; 3]; K];
        for (k, g) in self.gain_joints.iter().enumerate() {
            out[k] = g.ok_or(ControlError::NoGainJoints { arm: k + 1 })?;
        }
        Ok(out)
    }

    /// `q` with the planar joints set to `q_planar` (joints 2, 3, 5 of the planar cell).
    pub fn with_planar(
        &self,
        q: &Arms<N, K>,
        q_planar: &Arms<3, K>,
    ) -> Result<Arms<N, K>, ControlError> {
        let mut out = *q;
        for (i, maps) in self.planar_joints()?.iter().enumerate() {
            for (p, &s) in maps.iter().enumerate() {
                out[i][s] = q_planar[i][p];
            }
        }
        Ok(out)
    }

    /// Scratch buffers for this cell.
    pub fn workspace(&self) -> SpatialWorkspace {
        SpatialWorkspace {
            ws: self.arms.iter().map(|a| Workspace::new(&a.model)).collect(),
        }
    }

    /// Poses, Jacobians and gravity torques (and for `N > 6` the mass matrices) at `q`
    /// (allocation-free). The body placements are computed once per arm: the end-effector
    /// frame alone is placed on them (no other frame is read), and `M(q)` is the CRBA's on
    /// them ([`all_terms_at_placements`], whose bias at rest is not read: `g(q)` is RNEA's).
    pub fn kinematics(
        &self,
        ws: &mut SpatialWorkspace,
        q: &Arms<N, K>,
        out: &mut SpatialKinematics<N, K>,
    ) {
        let mut mass = [SMatrix::<f64, N, N>::zeros(); K];
        for i in 0..K {
            let arm = &self.arms[i];
            let qi = q[i].as_slice();
            let w = &mut ws.ws[i];
            forward_kinematics_bodies(&arm.model, w, qi);
            out.pose[i] = arm.base * update_frame_placement(&arm.model, w, arm.ee);
            let j = &mut out.jacobian[i];
            frame_jacobian(&arm.model, w, arm.ee, j);
            let r = arm.base.rotation.to_rotation_matrix();
            for k in 0..N {
                let lin = r * j.fixed_view::<3, 1>(0, k);
                let ang = r * j.fixed_view::<3, 1>(3, k);
                j.fixed_view_mut::<3, 1>(0, k).copy_from(&lin);
                j.fixed_view_mut::<3, 1>(3, k).copy_from(&ang);
            }
            let g = gravity(&arm.model, w, qi);
            out.gravity[i] = SVector::<f64, N>::from_column_slice(g.as_slice());
            if N > 6 {
                all_terms_at_placements(&arm.model, w, &[0.0; N]);
                mass[i] = SMatrix::from_fn(|r, c| w.mass_matrix[(r, c)]);
            }
        }
        out.mass = (N > 6).then_some(mass);
    }

    /// The joint positions that put the end effectors at `target` (W), by Newton's method on
    /// each arm's pose error ([`pose_error`]: `[p_d − p; θ u]`, `θ u` the rotation vector of
    /// `R_d Rᵀ`) started from `q0`, so that the branch of `q0` is kept (the configuration of a
    /// 6R arm is one of up to eight). For `N > 6` the self-motion is fixed by the posture
    /// `q_n`: each step is `J⁺ e + (I − J⁺J)(q_n − q)` (`J⁺ = Jᵀ(J Jᵀ)⁻¹`), and the answer is
    /// the configuration at the target whose self-motion part of `q_n − q` is zero — the same
    /// whichever path the targets took (`q_n` is ignored for six joints). Converged when the
    /// pose error and that self-motion part are below [`IK_TOLERANCE`] (m, rad); an error if
    /// not within [`IK_ITERATIONS`] or a Jacobian is singular on the way.
    pub fn inverse_kinematics(
        &self,
        ws: &mut SpatialWorkspace,
        target: &[Isometry3<f64>; K],
        q0: &Arms<N, K>,
        q_n: &Arms<N, K>,
    ) -> Result<Arms<N, K>, ControlError> {
        let mut q = *q0;
        let mut kin = SpatialKinematics::<N, K>::zeros();
        let mut last = f64::INFINITY;
        for _ in 0..IK_ITERATIONS {
            self.kinematics(ws, &q, &mut kin);
            let mut residual: f64 = 0.0;
            for i in 0..K {
                let e = pose_error(&kin.pose[i], &target[i]);
                let mut size = e.amax();
                // Six joints: no step once at the target (nor its singularity check).
                if N > 6 || size > IK_TOLERANCE {
                    let step = newton_step(i, &kin.jacobian[i], &q[i], &e, &q_n[i])?;
                    size = size.max(step.self_motion);
                    if size > IK_TOLERANCE {
                        q[i] += step.dq;
                    }
                }
                residual = residual.max(size);
            }
            if residual <= IK_TOLERANCE {
                return Ok(q);
            }
            last = residual;
        }
        Err(ControlError::NoConvergence {
            iterations: IK_ITERATIONS,
            residual: last,
        })
    }
}

/// A step of [`SpatialCell::inverse_kinematics`] and the size of its self-motion part.
struct NewtonStep<const N: usize> {
    dq: SVector<f64, N>,
    self_motion: f64,
}

/// `J⁻¹ e` for a square `J`; for a redundant one `J⁺ e + (I − J⁺J)(q_n − q)`, the
/// minimum-norm step and the self-motion toward the posture `q_n`. Refused where `σ_min(J)` is
/// below [`crate::regulation::SINGULAR_TOLERANCE`].
fn newton_step<const N: usize>(
    arm: usize,
    j: &SMatrix<f64, 6, N>,
    q: &SVector<f64, N>,
    e: &Vector6<f64>,
    q_n: &SVector<f64, N>,
) -> Result<NewtonStep<N>, ControlError> {
    if N == 6 {
        let dq = solve_jacobian(arm, &square(j), &resize(q), e)?;
        return Ok(NewtonStep {
            dq: resize(&dq),
            self_motion: 0.0,
        });
    }
    let sigma_min = full_rank(arm, q, j)?.sigma_min;
    let jjt = j * j.transpose();
    let pinv = |v: &Vector6<f64>| {
        crate::linalg::solve(&jjt, v)
            .map(|w| j.transpose() * w)
            .ok_or_else(|| singular(arm, q, sigma_min))
    };
    let z = q_n - q;
    let self_motion = z - pinv(&(j * z))?;
    Ok(NewtonStep {
        dq: pinv(e)? + self_motion,
        self_motion: self_motion.amax(),
    })
}

/// `[p_d − p; θ u]` with `θ u` the rotation vector of `R_d Rᵀ` (W): the twist that moves `x`
/// onto `x_d` to first order.
pub fn pose_error(x: &Isometry3<f64>, x_d: &Isometry3<f64>) -> Vector6<f64> {
    let dp = x_d.translation.vector - x.translation.vector;
    let dr = (x_d.rotation * x.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

/// Where the virtual sticks point, for `K` arms (two by default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sticks<const K: usize = 2> {
    /// At the centroid of the end-effector origins at every instant (for two arms their
    /// midpoint, `r_i = ∓½ p_r`: the planar regulators' default,
    /// [`crate::planar::PlanarGrasp::Midpoint`]).
    Midpoint,
    /// Fixed in the end-effector frames: their EE-frame vectors `s_i`, from EE `i` to `C`.
    Fixed([Vector3<f64>; K]),
}

/// The grasp of the spatial laws: the virtual sticks, and the grasp frames — the rotations
/// `S_i` that turn each end-effector frame into the object's orientation it implies
/// (`R̄_i = R_i S_i`, equal for all arms while the grasp is rigid).
///
/// ⚠ Why grasp frames: the absolute orientation (2.27), `R_a = R_1 Rot(k_r, ϑ_r/2)`, is
/// singular at `ϑ_r = π`, where the axis of the half rotation flips — and the cell's start has
/// the end effectors facing each other, `ϑ_r = π`. Referred to the grasp frames the relative
/// orientation at rest is `I`, far from the singularity, and the errors are unchanged where
/// both are defined (in the plane: `ϑ̄_i = ϑ_i + const`). For `K` arms facing a centre the
/// same holds for every pair, and the geodesic mean of the `R̄_i` is well defined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialGrasp<const K: usize = 2> {
    pub sticks: Sticks<K>,
    pub frames: [UnitQuaternion<f64>; K],
}

impl<const K: usize> SpatialGrasp<K> {
    /// Midpoint (centroid) sticks, and grasp frames at EE 1's orientation of `kin`
    /// (`S_1 = I`, `S_i = R_iᵀ R_1`).
    pub fn midpoint<const N: usize>(kin: &SpatialKinematics<N, K>) -> Self {
        Self {
            sticks: Sticks::Midpoint,
            frames: std::array::from_fn(|i| match i {
                0 => UnitQuaternion::identity(),
                _ => kin.pose[i].rotation.inverse() * kin.pose[0].rotation,
            }),
        }
    }

    /// Sticks fixed in the EE frames with their tips at the centroid of the EE origins of
    /// `kin`, and the grasp frames of [`Self::midpoint`].
    pub fn sticks_to_midpoint<const N: usize>(kin: &SpatialKinematics<N, K>) -> Self {
        let c = centroid(&kin.pose);
        Self {
            sticks: Sticks::Fixed(std::array::from_fn(|i| {
                kin.pose[i].rotation.inverse() * (c - kin.pose[i].translation.vector)
            })),
            ..Self::midpoint(kin)
        }
    }

    /// `r_i`, from `C` to EE `i` (W), at `kin`.
    pub fn vectors<const N: usize>(&self, kin: &SpatialKinematics<N, K>) -> [Vector3<f64>; K] {
        match &self.sticks {
            Sticks::Midpoint if K == 2 => {
                let half = (kin.pose[1].translation.vector - kin.pose[0].translation.vector) * 0.5;
                std::array::from_fn(|i| if i == 0 { -half } else { half })
            }
            Sticks::Midpoint => {
                let c = centroid(&kin.pose);
                std::array::from_fn(|i| kin.pose[i].translation.vector - c)
            }
            Sticks::Fixed(s) => std::array::from_fn(|i| -(kin.pose[i].rotation * s[i])),
        }
    }

    /// Grasp maps at `kin`, eqs. (2.9)–(2.15).
    pub fn maps<const N: usize>(&self, kin: &SpatialKinematics<N, K>) -> GraspMaps<6, K> {
        GraspMaps::of_vectors(&self.vectors(kin))
    }
}

/// The centroid of the origins of `x` (W): for two, their midpoint `½ (p_1 + p_2)`.
fn centroid<const K: usize>(x: &[Isometry3<f64>; K]) -> Vector3<f64> {
    let mut sum = x[0].translation.vector;
    for x in &x[1..] {
        sum += x.translation.vector;
    }
    sum / K as f64
}

/// What a regulation law of dimension 6 reads at `(q, q̇)` with measured wrenches `wrench`
/// (W, about the EE origins): the kinematics `kin` of `q`, the grasp `grasp`, and the
/// controller's object-mass estimate `object_mass` (`ĝ_e = [−m̂_e g; 0]` at `C`: it holds the
/// weight up, as [`crate::planar::PlanarCell::object_gravity`]).
pub fn regulation_inputs<const N: usize, const K: usize>(
    kin: &SpatialKinematics<N, K>,
    q: &Arms<N, K>,
    qd: &Arms<N, K>,
    grasp: &SpatialGrasp<K>,
    object_mass: f64,
    gravity: &Vector3<f64>,
    wrench: &Arms<6, K>,
) -> RegulationInputs<6, N, K> {
    let weight = -gravity * object_mass;
    RegulationInputs {
        q: *q,
        qd: *qd,
        jacobian: kin.jacobian,
        gravity: kin.gravity,
        mass: kin.mass,
        grasp: grasp.maps(kin),
        object_gravity: SMatrix::<f64, 6, 1>::new(weight.x, weight.y, weight.z, 0.0, 0.0, 0.0),
        wrench: *wrench,
    }
}

/// The cooperative variables of the spatial laws, from the end-effector positions and the
/// grasp frames' orientations `R̄_i` ([`SpatialGrasp`]): the absolute pose `{p_a, R̄_a}`
/// (2.26)–(2.27), and each arm's relative variables to arm 1, the relative position
/// `p_r,k = p_k − p_1` in W (as the planar laws' (6.2); (5.14) writes the desired one in frame
/// 1, which rotates it with EE 1) and the relative orientation `R̄_r,k¹ = R̄_1ᵀ R̄_k` (2.30).
/// For `K > 2` arms `p_a` is the centroid and `R̄_a` the geodesic mean of the `R̄_i`
/// ([`cooperative::n_arms::mean_orientation`]); entry 1 of the relative variables, arm 1's to
/// itself, is `0` and `I`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialCooperative<const K: usize = 2> {
    pub p_a: Vector3<f64>,
    pub r_a: UnitQuaternion<f64>,
    pub p_r: [Vector3<f64>; K],
    pub r_r: [UnitQuaternion<f64>; K],
    /// `R̄_1`, which maps the relative orientation errors to W.
    pub r_1: UnitQuaternion<f64>,
}

impl<const K: usize> SpatialCooperative<K> {
    /// The cooperative variables of the end-effector poses `x` (W) held with `grasp`.
    pub fn of(x: &[Isometry3<f64>; K], grasp: &SpatialGrasp<K>) -> Self {
        let r: [UnitQuaternion<f64>; K] = std::array::from_fn(|i| x[i].rotation * grasp.frames[i]);
        let p = |i: usize| x[i].translation.vector;
        let (p_a, r_a) = if K == 2 {
            ((p(0) + p(1)) * 0.5, absolute_orientation(&r[0], &r[1]))
        } else {
            (centroid(x), cooperative::n_arms::mean_orientation(&r))
        };
        Self {
            p_a,
            r_a,
            p_r: std::array::from_fn(|i| p(i) - p(0)),
            r_r: std::array::from_fn(|i| r[0].inverse() * r[i]),
            r_1: r[0],
        }
    }
}

/// The task error of the operational-space laws, (5.12)–(5.15) with ⚠ the corrected sign:
/// `e_a = [p_a,d − p_a; ε̃(R̄_a, R̄_a,d)]`, `e_r,k = [p_r,k,d − p_r,k; R̄_1 ε̃(R̄_r,k¹, R̄_r,k,d¹)]`
/// (W; the quaternion errors the short way round), as `[e_a, e_r,2, …, e_r,K]`. About the
/// normal of a planar motion it is the planar error (6.1)–(6.3): `ε̃ = sin(ϑ̃/2)`.
pub fn spatial_task_error<const K: usize>(
    actual: &SpatialCooperative<K>,
    desired: &SpatialCooperative<K>,
) -> Arms<6, K> {
    let six = |p: Vector3<f64>, o: Vector3<f64>| Vector6::new(p.x, p.y, p.z, o.x, o.y, o.z);
    std::array::from_fn(|k| match k {
        0 => six(
            desired.p_a - actual.p_a,
            quaternion_error_shortest(&actual.r_a, &desired.r_a),
        ),
        _ => six(
            desired.p_r[k] - actual.p_r[k],
            actual.r_1 * quaternion_error_shortest(&actual.r_r[k], &desired.r_r[k]),
        ),
    })
}
