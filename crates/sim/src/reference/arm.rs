//! One arm of the reference plant: its state and the terms of (2.50) at that state, in
//! fixed-capacity buffers of [`MAX_DOF`] joints (the first `n` used) so that a step allocates
//! nothing. Entries beyond `n` of the joint vectors and Jacobian columns stay zero.

use nalgebra::{DVector, Isometry3, Matrix3, SMatrix, SVector, Vector3, Vector6};
use robot::{
    Model, Workspace, all_terms, all_terms_at_placements, forward_kinematics_bodies, frame_drift,
    frame_jacobian, update_frame_placement,
};

use super::dense;
use crate::config::ArmPlant;
use crate::error::PlantError;
use crate::object::stack;

/// Most free joints of one arm (the SMART-3 S on its slide has seven).
pub const MAX_DOF: usize = 7;
pub(crate) type JointVector = SVector<f64, MAX_DOF>;
pub(crate) type JointMatrix = SMatrix<f64, MAX_DOF, MAX_DOF>;
/// A 6 × [`MAX_DOF`] Jacobian, W-aligned, linear rows first.
pub(crate) type Jacobian = SMatrix<f64, 6, MAX_DOF>;
/// A Jacobian block transposed: `MAX_DOF × 6`, column-major (a column per closure row).
pub(crate) type JacobianT = SMatrix<f64, MAX_DOF, 6>;

pub(crate) struct Arm {
    /// The model with W's gravity in its base frame (and, with a rigid object, its mass).
    pub model: Model,
    pub ws: Workspace,
    pub base: Isometry3<f64>,
    pub ee: usize,
    /// Free joints.
    pub n: usize,
    pub q: JointVector,
    pub qd: JointVector,
    /// End-effector pose (W) at `q`, valid when the placements are current; its Jacobian (W,
    /// zero columns beyond `n`), valid when `kinematics_current`.
    pub x: Isometry3<f64>,
    pub jac: Jacobian,
    pub kinematics_current: bool,
    /// The body placements in `ws` are those of `q` (a [`Arm::pose`] since `q` last moved).
    placements_current: bool,
    /// End-effector drift acceleration `J̇ q̇` (W) at the state of the last [`Arm::terms`].
    pub drift: Vector6<f64>,
    /// Cholesky factor `L` of `M` (lower triangle of the leading `n × n` block) at the state
    /// of the last [`Arm::terms`].
    factor: JointMatrix,
    /// `M` was not positive definite (a state gone bad): solves yield NaN and the run
    /// reports the divergence.
    singular: bool,
    /// `τ − b − τ_f` at the state of the last [`Arm::terms`].
    pub rhs: JointVector,
    /// The base's rotation (W), as a matrix for the Jacobian's columns; `None` when the base
    /// is not rotated (arm 1's is W).
    base_rotation: Option<Matrix3<f64>>,
}

impl Arm {
    pub fn new(config: &ArmPlant, gravity: &Vector3<f64>) -> Result<Self, PlantError> {
        let n = config.model.dof();
        if n > MAX_DOF {
            return Err(PlantError::TooManyJoints {
                arm: config.name.clone(),
                dofs: n,
                max: MAX_DOF,
            });
        }
        let mut model = config.model.clone();
        model.gravity = config.base.rotation.inverse() * gravity;
        let mut q = JointVector::zeros();
        q.rows_mut(0, n).copy_from(&config.q0);
        let mut arm = Self {
            ws: Workspace::new(&model),
            base_rotation: (config.base.rotation != nalgebra::UnitQuaternion::identity())
                .then(|| *config.base.rotation.to_rotation_matrix().matrix()),
            model,
            base: config.base,
            ee: config.ee_frame,
            n,
            q,
            qd: JointVector::zeros(),
            x: Isometry3::identity(),
            jac: Jacobian::zeros(),
            kinematics_current: false,
            placements_current: false,
            drift: Vector6::zeros(),
            factor: JointMatrix::identity(),
            singular: false,
            rhs: JointVector::zeros(),
        };
        arm.kinematics();
        Ok(arm)
    }

    /// A model change (a payload merged in): fresh scratch buffers.
    pub fn model_changed(&mut self) {
        self.ws = Workspace::new(&self.model);
        self.placements_current = false;
        self.kinematics();
    }

    #[inline]
    pub fn placements_current(&self) -> bool {
        self.placements_current
    }

    #[inline]
    pub fn q(&self) -> &[f64] {
        &self.q.as_slice()[..self.n]
    }

    #[inline]
    pub fn qd(&self) -> &[f64] {
        &self.qd.as_slice()[..self.n]
    }

    /// Forward kinematics only: the end-effector pose at `q` (the Jacobian is left stale).
    pub fn pose(&mut self) -> Isometry3<f64> {
        let n = self.n;
        forward_kinematics_bodies(&self.model, &mut self.ws, &self.q.as_slice()[..n]);
        self.x = self.base * update_frame_placement(&self.model, &mut self.ws, self.ee);
        self.kinematics_current = false;
        self.placements_current = true;
        self.x
    }

    /// The Jacobian (W) from the placements of the last [`Arm::pose`] or [`Arm::terms`].
    pub fn jacobian(&mut self) {
        frame_jacobian(&self.model, &self.ws, self.ee, &mut self.jac);
        if let Some(r) = &self.base_rotation {
            let lin = r * self.jac.fixed_rows::<3>(0);
            let ang = r * self.jac.fixed_rows::<3>(3);
            self.jac.fixed_rows_mut::<3>(0).copy_from(&lin);
            self.jac.fixed_rows_mut::<3>(3).copy_from(&ang);
        }
        self.kinematics_current = true;
    }

    /// Pose and Jacobian at `q`.
    pub fn kinematics(&mut self) -> Isometry3<f64> {
        self.pose();
        self.jacobian();
        self.x
    }

    /// End-effector twist `[ṗ; ω]` (W) from the current Jacobian.
    #[inline]
    pub fn twist(&self) -> Vector6<f64> {
        self.jac * self.qd
    }

    /// Every term of (2.50) at the current state in one pass ([`robot::all_terms`]): pose,
    /// Jacobian (kept when current: the projection leaves them at `q`), drift, the factor of
    /// `M` and `τ − b − τ_f` for applied torques `tau`.
    pub fn terms(&mut self, tau: &DVector<f64>, friction: bool) {
        let n = self.n;
        let qd = &self.qd.as_slice()[..n];
        if self.placements_current {
            all_terms_at_placements(&self.model, &mut self.ws, qd);
        } else {
            all_terms(&self.model, &mut self.ws, &self.q.as_slice()[..n], qd);
            self.placements_current = true;
        }
        if !self.kinematics_current {
            self.x = self.base * update_frame_placement(&self.model, &mut self.ws, self.ee);
            self.jacobian();
        }
        let (lin, ang) = frame_drift(&self.model, &self.ws, self.ee);
        let r = self.base.rotation;
        self.drift = stack(&(r * lin), &(r * ang));
        // The lower triangle, column by column (contiguous slices: the factorisation reads no
        // more).
        let m = self.ws.mass_matrix.as_slice();
        let factor = self.factor.as_mut_slice();
        for j in 0..n {
            factor[j * MAX_DOF + j..j * MAX_DOF + n].copy_from_slice(&m[j * n + j..(j + 1) * n]);
        }
        self.singular = !dense::cholesky(&mut self.factor, n);
        let joints = &self.model.joints[..n];
        let (rhs, qd) = (&mut self.rhs.as_mut_slice()[..n], &self.qd.as_slice()[..n]);
        for ((((r, joint), t), b), v) in rhs
            .iter_mut()
            .zip(joints)
            .zip(&tau.as_slice()[..n])
            .zip(&self.ws.tau.as_slice()[..n])
            .zip(qd)
        {
            let f = if friction {
                joint.friction.torque(*v)
            } else {
                0.0
            };
            *r = t - b - f;
        }
    }

    /// `b ← M⁻¹ b` with the factor of the last [`Arm::terms`] (NaN without one).
    #[inline]
    pub fn solve(&self, b: &mut JointVector) {
        if self.singular {
            b.fill(f64::NAN);
        } else {
            dense::solve(&self.factor, self.n, b.as_mut_slice());
        }
    }

    /// `b ← L⁻¹ b`, `M = L Lᵀ`, on the first `n` entries of `b`.
    #[inline]
    pub fn forward(&self, b: &mut [f64]) {
        if self.singular {
            b.fill(f64::NAN);
        } else {
            dense::forward(&self.factor, self.n, b);
        }
    }

    /// `b ← L⁻ᵀ b`.
    #[inline]
    pub fn backward(&self, b: &mut JointVector) {
        if self.singular {
            b.fill(f64::NAN);
        } else {
            dense::backward(&self.factor, self.n, b.as_mut_slice());
        }
    }

    /// One semi-implicit Euler step: `q̇ += dt q̈`, then `q += dt q̇`.
    #[inline]
    pub fn integrate(&mut self, qdd: &JointVector, dt: f64) {
        self.qd.axpy(dt, qdd, 1.0);
        self.q.axpy(dt, &self.qd, 1.0);
        self.moved();
    }

    /// `q` or `q̇` changed: the kinematics and placements are stale.
    #[inline]
    pub fn moved(&mut self) {
        self.kinematics_current = false;
        self.placements_current = false;
    }

    pub fn is_finite(&self) -> bool {
        self.q.iter().all(|v| v.is_finite()) && self.qd.iter().all(|v| v.is_finite())
    }
}
