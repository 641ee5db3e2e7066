//! The predictor of a friction grasp: the regulator's steady squeeze against the cones.

use nalgebra::Vector6;

use super::cone_check::ConeCheck;
use super::contact::FrictionGrasp;
use super::error::FrictionGraspError;
use super::ray::SqueezeRange;
use crate::grasp::Arms;

/// What a friction grasp does under a load and the regulator's steady internal wrench.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionPrediction<const K: usize> {
    /// `h = W† h_ext + V h_int` (2.13), what each end effector exerts on the object.
    pub wrenches: Arms<6, K>,
    /// Each pad against its cone: hold or slip, the friction use and margin.
    pub cones: ConeCheck,
    /// The scales `s` of the regulator's squeeze pattern at which every cone holds: the
    /// regulator's own squeeze is `s = 1`, so the grasp holds iff `min ≤ 1 ≤ max`, and
    /// `min` is the minimum squeeze as a fraction of the regulator's.
    pub squeeze: Result<SqueezeRange, FrictionGraspError>,
}

impl<const K: usize> FrictionGrasp<K> {
    /// The prediction for the object's load `h_ext` at `C` (what the arms supply in sum,
    /// `[m (a_C − g); Γα + ω × Γω]`, eq. (2.52); `cooperative::object_dynamics`) and the
    /// regulator's steady internal wrench as each arm's excess `e` ([`crate::GraspMaps::excess`];
    /// e.g. the existing predictor's steady state). The external share is the non-squeezing
    /// `W† h_ext` (2.14).
    pub fn predict(&self, h_ext: &Vector6<f64>, excess: &Arms<6, K>) -> FrictionPrediction<K> {
        let base = self.maps().share_external(h_ext);
        let spread = self.maps().spread_excess(excess);
        let wrenches = std::array::from_fn(|k| base[k] + spread[k]);
        FrictionPrediction {
            cones: self.check(&wrenches),
            squeeze: self.squeeze_range(&base, excess),
            wrenches,
        }
    }
}

impl FrictionGrasp<2> {
    /// [`Self::predict`] with the two-arm internal wrench `h_int = ½ (W_2 h_2 − W_1 h_1)` of
    /// (4.25) (the excesses `[−h_int, h_int]`).
    pub fn predict_internal(
        &self,
        h_ext: &Vector6<f64>,
        h_int: &Vector6<f64>,
    ) -> FrictionPrediction<2> {
        self.predict(h_ext, &[-h_int, *h_int])
    }
}
