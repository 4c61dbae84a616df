//! Layer 6: the robust passivity-based controller and its certified bounds.

mod controller;
mod coriolis;
mod mismatch;
mod tracking;

pub use controller::{ControlOutput, RobustController};
pub use coriolis::coriolis_norm_bound;
pub use mismatch::{MismatchBound, ROUNDING_ALLOWANCE};
pub use tracking::{Gains, TrackingBounds};
