//! `run-scenario bench`: the bare-Rapier peer (`--plant rapier-bare`) is timed beside the Rapier
//! plant and reported under the JSON's own key `bare`, so that `rounds` keeps only plants (the
//! rows `bench/peers/peers.py` names `ours: …`).

mod common;

use common::{run, stderr, stdout};
use serde_json::Value;

#[test]
fn the_bare_rapier_peer_is_a_row_of_its_own_beside_the_plant() {
    let o = run(&[
        "bench",
        "--json",
        "--rounds",
        "1",
        "--steps",
        "50",
        "--episode",
        "50",
        "--case",
        "planar-rigid",
        "--plant",
        "rapier",
        "--plant",
        "rapier-bare",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let report: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let rounds = report["rounds"].as_array().unwrap();
    assert_eq!(rounds.len(), 2, "{rounds:?}");
    assert!(rounds.iter().all(|r| r["plant"] == "rapier"), "{rounds:?}");
    let bare = report["bare"].as_array().unwrap();
    let substeps: Vec<u64> = bare
        .iter()
        .map(|b| b["substeps"].as_u64().unwrap())
        .collect();
    assert_eq!(substeps, [1, 4]);
    for b in bare {
        assert_eq!(b["plant"], "rapier-bare");
        let us = b["us_per_step"].as_f64().unwrap();
        let plant = b["plant_us_per_step"].as_f64().unwrap();
        let overhead = b["overhead"].as_f64().unwrap();
        assert!(us > 0.0 && plant > 0.0, "{b}");
        assert!((overhead - (plant / us - 1.0)).abs() < 1e-12, "{b}");
    }

    // Alone, it still runs (no plant row, no overhead); the text table names it.
    let o = run(&[
        "bench",
        "--rounds",
        "1",
        "--steps",
        "20",
        "--episode",
        "20",
        "--case",
        "planar-rigid",
        "--plant",
        "rapier-bare",
        "--substeps",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("rapier-bare: PhysicsPipeline::step alone"),
        "{text}"
    );

    // An unknown plant is refused with the names it takes.
    let o = run(&["bench", "--plant", "bare"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("rapier-bare"), "{}", stderr(&o));
}
