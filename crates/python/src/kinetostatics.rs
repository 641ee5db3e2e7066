//! Kinetostatics of ch. 2 (the `cooperative` and `control` crates' functions, not
//! re-implemented): the grasp matrix `W`, `W†`, `V`, `V†` in closed form, the kinetostatic filter
//! of (4.5)/(5.20), and the absolute/relative variables (2.26)–(2.30).
//!
//! Stacked quantities are `[arm 1; arm 2]`: given flat (2M numbers) or as two rows, answered in
//! the layout they came in. `h_i` is the wrench end effector `i` exerts on the object, moment
//! about its origin; `r_i` goes from the object point `C` to end effector `i`;
//! `h_int = V† h`: compression negative.

use control::GraspMaps;
use cooperative::{
    Grasp as StickGrasp, absolute_pose::absolute_pose, grasp_matrix, internal_wrench,
    relative_pose::relative_pose,
};
use nalgebra::{Isometry3, Matrix4, Rotation3, SVector, Translation3, UnitQuaternion};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{array1, array2, pair, pair_out, smatrix, smatrix_out, svector};
use crate::errors::input;

fn check_alpha(alpha: f64) -> PyResult<()> {
    if (0.0..=1.0).contains(&alpha) {
        Ok(())
    } else {
        Err(input(format!("alpha: {alpha} is outside [0, 1]")))
    }
}

/// The grasp maps of one space.
// One small value per Python object: the planar variant's unused bytes cost nothing worth a box.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy)]
pub enum Maps {
    /// Wrenches `[f; μ]` in the base frame; the grasp vectors kept for `W` in closed form.
    Spatial(StickGrasp, GraspMaps<6>),
    /// Planar wrenches `[f_x, f_y, μ_z]` (planar frame).
    Planar(GraspMaps<3>),
}

/// The grasp of the two end effectors on the object: `W`, `W†`, `V`, `V†` of eqs. (2.9),
/// (2.13)–(2.15) in closed form, and the kinetostatic filter. Spatial (wrench space of
/// dimension M = 6, `W` 6×12) from 3-vectors `r_i`, planar (M = 3, `W` 3×6: the restriction
/// to in-plane forces and normal moments) from 2-vectors.
#[pyclass(frozen, module = "coop_testbed")]
#[derive(Clone)]
pub struct Grasp {
    pub maps: Maps,
}

/// `f(a, i, k)` (entry `(i, k)` of block `a`) over `[A_1 A_2]` (side by side) or `[A_1; A_2]`.
fn blocks<'py>(
    py: Python<'py>,
    m: usize,
    side_by_side: bool,
    f: impl Fn(usize, usize, usize) -> f64,
) -> Bound<'py, PyArray2<f64>> {
    if side_by_side {
        array2(py, m, 2 * m, |i, k| f(k / m, i, k % m))
    } else {
        array2(py, 2 * m, m, |i, k| f(i / m, i % m, k))
    }
}

/// `body` with `maps` bound to the grasp maps of either space (the same code for M = 6 and 3).
macro_rules! on_maps {
    ($self:expr, $maps:ident => $body:expr) => {
        match &$self.maps {
            Maps::Spatial(_, $maps) => $body,
            Maps::Planar($maps) => $body,
        }
    };
}

#[pymethods]
impl Grasp {
    /// From the grasp vectors `r1`, `r2` (from `C` to each end effector): 3-vectors in the base
    /// frame (spatial) or 2-vectors in the planar frame (planar).
    #[new]
    fn new(r1: &Bound<'_, PyAny>, r2: &Bound<'_, PyAny>) -> PyResult<Self> {
        let planar = r1.len().is_ok_and(|n| n == 2);
        Ok(Self {
            maps: if planar {
                Maps::Planar(GraspMaps::planar(&svector(r1, "r1")?, &svector(r2, "r2")?))
            } else {
                spatial(StickGrasp::new(svector(r1, "r1")?, svector(r2, "r2")?))
            },
        })
    }

    /// The spatial grasp from the end-effector positions (base frame) and the object point `c`
    /// (default: their midpoint).
    #[staticmethod]
    #[pyo3(signature = (p1, p2, c = None))]
    fn from_positions(
        p1: &Bound<'_, PyAny>,
        p2: &Bound<'_, PyAny>,
        c: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let p1 = svector::<3>(p1, "p1")?;
        let p2 = svector::<3>(p2, "p2")?;
        let c = match c {
            Some(c) => svector::<3>(c, "c")?,
            None => 0.5 * (p1 + p2),
        };
        Ok(Self {
            maps: spatial(StickGrasp::from_positions(&p1, &p2, &c)),
        })
    }

    /// The dimension M of the wrench space: 6 (spatial) or 3 (planar).
    #[getter]
    fn dim(&self) -> usize {
        match self.maps {
            Maps::Spatial(..) => 6,
            Maps::Planar(_) => 3,
        }
    }

    /// The grasp matrix `W = [W_1, W_2]` (M×2M), eq. (2.9).
    #[getter(W)]
    fn w<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        match &self.maps {
            Maps::Spatial(g, _) => smatrix_out(py, &grasp_matrix::grasp_matrix(g)),
            Maps::Planar(m) => blocks(py, 3, true, |a, i, k| m.w[a][(i, k)]),
        }
    }

    /// `W† = ½ [W_1⁻¹; W_2⁻¹]` (2M×M), eq. (2.14).
    #[getter(W_pinv)]
    fn w_pinv<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        match &self.maps {
            Maps::Spatial(g, _) => smatrix_out(py, &grasp_matrix::grasp_matrix_pinv(g)),
            Maps::Planar(m) => blocks(py, 3, false, |a, i, k| 0.5 * m.w_inv[a][(i, k)]),
        }
    }

    /// `V = [−W_1⁻¹; W_2⁻¹]` (2M×M): the internal directions, eq. (2.15).
    #[getter(V)]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        match &self.maps {
            Maps::Spatial(g, _) => smatrix_out(py, &internal_wrench::internal_basis(g)),
            Maps::Planar(m) => blocks(py, 3, false, |a, i, k| [-1.0, 1.0][a] * m.w_inv[a][(i, k)]),
        }
    }

    /// `V† = ½ [−W_1, W_2]` (M×2M).
    #[getter(V_pinv)]
    fn v_pinv<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        match &self.maps {
            Maps::Spatial(g, _) => {
                smatrix_out(py, &internal_wrench::internal_basis_left_inverse(g))
            }
            Maps::Planar(m) => blocks(py, 3, true, |a, i, k| [-0.5, 0.5][a] * m.w[a][(i, k)]),
        }
    }

    /// `h_ext = W h` (M), eq. (2.9).
    fn external<'py>(&self, py: Python<'py>, h: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        on_maps!(self, m => Ok(array1(py, m.external(&pair(h, "h")?.pair).as_slice()).into_any()))
    }

    /// `h_int = V† h` (M), compression negative, eq. (4.25).
    fn internal<'py>(&self, py: Python<'py>, h: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        on_maps!(self, m => Ok(array1(py, m.internal(&pair(h, "h")?.pair).as_slice()).into_any()))
    }

    /// `W† h_ext`: each arm's share of an external wrench (2×M), eq. (2.14).
    fn share_external<'py>(
        &self,
        py: Python<'py>,
        h_ext: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        on_maps!(self, m => Ok(pair_out(py, &m.share_external(&svector(h_ext, "h_ext")?), true)))
    }

    /// `V h_int`: end-effector wrenches of a pure internal wrench (2×M), eq. (2.15).
    fn spread_internal<'py>(
        &self,
        py: Python<'py>,
        h_int: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        on_maps!(self, m => Ok(pair_out(py, &m.spread_internal(&svector(h_int, "h_int")?), true)))
    }

    /// The kinetostatic filter `(W†W + α V V†) x` of (4.5)/(5.20): the external part of the
    /// stacked wrenches `x` kept, their internal part scaled by α ∈ [0, 1].
    fn filter<'py>(
        &self,
        py: Python<'py>,
        alpha: f64,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        check_alpha(alpha)?;
        on_maps!(self, m => {
            let x = pair(x, "x")?;
            Ok(pair_out(py, &m.filter(alpha, &x.pair), x.rows))
        })
    }

    fn __repr__(&self) -> String {
        match &self.maps {
            Maps::Spatial(g, _) => {
                format!("Grasp(r1={:?}, r2={:?})", g.r1.as_slice(), g.r2.as_slice())
            }
            Maps::Planar(_) => "Grasp(planar)".into(),
        }
    }
}

fn spatial(g: StickGrasp) -> Maps {
    Maps::Spatial(g, GraspMaps::spatial(&g))
}

fn pose(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Isometry3<f64>> {
    let h: Matrix4<f64> = smatrix::<4, 4>(obj, what)?;
    let r = h.fixed_view::<3, 3>(0, 0).into_owned();
    let err = (r.transpose() * r - nalgebra::Matrix3::identity()).norm();
    if err > 1e-9 || (r.determinant() - 1.0).abs() > 1e-9 {
        return Err(input(format!(
            "{what}: the rotation block is not a rotation (‖RᵀR − I‖ = {err:.1e})"
        )));
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    let p: SVector<f64, 3> = h.fixed_view::<3, 1>(0, 3).into_owned();
    Ok(Isometry3::from_parts(Translation3::from(p), rot))
}

/// The cooperative variables of two end-effector poses (4×4 each, base frame), eqs.
/// (2.26)–(2.30): `p_a`, `R_a`, `p_r = p_2 − p_1`, and the relative pose in frame 1 `p_r1`,
/// `R_r1`.
#[pyfunction]
pub fn cooperative_variables<'py>(
    py: Python<'py>,
    x1: &Bound<'py, PyAny>,
    x2: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let (x1, x2) = (pose(x1, "x1")?, pose(x2, "x2")?);
    let a = absolute_pose(&x1, &x2);
    let r = relative_pose(&x1, &x2);
    let d = PyDict::new(py);
    let m = |q: &UnitQuaternion<f64>| smatrix_out(py, q.to_rotation_matrix().matrix());
    d.set_item("p_a", array1(py, a.translation.vector.as_slice()))?;
    d.set_item("R_a", m(&a.rotation))?;
    let p_r = x2.translation.vector - x1.translation.vector;
    d.set_item("p_r", array1(py, p_r.as_slice()))?;
    d.set_item("p_r1", array1(py, r.translation.vector.as_slice()))?;
    d.set_item("R_r1", m(&r.rotation))?;
    Ok(d)
}
