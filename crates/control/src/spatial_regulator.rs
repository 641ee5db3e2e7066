//! The regulators of ch. 4–5 on the whole arms, behind the [`Controller`] interface: the
//! joint-space law (4.5)/(4.26) and the operational-space law (5.20)/(5.46) of dimension 6 on
//! the [`SpatialCell`], with on-line inverse kinematics of the desired end-effector poses
//! (Newton from the last references: the branch is kept) for the joint-space law and the
//! quaternion errors of [`crate::spatial::spatial_task_error`] for both.
//!
//! On redundant arms (`N > 6`) both laws carry the posture term of [`crate::redundancy`] toward
//! the joint references (the inverse kinematics keeps their posture): `Nᵀ K_p q̃` in the joint
//! law, `Nᵀ K_n q̃` in the operational one.
//!
//! The measurement is `q`, `q̇` of the `N` revolute joints of each arm and the F/T wrench in
//! the end-effector frame (the sensor frame's axes); everything the law sees is in W
//! ([`crate::spatial`]). The reference is the pair of desired end-effector poses, from which
//! the desired cooperative variables follow through the grasp frames.

use nalgebra::{Isometry3, SMatrix, SVector, Vector3};
use ports::{Command, Measurement};

use crate::controller::{Controller, Telemetry, TelemetrySpace, check_arm, write_torque};
use crate::error::ControlError;
use crate::grasp::Pair;
use crate::kinetostatic_filtering::KinetostaticFiltering;
use crate::regulation::{RegulationInputs, arm_sigma_min};
use crate::spatial::{
    SpatialCell, SpatialCooperative, SpatialGrasp, SpatialKinematics, SpatialWorkspace,
    regulation_inputs, spatial_task_error,
};
use crate::task_space_filtering::TaskSpaceFiltering;

/// A regulation law of dimension 6 on arms of `N` joints.
// One per regulator, never in a collection: boxing the larger variant would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpatialLaw<const N: usize = 6> {
    /// (4.5)/(4.26) on the joint references of the desired poses.
    JointSpace(KinetostaticFiltering<6, N>),
    /// (5.20)/(5.46) on the task error (5.12)–(5.15).
    TaskSpace(TaskSpaceFiltering<6, N>),
}

/// The spatial regulator: a [`SpatialLaw`] on a controller's model of the cell.
#[derive(Debug, Clone)]
pub struct SpatialRegulator<const N: usize = 6> {
    cell: SpatialCell<N>,
    law: SpatialLaw<N>,
    grasp: SpatialGrasp,
    object_mass: f64,
    /// Desired end-effector poses (W) and their cooperative variables.
    reference: [Isometry3<f64>; 2],
    desired: SpatialCooperative,
    /// Joint references: the inverse kinematics of `reference`.
    q_d: Pair<N>,
    /// The posture of redundant arms, `q0`: their inverse kinematics keeps its self-motion.
    posture: Pair<N>,
    ws: SpatialWorkspace,
    kin: SpatialKinematics<N>,
    telemetry: Telemetry,
    dofs: [usize; 2],
}

impl<const N: usize> SpatialRegulator<N> {
    /// The regulator holding the end-effector poses of `q0`, with the midpoint grasp and grasp
    /// frames of `q0` ([`SpatialGrasp::midpoint`], as the planar regulators'); change it with
    /// [`Self::with_grasp`]. `object_mass_estimate` gives `ĝ_e`.
    pub fn new(
        cell: SpatialCell<N>,
        law: SpatialLaw<N>,
        q0: &Pair<N>,
        object_mass_estimate: f64,
    ) -> Result<Self, ControlError> {
        crate::gains::check_non_negative("object mass estimate", object_mass_estimate)?;
        let mut ws = cell.workspace();
        let mut kin = SpatialKinematics::zeros();
        cell.kinematics(&mut ws, q0, &mut kin);
        let grasp = SpatialGrasp::midpoint(&kin);
        let telemetry = Telemetry {
            space: TelemetrySpace::Spatial,
            dofs: [N, N],
            ..Telemetry::default()
        };
        Ok(Self {
            desired: SpatialCooperative::of(&kin.pose, &grasp),
            reference: kin.pose,
            q_d: *q0,
            posture: *q0,
            cell,
            law,
            grasp,
            object_mass: object_mass_estimate,
            ws,
            kin,
            telemetry,
            dofs: [N, N],
        })
    }

    /// Another grasp (the desired cooperative variables follow).
    pub fn with_grasp(mut self, grasp: SpatialGrasp) -> Self {
        self.grasp = grasp;
        self.desired = SpatialCooperative::of(&self.reference, &grasp);
        self
    }

    /// New desired end-effector poses (W); the joint references follow by inverse kinematics
    /// from the last ones. On an error the reference is left as it was.
    pub fn set_reference(&mut self, target: [Isometry3<f64>; 2]) -> Result<(), ControlError> {
        self.q_d = self
            .cell
            .inverse_kinematics(&mut self.ws, &target, &self.q_d, &self.posture)?;
        self.reference = target;
        self.desired = SpatialCooperative::of(&target, &self.grasp);
        Ok(())
    }

    pub fn reference(&self) -> &[Isometry3<f64>; 2] {
        &self.reference
    }

    /// Joint references (the inverse kinematics of the reference).
    pub fn joint_references(&self) -> &Pair<N> {
        &self.q_d
    }

    pub fn cell(&self) -> &SpatialCell<N> {
        &self.cell
    }

    pub fn grasp(&self) -> &SpatialGrasp {
        &self.grasp
    }

    pub fn law(&self) -> &SpatialLaw<N> {
        &self.law
    }

    /// The law's inputs at `(q, q̇)` with the end-effector wrenches `h` already in W.
    pub fn inputs_at(&mut self, q: &Pair<N>, qd: &Pair<N>, h: &Pair<6>) -> RegulationInputs<6, N> {
        self.cell.kinematics(&mut self.ws, q, &mut self.kin);
        self.inputs(q, qd, h)
    }

    /// The law's inputs with `self.kin` already the kinematics of `q`.
    fn inputs(&self, q: &Pair<N>, qd: &Pair<N>, h: &Pair<6>) -> RegulationInputs<6, N> {
        regulation_inputs(
            &self.kin,
            q,
            qd,
            &self.grasp,
            self.object_mass,
            &self.cell.gravity,
            h,
        )
    }

    /// The torques at `(q, q̇, h)`, `h` in W (what the steady-state predictor evaluates).
    /// Updates the telemetry.
    pub fn torque_at(
        &mut self,
        q: &Pair<N>,
        qd: &Pair<N>,
        h: &Pair<6>,
    ) -> Result<Pair<N>, ControlError> {
        self.cell.kinematics(&mut self.ws, q, &mut self.kin);
        self.torque(q, qd, h)
    }

    /// [`Self::torque_at`] with `self.kin` already the kinematics of `q`.
    fn torque(&mut self, q: &Pair<N>, qd: &Pair<N>, h: &Pair<6>) -> Result<Pair<N>, ControlError> {
        let s = self.inputs(q, qd, h);
        let e_t = spatial_task_error(
            &SpatialCooperative::of(&self.kin.pose, &self.grasp),
            &self.desired,
        );
        // The joint law checks σ_min(J_i) before its J⁻ᵀ solves, and the operational law's
        // posture term before its J̄ᵀ: the telemetry takes those.
        let (tau, sigma) = match &self.law {
            SpatialLaw::JointSpace(law) => law.torque_sigma(&s, &self.q_d)?,
            SpatialLaw::TaskSpace(law) => {
                let (tau, sigma) = law.torque_with_posture(&s, &e_t, &self.q_d)?;
                let sigma = sigma.unwrap_or_else(|| {
                    [arm_sigma_min(&s.jacobian[0]), arm_sigma_min(&s.jacobian[1])]
                });
                (tau, sigma)
            }
        };
        let t = &mut self.telemetry;
        t.task_error[..6].copy_from_slice(e_t[0].as_slice());
        t.task_error[6..].copy_from_slice(e_t[1].as_slice());
        for i in 0..2 {
            let e = self.q_d[i] - q[i];
            t.joint_error[i][..N].copy_from_slice(e.as_slice());
            t.sigma_min[i] = sigma[i];
        }
        t.internal_wrench
            .copy_from_slice(s.grasp.internal(h).as_slice());
        t.external_wrench
            .copy_from_slice(s.grasp.external(h).as_slice());
        t.manipulability = (manipulability(&s.jacobian[0]) * manipulability(&s.jacobian[1])).abs();
        Ok(tau)
    }
}

/// `det J` of a square Jacobian (signed: the product of both arms' is taken, then its size),
/// Yoshikawa's `√det(J Jᵀ)` of a redundant one.
fn manipulability<const N: usize>(j: &SMatrix<f64, 6, N>) -> f64 {
    if N == 6 {
        crate::regulation::square(j).determinant()
    } else {
        (j * j.transpose()).determinant().max(0.0).sqrt()
    }
}

impl<const N: usize> Controller for SpatialRegulator<N> {
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        let mut q = [SVector::<f64, N>::zeros(); 2];
        let mut qd = [SVector::<f64, N>::zeros(); 2];
        for i in 0..2 {
            check_arm(m, i, N)?;
            q[i].copy_from_slice(m.arms[i].q.as_slice());
            qd[i].copy_from_slice(m.arms[i].qd.as_slice());
            self.telemetry.wrench_saturated[i] = m.arms[i].wrench_saturated;
        }
        // The sensor wrenches to W: the end-effector orientations of the measured q.
        self.cell.kinematics(&mut self.ws, &q, &mut self.kin);
        let h = [0, 1].map(|i| {
            let w = &m.arms[i].wrench;
            let r = self.kin.pose[i].rotation;
            let f: Vector3<f64> = r * w.fixed_rows::<3>(0).into_owned();
            let mu: Vector3<f64> = r * w.fixed_rows::<3>(3).into_owned();
            SVector::<f64, 6>::new(f.x, f.y, f.z, mu.x, mu.y, mu.z)
        });
        // The kinematics of `q` are those just computed.
        let tau = self.torque(&q, &qd, &h)?;
        self.telemetry.time = m.time;
        for (i, t) in tau.iter().enumerate() {
            write_torque(cmd, i, t.as_slice());
        }
        Ok(())
    }

    fn telemetry(&self) -> &Telemetry {
        &self.telemetry
    }
}
