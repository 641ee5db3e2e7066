//! Discrete-time stability of a planar regulation variant about its steady state.
//!
//! The closed loop the thesis ran is sampled: every 2 ms the law reads the sensors and its
//! torques are held for the period. Its one-period map `x_{k+1} = F(x_k)` (sense → sampling →
//! law → torques held → reference plant), with `x = [q_1; q_2; q̇_1; q̇_2]` followed by the
//! [`Sampling`] state (previous positions for difference velocities, queued torques for a
//! delay), is linearised by central differences about the steady-state predictor's equilibrium
//! of the goal (compliant object) or, with none (where α = 0 leaves a continuum of equilibria),
//! about the state the run reaches at its end. The sampled loop is asymptotically stable there
//! iff the spectral radius `ρ(∂F/∂x) < 1`; an eigenvalue at 1 is a direction along which the
//! state may rest anywhere (a continuum of equilibria), i.e. drift. Sensors are ideal for the
//! linearisation (no range, quantisation or noise: none of them is differentiable), and the
//! object must be compliant or absent: the state of a rigid closed chain is constrained and not
//! a free `x`.

use std::path::Path;

use nalgebra::{DMatrix, DVector, Vector3};
use ports::ArmCommand;
use serde::Serialize;
use sim::reference::ReferencePlant;
use sim::{FtSensor, Plant, PlantState};

use crate::closed_loop::ClosedLoop;
use crate::outcome::RunError;
use crate::planar::{PlanarTasked, planar_object, plant_config, regulator, task};
use crate::run::step_error;
use crate::sampling::Sampling;
use crate::spec::{ControllerKind, ObjectKind, ObjectSpec, RunSpec};
use crate::variant::{RunKind, Variant};
use control::{Controller, predict_planar};

/// Central-difference step on joint positions (rad, m) and velocities (rad/s, m/s).
const STEP: f64 = 1e-6;
/// Central-difference step on queued torques (N·m, N): the map is affine in them.
const TORQUE_STEP: f64 = 1e-3;

/// A predicted equilibrium whose one-period residual `‖F(x) − x‖∞` exceeds this is refined by
/// Newton steps before the linearisation (the compliant spring's are exact to 1e-14 and stay as
/// they are; a beam's come from its linear statics).
const REFINE_ABOVE: f64 = 1e-9;

/// Eigenvalues within this distance of 1 count as neutral (drift) modes.
pub const NEUTRAL: f64 = 1e-6;

/// The linearised sampled loop of one variant.
#[derive(Debug, Clone, Serialize)]
pub struct Spectrum {
    pub name: String,
    pub space: ControllerKind,
    pub alpha: f64,
    pub force_loop: bool,
    pub object: ObjectKind,
    /// Eigenvalues `(re, im)` of the one-period map, by decreasing modulus.
    pub eigenvalues: Vec<(f64, f64)>,
    /// `max |λ|`.
    pub spectral_radius: f64,
    /// Eigenvalues within [`NEUTRAL`] of 1.
    pub neutral_modes: usize,
    /// Control period `T` of the analysed loop, s.
    pub period_s: f64,
    /// Time constant of the slowest mode, `−T / ln ρ` (s); `None` when `ρ ≥ 1 − NEUTRAL`.
    /// `ln ρ / T` is its growth (> 0) or decay (< 0) rate, 1/s.
    pub slowest_time_constant_s: Option<f64>,
    /// Where the map was linearised.
    pub about: LinearisedAbout,
    /// `‖F(x*) − x*‖∞` at the linearisation point: how far it is from an equilibrium.
    pub fixed_point_residual: f64,
    /// A beam object: what the slowest-decaying (or fastest-growing) mode is made of.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dominant_mode: Option<DominantMode>,
}

/// Where a loop's map was linearised (written as the words summaries and tables print).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum LinearisedAbout {
    /// The steady-state predictor's equilibrium of the goal (a compliant object).
    #[serde(rename = "predicted equilibrium")]
    PredictedEquilibrium,
    /// The state the run reaches at its end (no object: α = 0 leaves a continuum).
    #[serde(rename = "final state of the run")]
    FinalState,
}

impl std::fmt::Display for LinearisedAbout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            Self::PredictedEquilibrium => "predicted equilibrium",
            Self::FinalState => "final state of the run",
        })
    }
}

/// The dominant eigenvalue's mode of a loop holding a beam, named by where its kinetic energy
/// sits and by the held beam's nearest mode.
#[derive(Debug, Clone, Serialize)]
pub struct DominantMode {
    /// `|arg λ| / 2πT`, Hz (aliased above the loop's Nyquist frequency `1/2T`).
    pub frequency_hz: f64,
    /// `ln |λ| / T`, 1/s (> 0: growing).
    pub growth_per_s: f64,
    /// Share of the eigenvector's kinetic energy in the beam's segments (the rest in the arms):
    /// near 1 a beam mode, near 0 the arms moving against the beam's static stiffness.
    pub beam_energy_fraction: f64,
    /// The held (clamped–clamped) beam's mode nearest in frequency: `(kind, Hz)`.
    pub nearest_beam_mode: (String, f64),
}

/// Whether [`spectrum`] can analyse the variant; if not, the field and the reason.
pub fn analysable(spec: &RunSpec) -> Result<(), (&'static str, &'static str)> {
    if !spec.controller.kind.filters() {
        return Err((
            "controller.kind",
            "stability is analysed for the torque-controlled filtering laws (regulators and tracking laws): the axis loops of a position-controlled arm carry a state the linearisation does not hold",
        ));
    }
    if matches!(spec.object, ObjectSpec::Rigid { .. }) {
        return Err((
            "object",
            "a rigid object constrains the state; analyse a compliant object or none",
        ));
    }
    Ok(())
}

/// Linearises the one-period map of the variant on the reference plant with ideal sensors, about
/// the predicted equilibrium (compliant object) or the state its run reaches (no object).
/// `period` is the control period (s): the thesis' [`ports::CONTROL_PERIOD`], or another to see
/// how the sampling matters; the plant's step must divide it.
pub fn spectrum(
    spec: &RunSpec,
    file: &Path,
    models_dir: &Path,
    period: f64,
) -> Result<Spectrum, RunError> {
    spectrum_of(&Variant::compile(spec, file, models_dir)?, period)
}

/// [`spectrum`] of a compiled variant.
pub fn spectrum_of(variant: &Variant, period: f64) -> Result<Spectrum, RunError> {
    let (spec, cell) = (&variant.spec, &*variant.cell);
    let bad = |field: &str, why: String| RunError::Input(variant.input_error(field, why));
    if let Err((field, why)) = analysable(spec) {
        return Err(bad(field, why.into()));
    }
    let steps = period / spec.plant.dt;
    if !(period.is_finite() && period > 0.0 && steps >= 0.5 && (steps - steps.round()).abs() < 1e-9)
    {
        return Err(bad(
            "plant.dt",
            format!(
                "the control period {period} s must be a whole number of plant steps of {} s",
                spec.plant.dt
            ),
        ));
    }
    if variant.kind == RunKind::SpatialRegulation {
        return spatial_spectrum(variant, period);
    }
    let mut config = plant_config(spec, cell)?;
    config.ft_sensor = FtSensor::ideal();
    config.resolver_quantum = None;
    let plant = ReferencePlant::new(&config).map_err(|e| bad("plant", e.to_string()))?;
    let (model, regulator) = regulator(variant)?;
    let task = task(spec, cell)?;
    let mut loop_ = SampledLoop::new(
        plant,
        PlanarTasked::new(regulator, task.clone()),
        Sampling::new(spec.controller.velocity, spec.controller.delay, period),
        period,
        &spec.name,
    );
    let dofs = loop_.dofs.clone();
    let (x0, about) = match planar_object(variant, &cell.planar()?.plane) {
        Some(object) => {
            loop_.lp.controller.hold(task.goal());
            let rest = [0, 1].map(|k| Vector3::from_column_slice(config.arms[k].q0.as_slice()));
            let mut law = loop_.lp.controller.law.clone();
            law.set_reference(task.goal());
            let ss = predict_planar(&model, &object, &rest, &mut law, None).map_err(|error| {
                RunError::Control {
                    variant: spec.name.clone(),
                    time: 0.0,
                    error,
                }
            })?;
            check_limits(&config.arms, &ss.q).map_err(|reason| RunError::Analysis {
                variant: spec.name.clone(),
                reason: reason.to_string(),
            })?;
            let q: Vec<f64> = ss.q.iter().flat_map(|q| q.iter().copied()).collect();
            let x = loop_
                .lp
                .plant
                .rest_state(&q)
                .map_err(|e| bad("plant", e.to_string()))?;
            loop_.plant_len = x.len();
            (loop_.at_rest(&x)?, LinearisedAbout::PredictedEquilibrium)
        }
        None => {
            let ticks = (spec.duration / period).round() as usize;
            for _ in 0..ticks {
                loop_.tick()?;
            }
            loop_.lp.controller.hold(task.goal());
            (loop_.state(), LinearisedAbout::FinalState)
        }
    };
    let mut x0 = x0;
    let mut fx0 = loop_.map(&x0)?;
    let mut a = one_period_jacobian(&mut loop_, &x0)?;
    if about == LinearisedAbout::PredictedEquilibrium && (&fx0 - &x0).amax() > REFINE_ABOVE {
        // A beam's equilibrium is predicted from its linear statics (condensed): Newton on
        // `F(x) = x` with the map's Jacobian takes it the rest of the way.
        // Only steps that lower the residual are kept (an unstable loop's map is steep).
        for _ in 0..4 {
            let r = &fx0 - &x0;
            let n = x0.len();
            let Some(dx) = (&a - DMatrix::identity(n, n)).lu().solve(&-&r) else {
                break;
            };
            let x = &x0 + dx;
            match loop_.map(&x) {
                Ok(fx) if (&fx - &x).amax() < r.amax() => (x0, fx0) = (x, fx),
                _ => break,
            }
        }
        a = one_period_jacobian(&mut loop_, &x0)?;
    }
    let raw = a.clone();
    let eigenvalues = balanced_eigenvalues(a, &spec.name)?;
    let dominant_mode = match (&spec.object, eigenvalues.first()) {
        (
            ObjectSpec::Beam {
                condensed: false, ..
            },
            Some(&l),
        ) => {
            let start = &cell.start_config;
            let axes = beam::dynamics::beam_frame(&start.ee[0], &start.ee[1]).rotation;
            variant
                .beam
                .as_deref()
                .and_then(|b| dominant_mode(&raw, l, period, &config.arms, &dofs, &x0, (b, &axes)))
        }
        _ => None,
    };
    Ok(Spectrum::of(
        variant,
        eigenvalues,
        period,
        about,
        (fx0 - x0).amax(),
        dominant_mode,
    ))
}

impl Spectrum {
    /// The spectrum of `spec`'s loop from its eigenvalues (by decreasing modulus).
    fn of(
        variant: &Variant,
        eigenvalues: Vec<(f64, f64)>,
        period: f64,
        about: LinearisedAbout,
        fixed_point_residual: f64,
        dominant_mode: Option<DominantMode>,
    ) -> Self {
        let spectral_radius = eigenvalues.first().map_or(0.0, |l| l.0.hypot(l.1));
        let (spec, resolved) = (&variant.spec, &variant.controller);
        Spectrum {
            name: spec.name.clone(),
            space: spec.controller.kind,
            alpha: resolved.alpha(),
            force_loop: resolved.force_loop(),
            object: spec.object.kind(),
            neutral_modes: eigenvalues
                .iter()
                .filter(|l| (l.0 - 1.0).hypot(l.1) < NEUTRAL)
                .count(),
            slowest_time_constant_s: (spectral_radius < 1.0 - NEUTRAL)
                .then(|| -period / spectral_radius.ln()),
            period_s: period,
            about,
            spectral_radius,
            eigenvalues,
            fixed_point_residual,
            dominant_mode,
        }
    }
}

/// [`spectrum`] of a spatial variant (`arms = "whole"`): the sampled loop of the law of
/// dimension 6 on the whole arms, about the 6-D predictor's equilibrium of the goal.
fn spatial_spectrum(variant: &Variant, period: f64) -> Result<Spectrum, RunError> {
    crate::whole_arm_gains::on_whole_arm_joints!(variant, spatial_spectrum_on(variant, period))
}

fn spatial_spectrum_on<const N: usize, const K: usize>(
    variant: &Variant,
    period: f64,
) -> Result<Spectrum, RunError> {
    let spec = &variant.spec;
    let fail = |error| RunError::Control {
        variant: spec.name.clone(),
        time: 0.0,
        error,
    };
    let setup = crate::spatial::SpatialSetup::<N, K>::new(variant)?;
    let mut config = setup.config.clone();
    config.ft_sensor = FtSensor::ideal();
    config.resolver_quantum = None;
    let plant = ReferencePlant::new(&config)
        .map_err(|e| RunError::Input(variant.input_error("plant", e.to_string())))?;
    let mut law = setup.law.clone();
    law.hold().map_err(fail)?;
    let predicted = setup.predict(&law).map_err(fail)?;
    check_limits(&config.arms, &predicted.state.q).map_err(|reason| RunError::Analysis {
        variant: spec.name.clone(),
        reason: reason.to_string(),
    })?;
    let q: Vec<f64> = predicted
        .state
        .q
        .iter()
        .flat_map(|q| q.iter().copied())
        .collect();
    let (eigenvalues, residual) = linearise_at_rest(
        plant,
        law,
        &q,
        Sampling::new(spec.controller.velocity, spec.controller.delay, period),
        period,
        &spec.name,
    )?;
    Ok(Spectrum::of(
        variant,
        eigenvalues,
        period,
        LinearisedAbout::PredictedEquilibrium,
        residual,
        None,
    ))
}

/// The eigenvalues (by decreasing modulus) of the one-period map of any torque-controlled
/// `controller` on any `plant` whose state can be set, linearised about the rest state at the
/// joint positions `q` (both arms stacked; exact velocities, no delay), and the fixed-point
/// residual `‖F(x*) − x*‖` there: a loop the scenario files do not describe yet (the spatial
/// laws on the whole arms) analysed as [`spectrum`] analyses a variant.
pub fn rest_spectrum<P: Plant + PlantState, C: Controller>(
    plant: P,
    controller: C,
    q: &[f64],
    period: f64,
    name: &str,
) -> Result<(Vec<(f64, f64)>, f64), RunError> {
    linearise_at_rest(
        plant,
        controller,
        q,
        Sampling::new(crate::sampling::VelocitySource::Exact, 0, period),
        period,
        name,
    )
}

/// The eigenvalues and the fixed-point residual of the one-period map of `controller` on
/// `plant` through `sampling`, about the rest state at `q`.
fn linearise_at_rest<P: Plant + PlantState, C: Controller>(
    plant: P,
    controller: C,
    q: &[f64],
    sampling: Sampling,
    period: f64,
    name: &str,
) -> Result<(Vec<(f64, f64)>, f64), RunError> {
    let mut loop_ = SampledLoop::new(plant, controller, sampling, period, name);
    let x = loop_
        .lp
        .plant
        .rest_state(q)
        .map_err(|e| RunError::Analysis {
            variant: name.to_string(),
            reason: e.to_string(),
        })?;
    loop_.plant_len = x.len();
    let x0 = loop_.at_rest(&x)?;
    let fx0 = loop_.map(&x0)?;
    let a = one_period_jacobian(&mut loop_, &x0)?;
    Ok((balanced_eigenvalues(a, name)?, (fx0 - x0).amax()))
}

/// The mode of eigenvalue `l = (re, im)` of the one-period map `a` (unbalanced) at `x0`: its
/// eigenvector by inverse iteration, its kinetic energy split between the arms
/// (`½ q̇ᵀ M(q) q̇`) and the beam's segments (`½ Σ m |v|² + ωᵀ I ω`, at rest orientation), both
/// from the velocity part of the vector (`|Re|² + |Im|²`).
fn dominant_mode(
    a: &DMatrix<f64>,
    l: (f64, f64),
    period: f64,
    arms: &[sim::ArmPlant],
    dofs: &[usize],
    x0: &DVector<f64>,
    (beam, axes): (&beam::Beam, &nalgebra::UnitQuaternion<f64>),
) -> Option<DominantMode> {
    use nalgebra::Complex;
    let n = a.nrows();
    let lambda = Complex::new(l.0, l.1);
    // Shifted off the eigenvalue so that the solve is regular; a few iterations converge.
    let shift = lambda * (1.0 + 1e-9);
    let m = DMatrix::from_fn(n, n, |r, c| {
        Complex::new(a[(r, c)], 0.0)
            - if r == c {
                shift
            } else {
                Complex::new(0.0, 0.0)
            }
    });
    let lu = m.lu();
    let mut v = DVector::from_element(n, Complex::new(1.0, 0.0));
    for _ in 0..4 {
        v = lu.solve(&v)?;
        let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v /= Complex::new(norm, 0.0);
    }
    let joints: usize = dofs.iter().sum();
    let mut arm_energy = 0.0;
    for (k, arm) in arms.iter().enumerate() {
        let at: usize = dofs[..k].iter().sum();
        let q: Vec<f64> = (0..dofs[k]).map(|i| x0[at + i]).collect();
        let mut ws = robot::Workspace::new(&arm.model);
        for part in [|z: &Complex<f64>| z.re, |z: &Complex<f64>| z.im] {
            let qd: Vec<f64> = (0..dofs[k]).map(|i| part(&v[joints + at + i])).collect();
            arm_energy += robot::kinetic_energy(&arm.model, &mut ws, &q, &qd);
        }
    }
    let mut beam_energy = 0.0;
    let r = axes.to_rotation_matrix();
    for (i, s) in beam.segments.iter().enumerate() {
        let at = 2 * joints + 12 * i;
        let inertia =
            r.matrix() * nalgebra::Matrix3::from_diagonal(&s.inertia) * r.matrix().transpose();
        let velocity: f64 = (6..9).map(|k| v[at + k].norm_sqr()).sum();
        let spin = |part: fn(&Complex<f64>) -> f64| {
            let w = Vector3::new(part(&v[at + 9]), part(&v[at + 10]), part(&v[at + 11]));
            w.dot(&(inertia * w))
        };
        beam_energy += 0.5 * s.mass * velocity + 0.5 * (spin(|z| z.re) + spin(|z| z.im));
    }
    let total = arm_energy + beam_energy;
    let frequency_hz = l.1.atan2(l.0).abs() / (std::f64::consts::TAU * period);
    let held = beam::modes::modes(beam, beam::modes::Boundary::ClampedClamped);
    let nearest = held.iter().min_by(|p, q| {
        let d = |m: &beam::modes::Mode| (m.omega / std::f64::consts::TAU - frequency_hz).abs();
        d(p).total_cmp(&d(q))
    })?;
    Some(DominantMode {
        frequency_hz,
        growth_per_s: l.0.hypot(l.1).ln() / period,
        beam_energy_fraction: if total > 0.0 {
            beam_energy / total
        } else {
            0.0
        },
        nearest_beam_mode: (
            format!("{:?}", nearest.kind),
            nearest.omega / std::f64::consts::TAU,
        ),
    })
}

/// The predicted joint positions `q` inside every joint's limits, or which one is not.
fn check_limits<const N: usize>(
    arms: &[sim::ArmPlant],
    q: &[nalgebra::SVector<f64, N>],
) -> Result<(), String> {
    for (arm, q) in arms.iter().zip(q) {
        for (joint, &v) in arm.model.joints.iter().zip(q.iter()) {
            let l = &joint.limits;
            if !(l.lower..=l.upper).contains(&v) {
                return Err(format!(
                    "the predicted equilibrium puts {} {} at {v:.4}, beyond its limits [{}, {}]: \
                     no equilibrium to linearise about",
                    arm.name, joint.name, l.lower, l.upper
                ));
            }
        }
    }
    Ok(())
}

/// `∂F/∂x` at `x0` by central differences.
fn one_period_jacobian<P: Plant + PlantState, C: Controller + ?Sized>(
    loop_: &mut SampledLoop<P, C>,
    x0: &DVector<f64>,
) -> Result<DMatrix<f64>, RunError> {
    let n = x0.len();
    let steps = loop_.steps();
    let mut a = DMatrix::zeros(n, n);
    for (j, &h) in steps.iter().enumerate() {
        let mut x = x0.clone();
        x[j] += h;
        let plus = loop_.map(&x)?;
        x[j] -= 2.0 * h;
        let minus = loop_.map(&x)?;
        a.set_column(j, &((plus - minus) / (2.0 * h)));
    }
    Ok(a)
}

/// Diagonal similarity scaling by powers of 2 that equalises each row's and column's
/// off-diagonal norms (Parlett & Reinsch, 1969; LAPACK's `gebal`). The state mixes radians,
/// rad/s and N·m, so the map's blocks differ by orders of magnitude, which nalgebra's QR
/// iteration does not cope with; nalgebra has no balancing, hence this one.
fn balance(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    for _ in 0..100 {
        let mut done = true;
        for i in 0..n {
            let off = |v: f64, k: usize| if k == i { 0.0 } else { v.abs() };
            let c: f64 = a
                .column(i)
                .iter()
                .enumerate()
                .map(|(k, v)| off(*v, k))
                .sum();
            let r: f64 = a.row(i).iter().enumerate().map(|(k, v)| off(*v, k)).sum();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let (mut f, mut cs, total) = (1.0, c, c + r);
            while cs < r / 2.0 {
                f *= 2.0;
                cs *= 4.0;
            }
            while cs >= 2.0 * r {
                f /= 2.0;
                cs /= 4.0;
            }
            if (cs + r) / f < 0.95 * total {
                done = false;
                a.row_mut(i).scale_mut(1.0 / f);
                a.column_mut(i).scale_mut(f);
            }
        }
        if done {
            break;
        }
    }
}

/// The eigenvalues of the one-period map `a` of `name`, balanced first ([`balance`]).
fn balanced_eigenvalues(mut a: DMatrix<f64>, name: &str) -> Result<Vec<(f64, f64)>, RunError> {
    balance(&mut a);
    eigenvalues(a).ok_or_else(|| RunError::Analysis {
        variant: name.to_string(),
        reason: "the Schur iteration on the one-period map did not converge".into(),
    })
}

/// Eigenvalues by decreasing modulus; `None` if the Schur iteration does not converge.
fn eigenvalues(a: DMatrix<f64>) -> Option<Vec<(f64, f64)>> {
    // Deflation at 1e-12 relative, else 1e-10: below the ≈ 1e-9 the central differences
    // resolve; nalgebra's QR iteration (no exceptional shifts) may cycle at machine precision on
    // the repeated eigenvalue 1 of a continuum of equilibria.
    let schur = [1e-12, 1e-10]
        .into_iter()
        .find_map(|eps| nalgebra::linalg::Schur::try_new(a.clone(), eps, 100_000))?;
    let mut l: Vec<(f64, f64)> = schur
        .complex_eigenvalues()
        .iter()
        .map(|z| (z.re, z.im))
        .collect();
    l.sort_by(|p, q| {
        q.0.hypot(q.1)
            .total_cmp(&p.0.hypot(p.1))
            .then(q.1.total_cmp(&p.1))
    });
    Some(l)
}

/// The [`ClosedLoop`] of a run seen as a map of its state: the plant's `[q; q̇]` followed by
/// the [`Sampling`] state (previous positions, queued torques). Any plant whose state can be
/// set ([`PlantState`]) will do.
struct SampledLoop<'a, P: Plant + PlantState, C: Controller + ?Sized = PlanarTasked> {
    lp: ClosedLoop<P, C>,
    dofs: Vec<usize>,
    /// Length of the plant's part of the state (joints, then an object's own bodies).
    plant_len: usize,
    name: &'a str,
}

impl<'a, P: Plant + PlantState, C: Controller> SampledLoop<'a, P, C> {
    /// `controller` on `plant` with `sampling`, every `period` s; the plant's part of the
    /// state is `[q; q̇]` until a rest state says otherwise (an object's own bodies).
    fn new(plant: P, controller: C, sampling: Sampling, period: f64, name: &'a str) -> Self {
        let dofs = controller.dofs().to_vec();
        Self {
            lp: ClosedLoop::new(Box::new(plant), Box::new(controller), sampling, period),
            plant_len: 2 * dofs.iter().sum::<usize>(),
            dofs,
            name,
        }
    }
}

impl<P: Plant + PlantState, C: Controller + ?Sized> SampledLoop<'_, P, C> {
    /// Sense, sample and run the law: the torques it computes at the plant's current state
    /// (the analysable laws answer torques: [`analysable`]).
    fn answer(&mut self) -> Result<Vec<f64>, RunError> {
        self.lp.sense();
        self.lp.control().map_err(|e| step_error(self.name, e))?;
        (self.lp.command.arms.iter())
            .map(|a| match a {
                ArmCommand::Torque(t) => Ok(t.iter().copied()),
                ArmCommand::Position { .. } => Err(RunError::Analysis {
                    variant: self.name.to_string(),
                    reason: "the law answered position references: not a torque-controlled loop"
                        .into(),
                }),
            })
            .collect::<Result<Vec<_>, _>>()
            .map(|arms| arms.into_iter().flatten().collect())
    }

    fn tick(&mut self) -> Result<(), RunError> {
        self.lp.step().map_err(|e| step_error(self.name, e))
    }

    fn plant_len(&self) -> usize {
        self.plant_len
    }

    /// The loop's state with the plant at its current state.
    fn state(&self) -> DVector<f64> {
        let z = self.lp.sampling.state(&self.dofs);
        let x = self.lp.plant.state();
        DVector::from_iterator(x.len() + z.len(), x.iter().copied().chain(z))
    }

    /// The loop's state at rest at the plant state `x` (q̇ = 0): previous positions equal to
    /// the current ones, and every queued torque the one the law answers there.
    fn at_rest(&mut self, x: &DVector<f64>) -> Result<DVector<f64>, RunError> {
        let n = self.dofs.iter().sum();
        let q = x.rows(0, n).into_owned();
        let z = self.lp.sampling.rest_state(q.as_slice(), &vec![0.0; n]);
        self.lp.sampling.set_state(&self.dofs, &z);
        self.set_plant(x)?;
        let tau = self.answer()?;
        let z = self.lp.sampling.rest_state(q.as_slice(), &tau);
        self.lp.sampling.set_state(&self.dofs, &z);
        Ok(self.state())
    }

    /// Central-difference step of each state component.
    fn steps(&self) -> Vec<f64> {
        let n: usize = self.dofs.iter().sum();
        let torques = n * self.lp.sampling.delay();
        let total = self.plant_len() + self.lp.sampling.state_len(&self.dofs);
        (0..total)
            .map(|i| {
                if i >= total - torques {
                    TORQUE_STEP
                } else {
                    STEP
                }
            })
            .collect()
    }

    fn set_plant(&mut self, x: &DVector<f64>) -> Result<(), RunError> {
        self.lp
            .plant
            .set_state(&x.rows(0, self.plant_len()).into_owned())
            .map_err(|reason| RunError::Analysis {
                variant: self.name.to_string(),
                reason: reason.to_string(),
            })
    }

    /// `F(x)`: the state one period after `x`.
    fn map(&mut self, x: &DVector<f64>) -> Result<DVector<f64>, RunError> {
        self.set_plant(x)?;
        let z = x.rows(self.plant_len(), x.len() - self.plant_len());
        self.lp.sampling.set_state(&self.dofs, z.as_slice());
        self.tick()?;
        Ok(self.state())
    }
}
