//! The compliant object: its wrench is computed from the end-effector poses and twists and
//! applied to both end-effector bodies. Static deflection = wrench / stiffness; a passive
//! oscillation keeps its energy.

mod support;

use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};
use sim::object::HeldObject;
use sim::rapier::RapierPlant;
use sim::{ObjectModel, Plant, PlantConfig};
use support::{ArmStatics, measurement, planar};

const PERIOD: f64 = 0.002;
const K_T: f64 = 1e5;
const K_R: f64 = 1e3;

fn stiffness() -> Matrix6<f64> {
    Matrix6::from_diagonal(&Vector6::new(K_T, K_T, K_T, K_R, K_R, K_R))
}

/// An internal squeeze: `F` N of compression along the line of the end effectors and a couple
/// `m` about x_W (the plane normal); `[h1, h2]` with `W h = 0`.
fn squeeze(
    st: &mut [ArmStatics; 2],
    c: &PlantConfig,
    force: f64,
    couple: f64,
) -> [Vector6<f64>; 2] {
    let x = [
        st[0].kinematics(&c.arms[0].q0),
        st[1].kinematics(&c.arms[1].q0),
    ];
    let d = x[1].translation.vector - x[0].translation.vector;
    let f = force * d.normalize();
    let m = Vector3::new(couple, 0.0, 0.0);
    let m2 = -m - d.cross(&-f);
    [
        Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z),
        Vector6::new(-f.x, -f.y, -f.z, m2.x, m2.y, m2.z),
    ]
}

/// Squeezed by τ = g(q) + J(q)ᵀ h* + K_p (q0 − q) − K_d q̇ (the thesis' joint gains, which
/// hold the pair's neutral absolute motion), the chain settles; the spring wrench is then
/// read off the torques by statics, `J_pᵀ h = τ − g(q)` (J_p: the in-plane rows y, z of the
/// force and x of the moment, 3×3 on arm 2), and the deflection measured from the Rapier state
/// must be `[f₂/k_t; μ₂/k_r]` in W (isotropic stiffness, in-plane wrench).
#[test]
fn static_deflection_is_wrench_over_stiffness() {
    let damping = stiffness() * 2e-3;
    let mut c = planar(
        ObjectModel::Compliant {
            stiffness: stiffness(),
            damping,
        },
        true,
    );
    c.friction = false;
    let mut st = [ArmStatics::new(&c, 0), ArmStatics::new(&c, 1)];
    let h = squeeze(&mut st, &c, 100.0, 3.0);
    let kp = DVector::from_row_slice(&[30e3, 20e3, 6e3]);
    let kd = DVector::from_row_slice(&[2000.0, 400.0, 80.0]);
    let mut plant = RapierPlant::new(&c).expect("the plant builds");
    let mut meas = measurement(&c);
    for _ in 0..(5.0 / PERIOD) as usize {
        plant.sense(&mut meas);
        let tau: Vec<DVector<f64>> = (0..2)
            .map(|k| {
                let m = &meas.arms[k];
                st[k].kinematics(&m.q);
                st[k].gravity(&m.q)
                    + st[k].0.jac.transpose() * h[k]
                    + kp.component_mul(&(&c.arms[k].q0 - &m.q))
                    - kd.component_mul(&m.qd)
            })
            .collect();
        plant.advance_torques(&tau, PERIOD).expect("no divergence");
    }
    let t = plant.truth().clone();
    let x = t.ee.clone();
    // The wrench end effector 2 exerts, from its torques.
    st[1].kinematics(&t.q[1]);
    let rows = [1, 2, 3];
    let jp = nalgebra::Matrix3::from_fn(|r, col| st[1].0.jac[(rows[r], col)]);
    let rhs = &t.torque[1] - st[1].gravity(&t.q[1]);
    let hp = jp
        .transpose()
        .lu()
        .solve(&nalgebra::Vector3::new(rhs[0], rhs[1], rhs[2]))
        .expect("J_p is regular");
    let want_p = Vector3::new(0.0, hp[0], hp[1]) / K_T;
    let want_th = Vector3::new(hp[2], 0.0, 0.0) / K_R;
    let spring = plant.spring().expect("a spring");
    let delta = spring.deflection(&x[0], &x[1]);
    let ra = x[0].rotation * absolute_in_1(&c);
    let dp = ra * delta.fixed_rows::<3>(0).into_owned();
    let dth = ra * delta.fixed_rows::<3>(3).into_owned();
    let err = ((dp - want_p).norm_squared() + (dth - want_th).norm_squared()).sqrt()
        / (want_p.norm_squared() + want_th.norm_squared()).sqrt();
    let qd = t.qd[0].amax().max(t.qd[1].amax());
    println!(
        "deflection {:.6e} m, {:.6e} rad; wrench/stiffness {:.6e} m, {:.6e} rad: relative error {err:.3e}; |q̇| {qd:.1e}",
        dp.norm(),
        dth.norm(),
        want_p.norm(),
        want_th.norm()
    );
    assert!(err < 1e-6, "{err:.3e}");
}

/// The absolute frame at rest in end-effector frame 1 (as `sim::object::Spring` builds it).
fn absolute_in_1(c: &PlantConfig) -> nalgebra::UnitQuaternion<f64> {
    let mut st = [ArmStatics::new(c, 0), ArmStatics::new(c, 1)];
    let x = [
        st[0].kinematics(&c.arms[0].q0),
        st[1].kinematics(&c.arms[1].q0),
    ];
    x[0].rotation.inverse() * cooperative::absolute_pose::absolute_pose(&x[0], &x[1]).rotation
}

/// Linearised modes at the start: `K_q = ∂²V/∂q²` of the spring energy by central differences,
/// `M = diag(M_1, M_2)`; returns the angular frequencies of the elastic modes (rad/s).
fn elastic_frequencies(c: &PlantConfig) -> Vec<f64> {
    let mut st = [ArmStatics::new(c, 0), ArmStatics::new(c, 1)];
    let (n1, n2) = (c.arms[0].model.dof(), c.arms[1].model.dof());
    let n = n1 + n2;
    let q0 = DVector::from_iterator(n, c.arms[0].q0.iter().chain(c.arms[1].q0.iter()).copied());
    let x0 = [
        st[0].kinematics(&c.arms[0].q0),
        st[1].kinematics(&c.arms[1].q0),
    ];
    let spring = sim::object::Spring::new(stiffness(), Matrix6::zeros(), &x0[0], &x0[1]);
    let mut energy = |q: &DVector<f64>| {
        let a = q.rows(0, n1).into_owned();
        let b = q.rows(n1, n2).into_owned();
        let x = [st[0].kinematics(&a), st[1].kinematics(&b)];
        spring.energy(&x[0], &x[1])
    };
    let e = 1e-5;
    let mut k = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            let mut v = |si: f64, sj: f64| {
                let mut q = q0.clone();
                q[i] += si * e;
                q[j] += sj * e;
                energy(&q)
            };
            k[(i, j)] = (v(1.0, 1.0) - v(1.0, -1.0) - v(-1.0, 1.0) + v(-1.0, -1.0)) / (4.0 * e * e);
        }
    }
    let mut m = DMatrix::zeros(n, n);
    for (arm, off, dof) in [(0, 0, n1), (1, n1, n2)] {
        let mut ws = robot::Workspace::new(&c.arms[arm].model);
        let mk = robot::crba(&c.arms[arm].model, &mut ws, c.arms[arm].q0.as_slice());
        m.view_mut((off, off), (dof, dof)).copy_from(mk);
    }
    let l = m.cholesky().expect("M is positive definite").l();
    let li = l.clone().try_inverse().expect("L is invertible");
    let a = &li * k * li.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigenvalues();
    let top = eig.max();
    let mut w: Vec<f64> = eig
        .iter()
        .filter(|&&l| l > 1e-8 * top)
        .map(|l| l.sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

/// No gravity, no damping, no controller, no friction: after a 20 ms squeeze the chain
/// oscillates freely; returns the spread `(max − min)/E` of `Σ ½ q̇ᵀ M q̇ + ½ δᵀ K δ` over 10
/// periods of the slowest elastic mode and the secular drift (mean over the last period minus
/// mean over the first, relative).
fn passive_oscillation(substeps: usize) -> (f64, f64) {
    let mut c = planar(
        ObjectModel::Compliant {
            stiffness: stiffness(),
            damping: Matrix6::zeros(),
        },
        true,
    );
    c.friction = false;
    c.gravity = Vector3::zeros();
    c.timing.substeps = substeps;
    let w = elastic_frequencies(&c);
    let period = 2.0 * std::f64::consts::PI / w[0];
    let h = c.timing.dt / c.timing.substeps as f64;
    println!(
        "elastic modes ω = {w:.1?} rad/s; slowest period {period:.4} s; h = {h:.2e} s, ω_max h = {:.3}",
        w[w.len() - 1] * h
    );
    let mut st = [ArmStatics::new(&c, 0), ArmStatics::new(&c, 1)];
    let hs = squeeze(&mut st, &c, 200.0, 5.0);
    let push: Vec<DVector<f64>> = (0..2)
        .map(|k| {
            let q0 = c.arms[k].q0.clone();
            st[k].kinematics(&q0);
            st[k].0.jac.transpose() * hs[k]
        })
        .collect();
    let zero = [DVector::zeros(3), DVector::zeros(3)];
    let mut plant = RapierPlant::new(&c).expect("the plant builds");
    plant.advance_torques(&push, 0.02).expect("no divergence");
    let mut energy = |plant: &RapierPlant| {
        let t = plant.truth();
        let kinetic: f64 = (0..2)
            .map(|k| st[k].kinetic_energy(&t.q[k], &t.qd[k]))
            .sum();
        kinetic + plant.spring().expect("a spring").energy(&t.ee[0], &t.ee[1])
    };
    let e0 = energy(&plant);
    let per_period = (period / PERIOD).ceil() as usize;
    let steps = 10 * per_period;
    let mut trace = Vec::with_capacity(steps);
    for _ in 0..steps {
        plant.advance_torques(&zero, PERIOD).expect("no divergence");
        trace.push(energy(&plant));
    }
    let (lo, hi) = trace
        .iter()
        .fold((e0, e0), |(l, h), &e| (l.min(e), h.max(e)));
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let secular = (mean(&trace[steps - per_period..]) - mean(&trace[..per_period])) / e0;
    let spread = (hi - lo) / e0;
    println!(
        "  energy {e0:.6} J after the push; over 10 periods ({:.3} s) it spans [{lo:.6}, {hi:.6}] J: {:.3} %; secular drift {:.4} %",
        steps as f64 * PERIOD,
        spread * 100.0,
        secular * 100.0
    );
    (spread, secular)
}

/// Within 1 % over 10 periods with 8 substeps (h = 125 µs); at the default 4 substeps the
/// bounded O(ω h) oscillation of the discrete energy is 1.4 % for these modes, with no
/// secular drift.
#[test]
fn passive_oscillation_keeps_its_energy() {
    let (spread, secular) = passive_oscillation(8);
    assert!(spread < 0.01, "{:.3} %", spread * 100.0);
    assert!(secular.abs() < 1e-3, "{:.4} %", secular * 100.0);
    let (spread, secular) = passive_oscillation(sim::Timing::default().substeps);
    assert!(spread < 0.02, "{:.3} %", spread * 100.0);
    assert!(secular.abs() < 1e-3, "{:.4} %", secular * 100.0);
}
