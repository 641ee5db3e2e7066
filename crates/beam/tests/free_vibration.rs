//! The beam's own integrator ([`BeamBody::step`], the one both plants run with the arms
//! attached at its ends) in free vibration: started in one of its first three bending modes,
//! free–free or clamped–clamped, the undamped beam oscillates at that mode's frequency (time
//! domain against the eigenvalue and against beam theory, (β_n L)² √(EI/ρAL⁴)) and, with the
//! trapezoidal θ = ½, keeps its energy over ten periods; backward Euler (θ = 1, the plants'
//! default) instead damps it, as it should.

use beam::dynamics::{BeamBody, End};
use beam::modes::{Boundary, ModeKind, modes};
use beam::presets::{DEFAULT_SEGMENTS, uniform};
use beam::{Beam, Material, Section};
use nalgebra::{Isometry3, Vector3, Vector6};

const LENGTH: f64 = 1.0;
/// β_n L of the first three bending modes (the same roots of cos βL cosh βL = 1 for free–free
/// and clamped–clamped).
const BETA_L: [f64; 3] = [4.730_040_745, 7.853_204_624, 10.995_607_838];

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
    /// Period from the zero crossings of the modal velocity, s.
    period: f64,
    /// The mode's ω, rad/s.
    omega: f64,
}

/// Ten periods of the `n`-th x–z bending mode (from 1), started as a velocity field of 1 mm/s
/// peak.
fn vibrate(boundary: Boundary, n: usize, theta: f64) -> Run {
    let beam = bar();
    let mode = modes(&beam, boundary)
        .into_iter()
        .filter(|m| m.kind == ModeKind::BendingXz)
        .nth(n - 1)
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
    // The modal velocity: the twists, in the beam's axes, projected on the shape (a node of
    // mode 2 sits at mid-span, so no single segment would do).
    let modal = |body: &BeamBody| -> f64 {
        body.twists
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let s = mode.shape.fixed_rows::<6>(6 * i);
                let v = rot.inverse() * Vector3::new(t[0], t[1], t[2]);
                let w = rot.inverse() * Vector3::new(t[3], t[4], t[5]);
                v.dot(&s.fixed_rows::<3>(0)) + w.dot(&s.fixed_rows::<3>(3))
            })
            .sum()
    };
    let mut energy = Vec::new();
    let mut crossings = Vec::new();
    let mut last = modal(&body);
    for step in 0..2000 {
        body.step(&mut [held(0), held(1)], h);
        energy.push(body.kinetic_energy() + body.elastic_energy(&frames));
        let now = modal(&body);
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
fn the_first_three_bending_modes_vibrate_at_their_frequencies_and_keep_their_energy() {
    let beam = bar();
    let [iy, _] = Section::Rectangle {
        width: 0.012,
        height: 0.010,
    }
    .second_moments();
    let ei = Material::BRONZE.young * iy;
    let rho_a = beam.mass() / LENGTH;
    for (boundary, (n, bl)) in [Boundary::FreeFree, Boundary::ClampedClamped]
        .into_iter()
        .flat_map(|b| (1..=3).zip(BETA_L).map(move |m| (b, m)))
    {
        let theory = bl * bl * (ei / (rho_a * LENGTH.powi(4))).sqrt();
        let run = vibrate(boundary, n, 0.5);
        let measured = std::f64::consts::TAU / run.period;
        let e0 = run.energy[0];
        let drift = run
            .energy
            .iter()
            .map(|e| (e - e0).abs() / e0)
            .fold(0.0, f64::max);
        eprintln!(
            "{boundary:?} mode {n}: ω {measured:.3} rad/s (eigenvalue {:.3}, theory {theory:.3}); energy drift {drift:.2e}",
            run.omega
        );
        // The trapezoidal rule stretches the period by (ωh)²/12 ≈ 8e-5 at 200 steps a period.
        assert!(
            (measured / run.omega - 1.0).abs() < 1e-3,
            "{boundary:?} mode {n}"
        );
        assert!(
            (measured / theory - 1.0).abs() < 0.02,
            "{boundary:?} mode {n}"
        );
        assert!(
            drift < 0.01,
            "{boundary:?} mode {n}: energy drift {drift:e}"
        );
    }
}

#[test]
fn backward_euler_damps_the_same_vibration() {
    let run = vibrate(Boundary::ClampedClamped, 1, 1.0);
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
