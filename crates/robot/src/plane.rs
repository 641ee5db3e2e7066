//! The plane of motion of the planar experiments (thesis §6.4) and planar poses in it.
//!
//! A [`PlanarFrame`] fixes the plane: an origin and two orthonormal in-plane axes `x̂`,
//! `ŷ` (base frame); the normal is `n̂ = x̂ × ŷ` and planar angles are counter-clockwise
//! about `n̂`. The planar angle of an end-effector is the angle of one chosen axis of its
//! frame ([`EeAxis`]), projected on the plane, measured from `x̂`.

use nalgebra::{Isometry3, Vector2, Vector3};

/// The plane of motion: origin and in-plane axes in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarFrame {
    origin: Vector3<f64>,
    x_axis: Vector3<f64>,
    y_axis: Vector3<f64>,
}

impl PlanarFrame {
    /// A plane through `origin` spanned by `x_axis`, `y_axis` (base frame).
    ///
    /// The axes are normalised; `None` if either is (nearly) zero or if they are not
    /// orthogonal to 1e-9 after normalisation, since a skewed plane is a configuration
    /// error, not something to repair silently.
    pub fn new(origin: Vector3<f64>, x_axis: Vector3<f64>, y_axis: Vector3<f64>) -> Option<Self> {
        let x = x_axis.try_normalize(1e-12)?;
        let y = y_axis.try_normalize(1e-12)?;
        (x.dot(&y).abs() <= 1e-9).then_some(Self {
            origin,
            x_axis: x,
            y_axis: y,
        })
    }

    /// Origin of the plane, base frame.
    pub fn origin(&self) -> &Vector3<f64> {
        &self.origin
    }

    /// Planar `x̂` axis, base frame.
    pub fn x_axis(&self) -> &Vector3<f64> {
        &self.x_axis
    }

    /// Planar `ŷ` axis, base frame.
    pub fn y_axis(&self) -> &Vector3<f64> {
        &self.y_axis
    }

    /// Normal `n̂ = x̂ × ŷ`; planar angles are counter-clockwise about it.
    /// A wrench `[f; μ]` (base frame) as a planar wrench `[f_x, f_y, μ_z]`: the force on the
    /// in-plane axes and the moment about the normal.
    pub fn wrench(&self, f: &Vector3<f64>, mu: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            f.dot(&self.x_axis),
            f.dot(&self.y_axis),
            mu.dot(&self.normal()),
        )
    }

    pub fn normal(&self) -> Vector3<f64> {
        self.x_axis.cross(&self.y_axis)
    }

    /// Planar coordinates `(x, y)` of a base-frame point.
    pub fn project(&self, p: &Vector3<f64>) -> Vector2<f64> {
        let d = p - self.origin;
        Vector2::new(d.dot(&self.x_axis), d.dot(&self.y_axis))
    }

    /// Planar angle of a base-frame direction, `atan2(d·ŷ, d·x̂) ∈ (−π, π]`.
    pub fn angle_of(&self, d: &Vector3<f64>) -> f64 {
        d.dot(&self.y_axis).atan2(d.dot(&self.x_axis))
    }
}

/// The end-effector axis whose projection on the plane defines the planar angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EeAxis {
    /// `+x` of the end-effector frame.
    X,
    /// `+y` of the end-effector frame.
    Y,
    /// `+z` of the end-effector frame.
    Z,
    /// `−x` of the end-effector frame.
    NegX,
    /// `−y` of the end-effector frame.
    NegY,
    /// `−z` of the end-effector frame.
    NegZ,
}

impl EeAxis {
    /// The axis as a unit vector of the end-effector frame.
    pub fn local(self) -> Vector3<f64> {
        match self {
            EeAxis::X => Vector3::x(),
            EeAxis::Y => Vector3::y(),
            EeAxis::Z => Vector3::z(),
            EeAxis::NegX => -Vector3::x(),
            EeAxis::NegY => -Vector3::y(),
            EeAxis::NegZ => -Vector3::z(),
        }
    }
}

/// A planar pose `(x, y, ϑ)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarPose {
    /// Planar `x` coordinate.
    pub x: f64,
    /// Planar `y` coordinate.
    pub y: f64,
    /// Planar angle, counter-clockwise about the normal.
    pub theta: f64,
}

impl PlanarPose {
    /// The position `(x, y)`.
    pub fn position(&self) -> Vector2<f64> {
        Vector2::new(self.x, self.y)
    }
}

/// Planar pose of a spatial pose: the origin projected on the plane and the angle of
/// the chosen end-effector axis, `ϑ ∈ (−π, π]` (use [`unwrap_angle`] for continuity).
///
/// The out-of-plane components are discarded; for a pose that moves in the plane the
/// chosen axis should lie in it (or at least not along the normal, where the angle is
/// undefined).
pub fn planar_pose(x: &Isometry3<f64>, frame: &PlanarFrame, axis: EeAxis) -> PlanarPose {
    let p = frame.project(&x.translation.vector);
    PlanarPose {
        x: p[0],
        y: p[1],
        theta: frame.angle_of(&(x.rotation * axis.local())),
    }
}

/// `theta + 2πk` in `[reference − π, reference + π)`: the representative nearest to
/// `reference` (the lower one on a tie).
pub fn unwrap_angle(theta: f64, reference: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    theta - TAU * ((theta - reference + PI) / TAU).floor()
}
