//! The kinematic experiments of thesis §6.3 (digest §10) on both plants: clik-redundant (test 1,
//! CLIK (3.8) + DLS through five phases, manipulability as secondary task in phase 5) and
//! clik-singular (test 2, (3.1) + DLS from a singularity of the 7-axis arm), and the axis loops
//! that track the CLIK references at 1 kHz.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Matrix6xX, Vector3};
use robot::{Model, Workspace, crba, forward_kinematics, frame_jacobian};
use scenario::Scenario;
use scenario::outcome::KinematicOutcome;
use scenario::run::{Outcome, RunError, run};
use sim::servo_gains;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scenario_file(name: &str) -> PathBuf {
    root().join(format!("scenarios/{name}.toml"))
}

fn run_variant(name: &str, variant: &str, sets: &[&str]) -> Result<Outcome, RunError> {
    let file = scenario_file(name);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = Scenario::from_file(&file, &sets).unwrap_or_else(|e| panic!("{e}"));
    let spec = s.runs.iter().find(|r| r.name == variant).expect("variant");
    run(spec, &file, &root().join("models"), &mut |_| {})
}

fn kin(o: &Outcome) -> &KinematicOutcome {
    o.kinematic().expect("a kinematic outcome")
}

#[test]
fn both_files_parse_and_a_shortened_run_completes_on_both_plants() {
    for (name, variants) in [
        ("clik-redundant", &["thesis", "no-secondary-task"][..]),
        ("clik-singular", &["thesis"][..]),
    ] {
        let s = Scenario::from_file(&scenario_file(name), &[]).unwrap_or_else(|e| panic!("{e}"));
        let names: Vec<&str> = s.runs.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names, variants, "{name}");
        for plant in ["rapier", "reference"] {
            let sets = [
                "duration=0.5".to_string(),
                "steady_state_window=0.1".to_string(),
                format!("plant.kind={plant}"),
            ];
            let s = Scenario::from_file(&scenario_file(name), &sets).unwrap();
            for spec in &s.runs {
                let mut ticks = 0;
                let mut last_sigma = [0.0; 2];
                let o = run(
                    spec,
                    &scenario_file(name),
                    &root().join("models"),
                    &mut |t| {
                        ticks += 1;
                        assert!(t.spatial_reference.is_some());
                        assert_eq!(t.telemetry.space.task_error_len(), 12);
                        last_sigma = [0, 1].map(|k| t.telemetry.sigma_estimate[k][0]);
                    },
                )
                .unwrap_or_else(|e| panic!("{name} {} on {plant}: {e}", spec.name));
                assert_eq!(ticks, 250);
                assert_eq!(
                    (o.space.name(), o.object.to_string(), o.plant.name()),
                    ("kinematic", "none".to_string(), plant)
                );
                assert!((o.sim_time_s - 0.5).abs() < 1e-9);
                assert!(last_sigma.iter().all(|s| s.is_finite()));
                // Kinematic control holds no object: its outcome has no steady state to report.
                assert!(o.regulation().is_none());
            }
        }
    }
}

#[test]
fn a_kinematic_file_is_checked_field_by_field() {
    let file = scenario_file("clik-redundant");
    let bad = |set: &str| {
        Scenario::from_file(&file, &[set.to_string()])
            .expect_err(set)
            .to_string()
    };
    assert!(bad("controller.k=-1").contains("controller.k"));
    assert!(bad("spatial.gain=1").contains("unknown field"));
    assert!(bad("controller.k_c=0").contains("controller.k_c"));
    assert!(bad("controller.alpha=0.5").contains("controller"));
    assert!(bad("plant.dt=0.002").contains("plant.dt"));
    assert!(bad("object.kind=rigid").contains("object.kind"));
    assert!(bad("spatial.start.pose.p_a=[0.0, 1.0]").contains("p_a"));
    // A CLIK parameter belongs to the kinematic law only.
    let planar = scenario_file("compress-5mm");
    let e = Scenario::from_file(&planar, &["controller.k=500.0".into()]).unwrap_err();
    assert!(e.to_string().contains("controller.k"), "{e}");
    // A planar scenario refuses a [spatial] task.
    let e = Scenario::from_file(&planar, &["spatial.phases=[]".into()]).unwrap_err();
    assert!(e.to_string().contains("spatial"), "{e}");
}

/// Test 1. Measured (rapier and reference agree to the digits shown): max |e_t| 9.5e-6 over
/// the run (phase 4), max servo error 2.7e-3 rad (phase 2, the wrist axes against their
/// Coulomb friction) and 2.2e-3 m on the slide, manipulability of the absolute position 0.508 at the end of phase 5 with
/// the secondary task against 0.470 without (phase means 0.422 and 0.394).
#[test]
fn clik_redundant_tracks_the_task_and_phase_5_raises_the_manipulability() {
    let with = run_variant("clik-redundant", "thesis", &[]).unwrap();
    let without = run_variant("clik-redundant", "no-secondary-task", &[]).unwrap();
    let (k, k0) = (kin(&with), kin(&without));
    println!(
        "thesis: max |e_t| {:.3e}, max servo {:.3e} rad (slide {:.3e} m), final window servo {:.3e}, start residual {:.1e}",
        k.max_task_error,
        k.max_servo_error,
        k.max_slide_servo_error,
        k.final_servo_error,
        k.start_residual
    );
    assert!(k.start_residual < 1e-9, "{}", k.start_residual);
    assert!(k.max_task_error < 2e-5, "{}", k.max_task_error);
    assert!(k.final_task_error < 1e-9);
    assert!(k.max_servo_error < 5e-3, "{}", k.max_servo_error);
    assert!(
        k.max_slide_servo_error < 3e-3,
        "{}",
        k.max_slide_servo_error
    );
    assert!(with.settled && without.settled);
    // Switching the secondary task on at the start of phase 5 steps arm 2's null-space velocity
    // reference (k_c ∇c of (3.9)); its axis loops saturate briefly then (57 of the 19 000
    // loop updates, measured), and never without the secondary task.
    println!(
        "torque saturations: with {:?}, without {:?}",
        with.torque_saturations, without.torque_saturations
    );
    assert_eq!(without.torque_saturations, [0, 0]);
    assert!(with.torque_saturations[0] == 0 && with.torque_saturations[1] < 100);
    // Phase 5 (index 4): the same motion with and without the secondary task.
    let p5 = |k: &KinematicOutcome| {
        k.phases
            .iter()
            .find(|p| p.index == Some(4))
            .cloned()
            .expect("phase 5")
    };
    let (a, b) = (p5(k), p5(k0));
    println!(
        "phase 5 manipulability: with {:.4} → {:.4} (mean {:.4}), without {:.4} → {:.4} (mean {:.4})",
        a.manipulability_start,
        a.manipulability_end,
        a.manipulability_mean,
        b.manipulability_start,
        b.manipulability_end,
        b.manipulability_mean
    );
    assert!(a.secondary_task && !b.secondary_task);
    assert!((a.manipulability_start - b.manipulability_start).abs() < 1e-9);
    assert!(a.manipulability_end > b.manipulability_end + 0.02);
    assert!(a.manipulability_mean > b.manipulability_mean + 0.01);
    // The task is met just as well with the secondary task on.
    assert!(a.max_task_error < 2e-5 && b.max_task_error < 2e-5);
    // The phases before 5 are the same run.
    for i in 0..4 {
        assert_eq!(k.phases[i].max_task_error, k0.phases[i].max_task_error);
    }
}

/// The exact smallest singular value of arm `k`'s Jacobian at `q` (SVD).
fn sigma_min(model: &Model, q: &[f64]) -> f64 {
    let mut ws = Workspace::new(model);
    forward_kinematics(model, &mut ws, q);
    let mut j = Matrix6xX::zeros(model.dof());
    frame_jacobian(model, &ws, model.frame_index("ee").unwrap(), &mut j);
    j.singular_values().min()
}

fn load(name: &str) -> Model {
    Model::from_urdf_file(&root().join(format!("models/{name}.urdf"))).unwrap()
}

/// Test 2. Measured: σ_min(J₂) at the start 1.8e-8 (telemetry, from J Jᵀ; SVD below), largest
/// CLIK joint speed 1.28 rad/s (slide 0.093 m/s), largest measured 1.30 rad/s, λ up to 0.1, max
/// |e_t| 3.6e-3 while in the damped region, final |e_t| 1.5e-15; the same on both plants.
#[test]
fn clik_singular_starts_singular_keeps_speeds_bounded_and_reaches_the_goal() {
    for plant in ["rapier", "reference"] {
        let o = run_variant("clik-singular", "thesis", &[&format!("plant.kind={plant}")])
            .unwrap_or_else(|e| panic!("{plant}: {e}"));
        let k = kin(&o);
        let exact = sigma_min(&load("smart3s_7ax"), &k.q_start[1]);
        println!(
            "{plant}: σ_min(J_2) at the start {exact:.2e} (SVD), telemetry {:.2e}; estimate {:.2e}; max |q̇| {:.3} rad/s (measured {:.3}), slide {:.3} m/s; λ max {:?}; max |e_t| {:.2e}, final {:.2e}",
            k.sigma_min_start[1],
            k.sigma_estimate_start[1][0],
            k.max_joint_speed,
            k.max_measured_joint_speed,
            k.max_slide_speed,
            k.max_damping,
            k.max_task_error,
            k.final_task_error
        );
        assert!(exact < 1e-3, "{exact}");
        assert!(k.sigma_min_start[1] < 1e-3);
        assert!(k.sigma_estimate_start[1][0] < 1e-3);
        assert!(k.sigma_min_start[0] > 0.1, "arm 1 is regular");
        // DLS engaged at full damping in the singular region.
        assert!((k.max_damping[1] - 0.1).abs() < 1e-6);
        assert!(k.max_joint_speed < 2.0, "{}", k.max_joint_speed);
        assert!(k.max_measured_joint_speed < 2.0);
        assert!(k.max_slide_speed < 0.2);
        assert!(k.max_task_error < 1e-2, "{}", k.max_task_error);
        assert!(k.final_task_error < 1e-6, "{}", k.final_task_error);
        assert!(k.max_servo_error < 5e-3, "{}", k.max_servo_error);
        assert!(k.max_sigma_estimate_error < 1e-3);
        assert!(o.settled);
    }
    // Without damping, the pseudo-inverse refuses the singular start.
    match run_variant("clik-singular", "thesis", &["controller.damped=false"]) {
        Err(RunError::Control { time, .. }) => assert_eq!(time, 0.0),
        other => panic!(
            "expected a singular-Jacobian refusal, got {:?}",
            other.map(|o| o.name)
        ),
    }
}

/// One axis loop as the design sees it: inertia `m` under a torque held for 1 ms, the PID of
/// [`sim::JointPid`] (integral updated, then used). State `[q, q̇, ∫e]`, zero
/// reference.
fn axis_loop(m: f64, kp: f64, ki: f64, kd: f64) -> Matrix3<f64> {
    let t = 1e-3;
    // τ = K_p e + K_i (I + T e) − K_d q̇ with e = −q.
    let tau = Vector3::new(-(kp + ki * t), -kd, ki);
    let mut a = Matrix3::new(1.0, t, 0.0, 0.0, 1.0, 0.0, -t, 0.0, 1.0);
    let b = Vector3::new(t * t / (2.0 * m), t / m, 0.0);
    a += b * tau.transpose();
    a
}

/// The axis loops at both starts: every joint's gains from `M_jj(q₀)`; the sampled closed loop
/// is stable for true inertias from ¼ to 4 × the design one (spectral radius 0.97–0.99); a raw
/// unit step settles within 2 % in 0.16 s with a 25 % overshoot. Some overshoot is unavoidable
/// for any PID on an inertia (the loop is type 3: the integral of the step error vanishes, so the
/// response must cross its target); moving the integral pole slower only trades it for settling
/// time (β = 0.1: 11 % but 0.5 s). The CLIK references are smooth ramps with q̇_r fed forward,
/// which the loops follow within 2.7e-3 rad (see the runs).
#[test]
fn axis_loop_gains_are_stable_at_1khz_and_well_damped() {
    let models = [load("smart3s_6ax"), load("smart3s_7ax")];
    for name in ["clik-redundant", "clik-singular"] {
        let o = run_variant(
            name,
            "thesis",
            &["duration=0.002", "steady_state_window=0.002"],
        )
        .unwrap();
        let k = kin(&o);
        for (arm, model) in models.iter().enumerate() {
            let q0 = &k.q_start[arm];
            let pid = servo_gains(model, q0, 50.0).unwrap();
            assert_eq!(pid.kp.as_slice(), k.servo_kp[arm].as_slice());
            let mut ws = Workspace::new(model);
            let mjj = crba(model, &mut ws, q0).diagonal();
            for j in 0..model.dof() {
                let (kp, ki, kd) = (pid.kp[j], pid.ki[j], pid.kd[j]);
                for ratio in [0.25, 0.5, 1.0, 2.0, 4.0] {
                    let a = axis_loop(mjj[j] * ratio, kp, ki, kd);
                    let rho = a
                        .complex_eigenvalues()
                        .iter()
                        .map(|c| c.norm())
                        .fold(0.0, f64::max);
                    assert!(
                        rho < 1.0,
                        "{name} arm {arm} joint {j}: ρ = {rho} at {ratio} × M_jj"
                    );
                }
            }
        }
    }
    // Step response of the nominal loop (the same for every joint: the gains scale with m).
    let (m, w) = (1.0, 50.0);
    let (kp, ki, kd) = (3.0 * m * w * w, m * w * w * w, 3.0 * m * w);
    let mut x = Vector3::new(-1.0, 0.0, 0.0); // q − q_r = −1: a unit step of the reference
    let a = axis_loop(m, kp, ki, kd);
    let (mut peak, mut settle) = (f64::NEG_INFINITY, 0.0);
    for n in 1..=2000 {
        x = a * x;
        let y = x[0] + 1.0;
        peak = peak.max(y);
        if (y - 1.0).abs() > 0.02 {
            settle = n as f64 * 1e-3;
        }
    }
    println!(
        "unit step: overshoot {:.1} %, 2 % settling {settle:.3} s",
        100.0 * (peak - 1.0)
    );
    assert!(peak - 1.0 < 0.26, "overshoot {}", peak - 1.0);
    assert!(settle < 0.2, "settling {settle}");
    assert!((x[0]).abs() < 1e-6);
}
