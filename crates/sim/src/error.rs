//! Why a plant cannot be built or put in a state. The messages are part of the command line's
//! output (its tests look for some of them): change them only with those tests.

use std::path::PathBuf;

/// Why [`crate::rapier::RapierPlant`] or [`crate::reference::ReferencePlant`] refused a
/// configuration or a state.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    #[error(transparent)]
    Contact(#[from] crate::contact::ContactError),
    #[error(
        "a contact grasp's state holds the free object's pose and twist, not only the joints: it cannot be set"
    )]
    ContactStateNotSettable,
    #[error("the {plant} plant does not hold a contact grasp yet")]
    ContactUnsupported { plant: &'static str },
    #[error("timing: dt = {dt} s with {substeps} substeps is not a valid physics step")]
    InvalidTiming { dt: f64, substeps: usize },
    #[error("{arm}: the model has no free joint")]
    NoFreeJoint { arm: String },
    #[error("{arm}: q0 has {values} values for {joints} free joints")]
    InitialPositions {
        arm: String,
        values: usize,
        joints: usize,
    },
    #[error("{arm}: ee_frame {frame} is not a frame of the model")]
    NoEndEffectorFrame { arm: String, frame: usize },
    #[error(
        "{arm}: body of `{joint}` needs a positive mass and a positive-definite inertia (mass {mass}, principal moments {principal_moments:?})"
    )]
    BodyInertia {
        arm: String,
        joint: String,
        mass: f64,
        principal_moments: [f64; 3],
    },
    #[error("{arm}: Rapier refused the multibody joint `{joint}`")]
    JointRefused { arm: String, joint: String },
    /// At build time, once the fixed root is resolved.
    #[error("{arm}: the multibody has {dofs} DOFs for {joints} joints")]
    MultibodyDofs {
        arm: String,
        dofs: usize,
        joints: usize,
    },
    #[error("{arm}: Rapier placed body {body} away from the model's forward kinematics")]
    BodyPlacement { arm: String, body: usize },
    /// After the first (zero-length) pipeline step.
    #[error("{arm}: Rapier multibody has {dofs} DOFs after the first step")]
    DofsChanged { arm: String, dofs: usize },
    #[error("{arm}: DOF layout changed by the first step")]
    DofLayoutChanged { arm: String },
    #[error("{}: {error}", path.display())]
    Urdf {
        path: PathBuf,
        error: urdf_rs::UrdfError,
    },
    #[error("{}: link `{link}` is not a frame of the model", path.display())]
    CollisionLink { path: PathBuf, link: String },
    #[error("{}: link `{link}`: unsupported collision geometry {geometry:?}", path.display())]
    CollisionGeometry {
        path: PathBuf,
        link: String,
        geometry: urdf_rs::Geometry,
    },
    #[error(
        "a rigid object with spherical grasps needs a mass > 0 (a massless bar between two ball joints is not a rigid body)"
    )]
    MasslessSphericalObject { mass: f64 },
    /// A rigid grasp merges the object's mass into end effector 1's body, which must exist.
    #[error("arm 1's end-effector frame does not move")]
    FixedEndEffector { arm: String },
    #[error("the reference plant does not model spherical grasps (rigid grasps only)")]
    SphericalGraspsUnsupported,
    #[error("arm {arm}: {dofs} free joints, the reference plant takes at most {max} per arm")]
    TooManyJoints {
        arm: String,
        dofs: usize,
        max: usize,
    },
    /// A beam, another deformable object or spherical grasps: two arms only.
    #[error("{object} joins two end effectors; the cell has {arms} arms")]
    ArmCount { object: &'static str, arms: usize },
    /// A compliant or rigid object with fewer than two arms to hold it.
    #[error("{object} needs two arms or more; the cell has {arms}")]
    TooFewArms { object: &'static str, arms: usize },
    #[error("the state of a rigid closed chain is constrained: not settable")]
    RigidStateNotSettable,
    #[error("a state of {got} values, expected {expected}")]
    StateLength { got: usize, expected: usize },
    #[error("servo bandwidth {bandwidth} rad/s: the axis loops need a finite bandwidth > 0")]
    ServoBandwidth { bandwidth: f64 },
    #[error("beam object: {0}")]
    Beam(#[from] beam::BeamError),
    #[error("beam object: θ = {0} is not in [0.5, 1] (the implicit step is stable there)")]
    BeamTheta(f64),
    #[error(
        "the beam object's segments have a state of their own: a joint state alone does not set it"
    )]
    BeamStateNotSettable,
}

/// The message, for callers whose errors carry their reason as text (the scenario crate's
/// `InputError` and `RunError::Analysis`).
impl From<PlantError> for String {
    fn from(e: PlantError) -> Self {
        e.to_string()
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::PlantError as E;

    /// Each message against the `format!` that produced it when the errors were strings.
    #[test]
    fn messages_are_those_of_the_former_strings() {
        let name = "arm1";
        let path = PathBuf::from("models/arm.urdf");
        let eig = nalgebra::Vector3::new(0.0, 1.5, 2.0);
        let geometry = urdf_rs::Geometry::Mesh {
            filename: "link.stl".into(),
            scale: None,
        };
        let arm = || name.to_string();
        let cases = [
            (
                E::InvalidTiming {
                    dt: 0.0,
                    substeps: 4,
                },
                format!(
                    "timing: dt = {} s with {} substeps is not a valid physics step",
                    0.0, 4
                ),
            ),
            (
                E::NoFreeJoint { arm: arm() },
                format!("{name}: the model has no free joint"),
            ),
            (
                E::InitialPositions {
                    arm: arm(),
                    values: 5,
                    joints: 6,
                },
                format!("{name}: q0 has {} values for {} free joints", 5, 6),
            ),
            (
                E::NoEndEffectorFrame {
                    arm: arm(),
                    frame: 9,
                },
                format!("{name}: ee_frame {} is not a frame of the model", 9),
            ),
            (
                E::BodyInertia {
                    arm: arm(),
                    joint: "j2".into(),
                    mass: -1.0,
                    principal_moments: eig.into(),
                },
                format!(
                    "{name}: body of `{}` needs a positive mass and a positive-definite inertia (mass {}, principal moments {:?})",
                    "j2",
                    -1.0,
                    eig.as_slice()
                ),
            ),
            (
                E::JointRefused {
                    arm: arm(),
                    joint: "j2".into(),
                },
                format!("{name}: Rapier refused the multibody joint `{}`", "j2"),
            ),
            (
                E::MultibodyDofs {
                    arm: arm(),
                    dofs: 12,
                    joints: 6,
                },
                format!("{name}: the multibody has {} DOFs for {} joints", 12, 6),
            ),
            (
                E::BodyPlacement { arm: arm(), body: 3 },
                format!(
                    "{name}: Rapier placed body {} away from the model's forward kinematics",
                    3
                ),
            ),
            (
                E::DofsChanged { arm: arm(), dofs: 7 },
                format!(
                    "{}: Rapier multibody has {} DOFs after the first step",
                    name, 7
                ),
            ),
            (
                E::DofLayoutChanged { arm: arm() },
                format!("{}: DOF layout changed by the first step", name),
            ),
            (
                E::Urdf {
                    path: path.clone(),
                    error: urdf_rs::UrdfError::from("no robot"),
                },
                format!("{}: {}", path.display(), "no robot"),
            ),
            (
                E::CollisionLink {
                    path: path.clone(),
                    link: "tool".into(),
                },
                format!(
                    "{}: link `{}` is not a frame of the model",
                    path.display(),
                    "tool"
                ),
            ),
            (
                E::CollisionGeometry {
                    path: path.clone(),
                    link: "tool".into(),
                    geometry: geometry.clone(),
                },
                format!(
                    "{}: link `{}`: unsupported collision geometry {:?}",
                    path.display(),
                    "tool",
                    &geometry
                ),
            ),
            (
                E::MasslessSphericalObject { mass: 0.0 },
                "a rigid object with spherical grasps needs a mass > 0 (a massless bar between two ball joints is not a rigid body)".into(),
            ),
            (
                E::FixedEndEffector { arm: arm() },
                "arm 1's end-effector frame does not move".into(),
            ),
            (
                E::SphericalGraspsUnsupported,
                "the reference plant does not model spherical grasps (rigid grasps only)".into(),
            ),
            (
                E::TooManyJoints {
                    arm: arm(),
                    dofs: 8,
                    max: 7,
                },
                format!("arm {}: 8 free joints, the reference plant takes at most 7 per arm", arm()),
            ),
            (
                E::RigidStateNotSettable,
                "the state of a rigid closed chain is constrained: not settable".into(),
            ),
            (
                E::StateLength {
                    got: 20,
                    expected: 26,
                },
                format!("a state of {} values, expected {}", 20, 26),
            ),
        ];
        for (error, before) in cases {
            assert_eq!(error.to_string(), before, "{error:?}");
            assert_eq!(String::from(error), before);
        }
    }
}
