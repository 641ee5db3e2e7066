//! Cost per physics step against the beam's segment count N: the planar cell (3 + 3 DOF, no
//! collision geometry, 1 ms steps, Rapier with one substep as compress-5mm-beam runs it)
//! holding the thesis' beam (`Pieces::Thesis`, ζ = 0.02, θ = 1, not condensed) for
//! N ∈ {5, 10, 20, 40, 80} on the reference and the Rapier plant, with the compliant 6-DOF
//! spring of compress-5mm on both plants as the peer; and the beam's own implicit step
//! (`BeamBody::step`, both ends prescribed and fixed at the cell's start poses) for the same N.
//! The plants run in episodes of 1000 steps from rest holding the arms' gravity torques
//! `g(q0)` (`common`); the beam alone in episodes of 1000 steps from its rest state.
//! `cargo bench -p sim --bench beam_plant`

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use beam::dynamics::{BeamBody, End};
use beam::presets::{BeamDesign, Pieces};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::{DVector, Isometry3, Matrix6, Vector6};
use scenario::Cell;
use scenario::spec::start_arms;
use sim::rapier::RapierPlant;
use sim::reference::ReferencePlant;
use sim::{ArmKinematics, ArmPlant, FtSensor, ObjectModel, PlantConfig};

const SEGMENTS: [usize; 5] = [5, 10, 20, 40, 80];
const DT: f64 = 0.001;

fn design(segments: usize) -> BeamDesign {
    BeamDesign {
        pieces: Pieces::Thesis,
        segments,
        damping_ratio: 0.02,
    }
}

fn beam(segments: usize) -> ObjectModel {
    ObjectModel::Beam {
        design: design(segments),
        theta: 1.0,
        condensed: false,
    }
}

/// compress-5mm's spring (absolute-frame axes).
fn compliant() -> ObjectModel {
    ObjectModel::Compliant {
        stiffness: Matrix6::from_diagonal(&Vector6::new(3e4, 3e4, 3e4, 3e3, 3e3, 3e3)),
        damping: Matrix6::from_diagonal(&Vector6::new(100.0, 100.0, 100.0, 5.0, 5.0, 5.0)),
    }
}

/// The planar cell at the compress-5mm start holding `object`.
fn planar(object: ObjectModel) -> PlantConfig {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cell = Cell::from_file(&root.join("scenarios/cell.toml"), &root.join("models")).unwrap();
    let start = &cell.start_config;
    let arms = start_arms(&cell, start, false)
        .unwrap()
        .into_iter()
        .map(|arm| ArmPlant { urdf: None, ..arm })
        .collect::<Vec<_>>();
    let mut c = PlantConfig::new(arms, object);
    c.ft_sensor = FtSensor::ideal();
    c.timing.dt = DT;
    c.timing.substeps = 1;
    c
}

fn gravity_torques(c: &PlantConfig) -> [DVector<f64>; 2] {
    [0, 1].map(|k| ArmKinematics::new(&c.arms[k], &c.gravity).gravity(c.arms[k].q0.as_slice()))
}

fn plants(cr: &mut Criterion) {
    let mut cases: Vec<(String, Option<usize>, PlantConfig)> = SEGMENTS
        .iter()
        .map(|&n| ("beam".to_string(), Some(n), planar(beam(n))))
        .collect();
    cases.push(("compliant".to_string(), None, planar(compliant())));
    for rapier in [false, true] {
        let mut group = cr.benchmark_group(if rapier {
            "beam_plant/rapier"
        } else {
            "beam_plant/reference"
        });
        group.throughput(Throughput::Elements(1));
        for (object, n, c) in &cases {
            let tau = gravity_torques(c);
            let tau = &tau;
            let id = match n {
                Some(n) => BenchmarkId::new(object, n),
                None => BenchmarkId::from_parameter(object),
            };
            group.bench_function(id, |b| {
                b.iter_custom(|iters| {
                    if rapier {
                        let make = || RapierPlant::new(c).expect("the plant builds");
                        common::advance_in_episodes(iters, make, tau, DT)
                    } else {
                        let make = || ReferencePlant::new(c).expect("the plant builds");
                        common::advance_in_episodes(iters, make, tau, DT)
                    }
                })
            });
        }
        group.finish();
    }
}

/// `BeamBody::step` alone: both ends prescribed, fixed at the cell's start poses.
fn beam_step(cr: &mut Criterion) {
    let c = planar(compliant());
    let x: [Isometry3<f64>; 2] =
        [0, 1].map(|k| ArmKinematics::new(&c.arms[k], &c.gravity).update(c.arms[k].q0.as_slice()));
    let mut group = cr.benchmark_group("beam_step/prescribed");
    group.throughput(Throughput::Elements(1));
    for n in SEGMENTS {
        let rest = BeamBody::new(
            design(n).build(&x[0], &x[1]).expect("the beam builds"),
            &x[0],
            &x[1],
            c.gravity,
        );
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut left = iters;
                while left > 0 {
                    let steps = left.min(common::EPISODE);
                    left -= steps;
                    let mut body = rest.clone();
                    let t0 = Instant::now();
                    for _ in 0..steps {
                        let mut ends = x.map(|pose| End::Prescribed {
                            pose,
                            twist: Vector6::zeros(),
                        });
                        std::hint::black_box(body.step(&mut ends, DT));
                    }
                    total += t0.elapsed();
                    assert!(body.is_finite());
                }
                total
            })
        });
    }
    group.finish();
}

criterion_group!(
    name = beam_plant;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3))
        .sample_size(40);
    targets = plants, beam_step
);
criterion_main!(beam_plant);
