//! Composite-rigid-body algorithm: the joint-space mass matrix `M(q)` of eq. (2.50), with the
//! reflected motor inertia on its diagonal.

use nalgebra::DMatrix;

use crate::spatial::{act_force, inertia_times};
use crate::{Model, Workspace};

/// Mass matrix at `q`, stored (both triangles) in `ws.mass_matrix`.
pub fn crba<'w>(model: &Model, ws: &'w mut Workspace, q: &[f64]) -> &'w DMatrix<f64> {
    let n = model.dof();
    for (i, joint) in model.joints.iter().enumerate() {
        ws.local[i] = joint.local_placement(q[i]);
    }
    // Composite inertia of the subtree of body i, in body i's frame: a rigid body itself.
    let mut composite = model.joints[n - 1].body;
    for i in (0..n).rev() {
        if i < n - 1 {
            composite = model.joints[i]
                .body
                .combined(&composite.transformed(&ws.local[i + 1]));
        }
        let si = crate::joint_motion_subspace(&model.joints[i]);
        let mut f = inertia_times(&composite, &si);
        ws.mass_matrix[(i, i)] = si.dot(&f) + model.joints[i].armature;
        for j in (0..i).rev() {
            f = act_force(&ws.local[j + 1], &f);
            let m = crate::joint_motion_subspace(&model.joints[j]).dot(&f);
            ws.mass_matrix[(i, j)] = m;
            ws.mass_matrix[(j, i)] = m;
        }
    }
    &ws.mass_matrix
}
