//! The robot-side kinematics of one arm placed in the world: end-effector pose and W-aligned
//! Jacobian from the `robot` crate, shared by both plants (and their tests).

use nalgebra::{Isometry3, Matrix6xX, Vector3, Vector6};
use robot::{Model, Workspace, forward_kinematics_bodies, frame_jacobian, update_frame_placement};

use crate::config::ArmPlant;

/// One arm's model (its gravity set to W's gravity in its base frame), scratch buffers, and
/// the end-effector Jacobian of the last [`ArmKinematics::update`], rotated into W.
#[derive(Debug, Clone)]
pub struct ArmKinematics {
    pub model: Model,
    pub ws: Workspace,
    pub base: Isometry3<f64>,
    pub ee: usize,
    pub jac: Matrix6xX<f64>,
}

impl ArmKinematics {
    pub fn new(arm: &ArmPlant, gravity: &Vector3<f64>) -> Self {
        let mut model = arm.model.clone();
        model.gravity = arm.base.rotation.inverse() * gravity;
        Self {
            ws: Workspace::new(&model),
            jac: Matrix6xX::zeros(model.dof()),
            base: arm.base,
            ee: arm.ee_frame,
            model,
        }
    }

    /// Forward kinematics and the end-effector Jacobian at `q`; returns the end-effector pose
    /// in W.
    pub fn update(&mut self, q: &[f64]) -> Isometry3<f64> {
        let x = self.pose(q);
        frame_jacobian(&self.model, &self.ws, self.ee, &mut self.jac);
        let r = self.base.rotation;
        for c in 0..self.jac.ncols() {
            let lin = r * self.jac.fixed_view::<3, 1>(0, c).into_owned();
            let ang = r * self.jac.fixed_view::<3, 1>(3, c).into_owned();
            self.jac.fixed_view_mut::<3, 1>(0, c).copy_from(&lin);
            self.jac.fixed_view_mut::<3, 1>(3, c).copy_from(&ang);
        }
        x
    }

    /// The end-effector pose in W at `q` only (the bodies' placements and the end-effector
    /// frame's; the Jacobian is left as it was).
    pub fn pose(&mut self, q: &[f64]) -> Isometry3<f64> {
        forward_kinematics_bodies(&self.model, &mut self.ws, q);
        self.base * update_frame_placement(&self.model, &mut self.ws, self.ee)
    }

    /// End-effector twist `[ṗ; ω]` (W) from the Jacobian of the last update.
    pub fn twist(&self, qd: &[f64]) -> Vector6<f64> {
        let mut v = Vector6::zeros();
        for (c, &w) in qd.iter().enumerate() {
            v += self.jac.column(c) * w;
        }
        v
    }

    /// Gravity torques `g(q)`.
    pub fn gravity(&mut self, q: &[f64]) -> nalgebra::DVector<f64> {
        robot::gravity(&self.model, &mut self.ws, q).clone()
    }

    /// Kinetic energy `½ q̇ᵀ M q̇`.
    pub fn kinetic_energy(&mut self, q: &[f64], qd: &[f64]) -> f64 {
        robot::kinetic_energy(&self.model, &mut self.ws, q, qd)
    }
}
