//! The closed form of the classic friction grasp: two flat pads facing each other on the line
//! through their centres (the grasp axis), squeezing with a force `f_n` along it.
//!
//! The squeeze `g_1 = f_n n_1`, `g_2 = f_n n_2 = −g_1` at the pad centres is internal (the forces
//! cancel, and so do their moments about `C`, the centres lying on a line along `n`), so each
//! pad keeps its share's tangential force `t_k` (of `W† h_ext`, (2.14)) and gains `f_n` of
//! normal force: its cone holds iff `‖t_k‖ ≤ μ (σ_k · n_k + f_n)`, whence
//!
//! `f_n,min = max_k ‖t_k‖ / μ_k − σ_k · n_k`.
//!
//! For a box of mass `m` held still between two vertical pads, `t_k = m g / 2` and `σ_k · n_k = 0`:
//! `f_n,min = m g / (2μ)`, i.e. `2 μ f_n = m g`. The set point is the same with `μ_eff` and the
//! floor of [`SetPointSpec`]. (`f_n,min ≥ 0`: the two shares' normal parts are opposite.)

use nalgebra::Vector6;

use super::contact::FrictionGrasp;
use super::error::FrictionGraspError;
use super::spec::SetPointSpec;
use crate::grasp::Arms;

/// How far from facing each other the pads may be: `1 + n_1·n_2` and the centres' offset
/// from the grasp axis relative to their distance (rounding of a constructed geometry).
const PARALLEL_TOLERANCE: f64 = 1e-9;

/// The squeeze of two parallel pads (module doc).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParallelSqueeze<const K: usize> {
    /// `f_n,min` (N), against the true μ: the least squeeze that holds.
    pub min_normal_force: f64,
    /// `f_n,d` (N): the set point's squeeze, with `μ_eff` and the floor.
    pub normal_force: f64,
    /// The pad that needs `f_n,d` (the other needs less).
    pub binding: usize,
    /// The excesses of a unit squeeze (1 N along the axis): the direction of
    /// [`FrictionGrasp::squeeze_range`] whose scale is `f_n`.
    pub unit: Arms<6, K>,
    /// The set point as each arm's excess, `f_n,d` × [`Self::unit`].
    pub excess: Arms<6, K>,
}

impl ParallelSqueeze<2> {
    /// The set point as the two-arm internal wrench `h_int,d` of (4.25) (arm 2's excess;
    /// compression negative along the line from EE 1 to EE 2 when pad 1 is on arm 1).
    pub fn internal(&self) -> Vector6<f64> {
        self.excess[1]
    }
}

impl<const K: usize> FrictionGrasp<K> {
    /// The closed form of two parallel opposite pads for the load `h_ext` at `C`;
    /// [`FrictionGraspError::NotParallelPads`] for another grasp.
    pub fn parallel_squeeze(
        &self,
        h_ext: &Vector6<f64>,
        spec: &SetPointSpec,
    ) -> Result<ParallelSqueeze<K>, FrictionGraspError> {
        spec.validate(h_ext)?;
        let pads = self.pads();
        let [p1, p2] = pads else {
            return Err(FrictionGraspError::NotParallelPads {
                pads: pads.len(),
                opposition: f64::NAN,
                offset: f64::NAN,
            });
        };
        let n1 = p1.normal.into_inner();
        let opposition = n1.dot(&p2.normal);
        let axis = p2.centre - p1.centre;
        let offset = axis.cross(&n1).norm();
        let facing = 1.0 + opposition <= PARALLEL_TOLERANCE
            && offset <= PARALLEL_TOLERANCE * axis.norm().max(1.0)
            && axis.dot(&n1) >= 0.0;
        if !facing {
            return Err(FrictionGraspError::NotParallelPads {
                pads: 2,
                opposition,
                offset,
            });
        }
        let share = self.maps().share_external(h_ext);
        let need = |spec: &SetPointSpec| {
            let [a, b] = [p1, p2]
                .map(|p| spec.needed_squeeze(p, &share[p.arm].fixed_rows::<3>(0).into_owned()));
            if a >= b { (a, 0) } else { (b, 1) }
        };
        let (min_normal_force, _) = need(&SetPointSpec::margin(0.0));
        let (normal_force, binding) = need(spec);
        let unit = self.pad_force_excess(&[n1, p2.normal.into_inner()]);
        Ok(ParallelSqueeze {
            min_normal_force,
            normal_force,
            binding,
            unit,
            excess: unit.map(|e| e * normal_force),
        })
    }
}
