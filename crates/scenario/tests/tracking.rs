//! Model-based trajectory tracking (control::trajectory_tracking) in the scenarios that ask for
//! it: the error dynamics its gains set, the reduction to the thesis' regulators at a set point,
//! the circle's errors and internal force against the regulator's, model errors, the rigid
//! object's external wrench against m·a, and both plants side by side.

use std::path::{Path, PathBuf};

use control::Controller;

use scenario::closed_loop::ClosedLoop;
use scenario::controllers::{ControllerKind, FeedbackKind};
use scenario::planar::{PlanarTasked, plant_config, regulator, task};
use scenario::run::{Outcome, run};
use scenario::sampling::Sampling;
use scenario::{RunSpec, Scenario};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn models() -> PathBuf {
    root().join("models")
}

fn scenario_file(name: &str) -> PathBuf {
    root().join(format!("scenarios/{name}.toml"))
}

fn spec(scenario: &str, variant: &str, sets: &[String]) -> RunSpec {
    let s = Scenario::from_file(&scenario_file(scenario), sets).unwrap();
    s.runs
        .into_iter()
        .find(|r| r.name == variant)
        .unwrap_or_else(|| panic!("{scenario} has a variant {variant}"))
}

fn outcome(scenario: &str, variant: &str, sets: &[String]) -> Outcome {
    run(
        &spec(scenario, variant, sets),
        &scenario_file(scenario),
        &models(),
        &mut |_| {},
    )
    .unwrap()
}

/// The closed loop of a planar variant built by hand (as `run` builds it), its task follower
/// changed by `edit` first (an offset start, a held set point).
fn closed_loop(
    spec: &RunSpec,
    file: &Path,
    edit: impl FnOnce(&mut PlanarTasked),
) -> ClosedLoop<dyn sim::Plant, PlanarTasked> {
    let compiled = scenario::Variant::compile(spec, file, &models()).unwrap();
    let cell = &*compiled.cell;
    let plant = spec
        .plant
        .kind
        .build(&plant_config(spec, cell).unwrap())
        .unwrap();
    let (_, reg) = regulator(&compiled).unwrap();
    let mut tasked = PlanarTasked::new(reg, task(spec, cell).unwrap());
    edit(&mut tasked);
    let sampling = Sampling::new(
        spec.controller.velocity,
        spec.controller.delay,
        ports::CONTROL_PERIOD,
    );
    ClosedLoop::new(plant, Box::new(tasked), sampling, ports::CONTROL_PERIOD)
}

/// `(λ, A, B)` of the least-squares fit `e(t) ≈ (A + B t) e^{−λt}` (a critically damped decay):
/// for each λ of a fine grid around `around`, `A`, `B` by linear least squares (the basis
/// `e^{−λt}`, `t e^{−λt}`); the λ of least residual.
fn fit_critically_damped(samples: &[(f64, f64)], around: f64) -> (f64, f64, f64) {
    let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
    for k in 0..=2000 {
        let lambda = around * (0.5 + k as f64 / 2000.0);
        let basis = |t: f64| ((-lambda * t).exp(), t * (-lambda * t).exp());
        let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(t, e) in samples {
            let (f1, f2) = basis(t);
            (s11, s12, s22) = (s11 + f1 * f1, s12 + f1 * f2, s22 + f2 * f2);
            (r1, r2) = (r1 + f1 * e, r2 + f2 * e);
        }
        let det = s11 * s22 - s12 * s12;
        let (a, b) = ((s22 * r1 - s12 * r2) / det, (s11 * r2 - s12 * r1) / det);
        let residual: f64 = samples
            .iter()
            .map(|&(t, e)| {
                let (f1, f2) = basis(t);
                (e - a * f1 - b * f2).powi(2)
            })
            .sum();
        if residual < best.0 {
            best = (residual, lambda, a, b);
        }
    }
    (best.1, best.2, best.3)
}

/// The 2 s circle with the reference started 1 mm off the arms (along planar x): with inertia
/// feedback, ζ = 1 and an exact model the absolute error obeys `ë + 2ω ė + ω² e = 0`,
/// `e(0) = 1 mm`, `ė(0) = 0` (the circle starts at rest), so `e(t) = e₀ (1 + ωt) e^{−ωt}`; the
/// fitted exponent is within 10 % of ω = 40 (the default) and 25 rad/s, in both spaces, and the
/// fitted `A`, `B` within 10 % of `e₀`, `ω e₀`. On a frictionless plant (the laws' friction
/// model is then none): with friction the laws compensate it at the desired velocity, and while
/// the arms close the 1 mm the plant's friction at the actual velocity, in its stick zone, is
/// not the one compensated (the fit then gives 23 1/s for 40).
#[test]
fn the_tracking_error_decays_at_the_rate_its_gains_set() {
    let file = scenario_file("track-circle");
    let e0 = 1e-3;
    for variant in ["joint-tracking-a1-2s", "operational-tracking-a1-2s"] {
        for omega in [40.0, 25.0] {
            let mut s = spec("track-circle", variant, &["plant.friction=false".into()]);
            s.controller.bandwidth = Some(omega);
            let mut lp = closed_loop(&s, &file, |tasked| {
                let mut t = tasked.task().clone();
                t.start.p_a.x += e0;
                *tasked = PlanarTasked::new(tasked.law.clone(), t);
            });
            let mut samples = Vec::new();
            for _ in 0..150 {
                lp.sense();
                lp.control().unwrap();
                let e = &lp.controller.telemetry().task_error;
                samples.push((lp.measurement.time, e[0].hypot(e[1])));
                lp.actuate().unwrap();
            }
            let (rate, a, b) = fit_critically_damped(&samples, omega);
            println!(
                "{variant}, ω = {omega}: fitted rate {rate:.2} 1/s, A = {a:.3e} m, B = {b:.3e} m/s"
            );
            assert!(
                (rate / omega - 1.0).abs() < 0.1,
                "{variant}: the error decays at {rate:.2} 1/s, the gains set {omega}"
            );
            assert!((a / e0 - 1.0).abs() < 0.1 && (b / (omega * e0) - 1.0).abs() < 0.1);
        }
    }
}

/// With stiffness feedback (the thesis' gains), the model terms off and the reference held at a
/// set point, the tracking laws are the thesis' regulators (4.5), (4.26), (5.20)+(5.38),
/// (5.46): from the compress-5mm start held at its squeezed goal, the same joint trajectories
/// on the reference plant for 1 s (to 1e-9 rad; they agree to the last bit).
#[test]
fn the_tracking_laws_reduce_to_the_thesis_regulators_at_a_set_point() {
    let file = scenario_file("compress-5mm");
    for (variant, tracking) in [
        ("joint-a1", ControllerKind::JointTracking),
        ("joint-a05-loop", ControllerKind::JointTracking),
        ("operational-a1", ControllerKind::OperationalTracking),
        ("operational-a05-loop", ControllerKind::OperationalTracking),
    ] {
        let thesis = spec(
            "compress-5mm",
            variant,
            &["plant.kind=\"reference\"".into()],
        );
        let mut law = thesis.clone();
        law.controller.kind = tracking;
        law.controller.feedback = Some(FeedbackKind::Stiffness);
        law.controller.feedforward = Some(false);
        let trajectory = |spec: &RunSpec| -> Vec<Vec<f64>> {
            let mut lp = closed_loop(spec, &file, |tasked| {
                let goal = tasked.task().goal();
                tasked.hold(goal);
            });
            (0..500)
                .map(|_| {
                    lp.step().unwrap();
                    let m = &lp.measurement;
                    m.arms.iter().flat_map(|a| a.q.iter().copied()).collect()
                })
                .collect()
        };
        let (a, b) = (trajectory(&thesis), trajectory(&law));
        let moved = a
            .last()
            .unwrap()
            .iter()
            .zip(&a[0])
            .any(|(x, y)| (x - y).abs() > 1e-3);
        assert!(moved, "{variant}: the set point moves the arms");
        let worst = a
            .iter()
            .zip(&b)
            .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
            .fold(0.0, f64::max);
        println!("{variant}: largest joint difference {worst:e} rad");
        assert!(
            worst <= 1e-9,
            "{variant}: the trajectories differ by {worst:e} rad"
        );
    }
}

/// The 1 s circle on the reference plant with exact models: the tracking laws' errors stay
/// below 1e-4 m and 1e-4 rad (absolute and relative), the regulator's are more than 100 times
/// larger; the peak internal force of the filtered tracking law (α = 0.5, with and without the
/// loop) and of α = 1 stays within 1 N of h_int,d = 0, where the regulator's passes 300 N.
#[test]
fn on_the_1s_circle_the_tracking_laws_keep_errors_and_internal_force_down() {
    let regulator = outcome("track-circle", "joint-a1", &[])
        .motion()
        .copied()
        .unwrap();
    for variant in [
        "joint-tracking-a1",
        "joint-tracking-a05",
        "joint-tracking-a05-loop",
        "operational-tracking-a1",
        "operational-tracking-a05",
        "operational-tracking-a05-loop",
    ] {
        let m = outcome("track-circle", variant, &[])
            .motion()
            .copied()
            .unwrap();
        let errors = [
            m.absolute_position_error.peak,
            m.absolute_orientation_error.peak,
            m.relative_position_error.peak,
            m.relative_orientation_error.peak,
        ];
        println!(
            "{variant}: peak errors {errors:?}, internal force {:.3} N (regulator: {:.2e} m, {:.1} N)",
            m.internal_force.peak,
            regulator.absolute_position_error.peak,
            regulator.internal_force.peak
        );
        assert!(errors.iter().all(|e| *e < 1e-4), "{variant}: {errors:?}");
        assert!(regulator.absolute_position_error.peak > 100.0 * errors[0]);
        assert!(regulator.relative_position_error.peak > 100.0 * errors[2]);
        assert!(
            m.internal_force.peak < 1.0,
            "{variant}: {}",
            m.internal_force.peak
        );
    }
    assert!(regulator.internal_force.peak > 300.0);
}

/// Arm models 10 % heavy (M̂, Ĉ, ĝ): the errors stay bounded (below 1 mm on the 1 s circle, the
/// regulator's are 42 mm), and where the internal force is commanded — the 5 mm squeeze during
/// the circle — the filter (α = 0.5) still cuts it against α = 1, in RMS and peak.
#[test]
fn with_10_percent_model_errors_the_errors_stay_bounded_and_the_filter_still_cuts_the_squeeze() {
    for variant in ["joint-tracking-a1-off10", "operational-tracking-a05-off10"] {
        let m = outcome("track-circle", variant, &[])
            .motion()
            .copied()
            .unwrap();
        println!(
            "{variant}: peak |e_a| {:.2e} m, |e_r| {:.2e} m",
            m.absolute_position_error.peak, m.relative_position_error.peak
        );
        assert!(m.absolute_position_error.peak < 1e-3 && m.relative_position_error.peak < 1e-3);
    }
    for space in ["joint", "operational"] {
        let f = |alpha: &str| {
            outcome(
                "squeeze-while-moving",
                &format!("{space}-tracking-{alpha}-off10"),
                &[],
            )
            .motion()
            .copied()
            .unwrap()
            .internal_force
        };
        let (full, filtered) = (f("a1"), f("a05"));
        println!(
            "{space}, 10 % off: internal force RMS {:.1} → {:.1} N, peak {:.1} → {:.1} N",
            full.rms, filtered.rms, full.peak, filtered.peak
        );
        assert!(filtered.rms < 0.85 * full.rms && filtered.peak < 0.85 * full.peak);
    }
}

/// A rigid 4 kg object on the 1 s circle: the grasp's resultant less the weight is the object's
/// `m a_C` (its centre's acceleration by second differences of the true end effectors): the
/// residual's RMS is below 2 % of the inertial force's.
#[test]
fn the_rigid_objects_external_wrench_is_its_mass_times_acceleration() {
    let m = outcome("track-circle", "joint-tracking-a1-rigid", &[])
        .motion()
        .copied()
        .unwrap();
    println!(
        "m·a RMS {:.3} N (peak {:.3}), residual RMS {:.4} N (peak {:.4})",
        m.inertial_force.rms,
        m.inertial_force.peak,
        m.external_residual.rms,
        m.external_residual.peak
    );
    let expected_peak = 4.0 * std::f64::consts::TAU.powi(2) * 0.1;
    assert!((m.inertial_force.peak / expected_peak - 1.0).abs() < 0.02);
    assert!(m.external_residual.rms < 0.02 * m.inertial_force.rms);
}

/// The 1 s circle's compliant-object variants on both plants at the same 0.1 ms step: every
/// RMS figure of the motion (the four errors, the internal force and moment) within 0.5 %. (The
/// rigid object's are left out: there the relative errors are the closures' residuals, 1e-15 on
/// the reference plant against Rapier's soft 1e-6.)
#[test]
fn both_plants_give_the_same_rms_figures_on_the_circle() {
    let names: Vec<String> = Scenario::from_file(&scenario_file("track-circle"), &[])
        .unwrap()
        .runs
        .into_iter()
        .filter(|r| r.object.kind() == scenario::spec::ObjectKind::Compliant)
        .filter(|r| !r.name.ends_with("-2s") && !r.name.ends_with("-4s"))
        .map(|r| r.name)
        .collect();
    assert!(names.len() >= 9, "{names:?}");
    for name in &names {
        let [reference, rapier] = ["reference", "rapier"].map(|p| {
            outcome("track-circle", name, &[format!("plant.kind=\"{p}\"")])
                .motion()
                .copied()
                .unwrap()
        });
        let rms = |m: &scenario::run::MotionFigures| {
            [
                m.absolute_position_error.rms,
                m.absolute_orientation_error.rms,
                m.relative_position_error.rms,
                m.relative_orientation_error.rms,
                m.internal_force.rms,
                m.internal_moment.rms,
            ]
        };
        let (a, b) = (rms(&reference), rms(&rapier));
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (y / x - 1.0).abs())
            .fold(0.0, f64::max);
        println!(
            "{name}: largest RMS difference between the plants {:.3} %",
            100.0 * worst
        );
        assert!(worst < 0.005, "{name}: {a:?} against {b:?}");
    }
}

/// `speed = 2` runs the phases twice as fast: task 2 at 1× with `speed = 2` is, to the last
/// bit, the 2× variant whose phase is written 1 s long.
#[test]
fn speed_runs_the_phases_faster_exactly() {
    let mut fast = spec("abs-move-fast", "joint-tracking-a1-1x", &[]);
    fast.speed = 2.0;
    fast.duration = 3.0;
    let written = spec("abs-move-fast", "joint-tracking-a1-2x", &[]);
    assert_eq!(written.duration, 3.0);
    let file = scenario_file("abs-move-fast");
    let [a, b] = [&fast, &written].map(|s| run(s, &file, &models(), &mut |_| {}).unwrap());
    assert_eq!(a.motion().copied(), b.motion().copied());
    assert_eq!(
        a.regulation().unwrap().steady_state,
        b.regulation().unwrap().steady_state
    );
    assert!(a.motion().copied().unwrap().internal_force.peak > 0.0);
}
