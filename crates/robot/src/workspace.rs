//! Scratch buffers of the algorithms, sized once for a model so that the hot calls never
//! allocate. Results of the last call stay readable in the public fields.

use nalgebra::{DMatrix, DVector, Isometry3};

use crate::aba::AbaBody;
use crate::model::Model;
use crate::spatial::{BaseInertia, Force, Motion};

#[derive(Debug, Clone)]
pub struct Workspace {
    /// World (base-frame) pose of each body frame, from [`crate::forward_kinematics`].
    pub body_placements: Vec<Isometry3<f64>>,
    /// World pose of each model frame, from [`crate::forward_kinematics`].
    pub frame_placements: Vec<Isometry3<f64>>,
    /// Joint torques of the last [`crate::rnea`] / [`crate::gravity`] call.
    pub tau: DVector<f64>,
    /// Joint accelerations of the last [`crate::aba`] call.
    pub qdd: DVector<f64>,
    /// Mass matrix of the last [`crate::crba`] call (both triangles filled).
    pub mass_matrix: DMatrix<f64>,
    /// Coriolis matrix of the last [`crate::coriolis_matrix`] call.
    pub coriolis: DMatrix<f64>,
    pub(crate) local: Vec<Isometry3<f64>>,
    pub(crate) v: Vec<Motion>,
    pub(crate) a: Vec<Motion>,
    pub(crate) f: Vec<Force>,
    pub(crate) s_world: Vec<Motion>,
    pub(crate) v_world: Vec<Motion>,
    pub(crate) a_world: Vec<Motion>,
    pub(crate) inertia_world: Vec<BaseInertia>,
    pub(crate) aba: Vec<AbaBody>,
}

impl Workspace {
    pub fn new(model: &Model) -> Self {
        let n = model.dof();
        Self {
            body_placements: vec![Isometry3::identity(); n],
            frame_placements: vec![Isometry3::identity(); model.frames.len()],
            tau: DVector::zeros(n),
            qdd: DVector::zeros(n),
            mass_matrix: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
            local: vec![Isometry3::identity(); n],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            s_world: vec![Motion::zero(); n],
            v_world: vec![Motion::zero(); n],
            a_world: vec![Motion::zero(); n],
            inertia_world: vec![BaseInertia::zero(); n],
            aba: vec![AbaBody::zero(); n],
        }
    }
}
