//! Contact grasps against their closed forms (issue 29), on the reference plant: a box on a
//! pad tilted by θ stays for `tan θ < μ` and slides with `a = g (sin θ − μ cos θ)` above; a box
//! squeezed between two vertical pads with normal force `f_n` each holds iff `2 μ f_n ≥ m g`,
//! the threshold found by bisection; a held box does not creep.

#[path = "support/contact.rs"]
mod contact;

use contact::{G, downhill, fit_acceleration, squeeze, tilted_pad};
use nalgebra::DVector;
use sim::reference::ReferencePlant;
use sim::{Plant, PlantConfig};

const PERIOD: f64 = 0.002;

fn com(plant: &dyn Plant) -> nalgebra::Vector3<f64> {
    plant
        .truth()
        .contact
        .as_ref()
        .expect("a contact grasp")
        .pose
        .translation
        .vector
}

/// The object's centre along `dir` every period for `duration` s, torques `tau` held.
fn trajectory(
    plant: &mut dyn Plant,
    tau: &[DVector<f64>],
    dir: &nalgebra::Vector3<f64>,
    duration: f64,
) -> Vec<(f64, f64)> {
    let start = com(plant);
    (0..(duration / PERIOD).round() as usize)
        .map(|_| {
            plant.advance_torques(tau, PERIOD).expect("no divergence");
            (plant.truth().time, (com(plant) - start).dot(dir))
        })
        .collect()
}

fn reference(c: &PlantConfig) -> Box<dyn Plant> {
    Box::new(ReferencePlant::new(c).expect("the contact plant builds"))
}

#[test]
fn a_box_on_a_tilted_pad_stays_below_the_friction_angle_and_slides_above_it() {
    for mu in [0.3, 0.6] {
        let friction_angle = f64::atan(mu);
        // Held: 5° under the friction angle.
        let theta = friction_angle - 5f64.to_radians();
        let mut plant = reference(&tilted_pad(theta, mu));
        let s = trajectory(plant.as_mut(), &[], &downhill(theta), 1.0);
        let moved = s.last().expect("samples").1;
        let late = s.last().unwrap().1 - s[s.len() / 2].1;
        println!(
            "μ = {mu}, θ = {:.2}° < atan μ: moved {moved:.3e} m in 1 s, {late:.3e} m in the last 0.5 s",
            theta.to_degrees()
        );
        // The elastic stick: m g sin θ / (4 k_t) ≈ 1e-5 m; not sliding.
        assert!(moved.abs() < 1e-4, "{moved}");
        assert!(late.abs() < 1e-6, "{late}");
        // Sliding: 5° and 15° above it.
        for over in [5.0f64, 15.0] {
            let theta = friction_angle + over.to_radians();
            let mut plant = reference(&tilted_pad(theta, mu));
            let s = trajectory(plant.as_mut(), &[], &downhill(theta), 0.6);
            let a = fit_acceleration(&s[50..]);
            let expected = G * (theta.sin() - mu * theta.cos());
            let err = (a - expected) / expected;
            println!(
                "μ = {mu}, θ = {:.2}°: a = {a:.5} m/s², g (sin θ − μ cos θ) = {expected:.5}: {err:+.2e}",
                theta.to_degrees()
            );
            // The fit of an exact parabola: measured ≤ 1.2e-9 (the issue asks 2 %).
            assert!(err.abs() < 5e-9, "{err}");
        }
    }
}

/// Whether two pads pushed with `f` each hold the box of `mass`, loaded quasi-statically: the
/// pads squeeze with `2 f` at the start (the box sticks after its first fall), the squeeze
/// ramps down to `f` over 0.5 s and stays; held if the box then falls less than 0.5 mm in a
/// second (one at the threshold · 1.001 slides at 0.001 g: 5 mm in that second). A slipping
/// box is let go before it leaves the pads.
fn holds(mass: f64, mu: f64, f: f64) -> bool {
    let mut plant = reference(&squeeze(mass, mu));
    let (ramp, hold) = ((0.5 / PERIOD) as usize, (1.0 / PERIOD) as usize);
    let mut start = 0.0;
    for i in 0..ramp + hold {
        let push = f * (2.0 - (i as f64 / ramp as f64).min(1.0));
        let tau = [
            DVector::from_element(1, push),
            DVector::from_element(1, push),
        ];
        plant.advance_torques(&tau, PERIOD).expect("no divergence");
        let fall = -com(plant.as_ref()).z;
        if i == ramp {
            start = fall;
        }
        if (i > ramp && fall - start > 5e-4) || fall > 1e-2 {
            return false;
        }
    }
    true
}

#[test]
fn a_squeezed_box_holds_iff_twice_mu_times_the_normal_force_carries_its_weight() {
    let (mu, f) = (0.4, 20.0);
    let held = |m: f64| holds(m, mu, f);
    let formula = 2.0 * mu * f / G;
    let (mut lo, mut hi) = (0.5 * formula, 1.5 * formula);
    assert!(held(lo) && !held(hi));
    while (hi - lo) / formula > 1e-3 {
        let mid = 0.5 * (lo + hi);
        if held(mid) { lo = mid } else { hi = mid }
    }
    let threshold = 0.5 * (lo + hi);
    let err = (threshold - formula) / formula;
    println!(
        "μ = {mu}, f_n = {f} N: held up to m = {threshold:.5} kg, 2 μ f_n / g = {formula:.5} kg: {err:+.2e}"
    );
    // Within the bisection's resolution (the issue asks 2 %).
    assert!(err.abs() <= 1e-3, "{err}");
}

#[test]
fn a_held_box_reads_its_normal_forces_and_does_not_creep() {
    let (mass, mu, f) = (1.0, 0.4, 20.0);
    let mut plant = reference(&squeeze(mass, mu));
    let tau = [DVector::from_element(1, f), DVector::from_element(1, f)];
    trajectory(plant.as_mut(), &tau, &-nalgebra::Vector3::z(), 1.0);
    let start = com(plant.as_ref());
    let s = trajectory(plant.as_mut(), &tau, &-nalgebra::Vector3::z(), 10.0);
    let sag = (com(plant.as_ref()) - start).norm();
    let truth = plant.truth();
    let c = truth.contact.as_ref().unwrap();
    for (k, pad) in c.pads.iter().enumerate() {
        println!(
            "pad {k}: f_n = {:.6} N, ‖f_t‖ = {:.6} N, use {:.4}, slip {:.3e} m; h_{k} = {:?}",
            pad.normal_force,
            pad.tangential_force,
            pad.friction_use,
            pad.slip,
            truth.wrench[k].as_slice()
        );
        // The slide's force is the normal force, at rest.
        assert!(
            (pad.normal_force - f).abs() < 1e-6 * f,
            "{}",
            pad.normal_force
        );
        // Each pad carries half the weight.
        assert!(
            (pad.tangential_force - 0.5 * mass * G).abs() < 1e-6,
            "{}",
            pad.tangential_force
        );
        assert!(
            (truth.wrench[k].fixed_rows::<3>(0) - pad.wrench.fixed_rows::<3>(0)).norm() < 1e-12
        );
    }
    println!(
        "sag over 10 s after 1 s of settling: {sag:.3e} m (largest fall {:.3e} m)",
        s.iter().map(|p| p.1).fold(0.0, f64::max)
    );
    assert!(sag < 1e-7, "{sag}");
}

#[test]
fn a_contact_object_gone_non_finite_is_reported_as_a_divergence() {
    // A box of 1e-300 kg/m³ under the contact force of a 1 kg one: accelerations of 1e300 m/s².
    let mut c = tilted_pad(0.1, 0.5);
    if let sim::ObjectModel::Contact(object) = &mut c.object {
        object.density = 1e-300;
    }
    let mut plant = reference(&c);
    let err = (0..100)
        .find_map(|_| plant.advance_torques(&[], PERIOD).err())
        .expect("the object's state overflows");
    println!("{err}");
    assert_eq!(err.cause, sim::DivergenceCause::NonFiniteObject);
}

#[test]
fn a_contact_object_too_light_to_invert_is_refused_naming_it() {
    let mut c = tilted_pad(0.1, 0.5);
    if let sim::ObjectModel::Contact(object) = &mut c.object {
        object.density = 1e-320;
    }
    let err = ReferencePlant::new(&c).err().expect("refused");
    println!("{err}");
    assert!(matches!(
        err,
        sim::PlantError::Contact(sim::contact::ContactError::Degenerate { .. })
    ));
    let err = sim::rapier::RapierPlant::new(&c).err().expect("refused");
    assert!(matches!(
        err,
        sim::PlantError::Contact(sim::contact::ContactError::Degenerate { .. })
    ));
}
