//! Finding (e) of digest §10, α = 0 with a deformable object, through the linearised sampled
//! loop (`scenario::stability`) and the simulations it predicts.

use std::path::{Path, PathBuf};

use scenario::Scenario;
use scenario::cell::Cell;
use scenario::run::run;
use scenario::stability::{Spectrum, spectrum};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn file() -> PathBuf {
    root().join("scenarios/alpha0-drift.toml")
}

fn spec(variant: &str, sets: &[&str]) -> scenario::RunSpec {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = Scenario::from_file(&file(), &sets).unwrap_or_else(|e| panic!("{e}"));
    s.runs
        .into_iter()
        .find(|r| r.name == variant)
        .expect("variant")
}

fn spectrum_of(variant: &str, sets: &[&str], period: f64) -> Spectrum {
    spectrum(
        &spec(variant, sets),
        &file(),
        &root().join("models"),
        period,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Growth rate (1/s) and frequency (Hz) of the internal force's oscillation in a simulation: a
/// least-squares line through the logarithms of its peaks `|f_x|` between `from` and `to`
/// seconds, and their spacing (two peaks of `|f_x|` per period).
fn simulated_oscillation(variant: &str, plant: &str, from: f64, to: f64) -> (f64, f64) {
    let set = format!("plant.kind=\"{plant}\"");
    let spec = spec(variant, &[&set]);
    let cell =
        Cell::from_file(&root().join("scenarios/cell.toml"), &root().join("models")).unwrap();
    let mut series = Vec::new();
    run(&spec, &file(), &root().join("models"), &mut |t| {
        let f = t
            .internal_world
            .pair()
            .fixed_rows::<3>(0)
            .dot(cell.planar().unwrap().plane.x_axis());
        series.push((t.time, f));
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let peaks: Vec<(f64, f64)> = series
        .windows(3)
        .filter(|w| w[1].1.abs() > w[0].1.abs() && w[1].1.abs() >= w[2].1.abs())
        .map(|w| (w[1].0, w[1].1.abs().ln()))
        .filter(|&(t, _)| t >= from && t <= to)
        .collect();
    assert!(peaks.len() >= 5, "{plant}: {} peaks", peaks.len());
    let n = peaks.len() as f64;
    let (mt, my) = (
        peaks.iter().map(|p| p.0).sum::<f64>() / n,
        peaks.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let growth = peaks.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum::<f64>()
        / peaks.iter().map(|p| (p.0 - mt).powi(2)).sum::<f64>();
    let spacing = (peaks[peaks.len() - 1].0 - peaks[0].0) / (n - 1.0);
    (growth, 1.0 / (2.0 * spacing))
}

const T: f64 = ports::CONTROL_PERIOD;
/// Perfect gravity compensation: then the start of the squeeze task is an equilibrium for any α.
const EXACT_GRAVITY: &str = "controller.arm_mass_estimate=[1.0, 1.0]";

/// Growth rate (1/s) and frequency (Hz) of the least stable eigenvalue.
fn slowest(s: &Spectrum) -> (f64, f64) {
    let (re, im) = s.eigenvalues[0];
    (
        s.spectral_radius.ln() / s.period_s,
        im.atan2(re).abs() / (2.0 * std::f64::consts::PI * s.period_s),
    )
}

#[test]
fn without_an_object_alpha_zero_leaves_one_neutral_mode_per_internal_direction() {
    // α = 0, no object, exact gravity: the equilibria are every q with W†W J⁻ᵀ K_p q̃ = 0 (joint
    // space) or e_a = 0 (operational space), 3 conditions on 6 joints. A 3-dimensional manifold
    // of rest states: the one-period map has the eigenvalue 1 three times, once per planar
    // internal direction, and the rest inside the unit circle. α = 0.5 restores an isolated
    // equilibrium.
    for space in ["joint", "operational"] {
        let set = format!("controller.kind=\"{space}\"");
        let s = spectrum_of("joint-a0-none", &[EXACT_GRAVITY, &set], T);
        println!("{space}, α = 0: {:?}", &s.eigenvalues[..4]);
        assert!(s.fixed_point_residual < 1e-12, "{}", s.fixed_point_residual);
        assert_eq!(s.neutral_modes, 3);
        let (re, im) = s.eigenvalues[3];
        assert!(re.hypot(im) < 0.999, "the fourth |λ| = {}", re.hypot(im));
        let s = spectrum_of(
            "joint-a0-none",
            &[EXACT_GRAVITY, &set, "controller.alpha=0.5"],
            T,
        );
        println!("{space}, α = 0.5: ρ = {}", s.spectral_radius);
        assert_eq!(s.neutral_modes, 0);
        assert!(s.spectral_radius < 0.99);
    }
}

#[test]
fn alpha_zero_stability_margin_vanishes_in_proportion_to_the_object_stiffness() {
    // Along the internal directions the α = 0 laws leave only the damping (K_d, friction) and
    // the object's stiffness k: an overdamped mode s ≈ −k/c, so 1 − ρ ≈ T k / c ∝ k. Scaling
    // every stiffness by 1/10 must divide the margin by 10 (the operational-space law, and the
    // joint-space law with the models' friction).
    for variant in ["operational-a0-soft-frictionless", "joint-a0-soft"] {
        let margins: Vec<f64> = [1.0, 0.1, 0.01]
            .iter()
            .map(|scale| {
                let (k, kr) = (1e3 * scale, 1e2 * scale);
                let set = format!("object.stiffness=[{k}, {k}, {k}, {kr}, {kr}, {kr}]");
                let s = spectrum_of(variant, &[EXACT_GRAVITY, &set], T);
                assert!(s.fixed_point_residual < 1e-12, "{}", s.fixed_point_residual);
                1.0 - s.spectral_radius
            })
            .collect();
        println!("{variant}: 1 − ρ = {margins:?}");
        assert!(margins[0] > 0.0 && margins[0] < 1e-3);
        for w in margins.windows(2) {
            let ratio = w[0] / w[1];
            assert!((ratio - 10.0).abs() < 0.3, "{variant}: ratio {ratio}");
        }
    }
}

#[test]
fn joint_space_alpha_zero_flutters_with_a_compliant_object_at_any_sampling_rate() {
    // Finding (e). Without joint friction the α = 0 joint-space law is unstable with the very
    // compliant object: a complex pair outside the unit circle. Its growth rate ln|λ|/T is the
    // same at T = 2 ms and 0.5 ms (plant step 0.1 ms for both), so the sampling is not the cause:
    // the filtered stiffness is not symmetric (next test), and with the object's compliance its
    // circulatory part pumps energy into the internal directions (flutter). α = 0.5 and the
    // models' friction both keep the loop stable.
    let s = spectrum_of("joint-a0-soft-frictionless", &[], T);
    let (growth, frequency) = slowest(&s);
    println!(
        "α = 0, no friction: ρ = {}, growth {growth:.4}/s at {frequency:.3} Hz",
        s.spectral_radius
    );
    assert!(s.fixed_point_residual < 1e-12, "{}", s.fixed_point_residual);
    assert!(s.spectral_radius > 1.001);
    assert!(
        s.eigenvalues[0].1.abs() > 1e-3,
        "a complex pair: {:?}",
        s.eigenvalues[0]
    );
    let fine = ["plant.dt=0.0001"];
    let rates: Vec<f64> = [T, 0.0005]
        .iter()
        .map(|&period| slowest(&spectrum_of("joint-a0-soft-frictionless", &fine, period)).0)
        .collect();
    println!("growth at T = 2 ms and 0.5 ms, plant step 0.1 ms: {rates:?}");
    assert!(
        rates[0] > 0.0 && (rates[0] / rates[1] - 1.0).abs() < 0.02,
        "{rates:?}"
    );
    for other in ["joint-a05-soft-frictionless", "joint-a0-soft"] {
        let s = spectrum_of(other, &[], T);
        println!("{other}: ρ = {}", s.spectral_radius);
        assert!(
            s.spectral_radius < 1.0 - 1e-4,
            "{other}: {}",
            s.spectral_radius
        );
    }
}

#[test]
fn both_plants_grow_at_the_rate_and_frequency_the_linearisation_predicts() {
    // The squeeze sets the unstable mode going; between 1.2 s and 3 s (|f_x| from ≈ 1.5 N to
    // 20 N, before the torques saturate) it grows on both plants as the eigenvalue says.
    let (growth, frequency) = slowest(&spectrum_of("joint-a0-soft-frictionless", &[], T));
    for plant in ["reference", "rapier"] {
        let (g, f) = simulated_oscillation("joint-a0-soft-frictionless", plant, 1.2, 3.0);
        println!("{plant}: growth {g:.4}/s vs {growth:.4}/s, {f:.3} Hz vs {frequency:.3} Hz");
        assert!((g / growth - 1.0).abs() < 0.05, "{plant}: {g} vs {growth}");
        assert!(
            (f / frequency - 1.0).abs() < 0.05,
            "{plant}: {f} vs {frequency}"
        );
    }
}

/// `‖K − Kᵀ‖ / ‖K + Kᵀ‖` of the law's stiffness `K = −∂τ/∂q` at the start (q̇ = 0, no wrench),
/// by central differences over both arms' joints.
fn stiffness_asymmetry(variant: &str, sets: &[&str]) -> f64 {
    let spec = spec(variant, sets);
    let cell =
        Cell::from_file(&root().join("scenarios/cell.toml"), &root().join("models")).unwrap();
    let compiled = scenario::Variant::compile(&spec, &file(), &root().join("models")).unwrap();
    let (_, mut reg) = scenario::planar::regulator(&compiled).unwrap();
    let q0 = [0, 1].map(|k| nalgebra::Vector3::from(cell.start_config.q_planar[k]));
    let zero = [nalgebra::Vector3::zeros(); 2];
    let mut k = nalgebra::Matrix6::zeros();
    let eps = 1e-6;
    for j in 0..6 {
        let mut tau = |d: f64| {
            let mut q = q0;
            q[j / 3][j % 3] += d;
            let t = reg.torque_at(&q, &zero, &zero).unwrap();
            nalgebra::Vector6::from_iterator(t.iter().flat_map(|v| v.iter().copied()))
        };
        let col = -(tau(eps) - tau(-eps)) / (2.0 * eps);
        k.set_column(j, &col);
    }
    (k - k.transpose()).norm() / (k + k.transpose()).norm()
}

#[test]
fn the_filtered_stiffness_is_symmetric_only_without_filtering() {
    // Where the flutter comes from. At q̃ = 0 the joint-space law's stiffness is
    // Jᵀ (W†W + α V V†) J⁻ᵀ K_p + ∂ĝ/∂q, the operational one J_tᵀ Φᵀ (Σ + α Σ̄) Φ⁻ᵀ K_p ∂e_t/∂q
    // + ∂ĝ/∂q. For α = 1 the filters are the identity: K_p (+ a Hessian) and J_tᵀ K_p S J_t
    // (S = diag(1, 1, ½) from ε̃ = sin(ϑ̃/2)), symmetric. For α < 1 both filters are oblique
    // projections: a non-symmetric, circulatory stiffness, which a compliant object lets act
    // along the internal directions.
    let cases = [
        ("joint-a1-soft", 1.0),
        ("joint-a0-soft", 0.0),
        ("operational-a0-soft-frictionless", 0.0),
    ];
    for (variant, alpha) in cases {
        let set = format!("controller.alpha={alpha}");
        let a = stiffness_asymmetry(variant, &[&set]);
        println!("{variant}, α = {alpha}: ‖K − Kᵀ‖/‖K + Kᵀ‖ = {a:.3e}");
        if alpha == 1.0 {
            assert!(a < 1e-9, "{variant}: {a}");
        } else {
            assert!(a > 1e-3, "{variant}: {a}");
        }
    }
    let a = stiffness_asymmetry(
        "operational-a0-soft-frictionless",
        &["controller.alpha=1.0"],
    );
    println!("operational, α = 1: {a:.3e}");
    assert!(a < 1e-9, "{a}");
}
#[test]
fn a_computation_delay_is_carried_by_the_linearisation_and_agrees_with_the_runs() {
    // The sampling state joins the plant's: difference velocities add the previous positions
    // (6), a delay of one period the queued torques (6). With one period of delay the
    // frictionless operational-space law is unstable (a fast mode near 39 Hz) and its run
    // leaves the joint limits; without the delay, or with the models' friction, it is stable
    // and its run completes.
    let delayed = ["controller.delay=1"];
    let s = spectrum_of("operational-a0-soft-frictionless", &delayed, T);
    assert_eq!(s.eigenvalues.len(), 18);
    let (growth, frequency) = slowest(&s);
    println!(
        "delay 1: ρ = {}, growth {growth:.2}/s at {frequency:.1} Hz",
        s.spectral_radius
    );
    assert!(s.spectral_radius > 1.01, "{}", s.spectral_radius);
    let both = ["controller.delay=1", "controller.velocity=\"difference\""];
    assert_eq!(spectrum_of("joint-a0-soft", &both, T).eigenvalues.len(), 24);
    // On the reference plant, whose joints have no hard stops (Rapier's stop at their limits).
    let outcome = |sets: &[&str]| {
        let sets: Vec<&str> = sets
            .iter()
            .copied()
            .chain(["plant.kind=\"reference\""])
            .collect();
        let sp = spec("operational-a0-soft-frictionless", &sets);
        run(&sp, &file(), &root().join("models"), &mut |_| {})
    };
    assert!(matches!(
        outcome(&delayed),
        Err(scenario::run::RunError::Diverged { .. })
    ));
    for sets in [&[][..], &["controller.delay=1", "plant.friction=true"][..]] {
        let s = spectrum_of("operational-a0-soft-frictionless", sets, T);
        println!("{sets:?}: ρ = {}", s.spectral_radius);
        assert!(s.spectral_radius < 1.0);
        assert!(outcome(sets).is_ok(), "{sets:?}");
    }
}
