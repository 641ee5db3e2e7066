//! Mass properties of the solid primitives a link is made of.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::{PartSpec, ShapeSpec};
use crate::inertia::Inertia;

/// Mass, centre of mass and inertia (about the centre of mass, link axes) of one part.
/// Textbook solids: cylinder `I_axis = ½ m r²`, `I_⊥ = m (3 r² + L²)/12`; tube with inner radius
/// `r_i`: `I_axis = ½ m (r² + r_i²)`, `I_⊥ = m (3 (r² + r_i²) + L²)/12`; box `I_x = m (b² + c²)/12`.
pub fn part_inertia(part: &PartSpec) -> Inertia {
    let mass_from = |volume: f64| {
        part.mass
            .unwrap_or_else(|| part.density.unwrap_or(0.0) * volume)
    };
    match &part.shape {
        ShapeSpec::Cylinder { from, to, radius } => {
            let (centre, axis, len) = segment(from, to);
            let m = mass_from(std::f64::consts::PI * radius * radius * len);
            let r2 = radius * radius;
            along(
                m,
                centre,
                &axis,
                0.5 * m * r2,
                m * (3.0 * r2 + len * len) / 12.0,
            )
        }
        ShapeSpec::Tube {
            from,
            to,
            radius,
            wall,
        } => {
            let (centre, axis, len) = segment(from, to);
            let ri = radius - wall;
            let m = mass_from(std::f64::consts::PI * (radius * radius - ri * ri) * len);
            let s = radius * radius + ri * ri;
            along(
                m,
                centre,
                &axis,
                0.5 * m * s,
                m * (3.0 * s + len * len) / 12.0,
            )
        }
        ShapeSpec::Box { center, size } => {
            let [a, b, c] = *size;
            let m = mass_from(a * b * c);
            let d = Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 12.0);
            Inertia {
                mass: m,
                com: Vector3::from(*center),
                inertia: Matrix3::from_diagonal(&d),
            }
        }
    }
}

fn segment(from: &[f64; 3], to: &[f64; 3]) -> (Vector3<f64>, Vector3<f64>, f64) {
    let (a, b) = (Vector3::from(*from), Vector3::from(*to));
    let d = b - a;
    let len = d.norm();
    ((a + b) * 0.5, d / len, len)
}

/// An axisymmetric body with principal moments `axial` about `axis` and `transverse` across it.
fn along(
    mass: f64,
    com: Vector3<f64>,
    axis: &Vector3<f64>,
    axial: f64,
    transverse: f64,
) -> Inertia {
    let r = Rotation3::rotation_between(&Vector3::z(), axis)
        .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    let local = Matrix3::from_diagonal(&Vector3::new(transverse, transverse, axial));
    Inertia {
        mass,
        com,
        inertia: r.matrix() * local * r.matrix().transpose(),
    }
}
