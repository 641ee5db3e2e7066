//! Per-call cost of the hot algorithms on the 7-axis model, and the O(n) pair (RNEA, ABA) with
//! CRBA and kinematics on the 6-axis one (13-DOF cell = 6 + 7 of these).
//! `cargo bench -p robot --bench dynamics`

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Matrix6xX;
use robot::{Model, Workspace, aba, crba, forward_kinematics, frame_jacobian, gravity, rnea};

fn load(name: &str) -> Model {
    Model::from_urdf_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../models/{name}.urdf")),
    )
    .expect("committed model")
}

fn benches(c: &mut Criterion) {
    // The 7-axis state; the 6-axis arm takes its first six entries.
    let q = [0.4, 1.2, -0.8, 0.3, 0.5, -0.9, 0.7];
    let qd = [0.1, -0.3, 0.2, 0.5, -0.4, 0.6, -0.2];
    let qdd = [0.5, 1.0, -0.7, 0.2, 0.9, -1.1, 0.3];
    for name in ["smart3s_7ax", "smart3s_6ax"] {
        let model = load(name);
        let n = model.dof();
        let (q, qd, qdd) = (&q[..n], &qd[..n], &qdd[..n]);
        let mut ws = Workspace::new(&model);
        // The torques that produce `qdd`, so that ABA runs on a realistic load.
        let tau = rnea(&model, &mut ws, q, qd, qdd).clone();
        let ee = model.frame_index("ee").unwrap();
        let mut j = Matrix6xX::zeros(n);
        c.bench_function(&format!("{name} fk + ee jacobian"), |b| {
            b.iter(|| {
                forward_kinematics(&model, &mut ws, black_box(q));
                frame_jacobian(&model, &ws, ee, &mut j);
                black_box(j[(0, 0)])
            })
        });
        c.bench_function(&format!("{name} rnea"), |b| {
            b.iter(|| black_box(rnea(&model, &mut ws, black_box(q), qd, qdd)[0]))
        });
        if n == 7 {
            c.bench_function(&format!("{name} gravity"), |b| {
                b.iter(|| black_box(gravity(&model, &mut ws, black_box(q))[0]))
            });
        }
        c.bench_function(&format!("{name} crba"), |b| {
            b.iter(|| black_box(crba(&model, &mut ws, black_box(q))[(0, 0)]))
        });
        c.bench_function(&format!("{name} aba"), |b| {
            b.iter(|| black_box(aba(&model, &mut ws, black_box(q), qd, tau.as_slice())[0]))
        });
    }
}

criterion_group!(name = dynamics; config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2)); targets = benches);
criterion_main!(dynamics);
