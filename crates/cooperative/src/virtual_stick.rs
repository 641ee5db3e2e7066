//! Virtual sticks, thesis §2.1.2, eqs. (2.6)–(2.7).
//!
//! The virtual stick of arm `i` is the vector `−r_i`, rigidly attached to end-effector
//! `i`, from the origin of `T_i` to the object point `C`. Its tip frame `T_s,i` has the
//! orientation of `T_i`.

use nalgebra::{Isometry3, Matrix6, Vector3, Vector6};

/// The grasp geometry: `r_i`, base-frame vectors from the object point `C` to the origin
/// of end-effector frame `T_i`.
///
/// `r_i` changes with the orientation of end-effector `i` (the stick is fixed in `T_i`);
/// [`Grasp::rigid_rate`] gives `ṙ_i`. The same struct carries `ṙ_i` where a function asks
/// for a grasp rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grasp {
    /// `r_1`: from `C` to the origin of `T_1`, base frame.
    pub r1: Vector3<f64>,
    /// `r_2`: from `C` to the origin of `T_2`, base frame.
    pub r2: Vector3<f64>,
}

impl Grasp {
    /// A grasp from its two vectors `r_1`, `r_2` (base frame).
    pub fn new(r1: Vector3<f64>, r2: Vector3<f64>) -> Self {
        Self { r1, r2 }
    }

    /// Kinematics referred to the virtual-stick tips: `r_1 = r_2 = 0`, so `W_i = I`.
    pub fn at_sticks() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// The grasp of end-effectors at `p_1`, `p_2` on an object point at `c`:
    /// `r_i = p_i − c`.
    pub fn from_positions(p1: &Vector3<f64>, p2: &Vector3<f64>, c: &Vector3<f64>) -> Self {
        Self::new(p1 - c, p2 - c)
    }

    /// The grasp of sticks given in their end-effector frames: `s_i` goes from the origin
    /// of `T_i` to the stick tip, expressed in `T_i`, so `r_i = −R_i s_i`.
    pub fn from_sticks(
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        s1_local: &Vector3<f64>,
        s2_local: &Vector3<f64>,
    ) -> Self {
        Self::new(-(x1.rotation * s1_local), -(x2.rotation * s2_local))
    }

    /// `ṙ_i = ω_i × r_i`: the rate of the grasp vectors when each stick is rigidly
    /// attached to its end-effector, which rotates with angular velocity `ω_i`.
    pub fn rigid_rate(&self, omega1: &Vector3<f64>, omega2: &Vector3<f64>) -> Self {
        Self::new(omega1.cross(&self.r1), omega2.cross(&self.r2))
    }
}

/// `W_i = [[I, O], [S(r_i), I]]`, which moves an end-effector wrench to the stick tip,
/// eq. (2.6).
pub fn stick_transform(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut w = Matrix6::identity();
    w.fixed_view_mut::<3, 3>(3, 0).copy_from(&r.cross_matrix());
    w
}

/// `h_s,i = W_i h_i`: the wrench of end-effector `i` moved to the stick tip (the moment
/// gains `r_i × f_i`), eq. (2.6).
pub fn stick_wrench(r: &Vector3<f64>, h: &Vector6<f64>) -> Vector6<f64> {
    let f = h.fixed_rows::<3>(0);
    let mu = h.fixed_rows::<3>(3) + r.cross(&f);
    Vector6::new(f[0], f[1], f[2], mu[0], mu[1], mu[2])
}

/// `v_i = W_iᵀ v_s,i`: the end-effector twist from the stick-tip twist,
/// `ṗ_i = ṗ_s,i + ω × r_i`, eq. (2.7).
pub fn ee_twist_from_stick(r: &Vector3<f64>, v_s: &Vector6<f64>) -> Vector6<f64> {
    let w = v_s.fixed_rows::<3>(3);
    let pd = v_s.fixed_rows::<3>(0) + w.cross(r);
    Vector6::new(pd[0], pd[1], pd[2], w[0], w[1], w[2])
}

/// `v_s,i = W_i⁻ᵀ v_i`: the stick-tip twist from the end-effector twist,
/// `ṗ_s,i = ṗ_i + r_i × ω`, the inverse of eq. (2.7).
pub fn stick_twist(r: &Vector3<f64>, v: &Vector6<f64>) -> Vector6<f64> {
    let w = v.fixed_rows::<3>(3);
    let pd = v.fixed_rows::<3>(0) + r.cross(&w);
    Vector6::new(pd[0], pd[1], pd[2], w[0], w[1], w[2])
}
