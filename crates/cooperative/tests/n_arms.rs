//! The symmetric formulation for N arms ([`cooperative::n_arms`]): for two arms every matrix is
//! the thesis' of ch. 2 exactly; for three and four arms the identities that define `W†`, `V`
//! and `V†`, and the split `h = W† h_ext + V h_int` checked against an independent computation
//! (the projection `(I − W†W) h` on `V`, solved by least squares).

use cooperative::grasp_matrix::{grasp_matrix, grasp_matrix_pinv};
use cooperative::internal_wrench::{internal_basis, internal_basis_left_inverse, internal_wrench};
use cooperative::n_arms::Grasps;
use cooperative::{Grasp, Vector12};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};

/// A deterministic sequence in [−1, 1) (a 64-bit LCG).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        2.0 * ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }

    fn vector3(&mut self, scale: f64) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next()) * scale
    }

    fn wrench(&mut self) -> Vector6<f64> {
        Vector6::from_fn(|k, _| self.next() * if k < 3 { 50.0 } else { 5.0 })
    }
}

fn stacked<const N: usize>(h: &[Vector6<f64>; N]) -> DVector<f64> {
    DVector::from_iterator(6 * N, h.iter().flat_map(|x| x.iter().copied()))
}

#[test]
fn for_two_arms_every_matrix_is_the_thesis_exactly() {
    let mut rng = Lcg(1);
    for _ in 0..50 {
        let (r1, r2) = (rng.vector3(0.5), rng.vector3(0.5));
        let (two, thesis) = (Grasps::new([r1, r2]), Grasp::new(r1, r2));
        let as_dynamic =
            |m: &dyn Fn(usize, usize) -> f64, rows, cols| DMatrix::from_fn(rows, cols, m);
        let w = grasp_matrix(&thesis);
        let w_pinv = grasp_matrix_pinv(&thesis);
        let v = internal_basis(&thesis);
        let v_inv = internal_basis_left_inverse(&thesis);
        assert_eq!(two.grasp_matrix(), as_dynamic(&|a, b| w[(a, b)], 6, 12));
        assert_eq!(
            two.grasp_matrix_pinv(),
            as_dynamic(&|a, b| w_pinv[(a, b)], 12, 6)
        );
        assert_eq!(two.internal_basis(), as_dynamic(&|a, b| v[(a, b)], 12, 6));
        assert_eq!(
            two.internal_basis_left_inverse(),
            as_dynamic(&|a, b| v_inv[(a, b)], 6, 12)
        );
        // The maps on wrenches: the thesis' h_int = ½ (W_2 h_2 − W_1 h_1), to round-off (the
        // N-arm form subtracts the equal share instead: W_2 h_2 − ½ (W_1 h_1 + W_2 h_2)).
        let h = [rng.wrench(), rng.wrench()];
        let mut h12 = Vector12::zeros();
        h12.fixed_rows_mut::<6>(0).copy_from(&h[0]);
        h12.fixed_rows_mut::<6>(6).copy_from(&h[1]);
        let e = two.excess(&h);
        let expected = internal_wrench(&thesis, &h12);
        // Round-off of the maps on wrenches, as in `identities` (≤ 5.3e-16 of the largest entry).
        let tol = 2e-15 * h12.amax();
        assert!(
            (e[1] - expected).amax() <= tol,
            "{:?} vs {expected:?}",
            e[1]
        );
        assert!((e[0] + expected).amax() <= tol);
    }
}

/// `W W† = I`, `W V = O`, `V† V = I`, `V† W† = O`, `W†W + V V† = I`, and the maps on wrenches
/// equal the matrices'; the internal wrench equals the least-squares coordinates of
/// `(I − W†W) h` on `V`, computed independently.
fn identities<const N: usize>(seed: u64) {
    let mut rng = Lcg(seed);
    for _ in 0..50 {
        let g = Grasps::<N>::new(std::array::from_fn(|_| rng.vector3(0.6)));
        let (w, w_pinv) = (g.grasp_matrix(), g.grasp_matrix_pinv());
        let (v, v_inv) = (g.internal_basis(), g.internal_basis_left_inverse());
        let n6 = 6 * N;
        // Measured over N = 2, 3, 4 and 50 grasps each: the matrix identities ≤ 2.2e-16, the
        // maps on wrenches ≤ 5.3e-16 of the largest wrench entry, the least-squares coordinates
        // ≤ 1.1e-15 of it; asserted with a margin of 4–5.
        let tol = 1e-15;
        let id = |n: usize| DMatrix::<f64>::identity(n, n);
        assert!((&w * &w_pinv - id(6)).amax() <= tol, "W W†");
        assert!((&w * &v).amax() <= tol, "W V");
        assert!((&v_inv * &v - id(n6 - 6)).amax() <= tol, "V† V");
        assert!((&v_inv * &w_pinv).amax() <= tol, "V† W†");
        assert!(
            (&w_pinv * &w + &v * &v_inv - id(n6)).amax() <= tol,
            "W†W + V V†"
        );

        let h: [Vector6<f64>; N] = std::array::from_fn(|_| rng.wrench());
        let hs = stacked(&h);
        let scale = hs.amax();
        let h_ext = g.external(&h);
        assert!((h_ext - &w * &hs).amax() <= 2.0 * tol * scale, "W h");
        let h_int = g.internal(&h);
        assert!((&h_int - &v_inv * &hs).amax() <= 2.0 * tol * scale, "V† h");
        // Independently: (I − W†W) h is internal; its coordinates on V by least squares.
        let internal_part = &hs - &w_pinv * (&w * &hs);
        let coords = (v.transpose() * &v)
            .cholesky()
            .unwrap()
            .solve(&(v.transpose() * &internal_part));
        assert!(
            (&h_int - &coords).amax() <= 5.0 * tol * scale,
            "V† h vs the least-squares coordinates of (I − W†W) h"
        );
        // h = W† h_ext + V h_int, and the filter's limits: α = 1 keeps h, α = 0 is W†W h.
        let e = g.excess(&h);
        let back = stacked(&g.compose(&h_ext, &e));
        assert!((&back - &hs).amax() <= 2.0 * tol * scale, "compose");
        assert!((stacked(&g.filter(1.0, &h)) - &hs).amax() <= 2.0 * tol * scale);
        let external_only = &w_pinv * (&w * &hs);
        assert!((stacked(&g.filter(0.0, &h)) - external_only).amax() <= 2.0 * tol * scale);
        // The excesses sum to zero.
        let sum = e.iter().fold(Vector6::zeros(), |s, x| s + x);
        assert!(sum.amax() <= 2.0 * tol * scale, "Σ excess = {sum:?}");
    }
}

#[test]
fn for_three_and_four_arms_the_maps_are_a_split_of_the_wrenches() {
    identities::<2>(2);
    identities::<3>(3);
    identities::<4>(4);
}

/// Three arms at 120° about `C` squeezing the object toward it with the same force: a pure
/// internal wrench (no resultant), each arm's excess its own force, pointing to `C`.
#[test]
fn three_arms_squeezing_toward_the_centre_hold_each_its_own_force_as_internal() {
    let p: [Vector3<f64>; 3] = std::array::from_fn(|i| {
        let a = 2.0 * std::f64::consts::PI * i as f64 / 3.0;
        Vector3::new(a.cos(), a.sin(), 0.0) * 0.2
    });
    let g = Grasps::from_positions(&p, &Vector3::zeros());
    let push = 10.0;
    let h: [Vector6<f64>; 3] = std::array::from_fn(|i| {
        let f = -p[i].normalize() * push;
        Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
    });
    assert!(g.external(&h).amax() <= 1e-14);
    let e = g.excess(&h);
    for i in 0..3 {
        assert!((e[i] - h[i]).amax() <= 1e-14, "arm {i}: {:?}", e[i]);
        // Compression: the force points from the end effector toward C.
        assert!(e[i].fixed_rows::<3>(0).dot(&p[i]) < 0.0);
    }
}

/// A pose near `Isometry3::identity` turned by up to `spread` rad (a grasp's spread of
/// orientations), its position within 0.5 m.
fn pose(rng: &mut Lcg, spread: f64) -> nalgebra::Isometry3<f64> {
    nalgebra::Isometry3::from_parts(
        rng.vector3(0.5).into(),
        nalgebra::UnitQuaternion::from_scaled_axis(rng.vector3(spread / 3f64.sqrt())),
    )
}

#[test]
fn for_two_arms_the_task_variables_are_the_thesis() {
    use cooperative::absolute_pose::absolute_pose;
    use cooperative::n_arms::CooperativePoses;
    use cooperative::relative_pose::{relative_pose, relative_position};
    let mut rng = Lcg(5);
    for _ in 0..50 {
        // Any relative orientation short of π (the thesis' start has the tools facing).
        let x = [pose(&mut rng, 2.5), pose(&mut rng, 2.5)];
        let c = CooperativePoses::of(&x);
        assert_eq!(c.absolute, absolute_pose(&x[0], &x[1]));
        let (p_r, r_r) = c.pair(0, 1);
        // Round-off of x_a⁻¹ x_i and back: measured ≤ 4.4e-16 m, 5.6e-16 rad; asserted 2e-15.
        assert!((p_r - relative_position(&x[0], &x[1])).amax() <= 2e-15);
        assert!(r_r.angle_to(&relative_pose(&x[0], &x[1]).rotation) <= 2e-15);
        let back = c.poses();
        for i in 0..2 {
            assert!((back[i].translation.vector - x[i].translation.vector).amax() <= 2e-15);
            assert!(back[i].rotation.angle_to(&x[i].rotation) <= 2e-15);
        }
    }
}

fn task_variables<const N: usize>(seed: u64) {
    use cooperative::n_arms::CooperativePoses;
    let mut rng = Lcg(seed);
    for _ in 0..50 {
        let x: [nalgebra::Isometry3<f64>; N] = std::array::from_fn(|_| pose(&mut rng, 0.7));
        let c = CooperativePoses::of(&x);
        let mean = x
            .iter()
            .fold(Vector3::zeros(), |s, x| s + x.translation.vector)
            / N as f64;
        assert!((c.absolute.translation.vector - mean).amax() <= 1e-15);
        // Measured over N = 3, 4 and 50 grasps each (orientations within 0.7 rad): the geodesic
        // mean's condition Σ log(R_aᵀ R_i) = 0 to 1.5e-15 rad (the iteration stops at a step of
        // 1e-15), the same mean from the arms reversed to 8.9e-16 rad, the poses back to
        // 1.1e-16 m and 1.8e-16 rad; asserted with a margin of 3–5.
        let sum = c
            .relative
            .iter()
            .fold(Vector3::zeros(), |s, r| s + r.rotation.scaled_axis());
        assert!(sum.amax() <= 5e-15, "Σ log = {sum:?}");
        let mut reversed = x;
        reversed.reverse();
        let d = CooperativePoses::of(&reversed);
        assert!(c.absolute.rotation.angle_to(&d.absolute.rotation) <= 4e-15);
        for (i, b) in c.poses().iter().enumerate() {
            assert!((b.translation.vector - x[i].translation.vector).amax() <= 5e-16);
            assert!(b.rotation.angle_to(&x[i].rotation) <= 1e-15);
        }
    }
}

#[test]
fn for_three_and_four_arms_the_absolute_frame_is_the_mean_pose() {
    task_variables::<3>(6);
    task_variables::<4>(7);
    // About one axis the geodesic mean is the rotation by the mean angle.
    use cooperative::n_arms::CooperativePoses;
    let axis = nalgebra::Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
    let angles = [0.1, -0.4, 0.9];
    let x = angles.map(|a| {
        nalgebra::Isometry3::from_parts(
            Vector3::zeros().into(),
            nalgebra::UnitQuaternion::from_axis_angle(&axis, a),
        )
    });
    let mean = nalgebra::UnitQuaternion::from_axis_angle(&axis, 0.2);
    let c = CooperativePoses::of(&x);
    // Measured 3.1e-17 rad.
    assert!(c.absolute.rotation.angle_to(&mean) <= 2e-16);
}

/// The spring network of N arms: for two arms the thesis' spring exactly; for three, the
/// wrenches balance (`W h = 0`, a massless object), they are the gradient of the stored energy
/// (central differences), and moving every grasp toward the centre compresses the object.
#[test]
fn the_spring_network_is_the_thesis_spring_for_two_arms_and_balances_for_three() {
    use cooperative::held_object::{HeldObject, Spring};
    use cooperative::n_arms::SpringNetwork;
    use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion};
    let k = Matrix6::from_diagonal(&Vector6::new(3e4, 3e4, 3e4, 3e3, 3e3, 3e3));
    let d = Matrix6::from_diagonal(&Vector6::new(100.0, 100.0, 100.0, 5.0, 5.0, 5.0));
    let mut rng = Lcg(8);
    let moved = |x: &Isometry3<f64>, rng: &mut Lcg| {
        Isometry3::from_parts(
            Translation3::from(x.translation.vector + rng.vector3(0.01)),
            UnitQuaternion::from_scaled_axis(rng.vector3(0.01)) * x.rotation,
        )
    };
    // Two arms.
    let rest = [pose(&mut rng, 0.5), pose(&mut rng, 0.5)];
    let (net, spring) = (
        SpringNetwork::new(k, d, &rest),
        Spring::new(k, d, &rest[0], &rest[1]),
    );
    let x = [moved(&rest[0], &mut rng), moved(&rest[1], &mut rng)];
    let v = [rng.wrench() * 0.01, rng.wrench() * 0.01];
    assert_eq!(
        net.wrenches(&x, &v),
        spring.wrenches(&x[0], &x[1], &v[0], &v[1])
    );
    assert_eq!(net.energy(&x), spring.energy(&x[0], &x[1]));
    // Three arms at 120° about the origin, facing it.
    let rest: [Isometry3<f64>; 3] = std::array::from_fn(|i| {
        let a = 2.0 * std::f64::consts::PI * i as f64 / 3.0;
        Isometry3::from_parts(
            Translation3::new(0.2 * a.cos(), 0.2 * a.sin(), 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a),
        )
    });
    let net = SpringNetwork::new(k, d, &rest);
    assert_eq!(net.springs.len(), 3);
    let zero = [Vector6::zeros(); 3];
    for _ in 0..20 {
        let x: [Isometry3<f64>; 3] = std::array::from_fn(|i| moved(&rest[i], &mut rng));
        let h = net.wrenches(&x, &zero);
        let c = x
            .iter()
            .fold(Vector3::zeros(), |s, x| s + x.translation.vector)
            / 3.0;
        let p = x.map(|x| x.translation.vector);
        let resultant = Grasps::from_positions(&p, &c).external(&h);
        let scale = h.iter().map(|h| h.amax()).fold(0.0, f64::max);
        // Measured ≤ 2.1e-16 of the largest wrench entry (each spring's two wrenches balance).
        assert!(resultant.amax() <= 1e-15 * scale, "W h = {resultant:?}");
        // The force on arm 0 is the gradient of the energy in its position: central
        // differences of 1e-7 m, whose round-off ε E / 1e-7 dominates — measured ≤ 5.9e-11 of
        // the largest wrench entry; asserted 2e-10.
        for axis in 0..3 {
            let shift = |s: f64| {
                let mut y = x;
                let mut t = y[0].translation.vector;
                t[axis] += s;
                y[0].translation = t.into();
                net.energy(&y)
            };
            let grad = (shift(1e-7) - shift(-1e-7)) / 2e-7;
            assert!(
                (grad - h[0][axis]).abs() <= 2e-10 * scale,
                "axis {axis}: {grad} vs {}",
                h[0][axis]
            );
        }
    }
    // Every grasp 1 mm toward the centre: each arm's excess force points to the centre.
    let x = rest.map(|r| {
        Isometry3::from_parts(
            Translation3::from(r.translation.vector * (1.0 - 0.001 / 0.2)),
            r.rotation,
        )
    });
    let h = net.wrenches(&x, &zero);
    let p = x.map(|x| x.translation.vector);
    let e = Grasps::from_positions(&p, &Vector3::zeros()).excess(&h);
    for i in 0..3 {
        // The end effector pushes the object toward the centre: its force on it points inward.
        assert!(
            e[i].fixed_rows::<3>(0).dot(&p[i]) < 0.0,
            "arm {i}: {:?}",
            e[i]
        );
    }
}

/// The run-time network is the const-generic one: the same wrenches and energy, bit for bit,
/// for two, three and four arms; fewer than two arms build none.
#[test]
fn the_run_time_spring_network_is_the_const_generic_one() {
    use cooperative::n_arms::{DynSpringNetwork, SpringNetwork};
    use nalgebra::{Isometry3, Matrix6};
    fn case<const N: usize>(rng: &mut Lcg) {
        let k = Matrix6::from_diagonal(&Vector6::new(3e4, 2e4, 1e4, 3e3, 2e3, 1e3));
        let d = Matrix6::from_diagonal(&Vector6::new(100.0, 90.0, 80.0, 5.0, 4.0, 3.0));
        let rest: [Isometry3<f64>; N] = std::array::from_fn(|_| pose(rng, 0.5));
        let fixed = SpringNetwork::new(k, d, &rest);
        let dynamic = DynSpringNetwork::new(k, d, &rest).expect("two arms or more");
        assert_eq!(dynamic, DynSpringNetwork::from(fixed.clone()));
        assert_eq!(dynamic.arms(), N);
        let x: [Isometry3<f64>; N] = std::array::from_fn(|_| pose(rng, 0.5));
        let v: [Vector6<f64>; N] = std::array::from_fn(|_| rng.wrench() * 0.01);
        let mut h = [Vector6::repeat(f64::NAN); N];
        dynamic.wrenches(&x, &v, &mut h);
        assert_eq!(h, fixed.wrenches(&x, &v), "{N} arms");
        assert_eq!(dynamic.energy(&x), fixed.energy(&x), "{N} arms");
    }
    let mut rng = Lcg(11);
    case::<2>(&mut rng);
    case::<3>(&mut rng);
    case::<4>(&mut rng);
    let k = Matrix6::identity();
    assert!(DynSpringNetwork::new(k, k, &[Isometry3::identity()]).is_none());
}
