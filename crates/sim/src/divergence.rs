//! Divergence detection, shared by both plants: a run that goes wrong stops with the time and
//! the cause instead of writing NaN.

use crate::Truth;
use crate::config::PlantConfig;

/// Why a run stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum DivergenceCause {
    /// A non-finite joint position, velocity or wrench.
    NonFinite { arm: String },
    /// A joint beyond its limit by more than the tolerance.
    JointLimit {
        arm: String,
        joint: String,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// The rigid closure opened beyond its tolerance.
    Closure { position: f64, angle: f64 },
    /// A joint held at a hard stop (within the margin of its limit) for `duration` s.
    HardStop {
        arm: String,
        joint: String,
        value: f64,
        limit: f64,
        duration: f64,
    },
    /// A joint's torque held saturated at `effort` for `duration` s.
    TorqueSaturation {
        arm: String,
        joint: String,
        effort: f64,
        duration: f64,
    },
    /// The true internal force beyond its bound, N.
    InternalForce { force: f64, limit: f64 },
    /// The arms' kinetic energy risen by `growth` J within `window` s (now `energy` J).
    EnergyGrowth {
        energy: f64,
        growth: f64,
        window: f64,
    },
    /// A contact grasp's object with a non-finite pose, twist or contact force.
    NonFiniteObject,
}

/// A diverged simulation: when and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("simulation diverged at t = {time:.4} s: {}", describe(.cause))]
pub struct Divergence {
    pub time: f64,
    pub cause: DivergenceCause,
}

fn describe(c: &DivergenceCause) -> String {
    match c {
        DivergenceCause::NonFinite { arm } => format!("non-finite state of {arm}"),
        DivergenceCause::JointLimit {
            arm,
            joint,
            value,
            lower,
            upper,
        } => {
            format!("{arm} {joint} at {value:.4}, beyond its limits [{lower}, {upper}]")
        }
        DivergenceCause::Closure { position, angle } => {
            format!("rigid closure residual {position:.3e} m, {angle:.3e} rad")
        }
        DivergenceCause::HardStop {
            arm,
            joint,
            value,
            limit,
            duration,
        } => format!(
            "runaway: {arm} {joint} against its hard stop at {limit} (q = {value:.4}) for {duration:.3} s"
        ),
        DivergenceCause::TorqueSaturation {
            arm,
            joint,
            effort,
            duration,
        } => format!("runaway: {arm} {joint} torque saturated at ±{effort} for {duration:.3} s"),
        DivergenceCause::InternalForce { force, limit } => {
            format!("runaway: internal force {force:.1} N beyond its bound {limit} N")
        }
        DivergenceCause::EnergyGrowth {
            energy,
            growth,
            window,
        } => format!(
            "runaway: the arms' kinetic energy rose by {growth:.1} J within {window} s (now {energy:.1} J)"
        ),
        DivergenceCause::NonFiniteObject => "non-finite state of the contact object".into(),
    }
}

/// Checks the state against the configuration's tolerances.
pub fn check(config: &PlantConfig, truth: &Truth) -> Result<(), Divergence> {
    let fail = |cause| {
        Err(Divergence {
            time: truth.time,
            cause,
        })
    };
    for (k, arm) in config.arms.iter().enumerate() {
        let finite = truth.q[k]
            .iter()
            .chain(truth.qd[k].iter())
            .chain(truth.wrench[k].iter())
            .all(|v| v.is_finite());
        if !finite {
            return fail(DivergenceCause::NonFinite {
                arm: arm.name.clone(),
            });
        }
        for (j, &q) in arm.model.joints.iter().zip(truth.q[k].iter()) {
            let tol = config.joint_limit_tolerance;
            if q < j.limits.lower - tol || q > j.limits.upper + tol {
                return fail(DivergenceCause::JointLimit {
                    arm: arm.name.clone(),
                    joint: j.name.clone(),
                    value: q,
                    lower: j.limits.lower,
                    upper: j.limits.upper,
                });
            }
        }
    }
    if let Some(c) = &truth.contact {
        let finite = (c.pose.translation.vector.iter())
            .chain(c.pose.rotation.coords.iter())
            .chain(c.twist.iter())
            .chain(c.pads.iter().flat_map(|p| p.wrench.iter()))
            .all(|v| v.is_finite());
        if !finite {
            return fail(DivergenceCause::NonFiniteObject);
        }
    }
    let (p, a) = truth.closure_residual;
    if !(p.is_finite() && a.is_finite())
        || p > config.closure_tolerance.0
        || a > config.closure_tolerance.1
    {
        return fail(DivergenceCause::Closure {
            position: p,
            angle: a,
        });
    }
    Ok(())
}
