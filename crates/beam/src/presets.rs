//! Beams to start from: the thesis' object and a generic uniform bar.
//!
//! The thesis' object (§6.1, digest §9): two bronze bars joined by a press-fit clamp of two
//! aluminium bars, bolted to the F/T sensors through aluminium interfaces. The thesis gives no
//! dimensions; these are chosen to fit the cell's grasp distance (98.4 mm between the sensor
//! frames at the start of (6.6)) and to be what such a part would be machined to:
//! - each aluminium interface a 12 mm thick flange of 40 mm diameter (the ATI 130/10's
//!   mounting face is 40 mm wide; 12 mm takes the bolts' threads);
//! - each bronze bar 20 mm × 10 mm (10 mm in the cell's plane: the thin way bends in the plane,
//!   where the experiments squeeze and turn it), filling the rest;
//! - the clamp 20 mm long over the bars' meeting ends: the two aluminium bars (20 × 5 mm each)
//!   sandwich the bronze ends, one section of 20 mm × 20 mm counting bronze and aluminium as
//!   one aluminium section (the softer material: a lower bound on the clamp's stiffness).
//!
//! The press fit's contact compliance, which made the real object "noticeably deformable", is
//! not beam theory and is not modelled: this object is the elastic parts only, far stiffer than
//! the scenarios' 6-DOF spring of 3e4 N/m. Stiffness-proportional damping of 2 % at the first
//! held mode (bolted aluminium–bronze assemblies: 1–5 %).

use crate::chain::BeamSpec;
use crate::section::{Material, Piece, Section};

/// Segments of the presets: the first three bending modes within 2 % of beam theory and
/// the cantilever's deflections within 1 % (`tests/beam_theory.rs`).
pub const DEFAULT_SEGMENTS: usize = 30;

/// The thesis' object (see the module docs) over the grasp distance `length` (m): flanges and
/// clamp as given, the two bars sharing the rest equally.
pub fn thesis(length: f64) -> BeamSpec {
    let flange = Piece {
        length: Some(0.012),
        section: Section::Circle { diameter: 0.040 },
        material: Material::ALUMINIUM,
    };
    let bar = |length| Piece {
        length,
        section: Section::Rectangle {
            width: 0.020,
            height: 0.010,
        },
        material: Material::BRONZE,
    };
    let clamp = Piece {
        length: Some(0.020),
        section: Section::Rectangle {
            width: 0.020,
            height: 0.020,
        },
        material: Material::ALUMINIUM,
    };
    let half_bar = length / 2.0 - 0.012 - 0.010;
    BeamSpec {
        pieces: vec![flange, bar(Some(half_bar)), clamp, bar(None), flange],
        segments: DEFAULT_SEGMENTS,
        damping_ratio: 0.02,
    }
}

/// A uniform bar of one material and section.
pub fn uniform(
    section: Section,
    material: Material,
    segments: usize,
    damping_ratio: f64,
) -> BeamSpec {
    BeamSpec {
        pieces: vec![Piece {
            length: None,
            section,
            material,
        }],
        segments,
        damping_ratio,
    }
}

/// Where a beam's pieces come from: the thesis' object (laid out over whatever grasp distance
/// the cell gives) or the user's pieces.
#[derive(Debug, Clone, PartialEq)]
pub enum Pieces {
    Thesis,
    Given(Vec<Piece>),
}

/// A beam before the grasp distance is known: its pieces, segments and damping.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamDesign {
    pub pieces: Pieces,
    pub segments: usize,
    pub damping_ratio: f64,
}

impl BeamDesign {
    /// The spec over the grasp distance `length`, m.
    pub fn spec(&self, length: f64) -> BeamSpec {
        BeamSpec {
            pieces: match &self.pieces {
                Pieces::Thesis => thesis(length).pieces,
                Pieces::Given(p) => p.clone(),
            },
            segments: self.segments,
            damping_ratio: self.damping_ratio,
        }
    }

    /// Discretised between end-effector frames `x1`, `x2` (W).
    pub fn build(
        &self,
        x1: &nalgebra::Isometry3<f64>,
        x2: &nalgebra::Isometry3<f64>,
    ) -> Result<crate::Beam, crate::BeamError> {
        let length = (x2.translation.vector - x1.translation.vector).norm();
        crate::Beam::new(&self.spec(length), length)
    }
}
