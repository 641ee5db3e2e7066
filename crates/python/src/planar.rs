//! `PlanarCell`: the controller's model of the planar cell (joints 2, 3, 5 of each arm; the
//! plane `x = +y_W`, `y = +z_W`), for laws written in Python: the same kinematics, gravity
//! estimates, grasp and inverse kinematics the crate's planar laws use (`control::planar`).

use control::planar::{PlanarGrasp as GraspRule, PlanarKinematics as Kin, planar_task_error};
use cooperative::planar::PlanarCooperative;
use nalgebra::{Vector2, Vector3, Vector6};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use robot::planar::Elbow;

use crate::convert::{array1, array2, blocks_out, pair, pair_out, svector};
use crate::errors::ControllerError;
use crate::kinetostatics::{Grasp, Maps};

/// Planar cooperative variables from `[x_a, y_a, ϑ_a, x_r, y_r, ϑ_r]` (6.1).
pub fn cooperative_from(v: &[f64]) -> PlanarCooperative {
    PlanarCooperative {
        p_a: Vector2::new(v[0], v[1]),
        theta_a: v[2],
        p_r: Vector2::new(v[3], v[4]),
        theta_r: v[5],
    }
}

/// `[x_a, y_a, ϑ_a, x_r, y_r, ϑ_r]` of planar cooperative variables.
pub fn cooperative_array(c: &PlanarCooperative) -> [f64; 6] {
    [c.p_a.x, c.p_a.y, c.theta_a, c.p_r.x, c.p_r.y, c.theta_r]
}

/// The controller's model of the planar cell of one variant: its dynamics are the controller's
/// *estimates* (the variant's `arm_mass_estimate`), `object_gravity` its `ĝ_e`.
#[pyclass(frozen, module = "coop_testbed")]
pub struct PlanarCell {
    pub cell: control::PlanarCell,
    pub object_gravity: Vector3<f64>,
    pub elbow: Elbow,
    pub grasp: GraspRule,
}

/// Planar kinematics of both arms at one configuration.
#[pyclass(frozen, module = "coop_testbed")]
pub struct PlanarKinematics {
    kin: Kin,
    grasp: Grasp,
}

#[pymethods]
impl PlanarKinematics {
    /// End-effector planar poses `[x, y, ϑ]`, one row per arm (2×3).
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let p = &self.kin.pose;
        array2(py, 2, 3, |i, k| [p[i].x, p[i].y, p[i].theta][k])
    }

    /// Planar Jacobians `J_i` (rows ẋ, ẏ, ϑ̇), shape (2, 3, 3).
    #[getter]
    fn jacobian<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        blocks_out(py, &self.kin.jacobian)
    }

    /// The controller's gravity torques `ĝ_i(q_i)` (2×3).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        pair_out(py, &self.kin.gravity, true)
    }

    /// End-effector orientations in W, shape (2, 3, 3).
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        blocks_out(
            py,
            &self.kin.rotation.map(|q| *q.to_rotation_matrix().matrix()),
        )
    }

    /// The cooperative variables `[x_a, y_a, ϑ_a, x_r, y_r, ϑ_r]` (6.1).
    #[getter]
    fn cooperative<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &cooperative_array(&self.kin.cooperative()))
    }

    /// The grasp maps at this configuration (the controller's grasp: `C` at the midpoint of the
    /// end effectors).
    #[getter]
    fn grasp(&self) -> Grasp {
        self.grasp.clone()
    }
}

#[pymethods]
impl PlanarCell {
    /// Kinematics at `q`: two rows of 3 joints (or 6 numbers, arm 1 first).
    fn kinematics(&self, q: &Bound<'_, PyAny>) -> PyResult<PlanarKinematics> {
        let q = pair::<3>(q, "q")?.pair;
        let mut ws = self.cell.workspace();
        let mut kin = self.cell.kinematics_buffer();
        self.cell.kinematics(&mut ws, &q, &mut kin);
        Ok(PlanarKinematics {
            grasp: Grasp {
                maps: Maps::Planar(self.grasp.maps(&kin)),
            },
            kin,
        })
    }

    /// The sensor wrenches `[f; μ]` (each in its end-effector frame, as `Measurement.wrench`)
    /// as planar wrenches `[f_x, f_y, μ_z]` (2×3).
    fn planar_wrenches<'py>(
        &self,
        py: Python<'py>,
        kinematics: &PlanarKinematics,
        wrench: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let w = pair::<6>(wrench, "wrench")?.pair;
        let h = [0, 1].map(|i| {
            self.cell
                .planar_wrench(&kinematics.kin, i, &Vector6::from(w[i]))
        });
        Ok(pair_out(py, &h, true))
    }

    /// Joint positions (2×3) reaching the cooperative variables `reference`
    /// (`[x_a, y_a, ϑ_a, x_r, y_r, ϑ_r]`): the on-line analytic inverse kinematics of the
    /// joint-space laws, on the cell's elbow branch.
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        reference: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let c = cooperative_from(svector::<6>(reference, "reference")?.as_slice());
        let q = self
            .cell
            .inverse_kinematics(&c, self.elbow)
            .map_err(|e| ControllerError::new_err(e.to_string()))?;
        Ok(pair_out(py, &q, true))
    }

    /// The task error `e_t = [e_a; e_r]` (2×3) of `actual` against `desired` cooperative
    /// variables, eqs. (6.1)–(6.3).
    fn task_error<'py>(
        &self,
        py: Python<'py>,
        actual: &Bound<'py, PyAny>,
        desired: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let a = cooperative_from(svector::<6>(actual, "actual")?.as_slice());
        let d = cooperative_from(svector::<6>(desired, "desired")?.as_slice());
        Ok(pair_out(py, &planar_task_error(&a, &d), true))
    }

    /// The controller's estimate `ĝ_e = [−m̂_e g; 0]` of the object's gravity wrench at `C`.
    #[getter]
    fn object_gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.object_gravity.as_slice())
    }

    fn __repr__(&self) -> String {
        "PlanarCell(joints 2, 3, 5 of each arm; plane x = +y_W, y = +z_W)".into()
    }
}
