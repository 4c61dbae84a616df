//! The built-in model: Kinova Gen3 + gripper base + tray + cube, embedded in
//! the binary so every tool loads exactly the model the planner uses.

use super::extras::Extras;
use super::urdf::{load_urdf, LoadOptions};
use super::Model;
use crate::error::Result;

pub const BUILTIN_URDF: &str = include_str!("builtin/kinova_gen3_tray.urdf");
pub const BUILTIN_EXTRAS: &str = include_str!("builtin/kinova_gen3_tray.json");

/// The built-in model with its extras (armature, limits, boxes, uncertainty, contact).
pub fn builtin() -> Model {
    builtin_with(None).expect("the built-in model is valid")
}

/// The built-in model with the armature overridden.
///
/// # Errors
/// `Input` if `armature` has the wrong length or bad values.
pub fn builtin_with(armature: Option<Vec<f64>>) -> Result<Model> {
    let extras = Extras::from_json(BUILTIN_EXTRAS, "builtin model extras")?;
    load_urdf(BUILTIN_URDF, "builtin", &LoadOptions { object_link: None, armature, extras })
}
