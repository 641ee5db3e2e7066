//! What can make a friction-grasp problem ill-posed or infeasible: typed, never a panic.

use clarabel::solver::SolverStatus;

/// Why a friction grasp, a squeeze or a set point could not be given.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FrictionGraspError {
    /// A friction coefficient that is not positive and finite.
    #[error("pad {pad}: friction coefficient μ = {mu} must be positive and finite")]
    BadFriction { pad: usize, mu: f64 },
    /// A pad on an arm the grasp does not have.
    #[error("pad {pad} is on arm {arm}, but the grasp has {arms} arms")]
    NoSuchArm { pad: usize, arm: usize, arms: usize },
    /// Two pads on one arm: the arm's one wrench cannot be split between them.
    #[error("arm {arm} carries two pads; one pad per arm")]
    TwoPadsOnArm { arm: usize },
    /// A non-finite position, normal, load or wrench.
    #[error("non-finite input: {what}")]
    NonFinite { what: &'static str },
    /// A set-point margin outside [0, 1) or a negative normal-force floor.
    #[error("margin {margin} must lie in [0, 1) and the normal-force floor {floor} N be ≥ 0")]
    BadSpec { margin: f64, floor: f64 },
    /// The closed form of two parallel pads met another grasp.
    #[error(
        "the two-pad closed form needs exactly two pads facing each other on the line through \
         their centres ({pads} pads; n_1·n_2 = {opposition:.6}, offset off the line {offset:.3e} m)"
    )]
    NotParallelPads {
        pads: usize,
        opposition: f64,
        offset: f64,
    },
    /// An internal squeeze needs two pads at least.
    #[error("{pads} pad(s): an internal force needs two pads at least")]
    TooFewPads { pads: usize },
    /// A pad whose cone no scale of the squeeze direction reaches (the direction does not press
    /// it, or tilts its force out of the cone however hard it presses).
    #[error("pad {pad}: no scale s ≥ 0 of the squeeze direction puts its force inside the cone")]
    PadNeverHolds { pad: usize },
    /// Every pad can hold alone, but not at one common scale: `low` needs more squeeze than
    /// `high` tolerates.
    #[error(
        "no common squeeze: pad {low} needs s ≥ {needs:.6e}, pad {high} allows s ≤ {allows:.6e}"
    )]
    SqueezesConflict {
        low: usize,
        needs: f64,
        high: usize,
        allows: f64,
    },
    /// No internal force puts every pad inside its (reduced) cone: a normal that cannot
    /// contribute, or a load the pads cannot carry by friction.
    #[error(
        "no internal force keeps every pad inside its cone (the second-order-cone program is infeasible)"
    )]
    ConesInfeasible,
    /// The solver stopped without a solution or a certificate.
    #[error("the cone program's solver stopped: {status:?}")]
    Solver { status: SolverStatus },
}
