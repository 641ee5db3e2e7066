//! Contact grasps on the Rapier plant (issue 29): Rapier's own contact solver holds a free box
//! on flat pads. The closed forms of the "must show":
//! - a box on a world pad tilted by θ stays for `tan θ < μ` and slides with
//!   `a = g (sin θ − μ cos θ)` above;
//! - a box squeezed between two vertical pads, each pressed with a constant force `f` by a
//!   1-DOF prismatic pusher, holds iff `2 μ f ≥ m g`: the threshold mass found by bisection.
//!
//! Plus what the plant reads: the object's mass properties and the pads' friction as Rapier
//! uses them, the pads' normal forces and the grasp wrenches, and bit-identical reruns.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use sim::contact::{ContactLaw, ContactObject, ObjectShape, Pad, PadMount};
use sim::rapier::RapierPlant;
use sim::{ArmPlant, FtSensor, ObjectModel, Plant, PlantConfig, Truth};

const G: f64 = robot::model::STANDARD_GRAVITY;
const DT: f64 = 0.001;

/// A box of `half` extents and mass `mass` at `pose`, on `pads`.
fn box_object(half: Vector3<f64>, mass: f64, pose: Isometry3<f64>, pads: Vec<Pad>) -> ObjectModel {
    let volume = 8.0 * half.x * half.y * half.z;
    ObjectModel::Contact(Box::new(ContactObject {
        shape: ObjectShape::Box { half_extents: half },
        density: mass / volume,
        pose,
        pads,
        law: ContactLaw::default(),
    }))
}

fn config(arms: Vec<ArmPlant>, object: ObjectModel) -> PlantConfig {
    let mut c = PlantConfig::new(arms, object);
    c.ft_sensor = FtSensor::ideal();
    c.friction = false;
    c
}

// ---------------------------------------------------------------- the tilted pad

/// Half extents of the box on the tilted pad (flat, so that it cannot tip) and of the pad.
const TILT_BOX: Vector3<f64> = Vector3::new(0.05, 0.05, 0.025);
const TILT_PAD: Vector3<f64> = Vector3::new(1.0, 0.3, 0.01);

/// A 1 kg box resting on a world pad tilted by `theta` about W's `y` axis (down the slope: the
/// pad's `x`), near the pad's upper end; no arm.
fn tilted(mu: f64, theta: f64) -> PlantConfig {
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), theta);
    let pad = Isometry3::from_parts(Translation3::identity(), tilt);
    let on_pad = Vector3::new(-0.85, 0.0, TILT_PAD.z + TILT_BOX.z);
    let pose = Isometry3::from_parts((tilt * on_pad).into(), tilt);
    let pads = vec![Pad {
        mount: PadMount::World,
        pose: pad,
        half_extents: TILT_PAD,
        friction: mu,
    }];
    config(Vec::new(), box_object(TILT_BOX, 1.0, pose, pads))
}

/// The box's centre of mass along the slope (m from its start) at every physics step for
/// `duration`, with the plant.
fn slide(config: &PlantConfig, duration: f64) -> (Vec<f64>, RapierPlant) {
    let mut plant = RapierPlant::new(config).expect("the plant builds");
    let c = contact(plant.truth());
    let down = c.pose.rotation * Vector3::x();
    let start = c.pose.translation.vector;
    let mut s = Vec::new();
    for _ in 0..(duration / DT).round() as usize {
        plant.advance_torques(&[], DT).expect("no divergence");
        s.push((contact(plant.truth()).pose.translation.vector - start).dot(&down));
    }
    (s, plant)
}

fn contact(t: &Truth) -> &sim::contact::ContactTruth {
    t.contact.as_ref().expect("a contact grasp's truth")
}

/// Least-squares `s = s0 + v0 t + a t² / 2` over the samples `s[i]` at `t = (i + 1) DT` with
/// `t ∈ [from, to]`: the acceleration `a`.
fn fitted_acceleration(s: &[f64], from: f64, to: f64) -> f64 {
    let (mut ata, mut atb) = (nalgebra::Matrix3::zeros(), Vector3::zeros());
    for (i, &si) in s.iter().enumerate() {
        let t = (i + 1) as f64 * DT;
        if t < from || t > to {
            continue;
        }
        let row = Vector3::new(1.0, t, 0.5 * t * t);
        ata += row * row.transpose();
        atb += row * si;
    }
    (ata.lu().solve(&atb).expect("a well-posed fit"))[2]
}

#[test]
fn the_object_body_has_parrys_mass_properties_and_each_pair_the_pads_friction() {
    let c = tilted(0.45, 0.1);
    let plant = RapierPlant::new(&c).expect("the plant builds");
    let ObjectModel::Contact(object) = &c.object else {
        unreachable!()
    };
    let want = object.mass_properties();
    let got = plant.contact_mass_properties().expect("a contact grasp");
    println!("mass properties: Rapier {got:?}\n                 parry  {want:?}");
    assert!((got.mass - want.mass).abs() <= 1e-12 * want.mass);
    assert!((got.com - want.com).norm() <= 1e-12);
    assert!((got.inertia - want.inertia).norm() <= 1e-12 * want.inertia.norm());
    // One step in: the pair is in contact with the pad's μ and no restitution.
    let mut plant = plant;
    plant.advance_torques(&[], DT).expect("no divergence");
    let pairs = plant.pad_coefficients();
    println!("pad–object pairs (pad, μ, e): {pairs:?}");
    assert_eq!(pairs, vec![(0, 0.45, 0.0)]);
}

#[test]
fn a_box_on_a_tilted_pad_stays_below_atan_mu_and_slides_with_g_sin_minus_mu_cos_above() {
    for mu in [0.3, 0.6] {
        let critical = f64::atan(mu);
        let below = critical - 5f64.to_radians();
        let (s, plant) = slide(&tilted(mu, below), 1.2);
        let moved = s[s.len() - 1] - s[199];
        let t = plant.truth();
        let c = contact(t);
        let n: f64 = c.pads[0].normal_force;
        let weight = G * f64::cos(below);
        println!(
            "μ = {mu}, θ = {:.2}° < atan μ = {:.2}°: moved {:.3e} m down the slope in 1 s \
             (after 0.2 s); normal force {n:.4} N vs m g cos θ = {weight:.4} N, \
             friction use {:.4} (tan θ / μ = {:.4})",
            below.to_degrees(),
            critical.to_degrees(),
            moved,
            c.pads[0].friction_use,
            below.tan() / mu
        );
        assert!(moved.abs() < 1e-4, "the box creeps {moved} m in 1 s");

        let above = critical + 8f64.to_radians();
        let (s, _) = slide(&tilted(mu, above), 1.0);
        let a = fitted_acceleration(&s, 0.2, 1.0);
        let want = G * (above.sin() - mu * above.cos());
        let err = (a - want) / want;
        println!(
            "μ = {mu}, θ = {:.2}° > atan μ: a = {a:.5} m/s², g (sin θ − μ cos θ) = {want:.5}: \
             error {:+.3e}",
            above.to_degrees(),
            err
        );
        assert!(err.abs() < 0.02, "relative error {err}");
    }
}
