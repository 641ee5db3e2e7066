//! [`Beam::new`]: the chain of [`crate::chain`] checked against floating point and given its
//! structural damping from its first held mode ([`crate::modes`]).

use crate::chain::{Beam, BeamSpec};
use crate::modes::{self, Boundary};
use crate::{BeamError, statics};

impl Beam {
    /// The spec discretised over the grasp distance `length`.
    pub fn new(spec: &BeamSpec, length: f64) -> Result<Self, BeamError> {
        let mut beam = Beam::raw(spec, length)?;
        let n = beam.segments.len();
        // Extreme (finite) inputs can still give stiffnesses or inertias that are not usable
        // numbers, or a clamped stiffness that is not positive definite in floating point.
        let normal = |v: f64| v.is_normal() && v > 0.0;
        let sound = beam
            .joints
            .iter()
            .all(|j| j.stiffness.iter().all(|&k| normal(k)))
            && beam
                .segments
                .iter()
                .all(|s| normal(s.mass) && s.inertia.iter().all(|&i| normal(i)));
        let clamped = statics::assembled(&beam, false)
            .view((6, 6), (6 * n, 6 * n))
            .into_owned();
        if !sound || clamped.iter().any(|v| !v.is_finite()) || clamped.cholesky().is_none() {
            return Err(BeamError::Degenerate);
        }
        if spec.damping_ratio > 0.0 {
            let first = modes::modes(&beam, Boundary::ClampedClamped)[0].omega;
            beam.beta = 2.0 * spec.damping_ratio / first;
            for j in &mut beam.joints {
                j.damping = j.stiffness * beam.beta;
            }
        }
        Ok(beam)
    }
}
