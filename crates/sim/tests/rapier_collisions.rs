//! The URDF collision primitives of the full models: the wrist's non-adjacent links clear each
//! other at every joint-5 angle, and Rapier sees no overlapping self-contact along a wrist sweep.

use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::math::{Pose, Rotation, Vector};
use rapier3d_f64::parry::query;
use rapier3d_f64::parry::shape::{Ball, Cuboid, Cylinder, SharedShape};

fn urdf(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../models/{name}.urdf"))
}

fn pose(x: &Isometry3<f64>) -> Pose {
    let q = x.rotation;
    let t = x.translation.vector;
    Pose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// One collision primitive of a URDF, placed in the base frame.
struct Primitive {
    link: String,
    part: String,
    /// The model body that carries it (`None`: the base).
    body: Option<usize>,
    shape: SharedShape,
    at: Isometry3<f64>,
}

/// Every collision primitive of the URDF at joint positions `q`.
fn primitives(name: &str, q: &[f64]) -> Vec<Primitive> {
    let model = robot::Model::from_urdf_file(&urdf(name)).unwrap();
    let robot = urdf_rs::read_file(urdf(name)).unwrap();
    let mut ws = robot::Workspace::new(&model);
    robot::forward_kinematics(&model, &mut ws, q);
    let mut out = Vec::new();
    for link in &robot.links {
        let Some(f) = model.frame_index(&link.name) else {
            continue;
        };
        for c in &link.collision {
            let o = &c.origin;
            let origin = Isometry3::from_parts(
                Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
                UnitQuaternion::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]),
            );
            // URDF cylinders stand along z, parry's along y.
            let (shape, along): (SharedShape, _) = match &c.geometry {
                urdf_rs::Geometry::Box { size } => (
                    SharedShape::new(Cuboid::new(Vector::new(size[0], size[1], size[2]) / 2.0)),
                    UnitQuaternion::identity(),
                ),
                urdf_rs::Geometry::Cylinder { radius, length } => (
                    SharedShape::new(Cylinder::new(length / 2.0, *radius)),
                    UnitQuaternion::from_axis_angle(
                        &Vector3::x_axis(),
                        std::f64::consts::FRAC_PI_2,
                    ),
                ),
                urdf_rs::Geometry::Sphere { radius } => (
                    SharedShape::new(Ball::new(*radius)),
                    UnitQuaternion::identity(),
                ),
                other => panic!("{name}: unexpected geometry {other:?}"),
            };
            let at = ws.frame_placements[f] * origin * Isometry3::rotation(along.scaled_axis());
            let part = c.name.clone().unwrap_or_default();
            out.push(Primitive {
                link: link.name.clone(),
                part,
                body: model.frames[f].body,
                shape,
                at,
            });
        }
    }
    out
}

#[test]
fn wrist_primitives_of_non_adjacent_links_clear_each_other_at_every_joint_5_angle() {
    // Link 6 (flange, F/T sensor, adapter) sits 0.113 m along the joint-5 axis from link 4's
    // fork; a fork wider than 2 × 0.068 m along that axis would touch it whenever the wrist
    // bends (it did, at 0.16 m, for |q5| ≳ 1 rad). Adjacent links share a joint and are exempt.
    for name in ["smart3s_6ax", "smart3s_7ax"] {
        let n = robot::Model::from_urdf_file(&urdf(name)).unwrap().dof();
        let mut closest = f64::INFINITY;
        for k in -44..=44 {
            for q6 in [0.0, 1.0, 2.5] {
                let mut q = vec![0.0; n];
                q[n - 2] = k as f64 * 2.18 / 44.0;
                q[n - 1] = q6;
                let shapes = primitives(name, &q);
                let wrist: Vec<_> = shapes
                    .iter()
                    .filter(|s| s.body.is_some_and(|b| b + 3 >= n))
                    .collect();
                for a in &wrist {
                    for b in &wrist {
                        let (ba, bb) = (a.body.unwrap(), b.body.unwrap());
                        if bb < ba + 2 {
                            continue;
                        }
                        let d = query::distance(
                            &pose(&a.at),
                            a.shape.as_ref(),
                            &pose(&b.at),
                            b.shape.as_ref(),
                        )
                        .unwrap()
                        .distance;
                        assert!(
                            d > 0.005,
                            "{name} q = {q:?}: {}/{} vs {}/{}: {d}",
                            a.link,
                            a.part,
                            b.link,
                            b.part
                        );
                        closest = closest.min(d);
                    }
                }
            }
        }
        println!("{name}: closest wrist pair of non-adjacent links {closest:.4} m");
    }
}

#[test]
fn rapier_sees_no_overlapping_self_contact_along_a_joint_5_sweep() {
    use sim::{ArmPlant, ObjectModel, Plant, PlantConfig};
    for q5 in [-2.0, -1.2, 0.0, 1.2, 2.0] {
        let arms = [("smart3s_6ax", 0.0), ("smart3s_7ax", 3.0)].map(|(name, y)| {
            let model = robot::Model::from_urdf_file(&urdf(name)).unwrap();
            let n = model.dof();
            let mut q0 = DVector::zeros(n);
            q0[n - 2] = q5;
            ArmPlant {
                name: name.into(),
                ee_frame: model.frame_index("ee").unwrap(),
                model,
                base: Isometry3::translation(0.0, y, 0.0),
                q0,
                urdf: Some(urdf(name)),
            }
        });
        let mut plant =
            sim::rapier::RapierPlant::new(&PlantConfig::new(arms.into(), ObjectModel::None))
                .unwrap();
        let zero = [DVector::zeros(6), DVector::zeros(7)];
        plant.advance_torques(&zero, 0.002).unwrap();
        // Pairs within Rapier's 2 cm prediction distance are kept as speculative contacts; none
        // may overlap (the old 0.16 m fork overlapped the flange here, and its impulses
        // disturbed the wrist by tens of N·m).
        let pairs = plant.contact_pairs();
        println!("q5 = {q5}: {pairs:?}");
        assert!(pairs.iter().all(|p| p.2 > 0.005), "q5 = {q5}: {pairs:?}");
    }
}
