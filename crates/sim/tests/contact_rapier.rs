//! Contact grasps on the Rapier plant (issue 29): Rapier's own contact solver holds a free box
//! on flat pads. The closed forms of the issue's "must show":
//! - a box on a world pad tilted by θ stays for `tan θ < μ` and slides with
//!   `a = g (sin θ − μ cos θ)` above;
//! - a box squeezed between two vertical pads, each pressed with a constant force `f` by a
//!   1-DOF prismatic pusher, holds iff `2 μ f ≥ m g`: the threshold mass found by bisection.
//!
//! Plus what the plant reads: the object's mass properties and the pads' friction as Rapier
//! uses them, the pads' normal forces and the grasp wrenches, and bit-identical reruns.

use std::path::Path;
use std::time::Instant;

use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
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
        // Measured: 1.1e-13 m at the 300 Hz contact (the solver's stick leaves no creep).
        assert!(moved.abs() < 1e-9, "the box creeps {moved} m in 1 s");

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
        // Measured at the 300 Hz contact: +1.3e-7 (μ = 0.3), +1.1e-7 (μ = 0.6); the issue asks 2 %.
        assert!(err.abs() < 5e-7, "relative error {err}");
    }
}

// ---------------------------------------------------------------- the squeeze

/// A 1-DOF pusher: a world link, a prismatic joint along `x`, a 0.2 kg pad link (its frame the
/// end effector).
const PUSHER: &str = r#"<robot name="pusher">
  <link name="world"/>
  <link name="pusher">
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="world"/>
    <child link="pusher"/>
    <origin xyz="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.1" effort="1000" velocity="10"/>
  </joint>
</robot>"#;

const SQUEEZE_BOX: Vector3<f64> = Vector3::new(0.05, 0.05, 0.05);
const SQUEEZE_PAD: Vector3<f64> = Vector3::new(0.005, 0.04, 0.04);
/// Distance of each pusher's base from the box centre, m.
const REACH: f64 = 0.2;
/// Pushing force of each pusher, N, and the pads' μ.
const PUSH: f64 = 20.0;
const SQUEEZE_MU: f64 = 0.5;

/// Two pushers on `x` facing each other across a box of mass `mass` at the origin, their pads
/// touching its faces `x = ±0.05` (no gap) at `q = 0`.
fn squeeze(mass: f64) -> PlantConfig {
    let model = robot::Model::from_urdf_str(PUSHER, Path::new("pusher.urdf")).expect("a pusher");
    let ee_frame = model.frame_index("pusher").expect("the pusher frame");
    let arms = [(0.0, "left"), (std::f64::consts::PI, "right")].map(|(yaw, name)| {
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        ArmPlant {
            name: name.into(),
            model: model.clone(),
            base: Isometry3::from_parts((turn * Vector3::new(-REACH, 0.0, 0.0)).into(), turn),
            ee_frame,
            q0: DVector::zeros(1),
            urdf: None,
        }
    });
    let at = Isometry3::translation(REACH - SQUEEZE_BOX.x - SQUEEZE_PAD.x, 0.0, 0.0);
    let pads = (0..2)
        .map(|k| Pad {
            mount: PadMount::Arm(k),
            pose: at,
            half_extents: SQUEEZE_PAD,
            friction: SQUEEZE_MU,
        })
        .collect();
    config(
        arms.into(),
        box_object(SQUEEZE_BOX, mass, Isometry3::identity(), pads),
    )
}

/// Squeezes the box for `settle + hold` s: how far it falls over the `hold` s after `settle`,
/// the plant, and the wall time per physics step over the whole run, µs.
fn squeezed(mass: f64, settle: f64, hold: f64) -> (f64, RapierPlant, f64) {
    let mut plant = RapierPlant::new(&squeeze(mass)).expect("the plant builds");
    let push = [
        DVector::from_element(1, PUSH),
        DVector::from_element(1, PUSH),
    ];
    let height = |p: &RapierPlant| contact(p.truth()).pose.translation.z;
    let started = Instant::now();
    plant.advance_torques(&push, settle).expect("no divergence");
    let z0 = height(&plant);
    plant.advance_torques(&push, hold).expect("no divergence");
    let us = started.elapsed().as_secs_f64() * 1e6 / ((settle + hold) / DT);
    (z0 - height(&plant), plant, us)
}

#[test]
fn a_squeezed_box_holds_iff_two_mu_f_exceeds_its_weight() {
    let formula = 2.0 * SQUEEZE_MU * PUSH / G;
    let held = |m: f64| squeezed(m, 0.25, 1.0).0 < 1e-3;
    let (mut lo, mut hi) = (0.5 * formula, 1.5 * formula);
    assert!(held(lo) && !held(hi), "the bracket [{lo}, {hi}] kg");
    while hi - lo > 1e-3 * formula {
        let mid = 0.5 * (lo + hi);
        if held(mid) { lo = mid } else { hi = mid }
    }
    let threshold = 0.5 * (lo + hi);
    let err = (threshold - formula) / formula;
    println!(
        "squeeze: f = {PUSH} N per pad, μ = {SQUEEZE_MU}: holds up to m = {threshold:.4} kg \
         (bisection), 2 μ f / g = {formula:.4} kg: error {err:+.3e}"
    );
    // Measured: −4.9e-4, within the bisection's resolution (1e-3); the issue asks 2 %.
    assert!(err.abs() <= 1e-3, "threshold error {err}");
}

#[test]
fn the_pads_press_with_the_pushers_force_and_the_grasp_wrenches_carry_the_weight() {
    let mass = 1.0;
    let (fall, plant, us) = squeezed(mass, 0.25, 1.0);
    let t = plant.truth();
    let c = contact(t);
    println!("held 1 kg: fell {fall:.3e} m in 1 s; {us:.1} µs per physics step (4 Rapier steps)");
    let com = c.pose.translation.vector;
    for (k, pad) in c.pads.iter().enumerate() {
        // The pad's force along the pusher's axis balances the pusher's force; its normal
        // force (along the contact normal) differs by the box's tilt under unequal friction.
        let f = t.wrench[k].fixed_rows::<3>(0).into_owned();
        let inward = t.ee[k].rotation * Vector3::x();
        let axial = (f.dot(&inward) - PUSH) / PUSH;
        let normal = (pad.normal_force - PUSH) / PUSH;
        println!(
            "pad {k}: along the pusher {:.9} N (f = {PUSH}: {axial:+.3e}), normal force {:.6} N \
             ({normal:+.3e}), tangential {:.6} N (m g / 2 = {:.6}), friction use {:.4}, \
             slip {:.3e} m, normal {:?}",
            f.dot(&inward),
            pad.normal_force,
            pad.tangential_force,
            mass * G / 2.0,
            pad.friction_use,
            pad.slip,
            pad.normal.transpose()
        );
        assert!(
            axial.abs() < 1e-6,
            "pad {k} pushes with {} N",
            f.dot(&inward)
        );
        // Measured −2.1e-5 and +1.2e-6 at the 300 Hz contact.
        assert!(
            normal.abs() < 1e-4,
            "pad {k} presses with {} N",
            pad.normal_force
        );
        // The grasp wrench is the pad's force, its moment moved to the end-effector origin.
        assert!((f - pad.wrench.fixed_rows::<3>(0)).norm() < 1e-12);
        let lever = com - t.ee[k].translation.vector;
        let m = pad.wrench.fixed_rows::<3>(3) + lever.cross(&f);
        assert!((t.wrench[k].fixed_rows::<3>(3) - m).norm() < 1e-12);
    }
    // Measured 4.7e-17 m: the solver's stick holds it exactly.
    assert!(fall.abs() < 1e-9, "the 1 kg box sags {fall} m");
    // Together the pads carry the weight, with no net moment about the centre of mass.
    let mut total = nalgebra::Vector6::zeros();
    for k in 0..2 {
        let w = t.wrench[k];
        let f = w.fixed_rows::<3>(0).into_owned();
        let m = w.fixed_rows::<3>(3) + (t.ee[k].translation.vector - com).cross(&f);
        total += nalgebra::Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
    }
    println!(
        "sum of the grasp wrenches about the centre of mass: {:?}",
        total.transpose()
    );
    let weight = nalgebra::Vector6::new(0.0, 0.0, mass * G, 0.0, 0.0, 0.0);
    assert!((total - weight).fixed_rows::<3>(0).norm() < 1e-3 * mass * G);
    assert!(total.fixed_rows::<3>(3).norm() < 1e-3);
    // Rapier's drift figure: 9 s more of the same hold.
    let mut plant = plant;
    let z = |p: &RapierPlant| contact(p.truth()).pose.translation.z;
    let z1 = z(&plant);
    let push = [
        DVector::from_element(1, PUSH),
        DVector::from_element(1, PUSH),
    ];
    plant.advance_torques(&push, 9.0).expect("no divergence");
    let sag = z1 - z(&plant) + fall;
    println!("held 1 kg over 10 s (after 0.25 s): sagged {sag:.3e} m");
    // Measured 4.7e-17 m over 10 s (the issue asks < 0.1 mm of the reference plant).
    assert!(sag.abs() < 1e-9, "the 1 kg box sags {sag} m in 10 s");
}

#[test]
fn two_identical_runs_give_bit_identical_truth() {
    let run = || {
        let (_, plant, _) = squeezed(1.5, 0.1, 0.2);
        let t = plant.truth().clone();
        format!("{:?} {:?} {:?} {:?}", t.q, t.qd, t.wrench, t.contact)
    };
    assert_eq!(run(), run());
    let slide_run = || format!("{:?}", slide(&tilted(0.3, 0.5), 0.3).0);
    assert_eq!(slide_run(), slide_run());
}
