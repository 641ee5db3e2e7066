//! Both plants holding one object with three arms ([`support::three_arm`]: three 6-axis
//! SMART-3 S at 120° about a vertical line, end effectors facing its centre): the compliant
//! object (the spring network of `cooperative::n_arms`) and the rigid one (two closures to
//! arm 1), and the objects that refuse three arms.
//!
//! Frames and signs as in the plants: W; `h_i` the wrench end effector i exerts on the object,
//! moment about its origin; `W h = Σ W_i h_i` about the object point C, the mean of the
//! end-effector origins.

mod support;

use cooperative::n_arms::{DynSpringNetwork, Grasps};
use nalgebra::{DMatrix, DVector, Isometry3, Vector3, Vector6};
use sim::rapier::RapierPlant;
use sim::reference::ReferencePlant;
use sim::{ObjectModel, Plant, PlantConfig, PlantError, PlantState, Truth};
use support::{ArmStatics, compliant, rigid, three_arm};

/// The thesis-like compliant object, undamped (energy checks).
fn spring() -> ObjectModel {
    compliant(3e4, 3e3, 0.0, 0.0)
}

/// `W h` (about C, the mean of the end-effector origins `ee`) of the truth's wrenches. The
/// reference plant's wrenches are those of its last physics step's start (1 step older than its
/// poses): pass the poses of the truth before that step; Rapier's are those of its poses.
fn resultant(ee: &[Isometry3<f64>], t: &Truth) -> Vector6<f64> {
    let p: [Vector3<f64>; 3] = std::array::from_fn(|i| ee[i].translation.vector);
    let c = (p[0] + p[1] + p[2]) / 3.0;
    let h: [Vector6<f64>; 3] = std::array::from_fn(|i| t.wrench[i]);
    Grasps::from_positions(&p, &c).external(&h)
}

/// Largest force among the grasp wrenches, N (the scale of `W h`'s round-off).
fn largest_force(t: &Truth) -> f64 {
    (t.wrench.iter())
        .map(|h| h.fixed_rows::<3>(0).norm())
        .fold(0.0, f64::max)
}

fn kinetic(c: &PlantConfig, t: &Truth) -> f64 {
    (0..c.arms.len())
        .map(|k| ArmStatics::new(c, k).kinetic_energy(&t.q[k], &t.qd[k]))
        .sum()
}

/// Zero torques of every arm.
fn zeros(c: &PlantConfig) -> Vec<DVector<f64>> {
    (c.arms.iter())
        .map(|a| DVector::zeros(a.model.dof()))
        .collect()
}

/// The gravity torques at the start, arm by arm.
fn gravity_torques(c: &PlantConfig) -> Vec<DVector<f64>> {
    (0..c.arms.len())
        .map(|k| ArmStatics::new(c, k).gravity(&c.arms[k].q0))
        .collect()
}

/// A torque pulse on arm 2 (joints 1 and 3, N·m) that sets the cell moving.
fn pulse(c: &PlantConfig) -> Vec<DVector<f64>> {
    let mut tau = zeros(c);
    tau[1][0] = 40.0;
    tau[1][2] = -25.0;
    tau
}

/// Free motion of the compliant three-arm cell without gravity, friction or damping: 20 ms of
/// [`pulse`], then `duration` of zero torques in steps of `dt`. Returns the energy after the
/// pulse, its relative spread `(max − min) / E` over the free motion and the largest
/// `|W h| / max |f_i|` seen.
fn free_oscillation(plant: &mut dyn Plant, dt: f64, duration: f64, lag: bool) -> (f64, f64, f64) {
    let c = plant.core().config.clone();
    let net = DynSpringNetwork::new(
        spring_stiffness(),
        nalgebra::Matrix6::zeros(),
        &plant.truth().ee,
    )
    .expect("three arms");
    let energy = |t: &Truth| kinetic(&c, t) + net.energy(&t.ee);
    plant.advance_torques(&pulse(&c), 0.02).unwrap();
    let e0 = energy(plant.truth());
    let (mut lo, mut hi, mut balance) = (e0, e0, 0.0_f64);
    let tau = zeros(&c);
    for _ in 0..(duration / dt).round() as usize {
        let before = plant.truth().ee.clone();
        plant.advance_torques(&tau, dt).unwrap();
        let t = plant.truth();
        let e = energy(t);
        (lo, hi) = (lo.min(e), hi.max(e));
        let ee = if lag { &before } else { &t.ee };
        balance = balance.max(resultant(ee, t).norm() / largest_force(t));
    }
    (e0, (hi - lo) / e0, balance)
}

fn spring_stiffness() -> nalgebra::Matrix6<f64> {
    let ObjectModel::Compliant { stiffness, .. } = spring() else {
        unreachable!()
    };
    stiffness
}

fn energy_config(dt: f64) -> PlantConfig {
    let (mut c, _) = three_arm(spring());
    c.gravity = Vector3::zeros();
    c.friction = false;
    c.timing.dt = dt;
    c
}

#[test]
fn compliant_three_arms_keep_their_energy_and_balance_on_the_reference_plant() {
    let mut spreads = Vec::new();
    for dt in [1e-3, 5e-4] {
        let mut plant = ReferencePlant::new(&energy_config(dt)).unwrap();
        let (e0, spread, balance) = free_oscillation(&mut plant, dt, 1.0, true);
        println!(
            "reference, dt = {dt:e} s: E = {e0:.4} J after the pulse, spread {spread:.3e} over 1 s, |W h| / max|f| ≤ {balance:.2e}"
        );
        spreads.push(spread);
        // Measured 2.4e-16: a massless network balances pair by pair.
        assert!(balance < 2e-15, "{balance:.3e}");
    }
    let ratio = spreads[1] / spreads[0];
    println!("spread ratio (dt/2 : dt) {ratio:.3}");
    // Semi-implicit Euler is symplectic of order one: the energy oscillates, bounded, by O(ω dt)
    // and halving dt halves the spread (measured 1.62e-2 at 1 ms, ratio 0.502).
    assert!(spreads[0] < 2e-2, "{:.3e}", spreads[0]);
    assert!((ratio - 0.5).abs() < 0.03, "{ratio:.3}");
}

#[test]
fn compliant_three_arms_keep_their_energy_and_balance_on_rapier() {
    let c = energy_config(1e-3);
    let mut plant = RapierPlant::new(&c).unwrap();
    let (e0, spread, balance) = free_oscillation(&mut plant, 1e-3, 1.0, false);
    println!(
        "Rapier, dt = 1 ms, 4 substeps: E = {e0:.4} J, spread {spread:.3e} over 1 s, |W h| / max|f| ≤ {balance:.2e}"
    );
    // Measured: spread 4.07e-3 (Rapier's steps of dt / 4), balance 2.2e-16.
    assert!(spread < 5e-3, "{spread:.3e}");
    assert!(balance < 2e-15, "{balance:.3e}");
}

/// Both plants, gravity on, the arms' start gravity torques plus [`pulse`] held for 0.2 s.
#[test]
fn compliant_three_arms_agree_on_both_plants() {
    let (c, _) = three_arm(compliant(3e4, 3e3, 100.0, 5.0));
    let tau: Vec<DVector<f64>> = (gravity_torques(&c).into_iter())
        .zip(pulse(&c))
        .map(|(g, p)| g + p * 0.25)
        .collect();
    let mut r = ReferencePlant::new(&c).unwrap();
    let mut f = RapierPlant::new(&c).unwrap();
    let (mut dq, mut dh, mut moved, mut h_max) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..100 {
        r.advance_torques(&tau, support::PERIOD).unwrap();
        f.advance_torques(&tau, support::PERIOD).unwrap();
        let (a, b) = (r.truth(), f.truth());
        for k in 0..3 {
            dq = dq.max((&a.q[k] - &b.q[k]).amax());
            moved = moved.max((&a.q[k] - &c.arms[k].q0).amax());
            dh = dh.max((a.wrench[k] - b.wrench[k]).fixed_rows::<3>(0).norm());
            h_max = h_max.max(a.wrench[k].fixed_rows::<3>(0).norm());
        }
    }
    println!(
        "0.2 s: joints moved up to {moved:.3e} rad, plants differ by {dq:.3e} rad; forces up to {h_max:.2} N differ by {dh:.3e} N"
    );
    // Measured: moved 2.0e-3 rad, joints differ by 9.2e-6 rad, forces (up to 10.7 N) by 0.133 N
    // (the joints' difference times the springs' 3e4 N/m; the reference's wrench is also one
    // physics step older).
    assert!(moved > 1e-3, "{moved:.3e}");
    assert!(dq < 2e-5, "{dq:.3e} rad");
    assert!(dh < 0.2, "{dh:.3e} N");
}

/// The rigid three-arm cell in motion (gravity, the start gravity torques plus [`pulse`] on
/// arm 2, 0.3 s): on the reference plant both closures hold to round-off and the massless
/// object's wrenches balance; Rapier's fixed joints drift and its wrenches follow the
/// reference's.
#[test]
fn rigid_three_arms_keep_their_closures_in_motion() {
    let (c, _) = three_arm(rigid(0.0));
    let tau: Vec<DVector<f64>> = (gravity_torques(&c).into_iter())
        .zip(pulse(&c))
        .map(|(g, p)| g + p)
        .collect();
    let mut plant = ReferencePlant::new(&c).unwrap();
    let mut fast = RapierPlant::new(&c).unwrap();
    let mut closure = [(0.0_f64, 0.0_f64); 2];
    let (mut balance, mut moved, mut h_max) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut transient, mut dh) = (0.0_f64, 0.0_f64);
    for i in 0..300 {
        let before = plant.truth().ee.clone();
        plant.advance_torques(&tau, c.timing.dt).unwrap();
        fast.advance_torques(&tau, c.timing.dt).unwrap();
        for (worst, t) in closure.iter_mut().zip([plant.truth(), fast.truth()]) {
            *worst = (
                worst.0.max(t.closure_residual.0),
                worst.1.max(t.closure_residual.1),
            );
        }
        let (t, f) = (plant.truth(), fast.truth());
        balance = balance.max(resultant(&before, t).norm() / largest_force(t));
        moved = moved.max((&t.q[1] - &c.arms[1].q0).amax());
        for k in 0..3 {
            let d = (t.wrench[k] - f.wrench[k]).fixed_rows::<3>(0).norm();
            // Rapier's warm-started solver takes ~10 steps to converge after the torque step.
            if i < 20 {
                transient = transient.max(d);
            } else {
                dh = dh.max(d);
            }
            h_max = h_max.max(t.wrench[k].fixed_rows::<3>(0).norm());
        }
    }
    println!(
        "0.3 s: arm 2 moved {moved:.3e} rad; reference closure ≤ {:.2e} m, {:.2e} rad, |W h| / max|f| ≤ {balance:.2e}; Rapier closure ≤ {:.2e} m, {:.2e} rad; forces up to {h_max:.2} N differ by {transient:.2} N in the first 20 ms, then by ≤ {dh:.3e} N",
        closure[0].0, closure[0].1, closure[1].0, closure[1].1
    );
    // Measured: reference closure 2.2e-15 m, 1.8e-15 rad; balance 2.2e-15; Rapier closure
    // 1.6e-7 m, 1.2e-6 rad; forces (up to 38 N) off by 8.8 N in the first 20 ms, then within
    // 1.35e-2 N.
    assert!(moved > 1e-2, "the pulse moves the chain: {moved:.3e} rad");
    assert!(
        closure[0].0 < 1e-12 && closure[0].1 < 1e-12,
        "{:?}",
        closure[0]
    );
    assert!(balance < 1e-14, "{balance:.3e}");
    assert!(
        closure[1].0 < 5e-7 && closure[1].1 < 5e-6,
        "{:?}",
        closure[1]
    );
    assert!(dh < 2e-2, "{dh:.3e} N");
}

/// The static load of [`static_load`] on both plants.
#[test]
fn rigid_three_arms_hold_a_static_load_read_from_the_multipliers() {
    let (c, centre) = three_arm(rigid(3.0));
    let (tau, want, h_ext) = static_load(&c, &centre);
    for (name, mut plant) in [
        (
            "reference",
            Box::new(ReferencePlant::new(&c).unwrap()) as Box<dyn Plant>,
        ),
        ("Rapier", Box::new(RapierPlant::new(&c).unwrap())),
    ] {
        let (mut err, mut moved, mut closure, mut ext) =
            (0.0_f64, 0.0_f64, (0.0_f64, 0.0_f64), 0.0_f64);
        for _ in 0..100 {
            plant.advance_torques(&tau, support::PERIOD).unwrap();
            let t = plant.truth();
            for (k, want) in want.iter().enumerate() {
                err = err.max((t.wrench[k] - want).amax());
                moved = moved.max((&t.q[k] - &c.arms[k].q0).amax());
            }
            closure = (
                closure.0.max(t.closure_residual.0),
                closure.1.max(t.closure_residual.1),
            );
            ext = ext.max((resultant(&t.ee, t) - h_ext).amax());
        }
        let t = plant.truth();
        let last = (0..3)
            .map(|k| (t.wrench[k] - want[k]).amax())
            .fold(0.0, f64::max);
        println!(
            "{name}: 0.2 s of the static load: wrenches off the static solve by ≤ {err:.3e} ({last:.3e} at the end), W h − h_ext ≤ {ext:.3e}, joints moved ≤ {moved:.3e} rad, closure ≤ {:.2e} m, {:.2e} rad",
            closure.0, closure.1
        );
        if name == "reference" {
            // Measured: 3.6e-14 N, 1.1e-14, 8.7e-18 rad, closure 0 m, 1.6e-32 rad.
            assert!(err < 2e-13, "{err:.3e}");
            assert!(ext < 1e-13, "{ext:.3e}");
            assert!(moved < 1e-15, "{moved:.3e}");
            assert!(closure.0 < 1e-12 && closure.1 < 1e-12, "{closure:?}");
        } else {
            // Measured (4 substeps): 0.74 N in the first steps (the solver's warm start), 4.7e-6 N
            // at 0.2 s; W h − h_ext ≤ 5.0e-2; moved 3.9e-7 rad; closure 9.9e-8 m, 5.8e-7 rad.
            assert!(last < 2e-5, "{last:.3e}");
            assert!(moved < 1e-6, "{moved:.3e}");
            assert!(closure.0 < 2e-7 && closure.1 < 1e-6, "{closure:?}");
        }
    }
}

/// A static load of the three-arm cell holding the rigid object of mass m: each arm's torque
/// `τ_k = g_k + J_kᵀ h_k` with `h = W† h_ext + V h_int` (`Grasps::compose`), `h_ext` the
/// object's weight held up about C (`[−m g; 0]`, g the gravity vector), and the internal load
/// an extra 20 N push of arm 2 toward C balanced by arms 1 and 3 (excess `e_2 = 20 n̂`,
/// `e_1 = e_3 = −e_2 / 2`, moments zero). The arms then stay at rest and the grasp wrenches are
/// what the arms' statics give from the torques alone: `h_k = (J_kᵀ)⁺ (τ_k − g_k)` (least
/// squares, SVD, per arm) — the expected wrenches returned, independent of the plant's KKT
/// solve. Returns `(τ, h, h_ext)`.
fn static_load(
    c: &PlantConfig,
    centre: &Vector3<f64>,
) -> (Vec<DVector<f64>>, Vec<Vector6<f64>>, Vector6<f64>) {
    let ObjectModel::Rigid { mass, .. } = c.object else {
        unreachable!()
    };
    let mut st: Vec<ArmStatics> = (0..3).map(|k| ArmStatics::new(c, k)).collect();
    let x: Vec<Isometry3<f64>> = (0..3).map(|k| st[k].kinematics(&c.arms[k].q0)).collect();
    let p: [Vector3<f64>; 3] = std::array::from_fn(|i| x[i].translation.vector);
    let grasps = Grasps::from_positions(&p, centre);
    let weight = -mass * c.gravity;
    let h_ext = Vector6::new(weight.x, weight.y, weight.z, 0.0, 0.0, 0.0);
    let push = 20.0 * (centre - p[1]).normalize();
    let e2 = Vector6::new(push.x, push.y, push.z, 0.0, 0.0, 0.0);
    let h = grasps.compose(&h_ext, &[-e2 / 2.0, e2, -e2 / 2.0]);
    let tau: Vec<DVector<f64>> = (0..3)
        .map(|k| {
            st[k].kinematics(&c.arms[k].q0);
            st[k].gravity(&c.arms[k].q0) + st[k].0.jac.transpose() * h[k]
        })
        .collect();
    let want = (0..3)
        .map(|k| {
            st[k].kinematics(&c.arms[k].q0);
            let jt = DMatrix::from_fn(6, 6, |r, col| st[k].0.jac[(col, r)]);
            let rhs = &tau[k] - st[k].gravity(&c.arms[k].q0);
            let h = jt.svd(true, true).solve(&rhs, 1e-12).expect("SVD");
            Vector6::from_column_slice(h.as_slice())
        })
        .collect();
    (tau, want, h_ext)
}

/// The compliant three-arm plant's state is the joints' (the linearisation's layout), and its
/// rest state at the start joints carries no wrench.
#[test]
fn compliant_three_arms_rest_state_is_the_joints_at_rest() {
    let (c, _) = three_arm(compliant(3e4, 3e3, 100.0, 5.0));
    let mut plant = ReferencePlant::new(&c).unwrap();
    let q: Vec<f64> = c.arms.iter().flat_map(|a| a.q0.iter().copied()).collect();
    let x = plant.rest_state(&q).unwrap();
    assert_eq!(x.len(), 36);
    plant.set_state(&x).unwrap();
    assert_eq!(plant.state(), x);
    let h = (plant.truth().wrench.iter())
        .map(|h| h.amax())
        .fold(0.0, f64::max);
    // Measured 6.7e-12 N: the springs' round-off at rest (1e-16 m of deflection × 3e4 N/m).
    assert!(h < 5e-11, "rest-state wrench {h:.3e}");
}

/// Objects that join two grasps refuse three arms with the typed error naming them; a
/// compliant or rigid object refuses one arm.
#[test]
fn objects_of_two_grasps_refuse_three_arms() {
    use beam::presets::{BeamDesign, Pieces};
    let beam = ObjectModel::Beam {
        design: BeamDesign {
            pieces: Pieces::Thesis,
            segments: 8,
            damping_ratio: 0.01,
        },
        theta: 1.0,
        condensed: false,
    };
    let spherical = ObjectModel::Rigid {
        mass: 3.0,
        inertia: nalgebra::Matrix3::identity() * 3e-3,
        spherical_grasps: true,
    };
    for (object, kind) in [
        (beam, "a beam"),
        (spherical, "a rigid object with spherical grasps"),
    ] {
        let (c, _) = three_arm(object);
        for result in [
            ReferencePlant::new(&c).map(|_| ()),
            RapierPlant::new(&c).map(|_| ()),
        ] {
            match result {
                Err(PlantError::ArmCount { object, arms: 3 }) => assert_eq!(object, kind),
                other => panic!("{kind}: {other:?}"),
            }
        }
    }
    let (mut c, _) = three_arm(spring());
    c.arms.truncate(1);
    for result in [
        ReferencePlant::new(&c).map(|_| ()),
        RapierPlant::new(&c).map(|_| ()),
    ] {
        assert!(
            matches!(
                result,
                Err(PlantError::TooFewArms {
                    object: "a compliant object",
                    arms: 1
                })
            ),
            "{result:?}"
        );
    }
}
