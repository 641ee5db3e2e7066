//! `panda-squeeze`: the thesis' planar experiments on two Franka Pandas (a cell of URDF arms,
//! `scenarios/panda-cell.toml`): the gains follow the rule the scenario file states, every
//! variant that settles meets the predictor on both plants and the plants agree, the thesis'
//! findings hold, and the variants that do not settle are the ones the theory says.

mod common;

use std::path::Path;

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
    let thesis =
        scenario::Scenario::from_file(&root().join("scenarios/compress-5mm.toml"), &[]).unwrap();
    let panda =
        scenario::Scenario::from_file(&root().join("scenarios/panda-squeeze.toml"), &[]).unwrap();
    let gains = |s: &scenario::Scenario, name: &str| {
        let v = s.runs.iter().find(|r| r.name == name).unwrap();
        serde_json::to_value(v.controller(2)).unwrap()
    };
    let vec = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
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

fn summary(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("panda-squeeze/summary.json")).unwrap())
        .unwrap()
}

fn component(v: &Value, at: &str, k: usize) -> f64 {
    v[at]["internal_force_world"][k].as_f64().unwrap()
}

#[test]
fn panda_squeeze_meets_the_predictor_on_both_plants_and_the_thesis_findings() {
    let mut by_plant = Vec::new();
    for plant in ["reference", "rapier"] {
        let out = scratch("panda", plant);
        let o = run(&[
            "panda-squeeze",
            "--plant",
            plant,
            "--no-logs",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{plant}: {}", stderr(&o));
        let s = summary(&out);
        for v in s["variants"].as_array().unwrap() {
            let name = v["name"].as_str().unwrap();
            let rigid_loop = v["object"] == "rigid" && v["force_loop"] == true;
            // The rigid object's internal-force loop: a sampled loop of gain K_f = 3.5 through a
            // rigid contact (compress-5mm's finding) never settles.
            assert_eq!(v["settled"], !rigid_loop, "{plant} {name}: settled");
            if rigid_loop {
                continue;
            }
            // All six components of the internal wrench (W). Without the loop the law's
            // equilibrium is the predictor's to round-off; with it the loop regulates the F/T
            // readings, quantised to 0.1 N and 0.005 N·m: half a count off the true force.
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
                    (0.01 * pred.abs()).max(if k < 3 { 0.05 } else { 0.005 })
                } else if plant == "reference" {
                    1e-4 * scale
                } else {
                    2e-3 * scale
                };
                assert!(
                    (sim - pred).abs() <= tol,
                    "{plant} {name}: internal wrench [{k}] {sim} vs predicted {pred} (±{tol})"
                );
            }
        }
        by_plant.push(s);
    }
    // The plants agree on every settled variant: 0.5 % (or, through the quantised readings of
    // the loop, 0.05 N / 0.005 N·m).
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
                "{}: [{k}] {x} (reference) vs {y} (rapier)",
                va["name"]
            );
        }
    }
    for s in &by_plant {
        let variant = |n: &str| {
            s["variants"]
                .as_array()
                .unwrap()
                .iter()
                .find(|v| v["name"] == n)
                .unwrap()
                .clone()
        };
        common::assert_thesis_findings(s, "panda-squeeze");
        // The squeeze is a compression, and no F/T sensor saturates on a settled variant.
        for n in [
            "joint-a1",
            "operational-a1",
            "joint-a1-rigid",
            "operational-a1-rigid",
        ] {
            assert!(
                variant(n)["steady_state"]["internal_force_planar"][0]
                    .as_f64()
                    .unwrap()
                    < 0.0
            );
            assert_eq!(variant(n)["sensor_saturated"], false, "{n}");
        }
    }
}
