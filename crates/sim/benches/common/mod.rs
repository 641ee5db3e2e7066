//! Shared by the plant benches: criterion's `iters` steps timed in episodes of 1000 steps from
//! rest, each on a plant built afresh (untimed). Held open-loop, the arms drift off their rest
//! and would reach a hard stop in the many seconds criterion runs.

use std::time::{Duration, Instant};

use nalgebra::DVector;
use sim::Plant;

pub const EPISODE: u64 = 1000;

/// Time of `iters` calls of `advance_torques(tau, dt)`, in episodes on plants from `make`.
pub fn advance_in_episodes<P: Plant>(
    iters: u64,
    make: impl Fn() -> P,
    tau: &[DVector<f64>],
    dt: f64,
) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let n = left.min(EPISODE);
        left -= n;
        let mut plant = make();
        let t0 = Instant::now();
        for _ in 0..n {
            plant.advance_torques(tau, dt).expect("no divergence");
        }
        total += t0.elapsed();
    }
    total
}
