//! lift-box (issue 29) on both plants: two whole SMART-3 S squeeze a 2.5 kg box between flat
//! pads and lift it 0.1 m. Every variant holds, or slips / drops, as the friction-grasp predictor
//! says (the regulator's steady squeeze from the 6-D predictor on the pads' linearised contact,
//! the weight shared by W†, against each pad's cone); the held variants' steady normal forces
//! agree with the predictor and across the plants; α = 0.5 with the cone set point holds with
//! less squeeze than α = 1.

mod common;

use scenario::grasp::{GraspFigures, GraspOutcome};
use scenario::outcome::{Figures, Outcome};

fn grasp(o: &Outcome) -> &GraspFigures {
    match &o.figures {
        Figures::Spatial { spatial, .. } => spatial.grasp.as_ref().expect("a contact grasp"),
        _ => panic!("{}: a spatial run", o.name),
    }
}

fn run(plant: &str) -> Vec<Outcome> {
    let set = format!("plant.kind=\"{plant}\"");
    common::run_all("lift-box", common::specs("lift-box", &[&set]))
}

#[test]
fn lift_box_holds_or_slips_as_the_friction_cones_predict_on_both_plants() {
    let (reference, rapier) = (run("reference"), run("rapier"));
    let mut worst = [0.0f64; 3];
    for (r, q) in reference.iter().zip(&rapier) {
        let (gr, gq) = (grasp(r), grasp(q));
        let p = &gr.predicted;
        println!(
            "{:16} predicted {:?} (margin {:+.2} N, least f_n {:.2} N) | reference {:?} at {:?}, slip {:.2e} m, f_n {:.3} N | rapier {:?} at {:?}, slip {:.2e} m, f_n {:.3} N | predicted f_n {:.3} N",
            r.name,
            p.outcome,
            p.margin,
            p.min_normal_force,
            gr.outcome,
            gr.time,
            gr.slip,
            gr.pads[0].normal_force,
            gq.outcome,
            gq.time,
            gq.slip,
            gq.pads[0].normal_force,
            p.pads[0].normal_force
        );
        for g in [gr, gq] {
            let held = g.outcome == GraspOutcome::Held;
            assert_eq!(
                held,
                p.outcome == GraspOutcome::Held,
                "{}: {:?}",
                r.name,
                g.outcome
            );
        }
        if p.outcome != GraspOutcome::Held {
            continue;
        }
        for k in 0..2 {
            let f = p.pads[k].normal_force;
            let rel = |x: f64| ((x - f) / f).abs();
            worst[0] = worst[0].max(rel(gr.pads[k].normal_force));
            worst[1] = worst[1].max(rel(gq.pads[k].normal_force));
            let across = (gr.pads[k].normal_force - gq.pads[k].normal_force).abs() / f;
            worst[2] = worst[2].max(across);
        }
    }
    println!(
        "held: steady f_n against the predictor: reference {:.1e}, Rapier {:.1e}; across the plants {:.1e}",
        worst[0], worst[1], worst[2]
    );
    // Measured 2.1e-4, 7.0e-4, 7.0e-4 (the issue asks 2 %): the reference's contact law is the
    // predictor's linearisation, Rapier's contact is stiffer (300 Hz soft constraint).
    assert!(worst[0] < 5e-4, "{worst:?}");
    assert!(worst[1] < 2e-3 && worst[2] < 2e-3, "{worst:?}");
    // The set point holds with less squeeze than α = 1 (μ = 0.3 and 0.6).
    let f_n = |name: &str| {
        let o = reference.iter().find(|o| o.name == name).expect(name);
        grasp(o).pads[0].normal_force
    };
    for mu in ["mu03", "mu06"] {
        let (a1, cones) = (f_n(&format!("a1-{mu}")), f_n(&format!("a05-cones-{mu}")));
        println!("{mu}: α = 1 squeezes {a1:.2} N, α = 0.5 + cone set point {cones:.2} N");
        assert!(cones < a1, "{mu}: {cones} vs {a1}");
    }
}
