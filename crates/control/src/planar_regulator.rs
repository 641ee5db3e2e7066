//! The planar regulators of the experiments (thesis §6.4) as [`Controller`]s. The regulator
//! does what every planar scheme needs — kinematics of the measured configuration, the planar
//! sensor wrenches, the task errors (6.1)–(6.3), the telemetry — and asks its
//! [`PlanarScheme`] what each arm gets: the thesis' laws ([`PlanarLaw`]: joint-space
//! (4.5)/(4.26) with on-line analytic inverse kinematics of the desired cooperative variables,
//! operational-space (5.20)/(5.46) with joint damping (5.38)) answer torques; a scheme may
//! answer joint position references for an arm instead (tracked by the plant's axis loops).
//!
//! A new planar law is one type implementing [`PlanarScheme`]; the regulator, the
//! steady-state predictor ([`crate::steady_state`]) and the runs take it as it is.

use cooperative::planar::PlanarCooperative;
use nalgebra::Vector3;
use ports::{Command, Measurement};
use robot::planar::Elbow;

use crate::controller::{
    Controller, Telemetry, TelemetrySpace, check_arm, write_position, write_torque,
};
use crate::error::ControlError;
use crate::grasp::Pair;
use crate::kinetostatic_filtering::KinetostaticFiltering;
use crate::planar::{
    JointMotion, PlanarCell, PlanarDynamics, PlanarGrasp, PlanarKinematics, PlanarWorkspace,
    ReferenceMotion, planar_task_error,
};
use crate::regulation::{RegulationInputs, sigma_min};
use crate::task_space_filtering::TaskSpaceFiltering;

/// What a planar scheme answers for one arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmAnswer {
    /// Joint torques `τ_i`.
    Torque(Vector3<f64>),
    /// Joint position references `q_r,i`, held by the axis loops (at rest: `q_i = q_r,i`).
    Position(Vector3<f64>),
}

/// What a scheme answers from: the measured state as the regulation laws see it (with the
/// controller's gravity estimates), the kinematics, the reference and its task error.
#[derive(Debug, Clone, Copy)]
pub struct SchemeInputs<'a> {
    pub state: &'a RegulationInputs<3>,
    pub kinematics: &'a PlanarKinematics,
    /// Desired cooperative variables.
    pub reference: &'a PlanarCooperative,
    /// `e_t = [e_a; e_r]` (6.1)–(6.3) of the measured configuration against the reference.
    pub task_error: &'a Pair<3>,
    /// The controller's model of the cell (inverse kinematics, grasp geometry).
    pub cell: &'a PlanarCell,
    pub elbow: Elbow,
    /// Rates and accelerations of the reference (zero for a set point).
    pub motion: &'a ReferenceMotion,
    /// The arms' dynamics at the measured state: evaluated only for a scheme whose
    /// [`PlanarScheme::needs`] asks for it (zero otherwise).
    pub dynamics: &'a PlanarDynamics,
    /// The joint motion of the reference (inverse kinematics of `p, ṗ, p̈`): evaluated only when
    /// asked for (zero otherwise).
    pub desired: &'a JointMotion,
    /// The controller's estimate of the object's mass `m̂_e` (kg) and of its moment of inertia
    /// about `C` and the plane's normal (kg·m²).
    pub object_inertia: (f64, f64),
}

/// What a scheme wants evaluated beside the kinematics, each control period.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Needs {
    /// [`SchemeInputs::dynamics`].
    pub dynamics: bool,
    /// [`SchemeInputs::desired`].
    pub joint_motion: bool,
}

impl SchemeInputs<'_> {
    /// Joint references: analytic IK of the reference, both arms.
    pub fn joint_references(&self) -> Result<Pair<3>, ControlError> {
        self.cell.inverse_kinematics(self.reference, self.elbow)
    }
}

/// A planar scheme: what each arm gets at one control instant.
pub trait PlanarScheme: std::fmt::Debug + Send + Sync {
    /// The answer for both arms. A scheme that works from joint references writes them into
    /// `q_d` (the telemetry's joint errors are `q_d − q`; it keeps its last value otherwise).
    fn answer(&self, s: &SchemeInputs, q_d: &mut Pair<3>) -> Result<[ArmAnswer; 2], ControlError>;

    /// Whether the scheme works from the joint references (the IK of the reference): the
    /// predictor then starts its search there and reports the joint errors against them.
    fn uses_joint_references(&self) -> bool;

    /// What the scheme reads beyond the kinematics (the regulation laws: nothing).
    fn needs(&self) -> Needs {
        Needs::default()
    }

    fn clone_box(&self) -> Box<dyn PlanarScheme>;
}

impl Clone for Box<dyn PlanarScheme> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

impl PlanarScheme for Box<dyn PlanarScheme> {
    fn answer(&self, s: &SchemeInputs, q_d: &mut Pair<3>) -> Result<[ArmAnswer; 2], ControlError> {
        (**self).answer(s, q_d)
    }

    fn uses_joint_references(&self) -> bool {
        (**self).uses_joint_references()
    }

    fn needs(&self) -> Needs {
        (**self).needs()
    }

    fn clone_box(&self) -> Box<dyn PlanarScheme> {
        (**self).clone_box()
    }
}

/// The thesis' regulation laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanarLaw {
    /// (4.1), (4.5), (4.17), (4.26).
    JointSpace(KinetostaticFiltering<3>),
    /// (5.10), (5.20), (5.39), (5.46).
    TaskSpace(TaskSpaceFiltering<3>),
}

impl PlanarScheme for PlanarLaw {
    fn answer(&self, s: &SchemeInputs, q_d: &mut Pair<3>) -> Result<[ArmAnswer; 2], ControlError> {
        let tau = match self {
            PlanarLaw::JointSpace(law) => {
                *q_d = s.joint_references()?;
                law.torque(s.state, q_d)?
            }
            PlanarLaw::TaskSpace(law) => law.torque(s.state, s.task_error)?,
        };
        Ok(tau.map(ArmAnswer::Torque))
    }

    fn uses_joint_references(&self) -> bool {
        matches!(self, PlanarLaw::JointSpace(_))
    }

    fn clone_box(&self) -> Box<dyn PlanarScheme> {
        Box::new(*self)
    }
}

/// A planar regulator: scheme, the controller's model of the cell (its dynamics are the
/// controller's *estimate*: use [`PlanarCell::with_scaled_dynamics`] for (4.24)), the grasp,
/// the estimated object mass and the desired cooperative variables.
#[derive(Debug, Clone)]
pub struct PlanarRegulator<L: PlanarScheme = PlanarLaw> {
    cell: PlanarCell,
    grasp: PlanarGrasp,
    law: L,
    object_gravity: Vector3<f64>,
    object_inertia: (f64, f64),
    elbow: Elbow,
    reference: PlanarCooperative,
    motion: ReferenceMotion,
    ws: PlanarWorkspace,
    kin: PlanarKinematics,
    inputs: RegulationInputs<3>,
    q_d: Pair<3>,
    telemetry: Telemetry,
    model: Box<ModelTerms>,
}

/// The model-based schemes' evaluations and their scratch.
#[derive(Debug, Clone)]
struct ModelTerms {
    dynamics: PlanarDynamics,
    desired: JointMotion,
    ws: PlanarWorkspace,
    kin: PlanarKinematics,
    dynamics_d: PlanarDynamics,
}

impl<L: PlanarScheme + Clone> PlanarRegulator<L> {
    /// The grasp is [`PlanarGrasp::Midpoint`] (change it with [`Self::with_grasp`]); the
    /// reference starts at the cooperative variables of `q0`. `object_mass_estimate` gives `ĝ_e`.
    pub fn new(
        cell: PlanarCell,
        law: L,
        q0: &Pair<3>,
        object_mass_estimate: f64,
    ) -> Result<Self, ControlError> {
        crate::gains::check_non_negative("object mass estimate", object_mass_estimate)?;
        let mut ws = cell.workspace();
        let mut kin = cell.kinematics_buffer();
        cell.kinematics(&mut ws, q0, &mut kin);
        let grasp = PlanarGrasp::Midpoint;
        let reference = kin.cooperative();
        let object_gravity = cell.object_gravity(object_mass_estimate);
        let telemetry = Telemetry {
            space: TelemetrySpace::Planar,
            dofs: Telemetry::dofs_of(&[3, 3]),
            ..Telemetry::default()
        };
        let model = Box::new(ModelTerms {
            dynamics: PlanarDynamics::zeros(),
            desired: JointMotion::zeros(),
            ws: cell.workspace(),
            kin: cell.kinematics_buffer(),
            dynamics_d: PlanarDynamics::zeros(),
        });
        Ok(Self {
            cell,
            grasp,
            law,
            object_gravity,
            object_inertia: (object_mass_estimate, 0.0),
            elbow: Elbow::Up,
            reference,
            motion: ReferenceMotion::AT_REST,
            ws,
            kin,
            inputs: RegulationInputs::zeros(),
            q_d: *q0,
            telemetry,
            model,
        })
    }

    /// The branch of the on-line inverse kinematics (default [`Elbow::Up`]).
    pub fn with_elbow(mut self, elbow: Elbow) -> Self {
        self.elbow = elbow;
        self
    }

    pub fn elbow(&self) -> Elbow {
        self.elbow
    }

    /// Replaces the grasp (e.g. [`PlanarGrasp::at_sticks`]).
    pub fn with_grasp(mut self, grasp: PlanarGrasp) -> Self {
        self.grasp = grasp;
        self
    }

    /// The estimated moment of inertia of the object about `C` and the plane's normal, kg·m²
    /// (0 unless given; the mass estimate is [`Self::new`]'s).
    pub fn with_object_inertia(mut self, inertia: f64) -> Self {
        self.object_inertia.1 = inertia;
        self
    }

    /// Desired cooperative variables `{p_a,d, ϑ_a,d, p_r,d, ϑ_r,d}` (planar frame).
    pub fn set_reference(&mut self, reference: PlanarCooperative) {
        self.reference = reference;
    }

    /// Rates and accelerations of the desired variables (a set point until set).
    pub fn set_motion(&mut self, motion: ReferenceMotion) {
        self.motion = motion;
    }

    pub fn reference(&self) -> &PlanarCooperative {
        &self.reference
    }

    pub fn law(&self) -> &L {
        &self.law
    }

    pub fn cell(&self) -> &PlanarCell {
        &self.cell
    }

    pub fn grasp(&self) -> &PlanarGrasp {
        &self.grasp
    }

    /// The estimated object-gravity wrench `ĝ_e` at `C` (planar).
    pub fn object_gravity(&self) -> &Vector3<f64> {
        &self.object_gravity
    }

    /// Planar kinematics of the last evaluation.
    pub fn kinematics(&self) -> &PlanarKinematics {
        &self.kin
    }

    /// Joint references of the last joint-space evaluation (IK of the reference).
    pub fn joint_references(&self) -> &Pair<3> {
        &self.q_d
    }

    /// Desired joint positions: analytic IK of the current reference.
    pub fn solve_references(&self) -> Result<Pair<3>, ControlError> {
        self.cell.inverse_kinematics(&self.reference, self.elbow)
    }

    fn prepare(&mut self, q: &Pair<3>, qd: &Pair<3>) {
        self.cell.kinematics(&mut self.ws, q, &mut self.kin);
        self.inputs.q = *q;
        self.inputs.qd = *qd;
        self.inputs.jacobian = self.kin.jacobian;
        self.inputs.gravity = self.kin.gravity;
        self.inputs.grasp = self.grasp.maps(&self.kin);
        self.inputs.object_gravity = self.object_gravity;
    }

    fn finish(&mut self, h: &Pair<3>) -> Result<[ArmAnswer; 2], ControlError> {
        self.inputs.wrench = *h;
        let e_t = planar_task_error(&self.kin.cooperative(), &self.reference);
        let needs = self.law.needs();
        let m = &mut *self.model;
        if needs.dynamics {
            let (q, qd) = (&self.inputs.q, &self.inputs.qd);
            self.cell
                .dynamics(&mut self.ws, q, qd, &self.kin, &mut m.dynamics);
        }
        if needs.joint_motion {
            self.cell.joint_motion(
                &self.reference,
                &self.motion,
                self.elbow,
                &mut m.ws,
                &mut m.kin,
                &mut m.dynamics_d,
                &mut m.desired,
            )?;
        }
        let inputs = SchemeInputs {
            state: &self.inputs,
            kinematics: &self.kin,
            reference: &self.reference,
            task_error: &e_t,
            cell: &self.cell,
            elbow: self.elbow,
            motion: &self.motion,
            dynamics: &m.dynamics,
            desired: &m.desired,
            object_inertia: self.object_inertia,
        };
        let answer = self.law.answer(&inputs, &mut self.q_d)?;
        let t = &mut self.telemetry;
        t.task_error[..3].copy_from_slice(e_t[0].as_slice());
        t.task_error[3..6].copy_from_slice(e_t[1].as_slice());
        for i in 0..2 {
            let e = self.q_d[i] - self.inputs.q[i];
            t.joint_error[i][..3].copy_from_slice(e.as_slice());
            t.sigma_min[i] = sigma_min(&self.inputs.jacobian[i]);
        }
        let h_int = self.inputs.grasp.internal(h);
        let h_ext = self.inputs.grasp.external(h);
        t.internal_wrench[..3].copy_from_slice(h_int.as_slice());
        t.external_wrench[..3].copy_from_slice(h_ext.as_slice());
        t.manipulability =
            (self.inputs.jacobian[0].determinant() * self.inputs.jacobian[1].determinant()).abs();
        Ok(answer)
    }

    /// The scheme's answer at `(q, q̇)` with the end-effector wrenches `h` already planar
    /// (what the steady-state predictor evaluates). Updates the telemetry.
    pub fn answer_at(
        &mut self,
        q: &Pair<3>,
        qd: &Pair<3>,
        h: &Pair<3>,
    ) -> Result<[ArmAnswer; 2], ControlError> {
        self.prepare(q, qd);
        self.finish(h)
    }

    /// The torques of a torque-controlled scheme at `(q, q̇, h)` ([`Self::answer_at`]);
    /// an arm answered with position references is a [`ControlError::DimensionMismatch`]
    /// of 0 torques.
    pub fn torque_at(
        &mut self,
        q: &Pair<3>,
        qd: &Pair<3>,
        h: &Pair<3>,
    ) -> Result<Pair<3>, ControlError> {
        let answer = self.answer_at(q, qd, h)?;
        let mut tau = [Vector3::zeros(); 2];
        for (i, a) in answer.iter().enumerate() {
            match a {
                ArmAnswer::Torque(t) => tau[i] = *t,
                ArmAnswer::Position(_) => {
                    return Err(ControlError::DimensionMismatch {
                        arm: i,
                        expected: 3,
                        got: 0,
                    });
                }
            }
        }
        Ok(tau)
    }
}

impl<L: PlanarScheme + Clone> Controller for PlanarRegulator<L> {
    fn dofs(&self) -> &[usize] {
        &[3, 3]
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        let mut q = [Vector3::zeros(); 2];
        let mut qd = [Vector3::zeros(); 2];
        for i in 0..2 {
            check_arm(m, i, 3)?;
            q[i].copy_from_slice(m.arms[i].q.as_slice());
            qd[i].copy_from_slice(m.arms[i].qd.as_slice());
            self.telemetry.wrench_saturated[i] = m.arms[i].wrench_saturated;
        }
        self.prepare(&q, &qd);
        let h = [
            self.cell.planar_wrench(&self.kin, 0, &m.arms[0].wrench),
            self.cell.planar_wrench(&self.kin, 1, &m.arms[1].wrench),
        ];
        let answer = self.finish(&h)?;
        self.telemetry.time = m.time;
        for (i, a) in answer.iter().enumerate() {
            match a {
                ArmAnswer::Torque(t) => write_torque(cmd, i, t.as_slice()),
                ArmAnswer::Position(q) => write_position(cmd, i, q.as_slice(), &[0.0; 3]),
            }
        }
        Ok(())
    }

    fn telemetry(&self) -> &Telemetry {
        &self.telemetry
    }
}
