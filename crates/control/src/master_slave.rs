//! Master/slave, the classic scheme the thesis sets its filtering against (§1): the master,
//! arm 1, is position-controlled along the task; the slave, arm 2, is force-controlled so that
//! the object carries the desired internal wrench.
//!
//! - Master: joint references `q_1,d` from the analytic IK of the desired cooperative
//!   variables, answered as position references (the C3G axis loops hold them).
//! - Slave: `τ_2 = ĝ_2 + J_2ᵀ [h_2,d + K_f (h_2,d − h_2)] − K_d q̇_2` with
//!   `h_2,d = [W† ĝ_e + V h_int,d]_2`, its share of the estimated object weight and of the
//!   desired internal wrench (2.13), `h_2` the measured wrench.
//!
//! At rest with exact gravity, `J_2ᵀ (1 + K_f)(h_2,d − h_2) = 0`: the slave holds `h_2 = h_2,d`
//! exactly, wherever the object puts it, so the internal wrench is the desired one and the
//! relative variables are not controlled at all (the squeeze of compress-5mm is not made).
//! Through a rigid contact the force feedback is a sampled loop of gain `K_f`
//! (`h_2,k+1 ≈ (1 + K_f) h_2,d − K_f h_2,k`): stable only for `K_f < 1`.

use nalgebra::{Matrix3, Vector3};

use crate::error::ControlError;
use crate::gains::{check_positive, check_positive_definite};
use crate::grasp::Pair;
use crate::planar_regulator::{ArmAnswer, PlanarScheme, SchemeInputs};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MasterSlave {
    /// Slave joint damping `K_d` (symmetric positive definite).
    pub kd: Matrix3<f64>,
    /// Slave force-feedback gain `K_f ≥ 0`.
    pub k_f: f64,
    /// Desired internal wrench `h_int,d` (planar, compression negative).
    pub h_int_d: Vector3<f64>,
}

impl MasterSlave {
    pub fn new(kd: Matrix3<f64>, k_f: f64, h_int_d: Vector3<f64>) -> Result<Self, ControlError> {
        check_positive_definite("K_d", &kd)?;
        if k_f != 0.0 {
            check_positive("K_f", k_f)?;
        }
        if h_int_d.iter().any(|x| !x.is_finite()) {
            return Err(ControlError::BadParameter {
                name: "h_int_d",
                value: f64::NAN,
            });
        }
        Ok(Self { kd, k_f, h_int_d })
    }
}

impl PlanarScheme for MasterSlave {
    fn answer(&self, s: &SchemeInputs, q_d: &mut Pair<3>) -> Result<[ArmAnswer; 2], ControlError> {
        *q_d = s.joint_references()?;
        let st = s.state;
        let h_d = st.grasp.compose(&st.object_gravity, &self.h_int_d)[1];
        let h_cmd = h_d + (h_d - st.wrench[1]) * self.k_f;
        let tau = st.gravity[1] + st.jacobian[1].tr_mul(&h_cmd) - self.kd * st.qd[1];
        Ok([ArmAnswer::Position(q_d[0]), ArmAnswer::Torque(tau)])
    }

    fn uses_joint_references(&self) -> bool {
        true
    }

    fn clone_box(&self) -> Box<dyn PlanarScheme> {
        Box::new(*self)
    }
}
