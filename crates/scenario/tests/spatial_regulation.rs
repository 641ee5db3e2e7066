//! The spatial regulators of dimension 6 in closed loop. Restricted to the plane — the planar
//! plant of compress-5mm, joints 1, 4, 6 braked at the cell's values — the spatial joint- and
//! operational-space laws run the planar laws' trajectories: one law, two views.

#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};

use control::kinetostatic_filtering::same_for_both;
use control::spatial::SpatialKinematics;
use control::steady_state::compress_5mm_reference;
use control::task_space_filtering::position_orientation_block;
use control::{
    ControlError, Controller, Damping, InternalForceLoop, KinetostaticFiltering, Pair, PlanarCell,
    PlanarLaw, PlanarRegulator, SpatialCell, SpatialLaw, SpatialRegulator, TaskSpaceFiltering,
    Telemetry, ThesisGains,
};
use cooperative::planar::planar_poses_from_cooperative;
use nalgebra::{Isometry3, Matrix3, Matrix6, SVector, Translation3, Unit, UnitQuaternion, Vector3};
use ports::{ArmMeasurement, Command, Measurement};
use scenario::closed_loop::ClosedLoop;
use scenario::sampling::{Sampling, VelocitySource};
use scenario::{Cell, Scenario};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn cell() -> Cell {
    Cell::from_file(&root().join("scenarios/cell.toml"), &root().join("models")).unwrap()
}

/// Where joints 2, 3, 5 sit among each arm's six.
fn joint_maps(cell: &Cell) -> [[usize; 3]; 2] {
    SpatialCell::<6>::from_cell(cell)
        .unwrap()
        .planar_joints()
        .unwrap()
}

/// The six revolute joints of each arm at the start.
fn spatial_start(cell: &Cell) -> Pair<6> {
    let start = &cell.start_config;
    SpatialCell::<6>::from_cell(cell)
        .unwrap()
        .from_full(&start.q_full)
}

/// A spatial regulator seen through the planar plant: the braked joints at their values (and
/// at rest) in its measurement, its torques on joints 2, 3, 5 in the command.
struct PlanarView {
    inner: SpatialRegulator,
    maps: [[usize; 3]; 2],
    m6: Measurement,
    cmd6: Command,
}

impl PlanarView {
    fn new(inner: SpatialRegulator, cell: &Cell) -> Self {
        let q0 = spatial_start(cell);
        let m6 = Measurement {
            time: 0.0,
            arms: [0, 1]
                .map(|k| ArmMeasurement {
                    q: nalgebra::DVector::from_column_slice(q0[k].as_slice()),
                    ..ArmMeasurement::zeros(6)
                })
                .into(),
        };
        let cmd6 = inner.new_command();
        Self {
            inner,
            maps: joint_maps(cell),
            m6,
            cmd6,
        }
    }
}

impl Controller for PlanarView {
    fn dofs(&self) -> &[usize] {
        &[3, 3]
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        self.m6.time = m.time;
        for k in 0..2 {
            for (p, &s) in self.maps[k].iter().enumerate() {
                self.m6.arms[k].q[s] = m.arms[k].q[p];
                self.m6.arms[k].qd[s] = m.arms[k].qd[p];
            }
            self.m6.arms[k].wrench = m.arms[k].wrench;
            self.m6.arms[k].wrench_saturated = m.arms[k].wrench_saturated;
        }
        self.inner.update(&self.m6, &mut self.cmd6)?;
        for k in 0..2 {
            let (ports::ArmCommand::Torque(t6), ports::ArmCommand::Torque(t3)) =
                (&self.cmd6.arms[k], &mut cmd.arms[k])
            else {
                unreachable!("torque laws")
            };
            for (p, &s) in self.maps[k].iter().enumerate() {
                t3[p] = t6[s];
            }
        }
        Ok(())
    }

    fn telemetry(&self) -> &Telemetry {
        self.inner.telemetry()
    }
}

/// `K` of joints 2, 3, 5 embedded in the six joints, `other` on joints 1, 4, 6.
fn embed_gain(maps: &[[usize; 3]; 2], k3: Matrix3<f64>, other: f64) -> Matrix6<f64> {
    let mut k6 = Matrix6::identity() * other;
    for (a, &sa) in maps[0].iter().enumerate() {
        for (b, &sb) in maps[0].iter().enumerate() {
            k6[(sa, sb)] = k3[(a, b)];
        }
    }
    k6
}

/// The planar and the spatial form of one law: joint or operational space, α, the loop.
fn laws(cell: &Cell, operational: bool, alpha: f64, force_loop: bool) -> (PlanarLaw, SpatialLaw) {
    let maps = joint_maps(cell);
    let kd3 = same_for_both(ThesisGains::joint_kd());
    let kd6 = same_for_both(embed_gain(&maps, ThesisGains::joint_kd(), 40.0));
    let h_int_d = Vector3::zeros();
    let loops = force_loop.then(|| {
        (
            InternalForceLoop::new(Matrix3::identity() * 3.5, h_int_d).unwrap(),
            InternalForceLoop::new(Matrix6::identity() * 3.5, SVector::zeros()).unwrap(),
        )
    });
    if operational {
        // The planar task gains are isotropic in the plane (k_x = k_y): the spatial ones are
        // k I on positions and k_ϑ I on orientations.
        let kp3 = ThesisGains::task_kp();
        let kp6 = kp3.map(|k| {
            assert_eq!(k[(0, 0)], k[(1, 1)], "isotropic in the plane");
            position_orientation_block::<6>(k[(0, 0)], k[(2, 2)])
        });
        let mut l3 = TaskSpaceFiltering::new(kp3, Damping::Joint(kd3), alpha).unwrap();
        let mut l6 = TaskSpaceFiltering::new(kp6, Damping::Joint(kd6), alpha).unwrap();
        if let Some((f3, f6)) = loops {
            (l3.force_loop, l6.force_loop) = (Some(f3), Some(f6));
        }
        (PlanarLaw::TaskSpace(l3), SpatialLaw::TaskSpace(l6))
    } else {
        let kp6 = same_for_both(embed_gain(&maps, ThesisGains::joint_kp(), 4000.0));
        let mut l3 =
            KinetostaticFiltering::new(same_for_both(ThesisGains::joint_kp()), kd3, alpha).unwrap();
        let mut l6 = KinetostaticFiltering::new(kp6, kd6, alpha).unwrap();
        if let Some((f3, f6)) = loops {
            (l3.force_loop, l6.force_loop) = (Some(f3), Some(f6));
        }
        (PlanarLaw::JointSpace(l3), SpatialLaw::JointSpace(l6))
    }
}

/// The end-effector poses (W) of the planar goal: each start pose moved in its plane and turned
/// about the normal.
fn spatial_goal(cell: &Cell, goal: &cooperative::planar::PlanarCooperative) -> [Isometry3<f64>; 2] {
    let planar = PlanarCell::from_cell(cell).unwrap();
    let (mut ws, mut k0) = (planar.workspace(), planar.kinematics_buffer());
    let start = &cell.start_config;
    planar.kinematics(
        &mut ws,
        &[0, 1].map(|k| Vector3::from(start.q_planar[k])),
        &mut k0,
    );
    let spatial = SpatialCell::<6>::from_cell(cell).unwrap();
    let (mut sws, mut s0) = (spatial.workspace(), SpatialKinematics::<6>::zeros());
    spatial.kinematics(&mut sws, &spatial_start(cell), &mut s0);
    let (g1, g2) = planar_poses_from_cooperative(goal);
    let n = Unit::new_normalize(cell.planar().unwrap().plane.normal().into_owned());
    [0, 1].map(|i| {
        let (g, p0) = ([g1, g2][i], k0.pose[i]);
        let shift = cell.planar().unwrap().plane.x_axis() * (g.x - p0.x)
            + cell.planar().unwrap().plane.y_axis() * (g.y - p0.y);
        Isometry3::from_parts(
            Translation3::from(s0.pose[i].translation.vector + shift),
            UnitQuaternion::from_axis_angle(&n, g.theta - p0.theta) * s0.pose[i].rotation,
        )
    })
}

/// Runs `controller` on compress-5mm's planar plant (reference integrator) for `duration` s;
/// the joint positions at each control instant.
fn run(controller: Box<dyn Controller>, cell: &Cell, duration: f64) -> Vec<Pair<3>> {
    let file = root().join("scenarios/compress-5mm.toml");
    let s = Scenario::from_file(&file, &["plant.kind=\"reference\"".to_string()]).unwrap();
    let spec = s.runs.into_iter().find(|r| r.name == "joint-a1").unwrap();
    let config = scenario::planar::plant_config(&spec, cell).unwrap();
    let plant = spec.plant.kind.build(&config).unwrap();
    let period = ports::CONTROL_PERIOD;
    let mut lp = ClosedLoop::new(
        plant,
        controller,
        Sampling::new(VelocitySource::Exact, 0, period),
        period,
    );
    let mut q = Vec::new();
    for _ in 0..(duration / period).round() as usize {
        lp.step().unwrap();
        let m = &lp.measurement;
        q.push([0, 1].map(|k| Vector3::from_column_slice(m.arms[k].q.as_slice())));
    }
    q
}

#[test]
fn restricted_to_the_plane_the_spatial_laws_run_the_planar_trajectories() {
    let cell = cell();
    let start = &cell.start_config;
    let goal = compress_5mm_reference(&cell.planar().unwrap().start);
    for (operational, alpha, force_loop) in [
        (false, 1.0, false),
        (false, 0.5, true),
        (true, 1.0, false),
        (true, 0.5, true),
    ] {
        let (l3, l6) = laws(&cell, operational, alpha, force_loop);
        let q0 = [0, 1].map(|k| Vector3::from(start.q_planar[k]));
        let mut planar = PlanarRegulator::new(PlanarCell::from_cell(&cell).unwrap(), l3, &q0, 0.0)
            .unwrap()
            .with_elbow(cell.planar().unwrap().elbow);
        planar.set_reference(goal);
        let mut spatial = SpatialRegulator::new(
            SpatialCell::<6>::from_cell(&cell).unwrap(),
            l6,
            &spatial_start(&cell),
            0.0,
        )
        .unwrap();
        spatial.set_reference(spatial_goal(&cell, &goal)).unwrap();
        let a = run(Box::new(planar), &cell, 2.0);
        let b = run(Box::new(PlanarView::new(spatial, &cell)), &cell, 2.0);
        let apart = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x[0] - y[0]).amax().max((x[1] - y[1]).amax()))
            .fold(0.0, f64::max);
        let moved = (a.last().unwrap()[0] - q0[0]).amax();
        eprintln!(
            "operational {operational} α {alpha} loop {force_loop}: {apart:.2e} rad apart over 2 s (moved {moved:.2e} rad)"
        );
        assert!(moved > 1e-3, "the squeeze moves the arms");
        assert!(apart < 1e-12, "{apart}");
    }
}

/// The inertia-matched gains of the whole arms ([`control::spatial_gains`]) with the thesis'
/// planar joint gains.
fn inertia_matched_gains(
    cell: &SpatialCell,
    q0: &Pair<6>,
) -> (
    control::grasp::BlockPair<6, 6>,
    control::grasp::BlockPair<6, 6>,
) {
    control::spatial_gains::inertia_matched_gains(
        cell,
        q0,
        &[ThesisGains::JOINT_KP; 2],
        &[ThesisGains::JOINT_KD; 2],
    )
    .unwrap()
}

/// A spatial squeeze from the start poses `x`: 5 mm of squeeze along the object's axis and
/// 0.01 rad of relative twist about it, the object centre 0.10 m out of the plane (+x_W) and
/// the object turned by 0.2 rad about the vertical (out of the plane too). (The 0.05 rad
/// of twist asks compress-5mm's spring for ≈ 60 N·m of torsion, beyond the wrists' 35 N·m.)
fn spatial_squeeze(x: &[Isometry3<f64>; 2]) -> [Isometry3<f64>; 2] {
    let (p1, p2) = (x[0].translation.vector, x[1].translation.vector);
    let c = (p1 + p2) * 0.5;
    let axis = Unit::new_normalize(p2 - p1);
    let relative = [-1.0, 1.0].map(|side: f64| {
        Isometry3::from_parts(
            Translation3::from(-axis.into_inner() * side * 0.0025),
            UnitQuaternion::identity(),
        ) * Isometry3::rotation_wrt_point(
            UnitQuaternion::from_axis_angle(&axis, side * 0.005),
            nalgebra::Point3::from(c),
        )
    });
    let absolute = Isometry3::from_parts(
        Translation3::from(Vector3::new(0.10, 0.0, 0.0)),
        UnitQuaternion::identity(),
    ) * Isometry3::rotation_wrt_point(
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2),
        nalgebra::Point3::from(c),
    );
    [0, 1].map(|i| absolute * relative[i] * x[i])
}

/// The end-effector poses at `q`.
fn start_poses(spatial: &SpatialCell, q: &Pair<6>) -> [Isometry3<f64>; 2] {
    let (mut ws, mut kin) = (spatial.workspace(), SpatialKinematics::<6>::zeros());
    spatial.kinematics(&mut ws, q, &mut kin);
    kin.pose
}

/// `law` from `q0` toward [`spatial_squeeze`], and its predicted equilibrium holding `object`.
fn squeezing(
    spatial: &SpatialCell,
    law: SpatialLaw,
    q0: &Pair<6>,
    object: &cooperative::held_object::Spring,
) -> (
    SpatialRegulator,
    control::spatial_steady_state::SpatialSteadyState,
) {
    let mut reg = SpatialRegulator::new(spatial.clone(), law, q0, 0.0).unwrap();
    let goal = spatial_squeeze(reg.reference());
    reg.set_reference(goal).unwrap();
    let predicted = control::spatial_steady_state::predict_spatial(
        &mut reg.clone(),
        spatial,
        &control::spatial_steady_state::SpatialObject::Held(object),
        reg.joint_references(),
    )
    .unwrap();
    (reg, predicted)
}

/// The spatial laws of the whole-arm checks: joint space (4.5) with the inertia-matched joint
/// gains, or operational space (5.20) + (5.38) with the thesis' task gains (isotropic: the
/// planar position gain on all three axes, the planar orientation gain about all three) and the
/// inertia-matched joint damping.
fn whole_arm_law(spatial: &SpatialCell, q0: &Pair<6>, operational: bool, alpha: f64) -> SpatialLaw {
    let (kp, kd) = inertia_matched_gains(spatial, q0);
    if operational {
        let kp6 =
            ThesisGains::task_kp().map(|k| position_orientation_block::<6>(k[(0, 0)], k[(2, 2)]));
        SpatialLaw::TaskSpace(TaskSpaceFiltering::new(kp6, Damping::Joint(kd), alpha).unwrap())
    } else {
        SpatialLaw::JointSpace(KinetostaticFiltering::new(kp, kd, alpha).unwrap())
    }
}

/// A regulator whose reference moves from `from` to its own (the goal) on a quintic over
/// `duration` s (as the scenario files' phases do), then stays.
struct Ramped {
    inner: SpatialRegulator,
    from: [Isometry3<f64>; 2],
    goal: [Isometry3<f64>; 2],
    duration: f64,
}

impl Ramped {
    fn new(inner: SpatialRegulator, from: [Isometry3<f64>; 2], duration: f64) -> Self {
        Self {
            goal: *inner.reference(),
            inner,
            from,
            duration,
        }
    }
}

impl Controller for Ramped {
    fn dofs(&self) -> &[usize] {
        &[6, 6]
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Result<(), ControlError> {
        let u = (m.time / self.duration).clamp(0.0, 1.0);
        let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
        let target = [0, 1].map(|i| self.from[i].lerp_slerp(&self.goal[i], s));
        self.inner.set_reference(target)?;
        self.inner.update(m, cmd)
    }

    fn telemetry(&self) -> &Telemetry {
        self.inner.telemetry()
    }
}

/// compress-5mm's run on `plant` with both whole arms (six revolute joints each, the slide
/// braked) at the start, and its compliant spring as the held object.
fn whole_arms(
    cell: &Cell,
    plant: &str,
) -> (
    scenario::RunSpec,
    sim::PlantConfig,
    cooperative::held_object::Spring,
) {
    let q0 = spatial_start(cell);
    let file = root().join("scenarios/compress-5mm.toml");
    let s = Scenario::from_file(&file, &[format!("plant.kind=\"{plant}\"")]).unwrap();
    let spec = s.runs.into_iter().find(|r| r.name == "joint-a1").unwrap();
    let arms = scenario::spatial::whole_arm_plants(cell, &q0);
    let config = spec.plant_config(arms, spec.object.model(&cell.start_config.ee));
    let object = match &config.object {
        sim::ObjectModel::Compliant { stiffness, damping } => {
            let start = &cell.start_config;
            cooperative::held_object::Spring::new(*stiffness, *damping, &start.ee[0], &start.ee[1])
        }
        other => panic!("compress-5mm holds a compliant object, not {other:?}"),
    };
    (spec, config, object)
}

/// The laws of dimension 6 on the whole arms (compress-5mm's spring, the models' friction)
/// toward a goal out of the plane, the reference ramped over 1 s, on both plants: they settle on
/// the 6-D predictor's equilibrium — joints to 1e-6 rad, the true wrenches and internal wrench
/// within 1 % (or 0.05 N / 0.005 N·m), the sensed one too where the sensors are in range — and
/// the plants' internal wrenches agree within 0.5 % (or the same floors).
#[test]
fn the_spatial_laws_settle_on_the_whole_arms_where_their_predictor_says() {
    let cell = cell();
    let maps = joint_maps(&cell);
    let q0 = spatial_start(&cell);
    let spatial = SpatialCell::<6>::from_cell(&cell).unwrap();
    // Operational space at α = 1 only: at α = 0.5 it stops ≈ 3e-3 rad (joint 6) short of the
    // predicted equilibrium within the run, and without friction it does not settle at all —
    // the spatial operational gains are still open (docs/guide/thesis/spatial.md).
    for (operational, alphas) in [(false, &[1.0, 0.5][..]), (true, &[1.0][..])] {
        let mut squeeze = Vec::new();
        for &alpha in alphas {
            let mut per_plant = Vec::new();
            for plant in ["reference", "rapier"] {
                let (spec, config, object) = whole_arms(&cell, plant);
                let law = whole_arm_law(&spatial, &q0, operational, alpha);
                let (reg, predicted) = squeezing(&spatial, law, &q0, &object);
                let period = ports::CONTROL_PERIOD;
                let from = start_poses(&spatial, &q0);
                let mut lp = ClosedLoop::new(
                    spec.plant.kind.build(&config).unwrap(),
                    Box::new(Ramped::new(reg, from, 1.0)),
                    Sampling::new(VelocitySource::Exact, 0, period),
                    period,
                );
                for _ in 0..3000 {
                    lp.step().unwrap();
                }
                let h = [lp.plant.truth().wrench[0], lp.plant.truth().wrench[1]];
                let q = [0, 1].map(|k| {
                    SVector::<f64, 6>::from_column_slice(lp.measurement.arms[k].q.as_slice())
                });
                // The true internal wrench (the regulator's grasp at the final state); the
                // sensed one too where the F/T sensors are within range.
                let sensed = lp.controller.telemetry().internal_wrench;
                let saturated = lp.controller.telemetry().wrench_saturated.contains(&true);
                let h_int = lp
                    .controller
                    .inner
                    .inputs_at(&q, &[SVector::zeros(); 2], &h)
                    .grasp
                    .internal(&h);
                eprintln!(
                    "operational {operational} α {alpha} on {plant}: h_int {h_int:.4?}, predicted {:.4?} ({} iterations, residual {:.1e})",
                    predicted.internal().as_slice(),
                    predicted.iterations,
                    predicted.residual
                );
                // The goal leaves the plane: joints 1, 4, 6 move.
                let off: f64 = (0..6)
                    .filter(|s| !maps[0].contains(s))
                    .map(|s| (q[0][s] - q0[0][s]).abs())
                    .fold(0.0, f64::max);
                assert!(off > 0.05, "joints 1, 4, 6 moved {off} rad");
                let close = |got: f64, want: f64, c: usize, rel: f64| {
                    let floor = if c < 3 { 0.05 } else { 0.005 };
                    (got - want).abs() <= (rel * want.abs()).max(floor)
                };
                for k in 0..2 {
                    assert!(
                        (q[k] - predicted.q[k]).amax() < 1e-6,
                        "{plant} arm {k}: q {:?} vs {:?}",
                        q[k],
                        predicted.q[k]
                    );
                    for c in 0..6 {
                        let (got, want) = (h[k][c], predicted.wrench[k][c]);
                        assert!(
                            close(got, want, c, 0.01),
                            "{plant} arm {k} h[{c}]: {got} vs {want}"
                        );
                    }
                }
                for c in 0..6 {
                    let (got, want) = (h_int[c], predicted.internal()[c]);
                    assert!(
                        close(got, want, c, 0.01),
                        "{plant} h_int[{c}]: {got} vs {want}"
                    );
                    assert!(
                        saturated || close(sensed[c], want, c, 0.01),
                        "{plant} sensed h_int[{c}]: {} vs {want}",
                        sensed[c]
                    );
                }
                per_plant.push(h_int);
            }
            for c in 0..6 {
                let (a, b) = (per_plant[0][c], per_plant[1][c]);
                let floor = if c < 3 { 0.05 } else { 0.005 };
                assert!(
                    (a - b).abs() <= (0.005 * a.abs()).max(floor),
                    "α {alpha} h_int[{c}]: reference {a}, rapier {b}"
                );
            }
            squeeze.push(per_plant[0][1]);
        }
        // Finding (a) off the plane: filtering cuts the squeeze (the object's axis is W's y).
        assert!(
            squeeze.len() < 2 || (squeeze[0] < squeeze[1] && squeeze[1] < 0.0),
            "operational {operational}: {squeeze:?}"
        );
    }
}

/// The same role's thesis gains unscaled on joints 1, 4, 6 (joint 2's on joint 1, joint 5's on
/// joints 4 and 6): what the inertia matching replaces.
fn unscaled_gains(
    maps: &[[usize; 3]; 2],
) -> (
    control::grasp::BlockPair<6, 6>,
    control::grasp::BlockPair<6, 6>,
) {
    let diag = |k: &[f64; 3]| {
        let mut d = [k[0], 0.0, 0.0, k[2], 0.0, k[2]];
        for (p, &s) in maps[0].iter().enumerate() {
            d[s] = k[p];
        }
        Matrix6::from_diagonal(&SVector::<f64, 6>::from(d))
    };
    (
        same_for_both(diag(&ThesisGains::JOINT_KP)),
        same_for_both(diag(&ThesisGains::JOINT_KD)),
    )
}

/// The 2 ms sampled loop of the spatial joint law on the whole arms (reference plant,
/// compress-5mm's spring, ideal sensors), linearised about the 6-D predictor's equilibrium of
/// the out-of-plane goal: spectral radius < 1 with the inertia-matched gains of joints 1, 4, 6,
/// and > 1 with joint 5's gains as they are on the wrists — why the matching.
#[test]
fn the_inertia_matched_gains_keep_the_sampled_spatial_loop_stable() {
    let cell = cell();
    let maps = joint_maps(&cell);
    let q0 = spatial_start(&cell);
    let spatial = SpatialCell::<6>::from_cell(&cell).unwrap();
    let (_, mut config, object) = whole_arms(&cell, "reference");
    config.ft_sensor = sim::FtSensor::ideal();
    config.resolver_quantum = None;
    let joint = |gains: (
        control::grasp::BlockPair<6, 6>,
        control::grasp::BlockPair<6, 6>,
    ),
                 alpha| {
        SpatialLaw::JointSpace(KinetostaticFiltering::new(gains.0, gains.1, alpha).unwrap())
    };
    for alpha in [1.0, 0.5] {
        for (name, stable, law) in [
            (
                "joint, matched",
                true,
                joint(inertia_matched_gains(&spatial, &q0), alpha),
            ),
            (
                "joint, joint 5's gains on the wrists",
                false,
                joint(unscaled_gains(&maps), alpha),
            ),
            (
                "operational",
                true,
                whole_arm_law(&spatial, &q0, true, alpha),
            ),
        ] {
            let (reg, predicted) = squeezing(&spatial, law, &q0, &object);
            let q: Vec<f64> = predicted.q.iter().flat_map(|q| q.iter().copied()).collect();
            let plant = sim::reference::ReferencePlant::new(&config).unwrap();
            let (eigenvalues, residual) = scenario::stability::rest_spectrum(
                plant,
                reg,
                &q,
                ports::CONTROL_PERIOD,
                "spatial joint law",
            )
            .unwrap();
            let rho = eigenvalues[0].0.hypot(eigenvalues[0].1);
            eprintln!(
                "{name} α {alpha}: ρ = {rho:.6} ({} eigenvalues), ‖F(x*) − x*‖ = {residual:.1e}",
                eigenvalues.len()
            );
            assert_eq!(eigenvalues.len(), 24, "[q; q̇] of twelve joints");
            // The predictor's equilibrium is the loop's fixed point.
            assert!(residual < 1e-9, "{residual}");
            assert_eq!(rho < 1.0, stable, "{name}: ρ = {rho}");
        }
    }
}
