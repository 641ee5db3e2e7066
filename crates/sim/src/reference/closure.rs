//! The rigid closure: `c(q) = [p2 − p1 − R1 p_r,0¹; R1 log(R1ᵀ R2 R_r,0ᵀ)] = 0` (its rate is
//! `[ṗ2 − ṗ1 − ω1 × d; ω2 − ω1]` whatever the rest orientation), its Jacobian
//! `A = G J`, `G = [[−I, S(d), I, O], [O, −I, O, I]]` with `d = R1 p_r,0¹`, and the KKT solve.
//!
//! In the planar experiments the arms move in one plane and half of the six closure equations
//! hold identically (their rows of `A` vanish): the multipliers are solved in the range of `A`
//! at the start (`selector`, from its SVD), the out-of-plane wrench being carried by the brakes.
//!
//! The KKT system `[[M, Aᵀ], [A, 0]] [q̈; λ] = [τ − b − τ_f; −Ȧ q̇]` is solved by its Schur
//! complement on the closure rows, each arm's `M = L Lᵀ` factored once per step (and reused by
//! the velocity projection): `Z = L⁻¹ Aᵀ`, `w = L⁻¹ (τ − b − τ_f)`, `(Zᵀ Z) λ = Zᵀ w + Ȧ q̇`,
//! `q̈ = L⁻ᵀ (w − Z λ)` (one forward solve per closure row, one backward solve per arm). The
//! blocks are 6 × 7 per arm: rows beyond the rank r and columns beyond an arm's joints are zero,
//! and the Schur complement is factored and solved on its leading r × r block.

use nalgebra::{DMatrix, Isometry3, Matrix6, Vector3, Vector6};

use super::arm::{Arm, Jacobian, JacobianT, JointVector, MAX_DOF};
use super::dense;
use crate::object::stack;

pub(crate) struct Closure {
    /// `X1⁻¹ X2` at rest.
    pub rest: Isometry3<f64>,
    /// Orthonormal rows spanning the range of `A` (the first `rank` rows; the others zero);
    /// `None` at full rank (the spatial cell): every row as it is (`λ = Sᵀ λ_r` is the same for
    /// any orthonormal `S`, and the identity costs no products).
    selector: Option<Matrix6<f64>>,
    rank: usize,
}

/// The closure Jacobian's blocks `S G_1 J_1` and `S G_2 J_2 = S J_2` at `x1` (rows beyond the
/// rank and columns beyond each arm's `n` are zero).
fn blocks(
    selector: Option<&Matrix6<f64>>,
    x1: &Isometry3<f64>,
    rest: &Isometry3<f64>,
    j1: &Jacobian,
    j2: &Jacobian,
) -> [Jacobian; 2] {
    let d = x1.rotation * rest.translation.vector;
    let mut g1j1 = Jacobian::zeros();
    for c in 0..j1.ncols() {
        let v = j1.fixed_view::<3, 1>(0, c).into_owned();
        let w = j1.fixed_view::<3, 1>(3, c).into_owned();
        g1j1.fixed_view_mut::<3, 1>(0, c)
            .copy_from(&(-v + d.cross(&w)));
        g1j1.fixed_view_mut::<3, 1>(3, c).copy_from(&-w);
    }
    match selector {
        None => [g1j1, *j2],
        Some(s) => [s * g1j1, s * j2],
    }
}

/// `Z_k = L_k⁻¹ A_kᵀ` of both arms (a column per closure row; the first `rank` are non-zero).
fn forward_columns(arms: &[&mut Arm; 2], a: &[Jacobian; 2], rank: usize) -> [JacobianT; 2] {
    let mut z = [a[0].transpose(), a[1].transpose()];
    for (arm, zk) in arms.iter().zip(z.iter_mut()) {
        for r in 0..rank {
            arm.forward(&mut zk.as_mut_slice()[r * MAX_DOF..(r + 1) * MAX_DOF]);
        }
    }
    z
}

/// `b ← S⁻¹ b` on the leading `rank` block of a Schur complement (factored in place); false
/// when it is not positive definite.
fn solve_rank(schur: &mut Matrix6<f64>, rank: usize, b: &mut Vector6<f64>) -> bool {
    if !dense::cholesky(schur, rank) {
        return false;
    }
    dense::solve(schur, rank, b.as_mut_slice());
    true
}

impl Closure {
    pub fn new(arms: [&Arm; 2]) -> Self {
        let (x1, x2) = (arms[0].x, arms[1].x);
        let rest = x1.inverse() * x2;
        let (n1, n2) = (arms[0].n, arms[1].n);
        let [a1, a2] = blocks(None, &x1, &rest, &arms[0].jac, &arms[1].jac);
        let mut a = DMatrix::zeros(6, n1 + n2);
        a.columns_mut(0, n1).copy_from(&a1.columns(0, n1));
        a.columns_mut(n1, n2).copy_from(&a2.columns(0, n2));
        let svd = a.svd(true, false);
        let u = svd.u.expect("requested");
        let tol = 1e-9 * svd.singular_values.max();
        let rows: Vec<usize> = (0..svd.singular_values.len())
            .filter(|&k| svd.singular_values[k] > tol)
            .collect();
        let selector = (rows.len() < 6).then(|| {
            let mut s = Matrix6::zeros();
            for (r, &k) in rows.iter().enumerate() {
                s.row_mut(r).copy_from(&u.column(k).transpose());
            }
            s
        });
        Self {
            rest,
            selector,
            rank: rows.len(),
        }
    }

    /// `S v`: the closure rows in the range's basis.
    fn select(&self, v: &Vector6<f64>) -> Vector6<f64> {
        match &self.selector {
            None => *v,
            Some(s) => s * v,
        }
    }

    /// Closure error in W: `[p2 − p1 − R1 p_r,0¹; R1 log(R1ᵀ R2 R_r,0ᵀ)]`.
    pub fn residual(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Vector6<f64> {
        let p = x2.translation.vector
            - x1.translation.vector
            - x1.rotation * self.rest.translation.vector;
        let o = x1.rotation
            * (x1.rotation.inverse() * x2.rotation * self.rest.rotation.inverse()).scaled_axis();
        stack(&p, &o)
    }

    /// `S G J` of both arms at their current kinematics.
    fn jacobian(&self, arms: &[&mut Arm; 2]) -> [Jacobian; 2] {
        blocks(
            self.selector.as_ref(),
            &arms[0].x,
            &self.rest,
            &arms[0].jac,
            &arms[1].jac,
        )
    }

    /// `Ȧ q̇`: the closure's acceleration at `q̈ = 0`, from the arms' drift accelerations.
    fn velocity_product(&self, arms: &[&mut Arm; 2]) -> Vector6<f64> {
        let (b1, b2) = (arms[0].drift, arms[1].drift);
        let d = arms[0].x.rotation * self.rest.translation.vector;
        let w1: Vector3<f64> = arms[0].twist().fixed_rows::<3>(3).into_owned();
        let (a1, a2) = (
            b1.fixed_rows::<3>(0).into_owned(),
            b2.fixed_rows::<3>(0).into_owned(),
        );
        let (al1, al2) = (
            b1.fixed_rows::<3>(3).into_owned(),
            b2.fixed_rows::<3>(3).into_owned(),
        );
        stack(
            &(a2 - a1 - al1.cross(&d) - w1.cross(&w1.cross(&d))),
            &(al2 - al1),
        )
    }

    /// Joint accelerations of both arms and the multipliers `λ` (the wrench end effector 2
    /// exerts on the object, W), from the KKT system, with the arms' terms of this step.
    pub fn accelerations(&self, arms: [&mut Arm; 2]) -> ([JointVector; 2], Vector6<f64>) {
        let r = self.rank;
        let a = self.jacobian(&arms);
        let z = forward_columns(&arms, &a, r);
        let mut w = [arms[0].rhs, arms[1].rhs];
        for (arm, wk) in arms.iter().zip(w.iter_mut()) {
            arm.forward(&mut wk.as_mut_slice()[..arm.n]);
        }
        let mut schur = z[0].tr_mul(&z[0]) + z[1].tr_mul(&z[1]);
        let mut lambda_r =
            z[0].tr_mul(&w[0]) + z[1].tr_mul(&w[1]) + self.select(&self.velocity_product(&arms));
        if !solve_rank(&mut schur, r, &mut lambda_r) {
            lambda_r = Vector6::repeat(f64::NAN);
        }
        let mut qdd = [w[0] - z[0] * lambda_r, w[1] - z[1] * lambda_r];
        for (arm, v) in arms.iter().zip(qdd.iter_mut()) {
            arm.backward(v);
        }
        let lambda = match &self.selector {
            None => lambda_r,
            Some(s) => s.tr_mul(&lambda_r),
        };
        (qdd, lambda)
    }

    /// `h = Gᵀ λ`: the wrenches both end effectors exert on the object (W).
    pub fn wrenches(&self, lambda: &Vector6<f64>, x1: &Isometry3<f64>) -> [Vector6<f64>; 2] {
        let f = lambda.fixed_rows::<3>(0).into_owned();
        let m = lambda.fixed_rows::<3>(3).into_owned();
        let d = x1.rotation * self.rest.translation.vector;
        [stack(&-f, &(-d.cross(&f) - m)), *lambda]
    }

    /// Moves positions back onto `c(q) = 0` (Newton, least-norm steps) and velocities onto
    /// `A q̇ = 0`, weighted by the mass matrices of the step (so no kinetic energy is added).
    /// Leaves both arms' kinematics current at the projected positions.
    pub fn project(&self, mut arms: [&mut Arm; 2]) {
        let r = self.rank;
        for iteration in 0..=4 {
            let (x1, x2) = (arms[0].pose(), arms[1].pose());
            let mut e = self.select(&self.residual(&x1, &x2));
            arms[0].jacobian();
            arms[1].jacobian();
            if e.amax() < 1e-13 || iteration == 4 {
                break;
            }
            let a = self.jacobian(&arms);
            let mut aat = a[0] * a[0].transpose() + a[1] * a[1].transpose();
            if !solve_rank(&mut aat, r, &mut e) {
                return;
            }
            for (arm, ak) in arms.iter_mut().zip(&a) {
                arm.q -= ak.tr_mul(&e);
                arm.moved();
            }
        }
        let a = self.jacobian(&arms);
        let z = forward_columns(&arms, &a, r);
        let mut schur = z[0].tr_mul(&z[0]) + z[1].tr_mul(&z[1]);
        let mut correction = a[0] * arms[0].qd + a[1] * arms[1].qd;
        if !solve_rank(&mut schur, r, &mut correction) {
            return;
        }
        for (arm, zk) in arms.iter_mut().zip(&z) {
            let mut v = zk * correction;
            arm.backward(&mut v);
            // Velocities only: the placements and kinematics of q stay current.
            arm.qd -= v;
        }
    }
}
