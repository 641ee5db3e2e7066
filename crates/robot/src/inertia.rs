//! Rigid-body inertia: mass, centre of mass and rotational inertia, and how they combine.

use nalgebra::{Isometry3, Matrix3, Vector3};

/// Mass properties of a rigid body, in the frame of the body that carries it.
///
/// `com` is the centre of mass in that frame; `inertia` is the rotational inertia **about the
/// centre of mass**, with the axes of that frame (kg·m²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

impl Inertia {
    /// The body with no mass.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// The same body seen from a parent frame, where `placement` is the pose of the body's
    /// frame in the parent frame.
    pub fn transformed(&self, placement: &Isometry3<f64>) -> Self {
        let r = placement.rotation.to_rotation_matrix();
        Self {
            mass: self.mass,
            com: placement.transform_point(&self.com.into()).coords,
            inertia: r.matrix() * self.inertia * r.matrix().transpose(),
        }
    }

    /// Sum of two bodies expressed in the same frame (parallel-axis theorem).
    pub fn combined(&self, other: &Self) -> Self {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return Self::zero();
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &Self| b.inertia + parallel_axis(b.mass, &(b.com - com));
        Self {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }
}

/// Steiner term: inertia of a point mass `m` at offset `d`, `m (|d|² I − d dᵀ)`.
#[inline]
pub fn parallel_axis(m: f64, d: &Vector3<f64>) -> Matrix3<f64> {
    m * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
}

/// Checks that an inertia tensor is physical: symmetric, positive definite and satisfying the
/// triangle inequality of its principal moments. Returns the reason when it is not.
pub fn check_rotational_inertia(i: &Matrix3<f64>) -> Result<(), String> {
    let scale = i.abs().max().max(f64::MIN_POSITIVE);
    if (i - i.transpose()).abs().max() > 1e-12 * scale {
        return Err("not symmetric".into());
    }
    let eig = i.symmetric_eigenvalues();
    let (lo, hi) = (eig.min(), eig.max());
    if lo.is_nan() || lo <= 0.0 {
        return Err(format!(
            "not positive definite (principal moments {:.6e}, {:.6e}, {:.6e} kg·m²)",
            eig[0], eig[1], eig[2]
        ));
    }
    let sum = eig.sum();
    if hi > sum - hi + 1e-12 * scale {
        return Err(format!(
            "principal moments {:.6e}, {:.6e}, {:.6e} kg·m² violate the triangle inequality",
            eig[0], eig[1], eig[2]
        ));
    }
    Ok(())
}
