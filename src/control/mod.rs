//! Layer 6: the robust passivity-based controller and its certified bounds.

mod controller;
mod coriolis;
mod mismatch;
mod resting_input;
mod tracking;

pub use controller::{ControlOutput, RobustController};
pub use coriolis::coriolis_norm_bound;
pub use mismatch::{MismatchBound, ROUNDING_ALLOWANCE};
pub use resting_input::{resting_input_bound, resting_input_ratio};
pub use tracking::{Gains, TrackingBounds};
