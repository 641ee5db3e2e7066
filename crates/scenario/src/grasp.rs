//! Contact grasps in a run (issue 29): the friction grasp the pads make at the cell's start
//! ([`control::friction_grasp::FrictionGrasp`]), the internal-force set point from its cones, the
//! predicted hold or slip at the predictor's equilibrium, and what the plant's pads did — the
//! object held, slipped or dropped, with the time. A dropped object is a result, not an error.

use control::friction_grasp::{
    FrictionGrasp, FrictionGraspError, FrictionPrediction, PadContact, SetPointSpec,
};
use control::grasp::Arms;
use nalgebra::{Isometry3, Unit, Vector3, Vector6};
use serde::Serialize;
use sim::Truth;
use sim::contact::{ContactObject, PadMount};

use crate::controllers::{SetPoint, SetPointLoad};

/// Slip beyond this (m, on any pad, since the start) is a slip: the elastic stick of the
/// reference plant's law and the object's settling on the pads stay far below it (≈ 0.3 mm in
/// lift-box's held variants).
pub const SLIP_LIMIT: f64 = 1e-3;

/// The pads on arms 1 and 2 as a friction grasp at the end-effector poses `ee`: each pad's
/// face centre, its normal (the pad's `z`, into the object) and μ; `C` the midpoint of the end
/// effectors (the regulators' object centre).
pub fn friction_grasp(
    object: &ContactObject,
    ee: &[Isometry3<f64>; 2],
) -> Result<FrictionGrasp<2>, FrictionGraspError> {
    let pads = (object.pads.iter())
        .filter_map(|pad| match pad.mount {
            PadMount::Arm(k) => {
                let frame = ee[k] * pad.pose;
                let centre = frame * nalgebra::Point3::new(0.0, 0.0, pad.half_extents.z);
                Some(PadContact {
                    arm: k,
                    centre: centre.coords,
                    normal: Unit::new_normalize(frame.rotation * Vector3::z()),
                    mu: pad.friction,
                })
            }
            PadMount::World => None,
        })
        .collect();
    let origins = ee.map(|x| x.translation.vector);
    FrictionGrasp::new(origins, (origins[0] + origins[1]) * 0.5, pads)
}

/// What the arms supply in sum to an object of `mass` at `C` accelerating at `a` (2.52):
/// `[m (a − g); 0]` (no rotation).
pub fn load(mass: f64, gravity: &Vector3<f64>, a: &Vector3<f64>) -> Vector6<f64> {
    let f = (a - gravity) * mass;
    Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
}

/// The set point `h_int,d` of `set_point` as each arm's excess: the closed form of two
/// parallel pads under the object's weight, and with `load = "motion"` the task's largest
/// acceleration `peak` (W) on top, in its worst direction for the cones (up or down along it).
pub fn set_point(
    grasp: &FrictionGrasp<2>,
    mass: f64,
    gravity: &Vector3<f64>,
    set_point: &SetPoint,
    peak: &Vector3<f64>,
) -> Result<Arms<6, 2>, FrictionGraspError> {
    let SetPoint::FrictionCones { margin, load: kind } = *set_point;
    let spec = SetPointSpec::margin(margin);
    let loads: Vec<Vector3<f64>> = match kind {
        SetPointLoad::Static => vec![Vector3::zeros()],
        SetPointLoad::Motion => vec![*peak, -peak],
    };
    // The loads' set points, the one pressing hardest kept: the closed form of two parallel
    // pads, or the cone program where the pads are not quite parallel.
    let mut best: Option<(f64, Arms<6, 2>)> = None;
    for a in &loads {
        let h_ext = load(mass, gravity, a);
        let (press, excess) = match grasp.parallel_squeeze(&h_ext, &spec) {
            Ok(p) => (p.normal_force, p.excess),
            Err(FrictionGraspError::NotParallelPads { .. }) => {
                let s = grasp.cone_set_point(&h_ext, &spec)?;
                let press = (grasp.pads().iter())
                    .map(|p| s.wrenches[p.arm].fixed_rows::<3>(0).dot(&p.normal))
                    .fold(0.0, f64::max);
                (press, s.excess)
            }
            Err(e) => return Err(e),
        };
        if best.is_none_or(|(b, _)| press > b) {
            best = Some((press, excess));
        }
    }
    Ok(best.expect("one load at least").1)
}

/// The largest acceleration of the object centre over the phases (W): each phase's quintic
/// `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` peaks at `|s''| = 10/√3` (τ = ½ ∓ √3/6), so at
/// `Δp_a · 10 / (√3 T²)`; phases run one after the other, so the largest of them.
pub fn peak_acceleration(phases: &[crate::spec::SpatialPhaseSpec]) -> Vector3<f64> {
    let peak = 10.0 / 3f64.sqrt();
    phases
        .iter()
        .map(|ph| Vector3::from(ph.p_a) * (peak / (ph.duration * ph.duration)))
        .fold(
            Vector3::zeros(),
            |a, b| if b.norm() > a.norm() { b } else { a },
        )
}

/// A run's contact grasp, set up once: the object the plants hold, the friction grasp of its
/// pads at the start, the predictor's linearised model of it and the force loop's set point
/// (each arm's excess; `None` without `controller.set_point`).
#[derive(Debug, Clone)]
pub struct ContactGrasp {
    pub object: ContactObject,
    pub grasp: FrictionGrasp<2>,
    pub equivalent: sim::contact::ContactEquivalent,
    pub set_point: Option<Arms<6, 2>>,
}

impl ContactGrasp {
    /// The contact grasp of `spec` between the end effectors at `ee` (the cell's start), under
    /// `gravity`; `None` unless the object is a contact object. Errors name the field.
    pub fn of(
        spec: &crate::spec::RunSpec,
        ee: &[Isometry3<f64>],
        gravity: &Vector3<f64>,
    ) -> Result<Option<Self>, (String, String)> {
        let Some(object) = spec.object.contact_object(ee)? else {
            return Ok(None);
        };
        let [x1, x2] = ee else {
            unreachable!("a contact object is built between two end effectors")
        };
        let at =
            |field: &'static str| move |e: FrictionGraspError| (field.to_string(), e.to_string());
        let grasp = friction_grasp(&object, &[*x1, *x2]).map_err(at("object"))?;
        let equivalent = (object.equivalent(x1, x2, gravity))
            .map_err(|e| ("object".to_string(), e.to_string()))?;
        let set_point = match &spec.controller.set_point {
            Some(sp) => {
                let phases = spec.spatial.as_ref().map_or(&[][..], |s| &s.phases[..]);
                let peak = peak_acceleration(phases);
                let mass = object.mass_properties().mass;
                let set = set_point(&grasp, mass, gravity, sp, &peak);
                Some(set.map_err(at("controller.set_point"))?)
            }
            None => None,
        };
        Ok(Some(Self {
            object,
            grasp,
            equivalent,
            set_point,
        }))
    }
}

/// Hold, slip or drop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GraspOutcome {
    Held,
    Slipped,
    Dropped,
}

impl GraspOutcome {
    /// The name `summary.json` writes (`held`, `slipped`, `dropped`), for tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Held => "held",
            Self::Slipped => "slipped",
            Self::Dropped => "dropped",
        }
    }
}

/// One pad's figures: means over the steady-state window, slip since the start.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PadFigures {
    /// N.
    pub normal_force: f64,
    /// N.
    pub tangential_force: f64,
    /// `‖f_t‖ / (μ f_n)`.
    pub friction_use: f64,
    /// m.
    pub slip: f64,
}

/// The predictor's side: the regulator's steady wrenches against the cones.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictedGrasp {
    /// `held` or `slipped`.
    pub outcome: GraspOutcome,
    pub pads: Vec<PadFigures>,
    /// `μ f_n − ‖f_t‖` of the pad nearest to slipping, N (negative: it slips).
    pub margin: f64,
    /// The least normal force each pad needs to hold the predicted load (2 μ f_n = m g for a
    /// static object between vertical pads), N.
    pub min_normal_force: f64,
}

/// A contact grasp's figures in `summary.json` (`spatial.grasp`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspFigures {
    pub outcome: GraspOutcome,
    /// When the object slipped beyond [`SLIP_LIMIT`] or left the pads, s (0 if the pads never
    /// touched it); `None` if held.
    pub time: Option<f64>,
    /// Largest slip over the pads, m.
    pub slip: f64,
    pub pads: Vec<PadFigures>,
    pub predicted: PredictedGrasp,
}

impl PredictedGrasp {
    /// The prediction at the regulator's steady excesses `excess` under `h_ext`.
    pub fn of(
        grasp: &FrictionGrasp<2>,
        h_ext: &Vector6<f64>,
        excess: &Arms<6, 2>,
    ) -> Result<Self, FrictionGraspError> {
        let FrictionPrediction { cones, .. } = grasp.predict(h_ext, excess);
        let least = least_normal_force(grasp, h_ext);
        Ok(Self {
            outcome: if cones.holds {
                GraspOutcome::Held
            } else {
                GraspOutcome::Slipped
            },
            margin: cones
                .pads
                .iter()
                .map(|p| p.margin)
                .fold(f64::INFINITY, f64::min),
            pads: (cones.pads.iter())
                .map(|p| PadFigures {
                    normal_force: p.normal_force,
                    tangential_force: p.tangential.norm(),
                    friction_use: p.friction_use,
                    slip: 0.0,
                })
                .collect(),
            min_normal_force: least,
        })
    }
}

/// The least normal force each pad needs under `h_ext`: the largest pad's
/// [`SetPointSpec::needed_squeeze`] at no margin, `‖t_k‖ / μ − σ_k · n_k` of its share `σ_k` of
/// `W† h_ext` — the closed form of two parallel pads, taken at the pads as they are (an arm's
/// sag at the equilibrium turns them by a fraction of a milliradian, which the strict closed
/// form refuses).
fn least_normal_force(grasp: &FrictionGrasp<2>, h_ext: &Vector6<f64>) -> f64 {
    let share = grasp.maps().share_external(h_ext);
    let spec = SetPointSpec::margin(0.0);
    (grasp.pads().iter())
        .map(|p| spec.needed_squeeze(p, &share[p.arm].fixed_rows::<3>(0).into_owned()))
        .fold(0.0, f64::max)
}

/// Watches the plant's pads tick by tick.
#[derive(Debug, Clone)]
pub struct GraspMonitor {
    /// The steady-state window's start, s.
    window: f64,
    /// Per arm pad: sums of normal force, tangential force, use over the window, and ticks.
    sums: Vec<[f64; 3]>,
    ticks: usize,
    slip: Vec<f64>,
    slipped_at: Option<f64>,
    touched: bool,
    left_at: Option<f64>,
}

impl GraspMonitor {
    pub fn new(pads: usize, window_start: f64) -> Self {
        Self {
            window: window_start,
            sums: vec![[0.0; 3]; pads],
            ticks: 0,
            slip: vec![0.0; pads],
            slipped_at: None,
            touched: false,
            left_at: None,
        }
    }

    pub fn observe(&mut self, time: f64, truth: &Truth, object: &ContactObject) {
        let Some(c) = &truth.contact else { return };
        let on_arms = || {
            (object.pads.iter().zip(&c.pads))
                .filter(|(p, _)| matches!(p.mount, PadMount::Arm(_)))
                .map(|(_, r)| r)
        };
        let touching = on_arms().any(|r| r.in_contact);
        if touching {
            self.touched = true;
            self.left_at = None;
        } else if self.touched && self.left_at.is_none() {
            self.left_at = Some(time);
        }
        for ((slip, r), sums) in self.slip.iter_mut().zip(on_arms()).zip(&mut self.sums) {
            *slip = r.slip;
            if time >= self.window - 1e-9 {
                sums[0] += r.normal_force;
                sums[1] += r.tangential_force;
                sums[2] += r.friction_use;
            }
        }
        if time >= self.window - 1e-9 {
            self.ticks += 1;
        }
        if self.slipped_at.is_none() && self.slip.iter().any(|s| *s > SLIP_LIMIT) {
            self.slipped_at = Some(time);
        }
    }

    pub fn figures(&self, predicted: PredictedGrasp) -> GraspFigures {
        let n = self.ticks.max(1) as f64;
        let (outcome, time) = match (self.touched, self.left_at, self.slipped_at) {
            // The pads never reached the object: it was never held.
            (false, _, _) => (GraspOutcome::Dropped, Some(0.0)),
            (true, Some(t), _) => (GraspOutcome::Dropped, Some(t)),
            (true, None, Some(t)) => (GraspOutcome::Slipped, Some(t)),
            (true, None, None) => (GraspOutcome::Held, None),
        };
        GraspFigures {
            outcome,
            time,
            slip: self.slip.iter().copied().fold(0.0, f64::max),
            pads: (self.sums.iter().zip(&self.slip))
                .map(|(s, slip)| PadFigures {
                    normal_force: s[0] / n,
                    tangential_force: s[1] / n,
                    friction_use: s[2] / n,
                    slip: *slip,
                })
                .collect(),
            predicted,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// Two pads facing each other 0.1 m apart along W's y, the second turned by `tilt` about
    /// W's x (not parallel: the cone program's case).
    fn grasp(tilt: f64, mu: f64) -> FrictionGrasp<2> {
        let p = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.0, 0.1, 0.0)];
        let n2 = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), tilt) * -Vector3::y();
        let pads = vec![
            PadContact {
                arm: 0,
                centre: p[0] + Vector3::y() * 0.01,
                normal: Vector3::y_axis(),
                mu,
            },
            PadContact {
                arm: 1,
                centre: p[1] - Vector3::y() * 0.01,
                normal: Unit::new_normalize(n2),
                mu,
            },
        ];
        FrictionGrasp::new(p, (p[0] + p[1]) * 0.5, pads).expect("a grasp")
    }

    #[test]
    fn the_set_point_of_pads_not_quite_parallel_comes_from_the_cone_program() {
        let g = Vector3::new(0.0, 0.0, -9.81);
        let sp = SetPoint::FrictionCones {
            margin: 0.2,
            load: SetPointLoad::Static,
        };
        let parallel = set_point(&grasp(0.0, 0.5), 2.0, &g, &sp, &Vector3::zeros()).unwrap();
        let tilted = grasp(0.01, 0.5);
        let excess = set_point(&tilted, 2.0, &g, &sp, &Vector3::zeros()).unwrap();
        // Every pad inside its cone with the margin: friction use 1 − margin at most.
        let h_ext = load(2.0, &g, &Vector3::zeros());
        let cones = tilted.predict(&h_ext, &excess).cones;
        let worst = cones.worst_use;
        let (a, b) = (
            parallel[1].fixed_rows::<3>(0).norm(),
            excess[1].fixed_rows::<3>(0).norm(),
        );
        println!("parallel: f_n,d = {a:.6} N; tilted 0.01 rad: {b:.6} N, worst use {worst:.9}");
        assert!(cones.holds && worst <= 0.8 + 1e-8, "{worst}");
        // m g / (2 μ (1 − margin)) = 24.525 N; a hundredth of a radian changes it by little.
        assert!(
            (a - 24.525).abs() < 1e-9 && (b - a).abs() < 0.05 * a,
            "{a} {b}"
        );
    }
}
