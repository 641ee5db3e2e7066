//! The rigid closures of N ≥ 2 arms: arm k (k = 2 … N) closed to arm 1 at their rest relative
//! pose, `c_k(q) = [p_k − p_1 − R_1 p_k,0¹; R_1 log(R_1ᵀ R_k R_k,0ᵀ)] = 0` (its rate is
//! `[ṗ_k − ṗ_1 − ω_1 × d_k; ω_k − ω_1]` whatever the rest orientation), 6(N − 1) rows. Closure k's
//! Jacobian has two blocks, `G_1 J_1` on arm 1's joints and `J_k` on arm k's,
//! `G_1 = [[−I, S(d_k)], [O, −I]]`, `d_k = R_1 p_k,0¹`; for two arms this is the one closure
//! `Vᵀ J q̇ = 0` of (2.58).
//!
//! In the planar experiments the arms move in one plane and half of each closure's six
//! equations hold identically (their rows of `A` vanish): each closure's multipliers are solved
//! in the range of its rows at the start (`selector`, from their SVD), the out-of-plane wrench
//! being carried by the brakes.
//!
//! The KKT system `[[M, Aᵀ], [A, 0]] [q̈; λ] = [τ − b − τ_f; −Ȧ q̇]` is solved by its Schur
//! complement on the closure rows, each arm's `M = L Lᵀ` factored once per step (and reused by
//! the velocity projection): `Z = L⁻¹ Aᵀ`, `w = L⁻¹ (τ − b − τ_f)`, `(Zᵀ Z) λ = Zᵀ w + Ȧ q̇`,
//! `q̈ = L⁻ᵀ (w − Z λ)` (one forward solve per closure row, one backward solve per arm). Every
//! closure shares arm 1, so the Schur complement couples closures k and l through arm 1 only:
//! its block (k, l) is `Z_k,1ᵀ Z_l,1`, plus `Z_k,kᵀ Z_k,k` on the diagonal. The blocks are
//! 6 × 7 per arm: rows beyond a closure's rank r_k and columns beyond an arm's joints are zero;
//! the Schur complement is packed (closure k's leading r_k rows at its offset) into a matrix of
//! Σ r_k rows allocated once, and factored there. Two arms factor the leading r × r block of
//! their one 6 × 6 complement in place: the packed numbers, operation for operation.
//!
//! `λ_k` (W, after the selector) is the wrench end effector k exerts on the object, moment about
//! its origin; end effector 1 exerts `−Σ_k [f_k; μ_k + d_k × f_k]`, so the grasp wrenches balance
//! (`W h = 0`): `h` is purely internal.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6, Vector3, Vector6};

use super::arm::{Arm, Jacobian, JacobianT, JointVector, MAX_DOF};
use super::dense;
use crate::object::{closure_residual, stack, worst};

/// Closure of arm `arm` (index ≥ 1) to arm 1 (index 0).
struct Link {
    arm: usize,
    /// `X_1⁻¹ X_k` at rest.
    rest: Isometry3<f64>,
    /// Orthonormal rows spanning the range of the closure's rows of `A` (the first `rank`
    /// rows; the others zero); `None` at full rank (the spatial cell): every row as it is
    /// (`λ = Sᵀ λ_r` is the same for any orthonormal `S`, and the identity costs no products).
    selector: Option<Matrix6<f64>>,
    rank: usize,
    /// First row of its multipliers in the packed Schur complement.
    offset: usize,
}

impl Link {
    /// `S v`: the closure rows in the range's basis.
    fn select(&self, v: &Vector6<f64>) -> Vector6<f64> {
        match &self.selector {
            None => *v,
            Some(s) => s * v,
        }
    }

    /// Closure error in W: `[p_k − p_1 − R_1 p_k,0¹; R_1 log(R_1ᵀ R_k R_k,0ᵀ)]`.
    fn residual(&self, x1: &Isometry3<f64>, xk: &Isometry3<f64>) -> Vector6<f64> {
        let p = xk.translation.vector
            - x1.translation.vector
            - x1.rotation * self.rest.translation.vector;
        let o = x1.rotation
            * (x1.rotation.inverse() * xk.rotation * self.rest.rotation.inverse()).scaled_axis();
        stack(&p, &o)
    }

    /// `S G_1 J_1` and `S J_k` at the arms' current kinematics.
    fn jacobian(&self, arms: &[Arm]) -> [Jacobian; 2] {
        blocks(
            self.selector.as_ref(),
            &arms[0].x,
            &self.rest,
            &arms[0].jac,
            &arms[self.arm].jac,
        )
    }

    /// `Ȧ_k q̇`: the closure's acceleration at `q̈ = 0`, from the arms' drift accelerations.
    fn velocity_product(&self, arms: &[Arm]) -> Vector6<f64> {
        let (b1, b2) = (arms[0].drift, arms[self.arm].drift);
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
}

/// The closure Jacobian's blocks `S G_1 J_1` and `S J_k` at `x1` (rows beyond the rank and
/// columns beyond each arm's `n` are zero).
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

/// `Z = L⁻¹ Aᵀ` of a closure's two arms (a column per closure row; the first `rank` are
/// non-zero).
fn forward_columns(arms: [&Arm; 2], a: &[Jacobian; 2], rank: usize) -> [JacobianT; 2] {
    let mut z = [a[0].transpose(), a[1].transpose()];
    for (arm, zk) in arms.iter().zip(z.iter_mut()) {
        for r in 0..rank {
            arm.forward(&mut zk.as_mut_slice()[r * MAX_DOF..(r + 1) * MAX_DOF]);
        }
    }
    z
}

pub(crate) struct Closure {
    links: Vec<Link>,
    /// Scratch, sized at construction so that a step allocates nothing: per closure its
    /// Jacobian blocks, `Z` blocks and right-hand side / multipliers in the range's basis; the
    /// packed Schur complement and right-hand side (`Σ r_k` rows); per arm `w`, then `q̈`.
    a: Vec<[Jacobian; 2]>,
    z: Vec<[JacobianT; 2]>,
    lambda_r: Vec<Vector6<f64>>,
    schur: DMatrix<f64>,
    packed: DVector<f64>,
    /// The Schur complement of one closure (two arms), unpacked: its leading `rank × rank`
    /// block is the packed matrix, factored and solved in place with the same operations and
    /// without the copies (fixed-size indexing).
    single: Matrix6<f64>,
    qdd: Vec<JointVector>,
}

impl Closure {
    /// The closures of arms 2 … N to arm 1 at the arms' current (rest) poses.
    pub fn new(arms: &[Arm]) -> Self {
        let mut offset = 0;
        let links: Vec<Link> = (1..arms.len())
            .map(|k| {
                let (x1, x2) = (arms[0].x, arms[k].x);
                let rest = x1.inverse() * x2;
                let (n1, n2) = (arms[0].n, arms[k].n);
                let [a1, a2] = blocks(None, &x1, &rest, &arms[0].jac, &arms[k].jac);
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
                let link = Link {
                    arm: k,
                    rest,
                    selector,
                    rank: rows.len(),
                    offset,
                };
                offset += link.rank;
                link
            })
            .collect();
        let m = links.len();
        // Two arms factor their one complement in `single`.
        let offset = if m > 1 { offset } else { 0 };
        Self {
            links,
            a: vec![[Jacobian::zeros(); 2]; m],
            z: vec![[JacobianT::zeros(); 2]; m],
            lambda_r: vec![Vector6::zeros(); m],
            schur: DMatrix::zeros(offset, offset),
            packed: DVector::zeros(offset),
            single: Matrix6::zeros(),
            qdd: vec![JointVector::zeros(); arms.len()],
        }
    }

    /// The largest closure error `(m, rad)` over the closures (NaN when one is).
    pub fn residual_norms(&self, arms: &[Arm]) -> (f64, f64) {
        let mut r = (0.0, 0.0);
        for (l, link) in self.links.iter().enumerate() {
            let e = closure_residual(&link.rest, &arms[0].x, &arms[link.arm].x);
            r = if l == 0 {
                e
            } else {
                (worst(r.0, e.0), worst(r.1, e.1))
            };
        }
        r
    }

    /// `Z` of every closure from `self.a`.
    fn forward_all(&mut self, arms: &[Arm]) {
        for (l, link) in self.links.iter().enumerate() {
            self.z[l] = forward_columns([&arms[0], &arms[link.arm]], &self.a[l], link.rank);
        }
    }

    /// Packs `Σ Zᵀ Z` (the closures' Schur complement, lower blocks) from `self.z`.
    fn pack_schur(&mut self) {
        if let [_] = self.links[..] {
            let z = &self.z[0];
            self.single = z[0].tr_mul(&z[0]) + z[1].tr_mul(&z[1]);
            return;
        }
        for (l, link) in self.links.iter().enumerate() {
            let z = &self.z[l];
            let diagonal = z[0].tr_mul(&z[0]) + z[1].tr_mul(&z[1]);
            copy_block(&mut self.schur, link, link, &diagonal);
            for (m, other) in self.links[..l].iter().enumerate() {
                copy_block(&mut self.schur, link, other, &z[0].tr_mul(&self.z[m][0]));
            }
        }
    }

    /// `Σ A Aᵀ` of the position projection, packed like the Schur complement, from `self.a`.
    fn pack_gram(&mut self) {
        if let [_] = self.links[..] {
            let a = &self.a[0];
            self.single = a[0] * a[0].transpose() + a[1] * a[1].transpose();
            return;
        }
        for (l, link) in self.links.iter().enumerate() {
            let a = &self.a[l];
            let diagonal = a[0] * a[0].transpose() + a[1] * a[1].transpose();
            copy_block(&mut self.schur, link, link, &diagonal);
            for (m, other) in self.links[..l].iter().enumerate() {
                copy_block(
                    &mut self.schur,
                    link,
                    other,
                    &(a[0] * self.a[m][0].transpose()),
                );
            }
        }
    }

    /// `self.lambda_r ← S⁻¹ self.lambda_r` with the packed matrix `self.schur` (factored in
    /// place), on each closure's leading `rank` entries (the others keep their values); false
    /// when it is not positive definite.
    fn solve_packed(&mut self) -> bool {
        if let [link] = &self.links[..] {
            if !dense::cholesky(&mut self.single, link.rank) {
                return false;
            }
            dense::solve(&self.single, link.rank, self.lambda_r[0].as_mut_slice());
            return true;
        }
        let rows = self.packed.len();
        if !dense::cholesky(&mut self.schur, rows) {
            return false;
        }
        for (link, b) in self.links.iter().zip(&self.lambda_r) {
            self.packed
                .rows_mut(link.offset, link.rank)
                .copy_from(&b.rows(0, link.rank));
        }
        dense::solve(&self.schur, rows, self.packed.as_mut_slice());
        for (link, b) in self.links.iter().zip(self.lambda_r.iter_mut()) {
            b.rows_mut(0, link.rank)
                .copy_from(&self.packed.rows(link.offset, link.rank));
        }
        true
    }

    /// Joint accelerations of every arm ([`Self::qdd`]) and the multipliers
    /// ([`Self::wrenches`]) from the KKT system, with the arms' terms of this step.
    pub fn accelerations(&mut self, arms: &[Arm]) {
        for (l, link) in self.links.iter().enumerate() {
            self.a[l] = link.jacobian(arms);
        }
        self.forward_all(arms);
        for (arm, wk) in arms.iter().zip(self.qdd.iter_mut()) {
            *wk = arm.rhs;
            arm.forward(&mut wk.as_mut_slice()[..arm.n]);
        }
        self.pack_schur();
        for (l, link) in self.links.iter().enumerate() {
            let z = &self.z[l];
            self.lambda_r[l] = z[0].tr_mul(&self.qdd[0])
                + z[1].tr_mul(&self.qdd[link.arm])
                + link.select(&link.velocity_product(arms));
        }
        if !self.solve_packed() {
            self.lambda_r.fill(Vector6::repeat(f64::NAN));
        }
        let w1 = self.qdd[0];
        for (l, link) in self.links.iter().enumerate() {
            let (z, lambda) = (&self.z[l], &self.lambda_r[l]);
            let wk = self.qdd[link.arm];
            self.qdd[link.arm] = wk - z[1] * lambda;
            if l == 0 {
                self.qdd[0] = w1 - z[0] * lambda;
            } else {
                self.qdd[0] -= z[0] * lambda;
            }
        }
        for (arm, v) in arms.iter().zip(self.qdd.iter_mut()) {
            arm.backward(v);
        }
    }

    /// The joint accelerations of the last [`Self::accelerations`], one per arm.
    pub fn qdd(&self) -> &[JointVector] {
        &self.qdd
    }

    /// `h = Aᵀ λ` in wrenches: the wrench each end effector exerts on the object (W, moment
    /// about its origin), from the multipliers of the last [`Self::accelerations`], with arm 1's
    /// pose `x1` of that step, into `h` (one per arm).
    pub fn wrenches(&self, x1: &Isometry3<f64>, h: &mut [Vector6<f64>]) {
        for (l, link) in self.links.iter().enumerate() {
            let lambda = match &link.selector {
                None => self.lambda_r[l],
                Some(s) => s.tr_mul(&self.lambda_r[l]),
            };
            let f = lambda.fixed_rows::<3>(0).into_owned();
            let m = lambda.fixed_rows::<3>(3).into_owned();
            let d = x1.rotation * link.rest.translation.vector;
            let on_1 = stack(&-f, &(-d.cross(&f) - m));
            if l == 0 {
                h[0] = on_1;
            } else {
                h[0] += on_1;
            }
            h[link.arm] = lambda;
        }
    }

    /// Moves positions back onto `c(q) = 0` (Newton, least-norm steps) and velocities onto
    /// `A q̇ = 0`, weighted by the mass matrices of the step (so no kinetic energy is added).
    /// Leaves every arm's kinematics current at the projected positions.
    pub fn project(&mut self, arms: &mut [Arm]) {
        for iteration in 0..=4 {
            for arm in arms.iter_mut() {
                arm.pose();
            }
            let mut worst = 0.0_f64;
            for (l, link) in self.links.iter().enumerate() {
                let e = link.select(&link.residual(&arms[0].x, &arms[link.arm].x));
                worst = if l == 0 {
                    e.amax()
                } else {
                    worst.max(e.amax())
                };
                self.lambda_r[l] = e;
            }
            for arm in arms.iter_mut() {
                arm.jacobian();
            }
            if worst < 1e-13 || iteration == 4 {
                break;
            }
            for (l, link) in self.links.iter().enumerate() {
                self.a[l] = link.jacobian(arms);
            }
            self.pack_gram();
            if !self.solve_packed() {
                return;
            }
            for (l, link) in self.links.iter().enumerate() {
                let (a, e) = (&self.a[l], &self.lambda_r[l]);
                arms[0].q -= a[0].tr_mul(e);
                arms[link.arm].q -= a[1].tr_mul(e);
            }
            for arm in arms.iter_mut() {
                arm.moved();
            }
        }
        for (l, link) in self.links.iter().enumerate() {
            self.a[l] = link.jacobian(arms);
        }
        self.forward_all(arms);
        self.pack_schur();
        for (l, link) in self.links.iter().enumerate() {
            let a = &self.a[l];
            self.lambda_r[l] = a[0] * arms[0].qd + a[1] * arms[link.arm].qd;
        }
        if !self.solve_packed() {
            return;
        }
        // Every correction from the velocities before any changes.
        for (l, link) in self.links.iter().enumerate() {
            let (z, c) = (&self.z[l], &self.lambda_r[l]);
            self.qdd[link.arm] = z[1] * c;
            if l == 0 {
                self.qdd[0] = z[0] * c;
            } else {
                self.qdd[0] += z[0] * c;
            }
        }
        for (arm, v) in arms.iter_mut().zip(self.qdd.iter_mut()) {
            arm.backward(v);
            // Velocities only: the placements and kinematics of q stay current.
            arm.qd -= *v;
        }
    }
}

/// Copies the leading `rank × rank` of closure `row`'s block against closure `col` into the
/// packed matrix.
fn copy_block(packed: &mut DMatrix<f64>, row: &Link, col: &Link, block: &Matrix6<f64>) {
    packed
        .view_mut((row.offset, col.offset), (row.rank, col.rank))
        .copy_from(&block.view((0, 0), (row.rank, col.rank)));
}
