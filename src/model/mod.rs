//! Layer 4: the robot model (Pinocchio's Model half of the Model/Data split).

mod builtin;
mod extras;
mod json;
#[allow(clippy::module_inception)]
mod model;
mod urdf;

pub use builtin::{builtin, builtin_with, BUILTIN_EXTRAS, BUILTIN_URDF};
pub use json::parse_json;
pub use extras::{BodyUncertainty, ContactSpec, Extras, UncertaintySpec};
pub use model::*;
pub use urdf::{load_urdf, LoadOptions};
