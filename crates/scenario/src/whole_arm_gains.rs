//! The gains of the laws of dimension 6 on the whole arms, worked out once when a variant is
//! compiled ([`crate::Variant::compile`]) from its resolved joint or operational controller: the
//! planar gains carried to every joint and axis, `K_f` with its torsion gain about the object's
//! axis at the start. [`crate::spatial::spatial_law`] builds the law from them, and the summary
//! and the log print them.

use control::grasp::Arms;
use control::spatial::SpatialKinematics;
use control::spatial_gains::{inertia_matched_gains, posture_gains};
use control::{ControlError, SpatialCell};
use nalgebra::{Matrix6, SMatrix, SVector, Vector3};

use crate::cell::Cell;
use crate::controllers::{ArmJointGains, ResolvedController, WholeArmGains};

/// The builds of the whole-arm laws, `(joints per arm, arms)`: two arms of six revolute joints
/// (a SMART-3 S, a UR5) or of seven (a Panda, an xArm7), three or four arms of six. Each is a
/// build of the laws at that size (`crate::spatial::SpatialSetup`'s `N`, `K`), chosen by
/// [`on_whole_arm_joints`].
pub const WHOLE_ARM_BUILDS: &[(usize, usize)] = &[(6, 2), (7, 2), (6, 3), (6, 4)];

/// The revolute joints of each arm of `cell` (its slides are braked on the whole arms) and the
/// number of arms: the same joint count for all, one of [`WHOLE_ARM_BUILDS`]; else why not.
pub fn whole_arm_joints(cell: &Cell) -> Result<(usize, usize), String> {
    let counts: Vec<usize> = (cell.arms.iter())
        .map(|a| control::spatial::revolute_joints(&a.model).count())
        .collect();
    let arms = counts.len();
    if arms < 2 {
        return Err(ControlError::ArmCount { arms }.to_string());
    }
    if let Some(k) = (1..arms).find(|&k| counts[k] != counts[0]) {
        return Err(format!(
            "arm `{}` has {} revolute joints, arm `{}` {}: the whole-arm laws take arms \
             of the same count (a cell of different arms runs the planar laws)",
            cell.arms[0].name, counts[0], cell.arms[k].name, counts[k]
        ));
    }
    let build = (counts[0], arms);
    if WHOLE_ARM_BUILDS.contains(&build) {
        Ok(build)
    } else {
        Err(format!(
            "its {arms} arms have {} revolute joints each; the whole-arm laws are built for \
             (joints, arms) in {WHOLE_ARM_BUILDS:?}",
            counts[0]
        ))
    }
}

/// `$f::<N, K>($args…)` with `N` the whole-arm joint count and `K` the number of arms of the
/// variant `$variant`'s cell ([`whole_arm_joints`]; a cell it refuses is an input error at
/// `cell`, returned by `?`): the one place that turns the counts into a build of the laws.
macro_rules! on_whole_arm_joints {
    ($variant:expr, $f:ident($($arg:expr),*)) => {{
        let variant: &$crate::Variant = $variant;
        match $crate::whole_arm_gains::whole_arm_joints(&variant.cell)
            .map_err(|e| variant.input_error("cell", e))?
        {
            (7, 2) => $f::<7, 2>($($arg),*),
            (6, 3) => $f::<6, 3>($($arg),*),
            (6, 4) => $f::<6, 4>($($arg),*),
            _ => $f::<6, 2>($($arg),*),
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
/// `blockdiag(k_f I, k_f I + (k_f,torsion − k_f) u uᵀ)`. The same on each arm's excess of
/// `K` arms; with `K > 2` arms there is no one object axis and `k_f` acts on every component.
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
/// Worked out once, when the variant is compiled ([`crate::Variant::compile`]). The
/// operational law's task gains: the absolute variables', then each relative variable's (arm
/// 2's, …, arm `K`'s), all the same carried planar relative gain.
pub fn whole_arm_gains<const N: usize, const K: usize>(
    resolved: &ResolvedController,
    cell: &Cell,
    truth: &SpatialCell<N, K>,
    q0: &Arms<N, K>,
) -> Result<WholeArmGains, (&'static str, ControlError)> {
    let axis = (K == 2).then(|| {
        let mut ws = truth.workspace();
        let mut kin = SpatialKinematics::<N, K>::zeros();
        truth.kinematics(&mut ws, q0, &mut kin);
        (kin.pose[1].translation.vector - kin.pose[0].translation.vector).normalize()
    });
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
            match axis {
                Some(axis) => force_gain(k_f, k_f_torsion, axis),
                None => Matrix6::identity() * k_f,
            }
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
            let (kp, kd) = inertia_matched_gains(truth, q0, &k_p.per_arm(arms), &k_d.per_arm(arms))
                .map_err(|e| ("cell", e))?;
            WholeArmGains {
                arms: (0..K).map(|k| arm(k, Some(&kp[k]), &kd[k], None)).collect(),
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
                inertia_matched_gains(truth, q0, &vec![[1.0; 3]; arms], &k_d_joint.per_arm(arms))
                    .map_err(|e| ("cell", e))?;
            let kn = (N > 6).then(|| posture_gains(truth, q0, &kd));
            WholeArmGains {
                arms: (0..K)
                    .map(|k| arm(k, None, &kd[k], kn.as_ref().map(|kn| &kn[k])))
                    .collect(),
                k_p_task: (0..K)
                    .map(|k| if k == 0 { k_p_absolute } else { k_p_relative })
                    .map(|g| diagonal(&spatial_task_gain(&g)))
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
