//! The laws of `K` arms ([`control::grasp`] for `K` arms, the regulators and the predictor of
//! three): the grasp maps against the matrices of `cooperative::n_arms` (built independently,
//! block by block), the task map's power identity, the identities of the laws (α = 1 is the
//! decentralised PD; the loop sets each internal component), and three SMART-3 S closed through
//! the spring network at the predictor's equilibrium against the linearised statics solved as
//! one linear system.

mod common;

use common::Lcg;
use control::grasp::{Arms, GraspMaps, ee_to_task, task_to_ee};
use control::regulation::RegulationInputs;
use control::spatial::SpatialKinematics;
use control::spatial_steady_state::{SpatialObject, predict_spatial};
use control::{
    InternalForceLoop, KinetostaticFiltering, SpatialCell, SpatialLaw, SpatialRegulator,
};
use cooperative::n_arms::{Grasps, SpringNetwork};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix6, SMatrix, SVector, Translation3, UnitQuaternion, Vector3,
    Vector6,
};

fn vector3(rng: &mut Lcg, scale: f64) -> Vector3<f64> {
    Vector3::from_fn(|_, _| rng.signed(scale))
}

fn wrench(rng: &mut Lcg) -> Vector6<f64> {
    Vector6::from_fn(|k, _| rng.signed(if k < 3 { 50.0 } else { 5.0 }))
}

fn stacked<const K: usize>(h: &Arms<6, K>) -> DVector<f64> {
    DVector::from_iterator(6 * K, h.iter().flat_map(|x| x.iter().copied()))
}

/// The largest difference of `a` and `b` relative to the largest entry of `b`.
fn rel(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

/// Every map of `GraspMaps<6, K>` against its matrix form ([`Grasps`]), on random grasps and
/// wrenches; the largest relative difference seen.
fn maps_against_matrices<const K: usize>(rng: &mut Lcg) -> f64 {
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let r: [Vector3<f64>; K] = std::array::from_fn(|_| vector3(rng, 0.5));
        let (maps, n_arms) = (GraspMaps::<6, K>::of_vectors(&r), Grasps::new(r));
        let (w, w_pinv) = (n_arms.grasp_matrix(), n_arms.grasp_matrix_pinv());
        let (v, v_inv) = (
            n_arms.internal_basis(),
            n_arms.internal_basis_left_inverse(),
        );
        let h: Arms<6, K> = std::array::from_fn(|_| wrench(rng));
        let g = wrench(rng);
        let e = maps.excess(&h);
        let internal =
            DVector::from_iterator(6 * (K - 1), e[1..].iter().flat_map(|x| x.iter().copied()));
        let alpha = rng.next();
        let filter = &w_pinv * &w + &v * &v_inv * alpha;
        let checks = [
            rel(
                &DVector::from_column_slice(maps.external(&h).as_slice()),
                &(&w * stacked(&h)),
            ),
            rel(&internal, &(&v_inv * stacked(&h))),
            rel(
                &stacked(&maps.share_external(&g)),
                &(&w_pinv * DVector::from_column_slice(g.as_slice())),
            ),
            rel(&stacked(&maps.spread_excess(&e)), &(&v * &internal)),
            rel(&stacked(&maps.filter(alpha, &h)), &(filter * stacked(&h))),
        ];
        // Arm 1's excess is minus the others' sum.
        let sum = e.iter().fold(Vector6::zeros(), |s, x| s + x);
        worst = worst.max(sum.amax() / stacked(&e).amax());
        worst = checks.into_iter().fold(worst, f64::max);
    }
    worst
}

#[test]
fn the_grasp_maps_of_k_arms_are_the_matrices_of_the_n_arm_formulation() {
    let mut rng = Lcg(3);
    let (three, four) = (
        maps_against_matrices::<3>(&mut rng),
        maps_against_matrices::<4>(&mut rng),
    );
    eprintln!("K arms' maps against W, W†, V, V†: {three:.1e} (3), {four:.1e} (4)");
    // Round-off of products of a few 6×6 blocks (measured ≤ 1e-15 relative).
    assert!(three < 1e-14 && four < 1e-14, "{three:e} {four:e}");
}

#[test]
fn the_task_map_of_k_arms_is_the_transpose_of_the_velocity_map() {
    let mut rng = Lcg(5);
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let h_t: Arms<6, 3> = std::array::from_fn(|_| wrench(&mut rng));
        let v: Arms<6, 3> = std::array::from_fn(|_| wrench(&mut rng) * 0.01);
        // Power: Σ h_iᵀ v_i = Σ h_t,kᵀ v_t,k with h = Tᵀ h_t, v_t = T v.
        let h = task_to_ee(&h_t);
        let v_t = ee_to_task(&v);
        let p_ee: f64 = (0..3).map(|i| h[i].dot(&v[i])).sum();
        let p_task: f64 = (0..3).map(|i| h_t[i].dot(&v_t[i])).sum();
        worst = worst.max((p_ee - p_task).abs() / p_ee.abs().max(1.0));
        // For two arms the thesis' (2.37)–(2.38) exactly.
        let (a, b) = (h_t[0], h_t[1]);
        assert_eq!(task_to_ee(&[a, b]), [a * 0.5 - b, a * 0.5 + b]);
        assert_eq!(
            ee_to_task(&[v[0], v[1]]),
            [(v[0] + v[1]) * 0.5, v[1] - v[0]]
        );
    }
    eprintln!("power of three arms, EE against task: {worst:.1e}");
    assert!(worst < 1e-13, "{worst:e}");
}

/// Random inputs of `K` arms of six joints: well-conditioned Jacobians, grasp (its vectors `r`
/// returned beside), wrenches.
fn random_inputs<const K: usize>(rng: &mut Lcg) -> (RegulationInputs<6, 6, K>, [Vector3<f64>; K]) {
    let r: [Vector3<f64>; K] = std::array::from_fn(|_| vector3(rng, 0.5));
    let mut s = RegulationInputs::<6, 6, K>::zeros();
    for i in 0..K {
        s.q[i] = SVector::from_fn(|_, _| rng.signed(1.0));
        s.qd[i] = SVector::from_fn(|_, _| rng.signed(0.1));
        s.jacobian[i] = SMatrix::identity() + SMatrix::from_fn(|_, _| rng.signed(0.3));
        s.gravity[i] = SVector::from_fn(|_, _| rng.signed(50.0));
        s.wrench[i] = wrench(rng);
    }
    s.grasp = GraspMaps::of_vectors(&r);
    s.object_gravity = Vector6::new(0.0, 0.0, 30.0, 0.0, 0.0, 0.0);
    (s, r)
}

#[test]
fn at_alpha_one_without_loop_the_joint_law_of_three_arms_is_the_decentralised_pd() {
    let mut rng = Lcg(11);
    let kp = [SMatrix::<f64, 6, 6>::from_diagonal_element(3e3); 3];
    let kd = [SMatrix::<f64, 6, 6>::from_diagonal_element(80.0); 3];
    let law = KinetostaticFiltering::<6, 6, 3>::on_arms(kp, kd, 1.0).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let (s, _) = random_inputs::<3>(&mut rng);
        let q_d: Arms<6, 3> =
            std::array::from_fn(|i| s.q[i] + SVector::from_fn(|_, _| rng.signed(0.01)));
        let tau = law.torque(&s, &q_d).unwrap();
        // (4.1) with the object's weight shared: τ_i = K_p q̃_i − K_d q̇_i + ĝ_i + J_iᵀ (W† ĝ_e)_i.
        let share = s.grasp.share_external(&s.object_gravity);
        for i in 0..3 {
            let pd = kp[i] * (q_d[i] - s.q[i]) - kd[i] * s.qd[i]
                + s.gravity[i]
                + s.jacobian[i].transpose() * share[i];
            worst = worst.max((tau[i] - pd).amax() / pd.amax());
        }
    }
    eprintln!("joint law of three arms at α = 1 against the PD: {worst:.1e}");
    // J⁻ᵀ then Jᵀ of Jacobians of condition ≤ 10: round-off (measured ≤ 1e-14).
    assert!(worst < 1e-13, "{worst:e}");
}

#[test]
fn the_internal_force_loop_of_three_arms_sets_each_internal_component() {
    let mut rng = Lcg(13);
    let kf = Matrix6::from_diagonal_element(3.5);
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let (s, r) = random_inputs::<3>(&mut rng);
        let h_d: Arms<6, 3> = std::array::from_fn(|_| wrench(&mut rng));
        let fl = InternalForceLoop::on_arms(kf, h_d).unwrap();
        let f = fl.wrench(&s.grasp, &s.wrench);
        // V† f = (I + K_f) h_int,d − K_f V† h for arms 2 and 3, and W f = 0: a pure internal
        // wrench (its matrices from cooperative::n_arms).
        let grasps = Grasps::new(r);
        let v_inv = grasps.internal_basis_left_inverse();
        let measured = &v_inv * stacked(&s.wrench);
        let got = &v_inv * stacked(&f);
        for k in 0..2 {
            let want = h_d[k + 1] * 4.5 - kf * measured.fixed_rows::<6>(6 * k);
            worst = worst.max((got.fixed_rows::<6>(6 * k) - want).amax() / want.amax());
        }
        worst = worst.max((grasps.grasp_matrix() * stacked(&f)).amax() / stacked(&f).amax());
    }
    eprintln!("loop of three arms: {worst:.1e}");
    assert!(worst < 1e-13, "{worst:e}");
}

/// Radius of the three arms' grasp circle, m.
const RHO: f64 = common::K_ARM_RHO;

/// Three SMART-3 S at 120° facing a centre ([`common::k_arms`]).
fn three_arms() -> (SpatialCell<6, 3>, Arms<6, 3>) {
    common::k_arms::<3>()
}

#[test]
fn three_arms_on_the_spring_network_settle_where_the_linearised_statics_say() {
    let (cell, q0) = three_arms();
    let mut ws = cell.workspace();
    let mut kin = SpatialKinematics::<6, 3>::zeros();
    cell.kinematics(&mut ws, &q0, &mut kin);
    let x0 = kin.pose;
    let c = (0..3).fold(Vector3::zeros(), |s, i| s + x0[i].translation.vector) / 3.0;
    for x in &x0 {
        // The construction: each end effector at RHO from the centre, facing it.
        let to_c = c - x.translation.vector;
        assert!((to_c.norm() - RHO).abs() < 1e-12, "{}", to_c.norm());
        assert!((x.rotation * Vector3::z()).dot(&to_c.normalize()) > 1.0 - 1e-12);
    }
    let stiffness = Matrix6::from_diagonal(&Vector6::new(3e4, 3e4, 3e4, 3e3, 3e3, 3e3));
    let network = SpringNetwork::<3>::new(stiffness, Matrix6::zeros(), &x0);
    // The thesis' joint gains on every joint (a test of the statics, not of a tuning).
    let kp = [SMatrix::<f64, 6, 6>::from_diagonal_element(5e3); 3];
    let kd = [SMatrix::<f64, 6, 6>::from_diagonal_element(100.0); 3];
    // Each end effector 2 mm toward the centre: a squeeze along all three lines.
    let squeeze = 2e-3;
    let target: [Isometry3<f64>; 3] = std::array::from_fn(|i| {
        let to_c = (c - x0[i].translation.vector).normalize();
        Translation3::from(to_c * squeeze) * x0[i]
    });
    // The arms' and the object's stiffness at the start (per twist [δp; δθ], W): the arm's
    // J⁻ᵀ K_p J⁻¹ (gravity compensated exactly, so the law's statics are K_p q̃ = Jᵀ h), the
    // network's by central differences of its wrenches.
    let mut k_arm = DMatrix::zeros(18, 18);
    for (i, kp) in kp.iter().enumerate() {
        let j_inv = kin.jacobian[i].try_inverse().unwrap();
        let k = j_inv.transpose() * kp * j_inv;
        k_arm.view_mut((6 * i, 6 * i), (6, 6)).copy_from(&k);
    }
    let mut k_net = DMatrix::zeros(18, 18);
    let step = 1e-7;
    for col in 0..18 {
        let moved = |sign: f64| {
            let mut x = x0;
            let (i, d) = (col / 6, col % 6);
            let mut twist = Vector6::zeros();
            twist[d] = sign * step;
            let dp = Vector3::new(twist[0], twist[1], twist[2]);
            let dr = UnitQuaternion::from_scaled_axis(Vector3::new(twist[3], twist[4], twist[5]));
            x[i] = Isometry3::from_parts((x[i].translation.vector + dp).into(), dr * x[i].rotation);
            stacked(&network.wrenches(&x, &[Vector6::zeros(); 3]))
        };
        k_net.set_column(col, &((moved(1.0) - moved(-1.0)) / (2.0 * step)));
    }
    // (K_arm + K_net) δx = K_arm δx_d, h = K_net δx (the object pushes back with what the
    // arms' stiffness presses into it).
    let dx_d = DVector::from_iterator(
        18,
        (0..3).flat_map(|i| {
            let d = target[i].translation.vector - x0[i].translation.vector;
            [d.x, d.y, d.z, 0.0, 0.0, 0.0]
        }),
    );
    let dx = (&k_arm + &k_net).lu().solve(&(&k_arm * &dx_d)).unwrap();
    let h_linear = &k_net * dx;
    let grasps = Grasps::from_positions(&x0.map(|x| x.translation.vector), &c);
    let internal_linear = grasps.internal_basis_left_inverse() * &h_linear;

    let law = KinetostaticFiltering::<6, 6, 3>::on_arms(kp, kd, 1.0).unwrap();
    let mut reg =
        SpatialRegulator::new(cell.clone(), SpatialLaw::JointSpace(law), &q0, 0.0).unwrap();
    reg.set_reference(target).unwrap();
    let guess = *reg.joint_references();
    let ss = predict_spatial(&mut reg, &cell, &SpatialObject::Network(&network), &guess).unwrap();
    let internal =
        DVector::from_iterator(12, ss.excess[1..].iter().flat_map(|x| x.iter().copied()));
    let diff = rel(&internal, &internal_linear);
    // The network's wrenches balance about the grasps where they settled.
    cell.kinematics(&mut ws, &ss.q, &mut kin);
    let settled = kin.pose.map(|x| x.translation.vector);
    let centre = settled.iter().sum::<Vector3<f64>>() / 3.0;
    let balance = Grasps::from_positions(&settled, &centre).grasp_matrix() * stacked(&ss.wrench);
    eprintln!(
        "three arms, 2 mm squeeze: h_int {:.4?} (predictor, residual {:.1e}), linearised {:.4?}: {diff:.1e}; W h {:.1e}",
        internal.as_slice(),
        ss.residual,
        internal_linear.as_slice(),
        balance.amax()
    );
    assert!(ss.residual < 1e-9);
    // Each arm's excess force points toward the centre: a compression of every grasp.
    for (i, (excess, x)) in ss.excess.iter().zip(&x0).enumerate() {
        let f = excess.fixed_rows::<3>(0).into_owned();
        assert!(f.dot(&(c - x.translation.vector)) > 0.0, "arm {i}: {f:?}");
    }
    // The massless network balances (the predictor's residual and the springs' round-off).
    assert!(
        balance.amax() < 1e-9 * stacked(&ss.wrench).amax(),
        "{balance}"
    );
    // The linearisation's error is second order in the 2 mm: measured 1.6e-3 of the largest
    // component, asserted with a margin of two.
    assert!(diff < 3e-3, "{diff:e}");
}
