//! The beam condensed onto its grasps as a massless [`HeldObject`]: the 6-DOF spring of the
//! beam's end-to-end stiffness ([`Condensed::end_to_end`]) plus the grasps' reactions to the
//! beam's weight. Statically it is the beam (exactly, for small deflections); it has no modes.
//! The predictor and the "same steady state with the condensed spring" check use it.

use cooperative::absolute_pose::absolute_pose;
use cooperative::held_object::{HeldObject, Spring};
use cooperative::planar::PlanarFrame;
use nalgebra::{Isometry3, Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};

use crate::chain::Beam;
use crate::dynamics::{beam_frame, blockdiag};
use crate::statics::{Condensed, condense};

/// The condensed beam between two end effectors.
#[derive(Debug, Clone)]
pub struct CondensedBeam {
    /// The spring of the end-to-end stiffness, its gains turned into the spring's absolute axes.
    pub spring: Spring,
    pub condensed: Condensed,
    /// Gravity, W.
    pub gravity: Vector3<f64>,
    /// Beam axes in end effector 1's frame.
    beam_in_ee1: UnitQuaternion<f64>,
    mass: f64,
}

impl CondensedBeam {
    /// At rest between `x1` and `x2`, with the beam's damping condensed the same way
    /// (`D = β K_c`, stiffness-proportional like the beam's joints).
    pub fn new(
        beam: &Beam,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        gravity: Vector3<f64>,
    ) -> Self {
        let condensed = condense(beam);
        let frame = beam_frame(x1, x2);
        let absolute = absolute_pose(x1, x2).rotation;
        // Beam axes → the spring's absolute axes.
        let t = blockdiag(
            (absolute.inverse() * frame.rotation)
                .to_rotation_matrix()
                .matrix(),
        );
        let k = t * condensed.end_to_end() * t.transpose();
        let k = (k + k.transpose()) * 0.5;
        Self {
            spring: Spring::new(k, k * beam.beta, x1, x2),
            beam_in_ee1: x1.rotation.inverse() * frame.rotation,
            condensed,
            gravity,
            mass: beam.mass(),
        }
    }

    /// The beam's mass, kg (its weight is in the wrenches; it has no inertia here).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The grasps' reactions to the weight at the current pose of end effector 1 (W, moments
    /// about each end-effector origin).
    pub fn weight_wrenches(&self, x1: &Isometry3<f64>) -> [Vector6<f64>; 2] {
        let r = x1.rotation * self.beam_in_ee1;
        let local = self
            .condensed
            .weight_reactions(&(r.inverse() * self.gravity));
        let rb = blockdiag(r.to_rotation_matrix().matrix());
        [rb * local[0], rb * local[1]]
    }
}

impl HeldObject for CondensedBeam {
    fn wrenches(
        &self,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        v1: &Vector6<f64>,
        v2: &Vector6<f64>,
    ) -> [Vector6<f64>; 2] {
        let h = self.spring.wrenches(x1, x2, v1, v2);
        let w = self.weight_wrenches(x1);
        [h[0] + w[0], h[1] + w[1]]
    }

    fn energy(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> f64 {
        self.spring.energy(x1, x2)
    }

    fn deflection(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Vector6<f64> {
        self.spring.deflection(x1, x2)
    }

    fn stiffness(&self) -> Matrix6<f64> {
        self.spring.stiffness
    }

    /// The in-plane block of the condensed stiffness: rows and columns `[x, y]` of the
    /// translation and the normal of the rotation, in the planar axes (full, not diagonal: a
    /// beam couples its lateral deflection with its rotation).
    fn planar_stiffness(&self, plane: &PlanarFrame) -> Matrix3<f64> {
        // The spring's absolute axes at rest, W.
        let absolute = self.spring.rest_absolute();
        let kw = {
            let r = blockdiag(absolute.to_rotation_matrix().matrix());
            r * self.spring.stiffness * r.transpose()
        };
        let mut p = nalgebra::SMatrix::<f64, 3, 6>::zeros();
        p.fixed_view_mut::<1, 3>(0, 0)
            .copy_from(&plane.x_axis().transpose());
        p.fixed_view_mut::<1, 3>(1, 0)
            .copy_from(&plane.y_axis().transpose());
        p.fixed_view_mut::<1, 3>(2, 3)
            .copy_from(&plane.normal().transpose());
        p * kw * p.transpose()
    }
}
