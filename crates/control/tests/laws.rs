//! Each regulation law at fixed states against the torque computed in the test from the
//! thesis' matrices (W, W†, V, V†, T, Φ, Σ built by the `cooperative` crate, 12×12 products),
//! spatial (M = 6) with random states; and the planar reductions against the spatial ones.

#![allow(clippy::needless_range_loop)]

mod common;

use control::grasp::{GraspMaps, Pair};
use control::regulation::RegulationInputs;
use control::{Damping, InternalForceLoop, KinetostaticFiltering, TaskSpaceFiltering};
use cooperative::Grasp;
use cooperative::grasp_matrix::{grasp_matrix, grasp_matrix_pinv};
use cooperative::internal_wrench::{internal_basis, internal_basis_left_inverse};
use cooperative::kinetostatics::u_inverse_transpose;
use cooperative::task_space::{phi_matrix, task_matrix};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, SMatrix, Vector2, Vector3, Vector6};

/// SplitMix64, seeded.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn v6(&mut self, s: f64) -> Vector6<f64> {
        Vector6::from_fn(|_, _| s * self.next())
    }
    fn v3(&mut self, s: f64) -> Vector3<f64> {
        Vector3::from_fn(|_, _| s * self.next())
    }
    fn m6(&mut self) -> Matrix6<f64> {
        Matrix6::identity() + Matrix6::from_fn(|_, _| 0.4 * self.next())
    }
    fn spd6(&mut self, scale: f64) -> Matrix6<f64> {
        let a = Matrix6::from_fn(|_, _| self.next());
        (a * a.transpose() + Matrix6::identity()) * scale
    }
}

fn stack(p: &Pair<6>) -> DVector<f64> {
    DVector::from_iterator(12, p[0].iter().chain(p[1].iter()).copied())
}

fn blockdiag(a: &Matrix6<f64>, b: &Matrix6<f64>) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(12, 12);
    m.view_mut((0, 0), (6, 6)).copy_from(a);
    m.view_mut((6, 6), (6, 6)).copy_from(b);
    m
}

fn dyn_m<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

struct Case {
    s: RegulationInputs<6>,
    grasp: Grasp,
    q_d: Pair<6>,
    e_t: Pair<6>,
    kp: [Matrix6<f64>; 2],
    kd: [Matrix6<f64>; 2],
    kf: Matrix6<f64>,
    h_d: Vector6<f64>,
}

fn case(rng: &mut Rng) -> Case {
    let grasp = Grasp::new(rng.v3(0.2), rng.v3(0.2));
    let mut s = RegulationInputs::<6>::zeros();
    s.q = [rng.v6(1.0), rng.v6(1.0)];
    s.qd = [rng.v6(0.5), rng.v6(0.5)];
    s.jacobian = [rng.m6(), rng.m6()];
    s.gravity = [rng.v6(50.0), rng.v6(50.0)];
    s.grasp = GraspMaps::spatial(&grasp);
    s.object_gravity = rng.v6(30.0);
    s.wrench = [rng.v6(40.0), rng.v6(40.0)];
    Case {
        s,
        grasp,
        q_d: [rng.v6(1.0), rng.v6(1.0)],
        e_t: [rng.v6(0.05), rng.v6(0.05)],
        kp: [rng.spd6(1e3), rng.spd6(1e3)],
        kd: [rng.spd6(1e2), rng.spd6(1e2)],
        kf: rng.spd6(1.0),
        h_d: rng.v6(10.0),
    }
}

fn assert_close(a: &DVector<f64>, b: &DVector<f64>) {
    let scale = b.amax().max(1.0);
    assert!((a - b).amax() < 1e-11 * scale, "\n{a}\nvs\n{b}");
}

#[test]
fn joint_space_laws_equal_the_thesis_matrices() {
    let mut rng = Rng(7);
    for _ in 0..20 {
        let c = case(&mut rng);
        let w = dyn_m(&grasp_matrix(&c.grasp));
        let w_pinv = dyn_m(&grasp_matrix_pinv(&c.grasp));
        let v = dyn_m(&internal_basis(&c.grasp));
        let v_pinv = dyn_m(&internal_basis_left_inverse(&c.grasp));
        let j = blockdiag(&c.s.jacobian[0], &c.s.jacobian[1]);
        let j_inv_t = j.clone().try_inverse().unwrap().transpose();
        let kp = blockdiag(&c.kp[0], &c.kp[1]);
        let kd = blockdiag(&c.kd[0], &c.kd[1]);
        let q_err = stack(&c.q_d) - stack(&c.s.q);
        let g_hat = stack(&c.s.gravity);
        let g_e = DVector::from_column_slice(c.s.object_gravity.as_slice());
        let h = stack(&c.s.wrench);
        for alpha in [0.0, 0.3, 1.0] {
            // (4.5); α = 1 is (4.1)
            let law = KinetostaticFiltering::new(c.kp, c.kd, alpha).unwrap();
            let filter = &w_pinv * &w + &v * &v_pinv * alpha;
            let expected = j.transpose() * &filter * &j_inv_t * &kp * &q_err - &kd * stack(&c.s.qd)
                + &g_hat
                + j.transpose() * &w_pinv * &g_e;
            assert_close(&stack(&law.torque(&c.s, &c.q_d).unwrap()), &expected);
            // (4.26)
            let fl = InternalForceLoop::new(c.kf, c.h_d).unwrap();
            let law = law.with_force_loop(fl);
            let h_d = DVector::from_column_slice(c.h_d.as_slice());
            let kf = dyn_m(&c.kf);
            let expected = expected + j.transpose() * &v * (&h_d + &kf * (&h_d - &v_pinv * &h));
            assert_close(&stack(&law.torque(&c.s, &c.q_d).unwrap()), &expected);
        }
    }
}

#[test]
fn task_space_laws_equal_the_thesis_matrices() {
    let mut rng = Rng(8);
    for _ in 0..20 {
        let c = case(&mut rng);
        let w_pinv = dyn_m(&grasp_matrix_pinv(&c.grasp));
        let t = dyn_m(&task_matrix());
        let phi = dyn_m(&phi_matrix(&c.grasp));
        let phi_inv_t = phi.clone().try_inverse().unwrap().transpose();
        let u_inv_t = dyn_m(&u_inverse_transpose(&c.grasp));
        let j = blockdiag(&c.s.jacobian[0], &c.s.jacobian[1]);
        let j_t = &t * &j;
        let kp_t = blockdiag(&c.kp[0], &c.kp[1]);
        let kd_t = blockdiag(&c.kd[0], &c.kd[1]);
        let e_t = stack(&c.e_t);
        let v_t = &j_t * stack(&c.s.qd);
        let g_hat = stack(&c.s.gravity);
        let g_e = DVector::from_column_slice(c.s.object_gravity.as_slice());
        let h = stack(&c.s.wrench);
        let mut sigma_bar = DMatrix::zeros(12, 12);
        sigma_bar.view_mut((6, 6), (6, 6)).fill_with_identity();
        let sigma = DMatrix::identity(12, 12) - &sigma_bar;
        for alpha in [0.0, 0.3, 1.0] {
            let s_alpha = &sigma + &sigma_bar * alpha;
            let prop = j_t.transpose() * phi.transpose() * &s_alpha * &phi_inv_t * &kp_t * &e_t;
            // (5.20), task damping; α = 1 is (5.10)
            let law = TaskSpaceFiltering::new(c.kp, Damping::Task(c.kd), alpha).unwrap();
            let expected =
                &prop - j_t.transpose() * &kd_t * &v_t + &g_hat + j.transpose() * &w_pinv * &g_e;
            assert_close(&stack(&law.torque(&c.s, &c.e_t).unwrap()), &expected);
            // (5.38) joint damping
            let law_j = TaskSpaceFiltering::new(c.kp, Damping::Joint(c.kd), alpha).unwrap();
            let kd = blockdiag(&c.kd[0], &c.kd[1]);
            let expected_j = &prop - &kd * stack(&c.s.qd) + &g_hat + j.transpose() * &w_pinv * &g_e;
            assert_close(&stack(&law_j.torque(&c.s, &c.e_t).unwrap()), &expected_j);
            // (5.46): K_f = blockdiag(K_f,ext, K_f,int); the external block is filtered out.
            let mut kf = DMatrix::zeros(12, 12);
            kf.view_mut((0, 0), (6, 6))
                .copy_from(&(Matrix6::identity() * 123.0));
            kf.view_mut((6, 6), (6, 6)).copy_from(&c.kf);
            let mut h_od = DVector::zeros(12);
            h_od.rows_mut(0, 6).copy_from(&rng.v6(50.0));
            h_od.rows_mut(6, 6).copy_from(&c.h_d);
            let h_o = &u_inv_t * &h;
            let expected_f = &expected
                + j_t.transpose() * phi.transpose() * &sigma_bar * (&h_od + &kf * (&h_od - &h_o));
            let law_f = law.with_force_loop(InternalForceLoop::new(c.kf, c.h_d).unwrap());
            assert_close(&stack(&law_f.torque(&c.s, &c.e_t).unwrap()), &expected_f);
        }
    }
}

#[test]
fn planar_grasp_maps_are_the_restriction_of_the_spatial_ones() {
    // In a plane spanned by y and z (normal x), a planar wrench [f_px, f_py, μ] is the spatial
    // [0, f_px, f_py, μ, 0, 0]: rows/columns 1, 2, 3 of the spatial maps.
    let mut rng = Rng(9);
    let sel = [1usize, 2, 3];
    for _ in 0..20 {
        let (a, b) = (rng.v3(0.3), rng.v3(0.3));
        let (r1, r2) = (Vector2::new(a.y, a.z), Vector2::new(b.y, b.z));
        let spatial = GraspMaps::spatial(&Grasp::new(
            Vector3::new(0.0, r1.x, r1.y),
            Vector3::new(0.0, r2.x, r2.y),
        ));
        let planar = GraspMaps::planar(&r1, &r2);
        for i in 0..2 {
            let restricted = Matrix3::from_fn(|r, c| spatial.w[i][(sel[r], sel[c])]);
            assert!((restricted - planar.w[i]).amax() < 1e-15);
        }
        let h = [rng.v3(10.0), rng.v3(10.0)];
        let lift = |x: &Vector3<f64>| Vector6::new(0.0, x[0], x[1], x[2], 0.0, 0.0);
        let h6 = [lift(&h[0]), lift(&h[1])];
        let drop = |x: &Vector6<f64>| Vector3::new(x[1], x[2], x[3]);
        assert!((drop(&spatial.internal(&h6)) - planar.internal(&h)).amax() < 1e-12);
        assert!((drop(&spatial.external(&h6)) - planar.external(&h)).amax() < 1e-12);
        let f = planar.filter(0.4, &h);
        let f6 = spatial.filter(0.4, &h6);
        for i in 0..2 {
            assert!((drop(&f6[i]) - f[i]).amax() < 1e-12);
        }
    }
}

#[test]
fn grasp_maps_satisfy_the_identities_of_chapter_2() {
    let mut rng = Rng(10);
    for _ in 0..20 {
        let g = GraspMaps::spatial(&Grasp::new(rng.v3(0.3), rng.v3(0.3)));
        let (h_ext, h_int) = (rng.v6(10.0), rng.v6(10.0));
        let h = g.compose(&h_ext, &h_int);
        // W W† = I, V† V = I, W V = O, V† W† = O (2.20)–(2.21)
        assert!((g.external(&h) - h_ext).amax() < 1e-12);
        assert!((g.internal(&h) - h_int).amax() < 1e-12);
        let f0 = g.filter(0.0, &h);
        assert!(g.internal(&f0).amax() < 1e-12);
        assert!((g.external(&f0) - h_ext).amax() < 1e-12);
        let f1 = g.filter(1.0, &h);
        assert!((f1[0] - h[0]).amax() < 1e-12 && (f1[1] - h[1]).amax() < 1e-12);
    }
}
