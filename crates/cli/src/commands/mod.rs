//! One module per subcommand.

pub mod cell;
pub mod gen_urdf;
pub mod model;
pub mod report;
pub mod run;
