//! The plants' steps allocate nothing, counted with a wrapping global allocator: the reference
//! plant's `integrate` and its checked `advance_torques` (saturation, divergence, runaway),
//! rigid and compliant, planar and spatial, two arms and three; and the sensor read. Rapier's pipeline allocates
//! inside its own step (the multibodies' mass-matrix LU clones a matrix, the modified-body
//! list regrows): there the count per step is printed and checked to stay constant (nothing
//! accumulates over a run).

mod support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::DVector;
use sim::rapier::RapierPlant;
use sim::reference::ReferencePlant;
use sim::{Plant, PlantConfig};
use support::{compliant, planar, rigid, spatial, three_arm};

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

fn cases() -> Vec<(&'static str, PlantConfig)> {
    vec![
        ("planar rigid", planar(rigid(3.0), false)),
        (
            "planar compliant",
            planar(compliant(3e4, 3e3, 100.0, 5.0), false),
        ),
        ("spatial rigid", spatial(rigid(3.0), false)),
        (
            "spatial compliant",
            spatial(compliant(3e4, 3e3, 100.0, 5.0), false),
        ),
        ("three-arm rigid", three_arm(rigid(3.0)).0),
        (
            "three-arm compliant",
            three_arm(compliant(3e4, 3e3, 100.0, 5.0)).0,
        ),
    ]
}

/// Gravity torques at the start, held.
fn torques(config: &PlantConfig) -> Vec<DVector<f64>> {
    (0..config.arms.len())
        .map(|k| support::ArmStatics::new(config, k).gravity(&config.arms[k].q0))
        .collect()
}

/// Allocations over 200 steps (integrate, advance and sense) after 20 of warm-up.
fn count(plant: &mut dyn Plant, tau: &[DVector<f64>]) -> usize {
    let mut m = support::measurement(&plant.core().config);
    let dt = plant.core().config.timing.dt;
    for _ in 0..20 {
        plant.advance_torques(tau, dt).unwrap();
        plant.sense(&mut m);
    }
    // The runaway monitor's energy window grows to its length once (1 s of samples): fill it.
    for _ in 0..1100 {
        plant.advance_torques(tau, dt).unwrap();
    }
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    for _ in 0..100 {
        plant.integrate(tau, 1);
        plant.advance_torques(tau, dt).unwrap();
        plant.sense(&mut m);
    }
    ALLOCATIONS.load(Ordering::SeqCst) - before
}

/// One test: the counter is global, and tests run on parallel threads.
#[test]
fn the_reference_plant_steps_without_allocating_and_rapier_is_measured() {
    for (name, config) in cases() {
        let tau = torques(&config);
        let mut plant = ReferencePlant::new(&config).unwrap();
        let n = count(&mut plant, &tau);
        assert_eq!(n, 0, "{name}: {n} allocations in 100 steps");
    }
    for (name, config) in cases() {
        let tau = torques(&config);
        let mut plant = RapierPlant::new(&config).unwrap();
        let first = count(&mut plant, &tau);
        let second = count(&mut plant, &tau);
        println!(
            "Rapier, {name}: {:.1} allocations per step",
            first as f64 / 200.0
        );
        assert_eq!(
            first, second,
            "Rapier, {name}: the allocations per step change"
        );
    }
}
