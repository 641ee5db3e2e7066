//! Leader/follower, the other classic scheme of the thesis' §1: the leader, arm 1, is
//! position-controlled along the task; the follower, arm 2, tracks the pose the grasp implies
//! from the leader's **measured** end effector.
//!
//! - Leader: joint references `q_1,d` from the analytic IK of the desired cooperative
//!   variables, answered as position references (the C3G axis loops hold them).
//! - Follower: the desired relative pose carried by the leader's actual frame,
//!   `p_2,d = p_1 + Rot(ϑ_1 − ϑ_1,d) p_r,d`, `ϑ_2,d = ϑ_1 + ϑ_r,d` (`ϑ_1,d = ϑ_a,d − ½ ϑ_r,d`),
//!   its joint references `q_2,d` by IK, and a joint-space PD + gravity on the follower's error
//!   `τ_2 = ĝ_2 + K_p (q_2,d − q_2) + K_d (q̇_2,d − q̇_2)`, where `q̇_2,d = J_2⁻¹ v_2,d` and
//!   `v_2,d = [ṗ_1 + ϑ̇_1 n × (p_2,d − p_1); ϑ̇_1]` is the velocity of that frame carried by the
//!   leader: the follower moves with the leader instead of braking it (a damping on `q̇_2` alone
//!   makes the leader drag the follower through the object, and with a rigid one the leader's
//!   motors saturate and its axis loops wind up).
//!
//! At rest the leader sits on `q_1,d` (the axis loops integrate), so `q_2,d` is the IK of the
//! desired pose of EE 2, and the follower holds `J_2ᵀ h_2 = K_p (q_2,d − q_2) + ĝ_2 − g_2`:
//! whatever the object keeps EE 2 from reaching (5 mm of squeeze of a rigid object) becomes
//! internal force through the follower's stiffness alone.

use cooperative::planar::PlanarPose;
use nalgebra::{Matrix3, Rotation2, Vector3};

use crate::error::ControlError;
use crate::gains::check_positive_definite;
use crate::grasp::Pair;
use crate::planar_regulator::{ArmAnswer, PlanarScheme, SchemeInputs};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeaderFollower {
    /// Follower joint stiffness `K_p` (symmetric positive definite).
    pub kp: Matrix3<f64>,
    /// Follower joint damping `K_d` (symmetric positive definite).
    pub kd: Matrix3<f64>,
}

impl LeaderFollower {
    pub fn new(kp: Matrix3<f64>, kd: Matrix3<f64>) -> Result<Self, ControlError> {
        check_positive_definite("K_p", &kp)?;
        check_positive_definite("K_d", &kd)?;
        Ok(Self { kp, kd })
    }
}

impl PlanarScheme for LeaderFollower {
    fn answer(&self, s: &SchemeInputs, q_d: &mut Pair<3>) -> Result<[ArmAnswer; 2], ControlError> {
        *q_d = s.joint_references()?;
        let r = s.reference;
        let leader = s.kinematics.pose[0];
        let theta_1d = r.theta_a - 0.5 * r.theta_r;
        let p2 = leader.position() + Rotation2::new(leader.theta - theta_1d) * r.p_r;
        let pose = PlanarPose {
            x: p2.x,
            y: p2.y,
            theta: leader.theta + r.theta_r,
        };
        let q2 =
            s.cell.arms[1]
                .ik
                .inverse(&pose, s.elbow)
                .map_err(|e| ControlError::Unreachable {
                    arm: 1,
                    reason: e.to_string(),
                })?;
        let q2 = Vector3::from(q2);
        let st = s.state;
        let v1 = st.jacobian[0] * st.qd[0];
        let arm = p2 - leader.position();
        let v2 = Vector3::new(v1.x - v1.z * arm.y, v1.y + v1.z * arm.x, v1.z);
        let qd2 = crate::linalg::solve(&st.jacobian[1], &v2).ok_or_else(|| {
            ControlError::SingularJacobian {
                arm: 1,
                q: st.q[1].iter().copied().collect(),
                sigma_min: crate::regulation::sigma_min(&st.jacobian[1]),
                tolerance: crate::regulation::SINGULAR_TOLERANCE,
            }
        })?;
        let tau = st.gravity[1] + self.kp * (q2 - st.q[1]) + self.kd * (qd2 - st.qd[1]);
        Ok([ArmAnswer::Position(q_d[0]), ArmAnswer::Torque(tau)])
    }

    fn uses_joint_references(&self) -> bool {
        true
    }

    fn clone_box(&self) -> Box<dyn PlanarScheme> {
        Box::new(*self)
    }
}
