//! The rigid closure: `c(q) = [p2 − p1 − R1 p_r,0¹; R1 log(R1ᵀ R2 R_r,0ᵀ)] = 0` (its rate is
//! `[ṗ2 − ṗ1 − ω1 × d; ω2 − ω1]` whatever the rest orientation), its Jacobian
//! `A = G J`, `G = [[−I, S(d), I, O], [O, −I, O, I]]` with `d = R1 p_r,0¹`, and the KKT solve.
//!
//! In the planar experiments the arms move in one plane and half of the six closure equations
//! hold identically (their rows of `A` vanish): the multipliers are solved in the range of `A`
//! at the start (`selector`, from its SVD), the out-of-plane wrench being carried by the brakes.

use nalgebra::{Cholesky, DMatrix, DVector, Isometry3, Vector3, Vector6};

use super::Arm;
use crate::object::stack;

pub(crate) struct Closure {
    /// `X1⁻¹ X2` at rest.
    pub rest: Isometry3<f64>,
    /// Rows spanning the range of `A` (r × 6, orthonormal).
    selector: DMatrix<f64>,
}

fn gj(
    x1: &Isometry3<f64>,
    rest: &Isometry3<f64>,
    j1: &nalgebra::Matrix6xX<f64>,
    j2: &nalgebra::Matrix6xX<f64>,
) -> DMatrix<f64> {
    let (n1, n2) = (j1.ncols(), j2.ncols());
    let d = x1.rotation * rest.translation.vector;
    let mut a = DMatrix::zeros(6, n1 + n2);
    for c in 0..n1 {
        let v = j1.fixed_view::<3, 1>(0, c).into_owned();
        let w = j1.fixed_view::<3, 1>(3, c).into_owned();
        a.fixed_view_mut::<3, 1>(0, c)
            .copy_from(&(-v + d.cross(&w)));
        a.fixed_view_mut::<3, 1>(3, c).copy_from(&-w);
    }
    for c in 0..n2 {
        a.fixed_view_mut::<3, 1>(0, n1 + c)
            .copy_from(&j2.fixed_view::<3, 1>(0, c));
        a.fixed_view_mut::<3, 1>(3, n1 + c)
            .copy_from(&j2.fixed_view::<3, 1>(3, c));
    }
    a
}

impl Closure {
    pub fn new(
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        j1: &nalgebra::Matrix6xX<f64>,
        j2: &nalgebra::Matrix6xX<f64>,
    ) -> Self {
        let rest = x1.inverse() * x2;
        let a = gj(x1, &rest, j1, j2);
        let svd = a.clone().svd(true, false);
        let u = svd.u.expect("requested");
        let tol = 1e-9 * svd.singular_values.max();
        let rows: Vec<usize> = (0..svd.singular_values.len())
            .filter(|&k| svd.singular_values[k] > tol)
            .collect();
        let mut selector = DMatrix::zeros(rows.len(), 6);
        for (r, &k) in rows.iter().enumerate() {
            selector.row_mut(r).copy_from(&u.column(k).transpose());
        }
        Self { rest, selector }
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

    /// `Ȧ q̇`: the closure's acceleration at `q̈ = 0`.
    fn velocity_product(&self, arms: &mut [&mut Arm; 2], x1: &Isometry3<f64>) -> Vector6<f64> {
        let zero1 = vec![0.0; arms[0].kin.model.dof()];
        let zero2 = vec![0.0; arms[1].kin.model.dof()];
        let (e1, e2) = (arms[0].kin.ee, arms[1].kin.ee);
        let b1 = arms[0].acceleration(&zero1, e1);
        let b2 = arms[1].acceleration(&zero2, e2);
        let d = x1.rotation * self.rest.translation.vector;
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
    /// exerts on the object, W), from the KKT system. Uses each arm's `mass` and `rhs`.
    pub fn accelerations(
        &mut self,
        mut arms: [&mut Arm; 2],
        x: &[Isometry3<f64>; 2],
    ) -> ([DVector<f64>; 2], Vector6<f64>) {
        let n1 = arms[0].kin.model.dof();
        let a = &self.selector * gj(&x[0], &self.rest, &arms[0].kin.jac, &arms[1].kin.jac);
        let c = &self.selector * self.velocity_product(&mut arms, &x[0]);
        let (m1, m2) = match (
            Cholesky::new(arms[0].mass.clone()),
            Cholesky::new(arms[1].mass.clone()),
        ) {
            (Some(a), Some(b)) => (a, b),
            _ => {
                return (
                    [0, 1].map(|k| DVector::from_element(arms[k].kin.model.dof(), f64::NAN)),
                    Vector6::repeat(f64::NAN),
                );
            }
        };
        let solve = |x: &DMatrix<f64>| -> DMatrix<f64> {
            let (top, bottom) = (
                x.rows(0, n1).into_owned(),
                x.rows(n1, x.nrows() - n1).into_owned(),
            );
            let mut out = DMatrix::zeros(x.nrows(), x.ncols());
            out.rows_mut(0, n1).copy_from(&m1.solve(&top));
            out.rows_mut(n1, x.nrows() - n1)
                .copy_from(&m2.solve(&bottom));
            out
        };
        let mut rhs = DMatrix::zeros(n1 + arms[1].kin.model.dof(), 1);
        rhs.rows_mut(0, n1).copy_from(&arms[0].rhs);
        rhs.rows_mut(n1, arms[1].kin.model.dof())
            .copy_from(&arms[1].rhs);
        let free = solve(&rhs);
        let y = solve(&a.transpose());
        let s = &a * &y;
        let lambda_r = match Cholesky::new(s) {
            Some(ch) => {
                ch.solve(&(&a * &free + DMatrix::from_column_slice(c.len(), 1, c.as_slice())))
            }
            None => DMatrix::from_element(a.nrows(), 1, f64::NAN),
        };
        let qdd = free - y * &lambda_r;
        let lambda = self.selector.transpose() * lambda_r;
        let split = [
            DVector::from_column_slice(&qdd.as_slice()[..n1]),
            DVector::from_column_slice(&qdd.as_slice()[n1..]),
        ];
        (split, Vector6::from_column_slice(lambda.as_slice()))
    }

    /// `h = Gᵀ λ`: the wrenches both end effectors exert on the object (W).
    pub fn wrenches(&self, lambda: &Vector6<f64>, x: &[Isometry3<f64>; 2]) -> [Vector6<f64>; 2] {
        let f = lambda.fixed_rows::<3>(0).into_owned();
        let m = lambda.fixed_rows::<3>(3).into_owned();
        let d = x[0].rotation * self.rest.translation.vector;
        [stack(&-f, &(-d.cross(&f) - m)), *lambda]
    }

    /// Moves positions back onto `c(q) = 0` (Newton, least-norm steps) and velocities onto
    /// `A q̇ = 0`, weighted by the mass matrices of the step (so no kinetic energy is added).
    pub fn project(&mut self, arms: [&mut Arm; 2]) {
        let n1 = arms[0].kin.model.dof();
        let mut a;
        let mut iterations = 0;
        loop {
            let x = [arms[0].kinematics(), arms[1].kinematics()];
            a = &self.selector * gj(&x[0], &self.rest, &arms[0].kin.jac, &arms[1].kin.jac);
            let e = &self.selector * self.residual(&x[0], &x[1]);
            if e.amax() < 1e-13 || iterations == 4 {
                break;
            }
            let Some(ch) = Cholesky::new(&a * a.transpose()) else {
                return;
            };
            let dq = a.transpose() * ch.solve(&e);
            arms[0].q -= dq.rows(0, n1);
            arms[1].q -= dq.rows(n1, dq.nrows() - n1);
            iterations += 1;
        }
        let mut qd = DVector::zeros(a.ncols());
        qd.rows_mut(0, n1).copy_from(&arms[0].qd);
        qd.rows_mut(n1, a.ncols() - n1).copy_from(&arms[1].qd);
        let (Some(m1), Some(m2)) = (
            Cholesky::new(arms[0].mass.clone()),
            Cholesky::new(arms[1].mass.clone()),
        ) else {
            return;
        };
        let at = a.transpose();
        let mut y = DMatrix::zeros(at.nrows(), at.ncols());
        y.rows_mut(0, n1)
            .copy_from(&m1.solve(&at.rows(0, n1).into_owned()));
        y.rows_mut(n1, at.nrows() - n1)
            .copy_from(&m2.solve(&at.rows(n1, at.nrows() - n1).into_owned()));
        let Some(ch) = Cholesky::new(&a * &y) else {
            return;
        };
        let correction = &y * ch.solve(&(&a * &qd));
        qd -= correction;
        arms[0].qd.copy_from(&qd.rows(0, n1));
        arms[1].qd.copy_from(&qd.rows(n1, qd.nrows() - n1));
    }
}
