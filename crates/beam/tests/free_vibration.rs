//! The beam's own integrator ([`BeamBody::step`], the one the reference plant runs) in free
//! vibration: started in a bending mode, the undamped beam oscillates at that mode's
//! frequency (time domain against the eigenvalue and against beam theory) and, with the
//! trapezoidal θ = ½, keeps its energy over ten periods; backward Euler (θ = 1, the plants'
//! choice) instead damps it, as it should.

use beam::dynamics::{BeamBody, End};
use beam::modes::{Boundary, ModeKind, modes};
use beam::presets::{DEFAULT_SEGMENTS, uniform};
use beam::{Beam, Material, Section};
use nalgebra::{Isometry3, Vector3, Vector6};

const LENGTH: f64 = 1.0;
/// β_1 L of the first bending mode (free–free and clamped–clamped).
const BETA1_L: f64 = 4.730_040_745;

fn bar() -> Beam {
    let section = Section::Rectangle {
        width: 0.012,
        height: 0.010,
    };
    Beam::new(
        &uniform(section, Material::BRONZE, DEFAULT_SEGMENTS, 0.0),
        LENGTH,
    )
    .unwrap()
}

struct Run {
    /// Energy (kinetic + elastic) at each step, J.
    energy: Vec<f64>,
    /// Period from the zero crossings of the mid-span segment's velocity, s.
    period: f64,
    /// The mode's ω, rad/s.
    omega: f64,
}

/// Ten periods of the first x–z bending mode, started as a velocity field of 1 mm/s peak.
fn vibrate(boundary: Boundary, theta: f64) -> Run {
    let beam = bar();
    let mode = modes(&beam, boundary)
        .into_iter()
        .find(|m| m.kind == ModeKind::BendingXz)
        .unwrap();
    let x1 = Isometry3::identity();
    let x2 = Isometry3::translation(0.0, 0.0, LENGTH);
    let mut body = BeamBody::new(beam, &x1, &x2, Vector3::zeros());
    body.theta = theta;
    let rot = body.poses[0].rotation;
    let peak = mode.shape.amax();
    for (i, t) in body.twists.iter_mut().enumerate() {
        let s = mode.shape.fixed_rows::<6>(6 * i) * (1e-3 / peak);
        let v = rot * Vector3::new(s[0], s[1], s[2]);
        let w = rot * Vector3::new(s[3], s[4], s[5]);
        *t = Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
    }
    let omega = mode.omega;
    let period = std::f64::consts::TAU / omega;
    let h = period / 200.0;
    let zero = Vector6::zeros();
    let held = |k: usize| match boundary {
        Boundary::FreeFree => End::Free,
        Boundary::ClampedClamped => End::Prescribed {
            pose: if k == 0 { x1 } else { x2 },
            twist: zero,
        },
    };
    let frames = match boundary {
        Boundary::FreeFree => [None, None],
        Boundary::ClampedClamped => [Some((&x1, &zero)), Some((&x2, &zero))],
    };
    let mid = body.poses.len() / 2;
    // The mode deflects along the beam's z: W's y here.
    let axis = rot * Vector3::z();
    let mut energy = Vec::new();
    let mut crossings = Vec::new();
    let mut last = body.twists[mid].fixed_rows::<3>(0).dot(&axis);
    for step in 0..2000 {
        body.step(&mut [held(0), held(1)], h);
        energy.push(body.kinetic_energy() + body.elastic_energy(&frames));
        let now = body.twists[mid].fixed_rows::<3>(0).dot(&axis);
        if last.signum() != now.signum() {
            crossings.push((step as f64 + last / (last - now)) * h);
        }
        last = now;
    }
    let spans: Vec<f64> = crossings.windows(2).map(|w| w[1] - w[0]).collect();
    let period_measured = 2.0 * spans.iter().sum::<f64>() / spans.len() as f64;
    Run {
        energy,
        period: period_measured,
        omega,
    }
}

#[test]
fn a_bending_mode_vibrates_at_its_frequency_and_keeps_its_energy_with_the_trapezoidal_rule() {
    let beam = bar();
    let [iy, _] = Section::Rectangle {
        width: 0.012,
        height: 0.010,
    }
    .second_moments();
    let ei = Material::BRONZE.young * iy;
    let rho_a = beam.mass() / LENGTH;
    let theory = BETA1_L * BETA1_L * (ei / (rho_a * LENGTH.powi(4))).sqrt();
    for boundary in [Boundary::FreeFree, Boundary::ClampedClamped] {
        let run = vibrate(boundary, 0.5);
        let measured = std::f64::consts::TAU / run.period;
        let e0 = run.energy[0];
        let drift = run
            .energy
            .iter()
            .map(|e| (e - e0).abs() / e0)
            .fold(0.0, f64::max);
        eprintln!(
            "{boundary:?}: ω {measured:.3} rad/s (mode {:.3}, theory {theory:.3}); energy drift {drift:.2e}",
            run.omega
        );
        // The trapezoidal rule stretches the period by (ωh)²/12 ≈ 8e-5 at 200 steps a period.
        assert!((measured / run.omega - 1.0).abs() < 1e-3, "{boundary:?}");
        assert!((measured / theory - 1.0).abs() < 0.02, "{boundary:?}");
        assert!(drift < 0.01, "{boundary:?}: energy drift {drift:e}");
    }
}

#[test]
fn backward_euler_damps_the_same_vibration() {
    let run = vibrate(Boundary::ClampedClamped, 1.0);
    let last = *run.energy.last().unwrap();
    // Backward Euler keeps |1/(1 + iωh)|² = 1/(1 + (2π/200)²) of the energy per step.
    let per_step: f64 = 1.0 / (1.0 + (std::f64::consts::TAU / 200.0).powi(2));
    let expected = run.energy[0] * per_step.powi(1999);
    eprintln!(
        "energy {:.3e} → {last:.3e} (linear theory {expected:.3e})",
        run.energy[0]
    );
    assert!((last / expected - 1.0).abs() < 0.05);
}
