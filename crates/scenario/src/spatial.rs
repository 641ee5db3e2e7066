//! Spatial regulation runs (`arms = "whole"`, chapter 7's first open question): the laws of
//! ch. 4–5 of dimension 6 on `K` whole arms — `N` revolute joints each: six for the SMART-3 S
//! (the 7-axis arm's slide held by its brake at the cell's value), seven for a Panda or an
//! xArm7 (redundant: [`control::redundancy`]) — closed through the object, following the
//! `[spatial]` phases from the cell's start; the steady state of all 6(K − 1) internal
//! components over the final window and the 6-D predictor's equilibrium beside it.
//!
//! The task is the `[spatial]` phases of kinematic control read the same way
//! ([`crate::spec::SpatialPhaseSpec`]: `Δp_a`, `rot_a` in W; `Δp_r¹`, `rot_r` in frame 1), with
//! the orientations those of the grasp frames ([`control::spatial::SpatialGrasp`]: at the
//! start `R̄_1 = R_1`, `R̄_r = I`, away from the singularity of (2.27) at `ϑ_r = π`). The desired
//! end-effector poses of two arms follow: `R̄_1 = R̄_a Rot(k_r, ϑ_r/2)ᵀ`, `R̄_2 = R̄_1 R̄_r`,
//! `p_{1,2} = p_a ∓ ½ R̄_1 p_r¹`, `R_i = R̄_i S_iᵀ`. Those of `K > 2` arms
//! ([`n_arm_poses`]) move rigidly with the absolute frame (the centroid and the mean grasp
//! orientation), each grasp `squeeze` closer to the centre: `x_k = x_a x_a,0⁻¹ x̂_k,0`, with
//! `x̂_k,0` the start pose moved by `squeeze` along the line from its origin to the centre.
//!
//! Two arms need the cell's planar set-up (the internal wrench's projection on the plane, the
//! log's planar reference); three or four arms have none, and their steady state holds the
//! components in W only ([`Steady::no_plane`]).

use control::controller::MAX_JOINTS;
use control::grasp::Arms;
use control::spatial::{SpatialCooperative, SpatialKinematics};
use control::spatial_steady_state::{SpatialObject, predict_spatial};
use control::task_space_filtering::Damping;
use control::{
    ControlError, Controller, InternalForceLoop, KinetostaticFiltering, LoadDistribution,
    SpatialCell, SpatialLaw, SpatialRegulator, TaskSpaceFiltering, Telemetry,
};
use cooperative::n_arms::SpringNetwork;
use cooperative::planar::{PlanarCooperative, PlanarFrame};
use nalgebra::{Isometry3, Matrix6, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};
use ports::{Command, Measurement};
use sim::contact::ContactObject;
use sim::object::HeldObject;
use sim::{ObjectModel, PlantConfig};

use crate::InputError;
use crate::cell::Cell;
use crate::controllers::{ArmJointGains, ResolvedController};
use crate::grasp::GraspMonitor;
use crate::kinematic::{SpatialPhase, SpatialTask};
use crate::outcome::{
    Figures, InternalComponents, RmsPeakSum, RunError, SpatialFigures, Steady, Tick,
};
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

/// The desired end-effector poses of `K > 2` arms that started at `start` (W) with the
/// absolute frame at `absolute_0`, when the absolute frame is at `absolute` and each grasp has
/// moved `squeeze` (m) toward the centre `p_a,0`: `x_k = x_a x_a,0⁻¹ x̂_k,0` (module doc).
pub fn n_arm_poses<const K: usize>(
    start: &[Isometry3<f64>; K],
    absolute_0: &Isometry3<f64>,
    absolute: &Isometry3<f64>,
    squeeze: f64,
) -> [Isometry3<f64>; K] {
    let moved = absolute * absolute_0.inverse();
    let c = absolute_0.translation.vector;
    std::array::from_fn(|k| {
        let p = start[k].translation.vector;
        let closer = p + (c - p).normalize() * squeeze;
        moved * Isometry3::from_parts(Translation3::from(closer), start[k].rotation)
    })
}

/// A spatial regulator following its task: at each control instant the task's end-effector
/// poses (inverse kinematics from the last references inside the regulator), then the law.
#[derive(Debug, Clone)]
pub struct SpatialTasked<const N: usize = 6, const K: usize = 2> {
    pub law: SpatialRegulator<N, K>,
    task: SpatialTask,
    /// The end-effector poses at the start (the `K > 2` arms' task moves them).
    start: [Isometry3<f64>; K],
    held: bool,
    /// The force loop's set point (each arm's excess) and the time it rises over, s: it rises
    /// with the quintic of the task's first phase, as the squeeze of a grasp does (a step would
    /// kick the pads along the object).
    set_point: Option<(Arms<6, K>, f64)>,
}

impl<const N: usize, const K: usize> SpatialTasked<N, K> {
    pub fn new(law: SpatialRegulator<N, K>, task: SpatialTask) -> Self {
        Self {
            start: *law.reference(),
            law,
            task,
            held: false,
            set_point: None,
        }
    }

    /// The force loop's set point `h_int_d` (the law's, in full) rising over `ramp` s.
    pub fn with_set_point_ramp(mut self, h_int_d: Arms<6, K>, ramp: f64) -> Self {
        self.set_point = Some((h_int_d, ramp));
        self
    }

    /// The end-effector poses the task asks at `t`.
    pub fn poses_at(&self, t: f64) -> [Isometry3<f64>; K] {
        let (r, _) = self.task.at(t);
        if K == 2 {
            let frames = &self.law.grasp().frames;
            let x = end_effector_poses(&r, &[frames[0], frames[1]]);
            std::array::from_fn(|i| x[i])
        } else {
            let squeeze = self.task.squeeze_at(t);
            n_arm_poses(&self.start, &self.task.absolute, &r.absolute, squeeze)
        }
    }

    /// The poses at the end of the task.
    pub fn goal(&self) -> [Isometry3<f64>; K] {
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

impl<const N: usize, const K: usize> Controller for SpatialTasked<N, K> {
    fn dofs(&self) -> &[usize] {
        self.law.dofs()
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        if !self.held {
            let target = self.poses_at(m.time);
            if target != *self.law.reference() {
                self.law.set_reference(target)?;
            }
            if let (Some((h, ramp)), Some(fl)) = (&self.set_point, self.law.force_loop_mut()) {
                let s = crate::task::quintic((m.time / ramp).min(1.0)).0;
                for (d, h) in fl.h_int_d.iter_mut().zip(h) {
                    *d = h * s;
                }
            }
        }
        self.law.update(m, cmd)
    }

    fn telemetry(&self) -> &Telemetry {
        self.law.telemetry()
    }
}

/// The 6-D law of a resolved joint or operational controller on `K` arms of `N` joints from
/// the gains it was compiled with ([`whole_arm_gains`], [`ResolvedController::whole_arms`]);
/// on redundant arms the operational law with its posture stiffness `K_n`. The force loop's
/// set point `h_int_d`, each arm's desired excess (zero: no internal wrench).
pub fn spatial_law<const N: usize, const K: usize>(
    resolved: &ResolvedController,
    h_int_d: Arms<6, K>,
) -> Result<SpatialLaw<N, K>, (&'static str, ControlError)> {
    let at = |field: &'static str| move |e: ControlError| (field, e);
    let gains = resolved
        .whole_arms()
        .ok_or_else(crate::whole_arm_gains::not_whole_arms)?;
    let diagonal = |d: &[f64]| SMatrix::from_diagonal(&SVector::<f64, N>::from_column_slice(d));
    let per_arm = |f: fn(&ArmJointGains) -> &[f64]| -> [SMatrix<f64, N, N>; K] {
        std::array::from_fn(|k| diagonal(f(&gains.arms[k])))
    };
    let force_loop = || {
        let k_f = Matrix6::from_fn(|i, j| gains.k_f_matrix[i][j]);
        let mut fl = InternalForceLoop::on_arms(k_f, h_int_d).map_err(at("controller.k_f"))?;
        // A friction grasp's set point: the filter acts only on the squeeze beyond it.
        fl.filter_beyond_set_point = h_int_d[1..].iter().any(|h| h.iter().any(|v| *v != 0.0));
        Ok(fl)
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
            distribution: Some(d),
            ..
        } => {
            let kp = Matrix6::from_diagonal(&SVector::<f64, 6>::from(gains.k_p_task[0]));
            let law = LoadDistribution::on_arms(kp, per_arm(|a| &a.k_d), d.into())
                .map_err(at("controller"))?;
            SpatialLaw::LoadDistribution(law)
        }
        ResolvedController::Operational {
            alpha,
            force_loop: on,
            ..
        } => {
            let task = |d: &[f64; 6]| Matrix6::from_diagonal(&SVector::<f64, 6>::from(*d));
            let kp: [Matrix6<f64>; K] = std::array::from_fn(|k| task(&gains.k_p_task[k]));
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
pub fn whole_arm_plants<const N: usize, const K: usize>(
    cell: &Cell,
    q0: &Arms<N, K>,
) -> Vec<sim::ArmPlant> {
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

/// The set-up of a spatial regulation run on `K` arms of `N` joints: the true spatial cell,
/// the start, the controller (its own model of the dynamics) following the task, the plant
/// configuration.
#[derive(Debug, Clone)]
pub struct SpatialSetup<const N: usize = 6, const K: usize = 2> {
    pub truth: SpatialCell<N, K>,
    pub q0: Arms<N, K>,
    pub law: SpatialTasked<N, K>,
    pub config: PlantConfig,
    /// The object's true mass, kg.
    pub object_mass: f64,
    /// Two arms: the cell's planar set-up's plane and start — the whole-arm figures project on
    /// the plane and the log's `/reference` holds the start ([`whole_arm_planar`]). `None` for
    /// three arms or more.
    pub plane: Option<PlanarFrame>,
    pub start: Option<PlanarCooperative>,
    /// A contact grasp: its object, friction grasp, linearised model and set point.
    pub contact: Option<crate::grasp::ContactGrasp>,
}

/// The planar set-up the whole-arm scenarios of two arms still need (the internal wrench's
/// projection on the cell's plane, the planar start as the log's reference); `None` for `K > 2`
/// arms, whose figures are in W only.
pub fn whole_arm_planar<const K: usize>(
    variant: &Variant,
) -> Result<Option<&cell::PlanarSetup>, InputError> {
    if K == 2 {
        variant.cell.planar().map(Some)
    } else {
        Ok(None)
    }
}

/// Two arms' task is the thesis' (`p_r`, `rot_r`); three arms' or more the absolute frame and
/// the squeeze toward the centre: each phase's other fields must be zero.
fn check_phases<const K: usize>(variant: &Variant) -> Result<(), InputError> {
    let phases = (variant.spec.spatial.as_ref()).map_or(&[][..], |s| s.phases.as_slice());
    for (i, ph) in phases.iter().enumerate() {
        let at = |f: &str| format!("spatial.phases[{i}].{f}");
        if K == 2 && ph.squeeze != 0.0 {
            return Err(variant.input_error(
                &at("squeeze"),
                "a squeeze toward the centre is for three arms or more; two arms squeeze by p_r",
            ));
        }
        if K > 2 {
            for (f, v) in [("p_r", ph.p_r), ("rot_r", ph.rot_r)] {
                if v != [0.0; 3] {
                    return Err(variant.input_error(
                        &at(f),
                        format!(
                            "the relative variables of two arms; the cell has {K} arms: move \
                             the absolute frame (p_a, rot_a) and squeeze toward the centre \
                             (squeeze)"
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

impl<const N: usize, const K: usize> SpatialSetup<N, K> {
    pub fn new(variant: &Variant) -> Result<Self, InputError> {
        let (spec, cell) = (&variant.spec, &*variant.cell);
        let bad = |field: &str, e: String| variant.input_error(field, e);
        let planar = whole_arm_planar::<K>(variant)?;
        check_phases::<K>(variant)?;
        let truth = SpatialCell::<N, K>::from_cell(cell).map_err(|e| bad("cell", e.to_string()))?;
        let q0 = truth.from_full(&cell.start_config.q_full);
        let resolved = &variant.controller;
        let estimates = resolved
            .estimates()
            .ok_or_else(|| bad("controller.kind", "not a regulation law".into()))?;
        let contact = crate::grasp::ContactGrasp::of(spec, &cell.start_config.ee, &truth.gravity)
            .map_err(|(f, e)| bad(&f, e))?;
        let mut h_int_d = [SVector::<f64, 6>::zeros(); K];
        if let Some(set) = contact.as_ref().and_then(|c| c.set_point) {
            for (d, s) in h_int_d.iter_mut().zip(&set) {
                *d = *s;
            }
        }
        let law = spatial_law(resolved, h_int_d).map_err(|(f, e)| bad(f, e.to_string()))?;
        let object_mass = match (&spec.object, &contact) {
            (ObjectSpec::Rigid { mass, .. }, _) => *mass,
            (_, Some(c)) => c.object.mass_properties().mass,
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
        let ramp = task.phases.first().map_or(0.0, |ph| ph.duration);
        let law = match spec.controller.set_point {
            Some(_) if ramp > 0.0 => {
                SpatialTasked::new(reg, task).with_set_point_ramp(h_int_d, ramp)
            }
            _ => SpatialTasked::new(reg, task),
        };
        Ok(Self {
            config: spec.plant_config(
                whole_arm_plants(cell, &q0),
                match &contact {
                    Some(c) => ObjectModel::Contact(Box::new(c.object.clone())),
                    None => spec.object.model(&cell.start_config.ee),
                },
            ),
            law,
            truth,
            q0,
            object_mass,
            plane: planar.map(|p| p.plane),
            start: planar.map(|p| p.start),
            contact,
        })
    }

    /// The predictor's equilibrium at the task's goal (the true cell, the plants' object: for
    /// `K > 2` arms the spring network or the rigid object the plants hold).
    pub fn predict(&self, law: &SpatialTasked<N, K>) -> Result<Predicted<N, K>, ControlError> {
        let mut reg = law.law.clone();
        reg.set_reference(law.goal())?;
        let mut kin = SpatialKinematics::<N, K>::zeros();
        self.truth
            .kinematics(&mut self.truth.workspace(), &self.q0, &mut kin);
        let rigid = SpatialObject::Rigid {
            mass: self.object_mass,
            rest: kin.pose,
        };
        let guess = *reg.joint_references();
        let ss = if K == 2 {
            let (x1, x2) = (&kin.pose[0], &kin.pose[1]);
            let held = match &self.contact {
                Some(c) => Some(Box::new(c.equivalent.clone()) as Box<dyn HeldObject>),
                None => self.config.object.held_object(x1, x2),
            };
            let object = match &held {
                Some(h) => SpatialObject::Held(h.as_ref()),
                None => rigid,
            };
            predict_spatial(&mut reg, &self.truth, &object, &guess)?
        } else {
            let network;
            let object = match &self.config.object {
                ObjectModel::Compliant { stiffness, damping } => {
                    network = SpringNetwork::<K>::new(*stiffness, *damping, &kin.pose);
                    SpatialObject::Network(&network)
                }
                ObjectModel::Rigid { .. } => rigid,
                _ => return Err(ControlError::ArmCount { arms: K }),
            };
            predict_spatial(&mut reg, &self.truth, &object, &guess)?
        };
        // The law's errors at the equilibrium (its telemetry).
        let at_rest: Arms<N, K> = std::array::from_fn(|_| SVector::zeros());
        reg.torque_at(&ss.q, &at_rest, &ss.wrench)?;
        Ok(Predicted {
            state: ss,
            telemetry: *reg.telemetry(),
        })
    }
}

impl<const N: usize, const K: usize> SpatialSetup<N, K> {
    /// The predicted hold or slip of a contact grasp at the predictor's equilibrium `p`: its
    /// end-effector poses, the regulator's steady excesses and the object's weight.
    pub fn predicted_grasp(
        &self,
        object: &ContactObject,
        p: &control::spatial_steady_state::SpatialSteadyState<N, K>,
    ) -> Result<crate::grasp::PredictedGrasp, control::friction_grasp::FrictionGraspError> {
        let mut kin = SpatialKinematics::<N, K>::zeros();
        (self.truth).kinematics(&mut self.truth.workspace(), &p.q, &mut kin);
        let [x1, x2] = kin.pose[..] else {
            return Err(control::friction_grasp::FrictionGraspError::TooFewPads { pads: K });
        };
        let grasp = crate::grasp::friction_grasp(object, &[x1, x2])?;
        let mass = object.mass_properties().mass;
        let h_ext = crate::grasp::load(mass, &self.truth.gravity, &Vector3::zeros());
        let excess = [p.excess[0], p.excess[1]];
        crate::grasp::PredictedGrasp::of(&grasp, &h_ext, &excess)
    }
}

/// The predictor's equilibrium and the law's telemetry there.
#[derive(Debug, Clone)]
pub struct Predicted<const N: usize = 6, const K: usize = 2> {
    pub state: control::spatial_steady_state::SpatialSteadyState<N, K>,
    pub telemetry: Telemetry,
}

impl<const N: usize, const K: usize> Predicted<N, K> {
    /// The 6(K − 1) internal components at the equilibrium: arm 2's excess, then arm 3's, …
    /// (for two arms `h_int`).
    pub fn internal(&self) -> Vec<f64> {
        (self.state.excess[1..].iter())
            .flat_map(|x| x.iter().copied())
            .collect()
    }

    /// The figures of [`sample`] at the equilibrium.
    fn sample(&self, plane: Option<&PlanarFrame>) -> Vec<f64> {
        let mut v = vec![0.0; Sums::<K>::LEN];
        sample::<K>(&self.internal(), &self.telemetry, plane, &mut v);
        v
    }
}

/// The predictor's steady state of a spatial variant at its goal, without running it (what its
/// run's `predicted` holds).
pub fn predict_steady(variant: &Variant) -> Result<Steady, RunError> {
    crate::whole_arm_gains::on_whole_arm_joints!(variant, predict_steady_on(variant))
}

fn predict_steady_on<const N: usize, const K: usize>(
    variant: &Variant,
) -> Result<Steady, RunError> {
    let spec = &variant.spec;
    let setup = SpatialSetup::<N, K>::new(variant)?;
    let p = setup
        .predict(&setup.law)
        .map_err(|error| RunError::Control {
            variant: spec.name.clone(),
            time: 0.0,
            error,
        })?;
    let plane = setup.plane.as_ref();
    Ok(steady(&p.sample(plane), plane, &setup.truth))
}

/// The `[spatial]` phases from the start of `reg` (its grasp frames: `R̄_a,0 = R_1,0`,
/// `R̄_r = I`). For `K > 2` arms the absolute frame is the centroid and the mean grasp
/// orientation ([`SpatialCooperative`]); the relative variables are not read.
fn spatial_task<const N: usize, const K: usize>(
    spec: &RunSpec,
    reg: &SpatialRegulator<N, K>,
) -> SpatialTask {
    let x = reg.reference();
    let frames = reg.grasp().frames;
    let phases = spec
        .spatial
        .as_ref()
        .map(|s| s.phases.iter().map(SpatialPhase::from).collect())
        .unwrap_or_default();
    if K != 2 {
        let c = SpatialCooperative::of(x, reg.grasp());
        return SpatialTask {
            absolute: Isometry3::from_parts(Translation3::from(c.p_a), c.r_a),
            relative: Isometry3::identity(),
            phases,
        };
    }
    let r1 = x[0].rotation * frames[0];
    let r2 = x[1].rotation * frames[1];
    let p_a = (x[0].translation.vector + x[1].translation.vector) * 0.5;
    let p_r1 = r1.inverse() * (x[1].translation.vector - x[0].translation.vector);
    SpatialTask {
        absolute: Isometry3::from_parts(
            Translation3::from(p_a),
            cooperative::absolute_pose::absolute_orientation(&r1, &r2),
        ),
        relative: Isometry3::from_parts(Translation3::from(p_r1), r1.inverse() * r2),
        phases,
    }
}

/// Where the values summed over the window sit for `K` arms: the 6(K − 1) internal components
/// (W), the task errors `[e_a, e_r,2, …]` (6K), joint errors (a slot of [`MAX_JOINTS`] per arm,
/// its first `N` used), and for two arms `h_int`'s planar projection (3: for the spread of the
/// planar components; zero for more arms). For two arms the layout is the one the two-arm runs
/// have always had.
struct Sums<const K: usize>;

impl<const K: usize> Sums<K> {
    const FORCE: usize = 6 * (K - 1);
    const ERRORS: usize = Self::FORCE + 6 * K;
    /// Where the planar projection starts.
    const PLANAR: usize = Self::joints_of(K);
    const LEN: usize = Self::PLANAR + 3;

    /// Where arm `k`'s joint errors start.
    const fn joints_of(k: usize) -> usize {
        Self::ERRORS + MAX_JOINTS * k
    }

    /// The entries whose spread over the window is kept: the internal components in W, then
    /// (two arms) their planar projection.
    fn spread() -> Vec<usize> {
        let planar = if K == 2 { 3 } else { 0 };
        (0..Self::FORCE)
            .chain(Self::PLANAR..Self::PLANAR + planar)
            .collect()
    }
}

/// One tick's figures of [`Sums`] into `v`, from the internal components `world` (W) and the
/// law's telemetry; the planar projection on `plane` (two arms).
fn sample<const K: usize>(
    world: &[f64],
    t: &Telemetry,
    plane: Option<&PlanarFrame>,
    v: &mut [f64],
) {
    let force = Sums::<K>::FORCE;
    v[..force].copy_from_slice(&world[..force]);
    v[force..Sums::<K>::ERRORS].copy_from_slice(&t.task_error[..6 * K]);
    for k in 0..K {
        let at = Sums::<K>::joints_of(k);
        v[at..at + MAX_JOINTS].copy_from_slice(&t.joint_error[k]);
    }
    if let Some(plane) = plane {
        let three = |a: &[f64]| Vector3::new(a[0], a[1], a[2]);
        let planar = plane.wrench(&three(&world[0..3]), &three(&world[3..6]));
        v[Sums::<K>::PLANAR..].copy_from_slice(planar.as_slice());
    }
}

/// The joint errors of the arms' `n` joints out of the sums `v`: arm 1's, then arm 2's, …
fn joint_errors<const K: usize>(v: &[f64], n: usize) -> Vec<f64> {
    (0..K)
        .flat_map(|k| {
            let at = Sums::<K>::joints_of(k);
            v[at..at + n].iter().copied()
        })
        .collect()
}

/// The common [`Steady`] figures of 6-D values: the internal components in W and, with a
/// plane (two arms), `h_int`'s planar projection, the task errors projected on the plane
/// (`[x, y]` of the position errors, the normal component of the orientation errors:
/// `sin(ϑ̃/2)` of a planar motion), the planar joints' errors.
fn steady<const N: usize, const K: usize>(
    v: &[f64],
    plane: Option<&PlanarFrame>,
    truth: &SpatialCell<N, K>,
) -> Steady {
    let mut s = Steady {
        internal_force_world: InternalComponents::of(&v[..Sums::<K>::FORCE]),
        ..Steady::default()
    };
    let (Some(plane), Ok(maps)) = (plane, truth.planar_joints()) else {
        s.no_plane = true;
        return s;
    };
    let three = |a: &[f64]| Vector3::new(a[0], a[1], a[2]);
    s.internal_force_planar = plane.wrench(&three(&v[0..3]), &three(&v[3..6])).into();
    for (k, out) in [&mut s.absolute_error, &mut s.relative_error]
        .into_iter()
        .enumerate()
    {
        let e = &v[6 + 6 * k..12 + 6 * k];
        let p = plane.project(&three(&e[0..3]));
        *out = [p.x, p.y, three(&e[3..6]).dot(&plane.normal())];
    }
    for (k, maps) in maps.iter().enumerate().take(2) {
        for (p, &j) in maps.iter().enumerate() {
            s.joint_error[3 * k + p] = v[Sums::<K>::joints_of(k) + j];
        }
    }
    s
}

/// The whole-arm dimension of the regulation experiment ([`crate::regulation`]): the laws of
/// dimension 6 on the arms' revolute joints, each tick sampled as [`sample`] (the 6-D figures
/// and, for two arms, the internal wrench's planar projection), and the internal components
/// over the motion.
pub(crate) struct Spatial<'a, const N: usize = 6, const K: usize = 2> {
    spec: &'a RunSpec,
    setup: SpatialSetup<N, K>,
    law: Option<SpatialTasked<N, K>>,
    /// End of the motion, s, and the sums of [`SpatialFigures::motion_internal`].
    motion_until: f64,
    motion: Vec<RmsPeakSum>,
    /// A contact grasp's pads, watched tick by tick.
    grasp: Option<GraspMonitor>,
}

impl<'a, const N: usize, const K: usize> Spatial<'a, N, K> {
    pub(crate) fn new(variant: &'a Variant) -> Result<Self, RunError> {
        let spec = &variant.spec;
        let setup = SpatialSetup::<N, K>::new(variant)?;
        let window = spec.duration - spec.steady_state_window;
        Ok(Self {
            motion_until: setup.law.task().motion_time().min(spec.duration),
            motion: vec![RmsPeakSum::default(); Sums::<K>::FORCE],
            grasp: (setup.contact.as_ref()).map(|_| GraspMonitor::new(K, window)),
            law: Some(setup.law.clone()),
            setup,
            spec,
        })
    }
}

impl<const N: usize, const K: usize> Dimension for Spatial<'_, N, K> {
    type Law = SpatialTasked<N, K>;

    fn plant_config(&self) -> &PlantConfig {
        &self.setup.config
    }

    fn take_law(&mut self) -> SpatialTasked<N, K> {
        self.law.take().expect("the law is taken once")
    }

    fn layout(&self) -> Layout {
        Layout {
            len: Sums::<K>::LEN,
            force: 0..Sums::<K>::FORCE,
            errors: Sums::<K>::FORCE..Sums::<K>::ERRORS,
            spread: Sums::<K>::spread(),
        }
    }

    fn sample(&self, world: &InternalComponents, telemetry: &Telemetry, out: &mut [f64]) {
        sample::<K>(world, telemetry, self.setup.plane.as_ref(), out);
    }

    /// The cell's planar start (two arms), which the log's `/reference` then holds throughout.
    fn reference(&self, _law: &SpatialTasked<N, K>) -> Option<PlanarCooperative> {
        self.setup.start
    }

    fn observe(&mut self, tick: &Tick) {
        if let (Some(monitor), Some(c)) = (&mut self.grasp, &self.setup.contact) {
            monitor.observe(tick.time, tick.truth, &c.object);
        }
        // From the first tick after a step (at t = 0 the plants' wrenches are their guesses).
        if tick.time > 0.0 && tick.time <= self.motion_until + 1e-9 {
            for (sum, x) in self.motion.iter_mut().zip(tick.internal_world.iter()) {
                sum.add(*x);
            }
        }
    }

    fn figures(
        self,
        _law: &SpatialTasked<N, K>,
        time: f64,
        window: Window,
        header: RegulationHeader,
    ) -> Result<Figures, RunError> {
        let Window {
            mean,
            drift,
            spread,
        } = window;
        let force = Sums::<K>::FORCE;
        let window_std = spread[..force].to_vec();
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
        let (plane, truth) = (self.setup.plane.as_ref(), &self.setup.truth);
        let p = &predicted.state;
        let p_sample = predicted.sample(plane);
        let errors = force..Sums::<K>::ERRORS;
        let figures = SpatialFigures {
            window_std,
            predictor_residual: p.residual,
            predictor_iterations: p.iterations,
            motion_internal: self.motion.iter().map(|m| m.figures()).collect(),
            task_error: mean[errors.clone()].to_vec(),
            joint_error: joint_errors::<K>(&mean, N),
            predicted_task_error: p_sample[errors].to_vec(),
            predicted_joint_error: joint_errors::<K>(&p_sample, N),
            predicted_q: p.q.iter().flat_map(|q| q.iter().copied()).collect(),
            grasp: match (&self.grasp, &self.setup.contact) {
                (Some(monitor), Some(c)) => Some(
                    monitor.figures(self.setup.predicted_grasp(&c.object, p).map_err(|e| {
                        RunError::Analysis {
                            variant: self.spec.name.clone(),
                            reason: format!("the friction grasp's prediction: {e}"),
                        }
                    })?),
                ),
                _ => None,
            },
        };
        // The planar components' spread (two arms; zero without a plane).
        let planar_std = match plane {
            Some(_) => [spread[force], spread[force + 1], spread[force + 2]],
            None => [0.0; 3],
        };
        Ok(Figures::Spatial {
            regulation: header.regulation(
                steady(&mean, plane, truth),
                steady(&drift, plane, truth),
                planar_std,
                steady(&p_sample, plane, truth),
            ),
            spatial: Box::new(figures),
        })
    }
}
