//! Friction grasps against theory: the two-pad closed form `2 μ f_n = m (g + a)`, the cone
//! program against it and against its own optimality, the ray's closed form against a
//! bisection on the cone check.

mod common;

use common::Lcg;
use control::friction_grasp::{
    FrictionGrasp, FrictionGraspError, PadContact, SOLVER_TOLERANCE, SetPointSpec,
};
use control::grasp::Arms;
use cooperative::object_dynamics::{RigidObject, inverse_dynamics};
use nalgebra::{DMatrix, Matrix3, Rotation3, Unit, Vector3, Vector6};

const G: f64 = 9.81;

fn gravity() -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -G)
}

/// `h_ext = [m (a_C − g); Γα + ω × Γω]` (2.52).
fn load(
    object: &RigidObject,
    a_c: Vector3<f64>,
    alpha: Vector3<f64>,
    omega: Vector3<f64>,
) -> Vector6<f64> {
    let v = Vector6::new(0.0, 0.0, 0.0, omega.x, omega.y, omega.z);
    let v_dot = Vector6::new(a_c.x, a_c.y, a_c.z, alpha.x, alpha.y, alpha.z);
    inverse_dynamics(object, &v, &v_dot, &gravity())
}

fn cube(mass: f64) -> RigidObject {
    RigidObject {
        mass,
        inertia: Matrix3::identity() * mass * 0.2 * 0.2 / 6.0,
    }
}

const MASS: f64 = 2.0;
const MU: f64 = 0.5;

/// A box of half-width 0.1 m centred at `C`, squeezed along x by two vertical pads: arm 1 on
/// the −x face pressing +x, arm 2 on the +x face pressing −x, each end-effector origin 2 cm
/// behind its pad.
fn box_grasp(mu: f64) -> FrictionGrasp<2> {
    let c = Vector3::new(0.6, 0.0, 0.8);
    let x = Vector3::x();
    let pad = |arm, side: f64| PadContact {
        arm,
        centre: c + x * (0.1 * side),
        normal: Unit::new_normalize(-x * side),
        mu,
    };
    FrictionGrasp::new(
        [c - x * 0.12, c + x * 0.12],
        c,
        vec![pad(0, -1.0), pad(1, 1.0)],
    )
    .unwrap()
}

fn compose<const K: usize>(
    grasp: &FrictionGrasp<K>,
    h_ext: &Vector6<f64>,
    e: &Arms<6, K>,
) -> Arms<6, K> {
    grasp.maps().compose_excess(h_ext, e)
}

#[test]
fn two_vertical_pads_hold_a_still_box_from_two_mu_fn_equal_mg() {
    let grasp = box_grasp(MU);
    let h_ext = load(
        &cube(MASS),
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::zeros(),
    );
    let sq = grasp
        .parallel_squeeze(&h_ext, &SetPointSpec::margin(0.0))
        .unwrap();
    let expected = MASS * G / (2.0 * MU);
    let rel = (sq.min_normal_force - expected).abs() / expected;
    println!(
        "f_n,min = {:.15} N, m g / (2μ) = {expected:.15} N, relative error {rel:.2e}",
        sq.min_normal_force
    );
    assert!(rel <= 1e-12);

    let at = |f_n: f64| grasp.check(&compose(&grasp, &h_ext, &sq.unit.map(|e| e * f_n)));
    let exact = at(sq.min_normal_force);
    println!(
        "friction use at f_n,min: {:?}",
        exact
            .pads
            .iter()
            .map(|p| p.friction_use)
            .collect::<Vec<_>>()
    );
    assert!((exact.worst_use - 1.0).abs() <= 1e-12);
    for pad in &exact.pads {
        assert!((pad.normal_force - expected).abs() <= 1e-12 * expected);
        assert!(pad.margin.abs() <= 1e-12 * expected);
    }
    let below = at(sq.min_normal_force * (1.0 - 1e-9));
    let above = at(sq.min_normal_force * (1.0 + 1e-9));
    println!(
        "use at f_n,min (1 ∓ 1e-9): {:.12} (holds {}), {:.12} (holds {})",
        below.worst_use, below.holds, above.worst_use, above.holds
    );
    assert!(!below.holds && above.holds);

    // The ray along the unit squeeze is the same closed form.
    let ray = grasp
        .squeeze_range(&grasp.maps().share_external(&h_ext), &sq.unit)
        .unwrap();
    println!(
        "ray along the unit squeeze: s_min = {:.15}, s_max = {}",
        ray.min, ray.max
    );
    assert!((ray.min - expected).abs() <= 1e-12 * expected && ray.max == f64::INFINITY);

    // The set point with a margin: use = 1 − margin, and the two-arm h_int of (4.25) is a
    // compression (negative along EE 1 → EE 2, +x).
    let spec = SetPointSpec::margin(0.25);
    let set = grasp.parallel_squeeze(&h_ext, &spec).unwrap();
    let h_int = set.internal();
    let checked = grasp.check(&grasp.maps().compose(&h_ext, &h_int));
    println!(
        "margin 0.25: f_n,d = {:.6} N, h_int = {:?}, use {:.15}",
        set.normal_force,
        h_int.as_slice(),
        checked.worst_use
    );
    assert!((set.normal_force - expected / 0.75).abs() <= 1e-12 * expected);
    assert!(
        (h_int - Vector6::new(-set.normal_force, 0.0, 0.0, 0.0, 0.0, 0.0)).norm()
            <= 1e-12 * expected
    );
    assert!((checked.worst_use - 0.75).abs() <= 1e-12 && checked.holds);
}

#[test]
fn accelerating_upward_needs_m_g_plus_a_over_two_mu() {
    let grasp = box_grasp(0.3);
    for a in [0.5, 2.0, 5.0] {
        let h_ext = load(
            &cube(MASS),
            Vector3::new(0.0, 0.0, a),
            Vector3::zeros(),
            Vector3::zeros(),
        );
        let f_n = grasp
            .parallel_squeeze(&h_ext, &SetPointSpec::margin(0.0))
            .unwrap()
            .min_normal_force;
        let expected = MASS * (G + a) / (2.0 * 0.3);
        let rel = (f_n - expected).abs() / expected;
        println!(
            "a = {a} m/s²: f_n,min = {f_n:.12} N, m (g + a)/(2μ) = {expected:.12} N, relative error {rel:.2e}"
        );
        assert!(rel <= 1e-12);
    }
}

/// The pads' internal forces `g_i` (pad order) of the excesses `e` of pad arms.
fn pad_forces<const K: usize>(grasp: &FrictionGrasp<K>, e: &Arms<6, K>) -> Vec<Vector3<f64>> {
    grasp
        .pads()
        .iter()
        .map(|p| e[p.arm].fixed_rows::<3>(0).into_owned())
        .collect()
}

/// The cone program's error against the closed form, relative to `f_n,d`, as measured with
/// clarabel's gap and feasibility tolerances at [`SOLVER_TOLERANCE`] (1e-10): 1.64e-11.
const SOCP_MEASURED: f64 = 1.7e-11;

#[test]
fn the_cone_program_on_two_parallel_pads_is_the_closed_form() {
    let grasp = box_grasp(MU);
    let h_ext = load(
        &cube(MASS),
        Vector3::new(0.4, -0.3, 1.0),
        Vector3::zeros(),
        Vector3::zeros(),
    );
    let mut worst: f64 = 0.0;
    for margin in [0.0, 0.2, 0.5] {
        let spec = SetPointSpec::margin(margin);
        let closed = grasp.parallel_squeeze(&h_ext, &spec).unwrap();
        let socp = grasp.cone_set_point(&h_ext, &spec).unwrap();
        let expected = pad_forces(&grasp, &closed.excess);
        let got = pad_forces(&grasp, &socp.excess);
        let err = (0..2)
            .map(|i| (got[i] - expected[i]).norm())
            .fold(0.0, f64::max)
            / closed.normal_force;
        worst = worst.max(err);
        println!(
            "margin {margin}: closed f_n,d = {:.9} N, SOCP g = {:?} ({} iterations), relative error {err:.2e}",
            closed.normal_force,
            got[0].as_slice(),
            socp.iterations
        );
        assert!(
            (socp.internal() - closed.internal()).norm()
                <= 3.0 * SOCP_MEASURED * closed.normal_force
        );
    }
    println!("SOLVER_TOLERANCE {SOLVER_TOLERANCE:.0e}: worst relative error {worst:.2e}");
    assert!(worst <= 3.0 * SOCP_MEASURED);

    // A floor on the normal force with nothing to hold: both give the floor.
    let still = Vector6::zeros();
    let spec = SetPointSpec {
        margin: 0.1,
        min_normal_force: 5.0,
    };
    let closed = grasp.parallel_squeeze(&still, &spec).unwrap();
    let socp = grasp.cone_set_point(&still, &spec).unwrap();
    println!(
        "no load, floor 5 N: closed {:.9} N, SOCP {:.9} N",
        closed.normal_force, socp.pad_forces[0].x
    );
    assert!((closed.normal_force - 5.0).abs() <= 1e-12);
    assert!((socp.pad_forces[0].x - 5.0).abs() <= 3.0 * SOCP_MEASURED * 5.0);
}

/// Three arms about a cylinder of radius 0.1 m: pads at 120° in the horizontal plane of `C`,
/// each normal radial and inward but the second tilted 15° upward; end-effector origins 3 cm
/// outside their pads.
fn three_pads(mu: f64) -> FrictionGrasp<3> {
    let c = Vector3::new(0.5, 0.1, 1.0);
    let mut origins = [Vector3::zeros(); 3];
    let pads = (0..3)
        .map(|k| {
            let theta = 0.3 + k as f64 * 2.0 * std::f64::consts::PI / 3.0;
            let radial = Vector3::new(theta.cos(), theta.sin(), 0.0);
            origins[k] = c + radial * 0.13;
            let tilt = if k == 1 { 15f64.to_radians() } else { 0.0 };
            let axis = Unit::new_normalize(Vector3::z().cross(&radial));
            PadContact {
                arm: k,
                centre: c + radial * 0.1,
                normal: Unit::new_normalize(Rotation3::from_axis_angle(&axis, -tilt) * -radial),
                mu,
            }
        })
        .collect();
    FrictionGrasp::new(origins, c, pads).unwrap()
}

fn moving_load() -> Vector6<f64> {
    let object = RigidObject {
        mass: 1.5,
        inertia: Matrix3::new(0.010, 0.001, 0.0, 0.001, 0.012, 0.0005, 0.0, 0.0005, 0.008),
    };
    load(
        &object,
        Vector3::new(0.8, -0.4, 1.5),
        Vector3::new(0.5, 0.3, -0.4),
        Vector3::new(0.2, -0.1, 0.6),
    )
}

/// An orthonormal basis (columns) of the internal forces of pads through their centres: the
/// null space of `[Σ g_i; Σ (c_i − C) × g_i]`.
fn internal_force_basis<const K: usize>(grasp: &FrictionGrasp<K>) -> DMatrix<f64> {
    let p = grasp.pads().len();
    let mut a = DMatrix::zeros(6, 3 * p);
    for (i, pad) in grasp.pads().iter().enumerate() {
        a.view_mut((0, 3 * i), (3, 3))
            .copy_from(&Matrix3::identity());
        a.view_mut((3, 3 * i), (3, 3))
            .copy_from(&(pad.centre - grasp.centre()).cross_matrix());
    }
    // The projector onto the null space, I − U Uᵀ with U the range of Aᵀ; its unit eigenvectors.
    let svd = a.transpose().svd(true, false);
    let u = svd.u.unwrap();
    let mut proj = DMatrix::<f64>::identity(3 * p, 3 * p);
    for (j, &sigma) in svd.singular_values.iter().enumerate() {
        if sigma > 1e-9 {
            proj -= u.column(j) * u.column(j).transpose();
        }
    }
    let eigen = proj.symmetric_eigen();
    let cols: Vec<usize> = (0..3 * p).filter(|&i| eigen.eigenvalues[i] > 0.5).collect();
    DMatrix::from_fn(3 * p, cols.len(), |r, c| eigen.eigenvectors[(r, cols[c])])
}

#[test]
fn the_cone_program_on_three_tilted_pads_holds_reproduces_the_load_and_is_optimal() {
    let (mu, margin) = (0.6, 0.2);
    let grasp = three_pads(mu);
    let h_ext = moving_load();
    let spec = SetPointSpec::margin(margin);
    let set = grasp.cone_set_point(&h_ext, &spec).unwrap();
    let check = grasp.check(&set.wrenches);
    let uses: Vec<f64> = check.pads.iter().map(|p| p.friction_use).collect();
    let residual = (grasp.maps().external(&set.wrenches) - h_ext).norm();
    println!(
        "h_ext = {:?}\nSOCP ({} iterations): Σ‖g‖² = {:.9} N², uses {uses:?} (limit 1 − margin = {}), ‖W h − h_ext‖ = {residual:.2e}",
        h_ext.as_slice(),
        set.iterations,
        set.objective,
        1.0 - margin
    );
    for (i, g) in set.pad_forces.iter().enumerate() {
        println!(
            "  pad {i}: g = {:?}, f_n = {:.6} N",
            g.as_slice(),
            check.pads[i].normal_force
        );
    }
    // Measured: the binding uses 1 − margin − 4e-12 and − 9e-12, inside the solver's tolerance.
    assert!(check.holds && uses.iter().all(|&u| u <= 1.0 - margin + SOLVER_TOLERANCE));
    assert!(residual <= 1e-9);

    // Optimal: no feasible step inside the internal forces lowers Σ‖g‖².
    let basis = internal_force_basis(&grasp);
    assert_eq!(basis.ncols(), 3);
    let reduced = FrictionGrasp::new(
        *grasp.origins(),
        *grasp.centre(),
        grasp
            .pads()
            .iter()
            .map(|p| PadContact {
                mu: spec.effective_mu(p),
                ..*p
            })
            .collect(),
    )
    .unwrap();
    let g0 = DMatrix::from_iterator(9, 1, set.pad_forces.iter().flat_map(|g| g.iter().copied()));
    let mut rng = Lcg(29);
    let (mut feasible, mut least_gain) = (0, f64::INFINITY);
    for _ in 0..2000 {
        let coef = DMatrix::from_fn(3, 1, |_, _| rng.signed(1.0));
        let step = &basis * coef;
        for scale in [1e-5, 1e-3, 1e-1, 1.0] {
            let g = &g0 + &step * (scale * g0.norm());
            let forces: Vec<Vector3<f64>> = (0..3)
                .map(|i| Vector3::new(g[3 * i], g[3 * i + 1], g[3 * i + 2]))
                .collect();
            let e = grasp.pad_force_excess(&forces);
            if reduced.check(&compose(&grasp, &h_ext, &e)).holds {
                feasible += 1;
                let objective: f64 = forces.iter().map(|g| g.norm_squared()).sum();
                least_gain = least_gain.min(objective - set.objective);
            }
        }
    }
    println!(
        "{feasible} feasible perturbations of 8000 (steps 1e-5 … 1 of ‖g‖): least change of Σ‖g‖² {least_gain:.3e} N²"
    );
    assert!(feasible > 100 && least_gain >= -1e-7 * set.objective);

    // Along its own direction the optimum is the ray's minimum squeeze in the reduced cones.
    let ray = reduced
        .squeeze_range(&grasp.maps().share_external(&h_ext), &set.excess)
        .unwrap();
    println!(
        "ray along the set point in the μ_eff cones: s_min = {:.12}, s_max = {}",
        ray.min, ray.max
    );
    // Measured 1 − 1.3e-11.
    assert!((ray.min - 1.0).abs() <= 3.0 * SOCP_MEASURED);
}

/// The smallest `s` in `(low, high]` at which `holds(s)` — `holds(low)` false, `holds(high)` true.
fn bisect(mut low: f64, mut high: f64, holds: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (low + high);
        if mid <= low || mid >= high {
            break;
        }
        if holds(mid) { high = mid } else { low = mid }
    }
    high
}

#[test]
fn the_rays_minimum_squeeze_is_a_bisection_on_the_cone_check() {
    let grasp = three_pads(0.5);
    let h_ext = moving_load();
    let base = grasp.maps().share_external(&h_ext);
    // A squeeze with a shear: the radial squeeze of the set point plus an internal force along
    // the triangle's edges, so the pads' tangential forces change with s (the quadratic case).
    let set = grasp
        .cone_set_point(&h_ext, &SetPointSpec::margin(0.0))
        .unwrap();
    let basis = internal_force_basis(&grasp);
    let shear: Vec<Vector3<f64>> = (0..3)
        .map(|i| {
            Vector3::new(
                basis[(3 * i, 0)],
                basis[(3 * i + 1, 0)],
                basis[(3 * i + 2, 0)],
            )
        })
        .collect();
    let shear_e = grasp.pad_force_excess(&shear);
    let scale = set.objective.sqrt();
    // Rays from W† h_ext along the set point's squeeze with a shear; and from a base sheared
    // off its cones back through a holding squeeze (at s = 2) and, for the larger κ, out again
    // (both ends finite).
    let mut rays: Vec<(String, Arms<6, 3>, Arms<6, 3>)> = [0.15, 0.17, 0.19, 0.6]
        .iter()
        .map(|&fraction| {
            let d = std::array::from_fn(|k| set.excess[k] + shear_e[k] * (scale * fraction));
            (format!("shear {fraction}"), base, d)
        })
        .collect();
    for kappa in [0.6 * scale, 1.5 * scale] {
        let sheared = grasp
            .maps()
            .spread_excess(&shear_e.map(|e| e * (2.0 * kappa)));
        rays.push((
            format!("sheared base, κ = {kappa:.3}"),
            std::array::from_fn(|k| base[k] + sheared[k]),
            std::array::from_fn(|k| set.excess[k] - shear_e[k] * kappa),
        ));
    }
    let (mut finite_max, mut never) = (0, 0);
    for (label, base, direction) in &rays {
        let at = |s: f64| {
            let spread = grasp.maps().spread_excess(&direction.map(|e| e * s));
            grasp.check(&std::array::from_fn(|k| base[k] + spread[k]))
        };
        let holds = |s: f64| at(s).holds;
        assert!(!holds(0.0));
        let range = match grasp.squeeze_range(base, direction) {
            Ok(range) => range,
            Err(FrictionGraspError::PadNeverHolds { pad }) => {
                // Confirm on a fine grid of s that the pad's use stays above 1.
                let least = (0..=100_000)
                    .map(|i| at(i as f64 * 1e-3).pads[pad].friction_use)
                    .fold(f64::INFINITY, f64::min);
                println!("{label}: pad {pad} never holds; least use on s ∈ [0, 100]: {least:.6}");
                assert!(least > 1.0);
                never += 1;
                continue;
            }
            Err(e) => panic!("{e}"),
        };
        let inside = 0.5 * (range.min + range.max.min(10.0 * range.min));
        let low = bisect(0.0, inside, holds);
        println!(
            "{label}: ray s ∈ [{:.15}, {:.15}], binding pad {:?}; bisection s_min = {low:.15}, |Δ| = {:.2e}",
            range.min,
            range.max,
            range.binding,
            (low - range.min).abs()
        );
        assert!((low - range.min).abs() <= 1e-9);
        if range.max.is_finite() {
            finite_max += 1;
            let high = -bisect(-(10.0 * range.max), -inside, |s| holds(-s));
            println!(
                "  bisection s_max = {high:.15}, |Δ| = {:.2e}",
                (high - range.max).abs()
            );
            assert!((high - range.max).abs() <= 1e-9);
        }
    }
    assert!(
        finite_max > 0 && never > 0,
        "rays tried: a finite upper end {finite_max}, never holding {never}"
    );
}

#[test]
fn the_predictor_says_hold_or_slip_and_the_minimum_squeeze() {
    let grasp = box_grasp(MU);
    let h_ext = load(
        &cube(MASS),
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::zeros(),
        Vector3::zeros(),
    );
    let f_min = MASS * (G + 1.0) / (2.0 * MU);
    // The regulator squeezes by h_int (4.25) along x: compression negative.
    for f in [0.5 * f_min, 0.99 * f_min, 1.01 * f_min, 3.0 * f_min] {
        let p = grasp.predict_internal(&h_ext, &Vector6::new(-f, 0.0, 0.0, 0.0, 0.0, 0.0));
        let s = p.squeeze.unwrap();
        println!(
            "squeeze {f:.3} N: holds {}, worst use {:.6}, margins {:?}, s_min = {:.9} (f_n,min/f = {:.9})",
            p.cones.holds,
            p.cones.worst_use,
            p.cones.pads.iter().map(|c| c.margin).collect::<Vec<_>>(),
            s.min,
            f_min / f
        );
        assert_eq!(p.cones.holds, f >= f_min);
        assert_eq!(p.cones.holds, s.min <= 1.0 && 1.0 <= s.max);
        assert!((s.min - f_min / f).abs() <= 1e-12 * f_min / f);
    }
    // A regulator that pulls the pads apart never holds.
    let apart = grasp.predict_internal(&h_ext, &Vector6::new(10.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    assert!(!apart.cones.holds && apart.cones.worst_use == f64::INFINITY);
    assert_eq!(
        apart.squeeze,
        Err(FrictionGraspError::PadNeverHolds { pad: 0 })
    );
}

#[test]
fn ill_posed_grasps_are_typed_errors() {
    let c = Vector3::zeros();
    let pad = |arm, mu, nx: f64| PadContact {
        arm,
        centre: Vector3::new(-nx * 0.1, 0.0, 0.0),
        normal: Unit::new_normalize(Vector3::new(nx, 0.0, 0.0)),
        mu,
    };
    let origins = [Vector3::new(-0.1, 0.0, 0.0), Vector3::new(0.1, 0.0, 0.0)];
    for mu in [0.0, -0.5, f64::NAN, f64::INFINITY] {
        let e = FrictionGrasp::new(origins, c, vec![pad(0, mu, 1.0)]).unwrap_err();
        assert!(
            matches!(e, FrictionGraspError::BadFriction { pad: 0, .. }),
            "{e}"
        );
    }
    let e = FrictionGrasp::new(origins, c, vec![pad(2, 0.5, 1.0)]).unwrap_err();
    assert_eq!(
        e,
        FrictionGraspError::NoSuchArm {
            pad: 0,
            arm: 2,
            arms: 2
        }
    );
    let e = FrictionGrasp::new(origins, c, vec![pad(1, 0.5, 1.0), pad(1, 0.5, -1.0)]).unwrap_err();
    assert_eq!(e, FrictionGraspError::TwoPadsOnArm { arm: 1 });

    let h_ext = load(
        &cube(1.0),
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::zeros(),
    );
    // Both pads pressing +x: no squeeze through their centres presses both.
    let same = FrictionGrasp::new(origins, c, vec![pad(0, 0.5, 1.0), pad(1, 0.5, 1.0)]).unwrap();
    let e = same
        .parallel_squeeze(&h_ext, &SetPointSpec::margin(0.0))
        .unwrap_err();
    assert!(
        matches!(e, FrictionGraspError::NotParallelPads { pads: 2, .. }),
        "{e}"
    );
    let e = same
        .cone_set_point(&h_ext, &SetPointSpec::margin(0.0))
        .unwrap_err();
    println!("pads facing the same way: {e}");
    assert_eq!(e, FrictionGraspError::ConesInfeasible);
    let one = FrictionGrasp::new(origins, c, vec![pad(0, 0.5, 1.0)]).unwrap();
    assert_eq!(
        one.cone_set_point(&h_ext, &SetPointSpec::margin(0.0))
            .unwrap_err(),
        FrictionGraspError::TooFewPads { pads: 1 }
    );
    let good = box_grasp(MU);
    for spec in [
        SetPointSpec::margin(1.0),
        SetPointSpec::margin(-0.1),
        SetPointSpec {
            margin: 0.1,
            min_normal_force: -1.0,
        },
    ] {
        let e = good.cone_set_point(&h_ext, &spec).unwrap_err();
        assert!(matches!(e, FrictionGraspError::BadSpec { .. }), "{e}");
        let e = good.parallel_squeeze(&h_ext, &spec).unwrap_err();
        assert!(matches!(e, FrictionGraspError::BadSpec { .. }), "{e}");
    }
    let three = three_pads(0.5);
    let e = three
        .parallel_squeeze(&h_ext, &SetPointSpec::margin(0.0))
        .unwrap_err();
    assert!(
        matches!(e, FrictionGraspError::NotParallelPads { pads: 3, .. }),
        "{e}"
    );
    let nan = Vector6::repeat(f64::NAN);
    assert!(matches!(
        good.cone_set_point(&nan, &SetPointSpec::margin(0.0)),
        Err(FrictionGraspError::NonFinite { .. })
    ));
}
