//! Shared set-up of the control tests: the thesis' planar cell and its laws.
#![allow(dead_code)]

use std::path::PathBuf;

use control::kinetostatic_filtering::same_for_both;
use control::steady_state::compress_5mm_reference;
use control::{
    Damping, InternalForceLoop, KinetostaticFiltering, Pair, PlanarCell, PlanarLaw,
    PlanarRegulator, TaskSpaceFiltering, ThesisGains,
};
use cooperative::planar::PlanarCooperative;
use nalgebra::{Matrix3, Vector3};
use robot::planar::Elbow;

/// A deterministic sequence in [0, 1) (a 64-bit LCG; no test needs more).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−scale, scale).
    pub fn signed(&mut self, scale: f64) -> f64 {
        (2.0 * self.next() - 1.0) * scale
    }
}

/// Mass of the held object in the tests (two bronze bars and a clamp), kg.
pub const OBJECT_MASS: f64 = 3.0;

pub fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

/// The cell of `scenarios/cell.toml` (design notes §4).
pub fn thesis_cell() -> cell::Cell {
    cell::Cell::from_file(&models_dir().join("../scenarios/cell.toml"), &models_dir())
        .expect("the committed cell loads")
}

/// The planar cell of `scenarios/cell.toml`.
pub fn cell() -> PlanarCell {
    PlanarCell::from_cell(&thesis_cell()).expect("thesis cell")
}

/// The compress-5mm start, eq. (6.6): the cell's start.
pub fn compress_5mm_start() -> PlanarCooperative {
    thesis_cell().planar().unwrap().start
}

/// The compress-5mm start (6.6), elbow up on both arms.
pub fn start(cell: &PlanarCell) -> Pair<3> {
    cell.inverse_kinematics(&compress_5mm_start(), Elbow::Up)
        .expect("start reachable")
}

pub fn force_loop(kf: Matrix3<f64>, h_d: Vector3<f64>) -> InternalForceLoop<3> {
    InternalForceLoop::new(kf, h_d).unwrap()
}

pub fn joint_law(alpha: f64, fl: Option<InternalForceLoop<3>>) -> PlanarLaw {
    let mut law = KinetostaticFiltering::new(
        same_for_both(ThesisGains::joint_kp()),
        same_for_both(ThesisGains::joint_kd()),
        alpha,
    )
    .unwrap();
    law.force_loop = fl;
    PlanarLaw::JointSpace(law)
}

pub fn task_law(alpha: f64, fl: Option<InternalForceLoop<3>>) -> PlanarLaw {
    let mut law = TaskSpaceFiltering::new(
        ThesisGains::task_kp(),
        Damping::Joint(same_for_both(ThesisGains::joint_kd())),
        alpha,
    )
    .unwrap();
    law.force_loop = fl;
    PlanarLaw::TaskSpace(law)
}

/// A regulator on `controller_cell` (its dynamics are the controller's estimate) with the
/// compress-5mm reference.
pub fn compress_regulator(
    controller_cell: &PlanarCell,
    law: PlanarLaw,
    q0: &Pair<3>,
    mass_estimate: f64,
) -> PlanarRegulator {
    let mut r = PlanarRegulator::new(controller_cell.clone(), law, q0, mass_estimate).unwrap();
    r.set_reference(compress_5mm_reference(&compress_5mm_start()));
    r
}

pub fn max_abs(v: &Vector3<f64>) -> f64 {
    v.amax()
}

/// Radius of the K arms' grasp circle, m.
pub const K_ARM_RHO: f64 = 0.1;

/// `K` SMART-3 S (the thesis cell's arm 1, six joints) at 360°/`K` about the vertical line
/// through `c`, their end effectors facing it at [`K_ARM_RHO`] (`c` is that far along arm 1's
/// approach axis from its end effector at the cell's start), each at arm 1's start joints: the
/// cell of the N-arm tests and of the cost benches.
pub fn k_arms<const K: usize>() -> (control::SpatialCell<6, K>, control::grasp::Arms<6, K>) {
    use control::SpatialCell;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};
    let cell = thesis_cell();
    let arm = &cell.arms[0];
    let one =
        SpatialCell::<6, 1>::new([&arm.model], [arm.base], [&arm.braked], [arm.ee_frame]).unwrap();
    let q1 = one.from_full(&cell.start_config.q_full[..1])[0];
    let x1 = cell.start_config.ee[0];
    let c = x1.translation.vector + x1.rotation * Vector3::z() * K_ARM_RHO;
    let turn = |k: usize| {
        let about_c = Translation3::from(c)
            * UnitQuaternion::from_axis_angle(
                &Vector3::z_axis(),
                2.0 * std::f64::consts::PI * k as f64 / K as f64,
            )
            * Translation3::from(-c);
        Isometry3::from(about_c) * arm.base
    };
    let cell_k = SpatialCell::<6, K>::new(
        [&arm.model; K],
        std::array::from_fn(turn),
        [arm.braked.as_slice(); K],
        [arm.ee_frame; K],
    )
    .unwrap();
    (cell_k, [q1; K])
}
