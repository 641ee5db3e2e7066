//! The F/T sensor model: an ATI F/T 130/10 at each end-effector frame (thesis §6.1.3): range
//! ±130 N / ±10 N·m (saturation, flagged), resolution 0.1 N in the sensor plane (x, y), 0.2 N
//! along its axis (z), 0.005 N·m; optional Gaussian noise from a seeded generator.

use nalgebra::Vector6;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Characteristics of a six-axis force/torque sensor. Components are `[fx, fy, fz, μx, μy, μz]`
/// in the sensor frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FtSensor {
    /// Saturation of the force components, N.
    pub force_range: f64,
    /// Saturation of the moment components, N·m.
    pub moment_range: f64,
    /// Quantisation step per component (0 = none).
    pub resolution: [f64; 6],
    /// Standard deviation of additive noise per component (0 = none).
    pub noise_std: [f64; 6],
    /// Seed of the noise generator (one stream per arm: seed, seed + 1).
    pub seed: u64,
}

impl FtSensor {
    /// The ATI F/T 130/10 of the thesis, noise-free.
    pub fn ati_130_10() -> Self {
        Self {
            force_range: 130.0,
            moment_range: 10.0,
            resolution: [0.1, 0.1, 0.2, 0.005, 0.005, 0.005],
            noise_std: [0.0; 6],
            seed: 0,
        }
    }

    /// An exact sensor: no range, no quantisation, no noise (for checks of the plant).
    pub fn ideal() -> Self {
        Self {
            force_range: f64::INFINITY,
            moment_range: f64::INFINITY,
            resolution: [0.0; 6],
            noise_std: [0.0; 6],
            seed: 0,
        }
    }
}

/// One sensor with its noise stream.
#[derive(Debug, Clone)]
pub struct FtReader {
    pub sensor: FtSensor,
    rng: ChaCha8Rng,
}

impl FtReader {
    pub fn new(sensor: FtSensor, stream: u64) -> Self {
        Self {
            sensor,
            rng: ChaCha8Rng::seed_from_u64(sensor.seed.wrapping_add(stream)),
        }
    }

    /// The reading of a true wrench (sensor frame): noise, then saturation, then quantisation.
    /// Returns the reading and whether any component saturated.
    pub fn read(&mut self, truth: &Vector6<f64>) -> (Vector6<f64>, bool) {
        let mut out = *truth;
        let mut saturated = false;
        for k in 0..6 {
            let s = &self.sensor;
            if s.noise_std[k] > 0.0 {
                let normal =
                    Normal::new(0.0, s.noise_std[k]).expect("a positive standard deviation");
                out[k] += normal.sample(&mut self.rng);
            }
            let range = if k < 3 { s.force_range } else { s.moment_range };
            if out[k].abs() > range {
                out[k] = range.copysign(out[k]);
                saturated = true;
            }
            if s.resolution[k] > 0.0 {
                out[k] = (out[k] / s.resolution[k]).round() * s.resolution[k];
            }
        }
        (out, saturated)
    }
}
