//! The thesis' planar experiments on cells of URDF arms: `panda-squeeze` (two Franka Pandas,
//! `scenarios/panda-cell.toml`) and `mixed-squeeze` (a Panda and a UR5, `mixed-cell.toml`). On
//! each the gains follow the rule the scenario file states, every variant that settles meets the
//! predictor on both plants and the plants agree, the thesis' findings hold, and the variants
//! that do not settle are the ones the theory says.

mod common;

use common::{root, run, scratch, stderr};
use nalgebra::DMatrix;
use robot::{Model, Workspace, crba, forward_kinematics, frame_jacobian};
use serde_json::Value;

/// The joint-space mass matrix `M` of the free joints `free` and the planar end-effector
/// inertia `Λ = (J M⁻¹ Jᵀ)⁻¹` (rows: W's y and z, the rotation about W's x — the cells' plane
/// of motion is W's y-z) of an arm of `cell` at its start.
fn start_inertias(cell_file: &str, arm: usize, free: &[usize]) -> (Vec<f64>, Vec<f64>) {
    let cell = scenario::Cell::from_file(&root().join(cell_file), &root().join("models")).unwrap();
    let a = &cell.arms[arm];
    let q = &cell.start_config.q_full[arm];
    let model: &Model = &a.model;
    let mut ws = Workspace::new(model);
    let m_full = crba(model, &mut ws, q).clone();
    forward_kinematics(model, &mut ws, q);
    let mut j = nalgebra::Matrix6xX::zeros(model.dof());
    frame_jacobian(model, &ws, a.ee_frame, &mut j);
    // World-aligned in the base frame; the base's rotation about z turns it into W.
    let r = a.base.rotation.to_rotation_matrix();
    let n = free.len();
    let m = DMatrix::from_fn(n, n, |i, k| m_full[(free[i], free[k])]);
    let jw = DMatrix::from_fn(3, n, |row, c| {
        let col = free[c];
        let lin = r * j.fixed_view::<3, 1>(0, col);
        let ang = r * j.fixed_view::<3, 1>(3, col);
        [lin.y, lin.z, ang.x][row]
    });
    let lambda = (&jw * m.clone().try_inverse().unwrap() * jw.transpose())
        .try_inverse()
        .unwrap();
    (
        (0..n).map(|i| m[(i, i)]).collect(),
        (0..3).map(|i| lambda[(i, i)]).collect(),
    )
}

fn scenario_file(name: &str) -> scenario::Scenario {
    scenario::Scenario::from_file(&root().join(format!("scenarios/{name}.toml")), &[]).unwrap()
}

/// The resolved controller of variant `name` of `s`, as the summary prints it.
fn gains(s: &scenario::Scenario, name: &str) -> Value {
    let v = s.runs.iter().find(|r| r.name == name).unwrap();
    serde_json::to_value(v.controller(2)).unwrap()
}

fn vec(v: &Value) -> Vec<f64> {
    (v.as_array().unwrap().iter())
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

#[test]
fn the_gains_and_the_object_follow_the_rule_the_scenario_states() {
    let (m_s, l_s) = start_inertias("scenarios/cell.toml", 0, &[1, 2, 4]);
    let (m_p, l_p) = start_inertias("scenarios/panda-cell.toml", 0, &[1, 3, 5]);
    // Both Pandas stand alike (mirrored): the rule's numbers are the same for arm 2.
    let (m_p2, l_p2) = start_inertias("scenarios/panda-cell.toml", 1, &[1, 3, 5]);
    for (a, b) in m_p.iter().zip(&m_p2).chain(l_p.iter().zip(&l_p2)) {
        assert!(close(*a, *b, 1e-9), "{a} vs {b}");
    }
    let (thesis, panda) = (
        scenario_file("compress-5mm"),
        scenario_file("panda-squeeze"),
    );
    // The file's gains carry five significant digits.
    let rel = 1e-4;
    for (name, key, scale) in [
        (
            "joint-a1",
            "k_p",
            &m_p.iter().zip(&m_s).map(|(p, s)| p / s).collect::<Vec<_>>(),
        ),
        (
            "joint-a1",
            "k_d",
            &m_p.iter().zip(&m_s).map(|(p, s)| p / s).collect(),
        ),
        (
            "operational-a1",
            "k_d_joint",
            &m_p.iter().zip(&m_s).map(|(p, s)| p / s).collect(),
        ),
        (
            "operational-a1",
            "k_p_absolute",
            &l_p.iter().zip(&l_s).map(|(p, s)| p / s).collect(),
        ),
        (
            "operational-a1",
            "k_p_relative",
            &l_p.iter().zip(&l_s).map(|(p, s)| p / s).collect(),
        ),
    ] {
        let (t, p) = (
            vec(&gains(&thesis, name)[key]),
            vec(&gains(&panda, name)[key]),
        );
        for k in 0..3 {
            let want = t[k] * scale[k];
            assert!(
                close(p[k], want, rel),
                "{name} {key}[{k}]: {} vs the rule's {want}",
                p[k]
            );
        }
    }
    // The object: the thesis' stiffness and damping scaled by Λ's ratio in translation (x) and
    // in rotation (ϑ).
    let object = |s: &scenario::Scenario| serde_json::to_value(&s.runs[0].object).unwrap();
    let (t, p) = (object(&thesis), object(&panda));
    for key in ["stiffness", "damping"] {
        let (t, p) = (vec(&t[key]), vec(&p[key]));
        for k in 0..6 {
            let ratio = if k < 3 {
                l_p[0] / l_s[0]
            } else {
                l_p[2] / l_s[2]
            };
            assert!(
                close(p[k], t[k] * ratio, 1e-4),
                "object.{key}[{k}]: {} vs {}",
                p[k],
                t[k] * ratio
            );
        }
    }
}

/// The start inertias of `mixed-cell.toml`'s Panda (free joints 2, 4, 6) and UR5 (2, 3, 4).
#[test]
fn the_mixed_cells_gains_and_object_follow_the_rule_the_scenario_states() {
    let (m_s, l_s) = start_inertias("scenarios/cell.toml", 0, &[1, 2, 4]);
    let arms = [
        start_inertias("scenarios/mixed-cell.toml", 0, &[1, 3, 5]),
        start_inertias("scenarios/mixed-cell.toml", 1, &[1, 2, 3]),
    ];
    // The Panda stands as in panda-cell.toml.
    let (m_p, l_p) = start_inertias("scenarios/panda-cell.toml", 0, &[1, 3, 5]);
    for (a, b) in m_p.iter().zip(&arms[0].0).chain(l_p.iter().zip(&arms[0].1)) {
        assert!(close(*a, *b, 1e-12), "{a} vs {b}");
    }
    let (thesis, mixed) = (
        scenario_file("compress-5mm"),
        scenario_file("mixed-squeeze"),
    );
    let rel = 1e-4;
    // Joint gains arm by arm: the thesis' scaled by M_jj^arm / M_jj^SMART.
    for (name, key) in [
        ("joint-a1", "k_p"),
        ("joint-a1", "k_d"),
        ("operational-a1", "k_d_joint"),
    ] {
        let t = vec(&gains(&thesis, name)[key]);
        let per_arm = gains(&mixed, name)[key].clone();
        for (arm, (m, _)) in arms.iter().enumerate() {
            let p = vec(&per_arm[arm]);
            for j in 0..3 {
                let want = t[j] * m[j] / m_s[j];
                assert!(
                    close(p[j], want, rel),
                    "{name} {key} arm {arm} [{j}]: {} vs the rule's {want}",
                    p[j]
                );
            }
        }
    }
    // Task gains and the object: the lighter arm's Λ_kk against the SMART-3 S'.
    let ratio: Vec<f64> = (0..3)
        .map(|k| arms[0].1[k].min(arms[1].1[k]) / l_s[k])
        .collect();
    for key in ["k_p_absolute", "k_p_relative"] {
        let (t, p) = (
            vec(&gains(&thesis, "operational-a1")[key]),
            vec(&gains(&mixed, "operational-a1")[key]),
        );
        for k in 0..3 {
            assert!(
                close(p[k], t[k] * ratio[k], rel),
                "{key}[{k}]: {} vs the rule's {}",
                p[k],
                t[k] * ratio[k]
            );
        }
    }
    let object = |s: &scenario::Scenario| serde_json::to_value(&s.runs[0].object).unwrap();
    let (t, p) = (object(&thesis), object(&mixed));
    for key in ["stiffness", "damping"] {
        let (t, p) = (vec(&t[key]), vec(&p[key]));
        for k in 0..6 {
            let r = if k < 3 { ratio[0] } else { ratio[2] };
            assert!(
                close(p[k], t[k] * r, 1e-4),
                "object.{key}[{k}]: {} vs {}",
                p[k],
                t[k] * r
            );
        }
    }
}

fn component(v: &Value, at: &str, k: usize) -> f64 {
    v[at]["internal_force_world"][k].as_f64().unwrap()
}

fn variant<'a>(s: &'a Value, name: &str) -> &'a Value {
    (s["variants"].as_array().unwrap().iter())
        .find(|v| v["name"] == name)
        .unwrap_or_else(|| panic!("no variant {name}"))
}

/// Runs `scenario` on both plants and checks what every planar squeeze of URDF arms must show:
/// the rigid object's force-loop variants do not settle and every other one does; each settled
/// variant meets the predictor on all six internal components (W); the plants agree; the
/// thesis' findings (a), (b), (d) hold; the squeeze is a compression. Returns the two summaries
/// (reference, Rapier).
fn meets_the_predictor_on_both_plants(scenario: &str) -> Vec<Value> {
    let mut by_plant = Vec::new();
    for plant in ["reference", "rapier"] {
        let out = scratch(scenario, plant);
        let o = run(&[
            scenario,
            "--plant",
            plant,
            "--no-logs",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{scenario} {plant}: {}", stderr(&o));
        let s: Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(scenario).join("summary.json")).unwrap(),
        )
        .unwrap();
        for v in s["variants"].as_array().unwrap() {
            let name = v["name"].as_str().unwrap();
            let rigid_loop = v["object"] == "rigid" && v["force_loop"] == true;
            // The rigid object's internal-force loop: a sampled loop of gain K_f = 3.5 through a
            // rigid contact (compress-5mm's finding) never settles.
            assert_eq!(
                v["settled"], !rigid_loop,
                "{scenario} {plant} {name}: settled"
            );
            if rigid_loop {
                continue;
            }
            // All six components of the internal wrench (W). Without the loop the law's
            // equilibrium is the predictor's to round-off. With it the loop regulates the F/T
            // readings, quantised to 0.1 N across each sensor's axis, 0.2 N along it and
            // 0.005 N·m: the equilibrium is then off the predictor's by at most the reading's
            // error, half a count (the loop passes a reading's error e to the force as
            // G K_f e / (1 + G K_f), G > 0 the gain through the arms and the object: less than
            // e), and in these cells the squeeze is measured along the sensors' axis
            // (the tools' approach axes face each other): 0.1 N. Measured: 0.053 N
            // (mixed-squeeze joint-a1-loop), and with exact readings (the resolution set to
            // 1e-9 in a trial build) every loop variant within 0.02 % of the predictor.
            let loops = v["force_loop"] == true;
            let scale = (0..6)
                .map(|k| component(v, "predicted", k).abs())
                .fold(1.0, f64::max);
            for k in 0..6 {
                let (sim, pred) = (
                    component(v, "steady_state", k),
                    component(v, "predicted", k),
                );
                // Without it: measured 2.2e-5 of the largest component on the reference plant
                // (the operational law's slowest mode still closing in: 2e-4 N of drift over
                // the window), 5.7e-4 on Rapier (its rigid closure is a stiff constraint, not
                // exact); asserted with a margin of 3–5.
                let tol = if loops {
                    (0.01 * pred.abs()).max(if k < 3 { 0.1 } else { 0.005 })
                } else if plant == "reference" {
                    1e-4 * scale
                } else {
                    2e-3 * scale
                };
                assert!(
                    (sim - pred).abs() <= tol,
                    "{scenario} {plant} {name}: internal wrench [{k}] {sim} vs predicted {pred} (±{tol})"
                );
            }
        }
        common::assert_thesis_findings(&s, scenario);
        // The squeeze is a compression.
        for n in [
            "joint-a1",
            "operational-a1",
            "joint-a1-rigid",
            "operational-a1-rigid",
        ] {
            assert!(
                variant(&s, n)["steady_state"]["internal_force_planar"][0]
                    .as_f64()
                    .unwrap()
                    < 0.0,
                "{scenario} {plant} {n}"
            );
        }
        by_plant.push(s);
    }
    // The plants agree on every settled variant: 0.5 % (or, through the quantised readings of
    // the loop, 0.05 N / 0.005 N·m: both plants read the same quantised sensor).
    let (a, b) = (&by_plant[0]["variants"], &by_plant[1]["variants"]);
    for (va, vb) in a.as_array().unwrap().iter().zip(b.as_array().unwrap()) {
        if va["settled"] != true {
            continue;
        }
        for k in 0..6 {
            let (x, y) = (
                component(va, "steady_state", k),
                component(vb, "steady_state", k),
            );
            let tol = (0.005 * x.abs()).max(if k < 3 { 0.05 } else { 0.005 });
            assert!(
                (x - y).abs() <= tol,
                "{scenario} {}: [{k}] {x} (reference) vs {y} (rapier)",
                va["name"]
            );
        }
    }
    by_plant
}

#[test]
fn panda_squeeze_meets_the_predictor_on_both_plants_and_the_thesis_findings() {
    for s in meets_the_predictor_on_both_plants("panda-squeeze") {
        // No F/T sensor saturates on a settled variant.
        for v in s["variants"].as_array().unwrap() {
            if v["settled"] == true {
                assert_eq!(v["sensor_saturated"], false, "{}", v["name"]);
            }
        }
    }
}

/// The laws of dimension 6 on two whole Pandas (seven joints each, redundant, with their posture
/// term; `scenarios/panda-whole-squeeze.toml`): the same checks, on the variants it has (the
/// rigid object without the loop only), and no sensor saturates.
#[test]
fn panda_whole_squeeze_meets_the_predictor_on_both_plants_and_the_thesis_findings() {
    for s in meets_the_predictor_on_both_plants("panda-whole-squeeze") {
        for v in s["variants"].as_array().unwrap() {
            assert_eq!(v["settled"], true, "{}", v["name"]);
            assert_eq!(v["sensor_saturated"], false, "{}", v["name"]);
        }
    }
}

#[test]
fn mixed_squeeze_meets_the_predictor_on_both_plants_and_the_thesis_findings() {
    for s in meets_the_predictor_on_both_plants("mixed-squeeze") {
        for v in s["variants"].as_array().unwrap() {
            // The rigid object without the loop holds −9.92 N·m (joint space) of internal
            // moment at rest, 0.8 % under the ATI's ±10 N·m: the UR5's wrist 1 is 4.8 times
            // stiffer than the Panda's joint 6 (the inertia rule), and the twist's moment goes
            // through both in series. Its readings saturate; those laws do not read them.
            let rigid = v["object"] == "rigid";
            if v["settled"] == true {
                assert_eq!(v["sensor_saturated"], rigid, "{}", v["name"]);
            }
        }
        // Each arm's joint gains are its own, and the summary prints them one list per arm.
        let k_p = variant(&s, "joint-a1")["gains"]["k_p"]
            .as_array()
            .unwrap()
            .clone();
        assert_eq!(k_p.len(), 2, "{k_p:?}");
        assert_ne!(k_p[0], k_p[1]);
    }
}
