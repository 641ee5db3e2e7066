//! The pads and the grasp they make: one flat pad per arm, validated once.

use nalgebra::{Unit, Vector3, Vector6};

use super::error::FrictionGraspError;
use crate::grasp::{Arms, GraspMaps};

/// One flat pad of an end effector pressing on the object.
///
/// The patch transmits a moment as well as a force (a flat pad resists torsion about its normal
/// and tilt, beyond-thesis "Friction grasps"), so the arm's whole wrench reaches the object; only
/// the **force** is bounded here, by Coulomb's cone `‖f_t‖ ≤ μ f_n`. The patch's own moment
/// limits (the centre of pressure inside the patch, torsional friction) are not checked:
/// [`super::PadCone::moment_at_centre`] reports the moment for a caller that bounds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadContact {
    /// The arm whose end effector carries the pad (0-based).
    pub arm: usize,
    /// The contact patch's centre (W), where the pad's force acts.
    pub centre: Vector3<f64>,
    /// The patch normal (W), pointing from the pad **into** the object: a pressing pad has
    /// `f · n > 0`.
    pub normal: Unit<Vector3<f64>>,
    /// Coulomb's friction coefficient of pad and object.
    pub mu: f64,
}

/// A friction grasp of `K` arms: the end-effector origins `p_k`, the object point `C` and the
/// pads, with the grasp maps of `r_k = p_k − C` ([`GraspMaps::of_vectors`]). Built only through
/// [`FrictionGrasp::new`], so every pad is on an arm of the grasp, one per arm, with `μ > 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionGrasp<const K: usize> {
    origins: [Vector3<f64>; K],
    centre: Vector3<f64>,
    pads: Vec<PadContact>,
    maps: GraspMaps<6, K>,
}

impl<const K: usize> FrictionGrasp<K> {
    /// The grasp of end effectors at `origins` (W) about the object point `centre` (W) with
    /// `pads` (arms without a pad hold the object some other way and are not checked).
    pub fn new(
        origins: [Vector3<f64>; K],
        centre: Vector3<f64>,
        pads: Vec<PadContact>,
    ) -> Result<Self, FrictionGraspError> {
        let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
        if !origins.iter().all(finite) || !finite(&centre) {
            return Err(FrictionGraspError::NonFinite {
                what: "end-effector origin or object centre",
            });
        }
        let mut taken = [false; K];
        for (i, pad) in pads.iter().enumerate() {
            if !(pad.mu.is_finite() && pad.mu > 0.0) {
                return Err(FrictionGraspError::BadFriction { pad: i, mu: pad.mu });
            }
            if pad.arm >= K {
                return Err(FrictionGraspError::NoSuchArm {
                    pad: i,
                    arm: pad.arm,
                    arms: K,
                });
            }
            if taken[pad.arm] {
                return Err(FrictionGraspError::TwoPadsOnArm { arm: pad.arm });
            }
            taken[pad.arm] = true;
            if !finite(&pad.centre) || !finite(&pad.normal) {
                return Err(FrictionGraspError::NonFinite {
                    what: "pad centre or normal",
                });
            }
        }
        let maps = GraspMaps::of_vectors(&origins.map(|p| p - centre));
        Ok(Self {
            origins,
            centre,
            pads,
            maps,
        })
    }

    /// The end-effector origins `p_k` (W).
    pub fn origins(&self) -> &[Vector3<f64>; K] {
        &self.origins
    }

    /// The object point `C` (W) at which `h_ext` is taken.
    pub fn centre(&self) -> &Vector3<f64> {
        &self.centre
    }

    /// The pads, in the order every per-pad result follows.
    pub fn pads(&self) -> &[PadContact] {
        &self.pads
    }

    /// The grasp maps `W_k`, `W†`, `V` of `r_k = p_k − C` (eqs. (2.9)–(2.15)).
    pub fn maps(&self) -> &GraspMaps<6, K> {
        &self.maps
    }
}

impl<const K: usize> FrictionGrasp<K> {
    /// The excesses of an internal squeeze made of a force `g_i` at each pad's centre (pad
    /// order; arms without a pad take none): `e_k = [g_i; (c_i − C) × g_i]` at `C`. Internal
    /// (`Σ e_k = 0`) when `Σ g_i = 0` and `Σ (c_i − C) × g_i = 0`; then `V` (2.15) gives each arm
    /// `[g_i; (c_i − p_k) × g_i]`, no moment about its pad's centre.
    pub fn pad_force_excess(&self, g: &[Vector3<f64>]) -> Arms<6, K> {
        let mut e = [Vector6::zeros(); K];
        for (pad, g) in self.pads.iter().zip(g) {
            let m = (pad.centre - self.centre).cross(g);
            e[pad.arm] = Vector6::new(g.x, g.y, g.z, m.x, m.y, m.z);
        }
        e
    }
}
