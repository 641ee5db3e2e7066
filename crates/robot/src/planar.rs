//! The planar 3R arm of the regulation experiments (joints 2, 3, 5 free, their axes parallel):
//! planar forward kinematics and analytic inverse kinematics, elbow up and down.
//!
//! The plane, planar poses and angles are those of [`crate::plane`]: a
//! [`PlanarFrame`] (origin, planar `x` and `y` in the world, angles counter-clockwise about the
//! normal `x × y`) and the angle of a chosen end-effector axis ([`EeAxis`]; the approach axis `z`
//! in the thesis' cell).

use crate::plane::{EeAxis, PlanarFrame, PlanarPose, unwrap_angle};
use nalgebra::{Isometry3, Vector2};

use crate::error::RobotError;
use crate::model::{JointKind, Model};
use crate::{Workspace, forward_kinematics};

/// Which of the two inverse-kinematics branches: the middle joint above (`Up`) or below
/// (`Down`) the line from the first to the third joint axis, "above" meaning larger planar `y`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Elbow {
    Up,
    Down,
}

/// Constant parameters of a planar 3R arm, read off a 3-DOF model at `q = 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarArm {
    pub plane: PlanarFrame,
    /// `+1` where a joint axis points along the plane normal, `−1` against it.
    signs: [f64; 3],
    /// Planar positions of the three axes and of the end-effector frame at `q = 0`.
    axes: [Vector2<f64>; 3],
    tip: Vector2<f64>,
    tip_angle: f64,
}

impl PlanarArm {
    /// `model` must have exactly three revolute joints with axes parallel to the plane normal;
    /// `base` places the model's base in the world; `frame` is the end-effector frame and
    /// `tip_axis` the axis of that frame whose planar angle is `ϑ`.
    pub fn new(
        model: &Model,
        base: &Isometry3<f64>,
        frame: &str,
        tip_axis: EeAxis,
        plane: PlanarFrame,
    ) -> Result<Self, RobotError> {
        if model.dof() != 3 || model.joints.iter().any(|j| j.kind != JointKind::Revolute) {
            return Err(RobotError::NotPlanar(format!(
                "need 3 revolute joints, `{}` has {}",
                model.name,
                model.dof()
            )));
        }
        let f = model
            .frame_index(frame)
            .ok_or_else(|| RobotError::UnknownFrame(frame.to_string()))?;
        let n = plane.normal();
        let mut ws = Workspace::new(model);
        forward_kinematics(model, &mut ws, &[0.0; 3]);
        let mut signs = [0.0; 3];
        let mut axes = [Vector2::zeros(); 3];
        for k in 0..3 {
            let m = base * ws.body_placements[k];
            let z = m.rotation * model.joints[k].axis.into_inner();
            if z.cross(&n).norm() > 1e-9 {
                return Err(RobotError::NotPlanar(format!(
                    "axis of `{}` is not normal to the plane",
                    model.joints[k].name
                )));
            }
            signs[k] = z.dot(&n).signum();
            axes[k] = plane.project(&m.translation.vector);
        }
        let tip = base * ws.frame_placements[f];
        let dir = tip.rotation * tip_axis.local();
        if dir.dot(&n).abs() > 1e-9 {
            return Err(RobotError::NotPlanar(
                "the tip axis is not in the plane".into(),
            ));
        }
        Ok(Self {
            plane,
            signs,
            axes,
            tip: plane.project(&tip.translation.vector),
            tip_angle: plane.angle_of(&dir),
        })
    }

    /// Planar pose of the end effector at joint positions `q`.
    pub fn forward(&self, q: &[f64; 3]) -> PlanarPose {
        let u = [
            self.signs[0] * q[0],
            self.signs[1] * q[1],
            self.signs[2] * q[2],
        ];
        let [p1, p2, p3] = self.axes;
        let position = p1
            + rot(u[0]) * (p2 - p1)
            + rot(u[0] + u[1]) * (p3 - p2)
            + rot(u[0] + u[1] + u[2]) * (self.tip - p3);
        PlanarPose {
            x: position.x,
            y: position.y,
            theta: wrap(self.tip_angle + u[0] + u[1] + u[2]),
        }
    }

    /// Joint positions reaching `pose` on the chosen branch (angles wrapped to [−π, π)).
    pub fn inverse(&self, pose: &PlanarPose, elbow: Elbow) -> Result<[f64; 3], RobotError> {
        let [p1, p2, p3] = self.axes;
        let total = pose.theta - self.tip_angle;
        let wrist = pose.position() - rot(total) * (self.tip - p3);
        let (a, b) = (p2 - p1, p3 - p2);
        let (l1, l2) = (a.norm(), b.norm());
        let d = wrist - p1;
        let c = (d.norm_squared() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if c.is_nan() || c.abs() > 1.0 + 1e-12 {
            return Err(RobotError::Unreachable(format!(
                "wrist at distance {:.6} m from the shoulder, reach is [{:.6}, {:.6}] m",
                d.norm(),
                (l1 - l2).abs(),
                l1 + l2
            )));
        }
        // γ: angle from the first link to the second; the elbow is above the shoulder–wrist line
        // when the sign of γ is opposite to that of the line's planar x direction.
        let toward = if d.x >= 0.0 { 1.0 } else { -1.0 };
        let gamma = match elbow {
            Elbow::Up => -toward * c.clamp(-1.0, 1.0).acos(),
            Elbow::Down => toward * c.clamp(-1.0, 1.0).acos(),
        };
        let beta1 = d.y.atan2(d.x) - (l2 * gamma.sin()).atan2(l1 + l2 * gamma.cos());
        let u1 = beta1 - a.y.atan2(a.x);
        let u2 = beta1 + gamma - b.y.atan2(b.x) - u1;
        let u3 = total - u1 - u2;
        Ok([
            wrap(u1) * self.signs[0],
            wrap(u2) * self.signs[1],
            wrap(u3) * self.signs[2],
        ])
    }

    /// Planar position of the middle (elbow) joint axis at `q`.
    pub fn elbow_position(&self, q: &[f64; 3]) -> Vector2<f64> {
        let [p1, p2, _] = self.axes;
        p1 + rot(self.signs[0] * q[0]) * (p2 - p1)
    }

    /// Planar position of the first (shoulder) joint axis.
    pub fn shoulder_position(&self) -> Vector2<f64> {
        self.axes[0]
    }

    /// Planar position of the third (wrist) joint axis at `q`.
    pub fn wrist_position(&self, q: &[f64; 3]) -> Vector2<f64> {
        let [p1, p2, p3] = self.axes;
        let u = [self.signs[0] * q[0], self.signs[1] * q[1]];
        p1 + rot(u[0]) * (p2 - p1) + rot(u[0] + u[1]) * (p3 - p2)
    }
}

fn rot(a: f64) -> nalgebra::Matrix2<f64> {
    let (s, c) = a.sin_cos();
    nalgebra::Matrix2::new(c, -s, s, c)
}

/// Angle wrapped to [−π, π).
pub fn wrap(a: f64) -> f64 {
    unwrap_angle(a, 0.0)
}
