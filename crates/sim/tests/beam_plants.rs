//! The beam object on both plants.

mod support;

use beam::presets::{BeamDesign, Pieces};
use sim::rapier::RapierPlant;
use sim::reference::ReferencePlant;
use sim::{ObjectModel, Plant};
use support::{planar, run_pd};

fn thesis_beam() -> ObjectModel {
    ObjectModel::Beam {
        design: BeamDesign {
            pieces: Pieces::Thesis,
            segments: 30,
            damping_ratio: 0.02,
        },
        theta: 1.0,
        condensed: false,
    }
}

/// The thesis' beam held at the start configuration by a joint PD + gravity law on both plants:
/// after 0.5 s at rest the end effectors carry the beam's weight, `h₁ + h₂ = −m g` (force
/// balance on the beam, the sag the runs start with), and the two plants' wrenches agree.
#[test]
fn a_held_beam_hangs_from_both_end_effectors_alike_on_both_plants() {
    let config = planar(thesis_beam(), false);
    let ObjectModel::Beam { design, .. } = &config.object else {
        unreachable!("a beam")
    };
    let q_ref = [config.arms[0].q0.clone(), config.arms[1].q0.clone()];
    let mut wrenches = Vec::new();
    for rapier in [false, true] {
        let mut plant: Box<dyn Plant> = if rapier {
            Box::new(RapierPlant::new(&config).unwrap())
        } else {
            Box::new(ReferencePlant::new(&config).unwrap())
        };
        let ee = plant.truth().ee.clone();
        let weight = design.build(&ee[0], &ee[1]).unwrap().mass() * config.gravity;
        run_pd(plant.as_mut(), &config, q_ref.clone(), 0.5, |_, _| {});
        let h = plant.truth().wrench.clone();
        let carried = h[0].fixed_rows::<3>(0) + h[1].fixed_rows::<3>(0);
        let residual = (carried + weight).norm();
        eprintln!(
            "rapier {rapier}: h₁ + h₂ = {:?} N against −m g = {:?} N ({residual:.2e} N)",
            carried.as_slice(),
            (-weight).as_slice()
        );
        assert!(
            residual < 1e-3 * weight.norm(),
            "rapier {rapier}: {residual}"
        );
        wrenches.push(h);
    }
    for (k, (a, b)) in wrenches[0].iter().zip(&wrenches[1]).enumerate() {
        assert!(
            (a - b).norm() < 5e-3 * a.norm(),
            "EE {k}: reference {:?}, rapier {:?}",
            a.as_slice(),
            b.as_slice()
        );
    }
}
