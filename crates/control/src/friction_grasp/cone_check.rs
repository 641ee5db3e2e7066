//! The cone check of given grasp wrenches: each pad's force against Coulomb's cone.

use nalgebra::Vector3;

use super::contact::{FrictionGrasp, PadContact};
use crate::grasp::Arms;

/// One pad's force against its cone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadCone {
    /// The arm of the pad.
    pub arm: usize,
    /// `f_n = f · n` (N): positive when the pad presses on the object.
    pub normal_force: f64,
    /// `f_t = f − f_n n` (W, N).
    pub tangential: Vector3<f64>,
    /// Friction use `‖f_t‖ / (μ f_n)`, `∞` if `f_n ≤ 0` (the pad pulls or just touches).
    pub friction_use: f64,
    /// `μ f_n − ‖f_t‖` (N): how much more tangential force the cone takes.
    pub margin: f64,
    /// The moment the pad exerts about its patch centre, `μ_k − (c − p_k) × f` (W, N·m): not
    /// bounded here (the patch transmits it, [`PadContact`]).
    pub moment_at_centre: Vector3<f64>,
}

/// Every pad against its cone.
#[derive(Debug, Clone, PartialEq)]
pub struct ConeCheck {
    /// Pad by pad, in the grasp's order.
    pub pads: Vec<PadCone>,
    /// Every pad presses (`f_n > 0`) with `use ≤ 1`.
    pub holds: bool,
    /// The largest friction use (`0` for a grasp without pads).
    pub worst_use: f64,
}

/// The pad's force `f` (the force part of its arm's `h_k`, which it exerts on the object) and
/// moment `μ_k` about the end-effector origin `p_k`, against its cone.
fn pad_cone(pad: &PadContact, p: &Vector3<f64>, f: Vector3<f64>, mu_k: Vector3<f64>) -> PadCone {
    let n = pad.normal.into_inner();
    let f_n = f.dot(&n);
    let tangential = f - n * f_n;
    let t = tangential.norm();
    let friction_use = if f_n > 0.0 {
        t / (pad.mu * f_n)
    } else {
        f64::INFINITY
    };
    PadCone {
        arm: pad.arm,
        normal_force: f_n,
        tangential,
        friction_use,
        margin: pad.mu * f_n - t,
        moment_at_centre: mu_k - (pad.centre - p).cross(&f),
    }
}

impl<const K: usize> FrictionGrasp<K> {
    /// The cone check of the wrenches `h` the end effectors exert on the object (W, moments
    /// about each `p_k`).
    pub fn check(&self, h: &Arms<6, K>) -> ConeCheck {
        let pads: Vec<PadCone> = self
            .pads()
            .iter()
            .map(|pad| {
                let h = &h[pad.arm];
                pad_cone(
                    pad,
                    &self.origins()[pad.arm],
                    h.fixed_rows::<3>(0).into_owned(),
                    h.fixed_rows::<3>(3).into_owned(),
                )
            })
            .collect();
        let holds = pads
            .iter()
            .all(|c| c.normal_force > 0.0 && c.friction_use <= 1.0);
        let worst_use = pads.iter().fold(0.0, |w: f64, c| w.max(c.friction_use));
        ConeCheck {
            pads,
            holds,
            worst_use,
        }
    }
}
