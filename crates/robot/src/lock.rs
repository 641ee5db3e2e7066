//! Braked joints: the sub-model in which some joints are held at given positions (the planar
//! 3-DOF arms of the regulation experiments keep joints 2, 3 and 5 free).

use nalgebra::Isometry3;

use crate::error::RobotError;
use crate::inertia::Inertia;
use crate::model::{Frame, Model};

/// The model with the joints `locked` (index, position) turned into rigid connections: each
/// locked body merges into the nearest free ancestor (or the base). Frames are kept, re-attached
/// to the body that now carries them.
pub fn lock_joints(model: &Model, locked: &[(usize, f64)]) -> Result<Model, RobotError> {
    let n = model.dof();
    let mut value = vec![None; n];
    for &(i, q) in locked {
        if i >= n {
            return Err(RobotError::UnknownJoint(format!(
                "index {i} (model has {n} joints)"
            )));
        }
        if !q.is_finite() {
            return Err(RobotError::BadConfiguration(format!(
                "joint `{}` locked at {q}",
                model.joints[i].name
            )));
        }
        value[i] = Some(q);
    }
    let mut out = Model {
        joints: Vec::new(),
        frames: Vec::new(),
        ..model.clone()
    };
    // For each original body: the new body holding it and its pose in that body's frame.
    let mut holder: Vec<(Option<usize>, Isometry3<f64>)> = Vec::with_capacity(n);
    let mut current: (Option<usize>, Isometry3<f64>) = (None, Isometry3::identity());
    for (i, joint) in model.joints.iter().enumerate() {
        match value[i] {
            Some(q) => {
                let x = current.1 * joint.local_placement(q);
                let body = joint.body.transformed(&x);
                match current.0 {
                    Some(b) => merge(&mut out.joints[b].body, &body),
                    None => merge(&mut out.base_body, &body),
                }
                current = (current.0, x);
            }
            None => {
                let mut j = joint.clone();
                j.placement = current.1 * joint.placement;
                out.joints.push(j);
                current = (Some(out.joints.len() - 1), Isometry3::identity());
            }
        }
        holder.push(current);
    }
    out.frames = model
        .frames
        .iter()
        .map(|f| match f.body {
            None => f.clone(),
            Some(b) => Frame {
                name: f.name.clone(),
                body: holder[b].0,
                placement: holder[b].1 * f.placement,
            },
        })
        .collect();
    Ok(out)
}

fn merge(into: &mut Inertia, body: &Inertia) {
    *into = into.combined(body);
}
