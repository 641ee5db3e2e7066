//! The gains of the laws of dimension 6 on the whole arms, worked out once when a variant is
//! compiled ([`crate::Variant::compile`]) from its resolved joint or operational controller: the
//! planar gains carried to every joint and axis, `K_f` with its torsion gain about the object's
//! axis at the start. [`crate::spatial::spatial_law`] builds the law from them, and the summary
//! and the log print them.

use control::spatial::SpatialKinematics;
use control::spatial_gains::{inertia_matched_gains, posture_gains};
use control::{ControlError, Pair, SpatialCell};
use nalgebra::{Matrix6, SMatrix, SVector, Vector3};

use crate::cell::Cell;
use crate::controllers::{ArmJointGains, ResolvedController, WholeArmGains};

/// The joint counts the whole-arm runs are built for: six (a SMART-3 S, a UR5), seven (a Panda,
/// an xArm7). Each is a build of the laws at that size (`crate::spatial::SpatialSetup`'s `N`),
/// chosen by [`on_whole_arm_joints`].
pub const WHOLE_ARM_JOINTS: &[usize] = &[6, 7];

/// The revolute joints of each arm of `cell` (its slides are braked on the whole arms): the
/// same count for both, one of [`WHOLE_ARM_JOINTS`]; else why not.
pub fn whole_arm_joints(cell: &Cell) -> Result<usize, String> {
    let counts: Vec<usize> = (cell.arms.iter())
        .map(|a| control::spatial::revolute_joints(&a.model).count())
        .collect();
    match counts.as_slice() {
        [a, b] if a == b && WHOLE_ARM_JOINTS.contains(a) => Ok(*a),
        [a, b] if a == b => Err(format!(
            "its arms have {a} revolute joints; the whole-arm laws are built for {WHOLE_ARM_JOINTS:?}"
        )),
        [a, b] => Err(format!(
            "arm `{}` has {a} revolute joints, arm `{}` {b}: the whole-arm laws take two arms \
             of the same count (a cell of different arms runs the planar laws)",
            cell.arms[0].name, cell.arms[1].name
        )),
        _ => Err(ControlError::ArmCount { arms: counts.len() }.to_string()),
    }
}

/// `$f::<N>($args…)` with `N` the whole-arm joint count of the variant `$variant`'s cell
/// ([`whole_arm_joints`]; a cell it refuses is an input error at `cell`, returned by `?`): the
/// one place that turns the count into a build of the laws.
macro_rules! on_whole_arm_joints {
    ($variant:expr, $f:ident($($arg:expr),*)) => {{
        let variant: &$crate::Variant = $variant;
        match $crate::whole_arm_gains::whole_arm_joints(&variant.cell)
            .map_err(|e| variant.input_error("cell", e))?
        {
            7 => $f::<7>($($arg),*),
            _ => $f::<6>($($arg),*),
        }
    }};
}
pub(crate) use on_whole_arm_joints;

/// The operational-space orientation gains about the two axes out of the thesis' plane (W's `y`,
/// `z`), as a fraction of the planar orientation gain (which stays about the plane's normal).
/// Chosen, not in the thesis: those rotations are made mostly by the wrist rolls (joints 4 and 6,
/// 35 N·m), and the planar 130e3 N·m asks arm 2's joint 6 for more than its torque from
/// 2.7e-4 rad of absolute orientation error on — in spatial-abs-move it stays saturated and the
/// α = 1 law never settles. Measured over {1, 0.3, 0.1, 0.03}: 0.3 is the largest at which every
/// operational variant of spatial-squeeze and spatial-abs-move settles on the 6-D predictor; the
/// sampled loop keeps ρ = 0.984 (`run-scenario stability spatial-squeeze`).
pub const OUT_OF_PLANE_ORIENTATION: f64 = 0.3;

/// A planar `[x, y, ϑ]` task gain carried to the spatial axes (W): the plane's `x`, `y` (W's `y`,
/// `z`) keep theirs, the normal (W's `x`) takes the plane's `x` (the thesis' position gains are
/// isotropic: 130e3, 70e3 N/m); the orientation gain about the plane's normal (W's `x`), and
/// [`OUT_OF_PLANE_ORIENTATION`] of it about W's `y` and `z`.
pub fn spatial_task_gain(planar: &[f64; 3]) -> Matrix6<f64> {
    let out = planar[2] * OUT_OF_PLANE_ORIENTATION;
    Matrix6::from_diagonal(&SVector::<f64, 6>::from([
        planar[0], planar[0], planar[1], planar[2], out, out,
    ]))
}

/// `K_f` of the whole arms' loop (W): `k_f` on the forces and on the moments across `axis`,
/// `k_f_torsion` (the resolved one; `k_f` without) on the moment about it:
/// `blockdiag(k_f I, k_f I + (k_f,torsion − k_f) u uᵀ)`.
fn force_gain(k_f: f64, k_f_torsion: Option<f64>, axis: Vector3<f64>) -> Matrix6<f64> {
    let mut k = Matrix6::identity() * k_f;
    let torsion = (k_f_torsion.unwrap_or(k_f) - k_f) * axis * axis.transpose();
    let moments = k.fixed_view::<3, 3>(3, 3) + torsion;
    k.fixed_view_mut::<3, 3>(3, 3).copy_from(&moments);
    k
}

/// The gains of the 6-D law of a resolved joint or operational controller on the true spatial
/// cell `truth` (of the cell `cell`, `N` joints per arm) at `q0`: the planar joint gains on the
/// planar joints and their inertia-matched values on the others ([`inertia_matched_gains`]), the
/// operational law's task gains ([`spatial_task_gain`]) and on redundant arms its posture
/// stiffness ([`posture_gains`]), `K_f` of [`force_gain`] about the object's axis at `q0`.
/// Worked out once, when the variant is compiled ([`crate::Variant::compile`]).
pub fn whole_arm_gains<const N: usize>(
    resolved: &ResolvedController,
    cell: &Cell,
    truth: &SpatialCell<N>,
    q0: &Pair<N>,
) -> Result<WholeArmGains, (&'static str, ControlError)> {
    let axis = {
        let mut ws = truth.workspace();
        let mut kin = SpatialKinematics::<N>::zeros();
        truth.kinematics(&mut ws, q0, &mut kin);
        (kin.pose[1].translation.vector - kin.pose[0].translation.vector).normalize()
    };
    let diagonal = |m: &Matrix6<f64>| -> [f64; 6] { std::array::from_fn(|i| m[(i, i)]) };
    let joints = |m: &SMatrix<f64, N, N>| -> Vec<f64> { (0..N).map(|i| m[(i, i)]).collect() };
    let arm = |k: usize,
               kp: Option<&SMatrix<f64, N, N>>,
               kd: &SMatrix<f64, N, N>,
               kn: Option<&SMatrix<f64, N, N>>| ArmJointGains {
        arm: cell.arms[k].name.clone(),
        joints: truth.arms[k]
            .model
            .joints
            .iter()
            .map(|j| j.name.clone())
            .collect(),
        k_p: kp.map_or_else(Vec::new, joints),
        k_d: joints(kd),
        k_n: kn.map_or_else(Vec::new, joints),
    };
    let k_f_matrix = |on: bool, k_f: f64, k_f_torsion: Option<f64>| {
        let k = if on {
            force_gain(k_f, k_f_torsion, axis)
        } else {
            Matrix6::zeros()
        };
        std::array::from_fn(|i| std::array::from_fn(|j| k[(i, j)]))
    };
    Ok(match *resolved {
        ResolvedController::Joint {
            ref k_p,
            ref k_d,
            k_f,
            k_f_torsion,
            force_loop: on,
            ..
        } => {
            let arms = truth.arms.len();
            let (kp, kd) = inertia_matched_gains(truth, q0, &k_p.per_arm(arms), &k_d.per_arm(arms));
            WholeArmGains {
                arms: (0..2).map(|k| arm(k, Some(&kp[k]), &kd[k], None)).collect(),
                k_p_task: Vec::new(),
                k_f_matrix: k_f_matrix(on, k_f, k_f_torsion),
            }
        }
        ResolvedController::Operational {
            k_p_absolute,
            k_p_relative,
            ref k_d_joint,
            k_f,
            k_f_torsion,
            force_loop: on,
            ..
        } => {
            let arms = truth.arms.len();
            let (_, kd) =
                inertia_matched_gains(truth, q0, &vec![[1.0; 3]; arms], &k_d_joint.per_arm(arms));
            let kn = (N > 6).then(|| posture_gains(truth, q0, &kd));
            WholeArmGains {
                arms: (0..2)
                    .map(|k| arm(k, None, &kd[k], kn.as_ref().map(|kn| &kn[k])))
                    .collect(),
                k_p_task: [k_p_absolute, k_p_relative]
                    .iter()
                    .map(|g| diagonal(&spatial_task_gain(g)))
                    .collect(),
                k_f_matrix: k_f_matrix(on, k_f, k_f_torsion),
            }
        }
        _ => return Err(not_whole_arms()),
    })
}

pub(crate) fn not_whole_arms() -> (&'static str, ControlError) {
    (
        "controller.kind",
        ControlError::BadParameter {
            name: "spatial law of a controller other than joint or operational",
            value: f64::NAN,
        },
    )
}
