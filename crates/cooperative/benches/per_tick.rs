//! Cost of the functions a 2 ms control tick calls (all allocation-free).

use std::hint::black_box;

use cooperative::absolute_pose::absolute_pose;
use cooperative::closed_chain::constraint_jacobian;
use cooperative::kinetostatics::decompose;
use cooperative::orientation_error::{absolute_error, relative_error};
use cooperative::relative_pose::relative_pose;
use cooperative::task_space::{phi_matrix, task_jacobian};
use cooperative::{Grasp, Vector12};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, SMatrix, Translation3, UnitQuaternion, Vector3};

fn inputs() -> (Isometry3<f64>, Isometry3<f64>, Grasp) {
    let x1 = Isometry3::from_parts(
        Translation3::new(-0.2, 1.1, 0.1),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -0.2, 1.0)),
    );
    let x2 = Isometry3::from_parts(
        Translation3::new(-0.2, 1.5, 0.1),
        UnitQuaternion::from_scaled_axis(Vector3::new(-0.1, 0.4, 2.0)),
    );
    let c = (x1.translation.vector + x2.translation.vector) * 0.5;
    let g = Grasp::from_positions(&x1.translation.vector, &x2.translation.vector, &c);
    (x1, x2, g)
}

fn per_tick(c: &mut Criterion) {
    let (x1, x2, g) = inputs();
    let h = Vector12::from_fn(|i, _| i as f64 - 5.5);
    let j1 = SMatrix::<f64, 6, 6>::from_fn(|i, j| (i * 6 + j) as f64 * 0.01);
    let j2 = SMatrix::<f64, 6, 7>::from_fn(|i, j| (i * 7 + j) as f64 * 0.01);

    c.bench_function("decompose (2.13)", |b| {
        b.iter(|| decompose(black_box(&g), black_box(&h)))
    });
    c.bench_function("phi_matrix (2.42)", |b| {
        b.iter(|| phi_matrix(black_box(&g)))
    });
    c.bench_function("absolute + relative pose", |b| {
        b.iter(|| {
            (
                absolute_pose(black_box(&x1), black_box(&x2)),
                relative_pose(black_box(&x1), black_box(&x2)),
            )
        })
    });
    c.bench_function("task errors (5.13)-(5.14)", |b| {
        let xa = absolute_pose(&x1, &x2);
        let rel = relative_pose(&x1, &x2);
        b.iter(|| {
            (
                absolute_error(black_box(&xa), black_box(&x1)),
                relative_error(black_box(&x1.rotation), black_box(&rel), black_box(&x2)),
            )
        })
    });
    c.bench_function("task_jacobian 6+7 (2.39)", |b| {
        b.iter(|| -> SMatrix<f64, 12, 13> { task_jacobian(black_box(&j1), black_box(&j2)) })
    });
    c.bench_function("constraint_jacobian 6+7 (2.58)", |b| {
        b.iter(|| -> SMatrix<f64, 6, 13> {
            constraint_jacobian(black_box(&g), black_box(&j1), black_box(&j2))
        })
    });
}

criterion_group!(benches, per_tick);
criterion_main!(benches);
