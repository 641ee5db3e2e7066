//! The internal-force set point of general pads: a small second-order-cone program.
//!
//! Unknowns: the internal force `g_i` at each pad's centre (3 per pad). Each pad's force is its
//! share of `W† h_ext` (2.14) plus `g_i`, and the end-effector wrenches are
//! `h = W† h_ext + V h_int` (2.13) with `h_int` the excesses `[g_i; (c_i − C) × g_i]`
//! ([`FrictionGrasp::pad_force_excess`]):
//!
//! `min Σ ‖g_i‖²`  s.t.  `Σ g_i = 0`, `Σ (c_i − C) × g_i = 0`,
//! `‖f_t,i‖ ≤ μ_eff,i f_n,i` (a true second-order cone, not a pyramid), `f_n,i ≥ f_floor`.
//!
//! Why these choices:
//! * the squeeze acts **through the pad centres** (the two equalities make it internal): it
//!   loads no pad with a moment about its centre, so it spends none of a patch's moment
//!   capacity, which is not checked here ([`super::PadContact`]). For two pads it is a squeeze
//!   along the line of their centres, the closed form's (`parallel`); for three, the
//!   classic 3-dimensional internal forces of three contacts.
//! * the objective is the squared norm of the internal force rather than the sum of normal
//!   forces: strictly convex, so the set point is unique and moves continuously with the load
//!   (a linear objective can have a whole face of optima and jump between them tick to tick);
//!   it also charges tangential internal forces, which a sum of normals lets grow for free. For
//!   two parallel pads it is `2 f_n²`, minimal at the closed form's `f_n,min`.
//!
//! Solved by `clarabel` (an interior-point solver; not written here) with the gap and
//! feasibility tolerances [`SOLVER_TOLERANCE`].

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};
use nalgebra::{Vector3, Vector6};

use super::contact::FrictionGrasp;
use super::error::FrictionGraspError;
use super::spec::SetPointSpec;
use crate::grasp::Arms;

/// `clarabel`'s absolute and relative gap and feasibility tolerances here (its defaults are
/// 1e-8): the cones hold to about this, relative to the forces.
pub const SOLVER_TOLERANCE: f64 = 1e-10;

/// The set point of [`FrictionGrasp::cone_set_point`].
#[derive(Debug, Clone, PartialEq)]
pub struct ConeSetPoint<const K: usize> {
    /// The internal force `g_i` at each pad's centre (W, N), pad order.
    pub pad_forces: Vec<Vector3<f64>>,
    /// The set point as each arm's excess (`h_int,d`: entries 2 … K, [`crate::GraspMaps::excess`]).
    pub excess: Arms<6, K>,
    /// `h = W† h_ext + V h_int,d`, the end-effector wrenches it makes.
    pub wrenches: Arms<6, K>,
    /// `Σ ‖g_i‖²` (N²).
    pub objective: f64,
    /// The solver's iterations.
    pub iterations: u32,
}

impl ConeSetPoint<2> {
    /// The set point as the two-arm internal wrench `h_int,d` of (4.25).
    pub fn internal(&self) -> Vector6<f64> {
        self.excess[1]
    }
}

/// Two unit vectors completing `n` to an orthonormal basis.
fn tangent_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let axis = n.iamin();
    let u = n.cross(&Vector3::ith(axis, 1.0)).normalize();
    (u, n.cross(&u))
}

impl<const K: usize> FrictionGrasp<K> {
    /// The least internal force that keeps every pad inside its reduced cone under the load
    /// `h_ext` at `C` (module doc); [`FrictionGraspError::ConesInfeasible`] when none does.
    pub fn cone_set_point(
        &self,
        h_ext: &Vector6<f64>,
        spec: &SetPointSpec,
    ) -> Result<ConeSetPoint<K>, FrictionGraspError> {
        spec.validate(h_ext)?;
        let pads = self.pads();
        if pads.len() < 2 {
            return Err(FrictionGraspError::TooFewPads { pads: pads.len() });
        }
        let share = self.maps().share_external(h_ext);
        let n_var = 3 * pads.len();
        let floors = if spec.min_normal_force > 0.0 {
            pads.len()
        } else {
            0
        };
        let rows = 6 + floors + 3 * pads.len();
        let mut a = vec![vec![0.0; n_var]; rows];
        let mut b = vec![0.0; rows];
        for (i, pad) in pads.iter().enumerate() {
            let col = 3 * i;
            // Σ g_i = 0, Σ (c_i − C) × g_i = 0: S(c_i − C) in the moment rows.
            let r = pad.centre - self.centre();
            let s = r.cross_matrix();
            for j in 0..3 {
                a[j][col + j] = 1.0;
                for c in 0..3 {
                    a[3 + j][col + c] = s[(j, c)];
                }
            }
            let n = pad.normal.into_inner();
            let sigma = share[pad.arm].fixed_rows::<3>(0).into_owned();
            if floors > 0 {
                // f_n − f_floor = n·(σ + g) − f_floor ≥ 0.
                let row = 6 + i;
                for c in 0..3 {
                    a[row][col + c] = -n[c];
                }
                b[row] = n.dot(&sigma) - spec.min_normal_force;
            }
            // (μ_eff f_n, u·f, v·f) in the second-order cone, f = σ + g.
            let mu = spec.effective_mu(pad);
            let (u, v) = tangent_basis(&n);
            let row = 6 + floors + 3 * i;
            for (k, dir) in [n * mu, u, v].iter().enumerate() {
                for c in 0..3 {
                    a[row + k][col + c] = -dir[c];
                }
                b[row + k] = dir.dot(&sigma);
            }
        }
        let mut cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(6)];
        if floors > 0 {
            cones.push(NonnegativeConeT(floors));
        }
        cones.extend((0..pads.len()).map(|_| SecondOrderConeT(3)));
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: SOLVER_TOLERANCE,
            tol_gap_rel: SOLVER_TOLERANCE,
            tol_feas: SOLVER_TOLERANCE,
            ..DefaultSettings::default()
        };
        let p = CscMatrix::identity(n_var);
        let q = vec![0.0; n_var];
        let a = CscMatrix::from(&a);
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|_| {
            FrictionGraspError::Solver {
                status: SolverStatus::NumericalError,
            }
        })?;
        solver.solve();
        let status = solver.solution.status;
        match status {
            SolverStatus::Solved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(FrictionGraspError::ConesInfeasible);
            }
            _ => return Err(FrictionGraspError::Solver { status }),
        }
        let x = &solver.solution.x;
        let pad_forces: Vec<Vector3<f64>> = (0..pads.len())
            .map(|i| Vector3::from_column_slice(&x[3 * i..3 * i + 3]))
            .collect();
        let excess = self.pad_force_excess(&pad_forces);
        let spread = self.maps().spread_excess(&excess);
        Ok(ConeSetPoint {
            objective: pad_forces.iter().map(|g| g.norm_squared()).sum(),
            wrenches: std::array::from_fn(|k| share[k] + spread[k]),
            pad_forces,
            excess,
            iterations: solver.solution.iterations,
        })
    }
}
