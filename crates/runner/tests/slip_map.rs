//! Issue 29's "slip-map: the simulated boundary within one grid step of the predicted one", on a
//! coarse grid of lift-box (4 α × 4 μ × 2 masses, the reference plant) run in-process through the
//! sweep API on two threads: every point whose simulated outcome (held, or slipped / dropped)
//! differs from the predictor's lies on the predicted boundary — a neighbour one step along some
//! axis is predicted otherwise. The full map is `sweeps/slip-map.toml`.

use std::path::{Path, PathBuf};

use runner::sweep::{SweepOptions, csv_rows, run_sweep};

const GRID: [(&str, &[f64]); 3] = [
    ("controller.alpha", &[0.25, 0.5, 0.75, 1.0]),
    ("object.friction", &[0.2, 0.4, 0.6, 0.8]),
    ("object.mass", &[2.0, 3.0]),
];

fn sweep_file(dir: &Path) -> PathBuf {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/lift-box.toml");
    let mut text = format!(
        "name = \"slip-map-coarse\"\ndescription = \"a coarse slip map\"\nscenario = {:?}\nvariants = [\"a1-mu03\"]\n",
        scenario.display().to_string()
    );
    for (key, values) in GRID {
        let values: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
        text.push_str(&format!(
            "[[axes]]\nkey = \"{key}\"\nvalues = [{}]\n",
            values.join(", ")
        ));
    }
    let path = dir.join("slip-map-coarse.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn the_simulated_slip_boundary_is_within_one_grid_step_of_the_predicted_one() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("slip-map");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let options = SweepOptions {
        jobs: Some(2),
        shard: None,
        out: dir.join("out"),
        keep_logs: false,
        skip_space_check: false,
        slurm: None,
    };
    let said = run_sweep(sweep_file(&dir).to_str().unwrap(), &options).unwrap();
    println!("{said}");
    let text = std::fs::read_to_string(dir.join("out/slip-map-coarse/table.csv")).unwrap();
    let mut rows = csv_rows(&text);
    let header = rows.remove(0);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let n = GRID.map(|(_, v)| v.len());
    assert_eq!(rows.len(), n.iter().product::<usize>());
    // (grid index, simulated held, predicted held) per point.
    let points: Vec<([usize; 3], bool, bool)> = rows
        .iter()
        .map(|r| {
            let at = GRID.map(|(key, values)| {
                let v: f64 = r[col(key)].parse().unwrap();
                values.iter().position(|x| *x == v).unwrap()
            });
            let (sim, pred) = (&r[col("grasp_outcome")], &r[col("predicted_grasp_outcome")]);
            assert!(
                ["held", "slipped", "dropped"].contains(&sim.as_str()),
                "{sim}"
            );
            assert!(["held", "slipped"].contains(&pred.as_str()), "{pred}");
            (at, sim == "held", pred == "held")
        })
        .collect();
    let predicted = |at: [usize; 3]| points.iter().find(|p| p.0 == at).unwrap().2;
    // On the predicted boundary: a neighbour ±1 step along an axis is predicted otherwise.
    let on_boundary = |at: [usize; 3]| {
        (0..3).any(|axis| {
            [-1isize, 1].iter().any(|d| {
                let k = at[axis] as isize + d;
                if k < 0 || k >= n[axis] as isize {
                    return false;
                }
                let mut b = at;
                b[axis] = k as usize;
                predicted(b) != predicted(at)
            })
        })
    };
    let disagree: Vec<[usize; 3]> = (points.iter().filter(|p| p.1 != p.2))
        .map(|p| p.0)
        .collect();
    let held = points.iter().filter(|p| p.1).count();
    println!(
        "{} points: {held} held, {} slipped or dropped; {} disagree with the predictor: {disagree:?}",
        points.len(),
        points.len() - held,
        disagree.len()
    );
    assert!(
        held > 0 && held < points.len(),
        "both held and not-held points"
    );
    for at in &disagree {
        assert!(
            on_boundary(*at),
            "grid point {at:?} ({:?}) disagrees with the predictor away from its boundary",
            GRID.iter()
                .zip(at)
                .map(|((k, v), i)| format!("{k} = {}", v[*i]))
                .collect::<Vec<_>>()
        );
    }
}
