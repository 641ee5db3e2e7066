//! `Model`: one arm model (a URDF generated from the DH tables, or any URDF), with the
//! algorithms of `run-scenario model`: the same conventions, the same functions.

use std::path::PathBuf;

use nalgebra::Matrix6xX;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use robot::{Workspace, crba, forward_kinematics, frame_jacobian, gravity, rnea};

use crate::convert::{array2, dmatrix_out, vec_out, vector};
use crate::errors::{from_cli, input};

/// A robot model. `q`, `qd`, `qdd` are the joints in chain order (rad; m for a slide).
#[pyclass(frozen, module = "coop_testbed")]
pub struct Model {
    model: robot::Model,
    path: PathBuf,
    /// The frame `fk` and `jacobian` take by default: `ee`, or an arm file's tip.
    default_frame: String,
    urdf: PathBuf,
}

impl Model {
    fn joints(&self, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
        let n = self.model.dof();
        vector(obj, n, what).map_err(|e| {
            input(format!(
                "{} (`{}` has {n} joints: {})",
                e.value(obj.py()),
                self.model.name,
                self.model.joint_names().join(", ")
            ))
        })
    }

    /// The frames placed at `q`, and the index of `frame`.
    fn placed(&self, q: &Bound<'_, PyAny>, frame: &str) -> PyResult<(Workspace, usize)> {
        let q = self.joints(q, "q")?;
        let f = self.frame(frame)?;
        let mut ws = Workspace::new(&self.model);
        forward_kinematics(&self.model, &mut ws, &q);
        Ok((ws, f))
    }

    fn frame(&self, frame: &str) -> PyResult<usize> {
        self.model.frame_index(frame).ok_or_else(|| {
            let names: Vec<&str> = self.model.frames.iter().map(|f| f.name.as_str()).collect();
            input(format!(
                "frame: `{frame}` is not a frame of `{}` (frames: {})",
                self.model.name,
                names.join(", ")
            ))
        })
    }
}

#[pymethods]
impl Model {
    /// A model by name (`"smart3s_6ax"`, `"smart3s_7ax"`: `models/<name>.urdf`; `"panda"`,
    /// `"ur5"`, `"xarm7"`: the arm files `models/<name>/arm.toml`) or a path to a URDF or an arm
    /// file.
    #[staticmethod]
    fn load(robot: &str) -> PyResult<Self> {
        let (robot::LoadedModel { model, urdf, tip }, path) =
            runner::paths::load_model(robot).map_err(from_cli)?;
        let default_frame = match tip {
            Some(t) if model.frame_index("ee").is_none() => t,
            _ => "ee".into(),
        };
        Ok(Self {
            model,
            path,
            default_frame,
            urdf,
        })
    }

    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model
            .joint_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    #[getter]
    fn frames(&self) -> Vec<String> {
        self.model.frames.iter().map(|f| f.name.clone()).collect()
    }

    /// The file the model was read from: a URDF, or an arm file (`arm.toml`).
    #[getter]
    fn path(&self) -> String {
        self.path.display().to_string()
    }

    /// The URDF of the model (an arm file's `urdf`).
    #[getter]
    fn urdf(&self) -> String {
        self.urdf.display().to_string()
    }

    /// The frame `fk` and `jacobian` use when none is given: `ee`, or the arm file's tip.
    #[getter]
    fn default_frame(&self) -> &str {
        &self.default_frame
    }

    /// The 4×4 homogeneous pose of `frame` (default [`Self::default_frame`]) in the base frame.
    #[pyo3(signature = (q, frame = None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (ws, f) = self.placed(q, frame.unwrap_or(&self.default_frame))?;
        let h = ws.frame_placements[f].to_homogeneous();
        Ok(array2(py, 4, 4, |i, k| h[(i, k)]))
    }

    /// The 6×n geometric Jacobian of `frame` (default [`Self::default_frame`]): world-aligned,
    /// linear rows first.
    #[pyo3(signature = (q, frame = None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (ws, f) = self.placed(q, frame.unwrap_or(&self.default_frame))?;
        let mut j = Matrix6xX::zeros(self.model.dof());
        frame_jacobian(&self.model, &ws, f, &mut j);
        Ok(array2(py, 6, self.model.dof(), |i, k| j[(i, k)]))
    }

    /// Gravity torques g(q) (N·m; N for a slide), eq. (2.50).
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.joints(q, "q")?;
        let mut ws = Workspace::new(&self.model);
        let g = gravity(&self.model, &mut ws, &q);
        Ok(vec_out(py, g.iter().copied().collect()))
    }

    /// The joint-space inertia M(q), reflected motor inertia included (CRBA).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.joints(q, "q")?;
        let mut ws = Workspace::new(&self.model);
        Ok(dmatrix_out(py, crba(&self.model, &mut ws, &q)))
    }

    /// Inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q) (RNEA; no friction).
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.joints(q, "q")?;
        let qd = self.joints(qd, "qd")?;
        let qdd = self.joints(qdd, "qdd")?;
        let mut ws = Workspace::new(&self.model);
        let tau = rnea(&self.model, &mut ws, &q, &qd, &qdd);
        Ok(vec_out(py, tau.iter().copied().collect()))
    }

    fn __repr__(&self) -> String {
        format!(
            "Model('{}', dof={}, joints={:?})",
            self.model.name,
            self.model.dof(),
            self.model.joint_names()
        )
    }
}
