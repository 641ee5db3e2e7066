//! What a set point from the friction cones must keep: a margin on μ and a floor on `f_n`.

use nalgebra::{Vector3, Vector6};

use super::contact::PadContact;
use super::error::FrictionGraspError;

/// The margin a cone set point keeps.
///
/// Each pad is held inside the reduced cone `‖f_t‖ ≤ μ_eff f_n`, `μ_eff = μ (1 − margin)`: at the
/// set point the binding pad's friction use ([`super::PadCone::friction_use`], against the true
/// μ) is `1 − margin`, so the tangential load may grow by `margin / (1 − margin)` of itself, or
/// μ be overestimated by that much, before the pad slips. `margin ∈ [0, 1)`; 0 is the bare
/// minimum squeeze.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetPointSpec {
    /// The fraction of μ kept in reserve, in [0, 1).
    pub margin: f64,
    /// The least normal force of every pad (N, ≥ 0), so that a pad without tangential load
    /// still keeps contact.
    pub min_normal_force: f64,
}

impl SetPointSpec {
    /// A margin on μ and no normal-force floor.
    pub fn margin(margin: f64) -> Self {
        Self {
            margin,
            min_normal_force: 0.0,
        }
    }

    /// The spec and the load `h_ext` a set point is asked for.
    pub(super) fn validate(&self, h_ext: &Vector6<f64>) -> Result<(), FrictionGraspError> {
        if !h_ext.iter().all(|x| x.is_finite()) {
            return Err(FrictionGraspError::NonFinite { what: "h_ext" });
        }
        let margin_ok = (0.0..1.0).contains(&self.margin);
        let floor_ok = self.min_normal_force.is_finite() && self.min_normal_force >= 0.0;
        if margin_ok && floor_ok {
            Ok(())
        } else {
            Err(FrictionGraspError::BadSpec {
                margin: self.margin,
                floor: self.min_normal_force,
            })
        }
    }

    /// `μ_eff = μ (1 − margin)` of `pad`.
    pub fn effective_mu(&self, pad: &PadContact) -> f64 {
        pad.mu * (1.0 - self.margin)
    }

    /// The normal force a pad needs beyond what its share `σ` (the force part of its arm's
    /// `W† h_ext`) already presses: `max(‖σ_t‖ / μ_eff, floor) − σ · n`.
    pub fn needed_squeeze(&self, pad: &PadContact, share: &Vector3<f64>) -> f64 {
        let n = pad.normal.into_inner();
        let s_n = share.dot(&n);
        let t = (share - n * s_n).norm();
        (t / self.effective_mu(pad)).max(self.min_normal_force) - s_n
    }
}
