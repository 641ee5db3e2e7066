//! Forward dynamics by the articulated-body algorithm against the joint-space equation (2.50):
//! `aba` solves `M q̈ = τ − b` (checked with CRBA and a Cholesky solve) and inverts RNEA.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::{ROBOTS, Rng, model};
use nalgebra::DVector;
use robot::{JointKind, Model, Workspace, aba, bias, crba, gravity, rnea};

/// Counts this thread's allocations (the other tests of this file run on other threads).
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A state and torques inside the model's limits: speeds up to the joint's limit, torques up to
/// half the joint's effort.
fn state(model: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = rng.config(model);
    let qd = model
        .joints
        .iter()
        .map(|j| rng.uniform(-j.limits.velocity, j.limits.velocity))
        .collect();
    let tau = model
        .joints
        .iter()
        .map(|j| rng.uniform(-0.5, 0.5) * j.limits.effort)
        .collect();
    (q, qd, tau)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn the_models_have_armature_and_the_seven_axis_one_a_slide() {
    for name in ROBOTS {
        let model = model(name);
        assert!(model.joints.iter().all(|j| j.armature > 0.0), "{name}");
    }
    // The track (URDF joint7) is the first joint of the 7-axis chain.
    let kinds: Vec<JointKind> = model("smart3s_7ax").joints.iter().map(|j| j.kind).collect();
    assert_eq!(kinds[0], JointKind::Prismatic);
    assert!(kinds[1..].iter().all(|&k| k == JointKind::Revolute));
}

#[test]
fn aba_solves_the_joint_space_equation_of_crba_and_bias() {
    for name in ROBOTS {
        for with_armature in [true, false] {
            let mut model = model(name);
            if !with_armature {
                model.joints.iter_mut().for_each(|j| j.armature = 0.0);
            }
            let mut ws = Workspace::new(&model);
            let mut rng = Rng::new(21);
            let (mut worst, mut worst_cond) = (0.0f64, 0.0f64);
            for _ in 0..50 {
                let (q, qd, tau) = state(&model, &mut rng);
                let m = crba(&model, &mut ws, &q).clone();
                let eig = m.clone().symmetric_eigen().eigenvalues;
                worst_cond = worst_cond.max(eig.max() / eig.min());
                let rhs = DVector::from_column_slice(&tau) - bias(&model, &mut ws, &q, &qd);
                let expected = m.cholesky().expect("M is positive definite").solve(&rhs);
                let qdd = aba(&model, &mut ws, &q, &qd, &tau);
                worst = worst.max((qdd - &expected).amax() / expected.amax());
            }
            println!(
                "{name} (armature {with_armature}): worst |q̈_aba − M⁻¹(τ − b)|∞ / |q̈|∞ = {worst:.2e}, cond(M) up to {worst_cond:.1e}"
            );
            // Measured with armature 9.2e-15 (6ax) and 4.8e-14 (7ax); without, where the wrist's
            // small inertia beside the 250 kg track makes M worse conditioned, 1.4e-13 and 7.8e-13
            // (the Cholesky solve's own rounding grows with cond(M) as much as ABA's).
            let margin = if with_armature { 1e-12 } else { 1e-11 };
            assert!(worst < margin, "{name}: {worst:e}");
        }
    }
}

#[test]
fn rnea_of_the_aba_acceleration_gives_back_the_torques() {
    for name in ROBOTS {
        let model = model(name);
        let mut ws = Workspace::new(&model);
        let mut rng = Rng::new(22);
        let mut worst = 0.0f64;
        for _ in 0..50 {
            let (q, qd, tau) = state(&model, &mut rng);
            let qdd = aba(&model, &mut ws, &q, &qd, &tau).clone();
            let back = rnea(&model, &mut ws, &q, &qd, qdd.as_slice());
            let err = (back - DVector::from_column_slice(&tau)).amax() / max_abs(&tau);
            worst = worst.max(err);
        }
        // Measured 1.7e-15 (6ax) and 3.6e-15 (7ax).
        println!("{name}: worst |rnea(q, q̇, aba(q, q̇, τ)) − τ|∞ / |τ|∞ = {worst:.2e}");
        assert!(worst < 1e-13, "{name}: {worst:e}");
    }
}

#[test]
fn gravity_torques_hold_the_arm_at_rest() {
    for name in ROBOTS {
        let model = model(name);
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut rng = Rng::new(23);
        let (mut held, mut fall_err) = (0.0f64, 0.0f64);
        for _ in 0..20 {
            let q = rng.config(&model);
            let g = gravity(&model, &mut ws, &q).clone();
            held = held.max(aba(&model, &mut ws, &q, &vec![0.0; n], g.as_slice()).amax());
            // Without torque the arm falls: q̈ = −M⁻¹ g.
            let m = crba(&model, &mut ws, &q).clone();
            let fall = -m.cholesky().unwrap().solve(&g);
            let qdd = aba(&model, &mut ws, &q, &vec![0.0; n], &vec![0.0; n]);
            fall_err = fall_err.max((qdd - &fall).amax() / fall.amax());
        }
        // Measured 4.2e-14 (6ax) and 8.1e-14 (7ax) rad/s² or m/s² held; 7.2e-15 and 1.9e-14 falling.
        println!(
            "{name}: |aba(q, 0, g)|∞ = {held:.2e} rad/s², |aba(q, 0, 0) + M⁻¹g|∞ / |M⁻¹g|∞ = {fall_err:.2e}"
        );
        assert!(held < 1e-12, "{name}: {held:e}");
        assert!(fall_err < 1e-12, "{name}: {fall_err:e}");
    }
}

#[test]
fn aba_does_not_allocate() {
    let model = model("smart3s_7ax");
    let mut ws = Workspace::new(&model);
    let q = [0.4, 1.2, -0.8, 0.3, 0.5, -0.9, 0.7];
    let qd = [0.1, -0.3, 0.2, 0.5, -0.4, 0.6, -0.2];
    let tau = [500.0, 100.0, -200.0, 50.0, 10.0, -5.0, 2.0];
    let before = ALLOCATIONS.with(Cell::get);
    let mut sink = 0.0;
    for _ in 0..10 {
        sink += aba(&model, &mut ws, &q, &qd, &tau)[0];
    }
    let after = ALLOCATIONS.with(Cell::get);
    assert!(sink.is_finite());
    assert_eq!(after - before, 0, "aba allocated {} times", after - before);
}
