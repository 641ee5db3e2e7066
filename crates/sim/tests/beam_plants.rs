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

#[test]
fn debug_beam() {
    let config = planar(thesis_beam(), false);
    for rapier in [false, true] {
        let mut plant: Box<dyn Plant> = if rapier {
            Box::new(RapierPlant::new(&config).unwrap())
        } else {
            Box::new(ReferencePlant::new(&config).unwrap())
        };
        let q_ref = [config.arms[0].q0.clone(), config.arms[1].q0.clone()];
        for t in [0.002, 0.01, 0.1, 0.5] {
            run_pd(plant.as_mut(), &config, q_ref.clone(), 0.002, |_, _| {});
            let tr = plant.truth();
            eprintln!(
                "rapier {rapier} t {t}: h1 {:?} h2 {:?}",
                tr.wrench[0].as_slice(),
                tr.wrench[1].as_slice()
            );
        }
    }
}
