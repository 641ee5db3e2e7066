//! Minimal spatial (6-D) algebra for the recursive algorithms, Featherstone/Pinocchio style.
//!
//! A [`Motion`] is a twist `(v, ω)`: the linear velocity of the point at the frame origin and the
//! angular velocity. A [`Force`] is a wrench `(f, n)`: force and moment about the frame origin.
//! Both are expressed in the axes of one frame; the transforms below change that frame.
//! Written by hand: the algorithms need only these few fixed-size operations on nalgebra types.

use nalgebra::{Isometry3, Vector3};

use crate::inertia::Inertia;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    pub lin: Vector3<f64>,
    pub ang: Vector3<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Force {
    pub lin: Vector3<f64>,
    pub ang: Vector3<f64>,
}

impl Motion {
    #[inline]
    pub fn zero() -> Self {
        Self {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }
    #[inline]
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            lin: self.lin * k,
            ang: self.ang * k,
        }
    }
    #[inline]
    pub fn add(&self, o: &Self) -> Self {
        Self {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
    /// Spatial cross product `self × m` (derivative of a motion vector fixed in a moving frame).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            ang: self.ang.cross(&m.ang),
        }
    }
    /// Dual cross product `self ×* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            lin: self.ang.cross(&f.lin),
            ang: self.lin.cross(&f.lin) + self.ang.cross(&f.ang),
        }
    }
    /// Power `self · f`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }
}

impl Force {
    #[inline]
    pub fn zero() -> Self {
        Self {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }
    #[inline]
    pub fn add(&self, o: &Self) -> Self {
        Self {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
}

/// A motion in child coordinates, expressed in the parent frame; `m` is the child's pose in
/// the parent.
#[inline]
pub fn act_motion(m: &Isometry3<f64>, x: &Motion) -> Motion {
    let ang = m.rotation * x.ang;
    Motion {
        lin: m.rotation * x.lin + m.translation.vector.cross(&ang),
        ang,
    }
}

/// A motion in parent coordinates, expressed in the child frame (inverse of [`act_motion`]).
#[inline]
pub fn act_inv_motion(m: &Isometry3<f64>, x: &Motion) -> Motion {
    let inv = m.rotation.inverse();
    Motion {
        lin: inv * (x.lin - m.translation.vector.cross(&x.ang)),
        ang: inv * x.ang,
    }
}

/// A force in child coordinates, expressed in the parent frame.
#[inline]
pub fn act_force(m: &Isometry3<f64>, f: &Force) -> Force {
    let lin = m.rotation * f.lin;
    Force {
        lin,
        ang: m.rotation * f.ang + m.translation.vector.cross(&lin),
    }
}

/// Momentum `I v` of a body with inertia `i` (expressed in the same frame as `v`).
#[inline]
pub fn inertia_times(i: &Inertia, v: &Motion) -> Force {
    let lin = (v.lin + v.ang.cross(&i.com)) * i.mass;
    Force {
        lin,
        ang: i.inertia * v.ang + i.com.cross(&lin),
    }
}

/// A rigid body's spatial inertia about the base origin, base axes: mass, first moment `m c` and
/// rotational inertia about the origin. These add up linearly (composite bodies).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseInertia {
    pub mass: f64,
    pub first_moment: Vector3<f64>,
    pub about_origin: nalgebra::Matrix3<f64>,
}

impl BaseInertia {
    #[inline]
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            about_origin: nalgebra::Matrix3::zeros(),
        }
    }

    /// Body `i` (inertia `body` in its own frame) at `placement` in the base.
    #[inline]
    pub fn of(body: &Inertia, placement: &Isometry3<f64>) -> Self {
        let r = *placement.rotation.to_rotation_matrix().matrix();
        let c = r * body.com + placement.translation.vector;
        Self {
            mass: body.mass,
            first_moment: c * body.mass,
            about_origin: r * body.inertia * r.transpose()
                + crate::inertia::parallel_axis(body.mass, &c),
        }
    }

    #[inline]
    pub fn add(&mut self, o: &Self) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.about_origin += o.about_origin;
    }

    /// Momentum `I v` of a motion `v` (both about the base origin): `p = m v + ω × h`,
    /// `L_O = I_O ω + h × v`.
    #[inline]
    pub fn times(&self, v: &Motion) -> Force {
        Force {
            lin: v.lin * self.mass + v.ang.cross(&self.first_moment),
            ang: self.about_origin * v.ang + self.first_moment.cross(&v.lin),
        }
    }
}
