//! Layer 6: parameterized plans and their enclosures.

mod enclosure;
mod extrema;
mod plan;

pub use enclosure::{enclose_interval, TrajectoryEnclosure};
pub use extrema::{position_extrema, velocity_extrema, Extremum};
pub use plan::{poly3, DesiredState, Plan, PlanSettings, A, B, C};
