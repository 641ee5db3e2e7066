//! One module per subcommand.

pub mod gen_urdf;
pub mod model;
