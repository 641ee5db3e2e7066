//! Spatial regulation runs (`arms = "whole"`, chapter 7's first open question): the laws of
//! ch. 4–5 of dimension 6 on both whole arms — `N` revolute joints each: six for the SMART-3 S
//! (the 7-axis arm's slide held by its brake at the cell's value), seven for a Panda or an
//! xArm7 (redundant: [`control::redundancy`]) — closed through the object, following the
//! `[spatial]` phases from the cell's start; the steady state of all six internal components
//! over the final window and the 6-D predictor's equilibrium beside it.
//!
//! The task is the `[spatial]` phases of kinematic control read the same way
//! ([`crate::spec::SpatialPhaseSpec`]: `Δp_a`, `rot_a` in W; `Δp_r¹`, `rot_r` in frame 1), with
//! the orientations those of the grasp frames ([`control::spatial::SpatialGrasp`]: at the
//! start `R̄_1 = R_1`, `R̄_r = I`, away from the singularity of (2.27) at `ϑ_r = π`). The desired
//! end-effector poses follow: `R̄_1 = R̄_a Rot(k_r, ϑ_r/2)ᵀ`, `R̄_2 = R̄_1 R̄_r`,
//! `p_{1,2} = p_a ∓ ½ R̄_1 p_r¹`, `R_i = R̄_i S_iᵀ`.

use control::controller::MAX_JOINTS;
use control::spatial::SpatialKinematics;
use control::spatial_steady_state::{SpatialObject, predict_spatial};
use control::task_space_filtering::Damping;
use control::{
    ControlError, Controller, InternalForceLoop, KinetostaticFiltering, Pair, SpatialCell,
    SpatialLaw, SpatialRegulator, TaskSpaceFiltering, Telemetry,
};
use cooperative::planar::{PlanarCooperative, PlanarFrame};
use nalgebra::{Isometry3, Matrix6, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};
use ports::{Command, Measurement};
use sim::PlantConfig;

use crate::InputError;
use crate::cell::Cell;
use crate::controllers::{ArmJointGains, ResolvedController};
use crate::kinematic::{SpatialPhase, SpatialTask};
use crate::outcome::{Figures, RmsPeakSum, RunError, SpatialFigures, Steady, Tick};
use crate::regulation::{Dimension, Layout, RegulationHeader, Window};
use crate::spec::{ObjectSpec, RunSpec};
use crate::variant::Variant;

/// The desired end-effector poses of the cooperative reference `r` (grasp-frame orientations,
/// `{p_a, R̄_a}` in W and `{p_r¹, R̄_r¹}` in frame 1) held with the grasp frames `frames`.
pub fn end_effector_poses(
    r: &control::clik::ClikReference,
    frames: &[UnitQuaternion<f64>; 2],
) -> [Isometry3<f64>; 2] {
    let r_r = r.relative.rotation;
    let half = UnitQuaternion::from_scaled_axis(r_r.scaled_axis() * 0.5);
    let r1 = r.absolute.rotation * half.inverse();
    let r2 = r1 * r_r;
    let p_r = r1 * r.relative.translation.vector;
    let p_a = r.absolute.translation.vector;
    [
        Isometry3::from_parts(
            Translation3::from(p_a - p_r * 0.5),
            r1 * frames[0].inverse(),
        ),
        Isometry3::from_parts(
            Translation3::from(p_a + p_r * 0.5),
            r2 * frames[1].inverse(),
        ),
    ]
}

/// A spatial regulator following its task: at each control instant the task's end-effector
/// poses (inverse kinematics from the last references inside the regulator), then the law.
#[derive(Debug, Clone)]
pub struct SpatialTasked<const N: usize = 6> {
    pub law: SpatialRegulator<N>,
    task: SpatialTask,
    held: bool,
}

impl<const N: usize> SpatialTasked<N> {
    pub fn new(law: SpatialRegulator<N>, task: SpatialTask) -> Self {
        Self {
            law,
            task,
            held: false,
        }
    }

    /// The end-effector poses the task asks at `t`.
    pub fn poses_at(&self, t: f64) -> [Isometry3<f64>; 2] {
        end_effector_poses(&self.task.at(t).0, &self.law.grasp().frames)
    }

    /// The poses at the end of the task.
    pub fn goal(&self) -> [Isometry3<f64>; 2] {
        self.poses_at(self.task.motion_time())
    }

    /// From now on the reference is the goal, whatever the time (for a linearisation).
    pub fn hold(&mut self) -> Result<(), ControlError> {
        self.law.set_reference(self.goal())?;
        self.held = true;
        Ok(())
    }

    pub fn task(&self) -> &SpatialTask {
        &self.task
    }
}

impl<const N: usize> Controller for SpatialTasked<N> {
    fn dofs(&self) -> &[usize] {
        self.law.dofs()
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        if !self.held {
            let target = self.poses_at(m.time);
            if target != *self.law.reference() {
                self.law.set_reference(target)?;
            }
        }
        self.law.update(m, cmd)
    }

    fn telemetry(&self) -> &Telemetry {
        self.law.telemetry()
    }
}

/// The 6-D law of a resolved joint or operational controller on arms of `N` joints from the
/// gains it was compiled with ([`whole_arm_gains`], [`ResolvedController::whole_arms`]); on
/// redundant arms the operational law with its posture stiffness `K_n`.
pub fn spatial_law<const N: usize>(
    resolved: &ResolvedController,
) -> Result<SpatialLaw<N>, (&'static str, ControlError)> {
    let at = |field: &'static str| move |e: ControlError| (field, e);
    let gains = resolved
        .whole_arms()
        .ok_or_else(crate::whole_arm_gains::not_whole_arms)?;
    let diagonal = |d: &[f64]| SMatrix::from_diagonal(&SVector::<f64, N>::from_column_slice(d));
    let per_arm = |f: fn(&ArmJointGains) -> &[f64]| {
        [diagonal(f(&gains.arms[0])), diagonal(f(&gains.arms[1]))]
    };
    let force_loop = || {
        let k_f = Matrix6::from_fn(|i, j| gains.k_f_matrix[i][j]);
        InternalForceLoop::new(k_f, SVector::zeros()).map_err(at("controller.k_f"))
    };
    Ok(match *resolved {
        ResolvedController::Joint {
            alpha,
            force_loop: on,
            ..
        } => {
            let mut law =
                KinetostaticFiltering::on_arms(per_arm(|a| &a.k_p), per_arm(|a| &a.k_d), alpha)
                    .map_err(at("controller"))?;
            if on {
                law = law.with_force_loop(force_loop()?);
            }
            SpatialLaw::JointSpace(law)
        }
        ResolvedController::Operational {
            alpha,
            force_loop: on,
            ..
        } => {
            let task = |d: &[f64; 6]| Matrix6::from_diagonal(&SVector::<f64, 6>::from(*d));
            let kp = [task(&gains.k_p_task[0]), task(&gains.k_p_task[1])];
            let mut law =
                TaskSpaceFiltering::on_arms(kp, Damping::Joint(per_arm(|a| &a.k_d)), alpha)
                    .map_err(at("controller"))?;
            if N > 6 {
                law = law
                    .with_posture(per_arm(|a| &a.k_n))
                    .map_err(at("controller"))?;
            }
            if on {
                law = law.with_force_loop(force_loop()?);
            }
            SpatialLaw::TaskSpace(law)
        }
        _ => return Err(crate::whole_arm_gains::not_whole_arms()),
    })
}

/// The arms as the plants see them on the whole arms: each full model with its braked prismatic
/// joints (the 7-axis slide) locked at their values, at rest at `q0` (their `N` revolute joints).
pub fn whole_arm_plants<const N: usize>(cell: &Cell, q0: &Pair<N>) -> Vec<sim::ArmPlant> {
    (0..cell.arms.len())
        .map(|k| {
            let full = &cell.arms[k].model;
            let slides: Vec<(usize, f64)> = cell.arms[k]
                .braked
                .iter()
                .copied()
                .filter(|&(j, _)| full.joints[j].kind == robot::model::JointKind::Prismatic)
                .collect();
            let model = robot::lock_joints(full, &slides).expect("the cell's brakes are valid");
            crate::spec::plant_arm(&cell.arms[k], &model, q0[k].as_slice())
        })
        .collect()
}

/// The set-up of a spatial regulation run on arms of `N` joints: the true spatial cell, the
/// start, the controller (its own model of the dynamics) following the task, the plant
/// configuration.
#[derive(Debug, Clone)]
pub struct SpatialSetup<const N: usize = 6> {
    pub truth: SpatialCell<N>,
    pub q0: Pair<N>,
    pub law: SpatialTasked<N>,
    pub config: PlantConfig,
    /// The object's true mass, kg.
    pub object_mass: f64,
    /// The cell's planar set-up's plane and start: the whole-arm figures project on the plane
    /// and the log's `/reference` holds the start ([`whole_arm_planar`]).
    pub plane: PlanarFrame,
    pub start: PlanarCooperative,
}

/// The planar set-up the whole-arm scenarios still need (the internal wrench's projection on
/// the cell's plane, the planar start as the log's reference), after the two-arm check of their
/// laws, so that a cell of another number of arms hears about that first.
pub fn whole_arm_planar(variant: &Variant) -> Result<&cell::PlanarSetup, InputError> {
    let cell = &*variant.cell;
    control::two_arms(&cell.arms).map_err(|e| variant.input_error("cell", e.to_string()))?;
    cell.planar()
}

impl<const N: usize> SpatialSetup<N> {
    pub fn new(variant: &Variant) -> Result<Self, InputError> {
        let (spec, cell) = (&variant.spec, &*variant.cell);
        let bad = |field: &str, e: String| variant.input_error(field, e);
        let planar = whole_arm_planar(variant)?;
        let truth = SpatialCell::<N>::from_cell(cell).map_err(|e| bad("cell", e.to_string()))?;
        let q0 = truth.from_full(&cell.start_config.q_full);
        let resolved = &variant.controller;
        let estimates = resolved
            .estimates()
            .ok_or_else(|| bad("controller.kind", "not a regulation law".into()))?;
        let law = spatial_law(resolved).map_err(|(f, e)| bad(f, e.to_string()))?;
        let object_mass = match spec.object {
            ObjectSpec::Rigid { mass, .. } => mass,
            _ => 0.0,
        };
        let model = truth.with_scaled_dynamics(&estimates.arm_mass);
        let reg = SpatialRegulator::new(
            model,
            law,
            &q0,
            estimates.object_mass.unwrap_or(object_mass),
        )
        .map_err(|e| bad("controller", e.to_string()))?;
        let task = spatial_task(spec, &reg);
        Ok(Self {
            config: spec.plant_config(whole_arm_plants(cell, &q0), spec.object.model()),
            law: SpatialTasked::new(reg, task),
            truth,
            q0,
            object_mass,
            plane: planar.plane,
            start: planar.start,
        })
    }

    /// The predictor's equilibrium at the task's goal (the true cell, the plants' object).
    pub fn predict(&self, law: &SpatialTasked<N>) -> Result<Predicted<N>, ControlError> {
        let mut reg = law.law.clone();
        reg.set_reference(law.goal())?;
        let mut kin = SpatialKinematics::<N>::zeros();
        self.truth
            .kinematics(&mut self.truth.workspace(), &self.q0, &mut kin);
        let held = self.config.object.held_object(&kin.pose[0], &kin.pose[1]);
        let object = match &held {
            Some(h) => SpatialObject::Held(h.as_ref()),
            None => SpatialObject::Rigid {
                mass: self.object_mass,
                rest: kin.pose,
            },
        };
        let guess = *reg.joint_references();
        let ss = predict_spatial(&mut reg, &self.truth, &object, &guess)?;
        // The law's errors at the equilibrium (its telemetry).
        let at_rest: Pair<N> = std::array::from_fn(|_| SVector::zeros());
        reg.torque_at(&ss.q, &at_rest, &ss.wrench)?;
        Ok(Predicted {
            state: ss,
            telemetry: *reg.telemetry(),
        })
    }
}

/// The predictor's equilibrium and the law's telemetry there.
#[derive(Debug, Clone)]
pub struct Predicted<const N: usize = 6> {
    pub state: control::spatial_steady_state::SpatialSteadyState<N>,
    pub telemetry: Telemetry,
}

/// The predictor's steady state of a spatial variant at its goal, without running it (what its
/// run's `predicted` holds).
pub fn predict_steady(variant: &Variant) -> Result<Steady, RunError> {
    crate::whole_arm_gains::on_whole_arm_joints!(variant, predict_steady_on(variant))
}

fn predict_steady_on<const N: usize>(variant: &Variant) -> Result<Steady, RunError> {
    let spec = &variant.spec;
    let setup = SpatialSetup::<N>::new(variant)?;
    let p = setup
        .predict(&setup.law)
        .map_err(|error| RunError::Control {
            variant: spec.name.clone(),
            time: 0.0,
            error,
        })?;
    Ok(steady(
        &sample(&p.state.internal(), &p.telemetry, &setup.plane),
        &setup.plane,
        &setup.truth,
    ))
}

/// The `[spatial]` phases from the start of `reg` (its grasp frames: `R̄_a,0 = R_1,0`, `R̄_r = I`).
fn spatial_task<const N: usize>(spec: &RunSpec, reg: &SpatialRegulator<N>) -> SpatialTask {
    let x = reg.reference();
    let frames = reg.grasp().frames;
    let r1 = x[0].rotation * frames[0];
    let r2 = x[1].rotation * frames[1];
    let p_a = (x[0].translation.vector + x[1].translation.vector) * 0.5;
    let p_r1 = r1.inverse() * (x[1].translation.vector - x[0].translation.vector);
    let phases = spec
        .spatial
        .as_ref()
        .map(|s| s.phases.iter().map(SpatialPhase::from).collect())
        .unwrap_or_default();
    SpatialTask {
        absolute: Isometry3::from_parts(
            Translation3::from(p_a),
            cooperative::absolute_pose::absolute_orientation(&r1, &r2),
        ),
        relative: Isometry3::from_parts(Translation3::from(p_r1), r1.inverse() * r2),
        phases,
    }
}

/// Values summed over the window: `h_int` (6, W), task errors (12), joint errors (a slot of
/// [`MAX_JOINTS`] per arm, its first `N` used), and `h_int`'s planar projection (3: for the
/// spread of the planar components).
const SUMS: usize = PLANAR + 3;
/// Where arm `k`'s joint errors start among the sums.
const fn joints_of(k: usize) -> usize {
    18 + MAX_JOINTS * k
}
/// Where the planar projection starts.
const PLANAR: usize = joints_of(2);
/// The entries whose spread over the window is kept: `h_int` in W, then its planar projection.
const SPREAD: [usize; 9] = [0, 1, 2, 3, 4, 5, PLANAR, PLANAR + 1, PLANAR + 2];

fn sample(world: &nalgebra::Vector6<f64>, t: &Telemetry, plane: &PlanarFrame) -> [f64; SUMS] {
    let mut v = [0.0; SUMS];
    v[..6].copy_from_slice(world.as_slice());
    v[6..18].copy_from_slice(&t.task_error[..12]);
    for k in 0..2 {
        v[joints_of(k)..joints_of(k) + MAX_JOINTS].copy_from_slice(&t.joint_error[k]);
    }
    let planar = plane.wrench(
        &world.fixed_rows::<3>(0).into_owned(),
        &world.fixed_rows::<3>(3).into_owned(),
    );
    v[PLANAR..].copy_from_slice(planar.as_slice());
    v
}

/// The joint errors of both arms' `n` joints out of the sums `v`: arm 1's, then arm 2's.
fn joint_errors(v: &[f64], n: usize) -> Vec<f64> {
    (0..2)
        .flat_map(|k| v[joints_of(k)..joints_of(k) + n].iter().copied())
        .collect()
}

/// The common [`Steady`] figures of 6-D values: `h_int` in W and its planar projection, the
/// task errors projected on the plane (`[x, y]` of the position errors, the normal component
/// of the orientation errors: `sin(ϑ̃/2)` of a planar motion), the planar joints' errors.
fn steady<const N: usize>(v: &[f64], plane: &PlanarFrame, truth: &SpatialCell<N>) -> Steady {
    let three = |a: &[f64]| Vector3::new(a[0], a[1], a[2]);
    let mut s = Steady::default();
    s.internal_force_world.copy_from_slice(&v[..6]);
    s.internal_force_planar = plane.wrench(&three(&v[0..3]), &three(&v[3..6])).into();
    for (k, out) in [&mut s.absolute_error, &mut s.relative_error]
        .into_iter()
        .enumerate()
    {
        let e = &v[6 + 6 * k..12 + 6 * k];
        let p = plane.project(&three(&e[0..3]));
        *out = [p.x, p.y, three(&e[3..6]).dot(&plane.normal())];
    }
    for k in 0..2 {
        for (p, &j) in truth.planar_joints[k].iter().enumerate() {
            s.joint_error[3 * k + p] = v[joints_of(k) + j];
        }
    }
    s
}

/// The whole-arm dimension of the regulation experiment ([`crate::regulation`]): the laws of
/// dimension 6 on the twelve revolute joints, each tick sampled as [`sample`] (the 6-D figures
/// and the internal wrench's planar projection), and the six components over the motion.
pub(crate) struct Spatial<'a, const N: usize = 6> {
    spec: &'a RunSpec,
    setup: SpatialSetup<N>,
    law: Option<SpatialTasked<N>>,
    /// End of the motion, s, and the sums of [`SpatialFigures::motion_internal`].
    motion_until: f64,
    motion: [RmsPeakSum; 6],
}

impl<'a, const N: usize> Spatial<'a, N> {
    pub(crate) fn new(variant: &'a Variant) -> Result<Self, RunError> {
        let spec = &variant.spec;
        let setup = SpatialSetup::<N>::new(variant)?;
        Ok(Self {
            motion_until: setup.law.task().motion_time().min(spec.duration),
            motion: Default::default(),
            law: Some(setup.law.clone()),
            setup,
            spec,
        })
    }
}

impl<const N: usize> Dimension for Spatial<'_, N> {
    type Law = SpatialTasked<N>;

    fn plant_config(&self) -> &PlantConfig {
        &self.setup.config
    }

    fn take_law(&mut self) -> SpatialTasked<N> {
        self.law.take().expect("the law is taken once")
    }

    fn layout(&self) -> Layout {
        Layout {
            len: SUMS,
            force: 0..6,
            errors: 6..18,
            spread: SPREAD.to_vec(),
        }
    }

    fn sample(&self, world: &nalgebra::Vector6<f64>, telemetry: &Telemetry, out: &mut [f64]) {
        out.copy_from_slice(&sample(world, telemetry, &self.setup.plane));
    }

    /// The cell's planar start, which the log's `/reference` then holds throughout.
    fn reference(&self, _law: &SpatialTasked<N>) -> PlanarCooperative {
        self.setup.start
    }

    fn observe(&mut self, tick: &Tick) {
        // From the first tick after a step (at t = 0 the plants' wrenches are their guesses).
        if tick.time > 0.0 && tick.time <= self.motion_until + 1e-9 {
            for (sum, x) in self.motion.iter_mut().zip(tick.internal_world.iter()) {
                sum.add(*x);
            }
        }
    }

    fn figures(
        self,
        _law: &SpatialTasked<N>,
        time: f64,
        window: Window,
        header: RegulationHeader,
    ) -> Result<Figures, RunError> {
        let Window {
            mean,
            drift,
            spread,
        } = window;
        let window_std: [f64; 6] = spread[..6].try_into().expect("six components");
        // From the set-up's law, not the run's (whose inverse kinematics started from other
        // references): the prediction is the variant's alone, as `predict_steady` gives it.
        let predicted = self
            .setup
            .predict(&self.setup.law)
            .map_err(|error| RunError::Control {
                variant: self.spec.name.clone(),
                time,
                error,
            })?;
        let p = &predicted.state;
        let p_sample = sample(&p.internal(), &predicted.telemetry, &self.setup.plane);
        let mut figures = SpatialFigures {
            window_std,
            predictor_residual: p.residual,
            predictor_iterations: p.iterations,
            motion_internal: self.motion.map(|m| m.figures()),
            ..SpatialFigures::default()
        };
        figures.task_error.copy_from_slice(&mean[6..18]);
        figures.joint_error = joint_errors(&mean, N);
        figures
            .predicted_task_error
            .copy_from_slice(&p_sample[6..18]);
        figures.predicted_joint_error = joint_errors(&p_sample, N);
        figures.predicted_q = p.q.iter().flat_map(|q| q.iter().copied()).collect();
        let (plane, truth) = (&self.setup.plane, &self.setup.truth);
        Ok(Figures::Spatial {
            regulation: header.regulation(
                steady(&mean, plane, truth),
                steady(&drift, plane, truth),
                [spread[6], spread[7], spread[8]],
                steady(&p_sample, plane, truth),
            ),
            spatial: Box::new(figures),
        })
    }
}
