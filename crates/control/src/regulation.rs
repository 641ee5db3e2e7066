//! What a regulation law sees at one instant, in the wrench space of dimension `M`
//! (6 spatial, 3 planar), and the inversion `J_i⁻ᵀ` the joint-space laws need.
//!
//! The thesis' regulation laws (ch. 4–5) assume non-redundant arms, `N = M` joints per arm and
//! `J_i` square (the planar laws always); the laws of dimension 6 also take `N > M` joints, with
//! the generalised inverse and posture term of [`crate::redundancy`] in place of `J_i⁻ᵀ`.

use nalgebra::{SMatrix, SVector};

use crate::error::ControlError;
use crate::grasp::{Arms, BlockArms, GraspMaps};

/// A Jacobian whose smallest singular value is below this is treated as singular where a law
/// needs `J⁻¹` (units of the Jacobian: m/rad and 1 in the planar case).
pub const SINGULAR_TOLERANCE: f64 = 1e-6;

/// The state of the `K` arms (two by default), as a regulation law uses it, in a wrench space
/// of dimension `M` with `N` joints per arm. Jacobians and wrenches are world-aligned (planar
/// frame in the planar case), linear rows first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegulationInputs<const M: usize, const N: usize = M, const K: usize = 2> {
    /// Joint positions `q_i`.
    pub q: Arms<N, K>,
    /// Joint velocities `q̇_i`.
    pub qd: Arms<N, K>,
    /// Geometric Jacobians `J_i` (M×N) of the end-effector frames.
    pub jacobian: BlockArms<M, N, K>,
    /// The controller's estimate `ĝ_i(q_i)` of the arm gravity torques.
    pub gravity: Arms<N, K>,
    /// The controller's joint-space mass matrices `M_i(q_i)`, given where a law needs them:
    /// arms of more joints than `M` ([`crate::redundancy`]); `None` for square arms.
    pub mass: Option<BlockArms<N, N, K>>,
    /// Grasp maps at the current configuration.
    pub grasp: GraspMaps<M, K>,
    /// The controller's estimate `ĝ_e = [−m̂_e g; 0]` of the object gravity wrench at `C`.
    pub object_gravity: SVector<f64, M>,
    /// Measured wrenches `h_i` the end effectors exert on the object (about the EE origins).
    pub wrench: Arms<M, K>,
}

impl<const M: usize, const N: usize, const K: usize> RegulationInputs<M, N, K> {
    /// All zero, identity Jacobians, grasp at the virtual sticks.
    pub fn zeros() -> Self {
        let id = SMatrix::<f64, M, M>::identity();
        Self {
            q: [SVector::zeros(); K],
            qd: [SVector::zeros(); K],
            jacobian: [SMatrix::identity(); K],
            gravity: [SVector::zeros(); K],
            mass: None,
            grasp: GraspMaps {
                w: [id; K],
                w_inv: [id; K],
            },
            object_gravity: SVector::zeros(),
            wrench: [SVector::zeros(); K],
        }
    }
}

/// Smallest singular value of a square Jacobian, `√λ_min(JᵀJ)` to rounding
/// ([`crate::linalg::smallest_eigenvalue`]; fixed size, no allocation).
pub fn sigma_min<const M: usize>(j: &SMatrix<f64, M, M>) -> f64 {
    crate::linalg::sigma_min(j)
}

/// `J_i⁻ᵀ x`, or [`ControlError::SingularJacobian`] with the configuration and `σ_min`.
pub fn solve_transpose<const M: usize>(
    arm: usize,
    j: &SMatrix<f64, M, M>,
    q: &SVector<f64, M>,
    x: &SVector<f64, M>,
) -> Result<SVector<f64, M>, ControlError> {
    solve_checked(arm, j, &j.transpose(), q, x).map(|(v, _)| v)
}

/// [`solve_transpose`] and the [`Conditioning`] of `J_i` it checked (so that a caller's
/// telemetry need not compute it again).
pub fn solve_transpose_conditioned<const M: usize>(
    arm: usize,
    j: &SMatrix<f64, M, M>,
    q: &SVector<f64, M>,
    x: &SVector<f64, M>,
) -> Result<(SVector<f64, M>, Conditioning), ControlError> {
    solve_checked(arm, j, &j.transpose(), q, x)
}

/// `J_i⁻¹ x`, or [`ControlError::SingularJacobian`] (the inverse kinematics of velocities and
/// accelerations).
pub fn solve_jacobian<const M: usize>(
    arm: usize,
    j: &SMatrix<f64, M, M>,
    q: &SVector<f64, M>,
    x: &SVector<f64, M>,
) -> Result<SVector<f64, M>, ControlError> {
    solve_checked(arm, j, j, q, x).map(|(v, _)| v)
}

/// `a x = b` for `a` = `J` or `Jᵀ`, refused when `J` is singular ([`full_rank`]); with the
/// [`Conditioning`] of `J`.
fn solve_checked<const M: usize>(
    arm: usize,
    j: &SMatrix<f64, M, M>,
    a: &SMatrix<f64, M, M>,
    q: &SVector<f64, M>,
    x: &SVector<f64, M>,
) -> Result<(SVector<f64, M>, Conditioning), ControlError> {
    let c = full_rank(arm, q, j)?;
    crate::linalg::solve(a, x)
        .map(|v| (v, c))
        .ok_or_else(|| singular(arm, q, c.sigma_min))
}

/// The internal-force loop of eqs. (4.26) and (5.46): the wrench term
/// `V [h_int,d + K_f (h_int,d − h_int)]`, `h_int = V† h` from the measured wrenches (4.25).
///
/// In (5.46) the term is `J_tᵀ Φᵀ Σ̄ (h_o,d + K_f (h_o,d − h_o))`, which by (5.48) equals
/// `Jᵀ V (h_int,d + K_f,int (h_int,d − h_int))`: the same term, so one struct serves both.
///
/// For `K` arms the loop acts on all 6(K − 1) internal components, the excesses of arms
/// 2 … K ([`GraspMaps::excess`]), with the same block `K_f` on each (`K_f,int =
/// blockdiag(K_f, …, K_f)`: the thesis' `3.5 I` is isotropic).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InternalForceLoop<const M: usize, const K: usize = 2> {
    /// `K_f` (symmetric positive semi-definite; the thesis uses `3.5 I`).
    pub kf: SMatrix<f64, M, M>,
    /// Desired internal wrench `h_int,d` as each arm's desired excess (compression negative;
    /// they sum to zero): for two arms `[−h_int,d, h_int,d]`.
    pub h_int_d: Arms<M, K>,
    /// The kinetostatic filter acts only on the proportional squeeze beyond `h_int,d`
    /// ([`filtered_wrenches`]): a friction grasp's set point (issue 29). Off in the thesis'
    /// laws (4.26)/(5.46), whose filter acts on the whole proportional wrench.
    pub filter_beyond_set_point: bool,
}

impl<const M: usize> InternalForceLoop<M> {
    /// The loop of two arms toward `h_int_d`; checks `K_f` (no negative eigenvalue) and
    /// `h_int,d` (finite).
    pub fn new(kf: SMatrix<f64, M, M>, h_int_d: SVector<f64, M>) -> Result<Self, ControlError> {
        Self::on_arms(kf, [-h_int_d, h_int_d])
    }
}

impl<const M: usize, const K: usize> InternalForceLoop<M, K> {
    /// The loop of `K` arms toward the desired excesses of arms 2 … K, `h_int_d[1..]`
    /// (`h_int_d[0]` is not read: arm 1's is minus their sum); checks `K_f` and `h_int,d`.
    pub fn on_arms(kf: SMatrix<f64, M, M>, mut h_int_d: Arms<M, K>) -> Result<Self, ControlError> {
        crate::gains::check_force_gain(&kf)?;
        if h_int_d[1..]
            .iter()
            .flat_map(|h| h.iter())
            .any(|x| !x.is_finite())
        {
            return Err(ControlError::BadParameter {
                name: "h_int_d",
                value: f64::NAN,
            });
        }
        if K > 2 {
            h_int_d[0] = -h_int_d[1..].iter().fold(SVector::zeros(), |s, h| s + h);
        }
        Ok(Self {
            kf,
            h_int_d,
            filter_beyond_set_point: false,
        })
    }

    /// The desired internal wrench of two arms, `h_int,d`.
    pub fn h_int_d(&self) -> SVector<f64, M> {
        self.h_int_d[1]
    }

    /// `V [h_int,d + K_f (h_int,d − V† h)]`.
    pub fn wrench(&self, grasp: &GraspMaps<M, K>, measured: &Arms<M, K>) -> Arms<M, K> {
        let e = grasp.excess(measured);
        let d = &self.h_int_d;
        // Arm 1's entry is not read by the spread.
        grasp.spread_excess(&std::array::from_fn(|k| match k {
            0 => SVector::zeros(),
            _ => d[k] + self.kf * (d[k] - e[k]),
        }))
    }
}

/// The end-effector wrenches both filtered laws command before damping and gravity: the
/// kinetostatic filter of the proportional wrenches `y`, `(W†W + α V V†) y`, the external share
/// of the object's estimated weight `W† ĝ_e`, and the internal-force loop when there is one.
///
/// A loop whose set point is a friction grasp's ([`InternalForceLoop::filter_beyond_set_point`],
/// issue 29) supplies `V h_int,d` itself, so the filter acts only on the squeeze beyond it:
/// `(W†W + α V V†)(y − V h_int,d)`, which is `(W†W + α V V†) y − α V h_int,d` (`V h_int,d` is
/// internal). At rest on a stiff object `h_int = h_int,d + α (y_int − h_int,d) / (1 + K_f)`.
/// The thesis' laws do not form the term: their wrenches are (4.26)/(5.46) to the bit.
pub(crate) fn filtered_wrenches<const M: usize, const N: usize, const K: usize>(
    s: &RegulationInputs<M, N, K>,
    alpha: f64,
    y: &Arms<M, K>,
    force_loop: Option<&InternalForceLoop<M, K>>,
) -> Arms<M, K> {
    let mut x = s.grasp.filter(alpha, y);
    if let Some(fl) = force_loop
        && fl.filter_beyond_set_point
    {
        let set = s.grasp.spread_excess(&fl.h_int_d);
        for (x, set) in x.iter_mut().zip(&set) {
            *x -= set * alpha;
        }
    }
    let share = s.grasp.share_external(&s.object_gravity);
    for (x, share) in x.iter_mut().zip(&share) {
        *x += share;
    }
    if let Some(fl) = force_loop {
        let f = fl.wrench(&s.grasp, &s.wrench);
        for (x, f) in x.iter_mut().zip(&f) {
            *x += f;
        }
    }
    x
}

/// `τ_i = J_iᵀ x_i + extra_i` for every arm.
pub(crate) fn map_to_joints<const M: usize, const N: usize, const K: usize>(
    jacobian: &BlockArms<M, N, K>,
    x: &Arms<M, K>,
    extra: &Arms<N, K>,
) -> Arms<N, K> {
    std::array::from_fn(|i| jacobian[i].tr_mul(&x[i]) + extra[i])
}

/// `J` as the square matrix it is when `N = M` (an exact copy; the laws' `N = M` branch).
pub(crate) fn square<const M: usize, const N: usize>(j: &SMatrix<f64, M, N>) -> SMatrix<f64, M, M> {
    debug_assert_eq!(M, N);
    SMatrix::from_fn(|r, c| j[(r, c)])
}

/// A joint vector as a vector of size `M` when `N = M` (an exact copy).
pub(crate) fn resize<const N: usize, const M: usize>(v: &SVector<f64, N>) -> SVector<f64, M> {
    debug_assert_eq!(M, N);
    SVector::from_fn(|r, _| v[r])
}

/// What the rank check and a telemetry read of a Jacobian `J_i` (M×N) at one configuration,
/// from one reduction of `JᵀJ` (`N = M`) or `J Jᵀ` (`N > M`)
/// ([`crate::linalg::smallest_eigenvalue_and_determinant`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditioning {
    /// `σ_min(J_i)`: of the square matrix as [`sigma_min`] for `N = M`, `√λ_min(J Jᵀ)` for a
    /// redundant arm.
    pub sigma_min: f64,
    /// Yoshikawa's manipulability `√det(J Jᵀ)`: `|det J|` for a square `J`.
    pub manipulability: f64,
}

impl Conditioning {
    /// Of the Jacobian `j`.
    pub fn of<const M: usize, const N: usize>(j: &SMatrix<f64, M, N>) -> Self {
        let (lambda_min, det) = if N == M {
            crate::linalg::smallest_eigenvalue_and_determinant(&j.tr_mul(j))
        } else {
            crate::linalg::smallest_eigenvalue_and_determinant(&(j * j.transpose()))
        };
        Self {
            sigma_min: lambda_min.sqrt(),
            manipulability: det.max(0.0).sqrt(),
        }
    }
}

/// The error of a Jacobian found singular, `σ_min(J_i) = sigma_min`, at `q`.
pub(crate) fn singular<const N: usize>(
    arm: usize,
    q: &SVector<f64, N>,
    sigma_min: f64,
) -> ControlError {
    ControlError::SingularJacobian {
        arm,
        q: q.iter().copied().collect(),
        sigma_min,
        tolerance: SINGULAR_TOLERANCE,
    }
}

/// The [`Conditioning`] of `J_i`, or the error of [`singular`] where its `σ_min` is below
/// [`SINGULAR_TOLERANCE`]: the rank check of every law that inverts `J` or `J Jᵀ`.
pub(crate) fn full_rank<const M: usize, const N: usize>(
    arm: usize,
    q: &SVector<f64, N>,
    j: &SMatrix<f64, M, N>,
) -> Result<Conditioning, ControlError> {
    let c = Conditioning::of(j);
    if c.sigma_min.is_nan() || c.sigma_min < SINGULAR_TOLERANCE {
        return Err(singular(arm, q, c.sigma_min));
    }
    Ok(c)
}
