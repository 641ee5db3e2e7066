//! The bare-Rapier peer of `run-scenario bench` (`RapierPlant::bare_load` +
//! `RapierPlant::bare_pipeline_steps`) steps the very world the plant steps: where the plant
//! adds nothing that changes the physics — no friction, no spring, zero joint torques, so every
//! load it sets is zero and Rapier skips it — the two end bit for bit in the same state, on
//! the open arms (with their URDF collision geometry) and on the rigid object's closure, at 1
//! and 4 substeps. Everything the plant does beside `PhysicsPipeline::step` is then reading
//! (or re-setting forces to the same zeros), so the bare loop's time is the floor the plant's
//! overhead is measured from.

mod support;

use nalgebra::DVector;
use sim::rapier::RapierPlant;
use sim::{Plant, PlantConfig};
use support::{planar, rigid, spatial};

const STEPS: u64 = 300;

/// Joint positions and velocities of both arms, as bits.
fn state(plant: &RapierPlant) -> Vec<u64> {
    let t = plant.truth();
    (t.q.iter().chain(&t.qd))
        .flat_map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
        .collect()
}

fn same_world(mut c: PlantConfig, what: &str) {
    c.friction = false;
    for substeps in [1, 4] {
        c.timing.substeps = substeps;
        let zero: Vec<DVector<f64>> = (c.arms.iter())
            .map(|a| DVector::zeros(a.model.dof()))
            .collect();
        let mut plant = RapierPlant::new(&c).expect("the plant builds");
        for _ in 0..STEPS {
            plant.integrate(&zero, 1);
        }
        let mut bare = RapierPlant::new(&c).expect("the plant builds");
        bare.bare_load(&zero);
        for _ in 0..STEPS {
            bare.bare_pipeline_steps(1);
        }
        // Zero steps: only the truth read back from the world.
        bare.integrate(&zero, 0);
        // Not a trivial rest: the unpowered arms fall under gravity.
        let moved = (0..2)
            .map(|k| (&plant.truth().q[k] - &c.arms[k].q0).amax())
            .fold(0.0, f64::max);
        println!("{what}, {substeps} substeps: joints moved by up to {moved:.3e} in {STEPS} ms");
        assert!(moved > 1e-3, "{what}: the arms did not move ({moved:.3e})");
        assert!(state(&plant).iter().all(|b| f64::from_bits(*b).is_finite()));
        assert_eq!(
            state(&plant),
            state(&bare),
            "{what}, {substeps} substeps: the bare loop left another state"
        );
    }
}

#[test]
fn bare_steps_match_the_plant_on_the_open_planar_arms_with_collision_geometry() {
    same_world(planar(sim::ObjectModel::None, true), "planar, no object");
}

#[test]
fn bare_steps_match_the_plant_on_the_spatial_arms_with_collision_geometry() {
    same_world(spatial(sim::ObjectModel::None, true), "spatial, no object");
}

#[test]
fn bare_steps_match_the_plant_on_the_spatial_rigid_closure() {
    same_world(spatial(rigid(3.0), false), "spatial, rigid 3 kg");
}
