//! A new object model plugs into both plants through `ObjectModel::Deformable` and the
//! `HeldObject` trait alone: built by a factory at the initial poses, it acts exactly as the
//! built-in compliant object would with the same law.

mod support;

use std::sync::Arc;

use nalgebra::{DVector, Isometry3, Matrix3, Matrix6, Vector6};
use sim::object::{HeldObject, Spring};
use sim::rapier::RapierPlant;
use sim::reference::ReferencePlant;
use sim::{ObjectFactory, ObjectModel, Plant, PlantConfig};
use support::{compliant, planar, run_pd};

/// A user's object: a linear spring–damper whose every wrench is `scale` times that of `inner`
/// (a spring of `scale` times the stiffness and damping, written as a new model).
#[derive(Debug)]
struct Scaled {
    inner: Spring,
    scale: f64,
}

impl HeldObject for Scaled {
    fn wrenches(
        &self,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        v1: &Vector6<f64>,
        v2: &Vector6<f64>,
    ) -> [Vector6<f64>; 2] {
        self.inner.wrenches(x1, x2, v1, v2).map(|h| h * self.scale)
    }
    fn energy(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> f64 {
        self.inner.energy(x1, x2) * self.scale
    }
    fn deflection(&self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Vector6<f64> {
        self.inner.deflection(x1, x2)
    }
    fn stiffness(&self) -> Matrix6<f64> {
        self.inner.stiffness() * self.scale
    }
    fn planar_stiffness(&self, plane: &cooperative::planar::PlanarFrame) -> Matrix3<f64> {
        self.inner.planar_stiffness(plane) * self.scale
    }
}

fn gains(object: &ObjectModel) -> (Matrix6<f64>, Matrix6<f64>) {
    match object {
        ObjectModel::Compliant { stiffness, damping } => (*stiffness, *damping),
        _ => unreachable!("a compliant object"),
    }
}

/// Joint positions after 0.4 s of the PD squeeze of `support::run_pd` towards the start
/// shifted by `dq`, on the plant of `config`.
fn squeeze(config: &PlantConfig, rapier: bool) -> [DVector<f64>; 2] {
    let mut plant: Box<dyn Plant> = if rapier {
        Box::new(RapierPlant::new(config).unwrap())
    } else {
        Box::new(ReferencePlant::new(config).unwrap())
    };
    let q_ref = [0, 1].map(|k| {
        let mut q = config.arms[k].q0.clone();
        q[0] += 0.002 * if k == 0 { 1.0 } else { -1.0 };
        q
    });
    let m = run_pd(plant.as_mut(), config, q_ref, 0.4, |_, _| {});
    [m.arms[0].q.clone(), m.arms[1].q.clone()]
}

#[test]
fn a_user_object_through_the_factory_acts_as_the_built_in_one_on_both_plants() {
    let (k, d) = gains(&compliant(3e4, 3e3, 100.0, 5.0));
    let doubled = planar(
        ObjectModel::Compliant {
            stiffness: k * 2.0,
            damping: d * 2.0,
        },
        false,
    );
    let factory = ObjectFactory(Arc::new(move |x1: &Isometry3<f64>, x2: &Isometry3<f64>| {
        Box::new(Scaled {
            inner: Spring::new(k, d, x1, x2),
            scale: 2.0,
        }) as Box<dyn HeldObject>
    }));
    let user = planar(ObjectModel::Deformable(factory), false);
    for rapier in [true, false] {
        let (a, b) = (squeeze(&doubled, rapier), squeeze(&user, rapier));
        for arm in 0..2 {
            let diff = (&a[arm] - &b[arm]).amax();
            // Scaling the wrench instead of the gains rounds differently: agreement to
            // rounding, far below the squeeze (2 mrad).
            assert!(diff < 1e-12, "rapier {rapier}, arm {arm}: {diff:e} rad");
        }
        // And the object does squeeze: the arms end away from their start.
        assert!((&a[0] - &doubled.arms[0].q0).amax() > 1e-4);
    }
}
