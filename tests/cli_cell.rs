//! `run-scenario cell`: the initial configuration's kinetostatics, checked against the
//! identities they must satisfy.

mod common;

use common::run;

fn matrix(v: &serde_json::Value, key: &str) -> nalgebra::DMatrix<f64> {
    let rows: Vec<Vec<f64>> =
        serde_json::from_value(v[key].clone()).unwrap_or_else(|_| panic!("key `{key}`"));
    nalgebra::DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}

#[test]
fn cell_json_reports_the_start_of_compress_5mm() {
    let o = run(&["cell", "cell", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = &v["planar"];
    let get = |x: &serde_json::Value| x.as_f64().unwrap();
    // Eq. (6.6).
    assert!((get(&p["p_a"][0]) - 1.3032).abs() < 1e-9 && (get(&p["p_a"][1]) - 0.0717).abs() < 1e-9);
    assert!((get(&p["theta_a"]) - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    assert!((get(&p["p_r"][0]) - 0.0984).abs() < 1e-9 && get(&p["p_r"][1]).abs() < 1e-9);
    assert!((get(&p["theta_r"]) - std::f64::consts::PI).abs() < 1e-9);
    assert!(get(&v["start_residual"]) < 1e-9);
    let (w, vp, phi) = (matrix(&v, "W"), matrix(&v, "V_pinv"), matrix(&v, "Phi"));
    assert_eq!(
        (w.shape(), vp.shape(), phi.shape()),
        ((6, 12), (6, 12), (12, 12))
    );
    // U⁻ᵀ = [W; V†] and Φ = U T⁻¹ with T⁻¹ = [[I, −½I], [I, ½I]] (digest §4):
    // Φ T = U, so (Φ T)ᵀ [W; V†] = Uᵀ U⁻ᵀ = I.
    let mut t = nalgebra::DMatrix::<f64>::zeros(12, 12);
    for i in 0..6 {
        t[(i, i)] = 0.5;
        t[(i, i + 6)] = 0.5;
        t[(i + 6, i)] = -1.0;
        t[(i + 6, i + 6)] = 1.0;
    }
    let mut u_inv_t = nalgebra::DMatrix::<f64>::zeros(12, 12);
    u_inv_t.view_mut((0, 0), (6, 12)).copy_from(&w);
    u_inv_t.view_mut((6, 0), (6, 12)).copy_from(&vp);
    let identity = (&phi * &t).transpose() * u_inv_t;
    assert!((identity - nalgebra::DMatrix::<f64>::identity(12, 12)).amax() < 1e-12);
    for key in ["p_a", "R_a", "p_r", "R_r1", "q"] {
        assert!(!v[key].is_null(), "missing `{key}`");
    }
}

#[test]
fn cell_rejects_an_unknown_scenario() {
    let o = run(&["cell", "no-such-scenario"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no-such-scenario"));
}

#[test]
fn cell_takes_a_scenario_and_reports_its_cell_and_start() {
    let bare = run(&["cell", "cell", "--json"]);
    let bare: serde_json::Value = serde_json::from_slice(&bare.stdout).unwrap();
    for scenario in ["compress-5mm", "scenarios/abs-move.toml", "clik-singular"] {
        let o = run(&["cell", scenario, "--json"]);
        assert!(
            o.status.success(),
            "{scenario}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let mut v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["scenario"], scenario);
        v["scenario"] = bare["scenario"].clone();
        assert_eq!(
            v, bare,
            "{scenario}: the scenarios of the thesis share scenarios/cell.toml"
        );
    }
}

#[test]
fn cell_of_a_missing_scenario_names_it() {
    let o = run(&["cell", "no-such", "--json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no-such"));
}
