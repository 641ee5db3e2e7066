//! Closed-loop inverse kinematics of the two-arm system in the cooperative task space, ch. 3
//! (spatial: 6 + 7 joints with the slide).
//!
//! `q̇ = J_t*(q) (v_t,d + K e_t) + (I − J_t* J_t) q̇₀` (3.1), (3.8): `J_t* = J* T⁻¹` with
//! `J* = blockdiag(J_1*, J_2*)` (3.6)–(3.7), so arm `i` solves `J_i q̇_i = v_i`,
//! `[v_1; v_2] = T⁻¹ (v_t,d + K e_t)`, and `J_t* J_t = blockdiag(J_i* J_i)`. Each `J_i*` is the
//! damped least-squares inverse (3.10) with λ from (3.11) driven by an on-line estimate of the
//! smallest singular value ([`crate::singular_values`]); the secondary task (3.9) ascends the
//! manipulability of the absolute position. Errors (3.3)–(3.4); relative references are given
//! in frame 1 and their rates mapped by (3.5). The joint references `q` are integrated with the
//! control period (Euler) and sent as `Position` commands to the axis loops
//! (`sim::Drives`, on the plant side).

use cooperative::absolute_pose::absolute_pose;
use cooperative::orientation_error::{absolute_error_clik, relative_error_clik};
use cooperative::relative_pose::{relative_pose, relative_twist_from_frame1};
use nalgebra::{DVector, Isometry3, Matrix6, Matrix6xX, Vector3, Vector6};
use ports::{CONTROL_PERIOD, Command, Measurement};
use robot::{Model, Workspace, forward_kinematics, frame_jacobian};

use crate::controller::{
    Controller, MAX_JOINTS, Telemetry, TelemetrySpace, check_arm, write_position,
};
use crate::damped_least_squares::{DampingSchedule, damped_least_squares};
use crate::error::ControlError;
use crate::gains::check_positive;
use crate::manipulability_gradient::{ManipulabilityWorkspace, absolute_position_manipulability};
use crate::regulation::SINGULAR_TOLERANCE;
use crate::singular_values::{SingularValueEstimator, two_smallest_exact};

/// One arm of the spatial cell: full model, base pose in W, end-effector frame.
#[derive(Debug, Clone)]
pub struct SpatialArm {
    pub model: Model,
    pub base: Isometry3<f64>,
    pub ee: usize,
}

impl SpatialArm {
    pub fn new(model: Model, base: Isometry3<f64>) -> Result<Self, ControlError> {
        let ee = model
            .frame_index("ee")
            .ok_or_else(|| robot::RobotError::UnknownFrame("ee".into()))?;
        Ok(Self { model, base, ee })
    }
}

/// The CLIK parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClikParams {
    /// `K = k I₁₂` (1/s).
    pub k: f64,
    /// `k_c` of (3.9); `None` disables the redundancy resolution (3.1).
    pub redundancy_gain: Option<f64>,
    /// (3.11); `None` uses the plain pseudo-inverse (fails at a singularity).
    pub damping: Option<DampingSchedule>,
    /// Integration step (the control period).
    pub period: f64,
}

impl ClikParams {
    /// Test 1: `K = 500 I`, `k_c = 10`, DLS with ε = λ_M = 0.1, 2 ms.
    pub const THESIS_TEST_1: Self = Self {
        k: 500.0,
        redundancy_gain: Some(10.0),
        damping: Some(DampingSchedule::THESIS),
        period: CONTROL_PERIOD,
    };
}

/// The desired cooperative motion: `{p_a,d, R_a,d}` and its twist (base frame), the relative
/// pose `{p_r,d¹, R_r,d¹}` in frame 1 and its rates `ṗ_r,d¹`, `ω_r,d¹` (frame 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClikReference {
    pub absolute: Isometry3<f64>,
    pub absolute_twist: Vector6<f64>,
    pub relative: Isometry3<f64>,
    pub relative_rate: Vector6<f64>,
}

impl ClikReference {
    /// A constant reference.
    pub fn fixed(absolute: Isometry3<f64>, relative: Isometry3<f64>) -> Self {
        Self {
            absolute,
            absolute_twist: Vector6::zeros(),
            relative,
            relative_rate: Vector6::zeros(),
        }
    }
}

/// The CLIK controller (also usable off line: [`Clik::step`]).
#[derive(Debug, Clone)]
pub struct Clik {
    arms: [SpatialArm; 2],
    params: ClikParams,
    /// Joint references (the integrated CLIK solution).
    q: [DVector<f64>; 2],
    qd: [DVector<f64>; 2],
    reference: ClikReference,
    ws: [Workspace; 2],
    j: [Matrix6xX<f64>; 2],
    jjt: [Matrix6<f64>; 2],
    estimator: [SingularValueEstimator; 2],
    lambda2: [f64; 2],
    grad: DVector<f64>,
    qd0: [DVector<f64>; 2],
    mws: ManipulabilityWorkspace,
    poses: [Isometry3<f64>; 2],
    telemetry: Telemetry,
}

impl Clik {
    /// Starts at `q0` with the reference set to the cooperative pose there.
    pub fn new(
        arms: [SpatialArm; 2],
        params: ClikParams,
        q0: [DVector<f64>; 2],
    ) -> Result<Self, ControlError> {
        check_positive("CLIK gain K", params.k)?;
        check_positive("CLIK period", params.period)?;
        if let Some(kc) = params.redundancy_gain {
            check_positive("k_c", kc)?;
        }
        let dofs = [arms[0].model.dof(), arms[1].model.dof()];
        for i in 0..2 {
            if q0[i].len() != dofs[i] || dofs[i] > MAX_JOINTS {
                return Err(ControlError::DimensionMismatch {
                    arm: i,
                    expected: dofs[i],
                    got: q0[i].len(),
                });
            }
        }
        let ws = [
            Workspace::new(&arms[0].model),
            Workspace::new(&arms[1].model),
        ];
        let mut s = Self {
            params,
            q: q0,
            qd: [DVector::zeros(dofs[0]), DVector::zeros(dofs[1])],
            reference: ClikReference::fixed(Isometry3::identity(), Isometry3::identity()),
            ws,
            j: [Matrix6xX::zeros(dofs[0]), Matrix6xX::zeros(dofs[1])],
            jjt: [Matrix6::zeros(); 2],
            estimator: [SingularValueEstimator::new(&Matrix6::identity()); 2],
            lambda2: [0.0; 2],
            grad: DVector::zeros(dofs[0] + dofs[1]),
            qd0: [DVector::zeros(dofs[0]), DVector::zeros(dofs[1])],
            mws: ManipulabilityWorkspace::new(dofs),
            poses: [Isometry3::identity(); 2],
            telemetry: Telemetry {
                space: TelemetrySpace::Spatial,
                dofs: Telemetry::dofs_of(&dofs),
                ..Telemetry::default()
            },
            arms,
        };
        s.kinematics();
        for i in 0..2 {
            s.estimator[i] = SingularValueEstimator::new(&s.jjt[i]);
        }
        let (a, r) = s.cooperative_pose();
        s.reference = ClikReference::fixed(a, r);
        Ok(s)
    }

    pub fn set_reference(&mut self, r: ClikReference) {
        self.reference = r;
    }

    /// Joint references (the CLIK state).
    pub fn q(&self) -> &[DVector<f64>; 2] {
        &self.q
    }

    /// Joint velocities of the last step.
    pub fn qd(&self) -> &[DVector<f64>; 2] {
        &self.qd
    }

    /// EE poses in W at the current `q`.
    pub fn poses(&self) -> &[Isometry3<f64>; 2] {
        &self.poses
    }

    /// `{p_a, R_a}` (base frame) and `{p_r¹, R_r¹}` (frame 1) at the current `q`.
    pub fn cooperative_pose(&self) -> (Isometry3<f64>, Isometry3<f64>) {
        (
            absolute_pose(&self.poses[0], &self.poses[1]),
            relative_pose(&self.poses[0], &self.poses[1]),
        )
    }

    /// `e_t = [e_a; e_r]` of (3.3)–(3.4) at the current `q`.
    pub fn task_error(&self) -> [Vector6<f64>; 2] {
        let (a, r) = self.cooperative_pose();
        [
            absolute_error_clik(&a, &self.reference.absolute),
            relative_error_clik(&self.poses[0].rotation, &r, &self.reference.relative),
        ]
    }

    /// FK, world-aligned Jacobians and `J Jᵀ` at the current `q`.
    fn kinematics(&mut self) {
        for i in 0..2 {
            let arm = &self.arms[i];
            forward_kinematics(&arm.model, &mut self.ws[i], self.q[i].as_slice());
            frame_jacobian(&arm.model, &self.ws[i], arm.ee, &mut self.j[i]);
            let rot = arm.base.rotation.to_rotation_matrix();
            for k in 0..self.j[i].ncols() {
                let lin: Vector3<f64> = rot * Vector3::from(self.j[i].fixed_view::<3, 1>(0, k));
                let ang: Vector3<f64> = rot * Vector3::from(self.j[i].fixed_view::<3, 1>(3, k));
                self.j[i].fixed_view_mut::<3, 1>(0, k).copy_from(&lin);
                self.j[i].fixed_view_mut::<3, 1>(3, k).copy_from(&ang);
            }
            let j = &self.j[i];
            // J Jᵀ row by row: a product with a transposed dynamic matrix would allocate.
            self.jjt[i] = Matrix6::from_fn(|r, c| j.row(r).dot(&j.row(c)));
            self.poses[i] = arm.base * self.ws[i].frame_placements[arm.ee];
        }
    }

    /// One CLIK step: joint velocities at the current `q`, then `q += q̇ T`.
    pub fn step(&mut self) -> Result<(), ControlError> {
        self.kinematics();
        let [e_a, e_r] = self.task_error();
        let r = &self.reference;
        let rel = relative_pose(&self.poses[0], &self.poses[1]);
        // ω_1 of (3.5): the desired one, ω_1,d = ω_a,d − ½ R_1 ω_r,d¹ (from v_1 = v_a − ½ v_r),
        // not the measured one: that would be an implicit term (and, lagged by a period, it
        // destabilises K T = 1).
        let omega_r1_d: Vector3<f64> = r.relative_rate.fixed_rows::<3>(3).into_owned();
        let omega1: Vector3<f64> = r.absolute_twist.fixed_rows::<3>(3).into_owned()
            - self.poses[0].rotation * omega_r1_d * 0.5;
        let v_r_d = relative_twist_from_frame1(
            &self.poses[0].rotation,
            &omega1,
            &rel.translation.vector,
            &r.relative_rate.fixed_rows::<3>(0).into_owned(),
            &r.relative_rate.fixed_rows::<3>(3).into_owned(),
        );
        let u_a = r.absolute_twist + e_a * self.params.k;
        let u_r = v_r_d + e_r * self.params.k;
        // v = T⁻¹ u (⚠ digest §4 sign).
        let v = [u_a - u_r * 0.5, u_a + u_r * 0.5];

        let manip = absolute_position_manipulability(
            [&self.j[0], &self.j[1]],
            &mut self.mws,
            &mut self.grad,
        );
        let n1 = self.q[0].len();
        for i in 0..2 {
            let off = if i == 0 { 0 } else { n1 };
            match self.params.redundancy_gain {
                Some(kc) => {
                    let n = self.qd0[i].len();
                    self.qd0[i].copy_from(&self.grad.rows(off, n));
                    self.qd0[i] *= kc;
                }
                None => self.qd0[i].fill(0.0),
            }
            let sigma_hat = self.estimator[i].update(&self.jjt[i], self.lambda2[i]);
            self.lambda2[i] = match &self.params.damping {
                Some(d) => d.lambda2(sigma_hat[0]),
                None => 0.0,
            };
            let exact = two_smallest_exact(&self.jjt[i])[0];
            let singular = self.lambda2[i] == 0.0 && exact < SINGULAR_TOLERANCE;
            if singular
                || damped_least_squares(
                    &self.j[i],
                    &self.jjt[i],
                    self.lambda2[i],
                    &v[i],
                    &self.qd0[i],
                    &mut self.qd[i],
                )
                .is_none()
            {
                return Err(ControlError::SingularJacobian {
                    arm: i,
                    q: self.q[i].iter().copied().collect(),
                    sigma_min: exact,
                    tolerance: SINGULAR_TOLERANCE,
                });
            }
            let t = &mut self.telemetry;
            t.sigma_estimate[i] = sigma_hat;
            t.sigma_min[i] = exact;
            t.damping[i] = self.lambda2[i].sqrt();
        }
        let t = &mut self.telemetry;
        t.task_error[..6].copy_from_slice(e_a.as_slice());
        t.task_error[6..12].copy_from_slice(e_r.as_slice());
        t.manipulability = manip;
        for i in 0..2 {
            self.q[i].axpy(self.params.period, &self.qd[i], 1.0);
        }
        Ok(())
    }
}

impl Controller for Clik {
    fn dofs(&self) -> &[usize] {
        &self.telemetry.dofs[..2]
    }

    /// A CLIK step, then the joint references `q` (integrated) and `q̇` for the axis loops.
    /// The servo errors `q_ref − q_measured` go to `Telemetry::joint_error`.
    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        let [n1, n2, ..] = self.telemetry.dofs;
        let dofs = [n1, n2];
        for (i, &n) in dofs.iter().enumerate() {
            check_arm(m, i, n)?;
        }
        self.step()?;
        self.telemetry.time = m.time;
        for (i, &n) in dofs.iter().enumerate() {
            for k in 0..n {
                self.telemetry.joint_error[i][k] = self.q[i][k] - m.arms[i].q[k];
            }
            write_position(cmd, i, self.q[i].as_slice(), self.qd[i].as_slice());
        }
        Ok(())
    }

    fn new_command(&self) -> Command {
        let mut c = Command::zero_torque(self.dofs());
        for i in 0..2 {
            write_position(&mut c, i, self.q[i].as_slice(), self.qd[i].as_slice());
        }
        c
    }

    fn telemetry(&self) -> &Telemetry {
        &self.telemetry
    }
}
