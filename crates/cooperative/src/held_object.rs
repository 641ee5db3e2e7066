//! The object held by both end effectors, as the plants and the steady-state predictor see it:
//! one [`HeldObject`] trait (the wrenches from the two end-effector poses and twists, the
//! stored energy, the stiffness and its planar reduction) and the thesis' compliant object,
//! the 6-DOF linear [`Spring`]. A rigid object is not a wrench law but a constraint: the plants
//! close the chain themselves.
//!
//! Frames and signs: poses and twists `[ṗ; ω]` in W; the wrenches are those each end effector
//! exerts **on the object**, moments about its own origin.

use nalgebra::{Isometry3, Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};

use crate::planar::PlanarFrame;

/// A deformable object between the two end-effector frames.
pub trait HeldObject: std::fmt::Debug + Send + Sync {
    /// Wrenches `[h1, h2]` the end effectors exert on the object (W, moments about each
    /// end-effector origin), from their poses `x1`, `x2` and twists `v1`, `v2` (W).
    fn wrenches(
        &self,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        v1: &Vector6<f64>,
        v2: &Vector6<f64>,
    ) -> [Vector6<f64>; 2];

    /// Elastic energy stored at the poses `x1`, `x2`, J.
    fn energy(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> f64;

    /// How far the object is from its rest shape, `[δp; δθ]` in its axes.
    fn deflection(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Vector6<f64>;

    /// Stiffness about the rest pose, in the object's axes `[x, y, z, rx, ry, rz]`, N/m and
    /// N·m/rad.
    fn stiffness(&self) -> Matrix6<f64>;

    /// The planar reduction the predictor uses: the stiffness along the plane's `x`, `y` and
    /// about its normal, `diag(k_x, k_y, k_ϑ)` in the planar axes of the rest configuration.
    fn planar_stiffness(&self, plane: &PlanarFrame) -> Matrix3<f64>;
}

/// A 6-DOF linear spring–damper between the end-effector frames `T_1` and `T_2`.
///
/// Deflection, W: `δp = p2 − p1 − R1 p_r,0¹`, `δθ = R1 log(R1ᵀ R2 R_r,0¹ᵀ)` (rotation vector,
/// written so that `δθ̇ = ω2 − ω1` for any rest orientation),
/// expressed in the absolute frame `R_a = R1 R_a,0¹` (the rest absolute frame carried by arm 1,
/// so the axes never jump at ϑ_r = π). The wrench end effector 2 exerts on the object is
/// `K δ + D δ̇` (absolute axes, moment about the origin of `T_2`); end effector 1 exerts the
/// opposite force and the moment that balances it, so `W h = 0` (a massless object). Tension
/// is positive: pulling the frames apart makes `f_int = ½(f2 − f1)` point from 1 to 2.
#[derive(Debug, Clone, PartialEq)]
pub struct Spring {
    /// `K`, absolute-frame axes, translation rows first (N/m, N·m/rad).
    pub stiffness: Matrix6<f64>,
    /// `D`, the same axes (N·s/m, N·m·s/rad).
    pub damping: Matrix6<f64>,
    rest: Isometry3<f64>,
    absolute_in_1: UnitQuaternion<f64>,
    /// The absolute frame at rest, W.
    rest_absolute: UnitQuaternion<f64>,
}

impl Spring {
    /// At rest in the poses `x1`, `x2`.
    pub fn new(
        stiffness: Matrix6<f64>,
        damping: Matrix6<f64>,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
    ) -> Self {
        let absolute = crate::absolute_pose::absolute_pose(x1, x2).rotation;
        Self {
            stiffness,
            damping,
            rest: x1.inverse() * x2,
            absolute_in_1: x1.rotation.inverse() * absolute,
            rest_absolute: absolute,
        }
    }

    /// The absolute frame at rest (W): the axes of the stiffness and damping.
    pub fn rest_absolute(&self) -> UnitQuaternion<f64> {
        self.rest_absolute
    }

    fn absolute(&self, x1: &Isometry3<f64>) -> UnitQuaternion<f64> {
        x1.rotation * self.absolute_in_1
    }

    /// Deflection `δ = [δp; δθ]` in the absolute frame.
    pub fn deflection(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Vector6<f64> {
        let dp = x2.translation.vector
            - x1.translation.vector
            - x1.rotation * self.rest.translation.vector;
        let dtheta = x1.rotation
            * (x1.rotation.inverse() * x2.rotation * self.rest.rotation.inverse()).scaled_axis();
        let ra = self.absolute(x1).inverse();
        stack(&(ra * dp), &(ra * dtheta))
    }

    /// Deflection rate in the absolute frame from the end-effector twists `[ṗ; ω]` (W).
    pub fn deflection_rate(
        &self,
        x1: &Isometry3<f64>,
        v1: &Vector6<f64>,
        v2: &Vector6<f64>,
    ) -> Vector6<f64> {
        let (w1, w2) = (
            v1.fixed_rows::<3>(3).into_owned(),
            v2.fixed_rows::<3>(3).into_owned(),
        );
        let arm = x1.rotation * self.rest.translation.vector;
        let dp = v2.fixed_rows::<3>(0) - v1.fixed_rows::<3>(0) - w1.cross(&arm);
        let ra = self.absolute(x1).inverse();
        stack(&(ra * dp), &(ra * (w2 - w1)))
    }
}

impl HeldObject for Spring {
    /// Wrenches `[h1, h2]` the end effectors exert on the object (W, moments about each
    /// end-effector origin).
    fn wrenches(
        &self,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        v1: &Vector6<f64>,
        v2: &Vector6<f64>,
    ) -> [Vector6<f64>; 2] {
        let local = self.stiffness * self.deflection(x1, x2)
            + self.damping * self.deflection_rate(x1, v1, v2);
        let ra = self.absolute(x1);
        let f2 = ra * local.fixed_rows::<3>(0).into_owned();
        let m2 = ra * local.fixed_rows::<3>(3).into_owned();
        let d = x2.translation.vector - x1.translation.vector;
        [stack(&-f2, &(-m2 - d.cross(&f2))), stack(&f2, &m2)]
    }

    /// Elastic energy `½ δᵀ K δ`, J.
    fn energy(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> f64 {
        let d = self.deflection(x1, x2);
        0.5 * d.dot(&(self.stiffness * d))
    }

    fn deflection(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Vector6<f64> {
        Spring::deflection(self, x1, x2)
    }

    fn stiffness(&self) -> Matrix6<f64> {
        self.stiffness
    }

    /// The spring acts along the rest absolute frame: the planar `x`, `y` and the normal each
    /// pick the absolute axis nearest to them.
    fn planar_stiffness(&self, plane: &PlanarFrame) -> Matrix3<f64> {
        let along = |u: Vector3<f64>| {
            let local = self.rest_absolute.inverse() * u;
            (0..3)
                .max_by(|&a, &b| local[a].abs().total_cmp(&local[b].abs()))
                .expect("three axes")
        };
        let (px, py, n) = (
            along(*plane.x_axis()),
            along(*plane.y_axis()),
            along(plane.normal()),
        );
        Matrix3::from_diagonal(&Vector3::new(
            self.stiffness[(px, px)],
            self.stiffness[(py, py)],
            self.stiffness[(3 + n, 3 + n)],
        ))
    }
}

fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}
