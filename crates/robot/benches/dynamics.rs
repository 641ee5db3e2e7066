//! Per-call cost of the hot algorithms on the 7-axis model (13-DOF cell = 6 + 7 of these).
//! `cargo bench -p robot --bench dynamics`

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Matrix6xX;
use robot::{Model, Workspace, crba, forward_kinematics, frame_jacobian, gravity, rnea};

fn load() -> Model {
    Model::from_urdf_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/smart3s_7ax.urdf"),
    )
    .expect("committed model")
}

fn benches(c: &mut Criterion) {
    let model = load();
    let mut ws = Workspace::new(&model);
    let ee = model.frame_index("ee").unwrap();
    let q = [0.4, 1.2, -0.8, 0.3, 0.5, -0.9, 0.7];
    let qd = [0.1, -0.3, 0.2, 0.5, -0.4, 0.6, -0.2];
    let qdd = [0.5, 1.0, -0.7, 0.2, 0.9, -1.1, 0.3];
    let mut j = Matrix6xX::zeros(model.dof());
    c.bench_function("smart3s_7ax fk + ee jacobian", |b| {
        b.iter(|| {
            forward_kinematics(&model, &mut ws, black_box(&q));
            frame_jacobian(&model, &ws, ee, &mut j);
            black_box(j[(0, 0)])
        })
    });
    c.bench_function("smart3s_7ax rnea", |b| {
        b.iter(|| black_box(rnea(&model, &mut ws, black_box(&q), &qd, &qdd)[0]))
    });
    c.bench_function("smart3s_7ax gravity", |b| {
        b.iter(|| black_box(gravity(&model, &mut ws, black_box(&q))[0]))
    });
    c.bench_function("smart3s_7ax crba", |b| {
        b.iter(|| black_box(crba(&model, &mut ws, black_box(&q))[(0, 0)]))
    });
}

criterion_group!(name = dynamics; config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2)); targets = benches);
criterion_main!(dynamics);
