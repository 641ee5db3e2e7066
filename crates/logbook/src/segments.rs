//! The beam object on `/scene`: one primitive per segment, laid out once from the run's spec as
//! the plants lay the beam out, and placed every tick at the segment frames the plant reports
//! ([`sim::Truth::object_segments`]).

use std::f64::consts::FRAC_PI_2;

use foxglove::schemas::{Color, CubePrimitive, CylinderPrimitive, SceneEntity};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use scenario::Variant;

use crate::{LogError, fg_pose, fg_vec};

/// Adjacent segments alternate these two shades (the discretisation shows); blue like the
/// other objects, apart from the arms' orange, grey and black and the arrows' red and green.
const SHADES: &[Color] = &[
    Color {
        r: 0.2,
        g: 0.5,
        b: 0.9,
        a: 0.9,
    },
    Color {
        r: 0.1,
        g: 0.3,
        b: 0.65,
        a: 0.9,
    },
];

/// A cube for a rectangular section, a cylinder for a round one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Kind {
    Cube,
    Cylinder,
}

/// How one segment is drawn, in its centre-of-mass frame (beam axes: `x` along the beam).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SegmentShape {
    pub kind: Kind,
    /// The primitive's pose in the segment frame: on the centre of the segment's span (its
    /// centre of mass is off it where the segment straddles two pieces), a cylinder's axis
    /// (its `z`) turned onto the beam's `x`.
    pub local: Isometry3<f64>,
    /// The primitive's size in its own axes, m.
    pub size: Vector3<f64>,
}

/// The run's beam segment by segment, built between the end effectors at the cell's start as
/// the plants build it (the run's grasp distance sets the pieces' layout); empty for the other
/// objects.
pub(crate) fn shapes(variant: &Variant) -> Result<Vec<SegmentShape>, LogError> {
    let beam = match (&variant.beam, variant.spec.object.beam_design()) {
        (Some(beam), _) => beam.clone(),
        // The compiled variant could not build it: the design says why.
        (None, Some(design)) => {
            let ee = &variant.cell.start_config.ee;
            std::sync::Arc::new(design.build(&ee[0], &ee[1])?)
        }
        (None, None) => return Ok(Vec::new()),
    };
    Ok((0..beam.segments.len())
        .map(|i| {
            let (a, b) = beam.segment_span(i);
            let mid = 0.5 * (a + b);
            let along = Translation3::new(mid - beam.segments[i].com, 0.0, 0.0);
            match beam.section_at(mid) {
                beam::Section::Rectangle { width, height } => SegmentShape {
                    kind: Kind::Cube,
                    local: Isometry3::from_parts(along, UnitQuaternion::identity()),
                    size: Vector3::new(b - a, width, height),
                },
                beam::Section::Circle { diameter } => SegmentShape {
                    kind: Kind::Cylinder,
                    local: Isometry3::from_parts(
                        along,
                        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2),
                    ),
                    size: Vector3::new(diameter, diameter, b - a),
                },
            }
        })
        .collect())
}

/// Adds segment `i` of `shapes` at `poses[i]` (W) to `entity`, for every segment; `false`
/// (nothing added) when the plant reports another count of segments than the beam laid out
/// (a condensed beam reports none: it is a spring between the grasps).
pub(crate) fn draw(
    shapes: &[SegmentShape],
    poses: &[Isometry3<f64>],
    entity: &mut SceneEntity,
) -> bool {
    if shapes.is_empty() || shapes.len() != poses.len() {
        return false;
    }
    for (i, (s, p)) in shapes.iter().zip(poses).enumerate() {
        let pose = Some(fg_pose(&(p * s.local)));
        let size = Some(fg_vec(&s.size));
        let color = Some(SHADES[i % SHADES.len()]);
        match s.kind {
            Kind::Cube => entity.cubes.push(CubePrimitive { pose, size, color }),
            Kind::Cylinder => entity.cylinders.push(CylinderPrimitive {
                pose,
                size,
                bottom_scale: 1.0,
                top_scale: 1.0,
                color,
            }),
        }
    }
    true
}
