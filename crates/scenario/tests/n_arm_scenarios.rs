//! Three and four whole SMART-3 S on one object (`scenarios/three-arm-squeeze.toml`,
//! `scenarios/four-arm-carry.toml`, issue 28): every variant on both plants against the N-arm
//! predictor, the plants against each other, the thesis' findings (a), (b), (d) for three arms,
//! and each tick's internal wrench against an independent computation from the true grasp
//! wrenches.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use cooperative::n_arms::Grasps;
use nalgebra::{DMatrix, DVector, Vector3};
use scenario::outcome::Outcome;

const NAME: &str = "three-arm-squeeze";
/// The scenarios and their number of arms.
const SCENARIOS: [(&str, usize); 2] = [(NAME, 3), ("four-arm-carry", 4)];

mod common;

use common::{file, root, run_all, specs};

type Outcomes = BTreeMap<(String, String), BTreeMap<String, Outcome>>;

/// Every variant of both scenarios on both plants, once for the tests of this file:
/// (scenario, plant) → variant → outcome.
fn outcomes() -> &'static Outcomes {
    static CELL: OnceLock<Outcomes> = OnceLock::new();
    CELL.get_or_init(|| {
        let mut all = BTreeMap::new();
        for (name, _) in SCENARIOS {
            for plant in ["reference", "rapier"] {
                let runs = run_all(name, specs(name, &[&format!("plant.kind=\"{plant}\"")]));
                all.insert(
                    (name.to_string(), plant.to_string()),
                    runs.into_iter().map(|o| (o.name.clone(), o)).collect(),
                );
            }
        }
        all
    })
}

/// The outcomes of `name` on `plant`.
fn runs(name: &str, plant: &str) -> &'static BTreeMap<String, Outcome> {
    &outcomes()[&(name.to_string(), plant.to_string())]
}

/// `|got − want|` over the criterion's scale: 1 % (`rel`) of `want`, or 0.05 N for a force
/// (component `c` of a six, `c % 6 < 3`) / 0.005 N·m for a moment.
fn ratio(got: f64, want: f64, c: usize, rel: f64) -> f64 {
    let floor = if c % 6 < 3 { 0.05 } else { 0.005 };
    (got - want).abs() / (rel * want.abs()).max(floor)
}

fn steady(o: &Outcome) -> &[f64] {
    &o.regulation().unwrap().steady_state.internal_force_world
}

fn predicted(o: &Outcome) -> &[f64] {
    &o.regulation().unwrap().predicted.internal_force_world
}

/// The norm of the forces of every arm's excess (N).
fn squeeze(h: &[f64]) -> f64 {
    (h.chunks_exact(6).flat_map(|e| &e[..3]))
        .map(|f| f * f)
        .sum::<f64>()
        .sqrt()
}

#[test]
fn every_variant_settles_on_the_n_arm_predictor_on_both_plants() {
    let mut worst = 0.0_f64;
    for ((scenario, plant), runs) in outcomes() {
        let arms = SCENARIOS.iter().find(|s| s.0 == scenario).unwrap().1;
        let n = 6 * (arms - 1);
        assert_eq!(runs.len(), specs(scenario, &[]).len(), "{scenario} {plant}");
        for (name, o) in runs {
            let (s, p) = (steady(o), predicted(o));
            // 6(K − 1) components: arm 2's excess, then arm 3's, … (summary.json's order).
            assert_eq!((s.len(), p.len()), (n, n), "{scenario} {plant} {name}");
            assert!(o.settled, "{scenario} {plant} {name}: not settled");
            let r = (0..n)
                .map(|c| ratio(s[c], p[c], c, 0.01))
                .fold(0.0, f64::max);
            println!("{scenario} {plant} {name}: worst {r:.3} of the criterion");
            assert!(r <= 1.0, "{scenario} {plant} {name}: {s:?} against {p:?}");
            worst = worst.max(r);
            // No plane: summary.json holds the components in W only.
            let json = serde_json::to_value(o).unwrap();
            let ss = &json["steady_state"];
            assert_eq!(ss["internal_force_world"].as_array().unwrap().len(), n);
            assert!(ss.get("internal_force_planar").is_none(), "{ss}");
        }
    }
    println!("worst of all: {worst:.3}");
}

#[test]
fn the_plants_agree_within_half_a_percent() {
    let mut worst = 0.0_f64;
    for (scenario, _) in SCENARIOS {
        for (name, reference) in runs(scenario, "reference") {
            let rapier = &runs(scenario, "rapier")[name];
            let (a, b) = (steady(reference), steady(rapier));
            let r = (0..a.len())
                .map(|c| ratio(b[c], a[c], c, 0.005))
                .fold(0.0, f64::max);
            println!("{scenario} {name}: plants apart by {r:.3} of 0.5 % (0.05 N, 0.005 N·m)");
            assert!(r <= 1.0, "{scenario} {name}: {a:?} against {b:?}");
            worst = worst.max(r);
        }
    }
    println!("worst: {worst:.3}");
}

/// The thesis' findings for three arms (reference plant): (a) filtering cuts the steady
/// squeeze, at the price of larger joint errors; (b) the loop without filtering cuts less;
/// (d) in operational space the loop cuts the squeeze, α = 0.5 cuts it further, and α = 0.5 +
/// loop has the largest relative errors.
#[test]
fn findings_a_b_d_hold_for_three_arms() {
    let runs = runs(NAME, "reference");
    let force = |v: &str| squeeze(steady(&runs[v]));
    let norm = |x: &[f64]| x.iter().map(|e| e * e).sum::<f64>().sqrt();
    let joints = |v: &str| norm(&runs[v].spatial().unwrap().joint_error);
    let relative = |v: &str| norm(&runs[v].spatial().unwrap().task_error[6..]);
    let (a1, a1_loop, a05_loop) = (
        force("joint-a1"),
        force("joint-a1-loop"),
        force("joint-a05-loop"),
    );
    println!(
        "joint: |f| {a1:.2} (α = 1), {a1_loop:.2} (+ loop), {a05_loop:.2} (α = 0.5 + loop) N; \
         joint errors {:.2e}, {:.2e}",
        joints("joint-a1-loop"),
        joints("joint-a05-loop")
    );
    // (a) and (b): each scheme cuts more than the one before.
    assert!(a05_loop < a1_loop && a1_loop < a1);
    assert!(joints("joint-a05-loop") > joints("joint-a1-loop"));
    let (o1, o1_loop, o05_loop) = (
        force("operational-a1"),
        force("operational-a1-loop"),
        force("operational-a05-loop"),
    );
    let e = [
        "operational-a1",
        "operational-a1-loop",
        "operational-a05-loop",
    ]
    .map(relative);
    println!(
        "operational: |f| {o1:.2}, {o1_loop:.2}, {o05_loop:.2} N; |e_r| {:.2e}, {:.2e}, {:.2e}",
        e[0], e[1], e[2]
    );
    assert!(o05_loop < o1_loop && o1_loop < o1);
    assert!(e[2] > e[1] && e[2] > e[0]);
}

/// Every tick of one run (reference plant, joint space, α = 0.5 + loop): the internal
/// components the run reports (`scenario::run::internal_world`: each arm's excess, summed arm by
/// arm) against `(I − W†W) h` projected on `V` by least squares (an SVD), with `W`, `W†`, `V`
/// the dense matrices of `cooperative::n_arms` — the same within round-off, since
/// `I − W†W = V V†` and `V` has full column rank.
#[test]
fn each_ticks_internal_wrench_is_the_projection_of_the_true_wrenches_on_v() {
    let mut spec = specs(NAME, &["plant.kind=\"reference\""])
        .into_iter()
        .find(|s| s.name == "joint-a05-loop")
        .unwrap();
    spec.duration = 3.5;
    let (mut worst, mut ticks, mut w_v, mut w_w) = (0.0_f64, 0, 0.0_f64, 0.0_f64);
    scenario::run::run(&spec, &file(NAME), &root().join("models"), &mut |t| {
        let p: [Vector3<f64>; 3] = std::array::from_fn(|i| t.truth.ee[i].translation.vector);
        let c = (p[0] + p[1] + p[2]) / 3.0;
        let g = Grasps::from_positions(&p, &c);
        let w = g.grasp_matrix();
        let w_pinv = g.grasp_matrix_pinv();
        let v = g.internal_basis();
        w_v = w_v.max((&w * &v).amax());
        w_w = w_w.max((&w * &w_pinv - DMatrix::identity(6, 6)).amax());
        let h = DVector::from_iterator(18, t.truth.wrench.iter().flat_map(|h| h.iter().copied()));
        let internal = (DMatrix::identity(18, 18) - &w_pinv * &w) * &h;
        let x = v.svd(true, true).solve(&internal, 1e-12).unwrap();
        let got = DVector::from_column_slice(&t.internal_world);
        worst = worst.max((&x - got).amax() / h.amax().max(1.0));
        ticks += 1;
    })
    .unwrap();
    println!(
        "{ticks} ticks: reported against the projection {worst:.1e} of max |h|; |W V| {w_v:.1e}, |W W† − I| {w_w:.1e}"
    );
    // 2 ms ticks over [0, 3.5) s.
    assert_eq!(ticks, 1750);
    assert!(w_v < 1e-14 && w_w < 1e-14, "{w_v:e} {w_w:e}");
    // Measured 1.2e-13 of max |h| (the SVD's round-off with V's moment arms of 0.1 m); asserted
    // at three times that.
    assert!(worst < 4e-13, "{worst:e}");
}

/// The load-distribution baselines on both plants: Walker's non-squeezing `W†` holds every
/// internal component at zero (the settled rule's 0.05 N / 0.005 N·m); on a rigid 35 kg object
/// carried 15 cm its equal shares ask more than some joints' torque limits (the plant saturates
/// them), where the torque-limited QP keeps every joint within its limit.
#[test]
fn the_baselines_hold_no_internal_wrench_and_the_qp_keeps_the_torque_limits() {
    for plant in ["reference", "rapier"] {
        let runs = runs(NAME, plant);
        for name in ["non-squeezing", "torque-limited"] {
            let o = &runs[name];
            assert!(o.settled, "{plant} {name}");
            let worst = steady(o).iter().enumerate().fold(0.0_f64, |w, (c, x)| {
                w.max(x.abs() / if c % 6 < 3 { 0.05 } else { 0.005 })
            });
            println!("{plant} {name}: internal components within {worst:.1e} of the floors");
            assert!(worst < 1.0, "{plant} {name}: {:?}", steady(o));
        }
        let saturations = |v: &str| runs[v].torque_saturations.iter().sum::<u64>();
        let (plain, limited) = (
            saturations("non-squeezing-heavy"),
            saturations("torque-limited-heavy"),
        );
        println!("{plant}: joint-ticks at a torque limit: W† {plain}, torque-limited {limited}");
        // Measured 1510 (reference) and 1507 (Rapier) joint-ticks for W†, none for the QP.
        assert!(plain > 100, "{plant}: W† should exceed the limits here");
        assert_eq!(limited, 0, "{plant}");
        assert!(runs["torque-limited-heavy"].settled, "{plant}");
    }
}
