//! The sensors both plants share: resolvers (optionally quantised) and the F/T sensor reading of
//! the true end-effector wrench, rotated into the sensor frame.

use ports::Measurement;

use crate::Truth;
use crate::ft_sensor::FtReader;
use crate::object::stack;

/// Fills `out` from the true state: joint positions (quantised by `resolver_quantum` when
/// given), velocities, and each arm's F/T reading with its saturation flag.
pub fn sense(
    truth: &Truth,
    readers: &mut [FtReader],
    resolver_quantum: Option<f64>,
    out: &mut Measurement,
) {
    out.time = truth.time;
    for (k, (m, reader)) in out.arms.iter_mut().zip(readers.iter_mut()).enumerate() {
        m.q.copy_from(&truth.q[k]);
        if let Some(quantum) = resolver_quantum {
            m.q.apply(|v| *v = (*v / quantum).round() * quantum);
        }
        m.qd.copy_from(&truth.qd[k]);
        let r = truth.ee[k].rotation.inverse();
        let w = &truth.wrench[k];
        let local = stack(
            &(r * w.fixed_rows::<3>(0).into_owned()),
            &(r * w.fixed_rows::<3>(3).into_owned()),
        );
        let (reading, saturated) = reader.read(&local);
        m.wrench = reading;
        m.wrench_saturated = saturated;
    }
}
