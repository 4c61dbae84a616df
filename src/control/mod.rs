//! Layer 6: the robust passivity-based controller and its certified bounds.

mod controller;
mod tracking;

pub use controller::{ControlOutput, RobustController};
pub use tracking::{Gains, TrackingBounds};
