//! The classic load-distribution baselines of `K` cooperating arms, beside kinetostatic
//! filtering: an object-level stiffness on the absolute pose makes the wrench the object needs,
//! `g_d = K_p,a e_a + ĝ_e` (W, at `C`), and a distribution gives each arm its part of it,
//!
//! `τ_i = J_iᵀ h_i + ĝ_i(q_i) − K_d,i q̇_i`,   `W h = g_d`.
//!
//! * [`Distribution::NonSqueezing`] — Walker, Freeman & Marcus (IJRR 1991): `h = W† g_d`,
//!   each arm an equal share moved to its end effector, no internal wrench (every arm's excess
//!   `W_i h_i − g_d / K` is zero). The capacity weights of the baseline are equal: the cells it
//!   runs on have identical arms (an unequal weighting needs the matching `V†` to be
//!   non-squeezing, which this one does not claim).
//! * [`Distribution::TorqueLimited`] — the distribution closest to `W† g_d` that keeps every
//!   joint within its torque limit: `min ‖h − W† g_d‖²` subject to `W h = g_d` and
//!   `|J_iᵀ h_i + ĝ_i − K_d,i q̇_i| ≤ τ_max,i` joint by joint, a QP of 6K unknowns solved each
//!   tick by `clarabel` (an interior-point solver; not written here). Where no distribution
//!   meets the limits the QP is infeasible and the law falls back to `W† g_d` (the plant then
//!   saturates; [`LoadDistribution::torque`] says so).
//!
//! Neither commands an internal wrench: the relative poses are left to the object (a
//! compliant one relaxes to its rest, a rigid one holds them), and the law reads no F/T sensor.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use nalgebra::{Matrix6, SVector, Vector6};

use crate::error::ControlError;
use crate::gains::check_positive_definite;
use crate::grasp::{Arms, BlockArms};
use crate::regulation::{RegulationInputs, map_to_joints};

/// How the object's wrench is shared among the arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Distribution {
    /// `W† g_d`: equal shares, no internal wrench.
    NonSqueezing,
    /// The least change of `W† g_d` that keeps every joint within its torque limit (a QP).
    TorqueLimited,
}

/// A load-distribution law on `K` arms of `N` joints (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadDistribution<const N: usize, const K: usize = 2> {
    /// `K_p,a`, the object-level stiffness on the absolute error `e_a` (W; N/m, N·m/rad).
    pub kp: Matrix6<f64>,
    /// `K_d,i`, joint damping per arm.
    pub kd: BlockArms<N, N, K>,
    pub distribution: Distribution,
}

/// What a tick of [`LoadDistribution::torque`] found beside the torques.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistributionReport {
    /// The torque-limited QP had no solution: the law used `W† g_d`.
    pub infeasible: bool,
}

impl<const N: usize, const K: usize> LoadDistribution<N, K> {
    /// The law; `kp` and every `kd` must be positive definite.
    pub fn on_arms(
        kp: Matrix6<f64>,
        kd: BlockArms<N, N, K>,
        distribution: Distribution,
    ) -> Result<Self, ControlError> {
        check_positive_definite("K_p,a (object)", &kp)?;
        for k in &kd {
            check_positive_definite("K_d", k)?;
        }
        Ok(Self {
            kp,
            kd,
            distribution,
        })
    }

    /// Joint torques at `s` for the absolute error `e_a` (W), each joint of arm `i` limited to
    /// `limits[i]` (N·m) by the torque-limited distribution.
    pub fn torque(
        &self,
        s: &RegulationInputs<6, N, K>,
        e_a: &Vector6<f64>,
        limits: &Arms<N, K>,
    ) -> Result<(Arms<N, K>, DistributionReport), ControlError> {
        let g_d = self.kp * e_a + s.object_gravity;
        let share = s.grasp.share_external(&g_d);
        let extra: Arms<N, K> = std::array::from_fn(|i| s.gravity[i] - self.kd[i] * s.qd[i]);
        let (h, infeasible) = match self.distribution {
            Distribution::NonSqueezing => (share, false),
            Distribution::TorqueLimited => match torque_limited(s, &g_d, &share, &extra, limits) {
                Some(h) => (h, false),
                None => (share, true),
            },
        };
        Ok((
            map_to_joints(&s.jacobian, &h, &extra),
            DistributionReport { infeasible },
        ))
    }
}

/// `min ½‖h − h_0‖²` s.t. `Σ W_i h_i = g_d`, `−τ_max − b_i ≤ J_iᵀ h_i ≤ τ_max − b_i` (`b_i` the
/// torques besides `J_iᵀ h_i`); `None` if the solver finds no solution.
fn torque_limited<const N: usize, const K: usize>(
    s: &RegulationInputs<6, N, K>,
    g_d: &Vector6<f64>,
    h0: &Arms<6, K>,
    extra: &Arms<N, K>,
    limits: &Arms<N, K>,
) -> Option<Arms<6, K>> {
    let n = 6 * K;
    let p = CscMatrix::identity(n);
    let q: Vec<f64> = h0.iter().flat_map(|h| h.iter().map(|x| -x)).collect();
    // Rows: the six of W h = g_d, then for each arm and joint J_iᵀ h_i ≤ …, −J_iᵀ h_i ≤ ….
    let rows = 6 + 2 * N * K;
    let mut a = vec![vec![0.0; n]; rows];
    let mut b = vec![0.0; rows];
    for i in 0..K {
        for r in 0..6 {
            for c in 0..6 {
                a[r][6 * i + c] = s.grasp.w[i][(r, c)];
            }
        }
        for j in 0..N {
            let (up, down) = (6 + 2 * (N * i + j), 7 + 2 * (N * i + j));
            for c in 0..6 {
                a[up][6 * i + c] = s.jacobian[i][(c, j)];
                a[down][6 * i + c] = -s.jacobian[i][(c, j)];
            }
            b[up] = limits[i][j] - extra[i][j];
            b[down] = limits[i][j] + extra[i][j];
        }
    }
    b[..6].copy_from_slice(g_d.as_slice());
    let a = CscMatrix::from(&a);
    let cones = [ZeroConeT(6), NonnegativeConeT(2 * N * K)];
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved => Some(std::array::from_fn(|i| {
            SVector::<f64, 6>::from_column_slice(&solver.solution.x[6 * i..6 * i + 6])
        })),
        _ => None,
    }
}
