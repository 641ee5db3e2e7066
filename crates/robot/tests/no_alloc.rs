//! The hot calls never allocate: counted with a wrapping global allocator.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::Matrix6xX;
use robot::{
    Workspace, bias, coriolis_matrix, crba, forward_kinematics, frame_jacobian, gravity,
    manipulability, rnea,
};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn kinematics_and_dynamics_calls_do_not_allocate() {
    let model = common::model("smart3s_7ax");
    let mut ws = Workspace::new(&model);
    let mut j = Matrix6xX::zeros(model.dof());
    let ee = model.frame_index("ee").unwrap();
    let q = [0.4, 1.2, -0.8, 0.3, 0.5, -0.9, 0.7];
    let qd = [0.1, -0.3, 0.2, 0.5, -0.4, 0.6, -0.2];
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut sink = 0.0;
    for _ in 0..10 {
        forward_kinematics(&model, &mut ws, &q);
        frame_jacobian(&model, &ws, ee, &mut j);
        sink += manipulability(&j, &[0, 1, 2]);
        sink += rnea(&model, &mut ws, &q, &qd, &qd)[0];
        sink += gravity(&model, &mut ws, &q)[1];
        sink += bias(&model, &mut ws, &q, &qd)[2];
        sink += crba(&model, &mut ws, &q)[(0, 0)];
        sink += coriolis_matrix(&model, &mut ws, &q, &qd)[(1, 1)];
        robot::all_terms(&model, &mut ws, &q, &qd);
        sink += robot::frame_drift(&model, &ws, ee).0.x;
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(sink.is_finite());
    assert_eq!(
        after - before,
        0,
        "hot calls allocated {} times",
        after - before
    );
}
