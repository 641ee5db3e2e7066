//! The laws of dimension 6 on redundant arms: the two Franka Pandas of
//! `scenarios/panda-cell.toml` on all seven joints each, toward a squeeze out of the plane —
//! (4.5) with the dynamically consistent inverse and its posture term `Nᵀ K_p q̃`, (5.20) with
//! the posture term `Nᵀ K_n q̃` ([`control::redundancy`]). The gains are panda-squeeze's
//! (`scenarios/panda-squeeze.toml`), carried to the seven joints by the inertia rule of
//! [`control::spatial_gains`] and to the six task axes as on the SMART-3 S cell.

#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};

use control::redundancy::Redundancy;
use control::spatial::SpatialKinematics;
use control::spatial_gains::{inertia_matched_gains, posture_gains};
use control::spatial_steady_state::{SpatialObject, SpatialSteadyState, predict_spatial};
use control::task_space_filtering::Damping;
use control::{
    ControlError, Controller, KinetostaticFiltering, Pair, SpatialCell, SpatialLaw,
    SpatialRegulator, TaskSpaceFiltering, Telemetry,
};
use cooperative::held_object::Spring;
use nalgebra::{Isometry3, SVector, Translation3, Unit, UnitQuaternion, Vector3};
use ports::{Command, Measurement};
use scenario::closed_loop::ClosedLoop;
use scenario::controllers::ResolvedController;
use scenario::sampling::{Sampling, VelocitySource};
use scenario::{Cell, Scenario, Variant};

/// The Panda's joints.
const N: usize = 7;
/// The elbow, `panda_joint4`, among the seven.
const ELBOW: usize = 3;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// panda-squeeze's variant `name` on `plant`, compiled (its cell, its resolved gains).
fn variant(name: &str, plant: &str) -> Variant {
    let file = root().join("scenarios/panda-squeeze.toml");
    let s = Scenario::from_file(&file, &[format!("plant.kind=\"{plant}\"")]).unwrap();
    let spec = s.runs.into_iter().find(|r| r.name == name).unwrap();
    Variant::compile(&spec, &file, &root().join("models")).unwrap()
}

fn spatial(cell: &Cell) -> (SpatialCell<N>, Pair<N>) {
    let spatial = SpatialCell::<N>::from_cell(cell).unwrap();
    let q0 = spatial.from_full(&cell.start_config.q_full);
    (spatial, q0)
}

/// The law of a compiled joint or operational variant on the seven joints: its planar joint
/// gains on joints 2, 4, 6 and their inertia-matched values on the others; the operational
/// law's task gains as on the SMART-3 S cell ([`scenario::whole_arm_gains::spatial_task_gain`])
/// and, with `posture`, the posture stiffness of [`posture_gains`].
fn law(v: &Variant, spatial: &SpatialCell<N>, q0: &Pair<N>, posture: bool) -> SpatialLaw<N> {
    match &v.controller {
        ResolvedController::Joint {
            k_p, k_d, alpha, ..
        } => {
            let (kp, kd) =
                inertia_matched_gains(spatial, q0, &k_p.per_arm(2), &k_d.per_arm(2)).unwrap();
            let law = KinetostaticFiltering::<6, N>::on_arms(kp, kd, *alpha).unwrap();
            SpatialLaw::JointSpace(if posture { law } else { law.without_posture() })
        }
        ResolvedController::Operational {
            k_p_absolute,
            k_p_relative,
            k_d_joint,
            alpha,
            ..
        } => {
            let (_, kd) =
                inertia_matched_gains(spatial, q0, &[[1.0; 3]; 2], &k_d_joint.per_arm(2)).unwrap();
            let kp = [k_p_absolute, k_p_relative].map(scenario::whole_arm_gains::spatial_task_gain);
            let law = TaskSpaceFiltering::<6, N>::on_arms(kp, Damping::Joint(kd), *alpha).unwrap();
            SpatialLaw::TaskSpace(if posture {
                law.with_posture(posture_gains(spatial, q0, &kd)).unwrap()
            } else {
                law
            })
        }
        other => panic!("a joint or operational variant, not {other:?}"),
    }
}

/// A squeeze out of the plane from the start poses `x`: 5 mm along the object's axis, the
/// object centre 0.05 m out of the plane (+x_W) and turned by 0.1 rad about the vertical.
fn goal(x: &[Isometry3<f64>; 2]) -> [Isometry3<f64>; 2] {
    let (p1, p2) = (x[0].translation.vector, x[1].translation.vector);
    let c = nalgebra::Point3::from((p1 + p2) * 0.5);
    let axis: Unit<Vector3<f64>> = Unit::new_normalize(p2 - p1);
    let absolute = Isometry3::from_parts(
        Translation3::new(0.05, 0.0, 0.0),
        UnitQuaternion::identity(),
    ) * Isometry3::rotation_wrt_point(
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.1),
        c,
    );
    [-1.0, 1.0].map(|side: f64| {
        let k = if side < 0.0 { 0 } else { 1 };
        absolute * Translation3::from(-axis.into_inner() * side * 0.0025) * x[k]
    })
}

/// The compliant spring panda-squeeze holds, at rest in the start poses.
fn spring(v: &Variant) -> Spring {
    let arms = scenario::spatial::whole_arm_plants(&v.cell, &spatial(&v.cell).1);
    match v
        .spec
        .plant_config(arms, v.spec.object.model(&v.cell.start_config.ee))
        .object
    {
        sim::ObjectModel::Compliant { stiffness, damping } => {
            let start = &v.cell.start_config;
            Spring::new(stiffness, damping, &start.ee[0], &start.ee[1])
        }
        other => panic!(
            "panda-squeeze's {} holds a spring, not {other:?}",
            v.spec.name
        ),
    }
}

/// The regulator of `law` from the start toward [`goal`], and its predicted equilibrium.
fn squeezing(
    spatial: &SpatialCell<N>,
    law: SpatialLaw<N>,
    q0: &Pair<N>,
    object: &Spring,
) -> (SpatialRegulator<N>, SpatialSteadyState<N>) {
    let mut reg = SpatialRegulator::new(spatial.clone(), law, q0, 0.0).unwrap();
    reg.set_reference(goal(reg.reference())).unwrap();
    let predicted = predict_spatial(
        &mut reg.clone(),
        spatial,
        &SpatialObject::Held(object),
        reg.joint_references(),
    )
    .unwrap();
    (reg, predicted)
}

/// The largest static torque residual `τ(q) − g(q) − Jᵀ h` of `reg`'s law at `q` holding
/// `object` (N·m).
fn static_residual(reg: &mut SpatialRegulator<N>, object: &Spring, q: &Pair<N>) -> f64 {
    use cooperative::held_object::HeldObject;
    let truth = reg.cell().clone();
    let mut kin = SpatialKinematics::<N>::zeros();
    truth.kinematics(&mut truth.workspace(), q, &mut kin);
    let zero = nalgebra::Vector6::zeros();
    let h = object.wrenches(&kin.pose[0], &kin.pose[1], &zero, &zero);
    let tau = reg.torque_at(q, &[SVector::zeros(); 2], &h).unwrap();
    (0..2)
        .map(|i| (tau[i] - kin.gravity[i] - kin.jacobian[i].tr_mul(&h[i])).amax())
        .fold(0.0, f64::max)
}

/// At the equilibrium of each law with its posture term, the same law without the term is in
/// equilibrium too (static residual below the predictor's 1e-9 N·m): the term's torque
/// `Nᵀ τ_n` vanishes there and `x = h` holds, so the internal wrench is the one the law
/// without it holds in that configuration. For the operational law, whose end-effector statics
/// `x(e_t) = h` do not involve the joints, two different posture stiffnesses move the joints
/// along the self-motion and leave the internal wrench unchanged to 1e-9.
#[test]
fn the_posture_term_changes_no_internal_wrench_at_equilibrium() {
    for name in ["joint-a1", "operational-a1"] {
        let v = variant(name, "reference");
        let (spatial, q0) = spatial(&v.cell);
        let object = spring(&v);
        let (reg, with) = squeezing(&spatial, law(&v, &spatial, &q0, true), &q0, &object);
        assert!(with.residual < 1e-9, "{name}: {}", with.residual);
        // The posture torque at the equilibrium: Nᵀ τ_n = 0.
        let mut kin = SpatialKinematics::<N>::zeros();
        spatial.kinematics(&mut spatial.workspace(), &with.q, &mut kin);
        let mass = kin.mass.unwrap();
        let q_d = reg.joint_references();
        for i in 0..2 {
            let r = Redundancy::at(i, &with.q[i], &kin.jacobian[i], &mass[i]).unwrap();
            let stiffness = match reg.law() {
                SpatialLaw::JointSpace(l) => l.kp[i],
                SpatialLaw::TaskSpace(l) => l.posture.unwrap()[i],
                SpatialLaw::LoadDistribution(_) => unreachable!("the scenario's laws filter"),
            };
            let tau_n = stiffness * (q_d[i] - with.q[i]);
            let posture = r.posture(&tau_n);
            eprintln!(
                "{name} arm {i}: Nᵀτ_n {:.2e} of τ_n {:.2e}, q − q_d {:.2e}",
                posture.amax(),
                tau_n.amax(),
                (with.q[i] - q_d[i]).amax()
            );
            assert!(posture.amax() < 1e-9, "{name} arm {i}: {posture:?}");
        }
        let mut without =
            SpatialRegulator::new(spatial.clone(), law(&v, &spatial, &q0, false), &q0, 0.0)
                .unwrap();
        without.set_reference(*reg.reference()).unwrap();
        let residual = static_residual(&mut without, &object, &with.q);
        eprintln!("{name}: the law without the term at the equilibrium: residual {residual:.2e}");
        assert!(residual < 1e-9, "{name}: {residual}");
    }
    // Two posture stiffnesses: the operational law's K_n, and K_n with the elbow's ten times
    // stiffer and the base's ten times softer.
    let v = variant("operational-a1", "reference");
    let (spatial, q0) = spatial(&v.cell);
    let object = spring(&v);
    let (_, a) = squeezing(&spatial, law(&v, &spatial, &q0, true), &q0, &object);
    let mut other = law(&v, &spatial, &q0, true);
    if let SpatialLaw::TaskSpace(l) = &mut other {
        let k = l.posture.as_mut().unwrap();
        for arm in k.iter_mut() {
            arm[(ELBOW, ELBOW)] *= 10.0;
            arm[(0, 0)] *= 0.1;
        }
    }
    let (_, b) = squeezing(&spatial, other, &q0, &object);
    let moved = (0..2).map(|i| (a.q[i] - b.q[i]).amax()).fold(0.0, f64::max);
    let dh = (a.internal() - b.internal()).amax();
    eprintln!("two posture stiffnesses: joints apart by {moved:.2e} rad, h_int by {dh:.2e}");
    // Measured 8.3e-5 rad (the squeeze deflects the joints by 2e-3 rad), seven orders above the
    // predictor's accuracy in q (its 1e-9 N·m residual over joint stiffnesses of 1e2–1e3).
    assert!(
        moved > 1e-5,
        "the posture stiffness moved the joints by {moved}"
    );
    assert!(dh < 1e-9, "h_int {:?} vs {:?}", a.internal(), b.internal());
}

/// A regulator whose reference moves from `from` to its goal on a quintic over `duration` s,
/// then stays; it records the elbow's distance to its limits.
struct Ramped {
    inner: SpatialRegulator<N>,
    from: [Isometry3<f64>; 2],
    goal: [Isometry3<f64>; 2],
    duration: f64,
    elbow_limits: [(f64, f64); 2],
    /// The smallest distance of each elbow to its limits over the run, rad.
    elbow_margin: [f64; 2],
}

impl Controller for Ramped {
    fn dofs(&self) -> &[usize] {
        self.inner.dofs()
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        let u = (m.time / self.duration).clamp(0.0, 1.0);
        let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let target = [0, 1].map(|i| self.from[i].lerp_slerp(&self.goal[i], s));
        self.inner.set_reference(target)?;
        for i in 0..2 {
            let (lo, hi) = self.elbow_limits[i];
            let q = m.arms[i].q[ELBOW];
            self.elbow_margin[i] = self.elbow_margin[i].min(q - lo).min(hi - q);
        }
        self.inner.update(m, cmd)
    }

    fn telemetry(&self) -> &Telemetry {
        self.inner.telemetry()
    }
}

/// On both plants, each law with its posture term settles where its predictor says (joints to
/// 1e-6 rad, the internal wrench within 1 % or 0.05 N / 0.005 N·m, the plants within 0.5 %),
/// and the elbows stay at least 0.9 rad from their limits over the run (they start 0.958 rad
/// above the lower one); the operational law without the term settles on the same internal
/// wrench while its joints drift along the self-motion, away from the posture.
#[test]
fn the_redundant_laws_settle_on_their_predictor_and_keep_the_elbows_from_their_limits() {
    for (name, posture) in [
        ("joint-a1", true),
        ("operational-a1", true),
        ("operational-a1", false),
    ] {
        let mut per_plant = Vec::new();
        for plant in ["reference", "rapier"] {
            let v = variant(name, plant);
            let (spatial, q0) = spatial(&v.cell);
            let object = spring(&v);
            let (reg, predicted) = if posture {
                squeezing(&spatial, law(&v, &spatial, &q0, true), &q0, &object)
            } else {
                // The law without the term has no single equilibrium: the one with it is one.
                let (_, p) = squeezing(&spatial, law(&v, &spatial, &q0, true), &q0, &object);
                let mut reg =
                    SpatialRegulator::new(spatial.clone(), law(&v, &spatial, &q0, false), &q0, 0.0)
                        .unwrap();
                reg.set_reference(goal(reg.reference())).unwrap();
                (reg, p)
            };
            let full = &v.cell.arms[0].model;
            let elbow = spatial.joints[0][ELBOW];
            let limits = (
                full.joints[elbow].limits.lower,
                full.joints[elbow].limits.upper,
            );
            let mut kin = SpatialKinematics::<N>::zeros();
            spatial.kinematics(&mut spatial.workspace(), &q0, &mut kin);
            let arms = scenario::spatial::whole_arm_plants(&v.cell, &q0);
            let config = v
                .spec
                .plant_config(arms, v.spec.object.model(&v.cell.start_config.ee));
            let period = ports::CONTROL_PERIOD;
            let controller = Ramped {
                goal: *reg.reference(),
                inner: reg,
                from: kin.pose,
                duration: 1.0,
                elbow_limits: [limits; 2],
                elbow_margin: [f64::INFINITY; 2],
            };
            let mut lp = ClosedLoop::new(
                v.spec.plant.kind.build(&config).unwrap(),
                Box::new(controller),
                Sampling::new(VelocitySource::Exact, 0, period),
                period,
            );
            for _ in 0..3000 {
                lp.step().unwrap();
            }
            let h = [lp.plant.truth().wrench[0], lp.plant.truth().wrench[1]];
            let q = [0, 1]
                .map(|k| SVector::<f64, N>::from_column_slice(lp.measurement.arms[k].q.as_slice()));
            let h_int = lp
                .controller
                .inner
                .inputs_at(&q, &[SVector::zeros(); 2], &h)
                .grasp
                .internal(&h);
            let dq = (0..2)
                .map(|k| (q[k] - predicted.q[k]).amax())
                .fold(0.0, f64::max);
            let margin = lp.controller.elbow_margin;
            eprintln!(
                "{name} posture {posture} on {plant}: h_int {:.4?}, predicted {:.4?}, |q − q_pred| {dq:.2e}, elbow margins {margin:.3?} (start {:.3}, {:.3})",
                h_int.as_slice(),
                predicted.internal().as_slice(),
                q0[0][ELBOW] - limits.0,
                limits.1 - q0[0][ELBOW],
            );
            for c in 0..6 {
                let (got, want) = (h_int[c], predicted.internal()[c]);
                let floor = if c < 3 { 0.05 } else { 0.005 };
                assert!(
                    (got - want).abs() <= (0.01 * want.abs()).max(floor),
                    "{name} posture {posture} on {plant}: h_int[{c}] {got} vs {want}"
                );
            }
            if posture {
                // Measured 3e-14 rad: the inverse kinematics fixes the self-motion by the
                // posture, whatever path the references took, and the run settles.
                assert!(dq < 1e-6, "{name} on {plant}: q off the predictor by {dq}");
                // Measured ≥ 0.943 rad on both plants (the start's 0.958 on the lower side).
                assert!(
                    margin.iter().all(|m| *m > 0.9),
                    "{name} on {plant}: elbow margins {margin:?}"
                );
            } else {
                // Measured 0.65 rad: without the term the wrist's rolls (joints 5 and 7) wind
                // 0.7 rad apart along the self-motion while the end effectors settle.
                assert!(dq > 0.3, "{name} without posture on {plant}: q moved {dq}");
            }
            per_plant.push(h_int);
        }
        for c in 0..6 {
            let (a, b) = (per_plant[0][c], per_plant[1][c]);
            let floor = if c < 3 { 0.05 } else { 0.005 };
            assert!(
                (a - b).abs() <= (0.005 * a.abs()).max(floor),
                "{name} posture {posture} h_int[{c}]: reference {a}, rapier {b}"
            );
        }
    }
}

/// (4.5) with α = 1 and no loop on redundant arms is the decentralised PD (4.1), since
/// `Jᵀ J̄ᵀ + Nᵀ = I`: the torques equal `K_p q̃ − K_d q̇ + ĝ` off the references, as the square
/// law's do; without the posture term they differ by `Nᵀ K_p q̃`.
#[test]
fn at_alpha_one_the_redundant_joint_law_is_the_decentralised_pd() {
    let v = variant("joint-a1", "reference");
    let (spatial, q0) = spatial(&v.cell);
    let with = law(&v, &spatial, &q0, true);
    let SpatialLaw::JointSpace(gains) = with else {
        panic!("joint-a1 is a joint-space law")
    };
    let torques = |law: SpatialLaw<N>, q: &Pair<N>, qd: &Pair<N>| {
        let mut reg = SpatialRegulator::new(spatial.clone(), law, &q0, 0.0).unwrap();
        reg.set_reference(goal(reg.reference())).unwrap();
        let q_d = *reg.joint_references();
        (
            reg.torque_at(q, qd, &[nalgebra::Vector6::zeros(); 2])
                .unwrap(),
            q_d,
        )
    };
    let q = [0, 1].map(|i| q0[i] + SVector::from_fn(|k, _| 0.01 * (k as f64 - 3.0)));
    let qd = [0, 1].map(|_| SVector::from_fn(|k, _| 0.1 * (1.0 + k as f64)));
    let (tau, q_d) = torques(with, &q, &qd);
    let (bare, _) = torques(law(&v, &spatial, &q0, false), &q, &qd);
    let mut kin = SpatialKinematics::<N>::zeros();
    spatial.kinematics(&mut spatial.workspace(), &q, &mut kin);
    for i in 0..2 {
        let pd = gains.kp[i] * (q_d[i] - q[i]) - gains.kd[i] * qd[i] + kin.gravity[i];
        let e = (tau[i] - pd).amax() / pd.amax();
        let posture = (tau[i] - bare[i]).amax() / pd.amax();
        eprintln!("arm {i}: (4.5) − PD {e:.2e}, the posture term {posture:.2e} (relative)");
        // Measured 2.3e-16 and 5.4e-16: round-off of the solves with M and Λ⁻¹.
        assert!(e < 1e-14, "arm {i}: {e}");
        assert!(posture > 1e-3, "arm {i}: {posture}");
    }
}

/// A whole-arm scenario on a cell of two arms of different joint counts (mixed-cell's Panda and
/// UR5) is refused at compile, naming the cell and both arms.
#[test]
fn a_whole_arm_scenario_on_arms_of_different_joint_counts_is_refused_naming_them() {
    let file = root().join("scenarios/mixed-squeeze.toml");
    let overrides = [
        "arms=\"whole\"",
        "phases=[]",
        "spatial.phases=[{duration=1.0, p_r=[0.0, 0.0, -0.005]}]",
    ]
    .map(String::from);
    let s = Scenario::from_file(&file, &overrides).unwrap();
    let spec = s.runs.into_iter().find(|r| r.name == "joint-a1").unwrap();
    let e = Variant::compile(&spec, &file, &root().join("models"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(".cell") && e.contains("arm `panda` has 7 revolute joints, arm `ur5` 6"),
        "{e}"
    );
}
