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

use nalgebra::{Isometry3, SVector, Vector3};
use ports::{Command, Measurement};

use crate::controller::{Controller, Telemetry, TelemetrySpace, check_arm, write_torque};
use crate::error::ControlError;
use crate::grasp::Arms;
use crate::kinetostatic_filtering::KinetostaticFiltering;
use crate::load_distribution::LoadDistribution;
use crate::regulation::{Conditioning, RegulationInputs};
use crate::spatial::{
    SpatialCell, SpatialCooperative, SpatialGrasp, SpatialKinematics, SpatialWorkspace,
    regulation_inputs, spatial_task_error,
};
use crate::task_space_filtering::TaskSpaceFiltering;

/// A regulation law of dimension 6 on `K` arms (two by default) of `N` joints.
// One per regulator, never in a collection: boxing the larger variant would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpatialLaw<const N: usize = 6, const K: usize = 2> {
    /// (4.5)/(4.26) on the joint references of the desired poses.
    JointSpace(KinetostaticFiltering<6, N, K>),
    /// (5.20)/(5.46) on the task error (5.12)–(5.15).
    TaskSpace(TaskSpaceFiltering<6, N, K>),
    /// A load-distribution baseline on the absolute error (5.12):
    /// [`crate::load_distribution`].
    LoadDistribution(LoadDistribution<N, K>),
}

/// The spatial regulator: a [`SpatialLaw`] on a controller's model of the cell. Its
/// telemetry reports up to [`crate::controller::MAX_ARMS`] arms: `K` must not exceed it.
#[derive(Debug, Clone)]
pub struct SpatialRegulator<const N: usize = 6, const K: usize = 2> {
    cell: SpatialCell<N, K>,
    law: SpatialLaw<N, K>,
    grasp: SpatialGrasp<K>,
    object_mass: f64,
    /// Desired end-effector poses (W) and their cooperative variables.
    reference: [Isometry3<f64>; K],
    desired: SpatialCooperative<K>,
    /// Joint references: the inverse kinematics of `reference`.
    q_d: Arms<N, K>,
    /// The posture of redundant arms, `q0`: their inverse kinematics keeps its self-motion.
    posture: Arms<N, K>,
    ws: SpatialWorkspace,
    kin: SpatialKinematics<N, K>,
    telemetry: Telemetry,
    dofs: [usize; K],
}

impl<const N: usize, const K: usize> SpatialRegulator<N, K> {
    /// The regulator holding the end-effector poses of `q0`, with the midpoint grasp and grasp
    /// frames of `q0` ([`SpatialGrasp::midpoint`], as the planar regulators'); change it with
    /// [`Self::with_grasp`]. `object_mass_estimate` gives `ĝ_e`.
    pub fn new(
        cell: SpatialCell<N, K>,
        law: SpatialLaw<N, K>,
        q0: &Arms<N, K>,
        object_mass_estimate: f64,
    ) -> Result<Self, ControlError> {
        const {
            assert!(
                K <= crate::controller::MAX_ARMS,
                "more arms than a telemetry reports"
            )
        };
        crate::gains::check_non_negative("object mass estimate", object_mass_estimate)?;
        let mut ws = cell.workspace();
        let mut kin = SpatialKinematics::zeros();
        cell.kinematics(&mut ws, q0, &mut kin);
        let grasp = SpatialGrasp::midpoint(&kin);
        let telemetry = Telemetry {
            space: TelemetrySpace::Spatial,
            dofs: Telemetry::dofs_of(&[N; K]),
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
            dofs: [N; K],
        })
    }

    /// Another grasp (the desired cooperative variables follow).
    pub fn with_grasp(mut self, grasp: SpatialGrasp<K>) -> Self {
        self.grasp = grasp;
        self.desired = SpatialCooperative::of(&self.reference, &grasp);
        self
    }

    /// New desired end-effector poses (W); the joint references follow by inverse kinematics
    /// from the last ones. On an error the reference is left as it was.
    /// The internal-force loop, for a law that has one (to move its set point `h_int,d`).
    pub fn force_loop_mut(&mut self) -> Option<&mut crate::InternalForceLoop<6, K>> {
        match &mut self.law {
            SpatialLaw::JointSpace(l) => l.force_loop.as_mut(),
            SpatialLaw::TaskSpace(l) => l.force_loop.as_mut(),
            SpatialLaw::LoadDistribution(_) => None,
        }
    }

    pub fn set_reference(&mut self, target: [Isometry3<f64>; K]) -> Result<(), ControlError> {
        self.q_d = self
            .cell
            .inverse_kinematics(&mut self.ws, &target, &self.q_d, &self.posture)?;
        self.reference = target;
        self.desired = SpatialCooperative::of(&target, &self.grasp);
        Ok(())
    }

    pub fn reference(&self) -> &[Isometry3<f64>; K] {
        &self.reference
    }

    /// Joint references (the inverse kinematics of the reference).
    pub fn joint_references(&self) -> &Arms<N, K> {
        &self.q_d
    }

    pub fn cell(&self) -> &SpatialCell<N, K> {
        &self.cell
    }

    pub fn grasp(&self) -> &SpatialGrasp<K> {
        &self.grasp
    }

    pub fn law(&self) -> &SpatialLaw<N, K> {
        &self.law
    }

    /// The law's inputs at `(q, q̇)` with the end-effector wrenches `h` already in W.
    pub fn inputs_at(
        &mut self,
        q: &Arms<N, K>,
        qd: &Arms<N, K>,
        h: &Arms<6, K>,
    ) -> RegulationInputs<6, N, K> {
        self.cell.kinematics(&mut self.ws, q, &mut self.kin);
        self.inputs(q, qd, h)
    }

    /// The law's inputs with `self.kin` already the kinematics of `q`.
    fn inputs(&self, q: &Arms<N, K>, qd: &Arms<N, K>, h: &Arms<6, K>) -> RegulationInputs<6, N, K> {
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
        q: &Arms<N, K>,
        qd: &Arms<N, K>,
        h: &Arms<6, K>,
    ) -> Result<Arms<N, K>, ControlError> {
        self.cell.kinematics(&mut self.ws, q, &mut self.kin);
        self.torque(q, qd, h)
    }

    /// [`Self::torque_at`] with `self.kin` already the kinematics of `q`.
    fn torque(
        &mut self,
        q: &Arms<N, K>,
        qd: &Arms<N, K>,
        h: &Arms<6, K>,
    ) -> Result<Arms<N, K>, ControlError> {
        let s = self.inputs(q, qd, h);
        let e_t = spatial_task_error(
            &SpatialCooperative::of(&self.kin.pose, &self.grasp),
            &self.desired,
        );
        // The joint law checks σ_min(J_i) before its J⁻ᵀ solves, and the operational law's
        // posture term before its J̄ᵀ: the telemetry takes their conditioning (σ_min and the
        // manipulability of one reduction of each J_i).
        let (tau, conditioning) = match &self.law {
            SpatialLaw::JointSpace(law) => law.torque_conditioned(&s, &self.q_d)?,
            SpatialLaw::TaskSpace(law) => {
                let (tau, c) = law.torque_with_posture(&s, &e_t, &self.q_d)?;
                (
                    tau,
                    c.unwrap_or_else(|| s.jacobian.map(|j| Conditioning::of(&j))),
                )
            }
            SpatialLaw::LoadDistribution(law) => {
                let limits: Arms<N, K> = std::array::from_fn(|i| {
                    SVector::from_fn(|j, _| self.cell.arms[i].model.joints[j].limits.effort)
                });
                let (tau, _) = law.torque(&s, &e_t[0], &limits)?;
                (tau, s.jacobian.map(|j| Conditioning::of(&j)))
            }
        };
        let t = &mut self.telemetry;
        let excess = s.grasp.excess(h);
        for i in 0..K {
            t.task_error[6 * i..6 * i + 6].copy_from_slice(e_t[i].as_slice());
            let e = self.q_d[i] - q[i];
            t.joint_error[i][..N].copy_from_slice(e.as_slice());
            t.sigma_min[i] = conditioning[i].sigma_min;
            if i > 0 {
                t.internal_wrench[6 * (i - 1)..6 * i].copy_from_slice(excess[i].as_slice());
            }
        }
        t.external_wrench
            .copy_from_slice(s.grasp.external(h).as_slice());
        // The product of the arms' manipulabilities (|det J_i| of square arms).
        t.manipulability = conditioning.iter().map(|c| c.manipulability).product();
        Ok(tau)
    }
}

impl<const N: usize, const K: usize> Controller for SpatialRegulator<N, K> {
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        let mut q = [SVector::<f64, N>::zeros(); K];
        let mut qd = [SVector::<f64, N>::zeros(); K];
        for i in 0..K {
            check_arm(m, i, N)?;
            q[i].copy_from_slice(m.arms[i].q.as_slice());
            qd[i].copy_from_slice(m.arms[i].qd.as_slice());
            self.telemetry.wrench_saturated[i] = m.arms[i].wrench_saturated;
        }
        // The sensor wrenches to W: the end-effector orientations of the measured q.
        self.cell.kinematics(&mut self.ws, &q, &mut self.kin);
        let h: Arms<6, K> = std::array::from_fn(|i| {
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
