//! `run-scenario bench`: physics steps per second of both plants on the cell of
//! `scenarios/cell.toml` (or `--cell`), planar (3 + 3 free joints) and spatial (every joint:
//! 6 + 7 on the SMART-3 S, 7 + 7 on the Pandas), rigid and compliant object, with the
//! closure residual of the rigid object under a squeeze beside the speed.
//!
//! Each case starts at the compress-5mm start at rest and holds the static torques
//! `τ_i = g_i(q0) + J_iᵀ h_i` (eq. (2.50) at rest): `h_1 = ½ m g↑ + F u`, `h_2 = ½ m g↑ − F u`,
//! `u` the unit vector from end effector 1 to 2, so the arms stay where they are and a rigid
//! object carries an internal squeeze of `F` (the object's weight shared equally; the compliant
//! object is massless and unsqueezed, `F = 0`). One round, after a warm-up, times `steps` calls
//! of [`Plant::integrate`] for one step (the physics step with the state and the constraint
//! wrenches read back: the peer of MuJoCo's `mj_step`), then `steps` calls of
//! `advance_torques(τ, dt)` (the same plus saturation, divergence and runaway checks, as a run
//! calls it), in episodes of `--episode` steps from rest (see [`time`]). `bench/peers/` runs
//! the same cases in MuJoCo, interleaved with these rounds.
//!
//! Beside each Rapier row the round times the bare-Rapier peer, plant `rapier-bare` (see
//! [`time_bare`]): the world `RapierPlant::new` built, its loads set once as the first step
//! sets them, then nothing but Rapier's `PhysicsPipeline::step` in a loop, the same Rapier
//! steps per 1 ms step as the plant; the plant's overhead over Rapier is `plant ÷ bare − 1`.
//! Its rows go to the JSON's `bare` list, not to `rounds` (whose rows `bench/peers/` reads as
//! plants of their own).

use std::time::Instant;

use nalgebra::{DVector, Matrix3, Matrix6, Vector3, Vector6};
use scenario::Cell;
use scenario::spec::{PlantKind, start_arms};
use serde::Serialize;
use sim::rapier::RapierPlant;
use sim::{ArmKinematics, ArmPlant, FtSensor, ObjectModel, Plant, PlantConfig};

use runner::Error;
use runner::paths::{models_dir, scenarios_dir};

/// The rigid object of the cases (compress-5mm's rigid variants carry the thesis' massless
/// object; a mass exercises the payload path the plants have).
pub const OBJECT_MASS: f64 = 3.0;
/// Its inertia about the centre, W axes: a 0.1 m bar of 3 kg, roughly.
pub const OBJECT_INERTIA: [f64; 3] = [2.7e-3, 6e-4, 2.7e-3];
/// compress-5mm's compliant object: stiffness and damping, absolute-frame axes.
pub const SPRING_STIFFNESS: [f64; 6] = [3e4, 3e4, 3e4, 3e3, 3e3, 3e3];
pub const SPRING_DAMPING: [f64; 6] = [100.0, 100.0, 100.0, 5.0, 5.0, 5.0];
/// The internal squeeze of the rigid cases, N (the α = 1 rigid squeeze of compress-5mm).
pub const SQUEEZE: f64 = 400.0;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Timed physics steps per case and round.
    #[arg(long, default_value_t = 20_000)]
    pub steps: u64,
    /// Steps per episode: each episode starts from a plant built at rest (untimed).
    #[arg(long, default_value_t = 1000)]
    pub episode: u64,
    /// Rounds (the table shows min/median/max over them).
    #[arg(long, default_value_t = 3)]
    pub rounds: usize,
    /// Only this case (repeatable): planar-rigid, planar-compliant, spatial-rigid, spatial-compliant.
    #[arg(long)]
    pub case: Vec<String>,
    /// Only this plant (repeatable): reference, rapier, rapier-bare (Rapier's own step alone,
    /// on the Rapier plant's world: the peer of its overhead).
    #[arg(long)]
    pub plant: Vec<String>,
    /// Rapier substeps per 1 ms step (repeatable; default 1 and 4).
    #[arg(long)]
    pub substeps: Vec<usize>,
    /// Print the rounds and the cases' set-up (joints, torques, poses) as JSON.
    #[arg(long)]
    pub json: bool,
    /// The cell: a cell file of scenarios/ (`cell`, `panda-cell`) or a path to one.
    #[arg(long, default_value = "cell")]
    pub cell: String,
    /// The rigid cases' internal squeeze, N (the SMART-3 S' α = 1 rigid squeeze by default; a
    /// Panda's wrist, 12 N·m, holds about a tenth of it).
    #[arg(long, default_value_t = SQUEEZE)]
    pub squeeze: f64,
}

pub const CASES: [&str; 4] = [
    "planar-rigid",
    "planar-compliant",
    "spatial-rigid",
    "spatial-compliant",
];

/// Cases run only when asked by `--case` (no MuJoCo peer): `spatial-contact`, lift-box's box
/// held between the pads by friction (scenarios/lift-box.toml's object, squeezed by
/// [`CONTACT_SQUEEZE`] and its weight shared as the rigid cases share theirs).
pub const EXTRA_CASES: [&str; 1] = ["spatial-contact"];

/// The contact case's squeeze, N (lift-box's α = 1 steady squeeze, ≈ 69 N, rounded).
pub const CONTACT_SQUEEZE: f64 = 70.0;
pub const DT: f64 = 0.001;

/// One arm of a case as a peer must rebuild it.
#[derive(Debug, Serialize)]
pub struct ArmSetup {
    pub name: String,
    pub model: String,
    pub urdf: String,
    pub base_xyz: [f64; 3],
    /// Base orientation, quaternion `[w, x, y, z]`.
    pub base_quat_wxyz: [f64; 4],
    /// The free joints, in the order of `q0` and `tau`.
    pub free_joints: Vec<String>,
    /// The braked joints and their positions.
    pub braked: Vec<(String, f64)>,
    /// The end-effector frame: a link of the URDF.
    pub ee_frame: String,
    pub q0: Vec<f64>,
    pub tau: Vec<f64>,
    /// Reflected rotor inertia of each free joint (the models' `armature`).
    pub armature: Vec<f64>,
    /// End-effector pose at `q0` (W): origin and quaternion `[w, x, y, z]`.
    pub ee_xyz: [f64; 3],
    pub ee_quat_wxyz: [f64; 4],
    /// Joint-space mass matrix at `q0` (free joints, armature included), row-major.
    pub mass_matrix: Vec<Vec<f64>>,
}

#[derive(Debug, Serialize)]
pub struct CaseSetup {
    pub case: String,
    pub dt: f64,
    pub gravity: [f64; 3],
    pub arms: Vec<ArmSetup>,
    /// `rigid` (mass on end effector 1, at the centre C) or `compliant` (massless spring).
    pub object: String,
    pub object_mass: f64,
    /// Object centre C (W) and inertia about C (W axes, diagonal).
    pub object_centre: [f64; 3],
    pub object_inertia: [f64; 3],
    pub spring_stiffness: [f64; 6],
    pub spring_damping: [f64; 6],
    pub squeeze_n: f64,
    pub friction: bool,
}

#[derive(Debug, Serialize, Clone)]
pub struct Timing {
    pub case: String,
    pub plant: String,
    pub substeps: usize,
    pub round: usize,
    pub steps: u64,
    /// One physics step ([`Plant::integrate`]), µs.
    pub us_per_step: f64,
    /// One `advance_torques` of one step (with the checks), µs.
    pub us_per_advance: f64,
    /// Largest closure residual over the timed steps (rigid object), m and rad.
    pub closure_m: f64,
    pub closure_rad: f64,
    /// Internal force ‖(h_1 − h_2)/2‖ at the end, N.
    pub internal_force_n: f64,
}

/// The bare-Rapier peer's name in `--plant`, the table and the JSON.
pub const BARE: &str = "rapier-bare";

/// One round of the bare-Rapier peer ([`time_bare`]) on one case and substep count.
#[derive(Debug, Serialize, Clone)]
pub struct BareTiming {
    pub case: String,
    /// Always [`BARE`].
    pub plant: String,
    pub substeps: usize,
    pub round: usize,
    pub steps: u64,
    /// One physics step of `PhysicsPipeline::step` alone (the plant's Rapier steps), µs.
    pub us_per_step: f64,
    /// The Rapier plant's `us_per_step` in the same round (when it was timed), µs.
    pub plant_us_per_step: Option<f64>,
    /// `plant_us_per_step ÷ us_per_step − 1`.
    pub overhead: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Report {
    machine: String,
    setups: Vec<CaseSetup>,
    rounds: Vec<Timing>,
    /// The bare-Rapier peer's rounds (not in `rounds`: not a plant).
    bare: Vec<BareTiming>,
}

fn cell(name: &str) -> Result<Cell, Error> {
    let path = if name.ends_with(".toml") || name.contains('/') {
        std::path::PathBuf::from(name)
    } else {
        scenarios_dir().join(format!("{name}.toml"))
    };
    if !path.is_file() {
        return Err(Error::BadInput(format!(
            "--cell: `{}`: no such cell file",
            path.display()
        )));
    }
    Ok(Cell::from_file(&path, &models_dir())?)
}

/// The plant configuration and the held torques of `case`, the rigid object squeezed by
/// `squeeze` N.
pub fn case(
    cell: &Cell,
    case: &str,
    squeeze: f64,
) -> Result<(PlantConfig, Vec<DVector<f64>>), Error> {
    let (spatial, rigid) = match case {
        "planar-rigid" => (false, true),
        "planar-compliant" => (false, false),
        "spatial-rigid" => (true, true),
        "spatial-compliant" => (true, false),
        "spatial-contact" => return contact_case(cell),
        other => {
            return Err(Error::BadInput(format!(
                "--case: unknown case '{other}' (one of {}, {})",
                CASES.join(", "),
                EXTRA_CASES.join(", ")
            )));
        }
    };
    let start = &cell.start_config;
    // No collision geometry: the peer runs without contacts.
    let arms = (start_arms(cell, start, spatial)?.into_iter())
        .map(|arm| ArmPlant { urdf: None, ..arm })
        .collect();
    let object = if rigid {
        ObjectModel::Rigid {
            mass: OBJECT_MASS,
            inertia: Matrix3::from_diagonal(&Vector3::from(OBJECT_INERTIA)),
            spherical_grasps: false,
        }
    } else {
        ObjectModel::Compliant {
            stiffness: Matrix6::from_diagonal(&Vector6::from(SPRING_STIFFNESS)),
            damping: Matrix6::from_diagonal(&Vector6::from(SPRING_DAMPING)),
        }
    };
    let mut config = PlantConfig::new(arms, object);
    config.ft_sensor = FtSensor::ideal();
    config.timing.dt = DT;
    let tau = static_torques(&config, rigid, squeeze);
    Ok((config, tau))
}

/// The spatial-contact case: lift-box's contact object between the whole arms at the start.
fn contact_case(cell: &Cell) -> Result<(PlantConfig, Vec<DVector<f64>>), Error> {
    let file = scenarios_dir().join("lift-box.toml");
    let scenario = scenario::Scenario::from_file(&file, &[])?;
    let spec = scenario
        .runs
        .first()
        .ok_or_else(|| Error::BadInput(format!("{}: no variant", file.display())))?;
    let start = &cell.start_config;
    let contact = (spec.object.contact_object(&start.ee))
        .map_err(|(field, why)| Error::BadInput(format!("{}: {field}: {why}", file.display())))?
        .ok_or_else(|| {
            Error::BadInput(format!(
                "{}: the object is not a contact grasp",
                file.display()
            ))
        })?;
    let mass = contact.mass_properties().mass;
    let arms = (start_arms(cell, start, true)?.into_iter())
        .map(|arm| ArmPlant { urdf: None, ..arm })
        .collect();
    let mut config = PlantConfig::new(arms, ObjectModel::Contact(Box::new(contact)));
    config.ft_sensor = FtSensor::ideal();
    config.timing.dt = DT;
    let tau = held_torques(&config, -0.5 * mass * config.gravity, CONTACT_SQUEEZE);
    Ok((config, tau))
}

/// `τ_i = g_i(q0) + J_iᵀ h_i` with the wrenches of the module's doc.
fn static_torques(config: &PlantConfig, rigid: bool, squeeze: f64) -> Vec<DVector<f64>> {
    let (weight, squeeze) = if rigid {
        (-0.5 * OBJECT_MASS * config.gravity, squeeze)
    } else {
        (Vector3::zeros(), 0.0)
    };
    held_torques(config, weight, squeeze)
}

/// `τ_i = g_i(q0) + J_iᵀ h_i`, `h_{1,2} = [weight ± squeeze u; 0]`.
fn held_torques(config: &PlantConfig, weight: Vector3<f64>, squeeze: f64) -> Vec<DVector<f64>> {
    let mut kin: Vec<ArmKinematics> = (config.arms.iter())
        .map(|a| ArmKinematics::new(a, &config.gravity))
        .collect();
    let x = [0, 1].map(|k| kin[k].update(config.arms[k].q0.as_slice()));
    let u = (x[1].translation.vector - x[0].translation.vector).normalize();
    let f = [weight + squeeze * u, weight - squeeze * u];
    (0..2)
        .map(|k| {
            let h = Vector6::new(f[k].x, f[k].y, f[k].z, 0.0, 0.0, 0.0);
            let g = kin[k].gravity(config.arms[k].q0.as_slice());
            g + kin[k].jac.transpose() * h
        })
        .collect()
}

fn setup(
    cell: &Cell,
    name: &str,
    config: &PlantConfig,
    tau: &[DVector<f64>],
    squeeze: f64,
) -> CaseSetup {
    let rigid = matches!(config.object, ObjectModel::Rigid { .. });
    let mut ee = [nalgebra::Isometry3::identity(); 2];
    let arms = (0..2)
        .map(|k| {
            let a = &config.arms[k];
            let full = &cell.arms[k];
            let mut kin = ArmKinematics::new(a, &config.gravity);
            let x = kin.update(a.q0.as_slice());
            ee[k] = x;
            let mut ws = robot::Workspace::new(&kin.model);
            let m = robot::crba(&kin.model, &mut ws, a.q0.as_slice());
            let braked = if a.model.dof() == full.model.dof() {
                Vec::new()
            } else {
                full.braked
                    .iter()
                    .map(|&(i, v)| (full.model.joints[i].name.clone(), v))
                    .collect()
            };
            let q = a.base.rotation;
            let r = x.rotation;
            ArmSetup {
                name: a.name.clone(),
                model: full.model.name.clone(),
                urdf: full.urdf.display().to_string(),
                base_xyz: a.base.translation.vector.into(),
                base_quat_wxyz: [q.w, q.i, q.j, q.k],
                free_joints: a.model.joints.iter().map(|j| j.name.clone()).collect(),
                braked,
                ee_frame: full.model.frames[full.ee_frame].name.clone(),
                q0: a.q0.iter().copied().collect(),
                tau: tau[k].iter().copied().collect(),
                armature: a.model.joints.iter().map(|j| j.armature).collect(),
                ee_xyz: x.translation.vector.into(),
                ee_quat_wxyz: [r.w, r.i, r.j, r.k],
                mass_matrix: m.row_iter().map(|r| r.iter().copied().collect()).collect(),
            }
        })
        .collect();
    CaseSetup {
        case: name.to_string(),
        dt: DT,
        gravity: config.gravity.into(),
        arms,
        object: if rigid { "rigid" } else { "compliant" }.into(),
        object_mass: if rigid { OBJECT_MASS } else { 0.0 },
        object_centre: (0.5 * (ee[0].translation.vector + ee[1].translation.vector)).into(),
        object_inertia: OBJECT_INERTIA,
        spring_stiffness: SPRING_STIFFNESS,
        spring_damping: SPRING_DAMPING,
        squeeze_n: if rigid { squeeze } else { 0.0 },
        friction: config.friction,
    }
}

/// What one round of one case on one plant measured.
pub struct Round {
    /// µs per physics step, µs per checked advance.
    pub step: f64,
    pub advance: f64,
    /// Largest closure residual over both passes, m and rad.
    pub closure: (f64, f64),
    /// Internal force at the end of the last episode, N.
    pub internal_force: f64,
}

/// One round: `steps` physics steps in episodes of `episode` steps, each from a plant built
/// fresh at rest (untimed: the held rest is an unstable equilibrium of the frictionless
/// squeezed chain, and a long episode would time arms swinging off it), after one untimed
/// episode of warm-up; then the same for the checked advances.
pub fn time<P: Plant>(
    make: impl Fn() -> Result<P, Error>,
    tau: &[DVector<f64>],
    steps: u64,
    episode: u64,
) -> Result<Round, Error> {
    let diverged = |e: sim::Divergence| Error::Diverged(vec![e.to_string()]);
    let mut worst = (0.0_f64, 0.0_f64);
    let mut track = |t: &sim::Truth| {
        let (m, rad) = t.closure_residual;
        worst = (worst.0.max(m), worst.1.max(rad));
    };
    let mut warm = make()?;
    for _ in 0..episode.min(steps) {
        warm.integrate(tau, 1);
    }
    let mut internal_force = 0.0;
    let mut elapsed = [0.0; 2];
    for (pass, total) in elapsed.iter_mut().enumerate() {
        let mut left = steps;
        while left > 0 {
            let n = left.min(episode);
            left -= n;
            let mut plant = make()?;
            let t0 = Instant::now();
            if pass == 0 {
                for _ in 0..n {
                    plant.integrate(tau, 1);
                    track(plant.truth());
                }
                // Untimed below: the checks read the clock the bare steps did not move.
                *total += t0.elapsed().as_secs_f64();
                let core = plant.core_mut();
                core.truth.time = core.steps as f64 * DT;
                divergence_check(&plant)?;
            } else {
                for _ in 0..n {
                    plant.advance_torques(tau, DT).map_err(diverged)?;
                    track(plant.truth());
                }
                *total += t0.elapsed().as_secs_f64();
            }
            internal_force = self::internal_force(plant.truth());
        }
    }
    Ok(Round {
        step: elapsed[0] * 1e6 / steps as f64,
        advance: elapsed[1] * 1e6 / steps as f64,
        closure: worst,
        internal_force,
    })
}

/// One round of the bare-Rapier peer: as [`time`]'s first pass (one untimed warm-up episode,
/// then `steps` steps in episodes of `episode` from a plant built fresh at rest), but each
/// episode sets the loads once ([`RapierPlant::bare_load`], untimed) and times only
/// [`RapierPlant::bare_pipeline_steps`] for one step at a time. The world is read back and
/// checked after each episode, untimed. Returns µs per step.
pub fn time_bare(
    make: impl Fn() -> Result<RapierPlant, Error>,
    tau: &[DVector<f64>],
    steps: u64,
    episode: u64,
) -> Result<f64, Error> {
    let mut warm = make()?;
    warm.bare_load(tau);
    for _ in 0..episode.min(steps) {
        warm.bare_pipeline_steps(1);
    }
    let mut total = 0.0;
    let mut left = steps;
    while left > 0 {
        let n = left.min(episode);
        left -= n;
        let mut plant = make()?;
        plant.bare_load(tau);
        let t0 = Instant::now();
        for _ in 0..n {
            plant.bare_pipeline_steps(1);
        }
        total += t0.elapsed().as_secs_f64();
        // Zero steps: the truth read from the world, nothing stepped.
        plant.integrate(tau, 0);
        plant.core_mut().truth.time = n as f64 * DT;
        divergence_check(&plant)?;
    }
    Ok(total * 1e6 / steps as f64)
}

/// The bare steps are checked afterwards, so that a timing of a run gone wrong is refused.
fn divergence_check<P: Plant>(plant: &P) -> Result<(), Error> {
    let core = plant.core();
    sim::divergence::check(&core.config, &core.truth)
        .map_err(|e| Error::Diverged(vec![e.to_string()]))
}

fn internal_force(truth: &sim::Truth) -> f64 {
    let d = truth.wrench[0] - truth.wrench[1];
    0.5 * d.fixed_rows::<3>(0).norm()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn run(args: &Args) -> Result<(), Error> {
    if args.steps == 0 || args.rounds == 0 || args.episode == 0 {
        return Err(Error::BadInput(
            "--steps, --rounds and --episode: give 1 or more".into(),
        ));
    }
    for p in &args.plant {
        if p != BARE && !PlantKind::ALL.iter().any(|k| k.name() == p) {
            let names: Vec<&str> = PlantKind::ALL.iter().map(|k| k.name()).collect();
            return Err(Error::BadInput(format!(
                "--plant: unknown plant '{p}' ({} or {BARE})",
                names.join(", ")
            )));
        }
    }
    if let Some(&s) = args.substeps.iter().find(|&&s| s == 0 || s > 100) {
        return Err(Error::BadInput(format!(
            "--substeps: {s} is not in 1..=100"
        )));
    }
    let cell = cell(&args.cell)?;
    let cases: Vec<&str> = if args.case.is_empty() {
        CASES.to_vec()
    } else {
        args.case.iter().map(String::as_str).collect()
    };
    let wants = |p: &str| args.plant.is_empty() || args.plant.iter().any(|x| x == p);
    let substeps = if args.substeps.is_empty() {
        vec![1, 4]
    } else {
        args.substeps.clone()
    };
    let mut setups = Vec::new();
    let mut rounds = Vec::new();
    let mut bare = Vec::new();
    let built: Vec<_> = cases
        .iter()
        .map(|&c| case(&cell, c, args.squeeze).map(|(config, tau)| (c, config, tau)))
        .collect::<Result<_, _>>()?;
    for (name, config, tau) in &built {
        setups.push(setup(&cell, name, config, tau, args.squeeze));
    }
    let plant_error = |e: sim::PlantError| Error::Failed(e.to_string());
    for round in 0..args.rounds {
        for (name, config, tau) in &built {
            let row = |plant: &str, substeps, r: Round| Timing {
                case: name.to_string(),
                plant: plant.into(),
                substeps,
                round,
                steps: args.steps,
                us_per_step: r.step,
                us_per_advance: r.advance,
                closure_m: r.closure.0,
                closure_rad: r.closure.1,
                internal_force_n: r.internal_force,
            };
            for &plant in PlantKind::ALL {
                let peer = plant == PlantKind::Rapier && wants(BARE);
                if !wants(plant.name()) && !peer {
                    continue;
                }
                let steps = if plant.has_substeps() {
                    &substeps[..]
                } else {
                    &[1][..]
                };
                for &s in steps {
                    let mut c = config.clone();
                    c.timing.substeps = s;
                    let mut timed = None;
                    if wants(plant.name()) {
                        let make = || plant.build(&c).map_err(plant_error);
                        let r = time(make, tau, args.steps, args.episode)?;
                        timed = Some(r.step);
                        rounds.push(row(plant.name(), s, r));
                    }
                    if peer {
                        let make = || RapierPlant::new(&c).map_err(plant_error);
                        let us = time_bare(make, tau, args.steps, args.episode)?;
                        bare.push(BareTiming {
                            case: name.to_string(),
                            plant: BARE.into(),
                            substeps: s,
                            round,
                            steps: args.steps,
                            us_per_step: us,
                            plant_us_per_step: timed,
                            overhead: timed.map(|p| p / us - 1.0),
                        });
                    }
                }
            }
        }
    }
    if args.json {
        super::print_json(&Report {
            machine: machine(),
            setups,
            rounds,
            bare,
        });
        return Ok(());
    }
    println!(
        "{} rounds of {} steps of {} ms on {}",
        args.rounds,
        args.steps,
        DT * 1e3,
        machine()
    );
    println!(
        "{:<18} {:<10} {:>4}  {:>24}  {:>9}  {:>11}  {:>9}  {:>8}  {:>8}",
        "case",
        "plant",
        "sub",
        "µs/step min/median/max",
        "steps/s",
        "+checks µs",
        "closure m",
        "rad",
        "h_int N"
    );
    let mut keys: Vec<(String, String, usize)> = Vec::new();
    for r in &rounds {
        let k = (r.case.clone(), r.plant.clone(), r.substeps);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    for (case, plant, sub) in keys {
        let rs: Vec<&Timing> = rounds
            .iter()
            .filter(|r| r.case == case && r.plant == plant && r.substeps == sub)
            .collect();
        let mut us: Vec<f64> = rs.iter().map(|r| r.us_per_step).collect();
        let med = median(&mut us);
        let mut adv: Vec<f64> = rs.iter().map(|r| r.us_per_advance).collect();
        let adv = median(&mut adv);
        let closure = rs.iter().fold((0.0_f64, 0.0_f64), |a, r| {
            (a.0.max(r.closure_m), a.1.max(r.closure_rad))
        });
        let last = rs.last().expect("one round at least");
        println!(
            "{:<18} {:<10} {:>4}  {:>24}  {:>9.0}  {:>11.2}  {:>9.1e}  {:>8.1e}  {:>8.1}",
            case,
            plant,
            sub,
            format!("{:.2}/{:.2}/{:.2}", us[0], med, us[us.len() - 1]),
            1e6 / med,
            adv,
            closure.0,
            closure.1,
            last.internal_force_n
        );
    }
    print_bare(&rounds, &bare);
    Ok(())
}

/// The bare-Rapier peer's rows and the plant's overhead over it, `plant ÷ bare − 1`, on the
/// medians and on the minima of the rounds.
fn print_bare(rounds: &[Timing], bare: &[BareTiming]) {
    if bare.is_empty() {
        return;
    }
    println!();
    println!(
        "{BARE}: PhysicsPipeline::step alone on the Rapier plant's world (loads set once), and \
         the plant's overhead over it"
    );
    println!(
        "{:<18} {:>4}  {:>24}  {:>15}  {:>17}  {:>14}",
        "case",
        "sub",
        "bare µs min/median/max",
        "plant µs median",
        "overhead median",
        "overhead min"
    );
    let mut keys: Vec<(String, usize)> = Vec::new();
    for b in bare {
        let k = (b.case.clone(), b.substeps);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    for (case, sub) in keys {
        let mut us: Vec<f64> = (bare.iter())
            .filter(|b| b.case == case && b.substeps == sub)
            .map(|b| b.us_per_step)
            .collect();
        let med = median(&mut us);
        let mut plant: Vec<f64> = (rounds.iter())
            .filter(|r| r.case == case && r.plant == "rapier" && r.substeps == sub)
            .map(|r| r.us_per_step)
            .collect();
        let (plant_med, over_med, over_min) = if plant.is_empty() {
            ("—".to_string(), "—".to_string(), "—".to_string())
        } else {
            let p = median(&mut plant);
            (
                format!("{p:.2}"),
                format!("{:+.1} %", (p / med - 1.0) * 100.0),
                format!("{:+.1} %", (plant[0] / us[0] - 1.0) * 100.0),
            )
        };
        println!(
            "{:<18} {:>4}  {:>24}  {:>15}  {:>17}  {:>14}",
            case,
            sub,
            format!("{:.2}/{:.2}/{:.2}", us[0], med, us[us.len() - 1]),
            plant_med,
            over_med,
            over_min
        );
    }
}

/// The CPU model and core count, from `/proc/cpuinfo` where there is one.
pub fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    format!("{model}, {cores} cores")
}
