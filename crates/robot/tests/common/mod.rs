//! Shared helpers of the robot tests: the committed models and a seeded generator.
#![allow(dead_code)]

use std::path::PathBuf;

use robot::Model;
use robot::spec::RobotSpec;

pub const ROBOTS: [&str; 2] = ["smart3s_6ax", "smart3s_7ax"];

pub fn models_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

pub fn spec(name: &str) -> RobotSpec {
    RobotSpec::from_file(&models_dir().join(format!("{name}.toml")))
        .expect("committed spec is valid")
}

pub fn model(name: &str) -> Model {
    Model::from_urdf_file(&models_dir().join(format!("{name}.urdf"))).expect("committed URDF loads")
}

/// SplitMix64: a tiny seeded generator so every run draws the same configurations.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A configuration inside the joint limits.
    pub fn config(&mut self, model: &Model) -> Vec<f64> {
        model
            .joints
            .iter()
            .map(|j| self.uniform(j.limits.lower, j.limits.upper))
            .collect()
    }
    pub fn vector(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(-scale, scale)).collect()
    }
}
