//! Gains: the thesis' values (digest §10) as named constants, and the checks every law makes
//! on the gains it is given.

use nalgebra::{SMatrix, SVector};

use crate::error::ControlError;

/// The gains of the thesis' experiments (ch. 6, digest §10), planar joints 2, 3, 5 per arm.
pub struct ThesisGains;

impl ThesisGains {
    /// Joint-space proportional gains `K_p = 1e3 · diag(30, 20, 6)` per arm, N·m/rad.
    pub const JOINT_KP: [f64; 3] = [30e3, 20e3, 6e3];
    /// Joint damping `K_d = 1e2 · diag(20, 4, 0.8)` per arm, N·m·s/rad (both spaces).
    pub const JOINT_KD: [f64; 3] = [2000.0, 400.0, 80.0];
    /// Operational space, absolute position `k_p,a`, N/m.
    pub const KP_ABS_POSITION: f64 = 130e3;
    /// Operational space, absolute orientation `k_o,a`, N·m (per unit of `sin(ϑ̃/2)`).
    pub const KP_ABS_ORIENTATION: f64 = 130e3;
    /// Operational space, relative position `k_p,r`, N/m.
    pub const KP_REL_POSITION: f64 = 70e3;
    /// Operational space, relative orientation `k_o,r`, N·m.
    pub const KP_REL_ORIENTATION: f64 = 7e3;
    /// Internal-force loop gain `K_f = 3.5 I` (planar: 3 components).
    pub const KF: f64 = 3.5;
    /// CLIK gain `K = 500 I` (tests 1 and 2), 1/s.
    pub const CLIK_K: f64 = 500.0;
    /// Redundancy-resolution gain `k_c = 10` (test 1).
    pub const CLIK_KC: f64 = 10.0;
    /// Width of the singular region `ε = 0.1` of (3.11).
    pub const DLS_EPSILON: f64 = 0.1;
    /// Largest damping factor `λ_M = 0.1` of (3.11).
    pub const DLS_LAMBDA_MAX: f64 = 0.1;

    /// Planar joint-space `K_p` of one arm.
    pub fn joint_kp() -> SMatrix<f64, 3, 3> {
        SMatrix::from_diagonal(&SVector::from(Self::JOINT_KP))
    }

    /// Planar joint damping `K_d` of one arm.
    pub fn joint_kd() -> SMatrix<f64, 3, 3> {
        SMatrix::from_diagonal(&SVector::from(Self::JOINT_KD))
    }

    /// Planar operational-space `K_p` blocks (absolute, relative): `diag(k_p, k_p, k_o)`.
    pub fn task_kp() -> [SMatrix<f64, 3, 3>; 2] {
        [
            SMatrix::from_diagonal(&SVector::from([
                Self::KP_ABS_POSITION,
                Self::KP_ABS_POSITION,
                Self::KP_ABS_ORIENTATION,
            ])),
            SMatrix::from_diagonal(&SVector::from([
                Self::KP_REL_POSITION,
                Self::KP_REL_POSITION,
                Self::KP_REL_ORIENTATION,
            ])),
        ]
    }

    /// Planar `K_f = 3.5 I₃`.
    pub fn kf() -> SMatrix<f64, 3, 3> {
        SMatrix::identity() * Self::KF
    }
}

/// Relative tolerance of the symmetry checks.
const SYMMETRY_TOL: f64 = 1e-9;

fn asymmetry<const M: usize>(k: &SMatrix<f64, M, M>) -> f64 {
    let scale = k.abs().max().max(f64::MIN_POSITIVE);
    (k - k.transpose()).abs().max() / scale
}

/// Both arms' (or both task blocks') `K_p` and `K_d` positive definite, and α in [0, 1]: what
/// every filtered PD law checks of its gains.
pub fn check_filtered_pd<const M: usize>(
    kp: &[SMatrix<f64, M, M>],
    kd: &[SMatrix<f64, M, M>],
    alpha: f64,
) -> Result<(), ControlError> {
    for k in kp {
        check_positive_definite("K_p", k)?;
    }
    for k in kd {
        check_positive_definite("K_d", k)?;
    }
    check_alpha(alpha)
}

/// `k` must be finite, symmetric and positive definite (Cholesky succeeds).
pub fn check_positive_definite<const M: usize>(
    name: &'static str,
    k: &SMatrix<f64, M, M>,
) -> Result<(), ControlError> {
    let fail = |reason: String| Err(ControlError::GainNotPositiveDefinite { name, reason });
    if k.iter().any(|x| !x.is_finite()) {
        return fail("non-finite entry".into());
    }
    if asymmetry(k) > SYMMETRY_TOL {
        return fail("not symmetric".into());
    }
    let min_eig = crate::linalg::symmetric_eigenvalues(k).min();
    if min_eig <= 0.0 {
        return fail(format!("smallest eigenvalue {min_eig:.3e}"));
    }
    Ok(())
}

/// `K_f` must be finite, symmetric and positive semi-definite (zero turns the loop into a pure
/// feed-forward of `h_int,d`).
pub fn check_force_gain<const M: usize>(k: &SMatrix<f64, M, M>) -> Result<(), ControlError> {
    if k.iter().any(|x| !x.is_finite()) || asymmetry(k) > SYMMETRY_TOL {
        return Err(ControlError::NegativeForceGain(
            "non-finite or not symmetric".into(),
        ));
    }
    let min_eig = crate::linalg::symmetric_eigenvalues(k).min();
    if min_eig < 0.0 {
        return Err(ControlError::NegativeForceGain(format!(
            "smallest eigenvalue {min_eig:.3e}"
        )));
    }
    Ok(())
}

/// `α ∈ [0, 1]`, eqs. (4.5), (5.20).
pub fn check_alpha(alpha: f64) -> Result<(), ControlError> {
    if (0.0..=1.0).contains(&alpha) {
        Ok(())
    } else {
        Err(ControlError::AlphaOutOfRange(alpha))
    }
}

/// A positive, finite scalar.
pub fn check_positive(name: &'static str, value: f64) -> Result<(), ControlError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ControlError::BadParameter { name, value })
    }
}

/// A non-negative, finite scalar (a mass estimate).
pub fn check_non_negative(name: &'static str, value: f64) -> Result<(), ControlError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ControlError::BadParameter { name, value })
    }
}
