//! What both plants do with the commanded torques: clip them at each joint's effort limit and
//! count the clips.

use nalgebra::DVector;

use crate::config::PlantConfig;

/// The torques actually applied, into `applied` (resized only when its length differs):
/// `torques` clipped at the effort limits, each clip counted in `saturations[arm]`.
pub fn saturate(
    config: &PlantConfig,
    torques: &[DVector<f64>],
    saturations: &mut [u64],
    applied: &mut [DVector<f64>],
) {
    for (k, t) in applied.iter_mut().enumerate() {
        if t.len() == torques[k].len() {
            t.copy_from(&torques[k]);
        } else {
            *t = torques[k].clone();
        }
        let arm = &config.arms[k];
        assert_eq!(
            t.len(),
            arm.model.dof(),
            "torque vector of {} has the wrong length",
            arm.name
        );
        for (i, joint) in arm.model.joints.iter().enumerate() {
            let limit = joint.limits.effort;
            if t[i].abs() > limit {
                t[i] = limit.copysign(t[i]);
                saturations[k] += 1;
            }
        }
    }
}
