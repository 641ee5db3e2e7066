//! Set-ups of the contact-grasp tests, for both plants: a box on a tilted world pad, and a box
//! squeezed between two pads on horizontal 1-DOF pushers (prismatic "arms" whose joint force is
//! the pad's normal force: no gravity along the slide, joint friction off).

use std::path::Path;

use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use robot::Model;
use sim::contact::{ContactLaw, ContactObject, ObjectShape, Pad, PadMount};
use sim::{ArmPlant, FtSensor, ObjectModel, PlantConfig};

pub const G: f64 = robot::model::STANDARD_GRAVITY;
/// Half the box's edge, m; its density for 1 kg.
pub const HALF_EDGE: f64 = 0.05;
pub const DENSITY_1KG: f64 = 1.0 / (8.0 * HALF_EDGE * HALF_EDGE * HALF_EDGE);
/// The pad's half thickness, m.
pub const PAD_HALF_THICKNESS: f64 = 0.01;

fn cube(density: f64) -> (ObjectShape, f64) {
    let h = Vector3::repeat(HALF_EDGE);
    (ObjectShape::Box { half_extents: h }, density)
}

fn config(arms: Vec<ArmPlant>, object: ContactObject) -> PlantConfig {
    let mut c = PlantConfig::new(arms, ObjectModel::Contact(Box::new(object)));
    c.ft_sensor = FtSensor::ideal();
    c.friction = false;
    c
}

/// A 1 kg cube resting on a world pad tilted by `theta` about W's x axis (the downhill
/// direction is then `(0, −cos θ, −sin θ)`), at the static penetration of the default law.
pub fn tilted_pad(theta: f64, mu: f64) -> PlantConfig {
    let law = ContactLaw::default();
    let (shape, density) = cube(DENSITY_1KG);
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), theta);
    // Four corner points share the weight's normal component.
    let sink = G * theta.cos() / (4.0 * law.normal_stiffness);
    let up = tilt * Vector3::z() * (PAD_HALF_THICKNESS + HALF_EDGE - sink);
    let object = ContactObject {
        shape,
        density,
        pose: Isometry3::from_parts(Translation3::from(up), tilt),
        pads: vec![Pad {
            mount: PadMount::World,
            pose: Isometry3::from_parts(Translation3::identity(), tilt),
            half_extents: Vector3::new(1.0, 1.0, PAD_HALF_THICKNESS),
            friction: mu,
        }],
        law,
    };
    config(Vec::new(), object)
}

/// The downhill unit vector of [`tilted_pad`].
pub fn downhill(theta: f64) -> Vector3<f64> {
    Vector3::new(0.0, -theta.cos(), -theta.sin())
}

/// A horizontal slide along `axis` from a base at `origin`: a 0.5 kg carriage with a pad
/// frame at its tip.
fn pusher(name: &str, origin: Vector3<f64>, axis: Vector3<f64>) -> ArmPlant {
    let urdf = format!(
        r#"<robot name="{name}">
  <link name="base"/>
  <link name="carriage">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/>
      <inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="carriage"/>
    <axis xyz="{} {} {}"/><limit lower="-1" upper="1" effort="1000" velocity="10"/>
  </joint>
  <joint name="tip_joint" type="fixed"><parent link="carriage"/><child link="tip"/></joint>
</robot>"#,
        axis.x, axis.y, axis.z
    );
    let model = Model::from_urdf_str(&urdf, Path::new("pusher.urdf")).expect("the pusher URDF");
    let ee_frame = model.frame_index("tip").expect("the tip frame");
    ArmPlant {
        name: name.into(),
        model,
        base: Isometry3::translation(origin.x, origin.y, origin.z),
        ee_frame,
        q0: DVector::zeros(1),
        urdf: None,
    }
}

/// A cube of `mass` (kg) between two vertical pads on pushers along ±x, touching them at
/// zero penetration at the start; each pad's μ is `mu`.
pub fn squeeze(mass: f64, mu: f64) -> PlantConfig {
    let gap = HALF_EDGE + PAD_HALF_THICKNESS;
    let arms = vec![
        pusher("left", Vector3::new(-gap, 0.0, 0.0), Vector3::x()),
        pusher("right", Vector3::new(gap, 0.0, 0.0), -Vector3::x()),
    ];
    let pad = |k| Pad {
        mount: PadMount::Arm(k),
        pose: Isometry3::identity(),
        half_extents: Vector3::new(PAD_HALF_THICKNESS, 0.03, 0.03),
        friction: mu,
    };
    let (shape, _) = cube(DENSITY_1KG);
    let object = ContactObject {
        shape,
        density: mass * DENSITY_1KG,
        pose: Isometry3::identity(),
        pads: vec![pad(0), pad(1)],
        law: ContactLaw::default(),
    };
    config(arms, object)
}

/// Least-squares `a` of `s(t) = s₀ + v₀ t + ½ a t²` through the samples.
pub fn fit_acceleration(samples: &[(f64, f64)]) -> f64 {
    let m = nalgebra::DMatrix::from_fn(samples.len(), 3, |r, c| samples[r].0.powi(c as i32));
    let s = nalgebra::DVector::from_iterator(samples.len(), samples.iter().map(|p| p.1));
    let coef = (m.transpose() * &m)
        .cholesky()
        .expect("three distinct times")
        .solve(&(m.transpose() * s));
    2.0 * coef[2]
}
