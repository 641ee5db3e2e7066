//! Rapier against the reference integrator on the same closed-chain runs: PD + gravity
//! compensation squeezing a compliant or a rigid object (the compress-5mm motion, in joint
//! space), 2 s. Joint trajectories must agree within 1e-3 rad, the steady-state internal wrench
//! within 0.5 %.

mod support;

use cooperative::Grasp;
use cooperative::internal_wrench::internal_wrench;
use nalgebra::{DVector, Vector6};
use sim::rapier::RapierPlant;
use sim::reference::ReferencePlant;
use sim::{FtSensor, ObjectModel, Plant, PlantConfig};
use support::{PERIOD, compliant, rigid};

/// Joint references moving smoothly (quintic, 0.5 s) from the start to the squeezed pose.
fn squeeze_references() -> impl Fn(f64) -> [DVector<f64>; 2] {
    let cell = support::cell();
    let q0 = cell.start_config.q_planar.clone();
    let mut target = cell.planar().unwrap().start;
    target.p_r.x -= 0.005;
    let q1 = cell.start_pose(&target).unwrap().q_planar;
    move |t: f64| {
        let s = scenario::task::quintic(t / 0.5).0;
        [0, 1].map(|k| {
            DVector::from_iterator(3, (0..3).map(|i| q0[k][i] + s * (q1[k][i] - q0[k][i])))
        })
    }
}

/// Internal wrench `V† h` (W, at the midpoint of the end effectors) from the sensed wrenches.
fn internal(plant: &dyn Plant, m: &ports::Measurement) -> Vector6<f64> {
    let t = plant.truth();
    let h = [0, 1].map(|k| {
        let r = t.ee[k].rotation;
        let w = &m.arms[k].wrench;
        let (f, mu) = (
            r * w.fixed_rows::<3>(0).into_owned(),
            r * w.fixed_rows::<3>(3).into_owned(),
        );
        Vector6::new(f.x, f.y, f.z, mu.x, mu.y, mu.z)
    });
    let (p1, p2) = (t.ee[0].translation.vector, t.ee[1].translation.vector);
    let grasp = Grasp::from_positions(&p1, &p2, &(0.5 * (p1 + p2)));
    let mut stacked = cooperative::Vector12::zeros();
    stacked.fixed_rows_mut::<6>(0).copy_from(&h[0]);
    stacked.fixed_rows_mut::<6>(6).copy_from(&h[1]);
    internal_wrench(&grasp, &stacked)
}

/// Runs both plants in lockstep; returns the worst joint difference and both final internal wrenches.
fn compare(mut config: PlantConfig) -> (f64, Vector6<f64>, Vector6<f64>) {
    config.ft_sensor = FtSensor::ideal();
    let references = squeeze_references();
    let mut rapier = RapierPlant::new(&config).expect("Rapier plant");
    let mut reference = ReferencePlant::new(&config).expect("reference plant");
    let mut worst = 0.0f64;
    let mut t = 0.0;
    let (mut m_r, mut m_f) = (support::measurement(&config), support::measurement(&config));
    let mut ws = [
        robot::Workspace::new(&config.arms[0].model),
        robot::Workspace::new(&config.arms[1].model),
    ];
    let mut tau = [
        [DVector::zeros(3), DVector::zeros(3)],
        [DVector::zeros(3), DVector::zeros(3)],
    ];
    for _ in 0..(2.0 / PERIOD).round() as usize {
        let q_ref = references(t);
        for (p, (plant, m)) in [
            (&mut rapier as &mut dyn Plant, &mut m_r),
            (&mut reference as &mut dyn Plant, &mut m_f),
        ]
        .into_iter()
        .enumerate()
        {
            plant.sense(m);
            for k in 0..2 {
                let model = &config.arms[k].model;
                let g = robot::gravity(model, &mut ws[k], m.arms[k].q.as_slice());
                for i in 0..3 {
                    tau[p][k][i] = g[i] + support::KP[i] * (q_ref[k][i] - m.arms[k].q[i])
                        - support::KD[i] * m.arms[k].qd[i];
                }
            }
            plant
                .advance_torques(&tau[p], PERIOD)
                .expect("no divergence");
        }
        t += PERIOD;
        for k in 0..2 {
            worst = worst.max((&rapier.truth().q[k] - &reference.truth().q[k]).amax());
        }
    }
    rapier.sense(&mut m_r);
    reference.sense(&mut m_f);
    (worst, internal(&rapier, &m_r), internal(&reference, &m_f))
}

fn assert_agree(name: &str, (worst, h_r, h_f): (f64, Vector6<f64>, Vector6<f64>)) {
    let rel = (h_r - h_f).norm() / h_f.norm();
    println!(
        "{name}: worst joint difference {worst:.2e} rad; internal wrench Rapier {:.4?} vs reference {:.4?}: {rel:.2e}",
        h_r.as_slice(),
        h_f.as_slice()
    );
    assert!(worst < 1e-3, "{name}: joints differ by {worst}");
    assert!(
        h_f.fixed_rows::<3>(0).norm() > 10.0,
        "{name}: the object is squeezed"
    );
    assert!(rel < 5e-3, "{name}: internal wrenches differ by {rel}");
}

#[test]
fn rapier_and_reference_agree_with_a_compliant_object() {
    let mut config = support::planar(compliant(3e4, 3e3, 100.0, 5.0), true);
    config.timing = sim::Timing {
        dt: 0.001,
        substeps: 1,
    };
    assert_agree("compliant", compare(config));
}

#[test]
fn rapier_and_reference_agree_with_a_rigid_object() {
    let mut config = support::planar(rigid(0.0), true);
    config.timing = sim::Timing {
        dt: 0.001,
        substeps: 4,
    };
    assert_agree("rigid", compare(config));
}

#[test]
fn no_object_none_is_a_sanity_baseline() {
    let config = support::planar(ObjectModel::None, true);
    let (worst, _, _) = compare(config);
    println!("no object: worst joint difference {worst:.2e} rad");
    assert!(worst < 1e-3);
}
