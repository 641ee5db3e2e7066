//! The spatial scenarios (`arms = "whole"`: the laws of dimension 6 on the whole arms) against
//! the 6-D predictor, the closed forms of ch. 4–5 and the linearisation of their sampled loop:
//! spatial-squeeze and spatial-abs-move on both plants.

#![allow(clippy::needless_range_loop)]

use std::collections::BTreeMap;
use std::sync::OnceLock;

use control::SpatialLaw;
use control::closed_forms::{GravityErrors, joint_space_steady_state, task_space_steady_state};
use control::spatial::spatial_task_error;
use nalgebra::{SVector, Vector6};
use scenario::outcome::Outcome;
use scenario::spatial::SpatialSetup;
use scenario::{RunSpec, Scenario};

mod common;

use common::{file, root, run_all, specs};

/// Both scenarios on both plants, run once for the tests of this file: `(scenario, plant)` →
/// outcomes by variant.
fn outcomes() -> &'static BTreeMap<(String, String), BTreeMap<String, Outcome>> {
    static CELL: OnceLock<BTreeMap<(String, String), BTreeMap<String, Outcome>>> = OnceLock::new();
    CELL.get_or_init(|| {
        let mut all = BTreeMap::new();
        for name in ["spatial-squeeze", "spatial-abs-move"] {
            for plant in ["reference", "rapier"] {
                let set = format!("plant.kind=\"{plant}\"");
                let runs = run_all(name, specs(name, &[&set]));
                all.insert(
                    (name.to_string(), plant.to_string()),
                    runs.into_iter().map(|o| (o.name.clone(), o)).collect(),
                );
            }
        }
        all
    })
}

/// Within 1 % of `want`, or 0.05 N (forces, `c < 3`) / 0.005 N·m (moments).
fn close(got: f64, want: f64, c: usize, rel: f64) -> bool {
    let floor = if c < 3 { 0.05 } else { 0.005 };
    (got - want).abs() <= (rel * want.abs()).max(floor)
}

fn internal(o: &Outcome) -> [f64; 6] {
    (o.regulation().unwrap().steady_state.internal_force_world[..])
        .try_into()
        .expect("two arms' six components")
}

/// Every settled variant's six internal components within 1 % (or 0.05 N / 0.005 N·m) of the
/// 6-D predictor on both plants, the plants within 0.5 % (or the same floors) of each other;
/// every compliant variant and every α = 1 rigid one settles (the rigid force loops with the
/// thesis' K_f = 3.5 do not: a sampled loop of gain > 1 through a rigid contact).
#[test]
fn every_settled_spatial_variant_sits_on_the_6d_predictor_on_both_plants() {
    let all = outcomes();
    for name in ["spatial-squeeze", "spatial-abs-move"] {
        let reference = &all[&(name.to_string(), "reference".to_string())];
        let rapier = &all[&(name.to_string(), "rapier".to_string())];
        for (variant, o) in reference {
            let rigid = variant.ends_with("-rigid");
            let must_settle = !rigid || !o.regulation().unwrap().force_loop;
            for (plant, o) in [("reference", o), ("rapier", &rapier[variant])] {
                assert_eq!(
                    o.settled, must_settle,
                    "{name} {variant} on {plant}: settled {}",
                    o.settled
                );
                let f = o.spatial().unwrap();
                if o.settled {
                    for c in 0..6 {
                        let (got, want) = (
                            internal(o)[c],
                            o.regulation().unwrap().predicted.internal_force_world[c],
                        );
                        assert!(
                            close(got, want, c, 0.01),
                            "{name} {variant} on {plant} h_int[{c}]: {got} vs predicted {want}"
                        );
                    }
                    assert!(f.predictor_residual < 1e-9, "{}", f.predictor_residual);
                }
            }
            if must_settle {
                let (a, b) = (internal(o), internal(&rapier[variant]));
                for c in 0..6 {
                    assert!(
                        close(b[c], a[c], c, 0.005),
                        "{name} {variant} h_int[{c}]: reference {} vs rapier {}",
                        a[c],
                        b[c]
                    );
                }
            }
        }
    }
    // Not trivially: the squeeze loads all six components, the motion of spatial-abs-move too.
    let squeeze = &all[&("spatial-squeeze".to_string(), "reference".to_string())];
    let h = internal(&squeeze["joint-a1"]);
    assert!(h[1] < -90.0 && h[4].abs() > 1.0, "{h:?}");
    let moving = &all[&("spatial-abs-move".to_string(), "reference".to_string())];
    for (variant, o) in moving {
        let peak = o
            .spatial()
            .unwrap()
            .motion_internal
            .iter()
            .map(|m| m.peak)
            .collect::<Vec<_>>();
        assert!(
            peak[..3].iter().all(|&f| f > 1.0) && peak[3..].iter().all(|&m| m > 0.1),
            "{variant}: peaks during the motion {peak:?}"
        );
    }
}

/// Findings (a), (b), (d) of the thesis in 6-D (spatial-squeeze, both plants): filtering cuts
/// the squeeze (the force along the object's axis, W's y) and the torsion (the moment about it)
/// below what the loop alone leaves, which is below the unfiltered law's, at the price of larger
/// relative errors; in operational space α = 0.5 + loop has the largest relative errors.
#[test]
fn findings_a_b_d_hold_in_6d() {
    let all = outcomes();
    for plant in ["reference", "rapier"] {
        let s = &all[&("spatial-squeeze".to_string(), plant.to_string())];
        for space in ["joint", "operational"] {
            let get = |v: &str| &s[&format!("{space}-{v}")];
            let (a1, loop_, filtered) = (get("a1"), get("a1-loop"), get("a05-loop"));
            for c in [1, 4] {
                let m = [a1, loop_, filtered].map(|o| internal(o)[c].abs());
                println!(
                    "{plant} {space} |h_int[{c}]|: α = 1 {:.4}, + loop {:.4}, α = 0.5 + loop {:.4}",
                    m[0], m[1], m[2]
                );
                assert!(
                    m[2] < m[1] && m[1] < m[0],
                    "{plant} {space} h_int[{c}]: {m:?}"
                );
            }
            let e_r = |o: &Outcome| {
                let e = &o.spatial().unwrap().task_error[6..];
                e.iter().map(|x| x * x).sum::<f64>().sqrt()
            };
            let e = [a1, loop_, filtered].map(e_r);
            println!("{plant} {space} |e_r|: {e:?}");
            assert!(e[0] < e[2] && e[1] < e[2], "{plant} {space} |e_r|: {e:?}");
        }
    }
}

/// The rigid object at α = 1 + loop and α = 0.5 + loop with a stable K_f = 0.5 (the torsion's
/// gain too, min(k_f, 2)) and sensors that read the whole squeeze: every one of the six
/// components is `α (1 + K_f)⁻¹` of the α = 1 law's, (4.28) in joint space and (5.49) in
/// operational space, on both plants within 1 % (or 0.05 N / 0.005 N·m). In joint space the
/// rigid closure and `W y = 0` fix the configuration whatever α and K_f, and the predictor's own
/// equilibria scale exactly (1e-6); in operational space the absolute orientation error balances
/// the moment of the relative force (`control::closed_forms::virtual_stick_internal_wrench`),
/// which moves the configuration a little with α and K_f: there the predictor scales within 1 %.
#[test]
fn the_rigid_alpha_1_scalings_4_28_and_5_49_hold_component_wise() {
    let all = outcomes();
    for plant in ["reference", "rapier"] {
        let base = &all[&("spatial-squeeze".to_string(), plant.to_string())];
        let set = format!("plant.kind=\"{plant}\"");
        let runs: Vec<RunSpec> = specs(
            "spatial-squeeze",
            &[&set, "controller.k_f=0.5", "sensor.range=[1e4, 1e3]"],
        )
        .into_iter()
        .filter(|r| r.name.ends_with("loop-rigid"))
        .collect();
        for o in run_all("spatial-squeeze", runs) {
            let space = o.name.split('-').next().unwrap();
            let a1 = &base[&format!("{space}-a1-rigid")];
            let reference = internal(a1);
            let predicted = a1.regulation().unwrap().predicted.internal_force_world;
            let exact = if space == "joint" { 1e-6 } else { 0.01 };
            let scale = o.regulation().unwrap().alpha / 1.5;
            assert!(o.settled, "{plant} {}", o.name);
            for c in 0..6 {
                let want = scale * reference[c];
                println!(
                    "{plant} {} h_int[{c}]: {:.4} vs α(1 + K_f)⁻¹ h(α = 1) = {want:.4}",
                    o.name,
                    internal(&o)[c]
                );
                assert!(
                    close(internal(&o)[c], want, c, 0.01),
                    "{plant} {} [{c}]",
                    o.name
                );
                let (got, want) = (
                    o.regulation().unwrap().predicted.internal_force_world[c],
                    scale * predicted[c],
                );
                let floor = if c < 3 { 1e-6 } else { 1e-7 };
                assert!(
                    (got - want).abs() <= (exact * want.abs()).max(floor),
                    "predicted {} [{c}]: {got} vs {want}",
                    o.name
                );
            }
        }
    }
}

/// At the 6-D predictor's equilibrium of every spatial-squeeze variant the closed forms of
/// ch. 4–5 hold: the first lines (the external balance) vanish and the second give the internal
/// wrench — (4.8)/(4.28) in joint space, (5.24)/(5.49) in operational space — (4.18)/(5.40)
/// with a 2 kg rigid object the controller thinks weighs 1 kg, and (4.24)/(5.44) ⚠ with the
/// arms' masses misjudged by ∓5 %.
#[test]
fn the_closed_forms_hold_in_6d_at_the_predicted_equilibria() {
    let path = file("spatial-squeeze");
    // Every variant's object made a 2 kg rigid one; the rigid variants' are checked.
    let heavy: Vec<RunSpec> = specs(
        "spatial-squeeze",
        &[
            "object={kind=\"rigid\", mass=2.0}",
            "controller.object_mass_estimate=1.0",
        ],
    )
    .into_iter()
    .filter(|r| r.name.ends_with("-rigid"))
    .collect();
    // The controller's arm model 5 % light on arm 1 and 5 % heavy on arm 2: (4.24)/(5.44) with
    // the ⚠ corrected sign of their second lines.
    let arm_error = specs(
        "spatial-squeeze",
        &["controller.arm_mass_estimate=[0.95, 1.05]"],
    );
    for (runs, mass) in [
        (specs("spatial-squeeze", &[]), 0.0),
        (heavy, 2.0),
        (arm_error, 0.0),
    ] {
        for spec in runs {
            let rigid = spec.name.ends_with("-rigid");
            let compiled =
                scenario::Variant::compile(&spec, &path, &root().join("models")).unwrap();
            let setup = SpatialSetup::new(&compiled).unwrap();
            let mut law = setup.law.clone();
            law.hold().unwrap();
            let p = setup.predict(&law).unwrap();
            let mut reg = law.law.clone();
            let q = p.state.q;
            let s = reg.inputs_at(&q, &[SVector::zeros(); 2], &p.state.wrench);
            let weight = if rigid { mass } else { 0.0 };
            let estimate = if rigid && mass > 0.0 { 1.0 } else { weight };
            // g_e − ĝ_e = [−(m − m̂) g; 0], g the cell's gravity (W).
            let g = -setup.truth.gravity * (weight - estimate);
            // g − ĝ: the true cell's gravity torques at q minus the controller's model's.
            let gravity_at = |cell: &control::SpatialCell| {
                let mut kin = control::spatial::SpatialKinematics::<6>::zeros();
                cell.kinematics(&mut cell.workspace(), &q, &mut kin);
                kin.gravity
            };
            let (true_g, model_g) = (gravity_at(&setup.truth), gravity_at(reg.cell()));
            let errors = GravityErrors {
                object: Vector6::new(g.x, g.y, g.z, 0.0, 0.0, 0.0),
                arms: [true_g[0] - model_g[0], true_g[1] - model_g[1]],
            };
            let form = match reg.law() {
                SpatialLaw::JointSpace(l) => joint_space_steady_state(
                    l,
                    &s.grasp,
                    &s.jacobian,
                    &q,
                    reg.joint_references(),
                    &errors,
                ),
                SpatialLaw::TaskSpace(l) => {
                    let mut ws = setup.truth.workspace();
                    let mut kin = control::spatial::SpatialKinematics::<6>::zeros();
                    setup.truth.kinematics(&mut ws, &q, &mut kin);
                    let grasp = reg.grasp();
                    let desired = control::spatial::SpatialCooperative::of(reg.reference(), grasp);
                    let actual = control::spatial::SpatialCooperative::of(&kin.pose, grasp);
                    let e_t = spatial_task_error(&actual, &desired);
                    task_space_steady_state(l, &s.grasp, &s.jacobian, &q, &e_t, &errors)
                }
                SpatialLaw::LoadDistribution(_) => unreachable!("the scenario's laws filter"),
            }
            .unwrap();
            let diff = (form.internal_wrench - p.state.internal()).amax();
            let arms_off = errors.arms[0].amax().max(errors.arms[1].amax());
            println!(
                "{} (object {mass} kg, |g − ĝ| {arms_off:.2} N·m): h_int {:.4?}, closed form − predictor {diff:.1e}, external residual {:.1e}",
                spec.name,
                p.state.internal().as_slice(),
                form.external_residual.amax()
            );
            assert!(
                diff < 1e-6 * p.state.internal().amax().max(1.0),
                "{}: {diff}",
                spec.name
            );
            assert!(form.external_residual.amax() < 1e-6, "{}", spec.name);
        }
    }
}

/// The linearised 2 ms sampled loop (reference plant, ideal sensors) about the 6-D predictor's
/// equilibrium: ρ < 1 for every compliant variant of both scenarios; with the thesis' K_f = 3.5
/// on the torsion too the loop variants are unstable — why the torsion's default is 2.
#[test]
fn every_compliant_spatial_loop_is_stable_and_the_torsion_gain_is_why() {
    let models = root().join("models");
    for name in ["spatial-squeeze", "spatial-abs-move"] {
        for (sets, stable) in [(vec![], true), (vec!["controller.k_f_torsion=3.5"], false)] {
            for spec in specs(name, &sets) {
                if spec.name.ends_with("-rigid")
                    || (!stable && !spec.controller.force_loop.unwrap_or(false))
                {
                    continue;
                }
                let sp = scenario::stability::spectrum(
                    &spec,
                    &file(name),
                    &models,
                    ports::CONTROL_PERIOD,
                )
                .unwrap();
                println!(
                    "{name} {} {:?}: ρ = {:.6} ({} eigenvalues, ‖F(x*) − x*‖ = {:.1e})",
                    spec.name,
                    sets,
                    sp.spectral_radius,
                    sp.eigenvalues.len(),
                    sp.fixed_point_residual
                );
                assert_eq!(sp.eigenvalues.len(), 24, "[q; q̇] of twelve joints");
                assert!(sp.fixed_point_residual < 1e-9);
                assert_eq!(
                    sp.spectral_radius < 1.0,
                    stable,
                    "{name} {}: ρ = {}",
                    spec.name,
                    sp.spectral_radius
                );
            }
        }
    }
}

/// A spatial file the whole arms cannot run is refused naming the field and why.
#[test]
fn bad_spatial_variants_are_refused_naming_the_field() {
    for (set, field, why) in [
        (
            "controller={kind=\"master_slave\"}",
            "arms",
            "regulators of dimension 6",
        ),
        ("phases=[{duration=1.0}]", "phases", "[[spatial.phases]]"),
        (
            "object={kind=\"none\"}",
            "object.kind",
            "a compliant, a rigid or a contact object",
        ),
        (
            "controller.k_f_torsion=-1.0",
            "controller.k_f_torsion",
            "≥ 0",
        ),
        ("speed=2.0", "speed", "[spatial]"),
        (
            "spatial.start={q=[[0.0], [0.0]]}",
            "spatial.start",
            "cell's start",
        ),
    ] {
        let e = Scenario::from_file(&file("spatial-squeeze"), &[set.to_string()]).unwrap_err();
        let text = e.to_string();
        assert!(text.contains(field) && text.contains(why), "{set}: {text}");
    }
}

/// What a whole-arm run reports is what its law was built with, checked against the definitions
/// rather than the code that built it: `summary.json`'s `gains.whole_arms` holds, on joints 2, 3,
/// 5, the planar gains the file gives (the thesis' by default); on joints 1, 4, 6 the gain of
/// their role (the shoulder's, the wrist pitch's) scaled by `M_jj(q₀) / M_role(q₀)`, the joint
/// space mass matrix of the full model at the start (`robot::crba`); and `K_f` that is `k_f` on
/// the forces and on the moments across the object's axis `u` (EE 1 to EE 2 at the start) and
/// `k_f,torsion` about it: `K_f u = k_f,torsion u`, `K_f v = k_f v` for `v ⟂ u`.
#[test]
fn a_whole_arm_summary_lists_the_gains_its_law_runs_with() {
    let (path, models) = (file("spatial-squeeze"), root().join("models"));
    for spec in specs("spatial-squeeze", &[]) {
        let variant = scenario::Variant::compile(&spec, &path, &models).unwrap();
        let gains = serde_json::to_value(&variant.controller).unwrap();
        let whole = &gains["whole_arms"];
        let cell = &variant.cell;
        let truth = control::SpatialCell::<6>::from_cell(cell).unwrap();
        let joint_law = gains.get("k_p").is_some();
        let planar = |key: &str| -> Vec<f64> {
            gains[key]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        };
        let (kp, kd) = (
            joint_law.then(|| planar("k_p")),
            planar(if joint_law { "k_d" } else { "k_d_joint" }),
        );
        for k in 0..2 {
            let arm = &whole["arms"][k];
            assert_eq!(arm["arm"], cell.arms[k].name.as_str());
            let listed = |key: &str| -> Vec<f64> {
                arm[key]
                    .as_array()
                    .map(|a| a.iter().map(|v| v.as_f64().unwrap()).collect())
                    .unwrap_or_default()
            };
            assert_eq!(listed("k_d").len(), 6, "{}: six joints", spec.name);
            let model = &cell.arms[k].model;
            let mut ws = robot::Workspace::new(model);
            let m = robot::crba(model, &mut ws, &cell.start_config.q_full[k]).clone();
            let full = truth.joints[k];
            let roles = truth.planar_joints().unwrap()[k];
            for (want, got) in [
                (kp.clone(), listed("k_p")),
                (Some(kd.clone()), listed("k_d")),
            ] {
                let Some(want) = want else {
                    assert!(
                        got.is_empty(),
                        "{}: the operational law has no joint K_p",
                        spec.name
                    );
                    continue;
                };
                for s in 0..6 {
                    let expected = match roles.iter().position(|&r| r == s) {
                        Some(p) => want[p],
                        None => {
                            let p = if s < roles[0] { 0 } else { 2 };
                            let (j, r) = (full[s], full[roles[p]]);
                            want[p] * m[(j, j)] / m[(r, r)]
                        }
                    };
                    let joint = &arm["joints"][s];
                    assert_eq!(joint, model.joints[full[s]].name.as_str());
                    assert!(
                        (got[s] - expected).abs() <= 1e-12 * expected.abs(),
                        "{} arm {k} joint {joint}: {} listed, {expected} by definition",
                        spec.name,
                        got[s]
                    );
                }
            }
        }
        let k_f = nalgebra::Matrix6::from_fn(|i, j| whole["k_f_matrix"][i][j].as_f64().unwrap());
        let on = gains["k_f"].as_f64().unwrap() > 0.0;
        let (k_f_force, k_f_torsion) = (
            gains["k_f"].as_f64().unwrap(),
            gains["k_f_torsion"].as_f64().unwrap(),
        );
        let (x1, x2) = (cell.start_config.ee[0], cell.start_config.ee[1]);
        let u = (x2.translation.vector - x1.translation.vector).normalize();
        let v = u.cross(&nalgebra::Vector3::z()).normalize();
        let six = |f: nalgebra::Vector3<f64>, mu: nalgebra::Vector3<f64>| {
            Vector6::new(f.x, f.y, f.z, mu.x, mu.y, mu.z)
        };
        let zero = nalgebra::Vector3::zeros();
        for (h, gain) in [
            (six(u, zero), k_f_force),
            (six(v, zero), k_f_force),
            (six(zero, v), k_f_force),
            (six(zero, u), k_f_torsion),
        ] {
            let want = if on { h * gain } else { Vector6::zeros() };
            assert!(
                (k_f * h - want).norm() < 1e-12 * gain.max(1.0),
                "{}: K_f {h:?} = {:?}, want {want:?}",
                spec.name,
                k_f * h
            );
        }
        if !joint_law {
            assert_eq!(
                whole["k_p_task"].as_array().unwrap().len(),
                2,
                "{}",
                spec.name
            );
        }
    }
}
